/*
 * cmd_info.c - `polyhit info MESH`: what a mesh file holds and what is wrong
 * with it.
 */
#include "cli.h"
#include "commands.h"

#include <stdio.h>
#include <string.h>

static const char *const info_help =
    "usage: polyhit info MESH [--json]\n"
    "\n"
    "Loads MESH (.obj, .off, .ply or .stl; the content decides when the name does not)\n"
    "and prints its vertex, face and corner counts, faces by degree, face defects\n"
    "(zero area, non-finite, repeated or collinear vertices, non-planar, self-\n"
    "intersecting, non-convex), edge topology (open, non-manifold and inconsistently\n"
    "oriented edges), whether it is closed (so that inside and outside make sense),\n"
    "its bounding box and the attributes present.\n"
    "\n"
    "  --json   print the same as one JSON object\n"
    "\n"
    "A file that cannot be read prints the error (file, line, problem) and exits 1.\n";

int ph_cmd_info(int argc, char **argv)
{
    const char *path = NULL;
    bool json = false;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(info_help, stdout);
            return 0;
        } else if (!strcmp(argv[i], "--json")) {
            json = true;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("info", "unknown option '%s' (see polyhit info --help)", argv[i]);
            return 2;
        } else if (!path) {
            path = argv[i];
        } else {
            cli_error("info", "one mesh file at a time ('%s' is extra)", argv[i]);
            return 2;
        }
    }
    if (!path) {
        cli_error("info", "no mesh file given (see polyhit info --help)");
        return 2;
    }
    ph_mesh mesh;
    if (!cli_load_mesh("info", path, &mesh))
        return 1;
    ph_mesh_report r;
    ph_error err = { 0 };
    if (ph_mesh_analyze(&mesh, 0.0f, &r, &err) != PH_OK) {
        cli_error_record("info", &err);
        ph_mesh_destroy(&mesh);
        return 1;
    }
    static const char *const defect_keys[7] = { "too_few_vertices", "nonfinite", "zero_area",
                                                "repeated_vertex", "collinear", "nonplanar",
                                                "self_intersecting" };
    const bool empty = !(r.bounds.lo.x <= r.bounds.hi.x);
    if (json) {
        printf("{\"file\": \"");
        for (const char *c = path; *c; c++)
            printf(*c == '"' || *c == '\\' ? "\\%c" : "%c", *c);
        printf("\", \"vertices\": %zu, \"faces\": %zu, \"corners\": %zu, \"max_degree\": %zu,\n",
               r.vertex_count, r.face_count, r.corner_count, r.max_degree);
        printf(" \"faces_by_degree\": {");
        bool first = true;
        for (int d = 0; d < PH_REPORT_MAX_DEGREE; d++)
            if (r.faces_by_degree[d]) {
                printf("%s\"%d%s\": %zu", first ? "" : ", ", d, d == PH_REPORT_MAX_DEGREE - 1 ? "+" : "",
                       r.faces_by_degree[d]);
                first = false;
            }
        printf("},\n \"defects\": {");
        for (int k = 0; k < 7; k++)
            printf("%s\"%s\": %zu", k ? ", " : "", defect_keys[k], r.defect_faces[k]);
        printf("}, \"rejected_faces\": %zu, \"nonconvex_faces\": %zu,\n", r.rejected_faces, r.nonconvex_faces);
        printf(" \"edges\": %zu, \"open_edges\": %zu, \"nonmanifold_edges\": %zu, \"misoriented_edges\": %zu, \"closed\": %s,\n",
               r.edge_count, r.open_edges, r.nonmanifold_edges, r.misoriented_edges, r.closed ? "true" : "false");
        if (empty)
            printf(" \"bounds\": null,\n");
        else
            printf(" \"bounds\": [[%.9g, %.9g, %.9g], [%.9g, %.9g, %.9g]],\n", (double)r.bounds.lo.x,
                   (double)r.bounds.lo.y, (double)r.bounds.lo.z, (double)r.bounds.hi.x,
                   (double)r.bounds.hi.y, (double)r.bounds.hi.z);
        printf(" \"unused_vertices\": %zu, \"nonfinite_vertices\": %zu,\n", r.unused_vertices, r.nonfinite_vertices);
        printf(" \"normals\": %s, \"uvs\": %s, \"vertex_colors\": %s, \"face_colors\": %s, \"materials\": %zu, \"groups\": %zu}\n",
               r.has_normals ? "true" : "false", r.has_uvs ? "true" : "false",
               r.has_vertex_colors ? "true" : "false", r.has_face_colors ? "true" : "false",
               r.material_count, r.group_count);
    } else {
        printf("%s\n", path);
        printf("  vertices  %zu", r.vertex_count);
        if (r.unused_vertices)
            printf(" (%zu unused by any face)", r.unused_vertices);
        printf("\n  faces     %zu  (corners %zu, largest degree %zu)\n", r.face_count, r.corner_count, r.max_degree);
        static const char *const names[] = { "0-gons", "1-gons", "2-gons", "triangles", "quads",
                                             "pentagons", "hexagons" };
        for (int d = 0; d < PH_REPORT_MAX_DEGREE; d++) {
            if (!r.faces_by_degree[d])
                continue;
            if (d < 7)
                printf("    %-10s %zu\n", names[d], r.faces_by_degree[d]);
            else
                printf("    %d-gons%s %*zu\n", d, d == PH_REPORT_MAX_DEGREE - 1 ? "+" : " ",
                       d < 10 ? 4 : 3, r.faces_by_degree[d]);
        }
        printf("  defects\n");
        bool any = false;
        for (int k = 0; k < 7; k++) {
            if (!r.defect_faces[k])
                continue;
            any = true;
            printf("    %-18s %zu faces (first: face %zu)%s\n", ph_defect_name(1u << k), r.defect_faces[k],
                   r.first_defect_face[k], (PH_DEFECTS_REJECTED & (1u << k)) ? "  -- never hit" : "");
        }
        if (r.nonconvex_faces) {
            any = true;
            printf("    %-18s %zu faces (intersected as they are)\n", "non-convex", r.nonconvex_faces);
        }
        if (!any)
            printf("    none\n");
        printf("  edges     %zu  (open %zu, non-manifold %zu, inconsistently oriented %zu)\n", r.edge_count,
               r.open_edges, r.nonmanifold_edges, r.misoriented_edges);
        printf("  closed    %s\n", r.closed ? "yes: every edge has one face on each side, consistently oriented"
                                            : "no: inside/outside and crossing parity are not meaningful");
        if (empty)
            printf("  bounds    (no finite vertex in any face)\n");
        else
            printf("  bounds    [%.6g %.6g %.6g] .. [%.6g %.6g %.6g]\n", (double)r.bounds.lo.x,
                   (double)r.bounds.lo.y, (double)r.bounds.lo.z, (double)r.bounds.hi.x,
                   (double)r.bounds.hi.y, (double)r.bounds.hi.z);
        if (r.nonfinite_vertices)
            printf("  non-finite vertices %zu\n", r.nonfinite_vertices);
        printf("  attributes%s%s%s%s", r.has_normals ? " normals" : "", r.has_uvs ? " uv" : "",
               r.has_vertex_colors ? " vertex-colours" : "", r.has_face_colors ? " face-colours" : "");
        if (r.material_count)
            printf(" materials(%zu)", r.material_count);
        if (r.group_count)
            printf(" groups(%zu)", r.group_count);
        if (!r.has_normals && !r.has_uvs && !r.has_vertex_colors && !r.has_face_colors &&
            !r.material_count && !r.group_count)
            printf(" none");
        printf("\n");
    }
    ph_mesh_destroy(&mesh);
    return 0;
}
