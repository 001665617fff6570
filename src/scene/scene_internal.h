/*
 * scene/scene_internal.h - the scene object's layout, shared by scene.c (life
 * cycle and the hit queries) and crossings.c (crossing counts and point
 * containment). Internal; the public face is polyhit/scene.h.
 */
#ifndef PH_SCENE_INTERNAL_H
#define PH_SCENE_INTERNAL_H

#include "polyhit/scene.h"

#include "accel/bvh.h"
#include "geom/ray_space.h"

/* A mesh until the commit: the scene's own copy of the arrays, or the
 * caller's (shared: ph_scene_add_mesh_shared), which the scene never frees. */
typedef struct scene_mesh {
    size_t          vertex_count;
    size_t          face_count;
    size_t          corner_count;
    const float    *positions;     /* 3 * vertex_count */
    const uint32_t *face_offsets;  /* face_count + 1 */
    const uint32_t *corner_vertex; /* corner_count */
    bool            shared;
} scene_mesh;

struct ph_scene {
    ph_allocator     alloc;
    ph_fill_rule     rule;
    ph_build_quality quality;
    int              thread_count;
    scene_mesh      *meshes;
    size_t           mesh_count;
    size_t           mesh_capacity;
    size_t           total_faces;
    size_t           total_corners;
    bool             committed;
    ph_bvh           bvh;
    ph_scene_stats   stats;
};

/* Prepares a ray for the traversals; false for a ray that can hit nothing (no
 * committed tree, a non-finite origin, a NaN bound, tmin > tmax, a zero or
 * non-finite direction). */
bool ph__scene_ray_prepare(const ph_scene *scene, const ph_ray *ray, ph_rs_ray *rs,
                           ph_bvh_ray *br);

/* The number of threads a batch uses: thread_count if > 0, else the scene's
 * option, else OpenMP's default (1 without OpenMP). */
int ph__scene_batch_threads(const ph_scene *scene, int thread_count);

#endif /* PH_SCENE_INTERNAL_H */
