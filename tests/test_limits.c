/*
 * test_limits.c - documented maxima (docs/reliability.md, "Limits") and the
 * allocation-failure sweeps the per-area tests do not already make:
 *   - a file claiming 2^40 vertices or faces (OFF, PLY; binary STL's count is
 *     32-bit, so it claims 2^32 - 1) fails at once with PH_ERROR_LIMIT or
 *     PH_ERROR_PARSE and a message naming the count, before allocating
 *     anything for the claim (only a few small setup blocks);
 *   - ph_mesh_analyze, ph_mesh_subdivide_midpoint and ph_mesh_load_file fail
 *     cleanly at every allocation (no leak, the right status, usable after).
 */
#include "io_common.h"

#include <stdint.h>

/* An allocator that remembers its largest request. */
typedef struct peak_alloc { size_t calls, largest; } peak_alloc;

static void *pa_alloc(void *user, size_t size)
{
    peak_alloc *p = user;
    p->calls++;
    if (size > p->largest)
        p->largest = size;
    return malloc(size);
}

static void *pa_realloc(void *user, void *ptr, size_t old_size, size_t new_size)
{
    (void)old_size;
    peak_alloc *p = user;
    p->calls++;
    if (new_size > p->largest)
        p->largest = new_size;
    return realloc(ptr, new_size);
}

static void pa_free(void *user, void *ptr, size_t size)
{
    (void)user;
    (void)size;
    free(ptr);
}

/* The claim is refused before anything is allocated for it: the loader's few
 * setup blocks stay below PH_TEST_SETUP_BYTES however large the claim. */
#define PH_TEST_SETUP_BYTES 4096

static void expect_fast_failure(loader_fn load, const void *data, size_t size, const char *name,
                                const char *want)
{
    peak_alloc c = { 0, 0 };
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.allocator.alloc_fn = pa_alloc;
    opt.allocator.realloc_fn = pa_realloc;
    opt.allocator.free_fn = pa_free;
    opt.allocator.user = &c;
    opt.file_name = name;
    ph_mesh m;
    ph_error err = { 0 };
    const ph_status st = load(data, size, &opt, &m, &err);
    CHECK(st == PH_ERROR_LIMIT || st == PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(err.message, want);
    CHECK(c.largest <= PH_TEST_SETUP_BYTES);
    CHECK(c.calls <= 8);
    CHECK(mesh_is_zero(&m));
}

static void test_huge_claims(void)
{
    const char *off_v = "OFF\n1099511627776 1 0\n0 0 0\n";
    expect_fast_failure(ph_mesh_load_off_memory, off_v, strlen(off_v), "v.off", "1099511627776");
    const char *off_f = "OFF\n3 1099511627776 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    expect_fast_failure(ph_mesh_load_off_memory, off_f, strlen(off_f), "f.off", "1099511627776");
    /* Within the index limit but far beyond what the bytes can hold. */
    const char *off_s = "OFF\n4000000000 4000000000 0\n0 0 0\n";
    expect_fast_failure(ph_mesh_load_off_memory, off_s, strlen(off_s), "s.off", "4000000000");
    const char *ply_f =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1099511627776\n"
        "property list uchar int vertex_indices\nend_header\n"
        "000000000000000000000000000000000000"; /* 36 bytes: the three vertices */
    expect_fast_failure(ph_mesh_load_ply_memory, ply_f, strlen(ply_f), "f.ply", "1099511627776");
    const char *ply_a =
        "ply\nformat ascii 1.0\nelement vertex 1099511627776\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n0 0 0\n";
    expect_fast_failure(ph_mesh_load_ply_memory, ply_a, strlen(ply_a), "a.ply", "1099511627776");
    /* A binary STL whose 32-bit count claims 2^32 - 1 triangles, with one present. */
    unsigned char stl[84 + 50];
    memset(stl, 0, sizeof stl);
    memcpy(stl, "binary", 6);
    stl[80] = stl[81] = stl[82] = stl[83] = 0xFF;
    expect_fast_failure(ph_mesh_load_stl_memory, stl, sizeof stl, "h.stl", "4294967295");
    /* Detection and dispatch fail just as fast. */
    expect_fast_failure(ph_mesh_load_memory, off_f, strlen(off_f), "f.off", "1099511627776");
}

/* A face degree beyond PH_MESH_MAX_FACE_DEGREE is PH_ERROR_LIMIT naming the degree. */
static void test_face_degree_limit(void)
{
    const size_t n = PH_MESH_MAX_FACE_DEGREE + 1;
    char *buf = malloc(64 + n * 12);
    size_t len = (size_t)sprintf(buf, "v 0 0 0\nf");
    for (size_t i = 0; i < n; i++)
        len += (size_t)sprintf(buf + len, " 1");
    buf[len++] = '\n';
    ph_mesh m;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_load_obj_memory(buf, len, NULL, &m, &err), PH_ERROR_LIMIT);
    CHECK_STR_CONTAINS(err.message, "65535");
    CHECK_EQ_INT(err.line, 2);
    free(buf);
}

/* Fails each allocation of f in turn until it succeeds; every failure is clean. */
typedef ph_status (*mesh_op)(const ph_mesh *in, ph_mesh *out, ph_error *err);

static ph_status op_analyze(const ph_mesh *in, ph_mesh *out, ph_error *err)
{
    ph_mesh_report rep;
    memset(out, 0, sizeof *out);
    return ph_mesh_analyze(in, 1e-4f, &rep, err);
}

static ph_status op_subdivide(const ph_mesh *in, ph_mesh *out, ph_error *err)
{
    return ph_mesh_subdivide_midpoint(in, 2, out, err);
}

static long sweep_op(mesh_op op, const char *path)
{
    long points = 0;
    for (long k = 1; k < 100000; k++) {
        counting_alloc c = { 0, 0, 0, 0, 0 };
        ph_mesh_load_options opt;
        memset(&opt, 0, sizeof opt);
        opt.allocator = ca_hooks(&c, 1);
        ph_mesh in;
        CHECK_EQ_INT(ph_mesh_load_file(path, &opt, &in, NULL), PH_OK);
        const long before = c.live;
        c.calls = 0;
        c.fail_at = k;
        ph_mesh out;
        ph_error err = { 0 };
        const ph_status st = op(&in, &out, &err);
        if (st == PH_OK) {
            ph_mesh_destroy(&out);
            CHECK_EQ_INT(c.live, before);
            ph_mesh_destroy(&in);
            CHECK_EQ_INT(c.live, 0);
            CHECK_EQ_INT(c.bad_sizes, 0);
            break;
        }
        points++;
        CHECK_EQ_INT(st, PH_ERROR_OUT_OF_MEMORY);
        CHECK(mesh_is_zero(&out));
        CHECK_EQ_INT(c.live, before); /* nothing of the failed call is left */
        /* Usable afterwards: the same call without failures succeeds. */
        c.fail_at = 0;
        CHECK_EQ_INT(op(&in, &out, NULL), PH_OK);
        ph_mesh_destroy(&out);
        ph_mesh_destroy(&in);
        CHECK_EQ_INT(c.live, 0);
        CHECK_EQ_INT(c.bad_sizes, 0);
        if (c.live != 0)
            break;
    }
    return points;
}

static void test_alloc_sweep_mesh_ops(void)
{
    CHECK(sweep_op(op_analyze, PH_TEST_DATA_DIR "/cube.obj") >= 1);
    CHECK(sweep_op(op_subdivide, PH_TEST_DATA_DIR "/hexquad.off") >= 2);
}

/* ph_mesh_load_file (the whole-file read, the OBJ's material library) fails
 * cleanly at every allocation. */
static void test_alloc_sweep_load_file(void)
{
    const char *files[] = { PH_TEST_DATA_DIR "/cube.obj", PH_TEST_DATA_DIR "/cube_le.ply",
                            PH_TEST_DATA_DIR "/tetra_binary.stl" };
    for (int i = 0; i < 3; i++) {
        long points = 0;
        for (long k = 1; k < 100000; k++) {
            counting_alloc c = { 0, k, 0, 0, 0 };
            ph_mesh_load_options opt;
            memset(&opt, 0, sizeof opt);
            opt.allocator = ca_hooks(&c, i == 1);
            ph_mesh m;
            ph_error err = { 0 };
            const ph_status st = ph_mesh_load_file(files[i], &opt, &m, &err);
            if (st == PH_OK) {
                ph_mesh_destroy(&m);
                CHECK_EQ_INT(c.live, 0);
                CHECK_EQ_INT(c.bad_sizes, 0);
                break;
            }
            points++;
            CHECK_EQ_INT(st, PH_ERROR_OUT_OF_MEMORY);
            CHECK_EQ_INT(c.live, 0);
            CHECK_EQ_INT(c.bad_sizes, 0);
            CHECK(mesh_is_zero(&m));
        }
        CHECK(points >= 2);
    }
}

int main(void)
{
    RUN(test_huge_claims);
    RUN(test_face_degree_limit);
    RUN(test_alloc_sweep_mesh_ops);
    RUN(test_alloc_sweep_load_file);
    return test_report();
}
