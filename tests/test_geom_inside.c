/*
 * test_geom_inside.c - step 3 of the lecture and the whole-ray tests: the
 * dominant-axis projection, the signed area, the half-space test (and the
 * slide's buggy version), crossing, winding number, barycentric, Moller-
 * Trumbore and ph_intersect_polygon with every method. Covers agreement on
 * random convex polygons, self-intersecting polygons, shared edges and
 * vertices, negative dominant normal components, the interval ends, the
 * pbrt-v4 collinear triangle, the Moller-Trumbore diagonal leak, and NaN/Inf.
 */
#include "test.h"

#include <polyhit/polyhit.h>

#define PI 3.14159265358979323846

static ph_vec3 V(float x, float y, float z) { return ph_vec3_make(x, y, z); }

static ph_ray R(ph_vec3 o, ph_vec3 d, float tmin, float tmax)
{
    ph_ray r = { o, tmin, d, tmax };
    return r;
}

static ph_polygon P(const ph_vec3 *v, size_t n)
{
    ph_polygon p = { v, n, NULL, 0 };
    return p;
}

static ph_vec3 newell_unit(const ph_vec3 *v, size_t n)
{
    return ph_vec3_normalize(ph_polygon_newell_normal(v, n));
}

/* Every point-inside test that applies to a polygon of n vertices, as a bit
 * mask: 1 half-space, 2 crossing, 4 winding, 8 barycentric (n == 3 only). */
static int inside_mask(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p)
{
    int m = 0;
    if (ph_inside_half_space(v, n, normal, p)) m |= 1;
    if (ph_inside_crossing(v, n, normal, p)) m |= 2;
    if (ph_inside_winding(v, n, normal, p)) m |= 4;
    if (n == 3 && ph_inside_barycentric(v[0], v[1], v[2], p, NULL)) m |= 8;
    return m;
}

static int all_mask(size_t n) { return n == 3 ? 15 : 7; }

static bool method_applies(ph_method m, size_t n)
{
    return (m != PH_METHOD_BARYCENTRIC && m != PH_METHOD_MOLLER_TRUMBORE) || n == 3;
}

/* A random unit vector, and a right-handed orthonormal frame (e1, e2, n). */
static ph_vec3 random_unit(unsigned long long *s)
{
    for (;;) {
        const ph_vec3 d = V((float)test_rng_uniform(s, -1, 1), (float)test_rng_uniform(s, -1, 1),
                            (float)test_rng_uniform(s, -1, 1));
        const float l = ph_vec3_length(d);
        if (l > 0.1f && l <= 1.0f)
            return ph_vec3_normalize(d);
    }
}

static void frame(ph_vec3 n, ph_vec3 *e1, ph_vec3 *e2)
{
    const ph_vec3 helper = fabsf(n.x) < 0.6f ? V(1, 0, 0) : V(0, 1, 0);
    *e1 = ph_vec3_normalize(ph_vec3_cross(helper, n));
    *e2 = ph_vec3_cross(n, *e1);
}

/* A point of the plane (c, e1, e2) from local coordinates. */
static ph_vec3 embed(ph_vec3 c, ph_vec3 e1, ph_vec3 e2, double x, double y)
{
    return V((float)(c.x + x * e1.x + y * e2.x), (float)(c.y + x * e1.y + y * e2.y),
             (float)(c.z + x * e1.z + y * e2.z));
}

/* --------------------------------------------------------- projection */

/* Ties go to the lower axis; the sign does not matter; NaN gives a defined
 * axis (0 when the first component is NaN, since NaN never compares larger). */
static void test_dominant_axis(void)
{
    CHECK_EQ_INT(ph_dominant_axis(V(1, 0, 0)), 0);
    CHECK_EQ_INT(ph_dominant_axis(V(0, -2, 1)), 1);
    CHECK_EQ_INT(ph_dominant_axis(V(0.1f, 0.2f, -0.3f)), 2);
    CHECK_EQ_INT(ph_dominant_axis(V(1, 1, 1)), 0);
    CHECK_EQ_INT(ph_dominant_axis(V(0, -1, 1)), 1);
    CHECK_EQ_INT(ph_dominant_axis(V(0, 0, 0)), 0);
    CHECK_EQ_INT(ph_dominant_axis(V(NAN, NAN, NAN)), 0);
    CHECK_EQ_INT(ph_dominant_axis(V(NAN, 1, 2)), 0);
    CHECK_EQ_INT(ph_dominant_axis(V(1, NAN, 2)), 2);
}

/* Dropping the dominant axis keeps the cyclic order (axis+1, axis+2) and swaps
 * it when n[axis] < 0, so a triangle counter-clockwise about n has positive
 * signed area in 2D, for all six signed axes and for random normals. */
static void test_projection_keeps_ccw(void)
{
    const ph_vec3 p = V(1, 2, 3);
    ph_vec2 q;
    q = ph_project_drop_axis(p, V(0, 0, 1));  CHECK(q.x == 1 && q.y == 2);
    q = ph_project_drop_axis(p, V(0, 0, -1)); CHECK(q.x == 2 && q.y == 1);
    q = ph_project_drop_axis(p, V(1, 0, 0));  CHECK(q.x == 2 && q.y == 3);
    q = ph_project_drop_axis(p, V(-1, 0, 0)); CHECK(q.x == 3 && q.y == 2);
    q = ph_project_drop_axis(p, V(0, 1, 0));  CHECK(q.x == 3 && q.y == 1);
    q = ph_project_drop_axis(p, V(0, -1, 0)); CHECK(q.x == 1 && q.y == 3);

    unsigned long long s = 11;
    int bad = 0, negative_dominant = 0;
    for (int it = 0; it < 5000; it++) {
        const ph_vec3 n = random_unit(&s);
        ph_vec3 e1, e2;
        frame(n, &e1, &e2);
        const ph_vec3 c = V(0, 0, 0);
        const ph_vec3 a = embed(c, e1, e2, 0, 0), b = embed(c, e1, e2, 1, 0), d = embed(c, e1, e2, 0, 1);
        const float area = ph_signed_area_2d(ph_project_drop_axis(a, n), ph_project_drop_axis(b, n),
                                             ph_project_drop_axis(d, n));
        bad += !(area > 0.0f);
        const int ax = ph_dominant_axis(n);
        negative_dominant += (ax == 0 ? n.x : ax == 1 ? n.y : n.z) < 0.0f;
    }
    CHECK_EQ_INT(bad, 0);
    CHECK(negative_dominant > 1000);
}

/* The lecture's D(ABC) = 1/2 det [[Ax Bx Cx] [Ay By Cy] [1 1 1]]: +1/2 for the
 * counter-clockwise unit triangle, -1/2 clockwise, 0 collinear, equal to the
 * cofactor expansion of the 3x3 determinant on random points, NaN for NaN. */
static void test_signed_area(void)
{
    const ph_vec2 a = { 0, 0 }, b = { 1, 0 }, c = { 0, 1 }, d = { 2, 0 }, nan2 = { NAN, 0 };
    CHECK(ph_signed_area_2d(a, b, c) == 0.5f);
    CHECK(ph_signed_area_2d(a, c, b) == -0.5f);
    CHECK(ph_signed_area_2d(b, c, a) == 0.5f);
    CHECK(ph_signed_area_2d(a, b, d) == 0.0f);
    CHECK(isnan(ph_signed_area_2d(a, nan2, c)));
    unsigned long long s = 5;
    for (int i = 0; i < 1000; i++) {
        ph_vec2 p[3];
        for (int k = 0; k < 3; k++) {
            p[k].x = (float)test_rng_uniform(&s, -10, 10);
            p[k].y = (float)test_rng_uniform(&s, -10, 10);
        }
        const double det = (double)p[0].x * ((double)p[1].y - p[2].y) -
                           (double)p[1].x * ((double)p[0].y - p[2].y) +
                           (double)p[2].x * ((double)p[0].y - p[1].y);
        CHECK_NEAR(ph_signed_area_2d(p[0], p[1], p[2]), 0.5 * det, 1e-5);
    }
}

/* ------------------------------------------ random convex polygons */

/* All inside tests agree with the exact answer, and with each other, on random
 * convex polygons (3..12 vertices on a randomly rotated and scaled ellipse, in
 * a random plane, counter-clockwise and clockwise) at random points at least
 * 1e-3 * scale away from every edge line. So do all methods of
 * ph_intersect_polygon for rays from either side through those points. The
 * slide's half-space pseudocode accepts none of the points. */
static void test_random_convex_agree(void)
{
    unsigned long long s = 2024;
    int disagree = 0, wrong = 0, inside_seen = 0, outside_seen = 0, lecture_accepts = 0;
    int ray_wrong = 0, ray_front_wrong = 0, ray_t_wrong = 0, cw_winding_wrong = 0;
    int negative_dominant = 0;
    for (int it = 0; it < 400; it++) {
        const size_t k = 3 + (size_t)(it % 10);
        const double scale = pow(10.0, test_rng_uniform(&s, -2, 3));
        const double ea = scale * test_rng_uniform(&s, 0.5, 2.0);
        const double eb = scale * test_rng_uniform(&s, 0.2, 1.0);
        const double rot = test_rng_uniform(&s, 0, 2 * PI), phase = test_rng_uniform(&s, 0, 2 * PI);
        const ph_vec3 n = random_unit(&s);
        ph_vec3 e1, e2;
        frame(n, &e1, &e2);
        const ph_vec3 c = V((float)(test_rng_uniform(&s, -10, 10) * scale),
                            (float)(test_rng_uniform(&s, -10, 10) * scale),
                            (float)(test_rng_uniform(&s, -10, 10) * scale));
        double qx[12], qy[12];
        ph_vec3 ccw[12], cw[12];
        for (size_t i = 0; i < k; i++) {
            const double a = phase + 2 * PI * ((double)i + test_rng_uniform(&s, 0.1, 0.9)) / (double)k;
            const double x = ea * cos(a), y = eb * sin(a);
            qx[i] = x * cos(rot) - y * sin(rot);
            qy[i] = x * sin(rot) + y * cos(rot);
            ccw[i] = embed(c, e1, e2, qx[i], qy[i]);
        }
        double lo_x = qx[0], hi_x = qx[0], lo_y = qy[0], hi_y = qy[0];
        for (size_t i = 0; i < k; i++) {
            cw[i] = ccw[k - 1 - i];
            lo_x = fmin(lo_x, qx[i]); hi_x = fmax(hi_x, qx[i]);
            lo_y = fmin(lo_y, qy[i]); hi_y = fmax(hi_y, qy[i]);
        }
        const double mx = 0.15 * (hi_x - lo_x), my = 0.15 * (hi_y - lo_y);
        const ph_vec3 n_ccw = newell_unit(ccw, k), n_cw = newell_unit(cw, k);
        const int ax = ph_dominant_axis(n_ccw);
        negative_dominant += (ax == 0 ? n_ccw.x : ax == 1 ? n_ccw.y : n_ccw.z) < 0.0f;
        for (int j = 0; j < 40; j++) {
            /* In the bounding box, widened by 15% on each side. */
            const double px = test_rng_uniform(&s, lo_x - mx, hi_x + mx);
            const double py = test_rng_uniform(&s, lo_y - my, hi_y + my);
            bool truth = true, near_edge = false;
            for (size_t i = 0; i < k; i++) {
                const size_t i1 = (i + 1) % k;
                const double ex = qx[i1] - qx[i], ey = qy[i1] - qy[i];
                const double dist = (ex * (py - qy[i]) - ey * (px - qx[i])) / sqrt(ex * ex + ey * ey);
                if (fabs(dist) < 1e-3 * scale) near_edge = true;
                if (dist < 0) truth = false;
            }
            if (near_edge)
                continue;
            truth ? inside_seen++ : outside_seen++;
            const ph_vec3 p = embed(c, e1, e2, px, py);
            const int want = truth ? all_mask(k) : 0;
            const int m1 = inside_mask(ccw, k, n_ccw, p), m2 = inside_mask(cw, k, n_cw, p);
            disagree += (m1 != 0 && m1 != all_mask(k)) + (m2 != 0 && m2 != all_mask(k));
            wrong += (m1 != want) + (m2 != want);
            lecture_accepts += ph_inside_half_space_lecture(ccw, k, n_ccw, p);
            lecture_accepts += ph_inside_half_space_lecture(cw, k, n_cw, p);
            /* The clockwise polygon winds -1 about the counter-clockwise normal. */
            cw_winding_wrong += ph_winding_number(cw, k, n_ccw, p) != (truth ? -1 : 0);
            cw_winding_wrong += ph_winding_number(ccw, k, n_ccw, p) != (truth ? 1 : 0);

            /* Whole rays through p from a random point on a random side. */
            const double side = j % 2 ? 1.0 : -1.0;
            const double h = side * scale * test_rng_uniform(&s, 0.5, 3.0);
            const ph_vec3 foot = embed(c, e1, e2, px + scale * test_rng_uniform(&s, -1, 1),
                                       py + scale * test_rng_uniform(&s, -1, 1));
            const ph_vec3 o = V((float)(foot.x + h * n.x), (float)(foot.y + h * n.y),
                                (float)(foot.z + h * n.z));
            const ph_ray r = R(o, ph_vec3_sub(p, o), 0.0f, INFINITY);
            for (int order = 0; order < 2; order++) {
                const ph_polygon poly = P(order ? cw : ccw, k);
                for (int m = 0; m < PH_METHOD_COUNT; m++) {
                    if (!method_applies((ph_method)m, k))
                        continue;
                    ph_polygon_hit hit;
                    const bool got = ph_intersect_polygon(&r, &poly, (ph_method)m, PH_RULE_EVEN_ODD, &hit);
                    if (got != truth) {
                        ray_wrong++;
                        continue;
                    }
                    if (!got)
                        continue;
                    /* Front iff the ray comes from the side the normal points to. */
                    ray_front_wrong += hit.front != ((side > 0) != (order == 1));
                    ray_t_wrong += !(fabs(hit.t - 1.0) < 1e-3);
                }
            }
        }
    }
    CHECK(inside_seen > 2000);
    CHECK(outside_seen > 2000);
    CHECK(negative_dominant > 100);
    CHECK_EQ_INT(disagree, 0);
    CHECK_EQ_INT(wrong, 0);
    CHECK_EQ_INT(lecture_accepts, 0);
    CHECK_EQ_INT(cw_winding_wrong, 0);
    CHECK_EQ_INT(ray_wrong, 0);
    CHECK_EQ_INT(ray_front_wrong, 0);
    CHECK_EQ_INT(ray_t_wrong, 0);
}

/* ------------------------------------------------ the slide's bug */

/* Counter-example to the slide's half-space pseudocode: the centre (0.5, 0.5)
 * of the counter-clockwise unit square is inside, but for the first edge
 * e = (1, 0, 0) the slide computes d = <v0, e> = 0 and d2 = <p, e> = 0.5, and
 * d < d2 declares p outside. The corrected test, dotting p - v0 with
 * cross(n, e) = (0, 1, 0), gives 0.5 >= 0: inside. The slide's test also
 * rejects p for either vertex order and a triangle's centroid: it rejects
 * every point (the sum of <p - v[i], e_i> is 1/2 sum |e_i|^2 > 0). */
static void test_lecture_half_space_bug(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    const ph_vec3 sq_cw[4] = { V(0, 0, 0), V(0, 1, 0), V(1, 1, 0), V(1, 0, 0) };
    const ph_vec3 tri[3] = { V(0, 0, 0), V(3, 0, 0), V(0, 3, 0) };
    const ph_vec3 centre = V(0.5f, 0.5f, 0);
    CHECK(ph_inside_half_space(sq, 4, V(0, 0, 1), centre));
    CHECK(!ph_inside_half_space_lecture(sq, 4, V(0, 0, 1), centre));
    CHECK(ph_inside_half_space(sq_cw, 4, V(0, 0, -1), centre));
    CHECK(!ph_inside_half_space_lecture(sq_cw, 4, V(0, 0, -1), centre));
    CHECK(ph_inside_half_space(tri, 3, V(0, 0, 1), V(1, 1, 0)));
    CHECK(!ph_inside_half_space_lecture(tri, 3, V(0, 0, 1), V(1, 1, 0)));
    /* Not even a vertex is accepted. */
    CHECK(!ph_inside_half_space_lecture(sq, 4, V(0, 0, 1), sq[0]));
    /* Defined answers for bad input. */
    CHECK(!ph_inside_half_space_lecture(NULL, 4, V(0, 0, 1), centre));
    CHECK(!ph_inside_half_space_lecture(sq, 2, V(0, 0, 1), centre));
    CHECK(!ph_inside_half_space_lecture(sq, 4, V(0, 0, 1), V(NAN, 0, 0)));
}

/* The corrected half-space test against known points, including the boundary
 * (inclusive) and the wrong normal (everything outside). */
static void test_half_space_known(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    CHECK(ph_inside_half_space(sq, 4, V(0, 0, 1), V(0.9f, 0.1f, 0)));
    CHECK(!ph_inside_half_space(sq, 4, V(0, 0, 1), V(1.1f, 0.5f, 0)));
    CHECK(!ph_inside_half_space(sq, 4, V(0, 0, 1), V(-0.1f, 0.5f, 0)));
    CHECK(ph_inside_half_space(sq, 4, V(0, 0, 1), V(1, 0.5f, 0)));   /* on an edge */
    CHECK(ph_inside_half_space(sq, 4, V(0, 0, 1), V(1, 1, 0)));      /* on a vertex */
    CHECK(!ph_inside_half_space(sq, 4, V(0, 0, -1), V(0.5f, 0.5f, 0)));
    /* Normal of any length. */
    CHECK(ph_inside_half_space(sq, 4, V(0, 0, 1e-3f), V(0.5f, 0.5f, 0)));
    CHECK(ph_inside_half_space(sq, 4, V(0, 0, 1e3f), V(0.5f, 0.5f, 0)));
}

/* -------------------------------------- self-intersecting polygons */

/* The pentagram {5/2}, counter-clockwise about +z: its centre has winding
 * number 2, so it is inside under the nonzero rule and outside under
 * even-odd; a tip has winding 1 (inside under both); far away, 0. The ray
 * tests agree: winding and watertight-nonzero hit the centre, crossing and
 * watertight-even-odd do not. */
static void test_pentagram(void)
{
    ph_vec3 star[5];
    for (int i = 0; i < 5; i++) {
        const double a = PI / 2 + 2 * PI * 2 * i / 5;
        star[i] = V((float)cos(a), (float)sin(a), 0);
    }
    const ph_vec3 n = newell_unit(star, 5);
    CHECK(n.z > 0.99f);
    const ph_vec3 centre = V(0, 0, 0), tip = V(0, 0.8f, 0), far = V(3, 0, 0);
    CHECK_EQ_INT(ph_winding_number(star, 5, n, centre), 2);
    CHECK(ph_inside_winding(star, 5, n, centre));
    CHECK(!ph_inside_crossing(star, 5, n, centre));
    CHECK_EQ_INT(ph_winding_number(star, 5, n, tip), 1);
    CHECK(ph_inside_winding(star, 5, n, tip));
    CHECK(ph_inside_crossing(star, 5, n, tip));
    CHECK_EQ_INT(ph_winding_number(star, 5, n, far), 0);
    CHECK(!ph_inside_winding(star, 5, n, far));
    CHECK(!ph_inside_crossing(star, 5, n, far));
    /* Reversed, the winding numbers change sign about the same normal. */
    ph_vec3 rev[5];
    for (int i = 0; i < 5; i++) rev[i] = star[4 - i];
    CHECK_EQ_INT(ph_winding_number(rev, 5, n, centre), -2);

    const ph_polygon poly = P(star, 5);
    const ph_ray down = R(V(0, 0, 1), V(0, 0, -1), 0, INFINITY);
    CHECK(ph_intersect_polygon(&down, &poly, PH_METHOD_WINDING, PH_RULE_EVEN_ODD, NULL));
    CHECK(!ph_intersect_polygon(&down, &poly, PH_METHOD_CROSSING, PH_RULE_EVEN_ODD, NULL));
    CHECK(ph_intersect_polygon(&down, &poly, PH_METHOD_WATERTIGHT, PH_RULE_NONZERO, NULL));
    CHECK(!ph_intersect_polygon(&down, &poly, PH_METHOD_WATERTIGHT, PH_RULE_EVEN_ODD, NULL));
}

/* Winding number by summing angles (trigonometry, double): the reference the
 * trig-free count is checked against. */
static int winding_by_angles(const double *x, const double *y, size_t k, double px, double py)
{
    double sum = 0;
    for (size_t i = 0; i < k; i++) {
        const size_t j = (i + 1) % k;
        const double a = atan2(y[i] - py, x[i] - px), b = atan2(y[j] - py, x[j] - px);
        double d = b - a;
        while (d > PI) d -= 2 * PI;
        while (d < -PI) d += 2 * PI;
        sum += d;
    }
    return (int)lround(sum / (2 * PI));
}

/* Distance from (px, py) to the segment a-b. */
static double seg_dist(double ax, double ay, double bx, double by, double px, double py)
{
    const double ex = bx - ax, ey = by - ay;
    double t = ((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return hypot(px - ax - t * ex, py - ay - t * ey);
}

/* On random star polygons {k/m} in random planes, at random points away from
 * the edges: the winding number equals the angle-sum reference, the crossing
 * test is exactly its parity, the nonzero test exactly "winding != 0", and the
 * two disagree exactly where the winding number is even and non-zero (which
 * happens). The watertight ray test under each rule agrees with them. */
static void test_random_stars(void)
{
    unsigned long long s = 99;
    int winding_wrong = 0, crossing_wrong = 0, nonzero_wrong = 0, differ = 0, wt_wrong = 0;
    int checked = 0;
    for (int it = 0; it < 300; it++) {
        const int k = 5 + it % 7;
        int m = 2 + (int)(test_rng_next(&s) % (unsigned long long)((k - 1) / 2 - 1 + 1));
        if (m > (k - 1) / 2) m = (k - 1) / 2;
        int g = k, h = m;
        while (h) { const int r = g % h; g = h; h = r; }
        if (g != 1 || m < 2)
            continue;
        const double scale = pow(10.0, test_rng_uniform(&s, -1, 2));
        const ph_vec3 n = random_unit(&s);
        ph_vec3 e1, e2;
        frame(n, &e1, &e2);
        const ph_vec3 c = V((float)(test_rng_uniform(&s, -5, 5) * scale),
                            (float)(test_rng_uniform(&s, -5, 5) * scale),
                            (float)(test_rng_uniform(&s, -5, 5) * scale));
        const double phase = test_rng_uniform(&s, 0, 2 * PI);
        double qx[11], qy[11];
        ph_vec3 v[11];
        for (int i = 0; i < k; i++) {
            const double a = phase + 2 * PI * (double)m * i / k;
            qx[i] = scale * cos(a);
            qy[i] = scale * sin(a);
            v[i] = embed(c, e1, e2, qx[i], qy[i]);
        }
        const ph_vec3 nv = newell_unit(v, (size_t)k);
        const ph_polygon poly = P(v, (size_t)k);
        for (int j = 0; j < 60; j++) {
            /* Half of the points near the centre, where the winding is high. */
            const double rad = (j % 2 ? 0.3 : 1.2) * scale;
            const double px = test_rng_uniform(&s, -rad, rad), py = test_rng_uniform(&s, -rad, rad);
            bool near = false;
            for (int i = 0; i < k; i++)
                if (seg_dist(qx[i], qy[i], qx[(i + 1) % k], qy[(i + 1) % k], px, py) < 1e-3 * scale)
                    near = true;
            if (near)
                continue;
            checked++;
            const int w = winding_by_angles(qx, qy, (size_t)k, px, py);
            const ph_vec3 p = embed(c, e1, e2, px, py);
            const int got = ph_winding_number(v, (size_t)k, nv, p);
            const bool cr = ph_inside_crossing(v, (size_t)k, nv, p);
            const bool nz = ph_inside_winding(v, (size_t)k, nv, p);
            winding_wrong += got != w;
            crossing_wrong += cr != ((w & 1) != 0);
            nonzero_wrong += nz != (w != 0);
            differ += cr != nz;
            const ph_ray r = R(ph_vec3_add(p, ph_vec3_scale(n, (float)scale)),
                               ph_vec3_scale(n, -1.0f), 0.0f, INFINITY);
            wt_wrong += ph_intersect_polygon(&r, &poly, PH_METHOD_WATERTIGHT, PH_RULE_EVEN_ODD, NULL) != cr;
            wt_wrong += ph_intersect_polygon(&r, &poly, PH_METHOD_WATERTIGHT, PH_RULE_NONZERO, NULL) != nz;
            wt_wrong += ph_intersect_polygon(&r, &poly, PH_METHOD_CROSSING, PH_RULE_EVEN_ODD, NULL) != cr;
            wt_wrong += ph_intersect_polygon(&r, &poly, PH_METHOD_WINDING, PH_RULE_EVEN_ODD, NULL) != nz;
        }
    }
    CHECK(checked > 5000);
    CHECK(differ > 500);
    CHECK_EQ_INT(winding_wrong, 0);
    CHECK_EQ_INT(crossing_wrong, 0);
    CHECK_EQ_INT(nonzero_wrong, 0);
    CHECK_EQ_INT(wt_wrong, 0);
}

/* ------------------------------------- shared edges and vertices */

/* Two triangles sharing the diagonal of a square, in the plane z = 0 (normal
 * +z) and in the plane y = 0 (normal -y, so the projection swaps axes). Every
 * float point exactly on the open diagonal is claimed by exactly one face by
 * the crossing test and by the winding test (half-open rule, determinant
 * evaluated identically for both faces). The half-space and barycentric tests
 * are boundary-inclusive, as documented: both faces claim those points. The
 * shared vertex (-5, -5) is claimed by exactly one face under crossing and
 * winding; the other shared vertex (5, 5) is the square's top-right corner and
 * the half-open rule gives it to neither. */
static void test_shared_edge_points(void)
{
    for (int plane = 0; plane < 2; plane++) {
        ph_vec3 t1[3], t2[3];
        const float q1[3][2] = { { -5, -5 }, { 5, -5 }, { 5, 5 } };
        const float q2[3][2] = { { -5, -5 }, { 5, 5 }, { -5, 5 } };
        for (int i = 0; i < 3; i++) {
            t1[i] = plane == 0 ? V(q1[i][0], q1[i][1], 0) : V(q1[i][0], 0, q1[i][1]);
            t2[i] = plane == 0 ? V(q2[i][0], q2[i][1], 0) : V(q2[i][0], 0, q2[i][1]);
        }
        const ph_vec3 n1 = newell_unit(t1, 3), n2 = newell_unit(t2, 3);
        CHECK(plane == 0 ? n1.z == 1.0f : n1.y == -1.0f);
        unsigned long long s = 3 + (unsigned long long)plane;
        int crossing_bad = 0, winding_bad = 0, hs_bad = 0, bary_bad = 0;
        for (int i = 0; i < 3000; i++) {
            const float f = (float)test_rng_uniform(&s, 0.0001, 0.9999);
            const float u = -5.0f + 10.0f * f;
            const ph_vec3 p = plane == 0 ? V(u, u, 0) : V(u, 0, u);
            crossing_bad += ph_inside_crossing(t1, 3, n1, p) + ph_inside_crossing(t2, 3, n2, p) != 1;
            winding_bad += ph_inside_winding(t1, 3, n1, p) + ph_inside_winding(t2, 3, n2, p) != 1;
            hs_bad += ph_inside_half_space(t1, 3, n1, p) + ph_inside_half_space(t2, 3, n2, p) != 2;
            bary_bad += ph_inside_barycentric(t1[0], t1[1], t1[2], p, NULL) +
                        ph_inside_barycentric(t2[0], t2[1], t2[2], p, NULL) != 2;
        }
        CHECK_EQ_INT(crossing_bad, 0);
        CHECK_EQ_INT(winding_bad, 0);
        CHECK_EQ_INT(hs_bad, 0);
        CHECK_EQ_INT(bary_bad, 0);
        const ph_vec3 lo = t1[0], hi = t1[2];
        CHECK_EQ_INT(ph_inside_crossing(t1, 3, n1, lo) + ph_inside_crossing(t2, 3, n2, lo), 1);
        CHECK_EQ_INT(ph_inside_winding(t1, 3, n1, lo) + ph_inside_winding(t2, 3, n2, lo), 1);
        CHECK_EQ_INT(ph_inside_crossing(t1, 3, n1, hi) + ph_inside_crossing(t2, 3, n2, hi), 0);
        CHECK_EQ_INT(ph_inside_half_space(t1, 3, n1, hi) + ph_inside_half_space(t2, 3, n2, hi), 2);
        CHECK_EQ_INT(ph_inside_barycentric(t1[0], t1[1], t1[2], lo, NULL) +
                     ph_inside_barycentric(t2[0], t2[1], t2[2], lo, NULL), 2);
    }
}

/* A fan of 7 triangles around an interior vertex c: c itself is claimed by
 * exactly one triangle under crossing and winding (by all 7 under the
 * boundary-inclusive half-space test), and so is every point on a spoke that
 * lies on an axis-aligned or diagonal line through c. */
static void test_shared_vertex_fan(void)
{
    enum { K = 8 };
    const ph_vec3 c = V(0.25f, -0.5f, 0);
    ph_vec3 ring[K];
    for (int i = 0; i < K; i++) {
        /* Ring vertices on the axes and diagonals through c, so the spokes
         * contain exact float points. */
        const float dx[K] = { 1, 1, 0, -1, -1, -1, 0, 1 }, dy[K] = { 0, 1, 1, 1, 0, -1, -1, -1 };
        const float r = 2.0f + 0.25f * (float)(i % 3);
        ring[i] = V(c.x + r * dx[i], c.y + r * dy[i], 0);
    }
    ph_vec3 tri[K][3];
    for (int i = 0; i < K; i++) {
        tri[i][0] = c;
        tri[i][1] = ring[i];
        tri[i][2] = ring[(i + 1) % K];
    }
    int cr = 0, wn = 0, hs = 0;
    for (int i = 0; i < K; i++) {
        const ph_vec3 n = newell_unit(tri[i], 3);
        cr += ph_inside_crossing(tri[i], 3, n, c);
        wn += ph_inside_winding(tri[i], 3, n, c);
        hs += ph_inside_half_space(tri[i], 3, n, c);
    }
    CHECK_EQ_INT(cr, 1);
    CHECK_EQ_INT(wn, 1);
    CHECK_EQ_INT(hs, K);
    int bad = 0;
    for (int spoke = 0; spoke < K; spoke++) {
        for (int j = 1; j < 16; j++) {
            const float f = (float)j / 16.0f;
            const ph_vec3 p = V(c.x + f * (ring[spoke].x - c.x), c.y + f * (ring[spoke].y - c.y), 0);
            int a = 0, b = 0;
            for (int i = 0; i < K; i++) {
                const ph_vec3 n = newell_unit(tri[i], 3);
                a += ph_inside_crossing(tri[i], 3, n, p);
                b += ph_inside_winding(tri[i], 3, n, p);
            }
            bad += (a != 1) + (b != 1);
        }
    }
    CHECK_EQ_INT(bad, 0);
}

/* Rays through the shared diagonal (from random origins on both sides) and
 * through the fan's centre: both faces compute the same plane bits (n = +z,
 * dist = 0), hence the same hit point, which is claimed by exactly one face
 * under crossing, winding and watertight, and by at least one under the
 * boundary-inclusive half-space and barycentric tests (never a leak). */
static void test_shared_edge_rays(void)
{
    const ph_vec3 t1[3] = { V(-5, -5, 0), V(5, -5, 0), V(5, 5, 0) };
    const ph_vec3 t2[3] = { V(-5, -5, 0), V(5, 5, 0), V(-5, 5, 0) };
    const ph_polygon p1 = P(t1, 3), p2 = P(t2, 3);
    unsigned long long s = 17;
    int once_bad[PH_METHOD_COUNT] = { 0 };
    for (int i = 0; i < 4000; i++) {
        const float f = (float)test_rng_uniform(&s, 0.01, 0.99);
        const ph_vec3 target = V(-5 + 10 * f, -5 + 10 * f, 0);
        const ph_vec3 o = V((float)test_rng_uniform(&s, -20, 20), (float)test_rng_uniform(&s, -20, 20),
                            (float)test_rng_uniform(&s, 1, 20) * (i % 2 ? 1.0f : -1.0f));
        const ph_ray r = R(o, ph_vec3_sub(target, o), 0.0f, INFINITY);
        for (int m = 0; m < PH_METHOD_COUNT; m++) {
            if (m == PH_METHOD_MOLLER_TRUMBORE)
                continue; /* not watertight: see test_moller_trumbore_diagonal_leak */
            const int hits = ph_intersect_polygon(&r, &p1, (ph_method)m, PH_RULE_EVEN_ODD, NULL) +
                             ph_intersect_polygon(&r, &p2, (ph_method)m, PH_RULE_EVEN_ODD, NULL);
            const bool inclusive = m == PH_METHOD_HALF_SPACE || m == PH_METHOD_BARYCENTRIC;
            once_bad[m] += inclusive ? hits < 1 : hits != 1;
        }
    }
    for (int m = 0; m < PH_METHOD_COUNT; m++)
        CHECK_EQ_INT(once_bad[m], 0);
}

/* --------------------------- negative dominant normal components */

/* Unit squares in the planes x = 1, y = 1, z = 1, in both vertex orders, so
 * that the dominant normal component is +1 or -1 on each axis: every inside
 * test (with the polygon's own Newell normal) accepts the centre and rejects
 * points beyond each edge; the crossing and winding tests also with the
 * opposite normal (projection only; the winding sign flips). */
static void test_negative_dominant_squares(void)
{
    for (int axis = 0; axis < 3; axis++) {
        for (int order = 0; order < 2; order++) {
            const float q[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
            ph_vec3 v[4];
            for (int i = 0; i < 4; i++) {
                const int k = order ? 3 - i : i;
                float c[3];
                c[axis] = 1.0f;
                c[(axis + 1) % 3] = q[k][0];
                c[(axis + 2) % 3] = q[k][1];
                v[i] = V(c[0], c[1], c[2]);
            }
            const ph_vec3 n = newell_unit(v, 4);
            const float na = axis == 0 ? n.x : axis == 1 ? n.y : n.z;
            CHECK(na == (order ? -1.0f : 1.0f));
            float cc[3];
            cc[axis] = 1.0f;
            cc[(axis + 1) % 3] = 0.5f;
            cc[(axis + 2) % 3] = 0.25f;
            const ph_vec3 centre = V(cc[0], cc[1], cc[2]);
            CHECK_EQ_INT(inside_mask(v, 4, n, centre), 7);
            CHECK_EQ_INT(ph_winding_number(v, 4, n, centre), 1);
            CHECK_EQ_INT(ph_winding_number(v, 4, ph_vec3_scale(n, -1), centre), -1);
            CHECK(ph_inside_crossing(v, 4, ph_vec3_scale(n, -1), centre));
            CHECK(!ph_inside_half_space(v, 4, ph_vec3_scale(n, -1), centre));
            /* Beyond each of the four edges. */
            const float out[4][2] = { { 0.5f, -0.25f }, { 1.25f, 0.5f }, { 0.5f, 1.25f }, { -0.25f, 0.5f } };
            for (int e = 0; e < 4; e++) {
                float oc[3];
                oc[axis] = 1.0f;
                oc[(axis + 1) % 3] = out[e][0];
                oc[(axis + 2) % 3] = out[e][1];
                CHECK_EQ_INT(inside_mask(v, 4, n, V(oc[0], oc[1], oc[2])), 0);
            }
            /* The triangle of the first three vertices, with barycentric too:
             * its centroid is inside, the square's fourth vertex outside. */
            const ph_vec3 tn = newell_unit(v, 3);
            const ph_vec3 g = ph_vec3_scale(ph_vec3_add(v[0], ph_vec3_add(v[1], v[2])), 1.0f / 3.0f);
            CHECK_EQ_INT(inside_mask(v, 3, tn, g), 15);
            CHECK_EQ_INT(inside_mask(v, 3, tn, v[3]), 0);
        }
    }
}

/* Whole rays on a triangle whose normal is -x (and the same triangle
 * clockwise, normal +x): every method hits at t = 2 with the right point,
 * unit normal and side. */
static void test_negative_dominant_rays(void)
{
    const ph_vec3 ccw[3] = { V(1, 0, 0), V(1, 0, 1), V(1, 1, 0) };
    const ph_vec3 cw[3] = { V(1, 0, 0), V(1, 1, 0), V(1, 0, 1) };
    const ph_ray from_minus = R(V(-1, 0.25f, 0.25f), V(1, 0, 0), 0, INFINITY);
    const ph_ray from_plus = R(V(3, 0.25f, 0.25f), V(-1, 0, 0), 0, INFINITY);
    for (int order = 0; order < 2; order++) {
        const ph_polygon poly = P(order ? cw : ccw, 3);
        const float nx = order ? 1.0f : -1.0f;
        for (int m = 0; m < PH_METHOD_COUNT; m++) {
            for (int side = 0; side < 2; side++) {
                ph_polygon_hit hit;
                const ph_ray *r = side ? &from_plus : &from_minus;
                CHECK(ph_intersect_polygon(r, &poly, (ph_method)m, PH_RULE_EVEN_ODD, &hit));
                CHECK(hit.t == 2.0f);
                CHECK(hit.point.x == 1.0f && hit.point.y == 0.25f && hit.point.z == 0.25f);
                CHECK(hit.normal.x == nx && hit.normal.y == 0.0f && hit.normal.z == 0.0f);
                /* The front is the side the normal points to. */
                CHECK(hit.front == ((side == 1) == (nx > 0)));
            }
        }
    }
}

/* ---------------------------------------------------- barycentric */

/* Known weights; p = sum w_i v_i and sum w_i = 1 on random triangles in random
 * planes (either orientation); vertices and edges are inside; degenerate
 * triangles and NaN give false with NaN weights. */
static void test_barycentric(void)
{
    float w[3];
    CHECK(ph_inside_barycentric(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(0.25f, 0.25f, 0), w));
    CHECK(w[0] == 0.5f && w[1] == 0.25f && w[2] == 0.25f);
    /* Clockwise: the same weights. */
    CHECK(ph_inside_barycentric(V(0, 0, 0), V(0, 1, 0), V(1, 0, 0), V(0.25f, 0.25f, 0), w));
    CHECK(w[0] == 0.5f && w[1] == 0.25f && w[2] == 0.25f);
    CHECK(ph_inside_barycentric(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(1, 0, 0), w));
    CHECK(w[0] == 0.0f && w[1] == 1.0f && w[2] == 0.0f);
    CHECK(ph_inside_barycentric(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(0.5f, 0.5f, 0), w));
    CHECK(!ph_inside_barycentric(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(1, 1, 0), w));
    CHECK(w[0] == -1.0f && w[1] == 1.0f && w[2] == 1.0f);
    CHECK(ph_inside_barycentric(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(0.2f, 0.2f, 0), NULL));
    /* Degenerate and non-finite. */
    CHECK(!ph_inside_barycentric(V(0, 0, 0), V(1, 1, 1), V(2, 2, 2), V(1, 1, 1), w));
    CHECK(isnan(w[0]) && isnan(w[1]) && isnan(w[2]));
    CHECK(!ph_inside_barycentric(V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(NAN, 0.1f, 0), w));
    CHECK(isnan(w[0]));
    CHECK(!ph_inside_barycentric(V(0, 0, 0), V(INFINITY, 0, 0), V(0, 1, 0), V(0.1f, 0.1f, 0), w));
    /* Tiny but valid triangle: the normal must not underflow. */
    CHECK(ph_inside_barycentric(V(0, 0, 0), V(1e-30f, 0, 0), V(0, 1e-30f, 1e-31f),
                                V(2.5e-31f, 2.5e-31f, 2.5e-32f), w));
    CHECK_NEAR(w[0], 0.5, 1e-5);

    unsigned long long s = 8;
    double worst = 0;
    for (int i = 0; i < 2000; i++) {
        const ph_vec3 n = random_unit(&s);
        ph_vec3 e1, e2;
        frame(n, &e1, &e2);
        const ph_vec3 c = V(0, 0, 0);
        ph_vec3 t[3];
        for (int k = 0; k < 3; k++)
            t[k] = embed(c, e1, e2, test_rng_uniform(&s, -1, 1), test_rng_uniform(&s, -1, 1));
        if (ph_vec3_length(ph_polygon_newell_normal(t, 3)) < 1e-2f)
            continue;
        const ph_vec3 p = embed(c, e1, e2, test_rng_uniform(&s, -1, 1), test_rng_uniform(&s, -1, 1));
        ph_inside_barycentric(t[0], t[1], t[2], p, w);
        const double sum = (double)w[0] + w[1] + w[2];
        const double rx = w[0] * t[0].x + w[1] * t[1].x + w[2] * t[2].x - p.x;
        const double ry = w[0] * t[0].y + w[1] * t[1].y + w[2] * t[2].y - p.y;
        const double rz = w[0] * t[0].z + w[1] * t[1].z + w[2] * t[2].z - p.z;
        worst = fmax(worst, fabs(sum - 1.0));
        worst = fmax(worst, sqrt(rx * rx + ry * ry + rz * rz) / 100.0);
    }
    CHECK(worst < 1e-5);
}

/* ------------------------------------------------ Moller-Trumbore */

/* Known t, u, v from both sides (no culling); the interval ends are closed;
 * parallel rays, degenerate triangles and NaN/Inf miss; u and v agree with the
 * barycentric weights of b and c. */
static void test_moller_trumbore(void)
{
    const ph_vec3 a = V(0, 0, 0), b = V(2, 0, 0), c = V(0, 2, 0);
    float t = 0, u = 0, v = 0;
    ph_ray r = R(V(0.5f, 0.25f, 1), V(0, 0, -1), 0, INFINITY);
    CHECK(ph_intersect_moller_trumbore(&r, a, b, c, &t, &u, &v));
    CHECK(t == 1.0f && u == 0.25f && v == 0.125f);
    r = R(V(0.5f, 0.25f, -2), V(0, 0, 1), 0, INFINITY);
    CHECK(ph_intersect_moller_trumbore(&r, a, b, c, &t, &u, &v));
    CHECK(t == 2.0f && u == 0.25f && v == 0.125f);
    CHECK(ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r.tmin = 2.0f; r.tmax = 2.0f;
    CHECK(ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r.tmin = nextafterf(2.0f, 3.0f); r.tmax = INFINITY;
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r.tmin = 0.0f; r.tmax = nextafterf(2.0f, 0.0f);
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r = R(V(0.5f, 0.25f, 2), V(0, 0, 1), 0, INFINITY); /* behind the origin */
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r = R(V(1.5f, 1.5f, 1), V(0, 0, -1), 0, INFINITY);  /* u + v > 1 */
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r = R(V(0.5f, 0.5f, 1), V(1, 0, 0), 0, INFINITY);   /* parallel */
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r = R(V(-1, 0.5f, 0), V(1, 0, 0), 0, INFINITY);     /* in the plane */
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r = R(V(0.5f, 0.25f, 1), V(0, 0, -1), 0, INFINITY);
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, b, NULL, NULL, NULL));
    CHECK(!ph_intersect_moller_trumbore(&r, a, V(NAN, 0, 0), c, NULL, NULL, NULL));
    CHECK(!ph_intersect_moller_trumbore(&r, a, V(INFINITY, 0, 0), c, NULL, NULL, NULL));
    CHECK(!ph_intersect_moller_trumbore(NULL, a, b, c, NULL, NULL, NULL));
    r = R(V(NAN, 0.25f, 1), V(0, 0, -1), 0, INFINITY);
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r = R(V(0.5f, 0.25f, 1), V(0, 0, -INFINITY), 0, INFINITY);
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));
    r = R(V(0.5f, 0.25f, 1), V(0, 0, -1), NAN, INFINITY);
    CHECK(!ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL));

    unsigned long long s = 31;
    int bad = 0;
    for (int i = 0; i < 2000; i++) {
        ph_vec3 tv[3];
        for (int k = 0; k < 3; k++)
            tv[k] = V((float)test_rng_uniform(&s, -1, 1), (float)test_rng_uniform(&s, -1, 1),
                      (float)test_rng_uniform(&s, -1, 1));
        const ph_vec3 o = V((float)test_rng_uniform(&s, -3, 3), (float)test_rng_uniform(&s, -3, 3),
                            (float)test_rng_uniform(&s, -3, 3));
        const float w1 = (float)test_rng_uniform(&s, 0.05, 0.45), w2 = (float)test_rng_uniform(&s, 0.05, 0.45);
        const ph_vec3 target = ph_vec3_add(tv[0], ph_vec3_add(ph_vec3_scale(ph_vec3_sub(tv[1], tv[0]), w1),
                                                               ph_vec3_scale(ph_vec3_sub(tv[2], tv[0]), w2)));
        const ph_ray rr = R(o, ph_vec3_sub(target, o), 0, INFINITY);
        if (ph_vec3_length(ph_polygon_newell_normal(tv, 3)) < 0.05f)
            continue;
        float w[3];
        if (!ph_intersect_moller_trumbore(&rr, tv[0], tv[1], tv[2], &t, &u, &v)) {
            bad++;
            continue;
        }
        ph_inside_barycentric(tv[0], tv[1], tv[2], ph_ray_at(&rr, t), w);
        bad += !(fabsf(u - w[1]) < 1e-3f && fabsf(v - w[2]) < 1e-3f && fabsf(t - 1.0f) < 1e-3f);
    }
    CHECK_EQ_INT(bad, 0);
}

/* Moves x by k ulps. */
static float ulps(float x, int k)
{
    for (; k > 0; k--) x = nextafterf(x, INFINITY);
    for (; k < 0; k++) x = nextafterf(x, -INFINITY);
    return x;
}

/* The diagonal case. The issue's ray from (0, 0, 10) along (0.30458447,
 * 0.30458447, -0.9024725) does NOT slip through with Moller-Trumbore in float:
 * its origin lies in the plane x = y, the mirror plane of the pair, where
 * T = p0 - a = (5, 5, 10) makes the terms of u (first triangle) and v (second)
 * cancel exactly, so u * det = 10 fl(10 dx - 10 dy) and v * det =
 * fl(100 dy - 100 dx) have the exact (weak) sign of dx - dy and dy - dx: no
 * direction from that origin can pass between the two. For this direction,
 * dx == dy gives u = v = 0 exactly, and the closed test counts the ray twice;
 * the watertight test counts it once.
 *
 * The leak itself: from (1, 0, 10), off the mirror plane, aiming at the
 * diagonal point (3.375, 3.375, 0) and searching directions within +-4 ulps
 * per component (nextafterf), some ray hits neither triangle with
 * Moller-Trumbore (on IEEE single precision without FMA contraction), while
 * the watertight test hits exactly one for every ray of the search. */
static void test_moller_trumbore_diagonal_leak(void)
{
    const ph_vec3 a = V(-5, -5, 0), b = V(5, -5, 0), c = V(5, 5, 0), d = V(-5, 5, 0);
    const ph_vec3 t1[3] = { a, b, c }, t2[3] = { a, c, d };
    const ph_polygon p1 = P(t1, 3), p2 = P(t2, 3);
    const ph_ray issue = R(V(0, 0, 10), V(0.30458447f, 0.30458447f, -0.9024725f), 0, INFINITY);
    float u = -1, v = -1;
    CHECK(ph_intersect_moller_trumbore(&issue, a, b, c, NULL, &u, NULL));
    CHECK(u == 0.0f);
    CHECK(ph_intersect_moller_trumbore(&issue, a, c, d, NULL, NULL, &v));
    CHECK(v == 0.0f);
    CHECK_EQ_INT(ph_intersect_polygon(&issue, &p1, PH_METHOD_WATERTIGHT, PH_RULE_EVEN_ODD, NULL) +
                 ph_intersect_polygon(&issue, &p2, PH_METHOD_WATERTIGHT, PH_RULE_EVEN_ODD, NULL), 1);

    const ph_vec3 o = V(1, 0, 10);
    const ph_vec3 dir0 = V(2.375f, 3.375f, -10.0f); /* o + dir0 = (3.375, 3.375, 0) */
    int leaks = 0, watertight_bad = 0;
    for (int i = -4; i <= 4; i++) {
        for (int j = -4; j <= 4; j++) {
            for (int k = -1; k <= 1; k++) {
                const ph_ray r = R(o, V(ulps(dir0.x, i), ulps(dir0.y, j), ulps(dir0.z, k)), 0, INFINITY);
                const int mt = ph_intersect_moller_trumbore(&r, a, b, c, NULL, NULL, NULL) +
                               ph_intersect_moller_trumbore(&r, a, c, d, NULL, NULL, NULL);
                const int mtp = ph_intersect_polygon(&r, &p1, PH_METHOD_MOLLER_TRUMBORE, PH_RULE_EVEN_ODD, NULL) +
                                ph_intersect_polygon(&r, &p2, PH_METHOD_MOLLER_TRUMBORE, PH_RULE_EVEN_ODD, NULL);
                const int wt = ph_intersect_polygon(&r, &p1, PH_METHOD_WATERTIGHT, PH_RULE_EVEN_ODD, NULL) +
                               ph_intersect_polygon(&r, &p2, PH_METHOD_WATERTIGHT, PH_RULE_EVEN_ODD, NULL);
                leaks += mt == 0 && mtp == 0;
                watertight_bad += wt != 1;
            }
        }
    }
    CHECK(leaks > 0);
    CHECK_EQ_INT(watertight_bad, 0);
}

/* ------------------------------------------------ intersectPoly */

/* The pbrt-v4 collinear triangle (all x and z equal): no method hits it,
 * under either fill rule, because it has no plane. */
static void test_pbrt_collinear(void)
{
    const ph_vec3 t[3] = { V(-1113.45459f, -79.049614f, -56.2431908f),
                           V(-1113.45459f, -87.0922699f, -56.2431908f),
                           V(-1113.45459f, -79.2090149f, -56.2431908f) };
    const ph_polygon poly = P(t, 3);
    const ph_ray r = R(V(-1081.47925f, 99.9999542f, 87.7701111f),
                       V(-32.1072998f, -183.355865f, -144.607635f), 0.0f, 0.9999f);
    for (int m = 0; m < PH_METHOD_COUNT; m++) {
        CHECK(!ph_intersect_polygon(&r, &poly, (ph_method)m, PH_RULE_EVEN_ODD, NULL));
        CHECK(!ph_intersect_polygon(&r, &poly, (ph_method)m, PH_RULE_NONZERO, NULL));
    }
}

/* Known hits on a square (every method that takes n = 4) and a triangle
 * (every method): t, point, unit normal and front/back, from the front, from
 * the back and obliquely. */
static void test_intersect_polygon_known(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(2, 0, 0), V(2, 2, 0), V(0, 2, 0) };
    const ph_vec3 tri[3] = { V(0, 0, 0), V(2, 0, 0), V(0, 2, 0) };
    struct { ph_ray r; float t; bool front; } cases[3] = {
        { { { 0.5f, 0.75f, 3 }, 0, { 0, 0, -2 }, INFINITY }, 1.5f, true },
        { { { 0.5f, 0.75f, -3 }, 0, { 0, 0, 2 }, INFINITY }, 1.5f, false },
        { { { 1, 1, 2 }, 0, { -0.25f, -0.125f, -1 }, INFINITY }, 2.0f, true },
    };
    for (int shape = 0; shape < 2; shape++) {
        const ph_polygon poly = shape ? P(tri, 3) : P(sq, 4);
        for (int m = 0; m < PH_METHOD_COUNT; m++) {
            if (!method_applies((ph_method)m, poly.n)) {
                CHECK(!ph_intersect_polygon(&cases[0].r, &poly, (ph_method)m, PH_RULE_EVEN_ODD, NULL));
                continue;
            }
            for (int k = 0; k < 3; k++) {
                ph_polygon_hit hit;
                memset(&hit, 0, sizeof hit);
                CHECK(ph_intersect_polygon(&cases[k].r, &poly, (ph_method)m, PH_RULE_NONZERO, &hit));
                CHECK(hit.t == cases[k].t);
                CHECK(hit.point.x == 0.5f && hit.point.y == 0.75f && hit.point.z == 0.0f);
                CHECK(hit.normal.x == 0.0f && hit.normal.y == 0.0f && hit.normal.z == 1.0f);
                CHECK(hit.front == cases[k].front);
                CHECK(ph_intersect_polygon(&cases[k].r, &poly, (ph_method)m, PH_RULE_EVEN_ODD, NULL));
            }
            /* Outside the polygon. */
            const ph_ray miss = R(V(2.5f, 0.5f, 1), V(0, 0, -1), 0, INFINITY);
            CHECK(!ph_intersect_polygon(&miss, &poly, (ph_method)m, PH_RULE_EVEN_ODD, NULL));
            const ph_ray miss2 = R(V(1.5f, 1.5f, 1), V(0, 0, -1), 0, INFINITY);
            CHECK(ph_intersect_polygon(&miss2, &poly, (ph_method)m, PH_RULE_EVEN_ODD, NULL) == (shape == 0));
        }
    }
}

/* The interval through ph_intersect_polygon, every method: t exactly at tmin
 * and at tmax hits, the next float beyond misses, a hit behind the origin is
 * rejected (and accepted with tmin = -inf); parallel and in-plane rays miss. */
static void test_intersect_polygon_interval_and_step1(void)
{
    const ph_vec3 tri[3] = { V(0, 0, 0), V(2, 0, 0), V(0, 2, 0) };
    const ph_polygon poly = P(tri, 3);
    const ph_vec3 o = V(0.5f, 0.5f, 1), d = V(0, 0, -1);
    for (int m = 0; m < PH_METHOD_COUNT; m++) {
        const ph_method me = (ph_method)m;
        ph_polygon_hit hit;
        ph_ray r = R(o, d, 1.0f, 1.0f);
        CHECK(ph_intersect_polygon(&r, &poly, me, PH_RULE_EVEN_ODD, &hit));
        CHECK(hit.t == 1.0f);
        r = R(o, d, 1.0f, INFINITY);
        CHECK(ph_intersect_polygon(&r, &poly, me, PH_RULE_EVEN_ODD, NULL));
        r = R(o, d, 0.0f, 1.0f);
        CHECK(ph_intersect_polygon(&r, &poly, me, PH_RULE_EVEN_ODD, NULL));
        r = R(o, d, nextafterf(1.0f, 2.0f), INFINITY);
        CHECK(!ph_intersect_polygon(&r, &poly, me, PH_RULE_EVEN_ODD, NULL));
        r = R(o, d, 0.0f, nextafterf(1.0f, 0.0f));
        CHECK(!ph_intersect_polygon(&r, &poly, me, PH_RULE_EVEN_ODD, NULL));
        r = R(V(0.5f, 0.5f, -1), d, 0.0f, INFINITY);
        CHECK(!ph_intersect_polygon(&r, &poly, me, PH_RULE_EVEN_ODD, NULL));
        r.tmin = -INFINITY;
        CHECK(ph_intersect_polygon(&r, &poly, me, PH_RULE_EVEN_ODD, &hit));
        CHECK(hit.t == -1.0f);
        CHECK(hit.front); /* the side is that of the direction, not of the origin */
        r = R(V(0.5f, 0.5f, 1), V(1, 1, 0), -INFINITY, INFINITY);   /* parallel */
        CHECK(!ph_intersect_polygon(&r, &poly, me, PH_RULE_NONZERO, NULL));
        r = R(V(-1, 0.5f, 0), V(1, 0, 0), -INFINITY, INFINITY);     /* in the plane, through it */
        CHECK(!ph_intersect_polygon(&r, &poly, me, PH_RULE_NONZERO, NULL));
    }
}

/* Unsuitable or bad arguments: a defined false, never a crash. */
static void test_intersect_polygon_bad_input(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(2, 0, 0), V(2, 2, 0), V(0, 2, 0) };
    const ph_vec3 nanq[4] = { V(0, 0, 0), V(2, 0, 0), V(2, NAN, 0), V(0, 2, 0) };
    const ph_vec3 infq[4] = { V(0, 0, 0), V(2, 0, 0), V(2, 2, INFINITY), V(0, 2, 0) };
    const ph_vec3 line[4] = { V(0, 0, 0), V(1, 0, 0), V(2, 0, 0), V(3, 0, 0) };
    const ph_polygon poly = P(sq, 4), two = P(sq, 2), none = P(NULL, 4);
    const ph_polygon pn = P(nanq, 4), pi = P(infq, 4), pl = P(line, 4);
    const ph_ray ok = R(V(0.5f, 0.5f, 1), V(0, 0, -1), 0, INFINITY);
    const ph_ray bad[] = {
        R(V(NAN, 0.5f, 1), V(0, 0, -1), 0, INFINITY),
        R(V(0.5f, 0.5f, 1), V(0, NAN, -1), 0, INFINITY),
        R(V(0.5f, 0.5f, 1), V(0, 0, -INFINITY), 0, INFINITY),
        R(V(0.5f, 0.5f, INFINITY), V(0, 0, -1), 0, INFINITY),
        R(V(0.5f, 0.5f, 1), V(0, 0, -1), NAN, INFINITY),
        R(V(0.5f, 0.5f, 1), V(0, 0, -1), 0, NAN),
        R(V(0.5f, 0.5f, 1), V(0, 0, 0), 0, INFINITY),
    };
    CHECK(!ph_intersect_polygon(&ok, &poly, PH_METHOD_COUNT, PH_RULE_EVEN_ODD, NULL));
    CHECK(!ph_intersect_polygon(&ok, &poly, (ph_method)-1, PH_RULE_EVEN_ODD, NULL));
    CHECK(!ph_intersect_polygon(&ok, &poly, (ph_method)99, PH_RULE_EVEN_ODD, NULL));
    for (int m = 0; m < PH_METHOD_COUNT; m++) {
        const ph_method me = (ph_method)m;
        CHECK(!ph_intersect_polygon(NULL, &poly, me, PH_RULE_EVEN_ODD, NULL));
        CHECK(!ph_intersect_polygon(&ok, NULL, me, PH_RULE_EVEN_ODD, NULL));
        CHECK(!ph_intersect_polygon(&ok, &two, me, PH_RULE_EVEN_ODD, NULL));
        CHECK(!ph_intersect_polygon(&ok, &none, me, PH_RULE_EVEN_ODD, NULL));
        CHECK(!ph_intersect_polygon(&ok, &pn, me, PH_RULE_EVEN_ODD, NULL));
        CHECK(!ph_intersect_polygon(&ok, &pi, me, PH_RULE_EVEN_ODD, NULL));
        CHECK(!ph_intersect_polygon(&ok, &pl, me, PH_RULE_EVEN_ODD, NULL));
        for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++)
            CHECK(!ph_intersect_polygon(&bad[k], &poly, me, PH_RULE_NONZERO, NULL));
    }
    /* The method applies only to triangles. */
    CHECK(!ph_intersect_polygon(&ok, &poly, PH_METHOD_BARYCENTRIC, PH_RULE_EVEN_ODD, NULL));
    CHECK(!ph_intersect_polygon(&ok, &poly, PH_METHOD_MOLLER_TRUMBORE, PH_RULE_EVEN_ODD, NULL));
    CHECK(ph_intersect_polygon(&ok, &poly, PH_METHOD_CROSSING, PH_RULE_EVEN_ODD, NULL));
}

/* The point tests with NaN/Inf and NULL: false, winding 0, never a crash. */
static void test_inside_nonfinite(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    const ph_vec3 nq[4] = { V(0, 0, 0), V(1, 0, 0), V(NAN, 1, 0), V(0, 1, 0) };
    const ph_vec3 n = V(0, 0, 1), c = V(0.5f, 0.5f, 0);
    const ph_vec3 bad_p[] = { V(NAN, 0.5f, 0), V(0.5f, NAN, 0), V(INFINITY, 0.5f, 0), V(-INFINITY, 0.5f, 0),
                              V(0.5f, INFINITY, 0) };
    for (size_t i = 0; i < sizeof bad_p / sizeof bad_p[0]; i++) {
        CHECK_EQ_INT(inside_mask(sq, 4, n, bad_p[i]), 0);
        CHECK_EQ_INT(inside_mask(sq, 3, n, bad_p[i]), 0);
        CHECK_EQ_INT(ph_winding_number(sq, 4, n, bad_p[i]), 0);
    }
    /* A NaN normal: the half-space test fails; the projection falls back to
     * axis 0 (a defined, if useless, answer) and nothing crashes. */
    CHECK(!ph_inside_half_space(sq, 4, V(NAN, NAN, NAN), c));
    (void)ph_inside_crossing(sq, 4, V(NAN, NAN, NAN), c);
    (void)ph_winding_number(sq, 4, V(NAN, 0, INFINITY), c);
    /* A NaN vertex: the half-space test fails; crossing and winding ignore the
     * edges they cannot decide, so the answer is defined. */
    CHECK(!ph_inside_half_space(nq, 4, n, c));
    (void)ph_inside_crossing(nq, 4, n, c);
    /* NULL and too few vertices. */
    CHECK_EQ_INT(inside_mask(NULL, 4, n, c) & 7, 0);
    CHECK_EQ_INT(inside_mask(sq, 2, n, c), 0);
    CHECK_EQ_INT(ph_winding_number(NULL, 4, n, c), 0);
    CHECK_EQ_INT(ph_winding_number(sq, 0, n, c), 0);
    /* Huge but finite coordinates: the double evaluation does not overflow. */
    const ph_vec3 big[4] = { V(-3e38f, -3e38f, 0), V(3e38f, -3e38f, 0), V(3e38f, 3e38f, 0), V(-3e38f, 3e38f, 0) };
    CHECK_EQ_INT(inside_mask(big, 4, n, V(1e38f, 0, 0)), 7);
    CHECK_EQ_INT(inside_mask(big, 4, n, V(3.1e38f, 0, 0)), 0);
    CHECK(ph_inside_barycentric(big[0], big[1], big[2], V(1e38f, 0, 0), NULL));
}

int main(void)
{
    RUN(test_dominant_axis);
    RUN(test_projection_keeps_ccw);
    RUN(test_signed_area);
    RUN(test_random_convex_agree);
    RUN(test_lecture_half_space_bug);
    RUN(test_half_space_known);
    RUN(test_pentagram);
    RUN(test_random_stars);
    RUN(test_shared_edge_points);
    RUN(test_shared_vertex_fan);
    RUN(test_shared_edge_rays);
    RUN(test_negative_dominant_squares);
    RUN(test_negative_dominant_rays);
    RUN(test_barycentric);
    RUN(test_moller_trumbore);
    RUN(test_moller_trumbore_diagonal_leak);
    RUN(test_pbrt_collinear);
    RUN(test_intersect_polygon_known);
    RUN(test_intersect_polygon_interval_and_step1);
    RUN(test_intersect_polygon_bad_input);
    RUN(test_inside_nonfinite);
    return test_report();
}
