/*
 * core.c - version, status names, error records and the allocation helpers that
 * every other part of polyhit goes through (one overflow-checked place for every
 * count * size, as cgltf's cgltf_calloc does for its loader).
 */
#include "core/internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The layouts the binary file formats and SIMD kernels rely on. */
_Static_assert(sizeof(ph_vec3) == 12, "ph_vec3 is three packed floats");
_Static_assert(sizeof(ph_ray) == 32, "ph_ray matches one ray-file record");
_Static_assert(offsetof(ph_ray, tmin) == 12 && offsetof(ph_ray, dir) == 16 &&
               offsetof(ph_ray, tmax) == 28, "ph_ray field offsets");
_Static_assert(sizeof(ph_aabb) == 24, "ph_aabb is two vec3");

const char *ph_version_string(void)
{
    return "0.1.0";
}

const char *ph_status_string(ph_status status)
{
    switch (status) {
    case PH_OK: return "ok";
    case PH_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case PH_ERROR_OUT_OF_MEMORY: return "out of memory";
    case PH_ERROR_IO: return "i/o error";
    case PH_ERROR_PARSE: return "parse error";
    case PH_ERROR_LIMIT: return "limit exceeded";
    case PH_ERROR_DEGENERATE: return "degenerate geometry";
    case PH_ERROR_UNSUPPORTED: return "unsupported";
    case PH_ERROR_STATE: return "wrong state";
    }
    return "unknown status";
}

char *ph_error_format(const ph_error *err, char *buf, size_t size)
{
    if (!buf || size == 0)
        return buf;
    if (!err || err->status == PH_OK) {
        snprintf(buf, size, "no error");
        return buf;
    }
    const char *msg = err->message[0] ? err->message : ph_status_string(err->status);
    if (err->file[0] && err->line)
        snprintf(buf, size, "%s:%zu: %s", err->file, err->line, msg);
    else if (err->file[0] && err->has_offset)
        snprintf(buf, size, "%s: byte %llu: %s", err->file, (unsigned long long)err->offset, msg);
    else if (err->file[0])
        snprintf(buf, size, "%s: %s", err->file, msg);
    else if (err->line)
        snprintf(buf, size, "line %zu: %s", err->line, msg);
    else if (err->has_offset)
        snprintf(buf, size, "byte %llu: %s", (unsigned long long)err->offset, msg);
    else
        snprintf(buf, size, "%s", msg);
    return buf;
}

static void error_message(ph_error *err, ph_status status, const char *fmt, va_list ap)
    PH_PRINTF(3, 0);

static void error_message(ph_error *err, ph_status status, const char *fmt, va_list ap)
{
    err->status = status;
    vsnprintf(err->message, sizeof err->message, fmt, ap);
}

ph_status ph__error_set(ph_error *err, ph_status status, const char *fmt, ...)
{
    if (!err)
        return status;
    va_list ap;
    va_start(ap, fmt);
    error_message(err, status, fmt, ap);
    va_end(ap);
    ph__error_where(err, "", 0, 0, PH__NO_OFFSET);
    return status;
}

ph_status ph__error_at(ph_error *err, ph_status status, const char *file, size_t line,
                       size_t column, uint64_t offset, const char *fmt, ...)
{
    if (!err)
        return status;
    va_list ap;
    va_start(ap, fmt);
    error_message(err, status, fmt, ap);
    va_end(ap);
    ph__error_where(err, file ? file : "", line, column, offset);
    return status;
}

void ph__error_where(ph_error *err, const char *file, size_t line, size_t column, uint64_t offset)
{
    if (!err)
        return;
    if (file) {
        size_t len = strlen(file);
        if (len >= sizeof err->file) /* keep the tail: the file name matters most */
            file += len - (sizeof err->file - 1);
        memmove(err->file, file, strlen(file) + 1);
    }
    err->line = line;
    err->column = column;
    err->has_offset = offset != PH__NO_OFFSET;
    err->offset = err->has_offset ? offset : 0;
}

/* ------------------------------------------------------------ allocation */

bool ph__mul_size(size_t a, size_t b, size_t *out)
{
    if (b != 0 && a > SIZE_MAX / b)
        return false;
    *out = a * b;
    return true;
}

bool ph__add_size(size_t a, size_t b, size_t *out)
{
    if (a > SIZE_MAX - b)
        return false;
    *out = a + b;
    return true;
}

void *ph__alloc(const ph_allocator *a, size_t size)
{
    if (size == 0)
        size = 1;
    if (a && a->alloc_fn)
        return a->alloc_fn(a->user, size);
    return malloc(size);
}

void *ph__alloc_array(const ph_allocator *a, size_t count, size_t size)
{
    size_t bytes;
    if (!ph__mul_size(count, size, &bytes))
        return NULL;
    return ph__alloc(a, bytes);
}

void *ph__calloc_array(const ph_allocator *a, size_t count, size_t size)
{
    size_t bytes;
    if (!ph__mul_size(count, size, &bytes))
        return NULL;
    void *p = ph__alloc(a, bytes);
    if (p)
        memset(p, 0, bytes);
    return p;
}

void *ph__realloc(const ph_allocator *a, void *ptr, size_t old_size, size_t new_size)
{
    if (new_size == 0)
        new_size = 1;
    if (!a || (!a->alloc_fn && !a->realloc_fn))
        return realloc(ptr, new_size);
    if (a->realloc_fn)
        return a->realloc_fn(a->user, ptr, old_size, new_size);
    void *p = a->alloc_fn(a->user, new_size);
    if (!p)
        return NULL;
    if (ptr) {
        memcpy(p, ptr, old_size < new_size ? old_size : new_size);
        ph__free(a, ptr, old_size);
    }
    return p;
}

void *ph__realloc_array(const ph_allocator *a, void *ptr, size_t old_count, size_t new_count,
                        size_t size)
{
    size_t new_bytes;
    if (!ph__mul_size(new_count, size, &new_bytes))
        return NULL;
    return ph__realloc(a, ptr, old_count * size, new_bytes);
}

void ph__free(const ph_allocator *a, void *ptr, size_t size)
{
    if (!ptr)
        return;
    if (a && a->free_fn)
        a->free_fn(a->user, ptr, size);
    else
        free(ptr);
}
