/*
 * test_scene_api.c - the scene's contract: option and mesh validation with
 * messages that name mesh, face and corner; degenerate faces counted and
 * harmless; hostile rays miss; batches and builds identical for any thread
 * count; n-gon fan weights that rebuild the hit point; allocation failure at
 * every allocation of create / add / commit is a clean, leak-free error after
 * which the scene still works; a shared mesh answers as a copied one and is
 * not read after the commit.
 */
#include "scene_meshes.h"

static ph_mesh mesh_of(size_t nv, float *pos, size_t nf, uint32_t *off, uint32_t *idx)
{
    ph_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = nv;
    m.positions = pos;
    m.face_count = nf;
    m.face_offsets = off;
    m.corner_count = nf ? off[nf] : 0;
    m.corner_vertex = idx;
    return m;
}

/* A default scene of mesh m, committed. */
static ph_scene *committed_scene(const ph_mesh *m)
{
    ph_scene *s = NULL;
    CHECK_EQ_INT(ph_scene_create(NULL, &s, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh(s, m, NULL, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(s, NULL), PH_OK);
    return s;
}

static void *bad_alloc(void *user, size_t size) { (void)user; (void)size; return NULL; }

/* Bad options and bad meshes fail with the status and message the header
 * promises, and leave the scene as it was. */
static void test_validation(void)
{
    ph_error err = { 0 };
    ph_scene *s = (ph_scene *)&err;
    CHECK_EQ_INT(ph_scene_create(NULL, NULL, &err), PH_ERROR_INVALID_ARGUMENT);
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.allocator.alloc_fn = bad_alloc;
    CHECK_EQ_INT(ph_scene_create(&opt, &s, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK(s == NULL);
    CHECK_STR_CONTAINS(err.message, "free_fn");
    memset(&opt, 0, sizeof opt);
    opt.rule = (ph_fill_rule)7;
    CHECK_EQ_INT(ph_scene_create(&opt, &s, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "fill rule 7");
    memset(&opt, 0, sizeof opt);
    opt.thread_count = -2;
    CHECK_EQ_INT(ph_scene_create(&opt, &s, &err), PH_ERROR_INVALID_ARGUMENT);
    memset(&opt, 0, sizeof opt);
    opt.quality = (ph_build_quality)9;
    CHECK_EQ_INT(ph_scene_create(&opt, &s, &err), PH_ERROR_INVALID_ARGUMENT);

    CHECK_EQ_INT(ph_scene_create(NULL, &s, &err), PH_OK);
    float pos[12] = { 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0 };
    uint32_t off[3] = { 0, 3, 6 };
    uint32_t idx[6] = { 0, 1, 2, 0, 2, 3 };
    ph_mesh good = mesh_of(4, pos, 2, off, idx);
    uint32_t id = 77;
    CHECK_EQ_INT(ph_scene_add_mesh(s, &good, &id, &err), PH_OK);
    CHECK_EQ_INT(id, 0);

    uint32_t bad_idx[6] = { 0, 1, 2, 0, 2, 9 };
    ph_mesh bad = mesh_of(4, pos, 2, off, bad_idx);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &bad, &id, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(err.status, PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "mesh 1: face 1 corner 2: vertex index 9 out of range (4 vertices)");

    uint32_t dec[3] = { 0, 4, 3 };
    bad = mesh_of(4, pos, 2, dec, idx);
    bad.corner_count = 6;
    CHECK_EQ_INT(ph_scene_add_mesh(s, &bad, NULL, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "mesh 1: face 1: offsets decrease (4, then 3)");

    uint32_t first[3] = { 1, 3, 6 };
    bad = mesh_of(4, pos, 2, first, idx);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &bad, NULL, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "face_offsets[0] is 1");

    bad = mesh_of(4, pos, 2, off, idx);
    bad.corner_count = 7;
    CHECK_EQ_INT(ph_scene_add_mesh(s, &bad, NULL, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "face_offsets[2] is 6 but corner_count is 7");

    bad = mesh_of(4, NULL, 2, off, idx);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &bad, NULL, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "positions is NULL");

    bad = mesh_of(4, pos, 2, off, NULL);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &bad, NULL, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_scene_add_mesh(NULL, &good, NULL, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_scene_add_mesh(s, NULL, NULL, &err), PH_ERROR_INVALID_ARGUMENT);

    /* A face of more corners than the documented limit. */
    const size_t big = (size_t)PH_MESH_MAX_FACE_DEGREE + 1;
    uint32_t *big_idx = calloc(big, sizeof(uint32_t));
    uint32_t big_off[2] = { 0, (uint32_t)big };
    bad = mesh_of(4, pos, 1, big_off, big_idx);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &bad, NULL, &err), PH_ERROR_LIMIT);
    CHECK_STR_CONTAINS(err.message, "mesh 1: face 0 has 65536 corners (limit 65535)");
    free(big_idx);

    /* The failures left the scene as it was: the next mesh is mesh 1. */
    CHECK_EQ_INT(ph_scene_add_mesh(s, &good, &id, &err), PH_OK);
    CHECK_EQ_INT(id, 1);
    ph_scene_stats st;
    CHECK_EQ_INT(ph_scene_get_stats(s, &st, &err), PH_ERROR_STATE);
    CHECK_EQ_INT(ph_scene_commit(s, &err), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(s, &err), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &good, &id, &err), PH_ERROR_STATE);
    CHECK_STR_CONTAINS(err.message, "committed");
    CHECK_EQ_INT(ph_scene_get_stats(s, &st, &err), PH_OK);
    CHECK_EQ_INT(st.mesh_count, 2);
    CHECK_EQ_INT(st.face_count, 4);
    CHECK_EQ_INT(st.triangle_count, 4);
    CHECK_EQ_INT(st.degenerate_count, 0);
    CHECK_EQ_INT(st.first_degenerate_mesh, PH_INDEX_NONE);
    CHECK(st.memory_bytes > 0);
    ph_scene_destroy(s);
    ph_scene_destroy(NULL);
}

/* Degenerate faces are skipped and counted, the first one is named, and
 * queries around them still find the good faces. */
static void test_degenerate_faces(void)
{
    const float nan = NAN, inf = INFINITY;
    float pos[] = {
        0, 0, 0,  1, 0, 0,  1, 1, 0,  0, 1, 0, /* 0-3: a unit square */
        2, 0, 0,  3, 0, 0,  4, 0, 0,           /* 4-6: collinear */
        nan, 0, 0,  0, inf, 0,                 /* 7, 8: non-finite */
        0, 0, 1,  1, 0, 1,  1, 1, 1            /* 9-11: a triangle at z = 1 */
    };
    uint32_t idx[] = { 0, 1, 2,  4, 5, 6,  0, 0, 1,  7, 1, 2,  8, 1, 2,  0, 1,  0, 1, 2, 3,  9, 10, 11 };
    uint32_t off[] = { 0, 3, 6, 9, 12, 15, 17, 17, 21, 24 };
    ph_mesh m = mesh_of(12, pos, 9, off, idx);
    ph_scene *s = committed_scene(&m);
    ph_scene_stats st;
    CHECK_EQ_INT(ph_scene_get_stats(s, &st, NULL), PH_OK);
    /* collinear, repeated vertex, NaN, inf, 2 corners, 0 corners */
    CHECK_EQ_INT(st.degenerate_count, 6);
    CHECK_EQ_INT(st.first_degenerate_mesh, 0);
    CHECK_EQ_INT(st.first_degenerate_face, 1);
    CHECK_EQ_INT(st.primitive_count, 3);
    CHECK_EQ_INT(st.triangle_count, 2);
    CHECK_EQ_INT(st.quad_count, 1);
    /* Down through the triangle at z = 1, then the square (faces 7 and 0 tie at
     * z = 0 over the lower triangle: both are reported). */
    ph_ray r = { { 0.7f, 0.2f, 2.0f }, 0.0f, { 0.0f, 0.0f, -1.0f }, INFINITY };
    ph_hit h;
    CHECK(ph_scene_intersect(s, &r, &h));
    CHECK_EQ_INT(h.face_id, 8);
    CHECK_NEAR(h.t, 1.0, 1e-6);
    ph_hit all[8];
    CHECK_EQ_INT(ph_scene_intersect_all(s, &r, all, 8, NULL), 3);
    CHECK_EQ_INT(all[1].face_id, 0);
    CHECK_EQ_INT(all[2].face_id, 7);
    CHECK_NEAR(all[1].t, 2.0, 1e-6);
    /* Aimed along the collinear face's line: nothing there to hit. */
    ph_ray along = { { 1.5f, 0.0f, 0.0f }, 0.0f, { 1.0f, 0.0f, 0.0f }, INFINITY };
    CHECK(!ph_scene_intersect(s, &along, &h));
    ph_scene_destroy(s);
}

/* Rays that cannot hit anything miss, every query agrees, and the hit record
 * is the documented miss. */
static void test_hostile_rays(void)
{
    tm_mesh m;
    tm_uv_sphere(&m, 10, 16, 1.0f);
    const ph_mesh pm = tm_view(&m);
    ph_scene *s = committed_scene(&pm), *empty = NULL, *open = NULL;
    CHECK_EQ_INT(ph_scene_create(NULL, &empty, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(empty, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_create(NULL, &open, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh(open, &pm, NULL, NULL), PH_OK); /* never committed */
    const float nan = NAN, inf = INFINITY;
    const ph_ray good = { { 0, 0, 5 }, 0.0f, { 0, 0, -1 }, INFINITY };
    ph_ray bad[9];
    for (int i = 0; i < 9; i++)
        bad[i] = good;
    bad[0].org.x = nan;
    bad[1].dir.y = nan;
    bad[2].dir = ph_vec3_make(0, 0, 0);
    bad[3].dir.z = -inf;
    bad[4].tmin = 3.0f; bad[4].tmax = 2.0f;
    bad[5].tmin = nan;
    bad[6].tmax = nan;
    bad[7].org.z = inf;
    bad[8].tmax = 3.0f; /* fine ray, interval ends before the sphere (t = 4) */
    int wrong = 0;
    for (int i = 0; i < 9; i++) {
        ph_hit h;
        memset(&h, 0x5a, sizeof h);
        const bool hit = ph_scene_intersect(s, &bad[i], &h);
        wrong += hit || ph_scene_occluded(s, &bad[i]) ||
                 ph_scene_intersect_all(s, &bad[i], NULL, 0, NULL) != 0 ||
                 !(h.t == INFINITY && h.mesh_id == PH_INDEX_NONE && h.face_id == PH_INDEX_NONE &&
                   h.winding == 0 && h.u == 0.0f && h.v == 0.0f);
    }
    CHECK_EQ_INT(wrong, 0);
    ph_hit h;
    CHECK(ph_scene_intersect(s, &good, &h));
    CHECK_NEAR(h.t, 4.0, 1e-3);
    CHECK(h.winding > 0);
    CHECK(h.ng.z > 0.9f);
    CHECK(!ph_scene_intersect(empty, &good, &h));
    CHECK(!ph_scene_intersect(open, &good, &h));
    CHECK(!ph_scene_occluded(open, &good));
    CHECK(!ph_scene_intersect(NULL, &good, &h));
    CHECK(!ph_scene_intersect(s, NULL, &h));
    ph_scene_destroy(s);
    ph_scene_destroy(empty);
    ph_scene_destroy(open);
    tm_free(&m);
}

static ph_scene *big_scene(int threads, tm_mesh *a, tm_mesh *b)
{
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.thread_count = threads;
    ph_scene *s = NULL;
    CHECK_EQ_INT(ph_scene_create(&opt, &s, NULL), PH_OK);
    ph_mesh pa = tm_view(a), pb = tm_view(b);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &pa, NULL, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &pb, NULL, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(s, NULL), PH_OK);
    return s;
}

/* The same tree for 1, 2 and 4 build threads, and the same answers from
 * batches over 1, 2 and 4 threads as from single queries: random rays, and
 * camera rays (a grid of pixels from one eye, row by row), which batches
 * trace as packets of 8. */
static void test_threads_do_not_change_answers(void)
{
    tm_mesh a, b;
    tm_uv_sphere(&a, 90, 120, 1.0f);
    tm_soup(&b, 6000, 17);
    ph_scene *s1 = big_scene(1, &a, &b), *s2 = big_scene(2, &a, &b), *s4 = big_scene(4, &a, &b);
    ph_scene_stats t1, t2, t4;
    ph_scene_get_stats(s1, &t1, NULL);
    ph_scene_get_stats(s2, &t2, NULL);
    ph_scene_get_stats(s4, &t4, NULL);
    CHECK(t1.primitive_count > 2 * 4096);
    CHECK(t1.node_count == t2.node_count && t1.node_count == t4.node_count);
    CHECK(t1.sah_cost == t2.sah_cost && t1.sah_cost == t4.sah_cost);
    CHECK(t1.max_depth == t2.max_depth && t1.max_depth == t4.max_depth);
    const size_t n = 20000;
    ph_ray *rays = malloc(n * sizeof *rays);
    ph_hit *ref = malloc(n * sizeof *ref), *got = malloc(n * sizeof *got);
    uint8_t *occ_ref = malloc(n), *occ = malloc(n);
    unsigned long long seed = 11;
    for (size_t i = 0; i < n; i++) {
        if (i < n / 2) {
            rays[i] = tm_random_ray(&seed, 3.0f);
        } else {
            const size_t px = (i - n / 2) % 100, py = (i - n / 2) / 100;
            const ph_ray cam = { { 0.3f, 0.2f, 3.0f }, 0.0f,
                                 { -1.2f + 0.024f * (float)px - 0.3f, -1.2f + 0.024f * (float)py - 0.2f, -3.0f },
                                 INFINITY };
            rays[i] = cam;
        }
        ph_scene_intersect(s1, &rays[i], &ref[i]);
        occ_ref[i] = ph_scene_occluded(s1, &rays[i]);
    }
    ph_scene *scenes[3] = { s1, s2, s4 };
    const int counts[4] = { 1, 2, 4, 0 };
    int differ = 0;
    for (int si = 0; si < 3; si++)
        for (int ti = 0; ti < 4; ti++) {
            memset(got, 0, n * sizeof *got);
            ph_scene_intersect_batch(scenes[si], rays, n, got, counts[ti]);
            differ += memcmp(got, ref, n * sizeof *got) != 0;
            memset(occ, 7, n);
            ph_scene_occluded_batch(scenes[si], rays, n, occ, counts[ti]);
            differ += memcmp(occ, occ_ref, n) != 0;
        }
    CHECK_EQ_INT(differ, 0);
    size_t hits = 0;
    for (size_t i = 0; i < n; i++)
        hits += ref[i].t < INFINITY;
    CHECK(hits > n / 4);
    free(rays);
    free(ref);
    free(got);
    free(occ_ref);
    free(occ);
    ph_scene_destroy(s1);
    ph_scene_destroy(s2);
    ph_scene_destroy(s4);
    tm_free(&a);
    tm_free(&b);
}

/* n-gon hits carry a fan triangle and weights that rebuild the hit point;
 * the fill rule decides a pentagram's centre; windings beyond one are kept. */
static void test_polygon_weights_and_rules(void)
{
    float pos[3 * 11];
    for (int i = 0; i < 6; i++) {
        const double a = 2 * 3.14159265358979 * i / 6;
        pos[3 * i] = (float)cos(a);
        pos[3 * i + 1] = (float)sin(a);
        pos[3 * i + 2] = 0.0f;
    }
    for (int i = 0; i < 5; i++) {
        const double a = 2 * 3.14159265358979 * (2 * i % 5) / 5;
        pos[18 + 3 * i] = (float)(0.5 * cos(a));
        pos[18 + 3 * i + 1] = (float)(0.5 * sin(a));
        pos[18 + 3 * i + 2] = -1.0f;
    }
    uint32_t idx[11] = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10 };
    uint32_t off_hex[2] = { 0, 6 }, off_star[2] = { 0, 5 };
    ph_mesh hex = mesh_of(11, pos, 1, off_hex, idx);
    ph_mesh star = mesh_of(11, pos, 1, off_star, idx + 6);
    for (int rule = 0; rule < 2; rule++) {
        ph_scene_options opt;
        memset(&opt, 0, sizeof opt);
        opt.rule = (ph_fill_rule)rule;
        ph_scene *s = NULL;
        CHECK_EQ_INT(ph_scene_create(&opt, &s, NULL), PH_OK);
        CHECK_EQ_INT(ph_scene_add_mesh(s, &hex, NULL, NULL), PH_OK);
        CHECK_EQ_INT(ph_scene_add_mesh(s, &star, NULL, NULL), PH_OK);
        CHECK_EQ_INT(ph_scene_commit(s, NULL), PH_OK);
        unsigned long long seed = 4;
        double worst = 0;
        int fans_seen = 0;
        for (int i = 0; i < 500; i++) {
            ph_ray r = { { (float)test_rng_uniform(&seed, -0.8, 0.8), (float)test_rng_uniform(&seed, -0.8, 0.8), 2.0f },
                         0.0f, { (float)test_rng_uniform(&seed, -0.1, 0.1), (float)test_rng_uniform(&seed, -0.1, 0.1), -1.0f },
                         INFINITY };
            ph_hit h;
            if (!ph_scene_intersect(s, &r, &h) || h.mesh_id != 0)
                continue;
            fans_seen |= 1 << h.fan;
            const float *p0 = pos, *p1 = pos + 3 * (h.fan + 1), *p2 = pos + 3 * (h.fan + 2);
            const float w0 = 1.0f - h.u - h.v;
            for (int k = 0; k < 3; k++) {
                const double rebuilt = w0 * p0[k] + h.u * p1[k] + h.v * p2[k];
                const double point = (&r.org.x)[k] + (double)h.t * (&r.dir.x)[k];
                worst = fmax(worst, fabs(rebuilt - point));
            }
            CHECK(h.u >= 0 && h.v >= 0 && h.u + h.v <= 1.0f + 1e-6f);
            CHECK(h.winding == 1);
        }
        CHECK(worst < 1e-5);
        CHECK_EQ_INT(fans_seen, 15); /* all four fan triangles of the hexagon */
        /* Straight down through the star's centre, below the hexagon. */
        ph_ray c = { { 0.0f, 0.0f, -0.5f }, 0.0f, { 0.0f, 0.0f, -1.0f }, INFINITY };
        ph_hit h;
        const bool hit = ph_scene_intersect(s, &c, &h);
        CHECK_EQ_INT(hit, rule == PH_RULE_NONZERO);
        if (hit) {
            CHECK_EQ_INT(h.mesh_id, 1);
            CHECK_EQ_INT(h.winding, 2);
        }
        ph_scene_destroy(s);
    }
}

/* ------------------------------------------------- allocation failure */

typedef struct counting_alloc {
    long calls, fail_at, live;
    int size_mismatch;
    size_t bytes; /* allocated in all */
} counting_alloc;

static void *ca_alloc(void *user, size_t size)
{
    counting_alloc *c = user;
    if (c->calls++ == c->fail_at)
        return NULL;
    size_t *p = malloc(size + 16);
    if (!p)
        return NULL;
    p[0] = size;
    c->live++;
    c->bytes += size;
    return (char *)p + 16;
}

static void ca_free(void *user, void *ptr, size_t size)
{
    counting_alloc *c = user;
    if (!ptr)
        return;
    size_t *p = (size_t *)(void *)((char *)ptr - 16);
    /* Zero-byte requests are rounded up to one byte by the library. */
    if (p[0] != size && !(size == 0 && p[0] == 1))
        c->size_mismatch++;
    c->live--;
    free(p);
}

/* Scene options whose allocator is the counting one, ca. */
static ph_scene_options counting_options(counting_alloc *ca)
{
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.allocator.alloc_fn = ca_alloc;
    opt.allocator.free_fn = ca_free;
    opt.allocator.user = ca;
    return opt;
}

/* For every k, failing the k-th allocation of create / add / add / commit
 * gives PH_ERROR_OUT_OF_MEMORY from the call that hit it, leaks nothing, and a
 * failed commit can be retried and then answers like a scene that never
 * failed. */
static void allocation_failure_sweep(bool shared)
{
    tm_mesh a, b;
    tm_torus(&a, 30, 12, 0.8f, 0.3f, 0);
    tm_soup(&b, 300, 23);
    const ph_mesh pa = tm_view(&a), pb = tm_view(&b);
    ph_scene *ref = NULL;
    CHECK_EQ_INT(ph_scene_create(NULL, &ref, NULL), PH_OK);
    ph_scene_add_mesh(ref, &pa, NULL, NULL);
    ph_scene_add_mesh(ref, &pb, NULL, NULL);
    CHECK_EQ_INT(ph_scene_commit(ref, NULL), PH_OK);
    int failures = 0, bad_status = 0, leaks = 0, retry_bad = 0, answers_bad = 0, mismatches = 0;
    for (long k = 0;; k++) {
        counting_alloc ca = { 0, k, 0, 0, 0 };
        const ph_scene_options opt = counting_options(&ca);
        ph_scene *s = NULL;
        ph_error err = { 0 };
        ph_status st = ph_scene_create(&opt, &s, &err);
        if (st == PH_OK) st = shared ? ph_scene_add_mesh_shared(s, &pa, NULL, &err) : ph_scene_add_mesh(s, &pa, NULL, &err);
        if (st == PH_OK) st = ph_scene_add_mesh(s, &pb, NULL, &err);
        bool commit_failed = false;
        if (st == PH_OK) {
            st = ph_scene_commit(s, &err);
            commit_failed = st != PH_OK;
        }
        if (st != PH_OK) {
            failures++;
            bad_status += st != PH_ERROR_OUT_OF_MEMORY || err.status != PH_ERROR_OUT_OF_MEMORY;
            if (commit_failed) {
                ca.fail_at = -1;
                retry_bad += ph_scene_commit(s, &err) != PH_OK;
            }
        }
        if (s && (st == PH_OK || commit_failed)) {
            unsigned long long seed = 31;
            for (int i = 0; i < 200; i++) {
                const ph_ray r = tm_random_ray(&seed, 3.0f);
                ph_hit h1, h2;
                ph_scene_intersect(ref, &r, &h1);
                ph_scene_intersect(s, &r, &h2);
                answers_bad += memcmp(&h1, &h2, sizeof h1) != 0;
            }
        }
        ph_scene_destroy(s);
        leaks += ca.live != 0;
        mismatches += ca.size_mismatch;
        if (ca.calls <= k) /* nothing failed: every allocation has been swept */
            break;
    }
    printf("allocation sweep (%s): %d injected failures\n", shared ? "first mesh shared" : "copies", failures);
    CHECK(failures >= 10);
    CHECK_EQ_INT(bad_status, 0);
    CHECK_EQ_INT(leaks, 0);
    CHECK_EQ_INT(retry_bad, 0);
    CHECK_EQ_INT(answers_bad, 0);
    CHECK_EQ_INT(mismatches, 0);
    ph_scene_destroy(ref);
    tm_free(&a);
    tm_free(&b);
}

/* ------------------------------------------------- shared meshes */

/* A scene of shared meshes answers every ray exactly as one of copies (the
 * same hit record, byte for byte), mixed with copied meshes too; once it is
 * committed, overwriting and freeing the caller's arrays changes nothing; a
 * bad shared mesh fails with the copy's message and leaves the scene as it
 * was. */
static void test_shared_mesh(void)
{
    tm_mesh a, b;
    tm_torus(&a, 30, 12, 0.8f, 0.3f, 0);
    tm_soup(&b, 300, 23);
    const ph_mesh pa = tm_view(&a), pb = tm_view(&b);
    ph_scene *copied = NULL, *shared = NULL;
    CHECK_EQ_INT(ph_scene_create(NULL, &copied, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_create(NULL, &shared, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh(copied, &pa, NULL, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh(copied, &pb, NULL, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(copied, NULL), PH_OK);
    uint32_t id = 7;
    CHECK_EQ_INT(ph_scene_add_mesh_shared(shared, &pa, &id, NULL), PH_OK);
    CHECK_EQ_INT((int)id, 0);
    /* A bad mesh: the copy's checks and message, and no mesh added. */
    ph_mesh bad = pb;
    const uint32_t saved = b.idx[5];
    b.idx[5] = (uint32_t)b.nv;
    ph_error e1 = { 0 }, e2 = { 0 };
    ph_scene *probe = NULL;
    CHECK_EQ_INT(ph_scene_create(NULL, &probe, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh_shared(probe, &pa, NULL, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh(probe, &bad, NULL, &e1), PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_scene_add_mesh_shared(shared, &bad, NULL, &e2), PH_ERROR_INVALID_ARGUMENT);
    CHECK(strcmp(e1.message, e2.message) == 0);
    /* A NULL argument: the message names the function called. */
    CHECK_EQ_INT(ph_scene_add_mesh_shared(probe, NULL, NULL, &e2), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(e2.message, "ph_scene_add_mesh_shared: mesh is NULL");
    ph_scene_destroy(probe);
    b.idx[5] = saved;
    CHECK_EQ_INT(ph_scene_add_mesh(shared, &pb, &id, NULL), PH_OK); /* mixed: this one is copied */
    CHECK_EQ_INT((int)id, 1);
    CHECK_EQ_INT(ph_scene_commit(shared, NULL), PH_OK);
    /* The committed scene reads nothing of the caller's: overwrite the
     * shared arrays with what would change every answer, then free them. */
    for (size_t i = 0; i < 3 * a.nv; i++)
        a.pos[i] = NAN;
    for (size_t i = 0; i < a.nc; i++)
        a.idx[i] = 0;
    tm_free(&a);
    int differ = 0, hits = 0;
    unsigned long long seed = 77;
    for (int i = 0; i < 2000; i++) {
        const ph_ray r = tm_random_ray(&seed, 3.0f);
        ph_hit h1, h2;
        const bool k1 = ph_scene_intersect(copied, &r, &h1), k2 = ph_scene_intersect(shared, &r, &h2);
        hits += k1;
        differ += k1 != k2 || memcmp(&h1, &h2, sizeof h1) != 0 ||
                  ph_scene_occluded(copied, &r) != ph_scene_occluded(shared, &r);
    }
    CHECK(hits > 200);
    CHECK_EQ_INT(differ, 0);
    ph_scene_stats s1, s2;
    CHECK_EQ_INT(ph_scene_get_stats(copied, &s1, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_get_stats(shared, &s2, NULL), PH_OK);
    CHECK_EQ_INT((int)s1.node_count, (int)s2.node_count);
    CHECK(s1.memory_bytes == s2.memory_bytes);
    ph_scene_destroy(copied);
    ph_scene_destroy(shared);
    /* The shared mesh is not copied: its add allocates less than the mesh's
     * arrays, which the copy allocates. */
    size_t added[2];
    for (int k = 0; k < 2; k++) {
        counting_alloc ca = { 0, -1, 0, 0, 0 };
        const ph_scene_options opt = counting_options(&ca);
        ph_scene *sc = NULL;
        CHECK_EQ_INT(ph_scene_create(&opt, &sc, NULL), PH_OK);
        const size_t before = ca.bytes;
        CHECK_EQ_INT(k ? ph_scene_add_mesh_shared(sc, &pb, NULL, NULL) : ph_scene_add_mesh(sc, &pb, NULL, NULL), PH_OK);
        added[k] = ca.bytes - before;
        CHECK_EQ_INT(ph_scene_commit(sc, NULL), PH_OK);
        ph_scene_destroy(sc);
        CHECK_EQ_INT((int)ca.live, 0);
    }
    const size_t arrays = b.nv * 3 * sizeof(float) + (b.nf + 1 + b.nc) * sizeof(uint32_t);
    CHECK(added[0] >= arrays);
    CHECK(added[1] < arrays);
    tm_free(&b);
}

/* For every k, failing the k-th allocation, with the meshes copied and with
 * the first shared (see allocation_failure_sweep). */
static void test_allocation_failure_sweep(void)
{
    allocation_failure_sweep(false);
    allocation_failure_sweep(true);
}

/* The kernel a commit picks, as ph_scene_stats names it: one of the known
 * names; scalar when PH_FORCE_SCALAR asks for it; for a SIMD kernel, the
 * quads form exactly when the scene is mostly quads; "none" without faces. */
static const char *kernel_of(const tm_mesh *m)
{
    const ph_mesh view = tm_view(m);
    ph_scene *s = committed_scene(&view);
    ph_scene_stats st;
    CHECK_EQ_INT(ph_scene_get_stats(s, &st, NULL), PH_OK);
    ph_scene_destroy(s);
    return st.kernel; /* a static string */
}

static void test_kernel_stats(void)
{
    static const char *const names[] = { "scalar", "avx2", "avx512", "avx2-quads", "avx512-quads" };
    tm_mesh tri, quad;
    tm_octa_sphere(&tri, 12);
    tm_cube(&quad, 12, 0);
    const char *kt = kernel_of(&tri), *kq = kernel_of(&quad);
    CHECK(kt != NULL && kq != NULL);
    int known_t = 0, known_q = 0;
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        known_t += kt && !strcmp(kt, names[i]);
        known_q += kq && !strcmp(kq, names[i]);
    }
    CHECK_EQ_INT(known_t, 1);
    CHECK_EQ_INT(known_q, 1);
    const char *forced = getenv("PH_FORCE_SCALAR");
    if (forced && forced[0] && strcmp(forced, "0") != 0) {
        CHECK(kt && !strcmp(kt, "scalar"));
        CHECK(kq && !strcmp(kq, "scalar"));
    } else if (kt && strcmp(kt, "scalar") != 0) {
        /* A SIMD kernel: the same ISA for both, the quads form for the cube. */
        CHECK(strstr(kt, "-quads") == NULL);
        CHECK(kq && strncmp(kq, kt, strlen(kt)) == 0 && !strcmp(kq + strlen(kt), "-quads"));
    }
    tm_mesh empty;
    tm_init(&empty);
    const char *ke = kernel_of(&empty);
    CHECK(ke && !strcmp(ke, "none"));
    tm_free(&tri);
    tm_free(&quad);
    tm_free(&empty);
}

int main(void)
{
    RUN(test_validation);
    RUN(test_degenerate_faces);
    RUN(test_hostile_rays);
    RUN(test_threads_do_not_change_answers);
    RUN(test_polygon_weights_and_rules);
    RUN(test_shared_mesh);
    RUN(test_allocation_failure_sweep);
    RUN(test_kernel_stats);
    return test_report();
}
