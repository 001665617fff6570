/*
 * render/demo_scene.h - the built-in scene of `polyhit render` with no mesh:
 * a room of quads, the lecture's red/green/blue triangle, a convex pentagon, a
 * non-convex polygon and a self-intersecting pentagram side by side, and a
 * smooth torus of quads with interpolated normals and texture coordinates.
 */
#ifndef PH_RENDER_DEMO_SCENE_H
#define PH_RENDER_DEMO_SCENE_H

#include "polyhit/camera.h"
#include "polyhit/mesh.h"

#define PH_DEMO_MESH_COUNT 4

typedef struct ph_demo_scene {
    ph_mesh     meshes[PH_DEMO_MESH_COUNT]; /* room, rgb triangle, polygons, torus */
    const char *names[PH_DEMO_MESH_COUNT];  /* static names of the meshes */
    ph_camera   camera;                     /* a view that shows everything */
    ph_vec3     light;                      /* position of the point light */
} ph_demo_scene;

/* Builds the meshes with `alloc` (NULL: malloc). On failure nothing is left
 * allocated. Release with ph__demo_scene_release. */
ph_status ph__demo_scene_build(ph_demo_scene *out, const ph_allocator *alloc, ph_error *err);
void ph__demo_scene_release(ph_demo_scene *scene);

#endif /* PH_RENDER_DEMO_SCENE_H */
