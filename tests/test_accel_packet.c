/*
 * test_accel_packet.c - the 8-ray form of the traversal (ph__bvh_trace8:
 * coherent rays as one packet, the others one by one) against the single-ray
 * scalar reference. On triangle, quad, hexagon and soup meshes, under both
 * fill rules and for every kernel this CPU can run, each lane of a group of
 * 8 gets the closest hit (t, face, u, v, winding) and the any-hit answer that
 * the scalar kernel gives that ray alone, bit for bit:
 *   - camera rows of 8 neighbouring directions from a common eye (packets);
 *   - shadow rows: neighbouring origins, one direction;
 *   - rows that cross an axis plane, so the packet's rays differ in their
 *     entry rows (the packet splits);
 *   - from inside closed meshes, rows aimed exactly at consecutive vertices
 *     and edge midpoints (none may escape);
 *   - rows in which single lanes have tmin < 0, a zero direction component,
 *     a NaN origin, a tmax short of their hit, a tmin beyond the nearest
 *     faces, or another origin;
 *   - groups of fewer than 8 rays;
 *   - incoherent rows (random origins and directions), which take no packet:
 *     their lanes are traced interleaved, each as if alone;
 *   - diffuse rows (neighbouring origins, directions of every octant), a
 *     packet whose rays test the boxes each on its own;
 *   - packets and incoherent rows from far away through the thin corners of
 *     boxes.
 */
#include "scene_meshes.h"

#include "accel/bvh.h"

#include <math.h>

static const char *const kernels[] = { "scalar", "avx2", "avx512" };
#define KERNELS 3

static void bvh_of(const tm_mesh *m, ph_bvh *bvh)
{
    ph_bvh_source *src = calloc(m->nf ? m->nf : 1, sizeof *src);
    for (size_t f = 0; f < m->nf; f++) {
        ph_bvh_source *s = &src[f];
        s->pos = m->pos;
        s->idx = m->idx + m->off[f];
        s->degree = m->off[f + 1] - m->off[f];
        s->mesh_id = 0;
        s->face_id = (uint32_t)f;
    }
    ph_bvh_params params = { PH_BUILD_QUALITY_DEFAULT, 1 };
    ph_error err = { 0 };
    CHECK_EQ_INT(ph__bvh_build(bvh, src, m->nf, &params, NULL, &err), PH_OK);
    free(src);
}

static uint32_t bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static bool same_hit(const ph_bvh_hit *a, const ph_bvh_hit *b)
{
    return bits(a->t) == bits(b->t) && bits(a->u) == bits(b->u) && bits(a->v) == bits(b->v) &&
           a->winding == b->winding && a->mesh_id == b->mesh_id && a->face_id == b->face_id;
}

typedef struct tally {
    long rays, hits, mismatches, escapes;
} tally;

/* A group of n <= 8 rays on every kernel against the scalar kernel ray by
 * ray (hits, and the preparation returned for each hit); with must_hit,
 * every ray that the preparation accepts must hit. */
static void check_group(ph_bvh *bvh, const ph_ray *rays, int n, ph_fill_rule rule, bool must_hit, tally *t)
{
    ph_rs_ray rs[8];
    ph_bvh_ray br[8];
    bool ok[8];
    for (int i = 0; i < n; i++)
        ok[i] = ph__bvh_ray_prepare(&rays[i], &rs[i], &br[i]);
    ph_wide_trace_fn saved = bvh->wide_trace;
    ph_wide_trace8_fn saved8 = bvh->wide_trace8;
    ph_wide_prepare8_fn savedp = bvh->wide_prepare8;
    ph_bvh_hit ref[8];
    bool ref_hit[8], ref_any[8];
    CHECK(ph__bvh_select_kernel(bvh, "scalar"));
    for (int i = 0; i < n; i++) {
        ref_hit[i] = ok[i] && ph__bvh_trace(bvh, &rs[i], &br[i], rule, 0, &ref[i], NULL);
        ref_any[i] = ok[i] && ph__bvh_trace(bvh, &rs[i], &br[i], rule, 1, NULL, NULL);
        t->rays++;
        t->hits += ref_hit[i];
        if (must_hit && ok[i] && !ref_hit[i])
            t->escapes++;
    }
    for (int k = 0; k < KERNELS; k++) {
        if (!ph__bvh_select_kernel(bvh, kernels[k]))
            continue;
        ph_bvh_hit got[8];
        ph_rs_ray grs[8];
        /* Poisoned, so that a kernel that leaves a field unwritten cannot
         * pass on the values of the kernel before it. */
        memset(got, 0xA5, sizeof got);
        memset(grs, 0xA5, sizeof grs);
        const unsigned closest = ph__bvh_trace8(bvh, rays, (unsigned)n, rule, 0, got, grs);
        const unsigned any = ph__bvh_trace8(bvh, rays, (unsigned)n, rule, 1, NULL, grs);
        for (int i = 0; i < n; i++) {
            const bool c = closest >> i & 1u, a = any >> i & 1u;
            if (c != ref_hit[i] || a != ref_any[i] || (c && !same_hit(&got[i], &ref[i])) ||
                (c && memcmp(&grs[i], &rs[i], sizeof rs[i]) != 0))
                t->mismatches++;
        }
        if ((closest | any) >> n)
            t->mismatches++;
    }
    bvh->wide_trace = saved;
    bvh->wide_trace8 = saved8;
    bvh->wide_prepare8 = savedp;
}

static ph_ray ray_to(ph_vec3 o, const float *p)
{
    ph_ray r = { o, 0.0f, { p[0] - o.x, p[1] - o.y, p[2] - o.z }, INFINITY };
    return r;
}

static void check_mesh(const char *name, const tm_mesh *m, const ph_vec3 *inside, int ninside,
                       unsigned long long seed)
{
    ph_bvh bvh;
    bvh_of(m, &bvh);
    for (int r = 0; r < 2; r++) {
        const ph_fill_rule rule = r ? PH_RULE_NONZERO : PH_RULE_EVEN_ODD;
        tally t = { 0, 0, 0, 0 };
        ph_ray g[8];
        /* Camera rows: an eye outside, 8 neighbouring pixels of a row, the
         * pixel step from coarse to fine. */
        for (int i = 0; i < 400; i++) {
            const ph_vec3 eye = { (float)test_rng_uniform(&seed, -3, 3), (float)test_rng_uniform(&seed, -3, 3),
                                  (float)test_rng_uniform(&seed, 2.5, 3.5) * (i % 2 ? 1.0f : -1.0f) };
            const float step = (float)(i % 3 == 0 ? 1e-2 : i % 3 == 1 ? 1e-3 : 1e-5);
            float p[3] = { (float)test_rng_uniform(&seed, -1, 1), (float)test_rng_uniform(&seed, -1, 1),
                           (float)test_rng_uniform(&seed, -1, 1) };
            for (int l = 0; l < 8; l++) {
                const float q[3] = { p[0] + step * (float)l, p[1], p[2] - 0.5f * step * (float)l };
                g[l] = ray_to(eye, q);
            }
            check_group(&bvh, g, 8, rule, false, &t);
            /* The same row across the plane x = eye.x: the direction's x
             * changes sign inside the packet (and is exactly 0 in lane 3). */
            for (int l = 0; l < 8; l++) {
                const float q[3] = { eye.x + step * (float)(l - 3), p[1], p[2] };
                g[l] = ray_to(eye, q);
            }
            check_group(&bvh, g, 8, rule, false, &t);
            /* Shadow rows: neighbouring origins (a packet of distinct
             * origins), one direction towards a light. */
            for (int l = 0; l < 8; l++) {
                const ph_ray sh = { { p[0] + step * (float)l, p[1] - 0.3f * step * (float)l, p[2] },
                                    i % 5 == 0 ? 1e-3f : 0.0f,
                                    { eye.x, eye.y, eye.z }, INFINITY };
                g[l] = sh;
            }
            check_group(&bvh, g, 8, rule, false, &t);
            /* Lanes that cannot join the packet or that end early. */
            for (int l = 0; l < 8; l++) {
                const float q[3] = { p[0] + step * (float)l, p[1] + step * (float)(l % 2), p[2] };
                g[l] = ray_to(eye, q);
            }
            const int odd = i % 8;
            switch (i % 7) {
            case 0: g[odd].tmin = -0.25f; break;
            case 1: g[odd].dir.y = 0.0f; break;
            case 2: g[odd].org.x = NAN; break;
            case 3: g[odd].tmax = 0.5f * sqrtf(eye.x * eye.x + eye.y * eye.y + eye.z * eye.z) /
                                  sqrtf(ph_vec3_dot(g[odd].dir, g[odd].dir)); break;
            case 4: g[odd].tmin = 1.0f; break;
            case 5: g[odd].org.z += 0.125f; break;
            default: g[odd].dir.x = (fabsf(g[odd].dir.y) + fabsf(g[odd].dir.z)) * 0x1p-23f; break;
            }
            check_group(&bvh, g, 8, rule, false, &t);
            /* A short group. */
            check_group(&bvh, g, 1 + i % 7, rule, false, &t);
            /* Incoherent rows: origins on a sphere around the mesh, each
             * towards its own point of the mesh's box, some ending early or
             * starting late (no packet; the lanes run interleaved). */
            for (int l = 0; l < 8; l++) {
                const double z = test_rng_uniform(&seed, -1, 1), a = test_rng_uniform(&seed, 0, 6.283185307179586);
                const double rad = sqrt(1.0 - z * z);
                const ph_vec3 o = { (float)(3.0 * rad * cos(a)), (float)(3.0 * rad * sin(a)), (float)(3.0 * z) };
                const float q[3] = { (float)test_rng_uniform(&seed, -1, 1), (float)test_rng_uniform(&seed, -1, 1),
                                     (float)test_rng_uniform(&seed, -1, 1) };
                g[l] = ray_to(o, q);
                if (l == i % 8)
                    g[l].tmax = (float)test_rng_uniform(&seed, 0.5, 1.0);
                if (l == (i + 3) % 8)
                    g[l].tmin = (float)test_rng_uniform(&seed, 0.5, 1.0);
            }
            check_group(&bvh, g, 8, rule, false, &t);
            /* Diffuse rows: neighbouring origins, directions of every octant
             * (a packet whose rays test the boxes each on its own), one of
             * them ending early; every other row from points on the mesh's
             * box, which some rays leave at once. */
            for (int l = 0; l < 8; l++) {
                double u[3];
                tm_random_dir(&seed, u);
                const float q[3] = { p[0] + step * (float)l, p[1] + 0.5f * step * (float)(l % 3),
                                     i % 2 ? p[2] : (p[2] < 0.0f ? -1.0f : 1.0f) };
                const ph_ray d = { { q[0], q[1], q[2] }, 0.0f, { (float)u[0], (float)u[1], (float)u[2] },
                                   l == i % 8 ? (float)test_rng_uniform(&seed, 0.05, 0.5) : INFINITY };
                g[l] = d;
            }
            check_group(&bvh, g, 8, rule, false, &t);
        }
        /* From inside, rows aimed exactly at consecutive vertices and edge
         * midpoints: every ray hits. */
        float *tg;
        const size_t nt = tm_exact_targets(m, &tg);
        for (int q = 0; q < ninside; q++)
            for (size_t i = 0; i < nt; i += 8) {
                const int n = nt - i < 8 ? (int)(nt - i) : 8;
                for (int l = 0; l < n; l++)
                    g[l] = ray_to(inside[q], tg + 3 * (i + (size_t)l));
                check_group(&bvh, g, n, rule, true, &t);
            }
        free(tg);
        if (t.mismatches || t.escapes)
            fprintf(stderr, "%s (%s): %ld rays, %ld mismatches, %ld escapes\n", name, r ? "nonzero" : "even-odd",
                    t.rays, t.mismatches, t.escapes);
        CHECK(t.hits > t.rays / 8);
        CHECK_EQ_INT(t.mismatches, 0);
        CHECK_EQ_INT(t.escapes, 0);
    }
    ph__bvh_free(&bvh, NULL);
}

static const ph_vec3 centre[2] = { { 0.0f, 0.0f, 0.0f }, { 0.1f, -0.05f, 0.07f } };

static void test_triangles(void)
{
    tm_mesh m;
    tm_uv_sphere(&m, 20, 32, 1.0f);
    check_mesh("uv sphere", &m, centre, 2, 1);
    tm_free(&m);
    /* An integer lattice: many edge functions exactly zero. */
    tm_octa_sphere(&m, 10);
    check_mesh("octahedral sphere", &m, centre, 2, 2);
    tm_free(&m);
}

static void test_polygons(void)
{
    tm_mesh m, tri;
    tm_cube(&m, 7, 0);
    check_mesh("quad cube", &m, centre, 2, 3);
    tm_free(&m);
    tm_octa_sphere(&tri, 6);
    tm_dual(&tri, &m);
    check_mesh("hexagon sphere", &m, centre, 2, 5);
    tm_free(&m);
    tm_free(&tri);
}

static void test_soup(void)
{
    tm_mesh m;
    tm_soup(&m, 3000, 99);
    check_mesh("triangle soup", &m, NULL, 0, 7);
    tm_free(&m);
}

/* Groups of 8 rays from far away through the thin corners of boxes (see
 * test_box_slivers in test_accel_simd.c): neighbouring origins, each lane
 * aimed at its own point inside a face, nearer and nearer one of its corners,
 * so the group is a packet whose rays cross the boxes in slivers where their
 * entry and exit lie a few ulps of t apart; and the same points from random
 * sides, whose lanes run interleaved. The packet's interval bounds and
 * its leaves' per-ray box tests are conservative like the single ray's (and
 * an interleaved lane's box tests are the single ray's), so
 * every lane gets the scalar kernel's answer, which the single-ray test
 * checks against a loop over every face. Scenes: each one-face scene of
 * tm_sliver_face (a leaf's box, the face's own) and a grid of copies of each
 * (inner nodes whose boxes have those corners too). */
static void test_box_slivers(void)
{
    unsigned long long seed = 57;
    tally t = { 0, 0, 0, 0 };
    for (int f = 0; f < TM_SLIVER_FACES; f++) {
        for (int grid = 0; grid < 2; grid++) {
            tm_mesh one, m;
            float c[3];
            const int d = tm_sliver_face(&one, f, c);
            tm_init(&m);
            const int n = grid ? 6 : 1;
            for (int gx = 0; gx < n; gx++)
                for (int gy = 0; gy < n; gy++) {
                    uint32_t v[4];
                    for (int k = 0; k < d; k++)
                        v[k] = tm_vertex(&m, one.pos[3 * k] + 3.0f * (float)gx, one.pos[3 * k + 1] + 3.0f * (float)gy,
                                         one.pos[3 * k + 2] + 0.5f * (float)(gx + gy));
                    tm_face(&m, v, (size_t)d);
                }
            ph_bvh bvh;
            bvh_of(&m, &bvh);
            for (size_t face = 0; face < m.nf; face++) {
                const float *q0 = m.pos + 3 * m.idx[m.off[face]];
                float cf[3];
                for (int a = 0; a < 3; a++)
                    cf[a] = c[a] + (q0[a] - one.pos[a]);
                for (int k = 0; k < d; k++) {
                    const float *q = m.pos + 3 * m.idx[m.off[face] + (uint32_t)k];
                    for (int j = 3; j <= 9; j += 3)
                        for (int e0 = 6; e0 <= 18; e0 += 4) {
                            float p[3];
                            tm_sliver_point(q, cf, e0, p);
                            const ph_ray lead = tm_far_ray_to(p, ldexp(1.0, j), &seed);
                            ph_ray g[8];
                            for (int l = 0; l < 8; l++) {
                                const ph_vec3 o = { lead.org.x + 0x1p-10f * (float)l, lead.org.y,
                                                    lead.org.z - 0x1p-11f * (float)l };
                                tm_sliver_point(q, cf, e0 + l, p);
                                g[l] = ray_to(o, p);
                            }
                            check_group(&bvh, g, 8, PH_RULE_NONZERO, false, &t);
                            /* The same points from random sides: no packet,
                             * the lanes interleaved. */
                            for (int l = 0; l < 8; l++) {
                                tm_sliver_point(q, cf, e0 + l, p);
                                g[l] = tm_far_ray_to(p, ldexp(1.0, j), &seed);
                            }
                            check_group(&bvh, g, 8, PH_RULE_NONZERO, false, &t);
                        }
                }
            }
            ph__bvh_free(&bvh, NULL);
            tm_free(&m);
            tm_free(&one);
        }
    }
    if (t.mismatches || !(t.hits > t.rays / 2))
        fprintf(stderr, "box slivers: %ld rays, %ld hit, %ld mismatches\n", t.rays, t.hits, t.mismatches);
    CHECK(t.hits > t.rays / 2);
    CHECK_EQ_INT(t.mismatches, 0);
}

int main(void)
{
    RUN(test_triangles);
    RUN(test_polygons);
    RUN(test_soup);
    RUN(test_box_slivers);
    return test_report();
}
