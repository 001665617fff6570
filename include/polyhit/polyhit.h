/*
 * polyhit/polyhit.h - the umbrella header: include this one.
 *
 *   core.h   vectors, rays, boxes, status codes, error records, allocator hooks
 *   geom.h   the lecture layer: one ray, one polygon, step by step
 *   mesh.h   polygon meshes and their loaders (OBJ, OFF, PLY, STL)
 *   scene.h  scenes of meshes behind a BVH: closest, any and all hits, batches
 */
#ifndef POLYHIT_POLYHIT_H
#define POLYHIT_POLYHIT_H

#include "core.h"
#include "geom.h"
#include "mesh.h"
#include "scene.h"

#endif /* POLYHIT_POLYHIT_H */
