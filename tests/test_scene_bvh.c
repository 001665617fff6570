/*
 * test_scene_bvh.c - the BVH changes nothing but speed: on many random rays,
 * closest hit, any hit and all-hit lists equal a brute-force loop over every
 * face running the same ray-space kernel, for triangles, quads, concave quads,
 * hexagons, self-intersecting stars and triangle soups, for both fill rules
 * and every build quality.
 */
#include "scene_meshes.h"

#include "accel/bvh.h"
#include "scene/scene_internal.h"

/* Random pentagrams {5/2}: self-intersecting, so even-odd and nonzero differ
 * in their centre. */
static void tm_stars(tm_mesh *m, int n, unsigned long long seed)
{
    tm_init(m);
    for (int i = 0; i < n; i++) {
        const double c[3] = { test_rng_uniform(&seed, -1, 1), test_rng_uniform(&seed, -1, 1),
                              test_rng_uniform(&seed, -1, 1) };
        const double a = test_rng_uniform(&seed, 0, 3.14159), b = test_rng_uniform(&seed, 0, 3.14159);
        /* An orthonormal pair spanning the star's plane. */
        const double e1[3] = { cos(a), sin(a), 0 };
        const double e2[3] = { -sin(a) * cos(b), cos(a) * cos(b), sin(b) };
        uint32_t v[5];
        for (int q = 0; q < 5; q++) {
            const double ang = 2 * 3.14159265358979 * (2 * q % 5) / 5.0, r = 0.3;
            v[q] = tm_vertex(m, (float)(c[0] + r * (cos(ang) * e1[0] + sin(ang) * e2[0])),
                             (float)(c[1] + r * (cos(ang) * e1[1] + sin(ang) * e2[1])),
                             (float)(c[2] + r * (cos(ang) * e1[2] + sin(ang) * e2[2])));
        }
        tm_face(m, v, 5);
    }
}

typedef struct mismatch_counts {
    int closest, any, all, capped, hits;
} mismatch_counts;

static void compare_scene(const tm_mesh *const *meshes, size_t count, ph_fill_rule rule,
                          ph_build_quality quality, int rays, unsigned long long seed,
                          mismatch_counts *mc)
{
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.rule = rule;
    opt.quality = quality;
    ph_scene *scene = NULL;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_scene_create(&opt, &scene, &err), PH_OK);
    for (size_t i = 0; i < count; i++) {
        const ph_mesh pm = tm_view(meshes[i]);
        uint32_t id = 99;
        CHECK_EQ_INT(ph_scene_add_mesh(scene, &pm, &id, &err), PH_OK);
        CHECK_EQ_INT(id, i);
    }
    CHECK_EQ_INT(ph_scene_commit(scene, &err), PH_OK);
    const bf_scene bf = { meshes, count, rule };
    enum { CAP = 512 };
    static ph_hit ref[CAP], got[CAP];
    for (int i = 0; i < rays; i++) {
        const ph_ray r = tm_random_ray(&seed, 4.0f);
        const size_t nb = bf_all(&bf, &r, ref, CAP);
        ph_hit h;
        const bool hit = ph_scene_intersect(scene, &r, &h);
        mc->hits += hit;
        if (hit != (nb > 0)) {
            mc->closest++;
        } else if (hit) {
            /* Triangles and polygons alike: the same weights and fan triangle. */
            const bool same = h.t == ref[0].t && h.mesh_id == ref[0].mesh_id && h.face_id == ref[0].face_id &&
                              h.winding == ref[0].winding && h.u == ref[0].u && h.v == ref[0].v &&
                              h.fan == ref[0].fan;
            if (!same)
                mc->closest++;
        } else if (!(h.t == INFINITY && h.mesh_id == PH_INDEX_NONE && h.face_id == PH_INDEX_NONE)) {
            mc->closest++;
        }
        if (ph_scene_occluded(scene, &r) != (nb > 0))
            mc->any++;
        size_t total = 0;
        const size_t na = ph_scene_intersect_all(scene, &r, got, CAP, &total);
        if (na != nb || total != nb) {
            mc->all++;
        } else {
            for (size_t j = 0; j < na && j < CAP; j++)
                if (got[j].t != ref[j].t || got[j].mesh_id != ref[j].mesh_id ||
                    got[j].face_id != ref[j].face_id || got[j].winding != ref[j].winding) {
                    mc->all++;
                    break;
                }
        }
        /* With a small buffer: the true count, and the nearest hits first. */
        ph_hit two[2];
        const size_t nc = ph_scene_intersect_all(scene, &r, two, 2, NULL);
        if (nc != nb)
            mc->capped++;
        for (size_t j = 0; j < nb && j < 2; j++)
            if (two[j].t != ref[j].t || two[j].face_id != ref[j].face_id || two[j].mesh_id != ref[j].mesh_id)
                mc->capped++;
    }
    ph_scene_destroy(scene);
}

static void run_set(const char *name, const tm_mesh *const *meshes, size_t count, int rays)
{
    const ph_fill_rule rules[2] = { PH_RULE_EVEN_ODD, PH_RULE_NONZERO };
    const ph_build_quality qs[3] = { PH_BUILD_QUALITY_DEFAULT, PH_BUILD_QUALITY_FAST,
                                     PH_BUILD_QUALITY_HIGH };
    for (int r = 0; r < 2; r++)
        for (int q = 0; q < 3; q++) {
            mismatch_counts mc = { 0, 0, 0, 0, 0 };
            compare_scene(meshes, count, rules[r], qs[q], rays, 1000u + (unsigned)(r * 3 + q), &mc);
            if (mc.closest || mc.any || mc.all || mc.capped)
                fprintf(stderr, "%s rule %d quality %d: %d closest, %d any, %d all, %d capped mismatches\n",
                        name, r, q, mc.closest, mc.any, mc.all, mc.capped);
            CHECK_EQ_INT(mc.closest, 0);
            CHECK_EQ_INT(mc.any, 0);
            CHECK_EQ_INT(mc.all, 0);
            CHECK_EQ_INT(mc.capped, 0);
            /* The rays must exercise hits, not only misses. */
            CHECK(mc.hits > rays / 10);
        }
}

static void test_triangle_sphere(void)
{
    tm_mesh m;
    tm_uv_sphere(&m, 24, 40, 1.0f);
    const tm_mesh *set[1] = { &m };
    run_set("uv sphere", set, 1, 1500);
    tm_free(&m);
}

static void test_quads_and_concave_quads(void)
{
    tm_mesh torus, cube, darts;
    tm_torus(&torus, 40, 20, 0.8f, 0.3f, 0);
    tm_cube(&cube, 7, 0);
    tm_cube(&darts, 6, 1);
    const tm_mesh *set[3] = { &torus, &cube, &darts };
    run_set("quads", set, 1, 800);
    run_set("cube", set + 1, 1, 800);
    run_set("darts", set + 2, 1, 800);
    tm_free(&torus);
    tm_free(&cube);
    tm_free(&darts);
}

static void test_hexagons(void)
{
    tm_mesh tri, hex, grid;
    tm_octa_sphere(&tri, 8);
    tm_dual(&tri, &hex);
    tm_hexgrid(&grid, 12);
    const tm_mesh *set[2] = { &hex, &grid };
    run_set("hexagon sphere", set, 1, 1000);
    run_set("hexagon grid", set + 1, 1, 1000);
    tm_free(&tri);
    tm_free(&hex);
    tm_free(&grid);
}

static void test_soup_and_stars(void)
{
    tm_mesh soup, stars;
    tm_soup(&soup, 3000, 5);
    tm_stars(&stars, 400, 6);
    const tm_mesh *set[2] = { &soup, &stars };
    run_set("soup", set, 1, 1000);
    run_set("stars", set + 1, 1, 1000);
    tm_free(&soup);
    tm_free(&stars);
}

/* Scenes above PH_BVH_PAR_BIN_MIN faces, whose top nodes bin and partition
 * over fixed ranges as tasks: a strip of faces given in order along x (so
 * that the root's split leaves whole ranges on one side, and a range has no
 * left or no right record at all) and a soup (ranges of both sides), with
 * the default thread count, against the brute force. */
static void test_large_ranged_nodes(void)
{
    tm_mesh strip, soup;
    tm_strip(&strip, 36000); /* 72,000 triangles */
    tm_soup(&soup, 70000, 17);
    CHECK(strip.nf >= PH_BVH_PAR_BIN_MIN && soup.nf >= PH_BVH_PAR_BIN_MIN);
    const tm_mesh *sets[2] = { &strip, &soup };
    for (int k = 0; k < 2; k++) {
        mismatch_counts mc = { 0, 0, 0, 0, 0 };
        compare_scene(sets + k, 1, PH_RULE_EVEN_ODD, PH_BUILD_QUALITY_DEFAULT, 120, 77u + (unsigned)k, &mc);
        CHECK_EQ_INT(mc.closest, 0);
        CHECK_EQ_INT(mc.any, 0);
        CHECK_EQ_INT(mc.all, 0);
        CHECK(mc.hits > 12);
    }
    tm_free(&strip);
    tm_free(&soup);
}

/* Several meshes in one scene, overlapping each other: ids and the tie rule. */
static void test_mixed_scene(void)
{
    tm_mesh a, b, c, d, e;
    tm_uv_sphere(&a, 12, 20, 0.9f);
    tm_torus(&b, 30, 12, 0.7f, 0.25f, 1);
    tm_cube(&c, 4, 1);
    tm_soup(&d, 500, 9);
    tm_cube(&e, 4, 0); /* coincides with c's outer vertices: exact ties between meshes */
    const tm_mesh *set[5] = { &a, &b, &c, &d, &e };
    run_set("mixed", set, 5, 600);
    tm_free(&a);
    tm_free(&b);
    tm_free(&c);
    tm_free(&d);
    tm_free(&e);
}

/* The cost counters count work and do not change the answer; a BVH over a
 * large mesh tests far fewer faces per ray than there are faces. */
static void test_trace_stats(void)
{
    tm_mesh m;
    tm_uv_sphere(&m, 64, 128, 1.0f);
    ph_scene *scene = NULL;
    CHECK_EQ_INT(ph_scene_create(NULL, &scene, NULL), PH_OK);
    const ph_mesh pm = tm_view(&m);
    CHECK_EQ_INT(ph_scene_add_mesh(scene, &pm, NULL, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(scene, NULL), PH_OK);
    ph_trace_stats st;
    memset(&st, 0, sizeof st);
    unsigned long long seed = 3;
    int differ = 0;
    const int rays = 2000;
    for (int i = 0; i < rays; i++) {
        const ph_ray r = tm_random_ray(&seed, 4.0f);
        ph_hit h1, h2, h3;
        const bool a = ph_scene_intersect(scene, &r, &h1);
        const bool b = ph_scene_intersect_ex(scene, &r, PH_TRACE_CLOSEST, &h2, &st);
        const bool c = ph_scene_intersect_ex(scene, &r, PH_TRACE_ANY, &h3, &st);
        differ += a != b || memcmp(&h1, &h2, sizeof h1) != 0 || c != a;
    }
    CHECK_EQ_INT(differ, 0);
    CHECK_EQ_INT(st.rays, 2 * rays);
    CHECK(st.nodes_visited >= st.rays / 2);
    CHECK(st.boxes_tested >= st.nodes_visited);
    CHECK(st.primitives_tested > 0);
    CHECK(st.primitives_tested < (uint64_t)st.rays * m.nf / 20);
    ph_scene_stats ss;
    CHECK_EQ_INT(ph_scene_get_stats(scene, &ss, NULL), PH_OK);
    CHECK_EQ_INT(ss.primitive_count, m.nf);
    CHECK_EQ_INT(ss.triangle_count, m.nf);
    CHECK(ss.leaf_count >= m.nf / PH_BVH_MAX_LEAF_SIZE);
    CHECK_EQ_INT(ss.node_count, 2 * ss.leaf_count - 1);
    CHECK(ss.max_depth < 64);
    CHECK(ss.sah_cost > 1.0);
    ph_scene_destroy(scene);
    tm_free(&m);
}

/* Strongly non-planar quads, with rays through their boxes' corners: the
 * closest hit is the first of all hits (same t and face) and any hit agrees,
 * on every kernel (the scalar one in the _scalar run). A polygon's t is its
 * fitted plane's, clamped between where the ray enters and leaves the face's
 * box; a ray through a corner can leave the box, in double, before it enters
 * it, and its t must still be clamped there, or a BVH culls the face that the
 * all-hit list has first. The first mesh is a fuzzer's find: a cube whose
 * top quad has one corner pulled far below the others. */
static void check_corner_rays(const tm_mesh *m, const ph_ray *rays, int n, int *mismatches)
{
    ph_scene *scene = NULL;
    CHECK_EQ_INT(ph_scene_create(NULL, &scene, NULL), PH_OK);
    const ph_mesh pm = tm_view(m);
    CHECK_EQ_INT(ph_scene_add_mesh(scene, &pm, NULL, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(scene, NULL), PH_OK);
    for (int i = 0; i < n; i++) {
        ph_hit h, all[16];
        const bool hit = ph_scene_intersect(scene, &rays[i], &h);
        const size_t total = ph_scene_intersect_all(scene, &rays[i], all, 16, NULL);
        if (hit != ph_scene_occluded(scene, &rays[i]) || hit != (total > 0) ||
            (hit && (all[0].t != h.t || all[0].face_id != h.face_id)))
            (*mismatches)++;
    }
    ph_scene_destroy(scene);
}

static void test_nonplanar_box_corners(void)
{
    int mismatches = 0;
    {
        tm_mesh m;
        tm_init(&m);
        const float v[8][3] = { { 0x1.8p-147f, 0, 0 }, { 1, 0, 0 }, { -0x1.fffffep+1f, -0x1.fep+1f, 0 },
                                { 0, 1, 0 }, { 0, 0x1.18p-143f, -0x1.f4p+3f }, { 1, 0, 1 },
                                { 0x1.f804p-128f, -0x1.f8p-136f, 1 }, { 0, 1, 1 } };
        for (int i = 0; i < 8; i++)
            tm_vertex(&m, v[i][0], v[i][1], v[i][2]);
        tm_quad(&m, 0, 3, 2, 1);
        tm_quad(&m, 4, 5, 6, 7);
        tm_quad(&m, 0, 1, 5, 4);
        tm_quad(&m, 1, 2, 6, 5);
        tm_quad(&m, 2, 3, 7, 6);
        tm_quad(&m, 3, 0, 4, 7);
        /* The ray of the find: from the box's centre through vertex 5. */
        const ph_ray r = { { -0x1.7ffffep+0f, -0x1.7ep+0f, -0x1.d4p+2f }, 0.0f,
                           { 0x1.4p+1f, 0x1.7ep+0f, 0x1.0ap+3f }, INFINITY };
        check_corner_rays(&m, &r, 1, &mismatches);
        tm_free(&m);
    }
    /* Random quads with one corner far off their plane, and rays from random
     * points through every corner. */
    unsigned long long seed = 31;
    for (int rep = 0; rep < 40; rep++) {
        tm_mesh m;
        tm_init(&m);
        for (int q = 0; q < 6; q++) {
            uint32_t c[4];
            const float x = (float)test_rng_uniform(&seed, -2, 2), y = (float)test_rng_uniform(&seed, -2, 2);
            for (int k = 0; k < 4; k++) {
                const float z = k == q % 4 ? (float)test_rng_uniform(&seed, -16, 16) : (float)test_rng_uniform(&seed, -0.1, 0.1);
                c[k] = tm_vertex(&m, x + (k == 1 || k == 2 ? 1.0f : 0.0f), y + (k >= 2 ? 1.0f : 0.0f), z);
            }
            tm_quad(&m, c[0], c[1], c[2], c[3]);
        }
        ph_ray rays[24 * 4];
        int n = 0;
        for (size_t vi = 0; vi < m.nv; vi++)
            for (int o = 0; o < 4; o++) {
                const ph_vec3 org = { (float)test_rng_uniform(&seed, -6, 6), (float)test_rng_uniform(&seed, -6, 6),
                                      (float)test_rng_uniform(&seed, -20, 20) };
                const float *p = m.pos + 3 * vi;
                const ph_ray r = { org, 0.0f, { p[0] - org.x, p[1] - org.y, p[2] - org.z }, INFINITY };
                rays[n++] = r;
            }
        check_corner_rays(&m, rays, n, &mismatches);
        tm_free(&m);
    }
    CHECK_EQ_INT(mismatches, 0);
}

/* Long thin faces whose boxes overlap many others: the high-quality build
 * keeps the tree over split references (several references a face), and
 * every answer still equals the brute force; in the all-hit lists and the
 * crossing counts each face counts once, at rays aimed exactly at vertices
 * and edge midpoints too, where a face's references meet. */
static void test_split_references(void)
{
    for (int variant = 0; variant < 3; variant++) {
        /* Quads, triangles, and quads with 40 strongly non-planar "kites"
         * among them, whose fan diagonal runs far from their outline (a
         * split reference's box must hold the part of the fan, not of the
         * outline). */
        const int tri = variant == 1;
        tm_mesh m;
        tm_planks(&m, 150, tri, 31u + (unsigned)variant);
        float kite_target[40][3];
        if (variant == 2) {
            unsigned long long ks = 9;
            for (int i = 0; i < 40; i++) {
                const float x = (float)test_rng_uniform(&ks, -0.8, 0.6), y = (float)test_rng_uniform(&ks, -0.8, 0.6),
                            z = (float)test_rng_uniform(&ks, -2.2, -1.8), u = 0.08f;
                const float c[4][3] = { { x, y + 6 * u, z }, { x + u, y, z }, { x + 5 * u, y, z + 50 * u }, { x, y, z } };
                uint32_t v[4];
                for (int q = 0; q < 4; q++)
                    v[q] = tm_vertex(&m, c[q][0], c[q][1], c[q][2]);
                tm_face(&m, v, 4);
                /* A point of the fan triangle (0, 1, 2) near its diagonal 0-2,
                 * in the upper half, where the outline is the edges 1-2-3
                 * alone (y = y) and the fan is up to 0.2 away from them. */
                const float l = (float)test_rng_uniform(&ks, 0.55, 0.85);
                for (int k = 0; k < 3; k++)
                    kite_target[i][k] = c[0][k] + l * (c[2][k] - c[0][k]) + 0.02f * (c[1][k] - c[0][k]);
            }
        }
        const tm_mesh *set[1] = { &m };
        ph_scene_options opt;
        memset(&opt, 0, sizeof opt);
        opt.quality = PH_BUILD_QUALITY_HIGH;
        ph_scene *s = NULL;
        ph_error err = { 0 };
        const ph_mesh pm = tm_view(&m);
        CHECK_EQ_INT(ph_scene_create(&opt, &s, &err), PH_OK);
        CHECK_EQ_INT(ph_scene_add_mesh(s, &pm, NULL, &err), PH_OK);
        CHECK_EQ_INT(ph_scene_commit(s, &err), PH_OK);
        /* The split tree was kept: more references than faces. */
        CHECK(s->bvh.pieces != NULL && s->bvh.prim_count > m.nf);
        /* Rays from outside through every vertex and edge midpoint. */
        float *targets;
        const size_t nt = tm_exact_targets(&m, &targets);
        const bf_scene bf = { set, 1, PH_RULE_EVEN_ODD };
        unsigned long long seed = 77;
        int bad = 0;
        for (size_t i = 0; i < nt; i++) {
            ph_ray r = tm_random_ray(&seed, 4.0f);
            const ph_vec3 t = { targets[3 * i], targets[3 * i + 1], targets[3 * i + 2] };
            r.dir = ph_vec3_sub(t, r.org);
            r.tmin = 0.0f;
            r.tmax = INFINITY;
            ph_hit ref[64];
            const size_t nb = bf_all(&bf, &r, ref, 64);
            size_t total = 0;
            ph_scene_intersect_all(s, &r, NULL, 0, &total);
            bad += total != nb;
            bad += ph_scene_count_crossings(s, &r, NULL) != nb;
        }
        free(targets);
        for (int i = 0; variant == 2 && i < 40; i++)
            for (int j = 0; j < 20; j++) {
                /* Short segments through the point, so that they meet no
                 * other reference's box of the kite on the way. */
                ph_ray r = tm_random_ray(&seed, 4.0f);
                const ph_vec3 t = { kite_target[i][0], kite_target[i][1], kite_target[i][2] };
                const ph_vec3 d = ph_vec3_normalize(ph_vec3_sub(t, r.org));
                r.org = ph_vec3_sub(t, ph_vec3_scale(d, 0.05f));
                r.dir = d;
                r.tmin = 0.0f;
                r.tmax = 0.1f;
                ph_hit ref[64];
                const size_t nb = bf_all(&bf, &r, ref, 64);
                size_t total = 0;
                ph_scene_intersect_all(s, &r, NULL, 0, &total);
                bad += total != nb;
            }
        CHECK_EQ_INT(bad, 0);
        ph_scene_destroy(s);
        static const char *const names[3] = { "planks (quads)", "planks (triangles)", "planks and kites" };
        run_set(names[variant], set, 1, 1500);
        tm_free(&m);
    }
}

/* Slivers, triangles and quads up to 2^22 times longer than wide, at random
 * places and orientations (half of them in planes z = c), at unit scale and
 * around 2^16: rays through random points of them (a quarter of the width
 * off the long edge), from 4 * 2^-19 to 4 lengths away, towards the point or
 * away from it, get the brute force's closest hit, occlusion and hit count
 * (it fails on the old code). A sliver's interpolated t can be off by far more than its
 * width; the BVH's padded boxes then culled hits that the kernel reported,
 * until t was clamped to the face's box. */
static void test_slivers(void)
{
    for (int variant = 0; variant < 2; variant++) {
        const double scale = variant ? 65536.0 : 1.0;
        unsigned long long seed = 77u + (unsigned)variant;
        tm_mesh m;
        tm_init(&m);
        enum { N = 400 };
        static double target_base[N][3], target_e[N][3], target_f[N][3], target_len[N], target_w[N];
        for (int i = 0; i < N; i++) {
            const double c[3] = { scale * test_rng_uniform(&seed, -1, 1), scale * test_rng_uniform(&seed, -1, 1),
                                  scale * test_rng_uniform(&seed, -1, 1) };
            const double len = scale * test_rng_uniform(&seed, 0.5, 1.5);
            const double w = len * ldexp(1.0, -(int)test_rng_uniform(&seed, 8, 23));
            /* Half of them in a plane z = c, whose flat boxes a point off
             * the plane leaves at once. */
            const double a = test_rng_uniform(&seed, 0, 6.283185307179586);
            const double b = i % 4 < 2 ? 0.0 : test_rng_uniform(&seed, -1.5, 1.5);
            const double e[3] = { cos(a) * cos(b), sin(a) * cos(b), sin(b) }, f[3] = { -sin(a), cos(a), 0 };
            uint32_t v[4];
            const int n = i & 1 ? 4 : 3;
            for (int k = 0; k < n; k++) {
                const double se = k == 1 ? len : k == 2 ? (n == 3 ? 0.5 * len : len) : 0, sf = k >= 2 ? w : 0;
                v[k] = tm_vertex(&m, (float)(c[0] + se * e[0] + sf * f[0]), (float)(c[1] + se * e[1] + sf * f[1]),
                                 (float)(c[2] + se * e[2] + sf * f[2]));
            }
            tm_face(&m, v, (size_t)n);
            for (int k = 0; k < 3; k++) {
                target_base[i][k] = c[k];
                target_e[i][k] = e[k];
                target_f[i][k] = f[k];
            }
            target_len[i] = len;
            target_w[i] = w;
        }
        const tm_mesh *set[1] = { &m };
        const bf_scene bf = { set, 1, PH_RULE_EVEN_ODD };
        ph_scene *scene = NULL;
        ph_error err = { 0 };
        CHECK_EQ_INT(ph_scene_create(NULL, &scene, &err), PH_OK);
        const ph_mesh pm = tm_view(&m);
        CHECK_EQ_INT(ph_scene_add_mesh(scene, &pm, NULL, &err), PH_OK);
        CHECK_EQ_INT(ph_scene_commit(scene, &err), PH_OK);
        static ph_hit ref[64];
        int closest = 0, any = 0, all = 0, hits = 0;
        for (int r = 0; r < 20000; r++) {
            const int i = (int)(test_rng_next(&seed) % N);
            const double tw = test_rng_uniform(&seed, 0.1, 0.45), lift = 0.25 * target_w[i];
            const double dist = ldexp(4.0, -(int)test_rng_uniform(&seed, 0, 20)); /* in lengths */
            double p[3], o[3];
            for (int k = 0; k < 3; k++) {
                p[k] = target_base[i][k] + tw * target_len[i] * target_e[i][k] + lift * target_f[i][k];
                o[k] = p[k] + dist * target_len[i] * test_rng_uniform(&seed, -1, 1);
            }
            /* Towards the point, or (odd rays) away from it: the line meets
             * the face behind the origin, and only a wrong t hits. */
            const double sign = r & 1 ? -1.0 : 1.0;
            ph_ray ray = { ph_vec3_make((float)o[0], (float)o[1], (float)o[2]), 0.0f,
                           ph_vec3_make((float)(sign * (p[0] - o[0])), (float)(sign * (p[1] - o[1])),
                                        (float)(sign * (p[2] - o[2]))),
                           INFINITY };
            const size_t nb = bf_all(&bf, &ray, ref, 64);
            ph_hit h;
            const bool hit = ph_scene_intersect(scene, &ray, &h);
            hits += hit;
            closest += hit != (nb > 0) || (hit && (h.t != ref[0].t || h.face_id != ref[0].face_id));
            any += ph_scene_occluded(scene, &ray) != (nb > 0);
            size_t total = 0;
            ph_scene_intersect_all(scene, &ray, NULL, 0, &total);
            all += total != nb;
        }
        if (closest || any || all)
            fprintf(stderr, "slivers at scale %g: %d closest, %d any, %d all mismatches\n", scale, closest, any, all);
        CHECK(hits > 5000);
        CHECK_EQ_INT(closest, 0);
        CHECK_EQ_INT(any, 0);
        CHECK_EQ_INT(all, 0);
        ph_scene_destroy(scene);
        tm_free(&m);
    }
}

int main(void)
{
    RUN(test_triangle_sphere);
    RUN(test_quads_and_concave_quads);
    RUN(test_hexagons);
    RUN(test_soup_and_stars);
    RUN(test_large_ranged_nodes);
    RUN(test_mixed_scene);
    RUN(test_trace_stats);
    RUN(test_nonplanar_box_corners);
    RUN(test_split_references);
    RUN(test_slivers);
    return test_report();
}
