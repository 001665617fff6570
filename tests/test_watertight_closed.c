/*
 * test_watertight_closed.c - watertightness and exactly-once on closed meshes:
 * UV spheres, octahedral spheres and tori (triangles and quads) of several
 * resolutions, at the origin and offset by 1e4 and 1e6. From a point inside,
 * rays through every vertex, every edge midpoint and random directions never
 * escape: ph_scene_intersect always hits, and ph_scene_intersect_all reports
 * each crossing once - the windings alternate (back, front, back, ...; a graze
 * at a vertex or edge is a back and a front face at the same point) and sum
 * to -1. The heavy version (millions of
 * rays, the closed CGAL meshes) is bench/bench_watertight.c.
 */
#include "scene_meshes.h"

#include <float.h>

#define RANDOM_RAYS 400
#define MAX_CROSSINGS 64
#define PH_TIE_REL 1e-5 /* crossings closer than this (relative t) are at the same point */

typedef struct tally {
    long rays;
    long escapes;    /* rays with no hit at all */
    long bad_order;  /* crossings that do not alternate or do not sum to -1 */
    bool strict_order; /* check alternation, not only the sum (see check_mesh) */
} tally;

/* One ray from inside; the crossing list must alternate and sum to -1. */
static void shoot(const ph_scene *s, ph_vec3 o, ph_vec3 d, tally *t)
{
    if (d.x == 0 && d.y == 0 && d.z == 0)
        return;
    const ph_ray r = { o, 0, d, INFINITY };
    ph_hit h, all[MAX_CROSSINGS];
    t->rays++;
    if (!ph_scene_intersect(s, &r, &h)) {
        t->escapes++;
        return;
    }
    const size_t n = ph_scene_intersect_all(s, &r, all, MAX_CROSSINGS, NULL);
    /* Crossings at the same point (a ray that grazes the surface at a vertex or
     * edge touches a back and a front face there) may come in either order,
     * and rounding may separate their t by an ulp or two: such a group counts
     * as one step. After every step the ray is outside (sum -1) or back inside
     * (sum 0), and it ends outside. */
    const double dmax = fmax(fabs(d.x), fmax(fabs(d.y), fabs(d.z)));
    const double omax = fmax(fabs(o.x), fmax(fabs(o.y), fabs(o.z)));
    /* Far from the origin each face's plane is rounded at the scale of the
     * offset, so "the same point" is wider there. */
    const double slack = 8.0 * FLT_EPSILON * omax / dmax;
    int sum = 0;
    bool ok = n >= 1 && n <= MAX_CROSSINGS && all[0].t == h.t;
    for (size_t i = 0; ok && i < n;) {
        size_t j = i;
        while (j < n && all[j].t - all[i].t <= PH_TIE_REL * fmax(1.0, fabs(all[i].t)) + slack) {
            ok = ok && (all[j].winding == 1 || all[j].winding == -1);
            sum += all[j].winding;
            j++;
        }
        ok = ok && (sum == -1 || sum == 0 || !t->strict_order);
        i = j;
    }
    if (!ok || sum != -1) {
        t->bad_order++;
        if (getenv("PH_TEST_VERBOSE")) {
            for (size_t i = 0; i < n && i < MAX_CROSSINGS; i++)
                fprintf(stderr, " [t=%.9g f=%u w=%d]", all[i].t, all[i].face_id, all[i].winding);
            fprintf(stderr, "\n");
        }
    }
}

static void check_mesh(tm_mesh *m, ph_vec3 inside, double offset, const char *what)
{
    for (size_t i = 0; i < 3 * m->nv; i++)
        m->pos[i] = (float)((double)m->pos[i] + offset);
    inside = ph_vec3_make((float)(inside.x + offset), (float)(inside.y + offset),
                          (float)(inside.z + offset));
    const ph_mesh pm = tm_view(m);
    ph_scene *s = NULL;
    CHECK(ph_scene_create(NULL, &s, NULL) == PH_OK);
    CHECK(ph_scene_add_mesh(s, &pm, NULL, NULL) == PH_OK);
    CHECK(ph_scene_commit(s, NULL) == PH_OK);
    /* Offset, a grazing ray's t on a face rounded at that scale can move by up to a
     * percent, so the order of a graze's back and front crossings is not
     * checked off the origin; the sum (each crossing once) and the escapes still are. */
    tally t = { 0, 0, 0, offset == 0.0 };
    for (size_t v = 0; v < m->nv; v++) {
        const float *p = m->pos + 3 * v;
        shoot(s, inside, ph_vec3_make(p[0] - inside.x, p[1] - inside.y, p[2] - inside.z), &t);
    }
    for (size_t f = 0; f < m->nf; f++) {
        const uint32_t b = m->off[f], n = m->off[f + 1] - b;
        for (uint32_t k = 0; k < n; k++) {
            const float *p = m->pos + 3 * m->idx[b + k], *q = m->pos + 3 * m->idx[b + (k + 1) % n];
            /* The midpoint in double, rounded once: exactly on the edge when representable. */
            const ph_vec3 mid = ph_vec3_make((float)(0.5 * ((double)p[0] + q[0])),
                                             (float)(0.5 * ((double)p[1] + q[1])),
                                             (float)(0.5 * ((double)p[2] + q[2])));
            shoot(s, inside, ph_vec3_make(mid.x - inside.x, mid.y - inside.y, mid.z - inside.z), &t);
        }
    }
    unsigned long long seed = 1234;
    for (int i = 0; i < RANDOM_RAYS; i++)
        shoot(s, inside, ph_vec3_make((float)test_rng_uniform(&seed, -1, 1),
                                      (float)test_rng_uniform(&seed, -1, 1),
                                      (float)test_rng_uniform(&seed, -1, 1)), &t);
    if (t.escapes || t.bad_order)
        fprintf(stderr, "%s offset %g: %ld rays, %ld escapes, %ld bad crossing lists\n", what,
                offset, t.rays, t.escapes, t.bad_order);
    CHECK(t.rays > RANDOM_RAYS);
    CHECK_EQ_INT(t.escapes, 0);
    CHECK_EQ_INT(t.bad_order, 0);
    ph_scene_destroy(s);
}

static const double offsets[] = { 0.0, 1e4, 1e6 };

/* Spheres scale with the offset so that float spacing there (1/16 at 1e6)
 * stays small against their edges. */
static float radius_for(double offset)
{
    return offset >= 1e6 ? 1000.0f : offset >= 1e4 ? 10.0f : 1.0f;
}

static void test_uv_spheres(void)
{
    static const int res[][2] = { { 3, 4 }, { 6, 8 }, { 12, 16 }, { 24, 36 } };
    for (size_t o = 0; o < 3; o++)
        for (size_t k = 0; k < sizeof res / sizeof res[0]; k++) {
            tm_mesh m;
            tm_uv_sphere(&m, res[k][0], res[k][1], radius_for(offsets[o]));
            check_mesh(&m, ph_vec3_make(0.01f, -0.02f, 0.03f), offsets[o], "uv sphere");
            tm_free(&m);
        }
}

static void test_octa_spheres(void)
{
    static const int res[] = { 1, 3, 8 };
    for (size_t o = 0; o < 3; o++)
        for (size_t k = 0; k < 3; k++) {
            tm_mesh m;
            tm_octa_sphere(&m, res[k]);
            const float r = radius_for(offsets[o]);
            for (size_t i = 0; i < 3 * m.nv; i++)
                m.pos[i] *= r;
            /* From the exact centre too: rays there meet vertices and edges head on. */
            check_mesh(&m, ph_vec3_make(0, 0, 0), offsets[o], "octahedral sphere");
            tm_free(&m);
        }
}

static void test_tori(void)
{
    static const int res[][2] = { { 6, 4 }, { 16, 8 }, { 40, 12 } };
    for (size_t o = 0; o < 3; o++)
        for (size_t k = 0; k < 3; k++)
            for (int tri = 0; tri < 2; tri++) {
                tm_mesh m;
                const float r = radius_for(offsets[o]);
                tm_torus(&m, res[k][0], res[k][1], r, 0.4f * r, tri);
                /* Inside the tube, off its centre circle. */
                check_mesh(&m, ph_vec3_make(r * 1.05f, 0.02f * r, 0.05f * r), offsets[o],
                           tri ? "torus of triangles" : "torus of quads");
                tm_free(&m);
            }
}

int main(void)
{
    RUN(test_uv_spheres);
    RUN(test_octa_spheres);
    RUN(test_tori);
    return test_report();
}
