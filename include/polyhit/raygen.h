/*
 * polyhit/raygen.h - reproducible ray sets for tests and benchmarks
 * (`polyhit rays`). The same kind, bounds, count and seed give the same rays,
 * bit for bit, on every machine and for any thread count.
 */
#ifndef POLYHIT_RAYGEN_H
#define POLYHIT_RAYGEN_H

#include "core.h"
#include "scene.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ph_ray_kind {
    PH_RAYS_PRIMARY = 0, /* a pinhole camera with a close view of the box (a three-quarter view,
                            fitted to the box's projected corners so that they overfill the
                            image threefold: most rays hit), one ray a pixel of a square image
                            (row by row), jittered inside the pixel */
    PH_RAYS_RANDOM,      /* from uniform points on the box's bounding sphere (radius 1.5x) towards
                            uniform points in the box */
    PH_RAYS_DIFFUSE      /* cosine-weighted bounces from the hits of primary rays, on the side
                            the primary ray came from; origin at the hit, tmin a small epsilon */
} ph_ray_kind;

/* Short static names: "primary", "random", "diffuse". */
PH_API const char *ph_ray_kind_name(ph_ray_kind kind);

/* Fills rays[0..count) with rays of `kind` for a scene whose bounds are
 * `bounds`. PH_RAYS_DIFFUSE needs a committed scene (the others ignore it, it
 * may be NULL) and fails with PH_ERROR_DEGENERATE when primary rays do not hit
 * the scene often enough to make count bounces. Directions are unit length.
 * Errors: PH_ERROR_INVALID_ARGUMENT (NULL rays with count > 0, an empty or
 * non-finite box, a NULL scene for diffuse rays). thread_count as for
 * ph_scene_intersect_batch. */
PH_API ph_status ph_rays_generate(ph_ray_kind kind, const ph_scene *scene, ph_aabb bounds,
                                  size_t count, uint64_t seed, ph_ray *rays, int thread_count,
                                  ph_error *err);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_RAYGEN_H */
