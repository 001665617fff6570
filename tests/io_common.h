/*
 * io_common.h - what the loader tests share: a counting allocator that can fail
 * its k-th call and checks that every free names the size that was allocated,
 * the allocation-failure sweep, and short functions for messages and memory input.
 */
#ifndef PH_TEST_IO_COMMON_H
#define PH_TEST_IO_COMMON_H

#include "test.h"

#include <polyhit/polyhit.h>

typedef struct counting_alloc {
    long   calls;      /* alloc and realloc calls so far */
    long   fail_at;    /* the call that returns NULL (1-based); 0: never */
    long   live;       /* blocks allocated and not freed */
    long   live_bytes; /* their sizes, as the library states them */
    long   bad_sizes;  /* frees or reallocs whose stated size differs from the allocated one */
} counting_alloc;

/* Each block carries its size in front, so that the sizes the library passes
 * back can be checked. */
#define CA_HEADER 16

static inline void *ca_alloc(void *user, size_t size)
{
    counting_alloc *c = user;
    if (++c->calls == c->fail_at)
        return NULL;
    unsigned char *p = malloc(size + CA_HEADER);
    if (!p)
        return NULL;
    memcpy(p, &size, sizeof size);
    c->live++;
    c->live_bytes += (long)size;
    return p + CA_HEADER;
}

static inline void ca_free(void *user, void *ptr, size_t size)
{
    counting_alloc *c = user;
    if (!ptr)
        return;
    unsigned char *p = (unsigned char *)ptr - CA_HEADER;
    size_t real;
    memcpy(&real, p, sizeof real);
    /* A zero-sized request is rounded up to 1 byte by the library. */
    if (real != size && !(size == 0 && real == 1))
        c->bad_sizes++;
    c->live--;
    c->live_bytes -= (long)real;
    free(p);
}

static inline void *ca_realloc(void *user, void *ptr, size_t old_size, size_t new_size)
{
    counting_alloc *c = user;
    if (++c->calls == c->fail_at)
        return NULL;
    if (!ptr) {
        c->calls--;
        return ca_alloc(user, new_size);
    }
    unsigned char *p = (unsigned char *)ptr - CA_HEADER;
    size_t real;
    memcpy(&real, p, sizeof real);
    if (real != old_size)
        c->bad_sizes++;
    unsigned char *q = realloc(p, new_size + CA_HEADER);
    if (!q)
        return NULL;
    memcpy(q, &new_size, sizeof new_size);
    c->live_bytes += (long)new_size - (long)real;
    return q + CA_HEADER;
}

static inline ph_allocator ca_hooks(counting_alloc *c, int with_realloc)
{
    ph_allocator a;
    a.alloc_fn = ca_alloc;
    a.realloc_fn = with_realloc ? ca_realloc : NULL;
    a.free_fn = ca_free;
    a.user = c;
    return a;
}

static inline int mesh_is_zero(const ph_mesh *m)
{
    static const ph_mesh zero;
    return memcmp(m, &zero, sizeof zero) == 0;
}

typedef ph_status (*loader_fn)(const void *, size_t, const ph_mesh_load_options *, ph_mesh *,
                               ph_error *);

/* Fails the 1st, 2nd, ... allocation in turn (with and without a realloc hook)
 * until the load succeeds: every failure must be a clean PH_ERROR_OUT_OF_MEMORY
 * with a zeroed mesh and nothing left allocated, and the final success must
 * free exactly what it allocated. Returns the number of failure points seen. */
static inline long alloc_sweep(loader_fn load, const void *data, size_t size,
                        const ph_mesh_load_options *base)
{
    long points = 0;
    for (int with_realloc = 0; with_realloc < 2; with_realloc++) {
        for (long k = 1; k < 100000; k++) {
            counting_alloc c = { 0, k, 0, 0, 0 };
            ph_mesh_load_options opt;
            if (base)
                opt = *base;
            else
                memset(&opt, 0, sizeof opt);
            opt.allocator = ca_hooks(&c, with_realloc);
            ph_mesh m;
            ph_error err = { 0 };
            ph_status st = load(data, size, &opt, &m, &err);
            if (st == PH_OK) {
                CHECK(c.calls < k); /* it succeeded because no call failed */
                CHECK_EQ_INT(ph_mesh_validate(&m, NULL), PH_OK);
                ph_mesh_destroy(&m);
                CHECK_EQ_INT(c.live, 0);
                CHECK_EQ_INT(c.live_bytes, 0);
                CHECK_EQ_INT(c.bad_sizes, 0);
                break;
            }
            points++;
            CHECK_EQ_INT(st, PH_ERROR_OUT_OF_MEMORY);
            CHECK_EQ_INT(err.status, PH_ERROR_OUT_OF_MEMORY);
            CHECK(mesh_is_zero(&m));
            CHECK_EQ_INT(c.live, 0);
            CHECK_EQ_INT(c.bad_sizes, 0);
            if (st != PH_ERROR_OUT_OF_MEMORY || c.live != 0)
                break; /* one report is enough */
        }
    }
    return points;
}

/* Loads a NUL-terminated text with a file name for the messages. */
static inline ph_status load_text(loader_fn load, const char *text, const char *name, ph_mesh *m,
                           ph_error *err)
{
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.file_name = name;
    memset(err, 0, sizeof *err);
    return load(text, strlen(text), &opt, m, err);
}

/* Expects the text to fail with status st and a formatted message containing
 * `want` (e.g. "t.obj:3: face index 9 out of range"); the mesh must be zeroed. */
static inline void expect_error(loader_fn load, const char *text, ph_status st, const char *want)
{
    ph_mesh m;
    ph_error err;
    char buf[600];
    ph_status got = load_text(load, text, "t.in", &m, &err);
    CHECK_EQ_INT(got, st);
    CHECK_EQ_INT(err.status, st);
    CHECK(mesh_is_zero(&m));
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf), want);
    if (got == PH_OK)
        ph_mesh_destroy(&m);
}

#define FACE_DEGREE(m, f) ((long)((m).face_offsets[(f) + 1] - (m).face_offsets[(f)]))

#endif /* PH_TEST_IO_COMMON_H */
