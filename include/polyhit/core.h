/*
 * polyhit/core.h - the types every part of polyhit shares: vectors, rays, boxes,
 * status codes, the error record and the allocator hooks.
 *
 * Conventions used throughout polyhit:
 *   - Coordinates are 32-bit floats. Counts and sizes are size_t.
 *   - A ray is r(t) = org + t * dir for t in the closed interval [tmin, tmax].
 *   - A plane is the set of points x with <n, x> = dist (note the sign: some texts
 *     write <n, x> + d = 0, which is the same plane with d = -dist).
 *   - A fallible call returns a ph_status and writes its results through pointers.
 *     It also takes an optional ph_error (may be NULL) that receives the details.
 *   - No function in the library prints, and the library keeps no mutable global
 *     state apart from the once-resolved choice of SIMD kernels.
 */
#ifndef POLYHIT_CORE_H
#define POLYHIT_CORE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* PH_API marks the functions the shared library exports; everything else is hidden. */
#if defined(PH_STATIC)
#  define PH_API
#elif defined(_WIN32)
#  if defined(PH_BUILDING_LIBRARY)
#    define PH_API __declspec(dllexport)
#  else
#    define PH_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__)
#  define PH_API __attribute__((visibility("default")))
#else
#  define PH_API
#endif

#define PH_VERSION_MAJOR 0
#define PH_VERSION_MINOR 1
#define PH_VERSION_PATCH 0

/* The library's version as "MAJOR.MINOR.PATCH". The string is static. */
PH_API const char *ph_version_string(void);

/* Returns to the system the memory the library keeps for reuse. With the
 * default allocator (no hooks) on Linux, the arrays of 256 KiB or more of a
 * scene and of its commit are mappings of their own, and freed ones of up to
 * 8 MiB are kept, up to 32 MiB in all, for the next commit (memory that has
 * been written costs no page faults; docs/scene.md). Safe to call at any time
 * from any thread; the library works the same after it. */
PH_API void ph_release_cached_memory(void);

/* ---------------------------------------------------------------- vectors */

/* A point or direction in 3D. Layout frozen: three packed floats, 12 bytes. */
typedef struct ph_vec3 {
    float x; /* first coordinate */
    float y; /* second coordinate */
    float z; /* third coordinate */
} ph_vec3;

/* A point in 2D (used after projecting a polygon onto a coordinate plane). */
typedef struct ph_vec2 {
    float x; /* first coordinate */
    float y; /* second coordinate */
} ph_vec2;

/* ------------------------------------------------------------------- rays */

/* A ray r(t) = org + t * dir, restricted to the closed interval tmin <= t <= tmax.
 * Layout frozen: 32 bytes, identical to one record of polyhit's binary ray file. */
typedef struct ph_ray {
    ph_vec3 org;  /* origin p0 */
    float   tmin; /* start of the interval; 0 means "not behind the origin" */
    ph_vec3 dir;  /* direction d; need not be normalised; t is measured in units of |d| */
    float   tmax; /* end of the interval; INFINITY for an unbounded ray */
} ph_ray;

/* An axis-aligned box. An empty box has lo > hi in some coordinate. 24 bytes. */
typedef struct ph_aabb {
    ph_vec3 lo; /* minimum corner */
    ph_vec3 hi; /* maximum corner */
} ph_aabb;

/* ------------------------------------------------------------------ errors */

typedef enum ph_status {
    PH_OK = 0,                    /* success */
    PH_ERROR_INVALID_ARGUMENT,    /* a NULL pointer, a count out of range, a bad option */
    PH_ERROR_OUT_OF_MEMORY,       /* an allocation failed; nothing was leaked */
    PH_ERROR_IO,                  /* a file could not be opened, read or written */
    PH_ERROR_PARSE,               /* malformed input; the error record says where */
    PH_ERROR_LIMIT,               /* input exceeds a documented limit (counts, sizes) */
    PH_ERROR_DEGENERATE,          /* the geometry cannot be used (zero area, NaN, ...) */
    PH_ERROR_UNSUPPORTED,         /* a valid input variant polyhit does not handle */
    PH_ERROR_STATE                /* the object is in the wrong state for the call */
} ph_status;

#define PH_ERROR_MESSAGE_SIZE 256
#define PH_ERROR_FILE_SIZE 256

/* Details of a failure. Zero-initialise it, pass its address, read it after a
 * failed call. A successful call leaves it untouched. */
typedef struct ph_error {
    ph_status status;                     /* same value the call returned */
    char      file[PH_ERROR_FILE_SIZE];   /* file name, or "" for memory input */
    size_t    line;                       /* 1-based line in a text file; 0 if none */
    size_t    column;                     /* 1-based column; 0 if unknown */
    uint64_t  offset;                     /* byte offset in the input (binary formats) */
    bool      has_offset;                 /* offset is meaningful (byte 0 included) */
    char      message[PH_ERROR_MESSAGE_SIZE]; /* one line, no trailing newline */
} ph_error;

/* A short static name for a status, such as "parse error". Never NULL. */
PH_API const char *ph_status_string(ph_status status);

/* Formats an error record as one line, e.g. "bunny.obj:812: face index 57 out of
 * range (40 vertices)", or "mesh.stl: byte 84: ..." for binary input (has_offset),
 * into buf (always NUL-terminated when size > 0). Returns buf. err may be NULL
 * ("no error"). */
PH_API char *ph_error_format(const ph_error *err, char *buf, size_t size);

/* -------------------------------------------------------------- allocation */

/* Allocator hooks. Zero-initialised hooks (all NULL) mean malloc/realloc/free,
 * except that on Linux a scene's arrays of 4 MiB or more (its BVH's nodes and
 * blocks, and the commit's temporary arrays) are then memory mappings of their
 * own (mmap), on 2 MiB boundaries and advised for transparent huge pages, so
 * that a large scene's structure does not land on pages already faulted in
 * small and a large commit takes one page fault per 2 MiB instead of per 4 KiB.
 * With alloc_fn set, every byte comes from the hooks.
 * When alloc_fn is set, free_fn must be set too (calls taking hooks return
 * PH_ERROR_INVALID_ARGUMENT otherwise); realloc_fn may be NULL, then polyhit
 * uses alloc_fn + copy + free_fn.
 * The hooks are called from the thread that calls polyhit; for batch queries
 * no allocation happens on worker threads. */
typedef struct ph_allocator {
    void *(*alloc_fn)(void *user, size_t size);                 /* may return NULL */
    void *(*realloc_fn)(void *user, void *ptr, size_t old_size, size_t new_size);
    void  (*free_fn)(void *user, void *ptr, size_t size);       /* ptr may be NULL */
    void  *user;                                                /* passed back to the hooks */
} ph_allocator;

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_CORE_H */
