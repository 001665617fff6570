/*
 * polyhit/analysis.h - what is in a mesh and what is wrong with it: face
 * degrees, per-face defects (from ph_polygon_analyze), edge topology (open,
 * non-manifold and inconsistently oriented edges), closedness, bounds and the
 * attributes present. `polyhit info` prints this report.
 */
#ifndef POLYHIT_ANALYSIS_H
#define POLYHIT_ANALYSIS_H

#include "core.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PH_REPORT_MAX_DEGREE 16 /* faces_by_degree[d] for d < 16; larger degrees in the last slot */

/* The report of ph_mesh_analyze. */
typedef struct ph_mesh_report {
    size_t  vertex_count;        /* vertices in the mesh */
    size_t  face_count;          /* faces in the mesh */
    size_t  corner_count;        /* face corners (sum of degrees) */
    size_t  faces_by_degree[PH_REPORT_MAX_DEGREE]; /* [3] triangles, [4] quads, ...; [15] degree >= 15; [0..2] too few */
    size_t  max_degree;          /* largest face degree */
    size_t  unused_vertices;     /* vertices no face uses */

    size_t  defect_faces[7];     /* faces with defect bit k (PH_DEFECT_* == 1u << k) */
    size_t  rejected_faces;      /* faces with a PH_DEFECTS_REJECTED defect: never hit */
    size_t  nonconvex_faces;     /* usable faces that are not convex */
    size_t  first_defect_face[7];/* the first face with bit k, or SIZE_MAX */

    size_t  edge_count;          /* distinct undirected edges */
    size_t  open_edges;          /* edges used by exactly one face: a boundary */
    size_t  nonmanifold_edges;   /* edges used by three or more faces */
    size_t  misoriented_edges;   /* edges used twice in the same direction */
    bool    closed;              /* no open, non-manifold or misoriented edge, at least one face:
                                    inside and outside are well defined (crossing parity works) */

    ph_aabb bounds;              /* box of the vertices that faces use (empty box if none) */
    size_t  nonfinite_vertices;  /* vertices with a NaN or infinite coordinate */

    bool    has_normals;         /* the attributes present */
    bool    has_uvs;
    bool    has_vertex_colors;
    bool    has_face_colors;
    size_t  material_count;
    size_t  group_count;
} ph_mesh_report;

/* Analyses a mesh (which must pass ph_mesh_validate: indices in range).
 * planarity_tolerance as in ph_polygon_analyze (0: the default). Allocates
 * temporary memory with the mesh's allocator and frees it before returning.
 * Returns PH_OK, PH_ERROR_INVALID_ARGUMENT (NULL, or an index out of range,
 * named in err) or PH_ERROR_OUT_OF_MEMORY. Does not modify the mesh; safe to
 * call from several threads on the same mesh. */
PH_API ph_status ph_mesh_analyze(const ph_mesh *mesh, float planarity_tolerance,
                                 ph_mesh_report *report, ph_error *err);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_ANALYSIS_H */
