/*
 * test_hostile.c - hostile numbers in meshes and rays, each with its
 * documented outcome (docs/reliability.md, "Hostile numbers"):
 *   NaN / Inf vertex coordinates   the face is skipped at commit and counted
 *                                  (degenerate_count, first_degenerate_*); the
 *                                  other faces still answer
 *   denormal vertex coordinates    used as they are (a face of ordinary size
 *                                  with denormal coordinates is hit)
 *   NaN / Inf ray origin, zero / NaN / Inf direction, NaN bounds, tmin > tmax
 *                                  miss, in every query kind
 *   coordinates near 1e30          no crash, and an answer that is a miss or
 *                                  a hit inside [tmin, tmax] (exact answers
 *                                  are not promised beyond the range in
 *                                  docs/reliability.md)
 *   a scene offset by 1e8          rays from inside a closed mesh still cross
 *                                  it exactly once per crossing
 */
#include "scene_meshes.h"

#include <float.h>

static ph_scene *scene_of(const tm_mesh *m, ph_scene_stats *st)
{
    ph_scene *s = NULL;
    const ph_mesh pm = tm_view(m);
    CHECK(ph_scene_create(NULL, &s, NULL) == PH_OK);
    CHECK(ph_scene_add_mesh(s, &pm, NULL, NULL) == PH_OK);
    CHECK(ph_scene_commit(s, NULL) == PH_OK);
    if (st)
        CHECK(ph_scene_get_stats(s, st, NULL) == PH_OK);
    return s;
}

/* Every query kind agrees that the ray misses. */
static bool misses_everywhere(const ph_scene *s, const ph_ray *r)
{
    ph_hit h, all[4];
    const bool hit = ph_scene_intersect(s, r, &h);
    return !hit && h.t == INFINITY && h.face_id == PH_INDEX_NONE && !ph_scene_occluded(s, r) &&
           ph_scene_intersect_all(s, r, all, 4, NULL) == 0;
}

/* A square [0,1]^2 at z = 0 (two triangles) plus a third triangle whose
 * vertex 6 gets the hostile value. */
static void square_and_bad(tm_mesh *m, float bad)
{
    tm_init(m);
    tm_vertex(m, 0, 0, 0); tm_vertex(m, 1, 0, 0); tm_vertex(m, 1, 1, 0); tm_vertex(m, 0, 1, 0);
    tm_tri(m, 0, 1, 2);
    tm_tri(m, 0, 2, 3);
    tm_vertex(m, 5, 5, 1); tm_vertex(m, 6, 5, 1); tm_vertex(m, 5, bad, 1);
    tm_tri(m, 4, 5, 6);
}

/* A NaN or infinite coordinate skips exactly its face and names it; the rest answer. */
static void test_nonfinite_vertices(void)
{
    const float bad[3] = { NAN, INFINITY, -INFINITY };
    for (int i = 0; i < 3; i++) {
        tm_mesh m;
        square_and_bad(&m, bad[i]);
        ph_scene_stats st;
        ph_scene *s = scene_of(&m, &st);
        CHECK_EQ_INT(st.face_count, 3);
        CHECK_EQ_INT(st.degenerate_count, 1);
        CHECK_EQ_INT(st.primitive_count, 2);
        CHECK_EQ_INT(st.first_degenerate_face, 2);
        const ph_ray down = { { 0.25f, 0.5f, 1 }, 0, { 0, 0, -1 }, INFINITY };
        ph_hit h;
        CHECK(ph_scene_intersect(s, &down, &h));
        CHECK_NEAR(h.t, 1.0, 1e-6);
        /* Straight at where the skipped face would be: a miss, never a NaN t. */
        const ph_ray at_bad = { { 5.2f, 5.2f, 3 }, 0, { 0, 0, -1 }, INFINITY };
        CHECK(misses_everywhere(s, &at_bad));
        ph_scene_destroy(s);
        tm_free(&m);
    }
}

/* Denormal coordinates in a face of ordinary size are ordinary numbers. */
static void test_denormal_vertices(void)
{
    const float den = 1e-40f;
    CHECK(den > 0.0f && den < FLT_MIN); /* really a denormal */
    tm_mesh m;
    tm_init(&m);
    tm_vertex(&m, den, 0, 0); tm_vertex(&m, 1, den, 0); tm_vertex(&m, 0, 1, -den);
    tm_tri(&m, 0, 1, 2);
    ph_scene_stats st;
    ph_scene *s = scene_of(&m, &st);
    CHECK_EQ_INT(st.degenerate_count, 0);
    const ph_ray r = { { 0.2f, 0.2f, 1 }, 0, { 0, 0, -1 }, INFINITY };
    ph_hit h;
    CHECK(ph_scene_intersect(s, &r, &h));
    CHECK_NEAR(h.t, 1.0, 1e-6);
    ph_scene_destroy(s);
    tm_free(&m);
    /* A face whose whole extent is denormal has an exactly zero Newell normal
     * in float arithmetic or not; either way a query gives a clean answer. */
    tm_init(&m);
    tm_vertex(&m, 0, 0, 0); tm_vertex(&m, den, 0, 0); tm_vertex(&m, 0, den, 0);
    tm_tri(&m, 0, 1, 2);
    s = scene_of(&m, &st);
    CHECK_EQ_INT(st.primitive_count + st.degenerate_count, 1);
    const ph_ray r2 = { { 0, 0, 1 }, 0, { 1e-41f, 1e-41f, -1 }, INFINITY };
    ph_hit h2;
    if (ph_scene_intersect(s, &r2, &h2))
        CHECK(h2.t >= 0 && h2.t <= INFINITY && h2.face_id == 0);
    ph_scene_destroy(s);
    tm_free(&m);
}

/* Rays that can hit nothing miss in every query kind, batches included. */
static void test_hostile_rays(void)
{
    tm_mesh m;
    square_and_bad(&m, 6);
    ph_scene *s = scene_of(&m, NULL);
    const ph_vec3 o = { 0.5f, 0.5f, 1 }, d = { 0, 0, -1 };
    ph_ray rays[12];
    int n = 0;
    rays[n++] = (ph_ray){ { NAN, 0.5f, 1 }, 0, d, INFINITY };
    rays[n++] = (ph_ray){ { 0.5f, INFINITY, 1 }, 0, d, INFINITY };
    rays[n++] = (ph_ray){ { 0.5f, 0.5f, -INFINITY }, 0, d, INFINITY };
    rays[n++] = (ph_ray){ o, 0, { 0, 0, 0 }, INFINITY };            /* zero direction */
    rays[n++] = (ph_ray){ o, 0, { 0, 0, -0.0f }, INFINITY };        /* negative zero */
    rays[n++] = (ph_ray){ o, 0, { NAN, 0, -1 }, INFINITY };
    rays[n++] = (ph_ray){ o, 0, { 0, 0, -INFINITY }, INFINITY };
    rays[n++] = (ph_ray){ o, NAN, d, INFINITY };
    rays[n++] = (ph_ray){ o, 0, d, NAN };
    rays[n++] = (ph_ray){ o, 2, d, 0.5f };                          /* tmin > tmax */
    rays[n++] = (ph_ray){ o, INFINITY, d, INFINITY };               /* empty interval at inf */
    rays[n++] = (ph_ray){ o, -INFINITY, d, -INFINITY };
    for (int i = 0; i < n; i++)
        CHECK(misses_everywhere(s, &rays[i]));
    ph_hit hits[12];
    uint8_t occ[12];
    ph_scene_intersect_batch(s, rays, (size_t)n, hits, 2);
    ph_scene_occluded_batch(s, rays, (size_t)n, occ, 2);
    for (int i = 0; i < n; i++) {
        CHECK(hits[i].face_id == PH_INDEX_NONE);
        CHECK(occ[i] == 0);
    }
    /* The same ray with sane numbers does hit: the misses above are not vacuous. */
    const ph_ray good = { o, 0, d, INFINITY };
    CHECK(ph_scene_intersect(s, &good, NULL));
    /* tmin == tmax at the hit is a hit (the interval is closed). */
    const ph_ray point = { o, 1, d, 1 };
    CHECK(ph_scene_intersect(s, &point, NULL));
    ph_scene_destroy(s);
    tm_free(&m);
}

/* Huge coordinates: no crash, and any hit lies in the ray's interval. */
static void test_huge_coordinates(void)
{
    const float scales[] = { 1e18f, 1e30f, 1e38f };
    for (int k = 0; k < 3; k++) {
        const float b = scales[k];
        tm_mesh m;
        tm_init(&m);
        tm_vertex(&m, 0, 0, 0); tm_vertex(&m, b, 0, 0); tm_vertex(&m, 0, b, 0);
        tm_vertex(&m, -b, -b, b);
        tm_tri(&m, 0, 1, 2);
        tm_tri(&m, 0, 2, 3);
        tm_tri(&m, 0, 3, 1);
        ph_scene_stats st;
        ph_scene *s = scene_of(&m, &st);
        CHECK_EQ_INT(st.primitive_count + st.degenerate_count, 3);
        unsigned long long seed = 5 + (unsigned long long)k;
        for (int i = 0; i < 200; i++) {
            ph_ray r;
            r.org = ph_vec3_make((float)test_rng_uniform(&seed, -1, 1) * b,
                                 (float)test_rng_uniform(&seed, -1, 1) * b,
                                 (float)test_rng_uniform(&seed, -1, 1) * b);
            const float ds = i % 2 ? b : 1.0f;
            r.dir = ph_vec3_make((float)test_rng_uniform(&seed, -1, 1) * ds,
                                 (float)test_rng_uniform(&seed, -1, 1) * ds,
                                 (float)test_rng_uniform(&seed, -1, 1) * ds);
            r.tmin = 0;
            r.tmax = INFINITY;
            ph_hit h, all[8];
            const bool hit = ph_scene_intersect(s, &r, &h);
            CHECK(hit == ph_scene_occluded(s, &r));
            CHECK((ph_scene_intersect_all(s, &r, all, 8, NULL) > 0) == hit);
            if (hit)
                CHECK(h.t >= r.tmin && h.t <= r.tmax && h.face_id < 3);
        }
        ph_scene_destroy(s);
        tm_free(&m);
    }
}

/* The supported range (geom.h, PH_COORD_LIMIT): a face with a coordinate
 * beyond 2^62 is skipped and counted at commit like a non-finite one; rays
 * from beyond it and rays whose direction is too small (a denormal direction)
 * or too large to give a representable t miss in every query; just inside the
 * range everything answers exactly. */
static void test_supported_range(void)
{
    tm_mesh m;
    square_and_bad(&m, 1e30f);
    ph_scene_stats st;
    ph_scene *s = scene_of(&m, &st);
    CHECK_EQ_INT(st.degenerate_count, 1);
    CHECK_EQ_INT(st.first_degenerate_face, 2);
    ph_ray r = { { 0.25f, 0.5f, 1 }, 0, { 0, 0, -1 }, INFINITY };
    CHECK(!misses_everywhere(s, &r));
    r.org.z = 1e30f; /* from far above: would hit at t = 1e30, but starts out of range */
    CHECK(misses_everywhere(s, &r));
    r.org.z = 1e18f; /* in range: hits at t = 1e18 */
    ph_hit h;
    CHECK(ph_scene_intersect(s, &r, &h));
    CHECK_NEAR(h.t / 1e18, 1.0, 1e-6);
    r.org.z = 1;
    r.dir.z = -1e-40f; /* denormal: t would be 1e40, beyond float */
    CHECK(misses_everywhere(s, &r));
    r.dir.z = -1e-18f; /* small but in range: t = 1e18 */
    CHECK(ph_scene_intersect(s, &r, &h));
    CHECK_NEAR(h.t / 1e18, 1.0, 1e-6);
    r.dir.z = -1e30f; /* too large */
    CHECK(misses_everywhere(s, &r));
    ph_scene_destroy(s);
    tm_free(&m);
    /* The mesh report calls such a face rejected, as the scene does. */
    const ph_vec3 tri[3] = { { 0, 0, 0 }, { 1e30f, 0, 0 }, { 0, 1, 0 } };
    ph_polygon_info info;
    CHECK(ph_polygon_analyze(tri, 3, 0.0f, &info) & PH_DEFECT_NONFINITE);
}

/* A closed mesh far from the origin (offset 1e8, sized so that float spacing
 * there, 8, is small against it): rays from its centre cross it exactly once. */
static void test_offset_1e8(void)
{
    tm_mesh m;
    tm_cube(&m, 4, 0);
    const float off = 1e8f, size = 1e5f;
    for (size_t i = 0; i < m.nv; i++) {
        m.pos[3 * i] = m.pos[3 * i] * size + off;
        m.pos[3 * i + 1] = m.pos[3 * i + 1] * size - off;
        m.pos[3 * i + 2] = m.pos[3 * i + 2] * size + off;
    }
    ph_scene_stats st;
    ph_scene *s = scene_of(&m, &st);
    CHECK_EQ_INT(st.degenerate_count, 0);
    unsigned long long seed = 99;
    int bad = 0;
    for (int i = 0; i < 2000; i++) {
        const ph_ray r = { { off, -off, off }, 0,
                           { (float)test_rng_uniform(&seed, -1, 1), (float)test_rng_uniform(&seed, -1, 1),
                             (float)test_rng_uniform(&seed, -1, 1) }, INFINITY };
        ph_hit all[4];
        const size_t c = ph_scene_intersect_all(s, &r, all, 4, NULL);
        if (r.dir.x == 0 && r.dir.y == 0 && r.dir.z == 0)
            continue;
        bad += c != 1 || all[0].winding != -1;
    }
    CHECK_EQ_INT(bad, 0);
    ph_scene_destroy(s);
    tm_free(&m);
}

int main(void)
{
    RUN(test_nonfinite_vertices);
    RUN(test_denormal_vertices);
    RUN(test_hostile_rays);
    RUN(test_huge_coordinates);
    RUN(test_supported_range);
    RUN(test_offset_1e8);
    return test_report();
}
