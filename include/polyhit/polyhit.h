/*
 * polyhit/polyhit.h - the umbrella header: include this one.
 *
 *   core.h      vectors, rays, boxes, status codes, error records, allocator hooks
 *   geom.h      the lecture layer: one ray, one polygon, step by step
 *   mesh.h      polygon meshes and their loaders (OBJ, OFF, PLY, STL)
 *   scene.h     scenes of meshes behind a BVH: closest, any and all hits, batches
 *   rays.h      ray, hit, occlusion and count files
 *   raygen.h    reproducible ray sets (primary, random, diffuse)
 *   analysis.h  a mesh report: degrees, defects, open and non-manifold edges, closedness
 *   mesh_ops.h  midpoint subdivision, OFF writer
 *   camera.h    a pinhole camera
 *   image.h     PNG, PPM and PFM writers
 */
#ifndef POLYHIT_POLYHIT_H
#define POLYHIT_POLYHIT_H

#include "core.h"
#include "geom.h"
#include "mesh.h"
#include "scene.h"
#include "rays.h"
#include "raygen.h"
#include "analysis.h"
#include "mesh_ops.h"
#include "camera.h"
#include "image.h"
#include "render.h"

#endif /* POLYHIT_POLYHIT_H */
