/*
 * test_geom_analysis.c - polygon analysis: each defect is reported with its own
 * bit and vertex by a polygon that has exactly that defect, clean polygons
 * report none, and the measured quantities (area, plane, planarity error,
 * convexity, orientation) match hand-computed values.
 */
#include "test.h"

#include <polyhit/polyhit.h>

static ph_vec3 V(float x, float y, float z) { return ph_vec3_make(x, y, z); }

static size_t bit_index(uint32_t bit)
{
    size_t k = 0;
    while ((1u << k) != bit)
        k++;
    return k;
}

/* A regular hexagon of circumradius 2 in the tilted plane spanned by
 * u = (1, 0, 1)/sqrt2 and w = (0, 1, 0), around (3, -1, 2). */
static void tilted_hexagon(ph_vec3 out[6])
{
    const double s = 1.0 / sqrt(2.0);
    for (int i = 0; i < 6; i++) {
        const double a = 3.14159265358979323846 * i / 3.0;
        const double x = 2 * cos(a), y = 2 * sin(a);
        out[i] = V((float)(3 + x * s), (float)(-1 + y), (float)(2 + x * s));
    }
}

/* Triangle, square, tilted convex hexagon and L-shape have no defect at all;
 * all but the L are convex. */
static void test_clean_polygons(void)
{
    const ph_vec3 tri[3] = { V(0, 0, 0), V(4, 0, 0), V(0, 3, 0) };
    const ph_vec3 sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    const ph_vec3 ell[6] = { V(0, 0, 0), V(2, 0, 0), V(2, 1, 0), V(1, 1, 0), V(1, 2, 0), V(0, 2, 0) };
    ph_vec3 hex[6];
    tilted_hexagon(hex);
    ph_polygon_info info;

    CHECK_EQ_INT(ph_polygon_analyze(tri, 3, 0.0f, &info), 0);
    CHECK(info.convex);
    CHECK_NEAR(info.area, 6.0, 1e-6);
    CHECK_NEAR(info.normal.z, 1.0, 1e-7);

    CHECK_EQ_INT(ph_polygon_analyze(sq, 4, 0.0f, &info), 0);
    CHECK(info.convex);
    CHECK_NEAR(info.diagonal, sqrt(2.0), 1e-6);

    CHECK_EQ_INT(ph_polygon_analyze(hex, 6, 0.0f, &info), 0);
    CHECK_EQ_INT(info.defects, 0);
    CHECK(info.convex);
    CHECK(info.planarity_error < 1e-6f);

    CHECK_EQ_INT(ph_polygon_analyze(ell, 6, 0.0f, &info), 0);
    CHECK(!info.convex);
    CHECK_NEAR(info.area, 3.0, 1e-6);
}

/* Fewer than three vertices (and no array at all) is the only defect reported,
 * and it is a rejecting one. */
static void test_too_few_vertices(void)
{
    const ph_vec3 seg[2] = { V(0, 0, 0), V(1, 0, 0) };
    ph_polygon_info info;
    CHECK_EQ_INT(ph_polygon_analyze(seg, 2, 0.0f, &info), PH_DEFECT_TOO_FEW_VERTICES);
    CHECK(info.defects & PH_DEFECTS_REJECTED);
    CHECK_EQ_INT(ph_polygon_analyze(NULL, 0, 0.0f, &info), PH_DEFECT_TOO_FEW_VERTICES);
    CHECK(!info.convex);
    /* A NULL info must not crash either. */
    CHECK_EQ_INT(ph_polygon_analyze(seg, 2, 0.0f, NULL), PH_DEFECT_TOO_FEW_VERTICES);
}

/* NaN and Inf coordinates: only the non-finite bit, at the first bad vertex,
 * and measurements that cannot be taken are NaN, not garbage. */
static void test_nonfinite(void)
{
    const ph_vec3 a[4] = { V(0, 0, 0), V(1, 0, 0), V(1, NAN, 0), V(0, INFINITY, 0) };
    const ph_vec3 b[3] = { V(0, 0, 0), V(1, 0, -INFINITY), V(0, 1, 0) };
    ph_polygon_info info;
    CHECK_EQ_INT(ph_polygon_analyze(a, 4, 0.0f, &info), PH_DEFECT_NONFINITE);
    CHECK_EQ_INT(info.defect_vertex[bit_index(PH_DEFECT_NONFINITE)], 2);
    CHECK(isnan(info.area));
    CHECK(!info.convex);
    CHECK_EQ_INT(ph_polygon_analyze(b, 3, 0.0f, &info), PH_DEFECT_NONFINITE);
    CHECK_EQ_INT(info.defect_vertex[bit_index(PH_DEFECT_NONFINITE)], 1);
    CHECK(info.normal.x == 0 && info.normal.y == 0 && info.normal.z == 0);
}

/* Zero area without any other defect: a bow-tie whose lobes cancel exactly,
 * a zig-zag in 3D whose Newell normal is zero, and a bow-tie whose net area is
 * 2^-41 (non-zero but below PH_ZERO_AREA_TOLERANCE * diagonal^2); a bow-tie
 * with net area 2^-31 is above it and is only self-intersecting. */
static void test_zero_area(void)
{
    const ph_vec3 bow[4] = { V(0, 0, 0), V(1, 1, 0), V(1, 0, 0), V(0, 1, 0) };
    const ph_vec3 zig[4] = { V(0, 0, 0), V(1, 1, 1), V(2, 0, 0), V(3, 1, 1) };
    const float tiny = ldexpf(1.0f, -40), small = ldexpf(1.0f, -30);
    const ph_vec3 bow_tiny[4] = { V(0, tiny, 0), V(1, 1, 0), V(1, 0, 0), V(0, 1, 0) };
    const ph_vec3 bow_small[4] = { V(0, small, 0), V(1, 1, 0), V(1, 0, 0), V(0, 1, 0) };
    ph_polygon_info info;

    CHECK_EQ_INT(ph_polygon_analyze(bow, 4, 0.0f, &info), PH_DEFECT_ZERO_AREA);
    CHECK_EQ_INT(info.defect_vertex[bit_index(PH_DEFECT_ZERO_AREA)], 0);
    CHECK(info.normal.x == 0 && info.normal.y == 0 && info.normal.z == 0);
    CHECK(!info.convex);
    CHECK_EQ_INT(ph_polygon_analyze(zig, 4, 0.0f, &info), PH_DEFECT_ZERO_AREA);

    CHECK_EQ_INT(ph_polygon_analyze(bow_tiny, 4, 0.0f, &info), PH_DEFECT_ZERO_AREA);
    CHECK(info.area > 0.0f); /* the Newell normal itself is not zero */
    CHECK_EQ_INT(ph_polygon_analyze(bow_small, 4, 0.0f, &info), PH_DEFECT_SELF_INTERSECTING);
    CHECK_NEAR(info.area, ldexp(1.0, -31), 1e-15);
}

/* Equal consecutive vertices, including last == first, are flagged at the
 * first of the pair and accepted: the polygon keeps its plane and convexity,
 * and the repeat is not also called collinear or self-touching. */
static void test_repeated_vertex(void)
{
    const ph_vec3 mid[5] = { V(0, 0, 0), V(1, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    const ph_vec3 wrap[5] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0), V(0, 0, 0) };
    const ph_vec3 triple[6] = { V(0, 0, 0), V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(1, 1, 0),
                                V(1, 1, 0) };
    ph_polygon_info info;
    CHECK_EQ_INT(ph_polygon_analyze(mid, 5, 0.0f, &info), PH_DEFECT_REPEATED_VERTEX);
    CHECK_EQ_INT(info.defect_vertex[bit_index(PH_DEFECT_REPEATED_VERTEX)], 1);
    CHECK(info.convex);
    CHECK_NEAR(info.area, 1.0, 1e-7);
    CHECK_EQ_INT(ph_polygon_analyze(wrap, 5, 0.0f, &info), PH_DEFECT_REPEATED_VERTEX);
    CHECK_EQ_INT(info.defect_vertex[bit_index(PH_DEFECT_REPEATED_VERTEX)], 4);
    CHECK(info.convex);
    CHECK_EQ_INT(ph_polygon_analyze(triple, 6, 0.0f, &info), PH_DEFECT_REPEATED_VERTEX);
    CHECK_EQ_INT(info.defect_vertex[bit_index(PH_DEFECT_REPEATED_VERTEX)], 0);
    CHECK(info.convex);
}

/* A vertex in the middle of a straight edge, or off it by less than
 * PH_COLLINEAR_TOLERANCE of a turn, is collinear; a convex polygon stays
 * convex. A turn 40 times above the tolerance is not collinear. A spike (the
 * boundary turning back on itself) is collinear and not convex. */
static void test_collinear(void)
{
    const ph_vec3 run[5] = { V(0, 0, 0), V(1, 0, 0), V(2, 0, 0), V(2, 1, 0), V(0, 1, 0) };
    const ph_vec3 near[5] = { V(0, 0, 0), V(1, 1e-7f, 0), V(2, 0, 0), V(2, 1, 0), V(0, 1, 0) };
    const ph_vec3 above[5] = { V(0, 0, 0), V(1, -2e-5f, 0), V(2, 0, 0), V(2, 1, 0), V(0, 1, 0) };
    const ph_vec3 spike[5] = { V(0, 0, 0), V(2, 0, 0), V(2, 2, 0), V(2, 3, 0), V(2, 1, 0) };
    ph_polygon_info info;
    CHECK_EQ_INT(ph_polygon_analyze(run, 5, 0.0f, &info), PH_DEFECT_COLLINEAR);
    CHECK_EQ_INT(info.defect_vertex[bit_index(PH_DEFECT_COLLINEAR)], 1);
    CHECK(info.convex);
    CHECK_EQ_INT(ph_polygon_analyze(near, 5, 0.0f, &info), PH_DEFECT_COLLINEAR);
    CHECK(info.convex);
    CHECK_EQ_INT(ph_polygon_analyze(above, 5, 0.0f, &info), 0);
    CHECK(info.convex); /* the vertex bulges outwards */
    CHECK(ph_polygon_analyze(spike, 5, 0.0f, &info) & PH_DEFECT_COLLINEAR);
    CHECK(!info.convex);
}

/* The twisted quad (0,0,0) (1,0,0) (1,1,h) (0,1,0): every vertex is
 * h / (2 |N|) = 0.05 / sqrt(4.02) from the centroid plane for h = 0.1, which is
 * non-planar at the default tolerance and accepted at a looser one. */
static void test_nonplanar(void)
{
    const ph_vec3 q[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0.1f), V(0, 1, 0) };
    ph_polygon_info info;
    CHECK_EQ_INT(ph_polygon_analyze(q, 4, 0.0f, &info), PH_DEFECT_NONPLANAR);
    const double expect = 0.05 / sqrt(4.02);
    CHECK_NEAR(info.planarity_error, expect, 1e-7);
    CHECK_EQ_INT(info.defect_vertex[bit_index(PH_DEFECT_NONPLANAR)], 0);
    CHECK(info.convex);
    CHECK_EQ_INT(ph_polygon_analyze(q, 4, 0.05f, &info), 0);
    CHECK_NEAR(info.planarity_error, expect, 1e-7);
    /* Negative or NaN tolerances fall back to the default. */
    CHECK_EQ_INT(ph_polygon_analyze(q, 4, -1.0f, &info), PH_DEFECT_NONPLANAR);
    CHECK_EQ_INT(ph_polygon_analyze(q, 4, NAN, &info), PH_DEFECT_NONPLANAR);
}

/* The plane is the unit Newell normal through the vertex centroid:
 * dist = <n, centroid>, and every vertex of a planar polygon is on it. */
static void test_plane(void)
{
    ph_vec3 hex[6];
    tilted_hexagon(hex);
    ph_polygon_info info;
    ph_polygon_analyze(hex, 6, 0.0f, &info);
    const double s = 1.0 / sqrt(2.0);
    CHECK_NEAR(info.plane.n.x, -s, 1e-6);
    CHECK_NEAR(info.plane.n.y, 0.0, 1e-6);
    CHECK_NEAR(info.plane.n.z, s, 1e-6);
    CHECK_NEAR(info.plane.dist, (-3 + 2) * s, 1e-6);
    CHECK_NEAR(ph_vec3_length(info.normal), 1.0, 1e-6);
    CHECK_NEAR(info.area, 1.5 * sqrt(3.0) * 4, 1e-5);
    for (int i = 0; i < 6; i++)
        CHECK_NEAR(ph_vec3_dot(info.plane.n, hex[i]), info.plane.dist, 1e-6);
}

/* Crossing edges (a bow-tie with unequal lobes, a pentagram) and a boundary
 * touching itself at a vertex are self-intersecting; the pentagram turns one
 * way throughout but twice around, so it is not convex. */
static void test_self_intersecting(void)
{
    const ph_vec3 bow[4] = { V(0, 0, 0), V(2, 2, 0), V(2, 0, 0), V(0, 1, 0) };
    const ph_vec3 pinch[6] = { V(0, 0, 0), V(2, -1, 0), V(2, 1, 0), V(0, 0, 0), V(-2, 1, 0),
                               V(-2, -1, 0) };
    ph_vec3 star[5];
    for (int i = 0; i < 5; i++) {
        const double a = 2 * 3.14159265358979323846 * (2 * i) / 5 + 0.5;
        star[i] = V((float)cos(a), (float)sin(a), 0.0f);
    }
    ph_polygon_info info;
    CHECK_EQ_INT(ph_polygon_analyze(bow, 4, 0.0f, &info), PH_DEFECT_SELF_INTERSECTING);
    CHECK_EQ_INT(info.defect_vertex[bit_index(PH_DEFECT_SELF_INTERSECTING)], 0);
    CHECK_NEAR(info.area, 1.0, 1e-7); /* lobes 4/3 and 1/3, oppositely wound */
    CHECK(!info.convex);
    CHECK_EQ_INT(ph_polygon_analyze(pinch, 6, 0.0f, &info), PH_DEFECT_SELF_INTERSECTING);
    CHECK(!info.convex);
    CHECK_EQ_INT(ph_polygon_analyze(star, 5, 0.0f, &info), PH_DEFECT_SELF_INTERSECTING);
    CHECK(!info.convex);
}

/* Above PH_SELF_INTERSECTION_MAX_N vertices the pair test is skipped (so a
 * {65/2} star is not flagged), but convexity still sees the double turn; the
 * same regular 65-gon traversed once is convex. */
static void test_self_intersection_limit(void)
{
    enum { K = 65 };
    ph_vec3 star[K], ring[K];
    for (int i = 0; i < K; i++) {
        const double a = 2 * 3.14159265358979323846 * (2 * i) / K;
        const double b = 2 * 3.14159265358979323846 * i / K;
        star[i] = V((float)cos(a), (float)sin(a), 0.0f);
        ring[i] = V((float)cos(b), (float)sin(b), 0.0f);
    }
    CHECK(K > PH_SELF_INTERSECTION_MAX_N);
    ph_polygon_info info;
    CHECK_EQ_INT(ph_polygon_analyze(star, K, 0.0f, &info) & PH_DEFECT_SELF_INTERSECTING, 0);
    CHECK(!info.convex);
    CHECK_EQ_INT(ph_polygon_analyze(ring, K, 0.0f, &info), 0);
    CHECK(info.convex);
    /* At or below the limit the pair test runs: the {63/2} star is flagged. */
    ph_polygon_info info63;
    ph_vec3 star63[63];
    for (int i = 0; i < 63; i++) {
        const double a = 2 * 3.14159265358979323846 * (2 * i) / 63;
        star63[i] = V((float)cos(a), (float)sin(a), 0.0f);
    }
    CHECK(ph_polygon_analyze(star63, 63, 0.0f, &info63) & PH_DEFECT_SELF_INTERSECTING);
}

/* Orientation: counter-clockwise iff the eye looks against the Newell normal;
 * also for a polygon whose normal points along -x; edge-on, zero-area and
 * non-finite input are degenerate. */
static void test_orientation(void)
{
    const ph_vec3 sq[4] = { V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0) };
    /* In the plane x = 5, counter-clockwise seen from -x: normal (-1, 0, 0). */
    const ph_vec3 side[3] = { V(5, 0, 0), V(5, 0, 1), V(5, 1, 0) };
    const ph_vec3 bow[4] = { V(0, 0, 0), V(1, 1, 0), V(1, 0, 0), V(0, 1, 0) };
    const ph_vec3 bad[3] = { V(0, 0, 0), V(NAN, 0, 0), V(0, 1, 0) };
    CHECK_EQ_INT(ph_polygon_orientation(sq, 4, V(0, 0, -1)), PH_ORIENTATION_CCW);
    CHECK_EQ_INT(ph_polygon_orientation(sq, 4, V(0.3f, -0.2f, 1)), PH_ORIENTATION_CW);
    CHECK_EQ_INT(ph_polygon_orientation(sq, 4, V(1, 0, 0)), PH_ORIENTATION_DEGENERATE);
    CHECK_EQ_INT(ph_polygon_orientation(side, 3, V(1, 0, 0)), PH_ORIENTATION_CCW);
    CHECK_EQ_INT(ph_polygon_orientation(side, 3, V(-1, 0, 0)), PH_ORIENTATION_CW);
    CHECK_EQ_INT(ph_polygon_orientation(bow, 4, V(0, 0, -1)), PH_ORIENTATION_DEGENERATE);
    CHECK_EQ_INT(ph_polygon_orientation(bad, 3, V(0, 0, -1)), PH_ORIENTATION_DEGENERATE);
    CHECK_EQ_INT(ph_polygon_orientation(sq, 4, V(0, 0, NAN)), PH_ORIENTATION_DEGENERATE);
    CHECK_EQ_INT(ph_polygon_orientation(sq, 2, V(0, 0, -1)), PH_ORIENTATION_DEGENERATE);
    CHECK_EQ_INT(ph_polygon_orientation(NULL, 4, V(0, 0, -1)), PH_ORIENTATION_DEGENERATE);
}

/* Areas of known polygons; clockwise order gives the same (unsigned) area;
 * no vertices gives 0 and a NaN gives NaN. */
static void test_area(void)
{
    const ph_vec3 tri[3] = { V(0, 0, 0), V(4, 0, 0), V(0, 3, 0) };
    const ph_vec3 cw[4] = { V(0, 0, 0), V(0, 2, 0), V(3, 2, 0), V(3, 0, 0) };
    const ph_vec3 far[4] = { V(1000, 1000, 7), V(1001, 1000, 7), V(1001, 1001, 7), V(1000, 1001, 7) };
    const ph_vec3 bad[3] = { V(0, 0, 0), V(1, 0, 0), V(0, INFINITY, 0) };
    ph_vec3 hex[6];
    tilted_hexagon(hex);
    CHECK_NEAR(ph_polygon_area(tri, 3), 6.0, 1e-6);
    CHECK_NEAR(ph_polygon_area(cw, 4), 6.0, 1e-6);
    CHECK_NEAR(ph_polygon_area(far, 4), 1.0, 1e-9);
    CHECK_NEAR(ph_polygon_area(hex, 6), 6 * sqrt(3.0), 1e-5);
    CHECK(ph_polygon_area(tri, 2) == 0.0f);
    CHECK(ph_polygon_area(NULL, 3) == 0.0f);
    CHECK(isnan(ph_polygon_area(bad, 3)));
}

/* Every defect bit has its own name; anything else is unknown. */
static void test_defect_names(void)
{
    const uint32_t bits[7] = { PH_DEFECT_TOO_FEW_VERTICES, PH_DEFECT_NONFINITE,
                               PH_DEFECT_ZERO_AREA, PH_DEFECT_REPEATED_VERTEX,
                               PH_DEFECT_COLLINEAR, PH_DEFECT_NONPLANAR,
                               PH_DEFECT_SELF_INTERSECTING };
    for (int i = 0; i < 7; i++) {
        CHECK(strcmp(ph_defect_name(bits[i]), "unknown defect") != 0);
        for (int j = 0; j < i; j++)
            CHECK(strcmp(ph_defect_name(bits[i]), ph_defect_name(bits[j])) != 0);
    }
    CHECK_STR_CONTAINS(ph_defect_name(PH_DEFECT_ZERO_AREA), "zero area");
    CHECK_STR_CONTAINS(ph_defect_name(0), "unknown");
    CHECK_STR_CONTAINS(ph_defect_name(PH_DEFECT_ZERO_AREA | PH_DEFECT_NONFINITE), "unknown");
    CHECK_STR_CONTAINS(ph_defect_name(1u << 7), "unknown");
}

int main(void)
{
    RUN(test_clean_polygons);
    RUN(test_too_few_vertices);
    RUN(test_nonfinite);
    RUN(test_zero_area);
    RUN(test_repeated_vertex);
    RUN(test_collinear);
    RUN(test_nonplanar);
    RUN(test_plane);
    RUN(test_self_intersecting);
    RUN(test_self_intersection_limit);
    RUN(test_orientation);
    RUN(test_area);
    RUN(test_defect_names);
    return test_report();
}
