/*
 * test_geom_weights.c - barycentric, mean value, Wachspress and fan weights and
 * interpolation: partition of unity, linear reproduction, exactness on the
 * boundary, positivity, agreement on triangles, and defined answers for
 * hostile input.
 */
#include "test.h"

#include <polyhit/polyhit.h>

#define PI 3.14159265358979323846
#define MAXN 16

static ph_vec3 V(float x, float y, float z) { return ph_vec3_make(x, y, z); }

/* A plane frame in 3D: point = o + x u + y w, with u, w orthonormal and tilted
 * so that no coordinate axis is special. */
typedef struct frame { double o[3], u[3], w[3]; } frame;

static frame tilted_frame(void)
{
    frame f = { { 0.7, -1.3, 2.1 }, { 0, 0, 0 }, { 0, 0, 0 } };
    const double a = 0.6, b = 0.9; /* rotate (1,0,0), (0,1,0) about y by a then about x by b */
    const double u[3] = { cos(a), 0, -sin(a) };
    const double w0[3] = { 0, 1, 0 };
    for (int k = 0; k < 3; k++) {
        f.u[k] = u[k];
        f.w[k] = w0[k];
    }
    /* rotation about x by b applied to both */
    double t;
    t = f.u[1] * cos(b) - f.u[2] * sin(b); f.u[2] = f.u[1] * sin(b) + f.u[2] * cos(b); f.u[1] = t;
    t = f.w[1] * cos(b) - f.w[2] * sin(b); f.w[2] = f.w[1] * sin(b) + f.w[2] * cos(b); f.w[1] = t;
    return f;
}

static frame flat_frame(void)
{
    frame f = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } };
    return f;
}

static ph_vec3 place(const frame *f, double x, double y)
{
    return V((float)(f->o[0] + x * f->u[0] + y * f->w[0]), (float)(f->o[1] + x * f->u[1] + y * f->w[1]),
             (float)(f->o[2] + x * f->u[2] + y * f->w[2]));
}

/* Even-odd point-in-polygon on the 2D description, independent of the library. */
static bool inside_2d(const double (*q)[2], int n, double x, double y)
{
    bool in = false;
    for (int i = 0, j = n - 1; i < n; j = i++)
        if ((q[i][1] > y) != (q[j][1] > y) &&
            x < (q[j][0] - q[i][0]) * (y - q[i][1]) / (q[j][1] - q[i][1]) + q[i][0])
            in = !in;
    return in;
}

static double sum_w(const float *w, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += w[i];
    return s;
}

/* |sum w_i v_i - p|, the error of linear reproduction. */
static double reproduction_error(const ph_vec3 *v, const float *w, size_t n, ph_vec3 p)
{
    double s[3] = { 0, 0, 0 };
    for (size_t i = 0; i < n; i++) {
        s[0] += (double)w[i] * v[i].x;
        s[1] += (double)w[i] * v[i].y;
        s[2] += (double)w[i] * v[i].z;
    }
    return sqrt((s[0] - p.x) * (s[0] - p.x) + (s[1] - p.y) * (s[1] - p.y) +
                (s[2] - p.z) * (s[2] - p.z));
}

typedef ph_status (*weights_fn)(const ph_vec3 *, size_t, ph_vec3, float *);

/* ---------------------------------------------------------- barycentric */

/* Known weights of a right triangle; a point above the plane gets the weights
 * of its projection; at a vertex they are exactly a unit vector; a zero-area
 * triangle gives PH_ERROR_DEGENERATE and NaN. */
static void test_barycentric(void)
{
    const ph_vec3 a = V(0, 0, 0), b = V(4, 0, 0), c = V(0, 4, 0);
    float w[3];
    CHECK_EQ_INT(ph_weights_barycentric(a, b, c, V(1, 2, 0), w), PH_OK);
    CHECK_NEAR(w[0], 0.25, 1e-7);
    CHECK_NEAR(w[1], 0.25, 1e-7);
    CHECK_NEAR(w[2], 0.5, 1e-7);
    CHECK_EQ_INT(ph_weights_barycentric(a, b, c, V(1, 2, 7), w), PH_OK);
    CHECK_NEAR(w[2], 0.5, 1e-7);
    /* Outside: negative weights that still reproduce the point. */
    CHECK_EQ_INT(ph_weights_barycentric(a, b, c, V(5, 1, 0), w), PH_OK);
    CHECK_NEAR(w[0], -0.5, 1e-7);
    CHECK_NEAR(w[1], 1.25, 1e-7);
    CHECK_NEAR(w[2], 0.25, 1e-7);
    CHECK_EQ_INT(ph_weights_barycentric(a, b, c, b, w), PH_OK);
    CHECK(w[0] == 0.0f && w[1] == 1.0f && w[2] == 0.0f);
    CHECK_EQ_INT(ph_weights_barycentric(a, b, V(8, 0, 0), V(1, 0, 0), w), PH_ERROR_DEGENERATE);
    CHECK(isnan(w[0]) && isnan(w[1]) && isnan(w[2]));
    CHECK_EQ_INT(ph_weights_barycentric(a, b, c, V(1, 2, 0), NULL), PH_ERROR_INVALID_ARGUMENT);
}

/* --------------------------------------------- mean value: known values */

/* At the centre of a square every mean value weight is 1/4, whether the
 * square lies in z = 0 or is tilted in space; at the centre of a regular
 * 100000-gon each is 1/n (no allocation is needed for any n). */
static void test_mvc_square_centre(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    float w[4];
    CHECK_EQ_INT(ph_weights_mean_value(sq, 4, V(0.5f, 0.5f, 0), w), PH_OK);
    for (int i = 0; i < 4; i++)
        CHECK_NEAR(w[i], 0.25, 1e-7);
    frame f = tilted_frame();
    ph_vec3 tq[4] = { place(&f, -1, -1), place(&f, 1, -1), place(&f, 1, 1), place(&f, -1, 1) };
    CHECK_EQ_INT(ph_weights_mean_value(tq, 4, place(&f, 0, 0), w), PH_OK);
    for (int i = 0; i < 4; i++)
        CHECK_NEAR(w[i], 0.25, 1e-6);

    enum { BIG = 100000 };
    ph_vec3 *ring = malloc(BIG * sizeof *ring);
    float *wb = malloc(BIG * sizeof *wb);
    CHECK(ring && wb);
    if (ring && wb) {
        for (int i = 0; i < BIG; i++)
            ring[i] = V((float)cos(2 * PI * i / BIG), (float)sin(2 * PI * i / BIG), 0.0f);
        CHECK_EQ_INT(ph_weights_mean_value(ring, BIG, V(0, 0, 0), wb), PH_OK);
        double lo = 1, hi = 0;
        for (int i = 0; i < BIG; i++) {
            lo = fmin(lo, wb[i]);
            hi = fmax(hi, wb[i]);
        }
        CHECK_NEAR(lo * BIG, 1.0, 1e-3);
        CHECK_NEAR(hi * BIG, 1.0, 1e-3);
        CHECK_NEAR(sum_w(wb, BIG), 1.0, 1e-4);
    }
    free(ring);
    free(wb);
}

/* --------------------------------------------- random polygons and points */

typedef enum shape { SHAPE_CONVEX, SHAPE_STAR, SHAPE_L } shape;

/* A random polygon described in 2D: convex (points of an ellipse at sorted
 * random angles), star-shaped (random radii at jittered angles) or the L. */
static int random_polygon(unsigned long long *s, shape kind, double (*q)[2])
{
    if (kind == SHAPE_L) {
        static const double ell[6][2] = { { 0, 0 }, { 2, 0 }, { 2, 1 }, { 1, 1 }, { 1, 2 }, { 0, 2 } };
        memcpy(q, ell, sizeof ell);
        return 6;
    }
    const int n = 3 + (int)(test_rng_next(s) % (MAXN - 3));
    const double ax = test_rng_uniform(s, 0.5, 2), ay = test_rng_uniform(s, 0.5, 2);
    for (int i = 0; i < n; i++) {
        const double t = 2 * PI * (i + test_rng_uniform(s, 0.05, 0.95)) / n;
        const double r = kind == SHAPE_STAR ? test_rng_uniform(s, 0.3, 1.0) : 1.0;
        q[i][0] = ax * r * cos(t);
        q[i][1] = ay * r * sin(t);
    }
    return n;
}

/* Partition of unity and linear reproduction (sum w_i v_i = p, and an affine
 * attribute f = <g, v> + c interpolates to f(p)) at random points inside random
 * polygons placed in a tilted plane; positivity inside convex polygons. */
static void check_random(weights_fn fn, const shape *kinds, int nkinds, bool expect_positive)
{
    unsigned long long s = 12345;
    const frame f = tilted_frame();
    int bad_sum = 0, bad_rep = 0, bad_attr = 0, bad_sign = 0, bad_status = 0, points = 0;
    for (int trial = 0; trial < 300; trial++) {
        const shape kind = kinds[trial % nkinds];
        double q[MAXN][2];
        const int n = random_polygon(&s, kind, q);
        ph_vec3 v[MAXN];
        float attr[MAXN];
        for (int i = 0; i < n; i++) {
            v[i] = place(&f, q[i][0], q[i][1]);
            attr[i] = 0.3f * v[i].x - 1.7f * v[i].y + 0.5f * v[i].z + 2.0f;
        }
        for (int k = 0; k < 20; k++) {
            double x, y;
            do {
                x = test_rng_uniform(&s, -2, 2);
                y = test_rng_uniform(&s, -2, 2);
            } while (!inside_2d(q, n, x, y));
            const ph_vec3 p = place(&f, x, y);
            float w[MAXN], out;
            points++;
            if (fn(v, (size_t)n, p, w) != PH_OK) {
                bad_status++;
                continue;
            }
            bad_sum += fabs(sum_w(w, (size_t)n) - 1.0) > 1e-5;
            bad_rep += reproduction_error(v, w, (size_t)n, p) > 1e-5;
            ph_interpolate(w, (size_t)n, attr, 1, &out);
            bad_attr += fabs(out - (0.3f * p.x - 1.7f * p.y + 0.5f * p.z + 2.0f)) > 2e-5;
            for (int i = 0; expect_positive && i < n; i++)
                bad_sign += !(w[i] > 0.0f);
        }
    }
    CHECK(points == 6000);
    CHECK_EQ_INT(bad_status, 0);
    CHECK_EQ_INT(bad_sum, 0);
    CHECK_EQ_INT(bad_rep, 0);
    CHECK_EQ_INT(bad_attr, 0);
    CHECK_EQ_INT(bad_sign, 0);
}

static void test_mvc_random_convex(void)
{
    const shape k[1] = { SHAPE_CONVEX };
    check_random(ph_weights_mean_value, k, 1, true);
}

static void test_mvc_random_nonconvex(void)
{
    const shape k[2] = { SHAPE_STAR, SHAPE_L };
    check_random(ph_weights_mean_value, k, 2, false);
}

static void test_wachspress_random_convex(void)
{
    const shape k[1] = { SHAPE_CONVEX };
    check_random(ph_weights_wachspress, k, 1, true);
}

/* Fan weights reproduce linear functions too (they are barycentric in some
 * fan triangle) on convex polygons. */
static void test_fan_random_convex(void)
{
    const shape k[1] = { SHAPE_CONVEX };
    check_random(ph_weights_fan, k, 1, false);
}

/* ------------------------------------------------------ the boundary */

/* At every vertex the weights are exactly the unit vector, for planar
 * polygons in z = 0 and tilted in space, convex or not. */
static void check_vertices(weights_fn fn, shape kind)
{
    unsigned long long s = 99;
    const frame frames[2] = { flat_frame(), tilted_frame() };
    int bad = 0;
    for (int trial = 0; trial < 40; trial++) {
        double q[MAXN][2];
        const int n = random_polygon(&s, kind, q);
        ph_vec3 v[MAXN];
        for (int i = 0; i < n; i++)
            v[i] = place(&frames[trial % 2], q[i][0], q[i][1]);
        for (int i = 0; i < n; i++) {
            float w[MAXN];
            if (fn(v, (size_t)n, v[i], w) != PH_OK) {
                bad++;
                continue;
            }
            for (int j = 0; j < n; j++)
                bad += w[j] != (j == i ? 1.0f : 0.0f);
        }
    }
    CHECK_EQ_INT(bad, 0);
}

static void test_mvc_vertices(void)
{
    check_vertices(ph_weights_mean_value, SHAPE_CONVEX);
    check_vertices(ph_weights_mean_value, SHAPE_STAR);
    check_vertices(ph_weights_mean_value, SHAPE_L);
}

static void test_wachspress_vertices(void)
{
    check_vertices(ph_weights_wachspress, SHAPE_CONVEX);
}

/* On an edge only the edge's two weights are non-zero and they are linear in
 * the position: (1 - t, t) at v_i + t (v_i+1 - v_i). Points with dyadic t on
 * a polygon with small-integer coordinates in z = 0 are exactly on the edge, so
 * the other weights are exactly 0; on a tilted polygon the rounded points are
 * within a float ulp of the edge, and the other weights are tiny. */
static void check_edges(weights_fn fn, const ph_vec3 *v, int n, bool exact)
{
    int bad_zero = 0, bad_lin = 0, bad_status = 0;
    for (int i = 0; i < n; i++) {
        const ph_vec3 a = v[i], b = v[(i + 1) % n];
        for (int k = 1; k < 16; k++) {
            const float t = (float)k / 16.0f;
            const ph_vec3 p = V(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z));
            float w[MAXN];
            if (fn(v, (size_t)n, p, w) != PH_OK) {
                bad_status++;
                continue;
            }
            for (int j = 0; j < n; j++)
                if (j != i && j != (i + 1) % n)
                    bad_zero += exact ? w[j] != 0.0f : fabsf(w[j]) > 1e-5f;
            bad_lin += fabs(w[i] - (1.0 - t)) > 1e-5 || fabs(w[(i + 1) % n] - t) > 1e-5;
        }
    }
    CHECK_EQ_INT(bad_status, 0);
    CHECK_EQ_INT(bad_zero, 0);
    CHECK_EQ_INT(bad_lin, 0);
}

static void test_edges(void)
{
    const ph_vec3 hex[6] = { V(2, 0, 0), V(4, 1, 0), V(4, 3, 0), V(2, 4, 0), V(0, 3, 0), V(0, 1, 0) };
    const ph_vec3 ell[6] = { V(0, 0, 0), V(2, 0, 0), V(2, 1, 0), V(1, 1, 0), V(1, 2, 0), V(0, 2, 0) };
    const frame f = tilted_frame();
    ph_vec3 thex[6], tell[6];
    for (int i = 0; i < 6; i++) {
        thex[i] = place(&f, hex[i].x, hex[i].y);
        tell[i] = place(&f, ell[i].x, ell[i].y);
    }
    check_edges(ph_weights_mean_value, hex, 6, true);
    check_edges(ph_weights_mean_value, ell, 6, true);
    check_edges(ph_weights_mean_value, thex, 6, false);
    check_edges(ph_weights_mean_value, tell, 6, false);
    check_edges(ph_weights_wachspress, hex, 6, true);
    check_edges(ph_weights_wachspress, thex, 6, false);
}

/* Approaching an edge from inside, the weights tend continuously to the edge's
 * linear interpolation (the stable formula has no cancellation there). */
static void test_near_edge(void)
{
    const ph_vec3 hex[6] = { V(2, 0, 0), V(4, 1, 0), V(4, 3, 0), V(2, 4, 0), V(0, 3, 0), V(0, 1, 0) };
    const weights_fn fns[2] = { ph_weights_mean_value, ph_weights_wachspress };
    for (int f = 0; f < 2; f++) {
        for (int e = 3; e <= 30; e += 3) {
            const float d = ldexpf(1.0f, -e);
            float w[6];
            /* Edge 0 runs from (2,0) to (4,1); step towards the inside by d. */
            const ph_vec3 p = V(3.0f - 0.5f * d, 0.5f + d, 0.0f);
            CHECK_EQ_INT(fns[f](hex, 6, p, w), PH_OK);
            CHECK_NEAR(sum_w(w, 6), 1.0, 1e-6);
            CHECK(reproduction_error(hex, w, 6, p) < 1e-5);
            if (e >= 15) {
                CHECK_NEAR(w[0], 0.5, 1e-3);
                CHECK_NEAR(w[1], 0.5, 1e-3);
            }
        }
    }
}

/* -------------------------------------------------- triangles and others */

/* On a triangle mean value, Wachspress, fan and barycentric weights are the
 * same function; on a generic quadrilateral mean value and Wachspress differ
 * (so neither is computed by the other). */
static void test_triangle_agreement(void)
{
    unsigned long long s = 4242;
    int bad = 0;
    for (int trial = 0; trial < 500; trial++) {
        ph_vec3 t[3];
        for (int i = 0; i < 3; i++)
            t[i] = V((float)test_rng_uniform(&s, -3, 3), (float)test_rng_uniform(&s, -3, 3),
                     (float)test_rng_uniform(&s, -3, 3));
        const double u = test_rng_uniform(&s, 0, 1), r = test_rng_uniform(&s, 0, 1 - u);
        const ph_vec3 p = V((float)(t[0].x + u * (t[1].x - t[0].x) + r * (t[2].x - t[0].x)),
                            (float)(t[0].y + u * (t[1].y - t[0].y) + r * (t[2].y - t[0].y)),
                            (float)(t[0].z + u * (t[1].z - t[0].z) + r * (t[2].z - t[0].z)));
        float wb[3], wm[3], ww[3], wf[3];
        if (ph_weights_barycentric(t[0], t[1], t[2], p, wb) != PH_OK)
            continue;
        if (ph_polygon_area(t, 3) < 0.1f)
            continue; /* slivers magnify rounding; the identity is about the formulas */
        CHECK_EQ_INT(ph_weights_mean_value(t, 3, p, wm), PH_OK);
        CHECK_EQ_INT(ph_weights_wachspress(t, 3, p, ww), PH_OK);
        CHECK_EQ_INT(ph_weights_fan(t, 3, p, wf), PH_OK);
        for (int i = 0; i < 3; i++)
            bad += fabsf(wm[i] - wb[i]) > 1e-4f || fabsf(ww[i] - wb[i]) > 1e-4f ||
                   fabsf(wf[i] - wb[i]) > 1e-6f;
    }
    CHECK_EQ_INT(bad, 0);

    const ph_vec3 quad[4] = { V(0, 0, 0), V(3, 0, 0), V(2, 2, 0), V(0, 1, 0) };
    float wm[4], ww[4];
    CHECK_EQ_INT(ph_weights_mean_value(quad, 4, V(1, 1, 0), wm), PH_OK);
    CHECK_EQ_INT(ph_weights_wachspress(quad, 4, V(1, 1, 0), ww), PH_OK);
    double diff = 0;
    for (int i = 0; i < 4; i++)
        diff = fmax(diff, fabs(wm[i] - ww[i]));
    CHECK(diff > 1e-3);
}

/* Independent references in 2D: Floater's 2003 definition with angles,
 * w_i = (tan(a_i-1 / 2) + tan(a_i / 2)) / |v_i - p|, and Wachspress's
 * w_i = C_i / (A_i-1 A_i) with triangle areas; the library's stable forms agree
 * with them at random interior points of random star-shaped (mean value) and
 * convex (Wachspress) polygons. */
static void reference_weights(const double (*q)[2], int n, double x, double y, double *mv,
                              double *wp)
{
    double smv = 0, swp = 0;
    for (int i = 0; i < n; i++) {
        const int h = (i + n - 1) % n, j = (i + 1) % n;
        const double ax = q[h][0] - x, ay = q[h][1] - y, bx = q[i][0] - x, by = q[i][1] - y;
        const double cx = q[j][0] - x, cy = q[j][1] - y;
        const double a0 = atan2(ax * by - ay * bx, ax * bx + ay * by);
        const double a1 = atan2(bx * cy - by * cx, bx * cx + by * cy);
        mv[i] = (tan(a0 / 2) + tan(a1 / 2)) / sqrt(bx * bx + by * by);
        const double c = 0.5 * ((q[i][0] - q[h][0]) * (q[j][1] - q[i][1]) -
                                (q[i][1] - q[h][1]) * (q[j][0] - q[i][0]));
        wp[i] = c / (0.5 * (ax * by - ay * bx) * 0.5 * (bx * cy - by * cx));
        smv += mv[i];
        swp += wp[i];
    }
    for (int i = 0; i < n; i++) {
        mv[i] /= smv;
        wp[i] /= swp;
    }
}

static void test_reference_values(void)
{
    unsigned long long s = 31337;
    double worst_mv = 0, worst_wp = 0;
    for (int trial = 0; trial < 200; trial++) {
        const shape kind = trial % 2 ? SHAPE_STAR : SHAPE_CONVEX;
        double q[MAXN][2];
        const int n = random_polygon(&s, kind, q);
        ph_vec3 v[MAXN];
        for (int i = 0; i < n; i++)
            v[i] = V((float)q[i][0], (float)q[i][1], 0.0f);
        for (int i = 0; i < n; i++) { /* use the float vertices in the reference too */
            q[i][0] = v[i].x;
            q[i][1] = v[i].y;
        }
        for (int k = 0; k < 10; k++) {
            double x, y;
            do {
                x = (float)test_rng_uniform(&s, -2, 2);
                y = (float)test_rng_uniform(&s, -2, 2);
            } while (!inside_2d(q, n, x, y));
            double mv[MAXN], wp[MAXN];
            reference_weights(q, n, x, y, mv, wp);
            float w[MAXN];
            CHECK_EQ_INT(ph_weights_mean_value(v, (size_t)n, V((float)x, (float)y, 0), w), PH_OK);
            for (int i = 0; i < n; i++)
                worst_mv = fmax(worst_mv, fabs(w[i] - mv[i]));
            if (kind != SHAPE_CONVEX)
                continue;
            CHECK_EQ_INT(ph_weights_wachspress(v, (size_t)n, V((float)x, (float)y, 0), w), PH_OK);
            for (int i = 0; i < n; i++)
                worst_wp = fmax(worst_wp, fabs(w[i] - wp[i]));
        }
    }
    printf("largest difference from the reference: mean value %.3g, Wachspress %.3g\n",
           worst_mv, worst_wp);
    CHECK(worst_mv < 1e-6);
    CHECK(worst_wp < 1e-6);
}

/* Mean value weights do not depend on where the polygon is in space: the
 * same 2D star placed flat and tilted gives the same weights. */
static void test_mvc_placement_invariance(void)
{
    unsigned long long s = 77;
    double q[MAXN][2];
    const int n = random_polygon(&s, SHAPE_STAR, q);
    const frame a = flat_frame(), b = tilted_frame();
    ph_vec3 va[MAXN], vb[MAXN];
    for (int i = 0; i < n; i++) {
        va[i] = place(&a, q[i][0], q[i][1]);
        vb[i] = place(&b, q[i][0], q[i][1]);
    }
    double worst = 0;
    for (int k = 0; k < 50; k++) {
        double x, y;
        do {
            x = test_rng_uniform(&s, -2, 2);
            y = test_rng_uniform(&s, -2, 2);
        } while (!inside_2d(q, n, x, y));
        float wa[MAXN], wb[MAXN];
        CHECK_EQ_INT(ph_weights_mean_value(va, (size_t)n, place(&a, x, y), wa), PH_OK);
        CHECK_EQ_INT(ph_weights_mean_value(vb, (size_t)n, place(&b, x, y), wb), PH_OK);
        for (int i = 0; i < n; i++)
            worst = fmax(worst, fabs(wa[i] - wb[i]));
    }
    CHECK(worst < 1e-5);
}

/* Fan weights on a convex pentagon: a point inside fan triangle (v0, v_i,
 * v_i+1) gets exactly that triangle's barycentric weights and zeros elsewhere;
 * a point outside every fan triangle gets the least-negative triangle's. */
static void test_fan_pentagon(void)
{
    ph_vec3 v[5];
    for (int i = 0; i < 5; i++)
        v[i] = V((float)cos(2 * PI * i / 5), (float)sin(2 * PI * i / 5), 0.0f);
    for (int i = 1; i <= 3; i++) {
        /* Centroid of fan triangle i. */
        const ph_vec3 c = V((v[0].x + v[i].x + v[i + 1].x) / 3, (v[0].y + v[i].y + v[i + 1].y) / 3, 0);
        float w[5], wb[3];
        CHECK_EQ_INT(ph_weights_fan(v, 5, c, w), PH_OK);
        CHECK_EQ_INT(ph_weights_barycentric(v[0], v[i], v[i + 1], c, wb), PH_OK);
        for (int j = 0; j < 5; j++) {
            const float expect = j == 0 ? wb[0] : j == i ? wb[1] : j == i + 1 ? wb[2] : 0.0f;
            CHECK(w[j] == expect);
        }
        CHECK_NEAR(w[0], 1.0 / 3, 1e-6);
    }
    /* Just outside edge (v2, v3), beyond fan triangle 2. */
    const ph_vec3 out = V(0.5f * (v[2].x + v[3].x) - 0.1f, 0.5f * (v[2].y + v[3].y), 0);
    float w[5];
    CHECK_EQ_INT(ph_weights_fan(v, 5, out, w), PH_OK);
    CHECK(w[1] == 0.0f && w[4] == 0.0f);
    CHECK(w[2] < 0.0f || w[3] < 0.0f || w[0] < 0.0f);
    CHECK(reproduction_error(v, w, 5, out) < 1e-6);
    /* A fan whose first triangle is a sliver skips it. */
    const ph_vec3 coll[4] = { V(0, 0, 0), V(1, 0, 0), V(2, 0, 0), V(1, 1, 0) };
    float wc[4];
    CHECK_EQ_INT(ph_weights_fan(coll, 4, V(1, 0.5f, 0), wc), PH_OK);
    CHECK(wc[1] == 0.0f);
    CHECK(reproduction_error(coll, wc, 4, V(1, 0.5f, 0)) < 1e-6);
}

/* The dispatcher gives each kind's own weights, and barycentric needs n == 3. */
static void test_dispatch_and_names(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    const ph_vec3 p = V(0.2f, 0.7f, 0);
    const ph_weights_kind kinds[3] = { PH_WEIGHTS_MEAN_VALUE, PH_WEIGHTS_WACHSPRESS, PH_WEIGHTS_FAN };
    const weights_fn fns[3] = { ph_weights_mean_value, ph_weights_wachspress, ph_weights_fan };
    for (int k = 0; k < 3; k++) {
        float a[4], b[4];
        CHECK_EQ_INT(ph_polygon_weights(kinds[k], sq, 4, p, a), PH_OK);
        CHECK_EQ_INT(fns[k](sq, 4, p, b), PH_OK);
        CHECK(memcmp(a, b, sizeof a) == 0);
    }
    float w[4];
    CHECK_EQ_INT(ph_polygon_weights(PH_WEIGHTS_BARYCENTRIC, sq, 4, p, w), PH_ERROR_INVALID_ARGUMENT);
    CHECK(isnan(w[0]));
    CHECK_EQ_INT(ph_polygon_weights(PH_WEIGHTS_BARYCENTRIC, sq, 3, p, w), PH_OK);
    CHECK_NEAR(sum_w(w, 3), 1.0, 1e-7);
    CHECK_EQ_INT(ph_polygon_weights((ph_weights_kind)42, sq, 4, p, w), PH_ERROR_INVALID_ARGUMENT);

    CHECK(strcmp(ph_weights_name(PH_WEIGHTS_BARYCENTRIC), "barycentric") == 0);
    CHECK(strcmp(ph_weights_name(PH_WEIGHTS_MEAN_VALUE), "mean-value") == 0);
    CHECK(strcmp(ph_weights_name(PH_WEIGHTS_WACHSPRESS), "wachspress") == 0);
    CHECK(strcmp(ph_weights_name(PH_WEIGHTS_FAN), "fan") == 0);
    CHECK_STR_CONTAINS(ph_weights_name((ph_weights_kind)42), "unknown");
}

/* --------------------------------------------------------- interpolation */

/* The lecture's red/green/blue triangle: the interpolated colour equals the
 * weights; uv = (x, y) on a square is reproduced by mean value weights;
 * normals are renormalised, and cancelling normals give the zero vector. */
static void test_interpolation(void)
{
    const ph_vec3 a = V(0, 0, 0), b = V(1, 0, 0), c = V(0, 1, 0);
    const float rgb[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    float w[3], col[3];
    CHECK_EQ_INT(ph_weights_barycentric(a, b, c, V(0.2f, 0.3f, 0), w), PH_OK);
    ph_interpolate(w, 3, rgb, 3, col);
    CHECK_NEAR(col[0], 0.5, 1e-6);
    CHECK_NEAR(col[1], 0.2, 1e-6);
    CHECK_NEAR(col[2], 0.3, 1e-6);

    const ph_vec3 sq[4] = { V(0, 0, 0), V(2, 0, 0), V(2, 2, 0), V(0, 2, 0) };
    const float uv[8] = { 0, 0, 1, 0, 1, 1, 0, 1 };
    float ws[4], t[2];
    CHECK_EQ_INT(ph_weights_mean_value(sq, 4, V(0.5f, 1.5f, 0), ws), PH_OK);
    ph_interpolate(ws, 4, uv, 2, t);
    CHECK_NEAR(t[0], 0.25, 1e-6);
    CHECK_NEAR(t[1], 0.75, 1e-6);

    const ph_vec3 nrm[3] = { V(1, 0, 0), V(0, 1, 0), V(0, 0, 2) };
    const float half[3] = { 0.5f, 0.5f, 0.0f };
    ph_vec3 n = ph_interpolate_normal(half, 3, nrm);
    CHECK_NEAR(n.x, sqrt(0.5), 1e-6);
    CHECK_NEAR(n.y, sqrt(0.5), 1e-6);
    CHECK_NEAR(ph_vec3_length(n), 1.0, 1e-6);
    const float thirds[3] = { 1.0f / 3, 1.0f / 3, 1.0f / 3 };
    n = ph_interpolate_normal(thirds, 3, nrm);
    CHECK_NEAR(ph_vec3_length(n), 1.0, 1e-6);
    CHECK(n.z > n.x); /* the longer normal weighs more before renormalising */
    const ph_vec3 opp[2] = { V(0, 0, 1), V(0, 0, -1) };
    n = ph_interpolate_normal(half, 2, opp);
    CHECK(n.x == 0 && n.y == 0 && n.z == 0);
    n = ph_interpolate_normal(NULL, 2, opp);
    CHECK(n.x == 0 && n.y == 0 && n.z == 0);
    float z[2] = { 5, 5 };
    ph_interpolate(NULL, 3, rgb, 2, z);
    CHECK(z[0] == 0 && z[1] == 0);
    ph_interpolate(w, 3, rgb, 3, NULL); /* no output: nothing happens, no crash */
}

/* --------------------------------------------------------- hostile input */

/* NaN and Inf in p or in a vertex, zero-area polygons, too few vertices and
 * NULL pointers give a status and NaN weights (or leave w untouched when it is
 * NULL), never a crash; NaN weights interpolate to NaN and to a zero normal. */
static void test_hostile(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    const ph_vec3 nan_sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, NAN, 0), V(0, 1, 0) };
    const ph_vec3 inf_sq[4] = { V(0, 0, 0), V(INFINITY, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    const ph_vec3 line[4] = { V(0, 0, 0), V(1, 0, 0), V(2, 0, 0), V(3, 0, 0) };
    const weights_fn fns[3] = { ph_weights_mean_value, ph_weights_wachspress, ph_weights_fan };
    for (int k = 0; k < 3; k++) {
        float w[4];
        CHECK_EQ_INT(fns[k](sq, 4, V(NAN, 0.5f, 0), w), PH_ERROR_DEGENERATE);
        CHECK(isnan(w[0]) && isnan(w[3]));
        CHECK_EQ_INT(fns[k](sq, 4, V(0.5f, INFINITY, 0), w), PH_ERROR_DEGENERATE);
        CHECK(isnan(w[1]));
        CHECK(fns[k](nan_sq, 4, V(0.5f, 0.5f, 0), w) != PH_OK);
        CHECK(fns[k](inf_sq, 4, V(0.5f, 0.5f, 0), w) != PH_OK);
        CHECK_EQ_INT(fns[k](line, 4, V(0.5f, 0.0f, 0), w), PH_ERROR_DEGENERATE);
        CHECK(isnan(w[2]));
        CHECK_EQ_INT(fns[k](sq, 2, V(0.5f, 0.5f, 0), w), PH_ERROR_INVALID_ARGUMENT);
        CHECK_EQ_INT(fns[k](NULL, 4, V(0.5f, 0.5f, 0), w), PH_ERROR_INVALID_ARGUMENT);
        CHECK_EQ_INT(fns[k](sq, 4, V(0.5f, 0.5f, 0), NULL), PH_ERROR_INVALID_ARGUMENT);
        /* Huge coordinates within the supported range (PH_COORD_LIMIT, about
         * 4.6e18) work; beyond it the polygon is rejected, as intersection does. */
        const ph_vec3 big[4] = { V(0, 0, 0), V(4e18f, 0, 0), V(4e18f, 4e18f, 0), V(0, 4e18f, 0) };
        CHECK_EQ_INT(fns[k](big, 4, V(1e18f, 2e18f, 0), w), PH_OK);
        CHECK_NEAR(sum_w(w, 4), 1.0, 1e-5);
        const ph_vec3 huge[4] = { V(0, 0, 0), V(1e30f, 0, 0), V(1e30f, 1e30f, 0), V(0, 1e30f, 0) };
        CHECK_EQ_INT(fns[k](huge, 4, V(2.5e29f, 5e29f, 0), w), PH_ERROR_DEGENERATE);
    }
    float w[3];
    CHECK_EQ_INT(ph_weights_barycentric(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(NAN, 0, 0), w),
                 PH_ERROR_DEGENERATE);
    CHECK(isnan(w[0]));
    CHECK_EQ_INT(ph_weights_barycentric(V(0, 0, 0), V(INFINITY, 0, 0), V(0, 1, 0), V(0, 0, 0), w),
                 PH_ERROR_DEGENERATE);
    const float attr[3] = { 1, 2, 3 };
    float out;
    ph_interpolate(w, 3, attr, 1, &out);
    CHECK(isnan(out));
    const ph_vec3 nrm[3] = { V(0, 0, 1), V(0, 0, 1), V(0, 0, 1) };
    const ph_vec3 n = ph_interpolate_normal(w, 3, nrm);
    CHECK(n.x == 0 && n.y == 0 && n.z == 0);

    /* Outside a polygon, on the line of an edge, Wachspress has a pole. */
    float ww[4];
    CHECK_EQ_INT(ph_weights_wachspress(sq, 4, V(2, 0, 0), ww), PH_ERROR_DEGENERATE);
    CHECK(isnan(ww[0]));
    /* Mean value weights exist there. */
    CHECK_EQ_INT(ph_weights_mean_value(sq, 4, V(2, 0, 0), ww), PH_OK);
    CHECK(reproduction_error(sq, ww, 4, V(2, 0, 0)) < 1e-5);
}

int main(void)
{
    RUN(test_barycentric);
    RUN(test_mvc_square_centre);
    RUN(test_mvc_random_convex);
    RUN(test_mvc_random_nonconvex);
    RUN(test_wachspress_random_convex);
    RUN(test_fan_random_convex);
    RUN(test_mvc_vertices);
    RUN(test_wachspress_vertices);
    RUN(test_edges);
    RUN(test_near_edge);
    RUN(test_triangle_agreement);
    RUN(test_reference_values);
    RUN(test_mvc_placement_invariance);
    RUN(test_fan_pentagon);
    RUN(test_dispatch_and_names);
    RUN(test_interpolation);
    RUN(test_hostile);
    return test_report();
}
