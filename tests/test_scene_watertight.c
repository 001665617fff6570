/*
 * test_scene_watertight.c - exactly-once through the whole scene: rays from a
 * point inside a closed mesh, aimed exactly at every vertex and every edge
 * midpoint, never escape, and their all-hit lists count each crossing once
 * (signed crossings sum to one exit, and a convex mesh is crossed once). Also:
 * a polygon mesh gives the same hits as its fan triangulation, on the fan
 * diagonals too, because the diagonals are evaluated identically from both
 * sides.
 */
#include "scene_meshes.h"

static ph_scene *scene_of(const tm_mesh *m, ph_fill_rule rule)
{
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.rule = rule;
    ph_scene *s = NULL;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_scene_create(&opt, &s, &err), PH_OK);
    const ph_mesh pm = tm_view(m);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &pm, NULL, &err), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(s, &err), PH_OK);
    return s;
}

typedef struct tight_counts {
    long rays, escapes, bad_count, bad_sign, bad_first;
} tight_counts;

/* One ray from org through target: it must hit, its first hit must be a back
 * face (we are inside), and the signed crossings must add up to one exit. */
static void shoot(const ph_scene *s, ph_vec3 org, ph_vec3 target, int convex, tight_counts *tc)
{
    ph_ray r = { org, 0.0f, ph_vec3_sub(target, org), INFINITY };
    ph_hit first;
    enum { CAP = 64 };
    ph_hit all[CAP];
    tc->rays++;
    if (!ph_scene_intersect(s, &r, &first)) {
        tc->escapes++;
        return;
    }
    const size_t n = ph_scene_intersect_all(s, &r, all, CAP, NULL);
    if (n == 0 || n > CAP || (convex && n != 1) || n % 2 == 0) {
        tc->bad_count++;
        return;
    }
    int sum = 0;
    for (size_t i = 0; i < n; i++)
        sum += all[i].winding > 0 ? 1 : -1;
    if (sum != -1)
        tc->bad_sign++;
    /* From inside a convex mesh the first hit is an exit; elsewhere an exit
     * and an entry may tie at a vertex where the ray grazes the surface. */
    if ((convex && first.winding >= 0) || first.face_id != all[0].face_id || first.t != all[0].t)
        tc->bad_first++;
}

static void check_closed(const char *name, const tm_mesh *m, const ph_vec3 *orgs, int norgs,
                         int convex)
{
    tight_counts tc = { 0, 0, 0, 0, 0 };
    for (int rule = 0; rule < 2; rule++) {
        ph_scene *s = scene_of(m, (ph_fill_rule)rule);
        float *tg;
        const size_t nt = tm_exact_targets(m, &tg);
        for (int o = 0; o < norgs; o++)
            for (size_t i = 0; i < nt; i++)
                shoot(s, orgs[o], ph_vec3_make(tg[3 * i], tg[3 * i + 1], tg[3 * i + 2]), convex, &tc);
        free(tg);
        ph_scene_destroy(s);
    }
    printf("%s: %ld rays through vertices and edge midpoints, %ld escapes, %ld wrong crossing "
           "counts\n", name, tc.rays, tc.escapes, tc.bad_count + tc.bad_sign);
    CHECK(tc.rays > 0);
    CHECK_EQ_INT(tc.escapes, 0);
    CHECK_EQ_INT(tc.bad_count, 0);
    CHECK_EQ_INT(tc.bad_sign, 0);
    CHECK_EQ_INT(tc.bad_first, 0);
}

static const ph_vec3 centre_orgs[4] = {
    { 0.0f, 0.0f, 0.0f }, { 0.1f, -0.05f, 0.07f }, { -0.31f, 0.22f, -0.13f }, { 0.0f, 0.0f, 0.5f }
};

static void test_triangle_spheres(void)
{
    tm_mesh m;
    tm_uv_sphere(&m, 30, 50, 1.0f);
    check_closed("uv sphere", &m, centre_orgs, 4, 1);
    tm_free(&m);
    tm_octa_sphere(&m, 14);
    check_closed("octahedral sphere", &m, centre_orgs, 4, 1);
    tm_free(&m);
}

static void test_quad_cube(void)
{
    tm_mesh m;
    tm_cube(&m, 9, 0);
    check_closed("quad cube", &m, centre_orgs, 4, 1);
    tm_free(&m);
}

static void test_concave_quads(void)
{
    tm_mesh m;
    tm_cube(&m, 7, 1);
    check_closed("concave-quad cube", &m, centre_orgs, 4, 1);
    tm_free(&m);
}

/* Hexagons and six squares, not planar: the surface is only star-shaped, so
 * only the odd count and the signed sum are required. */
static void test_hexagon_sphere(void)
{
    tm_mesh tri, hex;
    tm_octa_sphere(&tri, 10);
    tm_dual(&tri, &hex);
    size_t hexagons = 0;
    for (size_t f = 0; f < hex.nf; f++)
        hexagons += hex.off[f + 1] - hex.off[f] == 6;
    CHECK(hexagons + 6 == hex.nf);
    check_closed("hexagon sphere", &hex, centre_orgs, 4, 0);
    tm_free(&tri);
    tm_free(&hex);
}

static void test_tori(void)
{
    const ph_vec3 orgs[3] = { { 0.8f, 0.0f, 0.0f }, { 0.0f, -0.75f, 0.1f }, { -0.6f, 0.55f, -0.05f } };
    tm_mesh m;
    tm_torus(&m, 48, 24, 0.8f, 0.3f, 0);
    check_closed("quad torus", &m, orgs, 3, 0);
    tm_free(&m);
    tm_torus(&m, 48, 24, 0.8f, 0.3f, 1);
    check_closed("triangle torus", &m, orgs, 3, 0);
    tm_free(&m);
}

/* The polygon scene and its fan triangulation agree on every ray: the same
 * faces are hit with the same windings (a face's fan triangles as one), the
 * fan triangle and its weights exactly, and t up to rounding. All-hit lists
 * are compared, since at a silhouette an entry and an exit tie in t and the
 * closest of the two may differ by an ulp between the two forms. */
static int hit_face_cmp(const void *pa, const void *pb)
{
    const ph_hit *a = pa, *b = pb;
    return a->face_id < b->face_id ? -1 : a->face_id > b->face_id;
}

static void check_fan(const char *name, const tm_mesh *poly, double t_tol, unsigned long long seed)
{
    tm_mesh fan;
    size_t ntri = 0;
    for (size_t f = 0; f < poly->nf; f++)
        ntri += poly->off[f + 1] - poly->off[f] - 2;
    uint32_t *fan_face = malloc(ntri * sizeof(uint32_t));
    uint32_t *fan_index = malloc(ntri * sizeof(uint32_t));
    tm_fan(poly, &fan, fan_face, fan_index);
    ph_scene *sp = scene_of(poly, PH_RULE_NONZERO);
    ph_scene *st = scene_of(&fan, PH_RULE_NONZERO);
    long rays = 0, differ = 0, hits = 0;
    enum { CAP = 64 };
    ph_hit ha[CAP], ht[CAP];
    /* Targets: random points, vertices, and every edge and diagonal midpoint. */
    const ph_vec3 orgs[3] = { { 0.05f, 0.02f, -0.03f }, { 3.0f, 2.0f, 1.5f }, { -0.4f, -1.1f, 2.5f } };
    for (int o = 0; o < 3; o++)
        for (size_t f = 0; f < poly->nf; f++) {
            const size_t b = poly->off[f], n = poly->off[f + 1] - b;
            for (size_t i = 0; i < n; i++)
                for (size_t j = i; j < n; j++) {
                    const float *p = poly->pos + 3 * poly->idx[b + i];
                    const float *q = poly->pos + 3 * poly->idx[b + j];
                    float w = 0.5f;
                    if ((i + j + f) % 3 == 0)
                        w = (float)test_rng_uniform(&seed, 0.0, 1.0);
                    const ph_vec3 target = ph_vec3_make(p[0] + w * (q[0] - p[0]), p[1] + w * (q[1] - p[1]),
                                                        p[2] + w * (q[2] - p[2]));
                    ph_ray r = { orgs[o], 0.0f, ph_vec3_sub(target, orgs[o]), INFINITY };
                    const size_t na = ph_scene_intersect_all(sp, &r, ha, CAP, NULL);
                    const size_t nt = ph_scene_intersect_all(st, &r, ht, CAP, NULL);
                    rays++;
                    hits += na > 0;
                    if (na != nt || na > CAP) {
                        differ++;
                        continue;
                    }
                    for (size_t k = 0; k < nt; k++) {
                        ht[k].fan = (uint16_t)fan_index[ht[k].face_id];
                        ht[k].face_id = fan_face[ht[k].face_id];
                    }
                    qsort(ha, na, sizeof *ha, hit_face_cmp);
                    qsort(ht, nt, sizeof *ht, hit_face_cmp);
                    for (size_t k = 0; k < na; k++) {
                        const ph_hit *x = &ha[k], *y = &ht[k];
                        if (x->face_id != y->face_id || x->winding != y->winding ||
                            fabs((double)x->t - y->t) > t_tol * y->t || x->fan != y->fan ||
                            x->u != y->u || x->v != y->v) {
                            differ++;
                            break;
                        }
                    }
                }
        }
    printf("%s vs fan: %ld rays, %ld hit, %ld differ\n", name, rays, hits, differ);
    CHECK(hits > rays / 4);
    CHECK_EQ_INT(differ, 0);
    ph_scene_destroy(sp);
    ph_scene_destroy(st);
    tm_free(&fan);
    free(fan_face);
    free(fan_index);
}

static void test_fan_equivalence(void)
{
    tm_mesh m;
    tm_cube(&m, 5, 0);
    check_fan("quad cube", &m, 1e-6, 1);
    tm_free(&m);
    tm_cube(&m, 4, 1);
    check_fan("concave quads", &m, 1e-6, 2);
    tm_free(&m);
    tm_hexgrid(&m, 8);
    check_fan("planar hexagons", &m, 1e-5, 3);
    tm_free(&m);
}

int main(void)
{
    RUN(test_triangle_spheres);
    RUN(test_quad_cube);
    RUN(test_concave_quads);
    RUN(test_hexagon_sphere);
    RUN(test_tori);
    RUN(test_fan_equivalence);
    return test_report();
}
