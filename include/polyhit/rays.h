/*
 * polyhit/rays.h - ray, hit, occlusion and count files (docs/formats.md).
 *
 * Binary forms (little-endian on every platform):
 *   ray file        32 bytes a ray: float org[3], tmin, dir[3], tmax  (== ph_ray)
 *   hit file        16 bytes a ray: float t (+inf on a miss), uint32 face
 *                   (0xFFFFFFFF on a miss), float u, v                 (== ph_hit_record)
 *   occlusion file  1 byte a ray: 1 occluded, 0 free
 *   count file      4 bytes a ray: uint32 number of surface crossings
 *   points file     12 bytes a point: float x, y, z                    (== ph_vec3)
 *   inside file     1 byte a point: 1 inside, 0 outside
 * Text forms, chosen when the file name ends in ".txt" (case-insensitive):
 *   rays    one ray a line, "ox oy oz dx dy dz" (tmin 0, tmax inf) or
 *           "ox oy oz tmin dx dy dz tmax" (the binary order); '#' starts a comment
 *   hits    one ray a line, "t face u v", or "miss"
 *   points  one point a line, "x y z"
 *   occlusion / counts / inside  one integer a line
 * Numbers are written with 9 significant digits, so text round-trips exactly.
 *
 * Writers create the file under a temporary name in the same directory and
 * rename it into place, so a failed write never leaves a partial file.
 * All functions are safe to call from several threads on different files.
 */
#ifndef POLYHIT_RAYS_H
#define POLYHIT_RAYS_H

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One record of a hit file. Layout frozen: 16 bytes. */
typedef struct ph_hit_record {
    float    t;    /* ray parameter of the closest hit; +INFINITY on a miss */
    uint32_t face; /* 0-based face index in the mesh file's own order; PH_FACE_NONE on a miss */
    float    u;    /* triangles: barycentric weight of vertex 1 (as Embree); see docs/formats.md */
    float    v;    /* triangles: barycentric weight of vertex 2 */
} ph_hit_record;

#define PH_FACE_NONE 0xFFFFFFFFu

/* Which form a file uses. */
typedef enum ph_file_form {
    PH_FORM_AUTO = 0, /* text if the name ends in ".txt", else binary */
    PH_FORM_BINARY,   /* the fixed-size little-endian records */
    PH_FORM_TEXT      /* one record a line */
} ph_file_form;

/* The form PH_FORM_AUTO picks for a file name (NULL: binary). */
PH_API ph_file_form ph_file_form_for_name(const char *name);

/* Parses rays from memory. On success *rays (allocated with `alloc`, which may
 * be NULL for malloc; free with ph_array_free) holds *count rays. A binary
 * buffer whose size is not a multiple of 32 is a PH_ERROR_PARSE naming the byte
 * offset of the incomplete record; a text line that is not 6 or 8 numbers is a
 * PH_ERROR_PARSE naming the line. `name` (may be NULL) goes into error
 * messages. Rays are not validated: NaN directions and the like are data
 * (queries treat them as misses). form must not be PH_FORM_AUTO unless name
 * decides it. */
PH_API ph_status ph_rays_parse(const void *data, size_t size, ph_file_form form, const char *name,
                               const ph_allocator *alloc, ph_ray **rays, size_t *count,
                               ph_error *err);

/* Reads a ray file (form from the name, PH_FORM_AUTO). Errors name the path:
 * PH_ERROR_INVALID_ARGUMENT (NULL path, rays or count), PH_ERROR_IO (cannot
 * open or read, a directory), PH_ERROR_LIMIT (larger than 1 TiB), those of
 * ph_rays_parse. Ownership of *rays as for ph_rays_parse. */
PH_API ph_status ph_rays_read_file(const char *path, const ph_allocator *alloc, ph_ray **rays,
                                   size_t *count, ph_error *err);

/* Writes rays; the form follows the name. rays may be NULL only when count is
 * 0 (an empty file); a NULL or empty path, or NULL rays with a non-zero count,
 * is PH_ERROR_INVALID_ARGUMENT. The file is written under a temporary name and
 * renamed into place: on a failure (PH_ERROR_IO, naming the path) no file of
 * that name is created or changed.
 * The caller keeps ownership of rays. */
PH_API ph_status ph_rays_write_file(const char *path, const ph_ray *rays, size_t count,
                                    ph_error *err);

/* Parses / reads / writes hit files, with the NULL rules, ownership and errors
 * of the ray functions above (16-byte records). */
PH_API ph_status ph_hits_parse(const void *data, size_t size, ph_file_form form, const char *name,
                               const ph_allocator *alloc, ph_hit_record **hits, size_t *count,
                               ph_error *err);
PH_API ph_status ph_hits_read_file(const char *path, const ph_allocator *alloc,
                                   ph_hit_record **hits, size_t *count, ph_error *err);
PH_API ph_status ph_hits_write_file(const char *path, const ph_hit_record *hits, size_t count,
                                    ph_error *err);

/* Parses points from memory, as ph_rays_parse: a binary buffer whose size is
 * not a multiple of 12 is a PH_ERROR_PARSE naming the byte offset of the
 * incomplete point; a text line that is not 3 numbers is a PH_ERROR_PARSE
 * naming the line. On success *points (allocated with `alloc`, NULL for
 * malloc; free with ph_array_free, count * 12 bytes) holds *count points; no
 * points is NULL and 0. Non-finite coordinates are data (containment answers
 * 0 for them). */
PH_API ph_status ph_points_parse(const void *data, size_t size, ph_file_form form,
                                 const char *name, const ph_allocator *alloc, ph_vec3 **points,
                                 size_t *count, ph_error *err);

/* Reads a points file (form from the name, PH_FORM_AUTO). Errors name the path. */
PH_API ph_status ph_points_read_file(const char *path, const ph_allocator *alloc,
                                     ph_vec3 **points, size_t *count, ph_error *err);

/* Writes points; the form follows the name. NULL rules and errors as
 * ph_rays_write_file. */
PH_API ph_status ph_points_write_file(const char *path, const ph_vec3 *points, size_t count,
                                      ph_error *err);

/* Writes one byte a record (occlusion or inside, 0 or 1) or one uint32 a ray
 * (counts; little-endian); text (one integer a line) when the name ends in
 * ".txt". NULL rules and errors as ph_rays_write_file. */
PH_API ph_status ph_bytes_write_file(const char *path, const uint8_t *values, size_t count,
                                     ph_error *err);
PH_API ph_status ph_counts_write_file(const char *path, const uint32_t *values, size_t count,
                                      ph_error *err);

/* Frees an array returned by a polyhit reader with the same allocator (may be
 * NULL). `bytes` is the array's size (count * element size); ptr may be NULL. */
PH_API void ph_array_free(const ph_allocator *alloc, void *ptr, size_t bytes);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_RAYS_H */
