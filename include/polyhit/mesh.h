/*
 * polyhit/mesh.h - polygon meshes in flat, index-based arrays, and the loaders
 * that fill them (OBJ, OFF, PLY, STL).
 *
 * A mesh owns its arrays; ph_mesh_destroy frees them with the allocator they
 * were made with. Faces keep their own degree: a quad stays a quad.
 *
 * Limits: fewer than 2^32 - 1 vertices, faces and corners (indices are
 * uint32_t; 0xFFFFFFFF is reserved for "none"), and a face degree of at most
 * PH_MESH_MAX_FACE_DEGREE. Loaders return PH_ERROR_LIMIT beyond them.
 */
#ifndef POLYHIT_MESH_H
#define POLYHIT_MESH_H

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PH_INDEX_NONE 0xFFFFFFFFu          /* "no index" in the optional index arrays */
#define PH_MESH_MAX_FACE_DEGREE 65535u     /* vertices in one face */

/* A material as OBJ's .mtl files describe one (only what polyhit uses). */
typedef struct ph_material {
    char  name[64]; /* newmtl name, truncated to 63 bytes */
    float kd[3];    /* diffuse colour, linear RGB in [0, 1] */
} ph_material;

/* A polygon mesh. Face f has the corners face_offsets[f] .. face_offsets[f+1]-1;
 * corner c is vertex corner_vertex[c]. Optional arrays are NULL when absent. */
typedef struct ph_mesh {
    size_t    vertex_count;   /* number of vertices */
    float    *positions;      /* 3 * vertex_count floats: x y z of vertex i at 3*i */
    float    *vertex_colors;  /* optional: 3 * vertex_count floats, linear RGB in [0, 1] */

    size_t    face_count;     /* number of faces */
    uint32_t *face_offsets;   /* face_count + 1 entries; face_offsets[0] == 0 */
    size_t    corner_count;   /* == face_offsets[face_count] */
    uint32_t *corner_vertex;  /* corner_count vertex indices, counter-clockwise seen from the front */

    size_t    normal_count;   /* number of normals in `normals` */
    float    *normals;        /* optional: 3 * normal_count floats */
    uint32_t *corner_normal;  /* optional: corner_count indices into normals (PH_INDEX_NONE: none);
                                 NULL with normals != NULL means one normal per vertex */
    size_t    uv_count;       /* number of texture coordinates in `uvs` */
    float    *uvs;            /* optional: 2 * uv_count floats */
    uint32_t *corner_uv;      /* optional: like corner_normal, for uvs */

    float    *face_colors;    /* optional: 3 * face_count floats (OFF face colours, OBJ Kd) */
    size_t    material_count; /* number of materials */
    ph_material *materials;   /* optional: material_count entries */
    uint32_t *face_material;  /* optional: face_count indices into materials (PH_INDEX_NONE: none) */
    size_t    group_count;    /* number of OBJ groups/objects */
    char    **group_names;    /* optional: group_count NUL-terminated names */
    uint32_t *face_group;     /* optional: face_count indices into group_names (PH_INDEX_NONE: none) */

    ph_allocator allocator;   /* the hooks the arrays were allocated with */
} ph_mesh;

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_MESH_H */
