/*
 * core/internal.h - helpers shared by the library's sources. Not installed.
 * All of these are hidden symbols (-fvisibility=hidden): the double underscore
 * marks them as internal.
 */
#ifndef PH_CORE_INTERNAL_H
#define PH_CORE_INTERNAL_H

#include "polyhit/core.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#if defined(__GNUC__)
#  define PH_PRINTF(f, a) __attribute__((format(printf, f, a)))
#  define PH_LIKELY(x) __builtin_expect(!!(x), 1)
#  define PH_UNLIKELY(x) __builtin_expect(!!(x), 0)
#else
#  define PH_PRINTF(f, a)
#  define PH_LIKELY(x) (x)
#  define PH_UNLIKELY(x) (x)
#endif

/* "No byte offset" for ph__error_at and ph__error_where. */
#define PH__NO_OFFSET UINT64_MAX

/* Sets err->status and err->message (printf-style) when err is not NULL and
 * clears the location (file, line, column, offset), so that a reused record
 * never shows a stale place. Returns status, so that `return ph__error_set(err,
 * ...)` reads naturally. */
ph_status ph__error_set(ph_error *err, ph_status status, const char *fmt, ...) PH_PRINTF(3, 4);

/* ph__error_set with a location: file (NULL or "" for none), 1-based line and
 * column (0 if none), byte offset (PH__NO_OFFSET if none; 0 is a real offset). */
ph_status ph__error_at(ph_error *err, ph_status status, const char *file, size_t line,
                       size_t column, uint64_t offset, const char *fmt, ...) PH_PRINTF(7, 8);

/* Adds a location to an error already set (call it after ph__error_set, which
 * clears the location): arguments as ph__error_at; file NULL keeps the file.
 * No-op when err is NULL. */
void ph__error_where(ph_error *err, const char *file, size_t line, size_t column, uint64_t offset);

/* Overflow-checked size arithmetic: false (and *out untouched) on overflow. */
bool ph__mul_size(size_t a, size_t b, size_t *out);
bool ph__add_size(size_t a, size_t b, size_t *out);

/* Allocation through the optional hooks (a may be NULL: malloc and friends).
 * The _array forms check count * size for overflow and return NULL on it. */
void *ph__alloc(const ph_allocator *a, size_t size);
void *ph__alloc_array(const ph_allocator *a, size_t count, size_t size);
void *ph__calloc_array(const ph_allocator *a, size_t count, size_t size);
void *ph__realloc(const ph_allocator *a, void *ptr, size_t old_size, size_t new_size);
void *ph__realloc_array(const ph_allocator *a, void *ptr, size_t old_count, size_t new_count,
                        size_t size);
void  ph__free(const ph_allocator *a, void *ptr, size_t size);

/* A large array that rays read at random or that a build writes once through
 * (huge_pages.c): from the allocator (advised for huge pages, a hint), or,
 * with the default one on Linux and 256 KiB or more, a mapping of its own,
 * a kept one when one fits; from 4 MiB on on a 2 MiB boundary and advised for
 * huge pages before its first write. */
typedef struct ph_region {
    void  *mem;    /* the allocation or mapping; NULL: none */
    size_t bytes;  /* its size */
    bool   mapped; /* a mapping of its own (else the allocator's block) */
} ph_region;

/* count * size bytes starting on an `align` boundary (a power of two, at most
 * 2 MiB), recorded in *r (zeroed first). NULL on overflow or failure. */
void *ph__region_alloc(const ph_allocator *a, size_t count, size_t size, size_t align, ph_region *r);

/* Frees region r (none: nothing) and zeroes it; a mapping is kept for reuse
 * while the cache has room. */
void ph__region_free(const ph_allocator *a, ph_region *r);

/* The bytes of the mappings kept for reuse (for the tests). */
size_t ph__region_cache_bytes(void);

#endif /* PH_CORE_INTERNAL_H */
