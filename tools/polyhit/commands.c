/*
 * commands.c - the table of subcommands.
 */
#include "commands.h"

#include <stddef.h>

const ph_tool_command ph_tool_commands[] = {
    { "hit", ph_cmd_hit, "the lecture's steps for one ray and one polygon, printed" },
    { "info", ph_cmd_info, "counts, face degrees, defects, open edges and closedness of a mesh" },
    { "rays", ph_cmd_rays, "reproducible ray sets for a mesh: primary, random, diffuse" },
    { "trace", ph_cmd_trace, "closest-hit, occlusion or crossing-count queries for a ray file" },
    { "inside", ph_cmd_inside, "point-in-solid tests for a points file: parity or winding number" },
    { "render", ph_cmd_render, "pictures of a mesh or the built-in scene: shading, weights, winding, BVH cost" },
    { "subdivide", ph_cmd_subdivide, "midpoint subdivision of a mesh, written as OFF" },
    { NULL, NULL, NULL }
};
