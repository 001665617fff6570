/*
 * test_geom_plane.c - steps 1 and 2 of the lecture: the polygon's plane, the
 * parallel test <n, d> != 0, t = (dist - <n, p0>) / <n, d>, the closed interval
 * test and the point p0 + t d, including parallel, in-plane, behind-the-origin,
 * boundary-of-interval and NaN/Inf cases.
 */
#include "test.h"

#include <polyhit/polyhit.h>

static ph_vec3 V(float x, float y, float z) { return ph_vec3_make(x, y, z); }

static ph_ray R(ph_vec3 o, ph_vec3 d, float tmin, float tmax)
{
    ph_ray r = { o, tmin, d, tmax };
    return r;
}

static bool plane_is_zero(const ph_plane *p)
{
    return p->n.x == 0.0f && p->n.y == 0.0f && p->n.z == 0.0f && p->dist == 0.0f;
}

/* The plane of a counter-clockwise square at z = 2 has the unit normal +z and
 * dist 2; the same square clockwise has -z and dist -2. */
static void test_plane_from_square(void)
{
    const ph_vec3 ccw[4] = { V(0, 0, 2), V(3, 0, 2), V(3, 3, 2), V(0, 3, 2) };
    const ph_vec3 cw[4] = { V(0, 0, 2), V(0, 3, 2), V(3, 3, 2), V(3, 0, 2) };
    ph_plane p;
    CHECK_EQ_INT(ph_plane_from_polygon(ccw, 4, &p), PH_OK);
    CHECK(p.n.x == 0.0f && p.n.y == 0.0f && p.n.z == 1.0f);
    CHECK(p.dist == 2.0f);
    CHECK_EQ_INT(ph_plane_from_polygon(cw, 4, &p), PH_OK);
    CHECK(p.n.x == 0.0f && p.n.y == 0.0f && p.n.z == -1.0f);
    CHECK(p.dist == -2.0f);
}

/* A tilted triangle: the normal is unit length, perpendicular to the edges and
 * every vertex lies on the plane (signed distance ~ 0). */
static void test_plane_from_tilted_triangle(void)
{
    const ph_vec3 t[3] = { V(1, 0, 0), V(0, 2, 0), V(0, 0, 3) };
    ph_plane p;
    CHECK_EQ_INT(ph_plane_from_polygon(t, 3, &p), PH_OK);
    CHECK_NEAR(ph_vec3_length(p.n), 1.0, 1e-6);
    /* Normal of x/1 + y/2 + z/3 = 1 is (6, 3, 2) / 7, pointing away from the origin. */
    CHECK_NEAR(p.n.x, 6.0 / 7.0, 1e-6);
    CHECK_NEAR(p.n.y, 3.0 / 7.0, 1e-6);
    CHECK_NEAR(p.n.z, 2.0 / 7.0, 1e-6);
    CHECK_NEAR(p.dist, 6.0 / 7.0, 1e-6);
    for (int i = 0; i < 3; i++)
        CHECK_NEAR(ph_plane_signed_distance(&p, t[i]), 0.0, 1e-6);
    /* The origin is on the back side, dist away. */
    CHECK_NEAR(ph_plane_signed_distance(&p, V(0, 0, 0)), -6.0 / 7.0, 1e-6);
    CHECK_NEAR(ph_plane_signed_distance(&p, V(6, 3, 2)), 49.0 / 7.0 - 6.0 / 7.0, 1e-5);
}

/* A non-planar quad gets the plane through its centroid: two vertices above
 * and two below by the same amount. */
static void test_plane_nonplanar_centroid(void)
{
    const ph_vec3 q[4] = { V(0, 0, 0.1f), V(1, 0, -0.1f), V(1, 1, 0.1f), V(0, 1, -0.1f) };
    ph_plane p;
    CHECK_EQ_INT(ph_plane_from_polygon(q, 4, &p), PH_OK);
    CHECK_NEAR(p.n.z, 1.0, 1e-6);
    CHECK_NEAR(ph_plane_signed_distance(&p, q[0]), 0.1, 1e-6);
    CHECK_NEAR(ph_plane_signed_distance(&p, q[1]), -0.1, 1e-6);
}

/* Degenerate input: NULL and n < 3 are invalid arguments; zero area (collinear,
 * all equal) and NaN/Inf coordinates are degenerate, and *out is zeroed. */
static void test_plane_degenerate(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    const ph_vec3 line[3] = { V(0, 0, 0), V(1, 1, 1), V(2, 2, 2) };
    const ph_vec3 same[3] = { V(4, 5, 6), V(4, 5, 6), V(4, 5, 6) };
    const ph_vec3 nan3[3] = { V(0, 0, 0), V(NAN, 0, 0), V(0, 1, 0) };
    const ph_vec3 inf3[3] = { V(0, 0, 0), V(1, 0, 0), V(0, INFINITY, 0) };
    /* Huge coordinates whose Newell products overflow float but not double. */
    const ph_vec3 huge[3] = { V(-3e38f, -3e38f, 0), V(3e38f, -3e38f, 0), V(0, 3e38f, 0) };
    ph_plane p;
    p.n = V(7, 7, 7); p.dist = 7;
    CHECK_EQ_INT(ph_plane_from_polygon(NULL, 3, &p), PH_ERROR_INVALID_ARGUMENT);
    CHECK(plane_is_zero(&p));
    CHECK_EQ_INT(ph_plane_from_polygon(sq, 3, NULL), PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_plane_from_polygon(sq, 2, &p), PH_ERROR_INVALID_ARGUMENT);
    p.n = V(7, 7, 7); p.dist = 7;
    CHECK_EQ_INT(ph_plane_from_polygon(line, 3, &p), PH_ERROR_DEGENERATE);
    CHECK(plane_is_zero(&p));
    p.n = V(7, 7, 7); p.dist = 7;
    CHECK_EQ_INT(ph_plane_from_polygon(same, 3, &p), PH_ERROR_DEGENERATE);
    CHECK(plane_is_zero(&p));
    p.n = V(7, 7, 7); p.dist = 7;
    CHECK_EQ_INT(ph_plane_from_polygon(nan3, 3, &p), PH_ERROR_DEGENERATE);
    CHECK(plane_is_zero(&p));
    p.n = V(7, 7, 7); p.dist = 7;
    CHECK_EQ_INT(ph_plane_from_polygon(inf3, 3, &p), PH_ERROR_DEGENERATE);
    CHECK(plane_is_zero(&p));
    CHECK_EQ_INT(ph_plane_from_polygon(huge, 3, &p), PH_OK);
    CHECK(p.n.z == 1.0f);
    CHECK(ph_plane_signed_distance(NULL, V(0, 0, 0)) != ph_plane_signed_distance(NULL, V(0, 0, 0)));
}

/* The pbrt-v4 triangle is collinear: all x equal, all z equal. Its plane is
 * degenerate, which is what keeps every method from hitting it. */
static void test_plane_pbrt_collinear(void)
{
    const ph_vec3 t[3] = { V(-1113.45459f, -79.049614f, -56.2431908f),
                           V(-1113.45459f, -87.0922699f, -56.2431908f),
                           V(-1113.45459f, -79.2090149f, -56.2431908f) };
    ph_plane p;
    CHECK_EQ_INT(ph_plane_from_polygon(t, 3, &p), PH_ERROR_DEGENERATE);
}

/* Step 1: <n, d> is the cosine for unit vectors; zero for parallel and for
 * in-plane rays (which then do not meet the plane); negative from the front. */
static void test_step1_parallel_and_in_plane(void)
{
    const ph_plane p = { { 0, 0, 1 }, 0.0f };
    const ph_ray down = R(V(0.5f, 0.5f, 1), V(0, 0, -1), 0, INFINITY);
    const ph_ray up = R(V(0.5f, 0.5f, -1), V(0, 0, 2), 0, INFINITY);
    const ph_ray parallel = R(V(0, 0, 1), V(1, 1, 0), 0, INFINITY);
    const ph_ray in_plane = R(V(-3, 0.5f, 0), V(1, 0, 0), 0, INFINITY);
    CHECK(ph_plane_ray_dot(&p, &down) == -1.0f);
    CHECK(ph_plane_ray_dot(&p, &up) == 2.0f);
    CHECK(ph_ray_meets_plane(&p, &down));
    CHECK(ph_ray_meets_plane(&p, &up));
    CHECK(ph_plane_ray_dot(&p, &parallel) == 0.0f);
    CHECK(!ph_ray_meets_plane(&p, &parallel));
    CHECK(!ph_ray_meets_plane(&p, &in_plane));
    CHECK(isnan(ph_ray_plane_t(&p, &parallel)));
    CHECK(isnan(ph_ray_plane_t(&p, &in_plane)));
    CHECK(!ph_ray_plane_intersect(&p, &parallel, NULL, NULL));
    CHECK(!ph_ray_plane_intersect(&p, &in_plane, NULL, NULL));
    /* A direction so small that <n, d> underflows float still meets the plane:
     * step 1 is decided in double. */
    const ph_ray tiny = R(V(0, 0, 1), V(0, 0, -1e-30f), 0, INFINITY);
    const ph_plane tilted = { { 1e-20f, 0, 0 }, 0.0f };
    const ph_ray tiny2 = R(V(1, 0, 0), V(-1e-30f, 0, 0), 0, INFINITY);
    CHECK(ph_ray_meets_plane(&p, &tiny));
    CHECK(ph_ray_meets_plane(&tilted, &tiny2));
    CHECK(ph_plane_ray_dot(&tilted, &tiny2) == 0.0f); /* the float rounds to zero */
    /* NULL arguments: no meeting, NaN. */
    CHECK(!ph_ray_meets_plane(NULL, &down));
    CHECK(!ph_ray_meets_plane(&p, NULL));
    CHECK(isnan(ph_plane_ray_dot(NULL, &down)));
    CHECK(isnan(ph_ray_plane_t(&p, NULL)));
}

/* Step 2: t for known rays, the point p0 + t d on the plane, from either side,
 * and for unnormalised directions (t in units of |d|). */
static void test_step2_known_t(void)
{
    const ph_plane p = { { 0, 0, 1 }, 2.0f };
    const ph_ray r1 = R(V(1, 1, 5), V(0, 0, -1), 0, INFINITY);
    const ph_ray r2 = R(V(1, 1, -4), V(0, 0, 3), 0, INFINITY);
    const ph_ray r3 = R(V(1, 1, 6), V(1, -2, -2), 0, INFINITY);
    CHECK(ph_ray_plane_t(&p, &r1) == 3.0f);
    CHECK(ph_ray_plane_t(&p, &r2) == 2.0f);
    CHECK(ph_ray_plane_t(&p, &r3) == 2.0f);
    float t = 0;
    ph_vec3 x = V(0, 0, 0);
    CHECK(ph_ray_plane_intersect(&p, &r3, &t, &x));
    CHECK(t == 2.0f);
    CHECK(x.x == 3.0f && x.y == -3.0f && x.z == 2.0f);
    /* Either output may be NULL. */
    CHECK(ph_ray_plane_intersect(&p, &r3, NULL, &x));
    CHECK(ph_ray_plane_intersect(&p, &r3, &t, NULL));
    /* ph_ray_at is the line, for any t. */
    const ph_vec3 y = ph_ray_at(&r3, -0.5f);
    CHECK(y.x == 0.5f && y.y == 2.0f && y.z == 7.0f);
    CHECK(isnan(ph_ray_at(NULL, 1.0f).x));
}

/* The interval is closed: t == tmin and t == tmax are hits, the next float
 * beyond either end is not, NaN never is, and with tmin = 0 a plane behind the
 * origin is rejected. */
static void test_interval(void)
{
    const ph_plane p = { { 0, 0, 1 }, 0.0f };
    const ph_vec3 o = V(0.25f, 0.25f, 1), d = V(0, 0, -1); /* t = 1 exactly */
    ph_ray r = R(o, d, 1.0f, 1.0f);
    CHECK(ph_ray_plane_t(&p, &r) == 1.0f);
    CHECK(ph_interval_contains(&r, 1.0f));
    CHECK(ph_ray_plane_intersect(&p, &r, NULL, NULL));
    r = R(o, d, 1.0f, INFINITY);
    CHECK(ph_ray_plane_intersect(&p, &r, NULL, NULL));
    r = R(o, d, 0.0f, 1.0f);
    CHECK(ph_ray_plane_intersect(&p, &r, NULL, NULL));
    r = R(o, d, nextafterf(1.0f, 2.0f), INFINITY);
    CHECK(!ph_interval_contains(&r, 1.0f));
    CHECK(!ph_ray_plane_intersect(&p, &r, NULL, NULL));
    r = R(o, d, 0.0f, nextafterf(1.0f, 0.0f));
    CHECK(!ph_interval_contains(&r, 1.0f));
    CHECK(!ph_ray_plane_intersect(&p, &r, NULL, NULL));
    /* Behind the origin: t = -1. */
    r = R(V(0.25f, 0.25f, -1), d, 0.0f, INFINITY);
    CHECK(ph_ray_plane_t(&p, &r) == -1.0f);
    CHECK(!ph_ray_plane_intersect(&p, &r, NULL, NULL));
    r.tmin = -INFINITY;
    CHECK(ph_ray_plane_intersect(&p, &r, NULL, NULL));
    /* NaN t and NaN bounds. */
    r = R(o, d, 0.0f, INFINITY);
    CHECK(!ph_interval_contains(&r, NAN));
    CHECK(ph_interval_contains(&r, INFINITY)); /* the bare test is literal */
    r.tmin = NAN;
    CHECK(!ph_interval_contains(&r, 1.0f));
    r = R(o, d, 0.0f, NAN);
    CHECK(!ph_interval_contains(&r, 1.0f));
    CHECK(!ph_interval_contains(NULL, 1.0f));
}

/* NaN and Inf rays: NaN t, no meeting or no hit, never a crash. */
static void test_nonfinite_rays(void)
{
    const ph_plane p = { { 0, 0, 1 }, 0.0f };
    const ph_ray nan_org = R(V(NAN, 0, 1), V(0, 0, -1), 0, INFINITY);
    const ph_ray nan_dir = R(V(0, 0, 1), V(0, 0, NAN), 0, INFINITY);
    const ph_ray inf_dir = R(V(0, 0, 1), V(0, 0, -INFINITY), 0, INFINITY);
    const ph_ray inf_org = R(V(0, 0, INFINITY), V(0, 0, -1), 0, INFINITY);
    const ph_ray nan_z = R(V(0, 0, NAN), V(0, 0, -1), 0, INFINITY);
    /* Any NaN coordinate makes t NaN (0 * NaN is NaN), hence no hit. */
    CHECK(isnan(ph_ray_plane_t(&p, &nan_org)));
    CHECK(!ph_ray_plane_intersect(&p, &nan_org, NULL, NULL));
    CHECK(!ph_ray_meets_plane(&p, &nan_dir));
    CHECK(isnan(ph_ray_plane_t(&p, &nan_dir)));
    CHECK(!ph_ray_meets_plane(&p, &inf_dir));
    CHECK(isnan(ph_ray_plane_t(&p, &inf_dir)));
    CHECK(isnan(ph_ray_plane_t(&p, &inf_org)));
    CHECK(!ph_ray_plane_intersect(&p, &inf_org, NULL, NULL));
    CHECK(isnan(ph_ray_plane_t(&p, &nan_z)));
    CHECK(!ph_ray_plane_intersect(&p, &nan_z, NULL, NULL));
    const ph_plane nan_plane = { { NAN, 0, 0 }, 0.0f };
    const ph_ray ok = R(V(0, 0, 1), V(0, 0, -1), 0, INFINITY);
    CHECK(!ph_ray_meets_plane(&nan_plane, &ok));
    CHECK(isnan(ph_ray_plane_t(&nan_plane, &ok)));
    CHECK(isnan(ph_plane_signed_distance(&nan_plane, V(1, 0, 0))));
    /* A ray so nearly parallel that t overflows float is not a hit even with
     * tmax = INFINITY. */
    const ph_ray grazing = R(V(0, 0, 1e30f), V(1, 0, -1e-30f), 0, INFINITY);
    CHECK(ph_ray_meets_plane(&p, &grazing));
    CHECK(isinf(ph_ray_plane_t(&p, &grazing)));
    CHECK(!ph_ray_plane_intersect(&p, &grazing, NULL, NULL));
}

/* For random polygons (regular k-gons in random planes) and random rays that
 * meet them, the point p0 + t d lies on the plane to float accuracy, and the
 * plane passes through every vertex. */
static void test_random_planes(void)
{
    unsigned long long s = 42;
    int off_plane = 0, vertex_off = 0, missed = 0;
    for (int it = 0; it < 2000; it++) {
        /* Random orthonormal frame (e1, e2, n). */
        ph_vec3 n = ph_vec3_normalize(V((float)test_rng_uniform(&s, -1, 1),
                                        (float)test_rng_uniform(&s, -1, 1),
                                        (float)test_rng_uniform(&s, -1, 1)));
        ph_vec3 helper = fabsf(n.x) < 0.5f ? V(1, 0, 0) : V(0, 1, 0);
        ph_vec3 e1 = ph_vec3_normalize(ph_vec3_cross(helper, n));
        ph_vec3 e2 = ph_vec3_cross(n, e1);
        const float scale = (float)pow(10.0, test_rng_uniform(&s, -2, 3));
        const ph_vec3 c = V((float)test_rng_uniform(&s, -5, 5) * scale,
                            (float)test_rng_uniform(&s, -5, 5) * scale,
                            (float)test_rng_uniform(&s, -5, 5) * scale);
        const int k = 3 + it % 6;
        ph_vec3 v[8];
        for (int i = 0; i < k; i++) {
            const double a = 6.283185307179586 * i / k;
            v[i] = ph_vec3_add(c, ph_vec3_add(ph_vec3_scale(e1, (float)cos(a) * scale),
                                               ph_vec3_scale(e2, (float)sin(a) * scale)));
        }
        ph_plane p;
        if (ph_plane_from_polygon(v, (size_t)k, &p) != PH_OK) {
            missed++;
            continue;
        }
        /* Counter-clockwise about n by construction, so the plane normal is n. */
        if (ph_vec3_dot(p.n, n) < 0.9999f)
            missed++;
        for (int i = 0; i < k; i++)
            if (fabsf(ph_plane_signed_distance(&p, v[i])) > 1e-5f * (scale + 5 * scale))
                vertex_off++;
        const ph_vec3 o = ph_vec3_add(c, V((float)test_rng_uniform(&s, -3, 3) * scale,
                                           (float)test_rng_uniform(&s, -3, 3) * scale,
                                           (float)test_rng_uniform(&s, -3, 3) * scale));
        const ph_vec3 target = ph_vec3_add(c, ph_vec3_scale(e1, 0.3f * scale));
        const ph_ray r = R(o, ph_vec3_sub(target, o), -INFINITY, INFINITY);
        float t;
        ph_vec3 x;
        if (!ph_ray_plane_intersect(&p, &r, &t, &x)) {
            missed++;
            continue;
        }
        if (fabsf(ph_plane_signed_distance(&p, x)) > 1e-5f * 10 * scale)
            off_plane++;
        CHECK_NEAR(t, 1.0, 1e-4);
    }
    CHECK_EQ_INT(missed, 0);
    CHECK_EQ_INT(vertex_off, 0);
    CHECK_EQ_INT(off_plane, 0);
}

int main(void)
{
    RUN(test_plane_from_square);
    RUN(test_plane_from_tilted_triangle);
    RUN(test_plane_nonplanar_centroid);
    RUN(test_plane_degenerate);
    RUN(test_plane_pbrt_collinear);
    RUN(test_step1_parallel_and_in_plane);
    RUN(test_step2_known_t);
    RUN(test_interval);
    RUN(test_nonfinite_rays);
    RUN(test_random_planes);
    return test_report();
}
