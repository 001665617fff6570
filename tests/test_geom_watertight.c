/*
 * test_geom_watertight.c - the ray-space test: exactly-once on shared edges and
 * vertices, fill rules, front/back sign, the known failure cases of other tests,
 * and hostile numbers.
 */
#include "test.h"

#include <polyhit/polyhit.h>

#include <math.h>

static ph_vec3 V(float x, float y, float z) { return ph_vec3_make(x, y, z); }

static ph_ray R(ph_vec3 o, ph_vec3 d)
{
    ph_ray r = { o, 0.0f, d, INFINITY };
    return r;
}

/* A ray through a shared edge of two triangles lands in exactly one of them,
 * for many directions and many points along the edge, including its ends. */
static void test_shared_edge_exactly_once(void)
{
    const ph_vec3 t1[3] = { V(-5, -5, 0), V(5, -5, 0), V(5, 5, 0) };
    const ph_vec3 t2[3] = { V(-5, -5, 0), V(5, 5, 0), V(-5, 5, 0) };
    unsigned long long s = 1;
    int bad = 0, corner_double = 0;
    for (int i = 0; i < 20000; i++) {
        float f = (float)test_rng_uniform(&s, 0.0, 1.0);
        /* Every 100th ray aims at an end of the diagonal: a corner of the square,
         * on the boundary of the pair, so it may hit one face or none. */
        const bool corner = i % 100 == 0;
        if (corner) f = (i / 100) % 2 ? 0.0f : 1.0f;
        ph_vec3 target = V(-5 + 10 * f, -5 + 10 * f, 0);
        ph_vec3 org = V((float)test_rng_uniform(&s, -20, 20), (float)test_rng_uniform(&s, -20, 20),
                        (float)test_rng_uniform(&s, 1, 20) * (i % 2 ? 1.0f : -1.0f));
        ph_ray r = R(org, ph_vec3_sub(target, org));
        int hits = ph_intersect_watertight(&r, t1, 3, PH_RULE_EVEN_ODD, NULL) +
                   ph_intersect_watertight(&r, t2, 3, PH_RULE_EVEN_ODD, NULL);
        if (corner)
            corner_double += hits > 1;
        else if (hits != 1)
            bad++;
    }
    CHECK_EQ_INT(bad, 0);
    CHECK_EQ_INT(corner_double, 0);
}

/* The diagonal case from the issue: the ray aims exactly at the shared
 * diagonal; the watertight test hits exactly one of the two triangles
 * (Moller-Trumbore hits both here, and misses both for nearby rays:
 * tests/test_geom_inside.c). */
static void test_diagonal_leak(void)
{
    const ph_vec3 t1[3] = { V(-5, -5, 0), V(5, -5, 0), V(5, 5, 0) };
    const ph_vec3 t2[3] = { V(-5, -5, 0), V(5, 5, 0), V(-5, 5, 0) };
    ph_ray r = R(V(0, 0, 10), V(0.30458447f, 0.30458447f, -0.9024725f));
    int wt = ph_intersect_watertight(&r, t1, 3, PH_RULE_EVEN_ODD, NULL) +
             ph_intersect_watertight(&r, t2, 3, PH_RULE_EVEN_ODD, NULL);
    CHECK_EQ_INT(wt, 1);
}

/* A fan of quads around a shared vertex: a ray through the vertex hits one. */
static void test_shared_vertex_fan(void)
{
    const int k = 7;
    ph_vec3 c = V(0.1f, 0.2f, 0.0f);
    ph_vec3 ring[7];
    for (int i = 0; i < k; i++) {
        double a = 2 * 3.14159265358979 * i / k + 0.3;
        ring[i] = V((float)(2 * cos(a)), (float)(2 * sin(a)), 0.0f);
    }
    unsigned long long s = 7;
    int bad = 0;
    for (int j = 0; j < 5000; j++) {
        ph_vec3 org = V((float)test_rng_uniform(&s, -3, 3), (float)test_rng_uniform(&s, -3, 3),
                        (float)test_rng_uniform(&s, 0.5, 5) * (j % 2 ? 1.0f : -1.0f));
        ph_ray r = R(org, ph_vec3_sub(c, org));
        int hits = 0;
        for (int i = 0; i < k; i++) {
            /* quad: centre, ring[i], midpoint, ring[i+1] -> counter-clockwise about +z */
            ph_vec3 a = ring[i], b = ring[(i + 1) % k];
            ph_vec3 q[4] = { c, a, V((a.x + b.x) * 0.6f, (a.y + b.y) * 0.6f, 0), b };
            hits += ph_intersect_watertight(&r, q, 4, PH_RULE_NONZERO, NULL);
        }
        if (hits != 1) bad++;
    }
    CHECK_EQ_INT(bad, 0);
}

/* Front/back from the winding sign, for rays along all six axis directions. */
static void test_front_back_all_axes(void)
{
    for (int axis = 0; axis < 3; axis++) {
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            /* A triangle in the plane perpendicular to `axis`, counter-clockwise
             * about +axis, so its normal is +axis. */
            float p[3][3] = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } };
            int u = (axis + 1) % 3, w = (axis + 2) % 3;
            p[0][u] = -1; p[0][w] = -1;
            p[1][u] = 2;  p[1][w] = -1;
            p[2][u] = -1; p[2][w] = 2;
            ph_vec3 tri[3] = { V(p[0][0], p[0][1], p[0][2]), V(p[1][0], p[1][1], p[1][2]),
                               V(p[2][0], p[2][1], p[2][2]) };
            float o[3] = { 0, 0, 0 }, d[3] = { 0, 0, 0 };
            o[axis] = (float)(-3 * sgn);
            d[axis] = (float)sgn;
            d[u] = 0.01f;
            ph_ray r = R(V(o[0], o[1], o[2]), V(d[0], d[1], d[2]));
            ph_ray_space_hit h;
            CHECK(ph_intersect_watertight(&r, tri, 3, PH_RULE_EVEN_ODD, &h));
            CHECK_NEAR(h.t, 3.0, 1e-5);
            /* sgn = -1: the ray travels along -axis, against the normal: front. */
            CHECK_EQ_INT(h.winding, sgn < 0 ? 1 : -1);
            /* The same polygon as a quad goes through the n-gon path. */
            ph_vec3 quad[4] = { tri[0], tri[1], V(0, 0, 0), tri[2] };
            quad[2] = ph_vec3_scale(ph_vec3_add(tri[1], tri[2]), 0.5f);
            ph_ray_space_hit hq;
            CHECK(ph_intersect_watertight(&r, quad, 4, PH_RULE_EVEN_ODD, &hq));
            CHECK_EQ_INT(hq.winding, h.winding);
            CHECK_NEAR(hq.t, h.t, 1e-5);
        }
    }
}

/* Barycentrics are those of vertices 1 and 2, and reproduce the hit point. */
static void test_triangle_barycentrics(void)
{
    const ph_vec3 t[3] = { V(0, 0, 0), V(4, 0, 0), V(0, 2, 0) };
    ph_ray r = R(V(1, 0.5f, 3), V(0, 0, -1));
    ph_ray_space_hit h;
    CHECK(ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, &h));
    CHECK_NEAR(h.t, 3.0, 1e-6);
    CHECK_NEAR(h.u, 0.25, 1e-6);
    CHECK_NEAR(h.v, 0.25, 1e-6);
    CHECK_EQ_INT(h.winding, 1);
}

/* The pentagram: its centre winds twice, so it is outside under even-odd and
 * inside under nonzero; a point tip is inside under both. */
static void test_pentagram_rules(void)
{
    ph_vec3 star[5];
    for (int i = 0; i < 5; i++) {
        double a = 3.14159265358979 / 2 + i * 4 * 3.14159265358979 / 5;
        star[i] = V((float)cos(a), (float)sin(a), 0);
    }
    ph_ray centre = R(V(0.01f, 0.02f, 1), V(0, 0, -1));
    ph_ray_space_hit h;
    CHECK(!ph_intersect_watertight(&centre, star, 5, PH_RULE_EVEN_ODD, NULL));
    CHECK(ph_intersect_watertight(&centre, star, 5, PH_RULE_NONZERO, &h));
    CHECK_EQ_INT(h.winding, 2);
    CHECK_NEAR(h.t, 1.0, 1e-6);
    ph_ray tip = R(V(0.0f, 0.8f, 1), V(0, 0, -1));
    CHECK(ph_intersect_watertight(&tip, star, 5, PH_RULE_EVEN_ODD, NULL));
    CHECK(ph_intersect_watertight(&tip, star, 5, PH_RULE_NONZERO, NULL));
}

/* Non-convex polygon: the notch misses, the arms hit. */
static void test_nonconvex(void)
{
    const ph_vec3 l[6] = { V(0, 0, 0), V(2, 0, 0), V(2, 1, 0), V(1, 1, 0), V(1, 2, 0), V(0, 2, 0) };
    ph_ray in = R(V(0.5f, 1.5f, 1), V(0, 0, -1));
    ph_ray notch = R(V(1.5f, 1.5f, 1), V(0, 0, -1));
    CHECK(ph_intersect_watertight(&in, l, 6, PH_RULE_EVEN_ODD, NULL));
    CHECK(!ph_intersect_watertight(&notch, l, 6, PH_RULE_EVEN_ODD, NULL));
}

/* The interval is closed: t exactly tmin or tmax hits; just outside misses. */
static void test_interval_closed(void)
{
    const ph_vec3 t[3] = { V(-1, -1, 0), V(1, -1, 0), V(0, 1, 0) };
    ph_ray r = R(V(0, 0, 2), V(0, 0, -1));
    r.tmin = 2.0f; r.tmax = 2.0f;
    CHECK(ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    r.tmin = nextafterf(2.0f, 3.0f); r.tmax = 3.0f;
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    r.tmin = 0.0f; r.tmax = nextafterf(2.0f, 0.0f);
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    /* behind the origin */
    ph_ray back = R(V(0, 0, -2), V(0, 0, -1));
    CHECK(!ph_intersect_watertight(&back, t, 3, PH_RULE_EVEN_ODD, NULL));
}

/* pbrt-v4's collinear triangle: no hit. */
static void test_pbrt_collinear(void)
{
    const ph_vec3 t[3] = { V(-1113.45459f, -79.049614f, -56.2431908f),
                           V(-1113.45459f, -87.0922699f, -56.2431908f),
                           V(-1113.45459f, -79.2090149f, -56.2431908f) };
    ph_ray r = R(V(-1081.47925f, 99.9999542f, 87.7701111f), V(-32.1072998f, -183.355865f, -144.607635f));
    r.tmax = 0.9999f;
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_NONZERO, NULL));
}

/* Parallel and in-plane rays miss. */
static void test_parallel_and_in_plane(void)
{
    const ph_vec3 q[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    ph_ray above = R(V(-1, 0.5f, 1), V(1, 0, 0));
    ph_ray inplane = R(V(-1, 0.5f, 0), V(1, 0, 0));
    CHECK(!ph_intersect_watertight(&above, q, 4, PH_RULE_EVEN_ODD, NULL));
    CHECK(!ph_intersect_watertight(&inplane, q, 4, PH_RULE_EVEN_ODD, NULL));
    const ph_vec3 t[3] = { V(0, 0, 0), V(1, 0, 0), V(0, 1, 0) };
    CHECK(!ph_intersect_watertight(&inplane, t, 3, PH_RULE_EVEN_ODD, NULL));
}

/* NaN, Inf and zero directions: a miss, never a crash. */
static void test_hostile_numbers(void)
{
    const ph_vec3 t[3] = { V(-1, -1, 0), V(1, -1, 0), V(0, 1, 0) };
    ph_ray r = R(V(0, 0, 1), V(0, 0, 0));
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    r.dir = V(NAN, 0, -1);
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    r.dir = V(0, 0, -INFINITY);
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    r.dir = V(0, 0, -1);
    r.org = V(NAN, 0, 1);
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    r.org = V(0, 0, 1);
    r.tmin = NAN;
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    r.tmin = 5; r.tmax = 1; /* empty interval */
    CHECK(!ph_intersect_watertight(&r, t, 3, PH_RULE_EVEN_ODD, NULL));
    ph_ray ok = R(V(0, 0, 1), V(0, 0, -1));
    const ph_vec3 bad[3] = { V(-1, -1, 0), V(NAN, -1, 0), V(0, 1, 0) };
    ph_ray_space_hit h;
    bool hit = ph_intersect_watertight(&ok, bad, 3, PH_RULE_EVEN_ODD, &h);
    CHECK(!hit || isfinite(h.t)); /* defined: either a miss or a finite hit */
    /* Within the supported range (|x| <= PH_COORD_LIMIT, about 4.6e18) huge
     * triangles are hit exactly; beyond it they are rejected, as are rays
     * starting beyond it and directions too small or too large to give a
     * representable t. */
    const ph_vec3 big[3] = { V(-4e18f, -4e18f, 0), V(4e18f, -4e18f, 0), V(0, 4e18f, 0) };
    CHECK(ph_intersect_watertight(&ok, big, 3, PH_RULE_EVEN_ODD, &h));
    CHECK_NEAR(h.t, 1.0, 1e-6);
    const ph_vec3 huge[3] = { V(-1e30f, -1e30f, 0), V(1e30f, -1e30f, 0), V(0, 1e30f, 0) };
    CHECK(!ph_intersect_watertight(&ok, huge, 3, PH_RULE_EVEN_ODD, &h));
    ph_ray far = R(V(0, 0, 1e19f), V(0, 0, -1));
    CHECK(!ph_intersect_watertight(&far, big, 3, PH_RULE_EVEN_ODD, NULL));
    ph_ray tiny = R(V(0, 0, 1), V(0, 0, -1e-19f));
    CHECK(!ph_intersect_watertight(&tiny, t, 3, PH_RULE_EVEN_ODD, NULL));
    ph_ray small = R(V(0, 0, 1), V(0, 0, -1e-18f)); /* in range: t = 1e18 */
    CHECK(ph_intersect_watertight(&small, t, 3, PH_RULE_EVEN_ODD, &h));
    CHECK_NEAR(h.t / 1e18, 1.0, 1e-6);
    CHECK(!ph_intersect_watertight(&ok, t, 2, PH_RULE_EVEN_ODD, NULL));
    CHECK(!ph_intersect_watertight(NULL, t, 3, PH_RULE_EVEN_ODD, NULL));
}

/* A polygon's winding number is the sum of its fan triangles' (the crossing
 * rule's contributions of a diagonal and of its reverse cancel exactly), on
 * vertices and diagonals too, for non-planar, concave and self-intersecting
 * polygons alike; a hit reports the first fan triangle wound like the
 * polygon, with that triangle's weights and, up to the box clamp, its t. */
static void test_polygon_fan_sum(void)
{
    unsigned long long s = 7;
    int bad_sum = 0, bad_fan = 0, bad_uv = 0, bad_t = 0, hits = 0;
    for (int iter = 0; iter < 20000; iter++) {
        const size_t n = 4 + (size_t)(iter % 5);
        ph_vec3 p[8];
        for (size_t i = 0; i < n; i++) {
            /* Every third polygon convex and nearly planar, the others random. */
            if (iter % 3 == 0) {
                const double a = 6.283185307179586 * ((double)i + test_rng_uniform(&s, 0, 0.5)) / (double)n;
                p[i] = V((float)cos(a), (float)sin(a), (float)test_rng_uniform(&s, -0.05, 0.05));
            } else {
                p[i] = V((float)test_rng_uniform(&s, -1, 1), (float)test_rng_uniform(&s, -1, 1),
                         (float)test_rng_uniform(&s, -0.5, 0.5));
            }
        }
        /* Aim at a corner, a diagonal's midpoint or a random point. */
        ph_vec3 target;
        const size_t j = 1 + (size_t)(iter / 5) % (n - 1);
        switch (iter % 4) {
        case 0: target = p[j]; break;
        case 1: target = ph_vec3_scale(ph_vec3_add(p[0], p[j]), 0.5f); break;
        default:
            target = V((float)test_rng_uniform(&s, -1, 1), (float)test_rng_uniform(&s, -1, 1),
                       (float)test_rng_uniform(&s, -0.2, 0.2));
        }
        const ph_vec3 org = V((float)test_rng_uniform(&s, -3, 3), (float)test_rng_uniform(&s, -3, 3),
                              (float)test_rng_uniform(&s, 2, 4) * (iter & 1 ? 1.0f : -1.0f));
        ph_ray line = R(org, ph_vec3_sub(target, org));
        line.tmin = -INFINITY;
        ph_ray_space_hit h, th[8];
        const int w = ph_intersect_watertight(&line, p, n, PH_RULE_NONZERO, &h) ? h.winding : 0;
        int sum = 0, first = -1;
        for (size_t k = 0; k + 2 < n; k++) {
            const ph_vec3 tri[3] = { p[0], p[k + 1], p[k + 2] };
            const int wk = ph_intersect_watertight(&line, tri, 3, PH_RULE_NONZERO, &th[k]) ? th[k].winding : 0;
            sum += wk;
            if (first < 0 && wk != 0 && (wk > 0) == (w > 0))
                first = (int)k;
        }
        bad_sum += sum != w;
        if (w == 0 || first < 0)
            continue;
        hits++;
        bad_fan += h.fan != (uint32_t)first;
        bad_uv += h.u != th[first].u || h.v != th[first].v;
        bad_t += !(fabsf(h.t - th[first].t) <= 1e-5f * (1.0f + fabsf(h.t)));
    }
    CHECK(hits > 5000);
    CHECK_EQ_INT(bad_sum, 0);
    CHECK_EQ_INT(bad_fan, 0);
    CHECK_EQ_INT(bad_uv, 0);
    CHECK_EQ_INT(bad_t, 0);
}

/* A face in an axis plane is met where the ray meets that plane: exactly t =
 * 0 from a point on it, whatever the ray's direction (the interpolated t
 * alone would be off by rounding), for a quad (on its fan triangle) and for
 * a triangle alike: both are clamped to the face's flat box. Origins at
 * (x, y) in [-x_hi, x_hi] x [-0.9, y_hi], inside the face. */
static int axis_plane_misses(const ph_vec3 *v, size_t n, double x_hi, double y_hi, unsigned long long s)
{
    int bad = 0;
    for (int i = 0; i < 2000; i++) {
        const double y = test_rng_uniform(&s, -0.9, y_hi), x = test_rng_uniform(&s, -x_hi, x_hi);
        const ph_vec3 o = V((float)x, (float)y, 0.5f);
        const ph_vec3 d = V((float)test_rng_uniform(&s, -1, 1), (float)test_rng_uniform(&s, -1, 1),
                            (float)test_rng_uniform(&s, 0.1, 1) * (i & 1 ? 1.0f : -1.0f));
        ph_ray r = R(o, d);
        ph_ray_space_hit h;
        bad += !ph_intersect_watertight(&r, v, n, PH_RULE_NONZERO, &h) || h.t != 0.0f;
    }
    return bad;
}

static void test_axis_plane(void)
{
    const ph_vec3 quad[4] = { V(-1, -1, 0.5f), V(1, -1, 0.5f), V(1, 1, 0.5f), V(-1, 1, 0.5f) };
    const ph_vec3 tri[3] = { V(-1, -1, 0.5f), V(1, -1, 0.5f), V(0, 1, 0.5f) };
    CHECK_EQ_INT(axis_plane_misses(quad, 4, 0.9, 0.9, 11), 0);
    /* The triangle holds x in [-0.4, 0.4] for y <= 0. */
    CHECK_EQ_INT(axis_plane_misses(tri, 3, 0.4, 0.0, 12), 0);
}

/* A hit point lies in the face's bounding box (up to the rounding of one
 * division, 2^-20 of the coordinates here), for slivers at large
 * coordinates too, whose interpolated t can be off by far more than the
 * sliver's width: long thin triangles and quads at up to 2^20 from the
 * origin, rays from random points through random points of them. And the
 * case that fuzzing found: t was 0 where the ray's line meets the sliver's
 * plane at t = -2, so the ray (from t = 0) must miss. */
static void test_sliver_point_in_box(void)
{
    unsigned long long s = 13;
    int bad = 0, hits = 0;
    for (int i = 0; i < 20000; i++) {
        const double scale = ldexp(1.0, (int)test_rng_uniform(&s, 0, 21));
        const double c[3] = { test_rng_uniform(&s, -scale, scale), test_rng_uniform(&s, -scale, scale),
                              test_rng_uniform(&s, -scale, scale) };
        const double len = scale * test_rng_uniform(&s, 0.1, 1), width = len * ldexp(1.0, -(int)test_rng_uniform(&s, 8, 24));
        const double a = test_rng_uniform(&s, 0, 6.283185307179586), b = test_rng_uniform(&s, -1.5, 1.5);
        const double e[3] = { cos(a) * cos(b), sin(a) * cos(b), sin(b) }, f[3] = { -sin(a), cos(a), 0 };
        const size_t n = i & 1 ? 4 : 3;
        ph_vec3 v[4];
        for (size_t k = 0; k < n; k++) {
            const double se = k == 1 ? len : k == 2 ? (n == 3 ? 0.5 * len : len) : 0, sf = k >= 2 ? width : 0;
            v[k] = V((float)(c[0] + se * e[0] + sf * f[0]), (float)(c[1] + se * e[1] + sf * f[1]),
                     (float)(c[2] + se * e[2] + sf * f[2]));
        }
        /* A target inside (the middle of the long edge, lifted by a quarter
         * of the width), a random origin at up to the face's length away. */
        const double tw = test_rng_uniform(&s, 0.2, 0.8), lift = 0.25 * width;
        const double p[3] = { c[0] + tw * len * e[0] + lift * f[0], c[1] + tw * len * e[1] + lift * f[1],
                              c[2] + tw * len * e[2] + lift * f[2] };
        const double o[3] = { p[0] + len * test_rng_uniform(&s, -1, 1), p[1] + len * test_rng_uniform(&s, -1, 1),
                              p[2] + len * test_rng_uniform(&s, -1, 1) };
        ph_ray r = R(V((float)o[0], (float)o[1], (float)o[2]),
                     V((float)(p[0] - o[0]), (float)(p[1] - o[1]), (float)(p[2] - o[2])));
        r.tmin = -INFINITY;
        ph_ray_space_hit h;
        if (!ph_intersect_watertight(&r, v, n, PH_RULE_NONZERO, &h))
            continue;
        hits++;
        const float pt[3] = { r.org.x, r.org.y, r.org.z }, dt[3] = { r.dir.x, r.dir.y, r.dir.z };
        for (int k = 0; k < 3; k++) {
            float lo = INFINITY, hi = -INFINITY;
            for (size_t q = 0; q < n; q++) {
                const float w = k == 0 ? v[q].x : k == 1 ? v[q].y : v[q].z;
                lo = fminf(lo, w);
                hi = fmaxf(hi, w);
            }
            const double x = (double)pt[k] + (double)h.t * dt[k], tol = ldexp(scale + len, -20);
            bad += !(x >= lo - tol && x <= hi + tol);
        }
    }
    CHECK(hits > 10000);
    CHECK_EQ_INT(bad, 0);
    const ph_vec3 sliver[3] = { V(1, 2.2958874e-38f, 0), V(1.00000191f, 1.17549435e-38f, 8.8e-44f), V(0, 262144, 0) };
    const ph_ray r = R(V(0x1.00002p-1f, 0x1p+17f, 0x1p+0f), V(-0x1.e5ddeap-19f, 0x1p+0f, 0x1p-1f));
    CHECK(!ph_intersect_watertight(&r, sliver, 3, PH_RULE_EVEN_ODD, NULL));
    ph_ray back = r;
    back.tmin = -INFINITY;
    ph_ray_space_hit h;
    CHECK(ph_intersect_watertight(&back, sliver, 3, PH_RULE_EVEN_ODD, &h) && h.t < -1.0f && h.t > -3.0f);
}

int main(void)
{
    RUN(test_shared_edge_exactly_once);
    RUN(test_diagonal_leak);
    RUN(test_shared_vertex_fan);
    RUN(test_front_back_all_axes);
    RUN(test_triangle_barycentrics);
    RUN(test_pentagram_rules);
    RUN(test_nonconvex);
    RUN(test_interval_closed);
    RUN(test_pbrt_collinear);
    RUN(test_parallel_and_in_plane);
    RUN(test_hostile_numbers);
    RUN(test_polygon_fan_sum);
    RUN(test_axis_plane);
    RUN(test_sliver_point_in_box);
    return test_report();
}
