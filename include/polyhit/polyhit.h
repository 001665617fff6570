/*
 * polyhit/polyhit.h - the umbrella header: include this one.
 *
 *   core.h   vectors, rays, boxes, status codes, error records, allocator hooks
 *   geom.h   the lecture layer: one ray, one polygon, step by step
 *   mesh.h   polygon meshes and their loaders (OBJ, OFF, PLY, STL)
 *   rays.h   ray, hit, occlusion and count files
 *   analysis.h  a mesh report: degrees, defects, open and non-manifold edges, closedness
 *   image.h  PNG, PPM and PFM writers
 *   mesh_ops.h  midpoint subdivision, OFF writer
 *   camera.h  a pinhole camera
 */
#ifndef POLYHIT_POLYHIT_H
#define POLYHIT_POLYHIT_H

#include "core.h"
#include "geom.h"
#include "mesh.h"
#include "rays.h"
#include "analysis.h"
#include "image.h"
#include "mesh_ops.h"
#include "camera.h"

#endif /* POLYHIT_POLYHIT_H */
