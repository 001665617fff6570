/*
 * polyhit/render.h - pictures of what the intersections compute: a small
 * ray caster over a committed scene, with shading modes that show the hit's
 * weights, normals, texture coordinates, depth, face ids, winding numbers and
 * BVH cost, and the built-in demo scene of `polyhit render`.
 *
 * The renderer traces one primary ray per sample through the camera, in tiles
 * of PH_RENDER_TILE x PH_RENDER_TILE pixels spread over threads. Each tile's
 * rays go to the scene as one batch (ph_scene_intersect_batch and
 * ph_scene_occluded_batch with one thread), so a faster batch path speeds up
 * rendering unchanged. Sample positions come from a counter-based hash of
 * (seed, pixel, sample), and each pixel sums its samples in a fixed order: the
 * image is bit-identical for any thread count and tile order.
 *
 * The library never prints: progress is reported through a callback.
 */
#ifndef POLYHIT_RENDER_H
#define POLYHIT_RENDER_H

#include "camera.h"
#include "core.h"
#include "mesh.h"
#include "scene.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PH_RENDER_TILE 16u             /* tile side in pixels: one batch of rays a sample */
#define PH_RENDER_MAX_SPP 4096u        /* largest number of samples a pixel */
#define PH_RENDER_DEFAULT_WIDTH 800u   /* width when the options give 0 */
#define PH_RENDER_DEFAULT_HEIGHT 500u  /* height when the options give 0 */

/* What a pixel shows. Misses show the background (a dark grey-blue) in every
 * mode except where noted. */
typedef enum ph_shade_mode {
    PH_SHADE_SHADED = 0, /* Lambert with one point light, hard shadows (any-hit rays), a small
                            ambient term; interpolated normals where the mesh has them; colour
                            from vertex colours, else face colours, else the face's material
                            Kd, else light grey. Two-sided: back faces are lit like front ones */
    PH_SHADE_BARY,       /* the hit's weights as RGB: (1-u-v, u, v). For triangles these are the
                            barycentric weights of vertices 0, 1, 2; for n-gons they are the
                            weights of corners 0, fan+1, fan+2 of the fan triangle that holds the
                            hit, so the fan triangulation shows */
    PH_SHADE_NORMAL,     /* the interpolated unit normal n (geometric where the mesh has none),
                            as (n + 1) / 2 */
    PH_SHADE_UV,         /* an 8 x 8 checkerboard of texture coordinates in orange and white,
                            lightly shaded; faces without uvs get a grey checkerboard in
                            world space, projected along the dominant axis of the face
                            normal, with squares of 1/16 of the meshes' box diagonal
                            (rounded to 1, 2 or 5 times a power of ten) */
    PH_SHADE_DEPTH,      /* distance t along the (unit) primary ray, white at the nearest hit of
                            the image, dark grey at the farthest; misses are black */
    PH_SHADE_FACE,       /* a colour from a hash of (mesh id, face id), lightly shaded */
    PH_SHADE_WINDING,    /* the winding number the hit reports: front faces (winding > 0) blue,
                            back faces orange, dim for |winding| 1 and bright for 2 and more,
                            lit (unshadowed) by the light and varied a little by face id so
                            neighbouring faces part; which points count as inside is the
                            scene's fill rule */
    PH_SHADE_COST,       /* BVH nodes visited plus primitives tested by the primary ray, as a
                            heat map from black (0) through red and orange to white (the scale's
                            maximum), with a legend bar and numbers drawn into the image */
    PH_SHADE_VERTEXCOLOR,/* per-vertex colours interpolated with the hit's weights, unlit;
                            meshes without vertex colours are mid grey */
    PH_SHADE_COUNT       /* number of modes (not a mode) */
} ph_shade_mode;

/* Short static names: "shaded", "bary", "normal", "uv", "depth", "face",
 * "winding", "cost", "vertexcolor"; "?" for values out of range. */
PH_API const char *ph_shade_mode_name(ph_shade_mode mode);

/* Finds a mode by its name (as ph_shade_mode_name spells it). Returns false,
 * leaving *mode untouched, for NULL or unknown names. */
PH_API bool ph_shade_mode_from_name(const char *name, ph_shade_mode *mode);

/* Called after each finished tile with the tiles done so far and the total.
 * Calls never overlap (they are made under a lock, from whichever thread
 * finished the tile), and tiles_done increases by one each call. */
typedef void (*ph_render_progress_fn)(void *user, size_t tiles_done, size_t tiles_total);

/* Options of ph_render. A zero-initialised struct means the defaults, except
 * for the camera, which must be set. */
typedef struct ph_render_options {
    uint32_t      width;        /* image width in pixels; 0: PH_RENDER_DEFAULT_WIDTH */
    uint32_t      height;       /* image height in pixels; 0: PH_RENDER_DEFAULT_HEIGHT */
    ph_camera     camera;       /* the view (required; see ph_camera_prepare) */
    ph_shade_mode shade;        /* what pixels show; 0: PH_SHADE_SHADED */
    uint32_t      spp;          /* samples a pixel, 1 .. PH_RENDER_MAX_SPP; 0: 1. One sample
                                   goes through the pixel centre; more are jittered uniformly
                                   over the pixel */
    uint64_t      seed;         /* varies the jitter; 0 is a fine seed */
    int           thread_count; /* threads; 0: OpenMP's default (1 without OpenMP) */
    int           has_light;    /* non-zero: `light` is the point light's position; 0: a light
                                   above and to the right of the camera */
    ph_vec3       light;        /* position of the point light when has_light is set */
    float         ambient;      /* PH_SHADE_SHADED: ambient fraction in [0, 1); 0: 0.12 */
    float         cost_scale;   /* PH_SHADE_COST: the work that maps to white; 0: the 99.5th
                                   percentile of the image's per-pixel costs, rounded up to 1, 2
                                   or 5 times a power of ten (costs above it are white) */
    ph_render_progress_fn progress; /* may be NULL */
    void         *progress_user;    /* passed back to progress */
} ph_render_options;

/* What a render did. */
typedef struct ph_render_stats {
    uint64_t primary_rays;      /* width * height * spp */
    uint64_t shadow_rays;       /* occlusion rays towards the light (PH_SHADE_SHADED) */
    uint64_t hits;              /* primary rays that hit a face */
    uint64_t nodes_visited;     /* PH_SHADE_COST: BVH nodes entered by primary rays */
    uint64_t primitives_tested; /* PH_SHADE_COST: leaf primitive tests of primary rays */
    float    cost_scale;        /* PH_SHADE_COST: the scale the legend shows; else 0 */
    uint32_t width;             /* the image's width (after defaults) */
    uint32_t height;            /* the image's height */
} ph_render_stats;

/* Renders `scene` (committed) into rgb: width * height * 3 linear floats, rows
 * top to bottom, the caller's buffer (size it with ph_render_buffer_count).
 * meshes[0 .. mesh_count) are the meshes the scene was built from, in the order
 * of their mesh ids; the renderer reads their normals, uvs and colours. meshes
 * may be NULL with mesh_count 0 (then every face is shaded as if it had no
 * attributes); a hit on a mesh id >= mesh_count, or on a face beyond its mesh's
 * face_count, is shaded the same way. Each mesh is checked with
 * ph_mesh_validate first. stats may be NULL. Nothing is allocated through the
 * scene's hooks; per-thread buffers come from malloc on the calling thread.
 * Errors: PH_ERROR_INVALID_ARGUMENT (NULL scene, options or rgb, a bad camera,
 * a size above PH_IMAGE_MAX_SIDE, spp above PH_RENDER_MAX_SPP, an unknown mode,
 * a negative thread count, an invalid mesh), PH_ERROR_STATE (scene not
 * committed), PH_ERROR_OUT_OF_MEMORY. On failure the contents of rgb are
 * unspecified. Thread safety: the scene and meshes are only read; concurrent
 * renders of the same scene are safe. */
PH_API ph_status ph_render(const ph_scene *scene, const ph_mesh *meshes, size_t mesh_count,
                           const ph_render_options *options, float *rgb,
                           ph_render_stats *stats, ph_error *err);

/* The number of floats ph_render writes for an image of width x height (0
 * meaning the defaults, as in the options): 3 * width * height, or 0 when that
 * overflows size_t. */
PH_API size_t ph_render_buffer_count(uint32_t width, uint32_t height);

/* ------------------------------------------------------ the demo scene */

#define PH_DEMO_MESH_COUNT 4 /* meshes in the demo scene */

/* The built-in scene of `polyhit render` with no mesh: a room of quads (floor
 * and three walls, checkered face colours, faces towards the inside), the
 * lecture's triangle with red, green and blue vertices, a convex pentagon, a
 * non-convex arrow and a self-intersecting pentagram side by side
 * in front of the back wall, and a smooth torus of quads with per-vertex
 * normals and texture coordinates. All faces are counter-clockwise seen from
 * the side they show. */
typedef struct ph_demo_scene {
    ph_mesh     meshes[PH_DEMO_MESH_COUNT]; /* room, rgb triangle, polygons, torus */
    const char *names[PH_DEMO_MESH_COUNT];  /* static names: "room", "rgb-triangle", ... */
    ph_camera   camera;                     /* a view that shows everything */
    ph_vec3     light;                      /* position of the point light */
    ph_vec3     rgb_triangle_centroid;      /* centre of the red/green/blue triangle */
    ph_vec3     pentagram_centre;           /* centre of the pentagram (winding number 2) */
} ph_demo_scene;

/* Builds the demo scene's meshes with alloc (NULL: malloc) into *out. On
 * failure (PH_ERROR_OUT_OF_MEMORY, PH_ERROR_INVALID_ARGUMENT for NULL out)
 * nothing stays allocated and *out is zeroed. Release with
 * ph_demo_scene_release. Reentrant. */
PH_API ph_status ph_demo_scene_build(ph_demo_scene *out, const ph_allocator *alloc,
                                     ph_error *err);

/* Frees the meshes of a demo scene and zeroes it. NULL does nothing. */
PH_API void ph_demo_scene_release(ph_demo_scene *scene);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_RENDER_H */
