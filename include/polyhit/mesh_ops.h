/*
 * polyhit/mesh_ops.h - operations that make new meshes: midpoint subdivision
 * and writing a mesh as an OFF file.
 */
#ifndef POLYHIT_MESH_OPS_H
#define POLYHIT_MESH_OPS_H

#include "core.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Midpoint subdivision without smoothing, `levels` times: each triangle becomes
 * four (its corners and its edge midpoints), each face of degree n >= 4 becomes
 * n quads (corner, edge midpoints, centroid). The surface does not move, and
 * edge midpoints are shared between the faces of an edge, so a closed
 * consistently oriented mesh stays closed and consistently oriented. Only
 * positions are carried over (attributes are dropped). *out is allocated with
 * the input's allocator; release it with ph_mesh_destroy. PH_ERROR_LIMIT when
 * the result would exceed the mesh limits (2^32 - 1 vertices, faces or corners). */
PH_API ph_status ph_mesh_subdivide_midpoint(const ph_mesh *mesh, unsigned levels, ph_mesh *out,
                                            ph_error *err);

/* Writes positions and faces as an ASCII OFF file (9 significant digits, so
 * positions read back exactly), through a temporary file and a rename. */
PH_API ph_status ph_mesh_write_off(const char *path, const ph_mesh *mesh, ph_error *err);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_MESH_OPS_H */
