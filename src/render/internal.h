/*
 * render/internal.h - what the renderer's driver (render.c) and its shading
 * (shade.c) share. Not installed.
 */
#ifndef PH_RENDER_INTERNAL_H
#define PH_RENDER_INTERNAL_H

#include "polyhit/render.h"

/* The resolved options of one render, read-only while tiles run. */
typedef struct ph__render_ctx {
    const ph_scene  *scene;
    const ph_mesh   *meshes;
    size_t           mesh_count;
    ph_shade_mode    shade;
    uint32_t         width, height, spp;
    uint64_t         seed;
    ph_camera_frame  frame;
    ph_vec3          light;
    float            ambient;
    float            world_check; /* PH_SHADE_UV: side of the world-space checks (faces without uvs) */
} ph__render_ctx;

/* One sample's shading before its shadow ray is answered: the pixel gets
 * base, plus direct when the shadow ray (if any) is not occluded. */
typedef struct ph__sample_shade {
    ph_vec3 base;       /* colour that does not depend on visibility */
    ph_vec3 direct;     /* light that arrives only if the light is visible */
    bool    needs_shadow;
    ph_ray  shadow;     /* towards the light, when needs_shadow */
} ph__sample_shade;

/* Linear background colour of misses. */
ph_vec3 ph__render_background(void);

/* Shades one primary sample (ray and its closest hit) in every mode but
 * PH_SHADE_DEPTH and PH_SHADE_COST, which the driver handles. */
void ph__render_shade(const ph__render_ctx *ctx, const ph_ray *ray, const ph_hit *hit,
                      ph__sample_shade *out);

/* The inverse sRGB transfer function, for modes whose colours are data that the
 * written file should hold as they are (weights, normals). */
float ph__srgb_to_linear(float s);

/* The heat-map colour (linear) of x in [0, 1]. */
ph_vec3 ph__render_heat(float x);

/* Draws the cost legend (a colour bar with 0, scale/2 and scale written under
 * it) into the bottom rows of a width x height linear image. Skipped for
 * images too small to hold it. */
void ph__render_draw_legend(float *rgb, uint32_t width, uint32_t height, float scale);

#endif /* PH_RENDER_INTERNAL_H */
