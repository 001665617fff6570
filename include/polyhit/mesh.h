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

/* ---------------------------------------------------------------- loading */

/* The mesh file formats polyhit reads. */
typedef enum ph_mesh_format {
    PH_MESH_FORMAT_AUTO = 0, /* detect from the content, then the name (see ph_mesh_detect_format) */
    PH_MESH_FORMAT_OBJ,      /* Wavefront OBJ (+ MTL) */
    PH_MESH_FORMAT_OFF,      /* Geomview OFF and its COFF/NOFF/STOFF variants */
    PH_MESH_FORMAT_PLY,      /* Stanford PLY, ascii and binary */
    PH_MESH_FORMAT_STL       /* STL, ascii and binary */
} ph_mesh_format;

/* Supplies the bytes of an OBJ's material library. Given the name that follows
 * `mtllib` (as written in the file), returns the file's bytes and their count in
 * *size, or NULL when there is no such library (the OBJ still loads; its usemtl
 * materials keep the default colour). The bytes must stay valid until the
 * matching release call. */
typedef const void *(*ph_mtl_resolve_fn)(void *user, const char *name, size_t *size);
/* Releases what ph_mtl_resolve_fn returned (called once for each non-NULL result). */
typedef void (*ph_mtl_release_fn)(void *user, const void *data, size_t size);

/* Options for the loaders. A zero-initialised struct (or a NULL pointer) means
 * the defaults: malloc and free, no file name, detection of the format, and no
 * material libraries for memory input. */
typedef struct ph_mesh_load_options {
    ph_allocator      allocator;   /* hooks for every allocation, stored in the mesh */
    const char       *file_name;   /* name in error messages for memory input (may be NULL);
                                      also the name hint of ph_mesh_load_memory */
    ph_mesh_format    format;      /* force a format in ph_mesh_load_memory / _file; AUTO detects */
    ph_mtl_resolve_fn mtl_resolve; /* OBJ: finds a mtllib by name; NULL: mtllib is ignored
                                      (ph_mesh_load_file supplies one when this is NULL) */
    ph_mtl_release_fn mtl_release; /* OBJ: may be NULL when the bytes need no release */
    void             *mtl_user;    /* passed back to mtl_resolve and mtl_release */
} ph_mesh_load_options;

/* The colour a face or vertex gets when its file gives colours to others but
 * not to it, and the Kd of a material named by usemtl but never defined. */
#define PH_MESH_DEFAULT_COLOR 1.0f

/* Parses a Wavefront OBJ held in memory (data need not be NUL-terminated) into
 * *out. Reads v (x y z, an optional w ignored, or x y z r g b vertex colours),
 * vt, vn and f of any degree in the forms v, v/vt, v//vn and v/vt/vn, with
 * 1-based or negative (relative) indices that must refer to elements defined
 * earlier in the file; o and g name groups (face_group, group_names; the rest of
 * the line is the name, so "g a b" is the one group "a b"; a repeated name is the
 * same group; "g" alone is the group "default"); usemtl selects a material (face_material, and
 * face_colors from its Kd) and mtllib reads libraries through opt->mtl_resolve
 * (newmtl and Kd; other statements skipped). A backslash at the end of a line
 * continues it; # starts a comment; CRLF, blank lines and unknown statements
 * (l, p, s, curves ...) are accepted and skipped. Texture coordinates and
 * normals are per corner (corner_uv, corner_normal); arrays that no face uses
 * are left out.
 *
 * Returns PH_OK, or PH_ERROR_PARSE / PH_ERROR_LIMIT / PH_ERROR_OUT_OF_MEMORY /
 * PH_ERROR_INVALID_ARGUMENT with err (may be NULL) naming opt->file_name, the
 * line and the problem, e.g. "bunny.obj:812: face index 57 out of range (40
 * vertices)". On failure *out is zeroed and nothing stays allocated. On success
 * the caller owns *out and frees it with ph_mesh_destroy. *out is overwritten,
 * not freed. data may be NULL only when size is 0; out must not be NULL.
 * Thread safety: reentrant; concurrent calls on different outputs are safe
 * (opt->mtl_resolve is called from the calling thread). */
PH_API ph_status ph_mesh_load_obj_memory(const void *data, size_t size,
                                         const ph_mesh_load_options *opt, ph_mesh *out,
                                         ph_error *err);

/* Parses a Geomview OFF held in memory into *out. The header keyword is
 * [ST][C][N]OFF (STOFF, COFF, NOFF, CNOFF, STCNOFF, ...); per vertex it reads
 * x y z, then nx ny nz with N (normals, one per vertex), r g b [a] with C
 * (vertex_colors), s t with ST (uvs, one per vertex). The counts line is
 * "vertices faces [edges]" (the edge count is ignored). A face line is
 * "n i0 .. i(n-1)" with 0-based indices, optionally followed by a colour: r g b
 * [a] as integers 0..255 when every component is written as an integer, as
 * floats 0..1 otherwise (face_colors); a single colour-map index is ignored.
 * # starts a comment anywhere. The dimension forms 4OFF and nOFF and binary
 * OFF return PH_ERROR_UNSUPPORTED. The claimed counts are checked against the
 * input size before anything is allocated.
 * Errors, ownership, NULL rules and thread safety as ph_mesh_load_obj_memory. */
PH_API ph_status ph_mesh_load_off_memory(const void *data, size_t size,
                                         const ph_mesh_load_options *opt, ph_mesh *out,
                                         ph_error *err);

/* Parses a Stanford PLY held in memory into *out: format ascii,
 * binary_little_endian or binary_big_endian 1.0. From the element "vertex" it
 * reads x y z (any numeric type), nx ny nz (normals, one per vertex), u v or s t
 * or texture_u texture_v (uvs, one per vertex), red green blue (vertex_colors:
 * integer types divided by 255, floating types taken as 0..1); from the element
 * "face" the list vertex_indices or vertex_index (any count and index type;
 * negative indices are out of range) and red green blue (face_colors). Other
 * elements and properties, lists included, are skipped; comment and obj_info
 * lines are ignored. Counts claimed in the header are checked against the input
 * size before anything is allocated. Errors in the header and the ascii body
 * name the line; errors in a binary body name the byte offset.
 * Errors, ownership, NULL rules and thread safety as ph_mesh_load_obj_memory. */
PH_API ph_status ph_mesh_load_ply_memory(const void *data, size_t size,
                                         const ph_mesh_load_options *opt, ph_mesh *out,
                                         ph_error *err);

/* Parses an STL held in memory into *out. The input is binary when its size is
 * exactly 84 + 50 * (the triangle count at byte 80), even if it begins with
 * "solid" (as many binary exporters write); otherwise it must be ascii
 * (solid / facet normal / outer loop / vertex ... / endloop / endfacet /
 * endsolid, keywords case-insensitive, several solids allowed; a loop may have
 * more than 3 vertices and becomes one face). Facet normals and the binary
 * attribute bytes are ignored: the vertex order gives the orientation.
 * STL repeats every vertex in every triangle; the loader welds vertices whose
 * three coordinates are bitwise equal (with -0 equal to +0) through a hash map
 * in expected linear time, so the mesh is indexed and triangles sharing an edge
 * share its two vertex indices. Nearby but unequal positions are not merged.
 * Errors, ownership, NULL rules and thread safety as ph_mesh_load_obj_memory. */
PH_API ph_status ph_mesh_load_stl_memory(const void *data, size_t size,
                                         const ph_mesh_load_options *opt, ph_mesh *out,
                                         ph_error *err);

/* Tells the format of a mesh from its content: "ply" and a line end starts a
 * PLY; a size of 84 + 50 * n with n the count at byte 80 is a binary STL; a
 * first keyword (after blank and # comment lines) of the form [ST][C][N][4][n]OFF
 * is an OFF; "solid" is an ascii STL; a first keyword v, vt, vn, f, o, g, s,
 * mtllib or usemtl is an OBJ. When the content does not tell, the extension of
 * name_hint (.obj .off .ply .stl, case-insensitive; name_hint may be NULL)
 * decides. Returns PH_MESH_FORMAT_AUTO when neither does. Pure function. */
PH_API ph_mesh_format ph_mesh_detect_format(const void *data, size_t size, const char *name_hint);

/* Parses a mesh held in memory in the format opt->format, or the detected one
 * (ph_mesh_detect_format with opt->file_name as the name hint). Returns
 * PH_ERROR_UNSUPPORTED when the format cannot be told; otherwise as the loader
 * of that format. */
PH_API ph_status ph_mesh_load_memory(const void *data, size_t size,
                                     const ph_mesh_load_options *opt, ph_mesh *out,
                                     ph_error *err);

/* Reads the file at path (through opt's allocator, whole, with its size checked
 * against the address space) and parses it in the format opt->format, or the
 * one its extension names (.obj .off .ply .stl, case-insensitive), or the one
 * its content shows. opt->file_name is ignored: errors name path. For OBJ
 * files, when opt->mtl_resolve is NULL, mtllib names are read as files relative
 * to the OBJ's directory (a library that is missing or unreadable is skipped;
 * one lost to a failed allocation fails the load). Returns
 * PH_ERROR_IO naming the path and the reason when the file cannot be opened or
 * read or is a directory; otherwise as ph_mesh_load_memory.
 * Ownership, NULL rules and thread safety as ph_mesh_load_obj_memory. */
PH_API ph_status ph_mesh_load_file(const char *path, const ph_mesh_load_options *opt,
                                   ph_mesh *out, ph_error *err);

/* Frees the arrays of a mesh made by a loader, with mesh->allocator, and leaves
 * *mesh zeroed. NULL-safe; destroying a zeroed mesh does nothing. A mesh filled
 * by hand may be destroyed only if every array was allocated with
 * mesh->allocator in exactly the size its count implies. Not safe to call
 * while another thread uses the mesh. */
PH_API void ph_mesh_destroy(ph_mesh *mesh);

/* Checks that a mesh is consistent: arrays present for non-zero counts, counts
 * below 2^32 - 1, face_offsets starting at 0 and increasing by 3 to
 * PH_MESH_MAX_FACE_DEGREE per face up to corner_count, every vertex, normal,
 * uv, material and group index in range (or PH_INDEX_NONE where allowed), and
 * per-vertex normals/uvs (no corner array) counting one per vertex. Returns PH_OK
 * or PH_ERROR_INVALID_ARGUMENT with err naming the first problem, e.g. "corner
 * 5 (face 1): vertex index 57 out of range (40 vertices)". Loaders' meshes
 * always pass. Read-only; safe to call concurrently on the same mesh. */
PH_API ph_status ph_mesh_validate(const ph_mesh *mesh, ph_error *err);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_MESH_H */
