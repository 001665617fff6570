/*
 * test_scene_crossings.c - crossing counts and point containment
 * (ph_scene_count_crossings, ph_scene_winding_number, ph_scene_contains and
 * their batches).
 *
 * The reference for containment is independent of the ray-space kernel: the
 * meshes are snapped to a lattice, every face is split into triangles, and the
 * winding number of a lattice point is the signed count of crossings of the
 * ray along +x, decided in exact 64-bit integer arithmetic (half-open rule on
 * z, exact sign of the 2D edge function, exact side of the plane). A different
 * direction, different arithmetic and a different kernel: agreement means both
 * compute the topological winding number.
 */
#include "scene_meshes.h"

#include <polyhit/scene.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>

#define LATTICE 64      /* reference units per unit length: coordinates k / 64 are exact floats */
#define SNAP 2          /* mesh vertices on every SNAP-th lattice point (1/32) */

static ph_scene *make_scene(const tm_mesh *m, ph_fill_rule rule, int threads)
{
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.rule = rule;
    opt.thread_count = threads;
    ph_scene *s = NULL;
    const ph_mesh pm = tm_view(m);
    CHECK_EQ_INT(ph_scene_create(&opt, &s, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh(s, &pm, NULL, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(s, NULL), PH_OK);
    return s;
}

/* Appends src to dst, scaled by `scale` and moved by (ox, oy, oz); with
 * `snap`, coordinates are rounded to multiples of SNAP / LATTICE. `flip`
 * reverses every face (inward orientation). */
static void append(tm_mesh *dst, const tm_mesh *src, float scale, float ox, float oy, float oz,
                   int snap, int flip)
{
    const uint32_t base = (uint32_t)dst->nv;
    for (size_t i = 0; i < src->nv; i++) {
        float p[3] = { src->pos[3 * i] * scale + ox, src->pos[3 * i + 1] * scale + oy,
                       src->pos[3 * i + 2] * scale + oz };
        if (snap)
            for (int k = 0; k < 3; k++)
                p[k] = (float)(SNAP * nearbyint((double)p[k] * LATTICE / SNAP)) / LATTICE;
        tm_vertex(dst, p[0], p[1], p[2]);
    }
    for (size_t f = 0; f < src->nf; f++) {
        uint32_t v[64];
        const uint32_t b = src->off[f], n = src->off[f + 1] - b;
        for (uint32_t c = 0; c < n; c++)
            v[c] = base + src->idx[b + (flip ? n - 1 - c : c)];
        tm_face(dst, v, n);
    }
}

/* The test meshes: closed, consistently outward-oriented (nested and
 * overlapping ones are several closed shells). */
enum { M_SPHERE, M_TORUS_QUADS, M_TORUS_TRIS, M_CUBE, M_NESTED, M_OVERLAP, M_COUNT };
static const char *const mesh_names[M_COUNT] = { "sphere", "torus-quads", "torus-tris", "cube",
                                                 "nested", "overlap" };

/* Builds mesh `which`; with snap, every vertex sits on the reference lattice
 * (then curved surfaces are triangles, so that snapping keeps faces planar). */
static size_t shell1_first_face; /* set by build: faces before it belong to shell 0 */

static void build(int which, int snap, tm_mesh *m)
{
    tm_mesh a, b;
    tm_init(m);
    shell1_first_face = SIZE_MAX;
    switch (which) {
    case M_SPHERE:
        tm_uv_sphere(&a, 8, 12, 1.0f);
        append(m, &a, 1.0f, 0.1f, -0.05f, 0.0f, snap, 0);
        tm_free(&a);
        break;
    case M_TORUS_QUADS:
    case M_TORUS_TRIS:
        tm_torus(&a, 16, 8, 1.0f, 0.4f, snap || which == M_TORUS_TRIS);
        append(m, &a, 1.0f, 0, 0, 0, snap, 0);
        tm_free(&a);
        break;
    case M_CUBE:
        tm_cube(&a, 4, 0);
        append(m, &a, 1.0f, 0, 0, 0, snap, 0);
        tm_free(&a);
        break;
    case M_NESTED:
        tm_uv_sphere(&a, 8, 12, 1.0f);
        append(m, &a, 1.0f, 0, 0, 0, snap, 0);
        shell1_first_face = m->nf;
        append(m, &a, 0.5f, 0, 0, 0, snap, 0);
        tm_free(&a);
        break;
    default:
        tm_uv_sphere(&a, 8, 12, 1.0f);
        tm_uv_sphere(&b, 10, 10, 0.8f);
        append(m, &a, 1.0f, -0.3f, 0, 0, snap, 0);
        shell1_first_face = m->nf;
        append(m, &b, 1.0f, 0.45f, 0.1f, 0.05f, snap, 0);
        tm_free(&a);
        tm_free(&b);
        break;
    }
}

/* Whether shell `shell` (0, or 1 for the nested and overlapping meshes) of
 * mesh `which`, unsnapped, contains p, from its analytic shape; only used
 * where p is far from that surface compared with the faceting error. */
static bool shell_contains(int which, int shell, const float p[3])
{
    const double x = p[0], y = p[1], z = p[2];
    switch (which) {
    case M_SPHERE: return shell == 0 && (x - 0.1) * (x - 0.1) + (y + 0.05) * (y + 0.05) + z * z < 1.0;
    case M_TORUS_QUADS:
    case M_TORUS_TRIS: {
        const double q = sqrt(x * x + y * y) - 1.0;
        return shell == 0 && q * q + z * z < 0.16;
    }
    case M_CUBE: return shell == 0 && fabs(x) < 1 && fabs(y) < 1 && fabs(z) < 1;
    case M_NESTED: return x * x + y * y + z * z < (shell == 0 ? 1.0 : 0.25);
    default:
        if (shell == 0)
            return (x + 0.3) * (x + 0.3) + y * y + z * z < 1.0;
        return (x - 0.45) * (x - 0.45) + (y - 0.1) * (y - 0.1) + (z - 0.05) * (z - 0.05) < 0.64;
    }
}

/* How many shells contain p. */
static int shells_containing(int which, const float p[3])
{
    return shell_contains(which, 0, p) + shell_contains(which, 1, p);
}

/* Whether the analytic answer for shell `shell` is the same at p and at the
 * 26 corners, edge and face centres of the cube of half-size `margin` around
 * it: then p is far from that surface. */
static bool shell_far(int which, int shell, const float p[3], float margin)
{
    const bool c = shell_contains(which, shell, p);
    for (int dx = -1; dx <= 1; dx++)
        for (int dy = -1; dy <= 1; dy++)
            for (int dz = -1; dz <= 1; dz++) {
                const float q[3] = { p[0] + margin * (float)dx, p[1] + margin * (float)dy,
                                     p[2] + margin * (float)dz };
                if (shell_contains(which, shell, q) != c)
                    return false;
            }
    return true;
}

/* ------------------------------------------------ rays through every vertex */

/* From an interior point, rays aimed exactly at every vertex and every edge
 * midpoint (the hardest directions: through shared edges and vertices) cross
 * the surface an odd number of times when the point is inside an odd number
 * of shells, and the winding sum is minus the number of shells containing it. */
static void test_rays_through_vertices_and_edges(void)
{
    static const float origins[M_COUNT][3] = {
        { 0.1f, -0.05f, 0.0f }, { 1.0f, 0.0f, 0.1f }, { -0.1f, 1.05f, 0.0f },
        { 0.1f, 0.2f, -0.3f },  { 0.7f, 0.1f, 0.1f }, { 0.0f, 0.05f, 0.0f } };
    for (int which = 0; which < M_COUNT; which++) {
        tm_mesh m;
        build(which, 0, &m);
        ph_scene *s = make_scene(&m, PH_RULE_EVEN_ODD, 0);
        const float *o = origins[which];
        const int shells = shells_containing(which, o);
        CHECK(shells >= 1);
        size_t rays = 0, bad_parity = 0, bad_winding = 0;
        for (size_t f = 0; f < m.nf; f++) {
            const uint32_t b = m.off[f], n = m.off[f + 1] - b;
            for (uint32_t c = 0; c < n; c++) {
                const float *p = m.pos + 3 * (size_t)m.idx[b + c];
                const float *q = m.pos + 3 * (size_t)m.idx[b + (c + 1) % n];
                for (int kind = 0; kind < 2; kind++) {
                    float t[3];
                    for (int k = 0; k < 3; k++)
                        t[k] = kind ? 0.5f * (p[k] + q[k]) : p[k];
                    const ph_ray r = { { o[0], o[1], o[2] }, 0.0f,
                                       { t[0] - o[0], t[1] - o[1], t[2] - o[2] }, INFINITY };
                    int64_t w = 99;
                    const size_t cnt = ph_scene_count_crossings(s, &r, &w);
                    rays++;
                    bad_parity += (cnt & 1u) != (size_t)(shells & 1);
                    bad_winding += w != -(int64_t)shells;
                }
            }
        }
        if (bad_parity || bad_winding)
            fprintf(stderr, "%s: %zu of %zu rays with the wrong parity, %zu wrong winding sums\n",
                    mesh_names[which], bad_parity, rays, bad_winding);
        CHECK(rays > 100);
        CHECK_EQ_INT(bad_parity, 0);
        CHECK_EQ_INT(bad_winding, 0);
        ph_scene_destroy(s);
        tm_free(&m);
    }
}

/* ------------------------------------------- exact integer reference */

typedef struct ref_tri {
    int64_t a[3], b[3], c[3];
} ref_tri;

static int64_t to_lattice(float v)
{
    return (int64_t)nearbyint((double)v * LATTICE);
}

/* Fan triangles of every face, in lattice units. */
static ref_tri *ref_triangles(const tm_mesh *m, size_t *count)
{
    size_t n = 0;
    for (size_t f = 0; f < m->nf; f++)
        n += m->off[f + 1] - m->off[f] - 2;
    ref_tri *t = malloc(n * sizeof *t);
    size_t k = 0;
    for (size_t f = 0; f < m->nf; f++) {
        const uint32_t b = m->off[f], deg = m->off[f + 1] - b;
        for (uint32_t i = 1; i + 1 < deg; i++) {
            const uint32_t v[3] = { m->idx[b], m->idx[b + i], m->idx[b + i + 1] };
            for (int a = 0; a < 3; a++) {
                t[k].a[a] = to_lattice(m->pos[3 * (size_t)v[0] + a]);
                t[k].b[a] = to_lattice(m->pos[3 * (size_t)v[1] + a]);
                t[k].c[a] = to_lattice(m->pos[3 * (size_t)v[2] + a]);
            }
            k++;
        }
    }
    *count = n;
    return t;
}

static int sgn64(int64_t v)
{
    return (v > 0) - (v < 0);
}

/* Winding of the origin of the (y, z) plane by the edge a -> b (relative
 * coordinates), for a ray along +y: half-open in z, exact edge-function sign. */
static int edge_crossing(int64_t ay, int64_t az, int64_t by, int64_t bz)
{
    const int64_t e = ay * bz - az * by;
    if (az <= 0 && bz > 0)
        return e > 0 ? 1 : 0;
    if (bz <= 0 && az > 0)
        return e < 0 ? -1 : 0;
    return 0;
}

/* True when q lies on the closed triangle (exact). */
static bool on_triangle(const ref_tri *t, const int64_t q[3])
{
    int64_t u[3], v[3], w[3], n[3];
    for (int k = 0; k < 3; k++) {
        u[k] = t->b[k] - t->a[k];
        v[k] = t->c[k] - t->a[k];
        w[k] = q[k] - t->a[k];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    if (n[0] == 0 && n[1] == 0 && n[2] == 0)
        return false;
    if (n[0] * w[0] + n[1] * w[1] + n[2] * w[2] != 0)
        return false;
    /* Inside the closed triangle: q on the inner side of (or on) each edge,
     * measured against the normal. */
    const int64_t *p[3] = { t->a, t->b, t->c };
    for (int e = 0; e < 3; e++) {
        const int64_t *s = p[e], *d = p[(e + 1) % 3];
        int64_t ed[3], eq[3], x[3];
        for (int k = 0; k < 3; k++) {
            ed[k] = d[k] - s[k];
            eq[k] = q[k] - s[k];
        }
        x[0] = ed[1] * eq[2] - ed[2] * eq[1];
        x[1] = ed[2] * eq[0] - ed[0] * eq[2];
        x[2] = ed[0] * eq[1] - ed[1] * eq[0];
        if (x[0] * n[0] + x[1] * n[1] + x[2] * n[2] < 0)
            return false;
    }
    return true;
}

/* The exact winding number of the triangles around q (lattice units) from the
 * signed crossings of the ray q + s (1, 0, 0), s > 0; *on_surface is set (and
 * 0 returned) when q lies on a triangle. */
static int ref_winding(const ref_tri *t, size_t n, const int64_t q[3], bool *on_surface)
{
    int w = 0;
    *on_surface = false;
    for (size_t i = 0; i < n; i++) {
        if (on_triangle(&t[i], q)) {
            *on_surface = true;
            return 0;
        }
        const int64_t *p[3] = { t[i].a, t[i].b, t[i].c };
        int tw = 0;
        for (int e = 0; e < 3; e++) {
            const int64_t *s = p[e], *d = p[(e + 1) % 3];
            tw += edge_crossing(s[1] - q[1], s[2] - q[2], d[1] - q[1], d[2] - q[2]);
        }
        if (tw == 0)
            continue;
        /* Side of the plane: nx (x - qx) = nx (ax - qx) - ny (qy - ay) - nz (qz - az). */
        int64_t u[3], v[3];
        for (int k = 0; k < 3; k++) {
            u[k] = t[i].b[k] - t[i].a[k];
            v[k] = t[i].c[k] - t[i].a[k];
        }
        const int64_t nx = u[1] * v[2] - u[2] * v[1];
        const int64_t ny = u[2] * v[0] - u[0] * v[2];
        const int64_t nz = u[0] * v[1] - u[1] * v[0];
        const int64_t kk = nx * (t[i].a[0] - q[0]) - ny * (q[1] - t[i].a[1]) - nz * (q[2] - t[i].a[2]);
        if (sgn64(kk) * sgn64(nx) > 0)
            w += tw;
    }
    return w;
}

/* Points on a lattice grid (steps of 3/64, offset so that many coincide with
 * mesh planes and vertices) agree with the exact reference, by parity and by
 * winding number; points exactly on the surface are counted and left to the
 * surface tests. Also checks the analytic shapes where the point is far from
 * every surface, which validates the reference itself. */
static void test_grid_against_exact_reference(void)
{
    for (int which = 0; which < M_COUNT; which++) {
        tm_mesh m;
        build(which, 1, &m);
        size_t nt;
        ref_tri *tri = ref_triangles(&m, &nt);
        ph_scene *s = make_scene(&m, PH_RULE_EVEN_ODD, 0);
        size_t tested = 0, surface = 0, bad_w = 0, bad_p = 0, bad_wr = 0, inside = 0;
        const int lo = -96, hi = 96, step = 5;
        for (int i = lo; i <= hi; i += step)
            for (int j = lo; j <= hi; j += step)
                for (int k = lo; k <= hi; k += step) {
                    const int64_t q[3] = { i, j, k };
                    bool on;
                    const int ref = ref_winding(tri, nt, q, &on);
                    if (on) {
                        surface++;
                        continue;
                    }
                    const ph_vec3 p = { (float)i / LATTICE, (float)j / LATTICE, (float)k / LATTICE };
                    const int64_t w = ph_scene_winding_number(s, p);
                    tested++;
                    inside += ref != 0;
                    bad_w += w != ref;
                    bad_p += ph_scene_contains(s, p, PH_INSIDE_PARITY) != ((ref & 1) != 0);
                    bad_wr += ph_scene_contains(s, p, PH_INSIDE_WINDING) != (ref != 0);
                }
        if (bad_w || bad_p || bad_wr)
            fprintf(stderr, "%s: %zu points (%zu on the surface): %zu winding, %zu parity, %zu "
                    "winding-rule disagreements\n", mesh_names[which], tested, surface, bad_w,
                    bad_p, bad_wr);
        CHECK(tested > 50000);
        CHECK(inside > 1000);
        CHECK_EQ_INT(bad_w, 0);
        CHECK_EQ_INT(bad_p, 0);
        CHECK_EQ_INT(bad_wr, 0);
        if (which == M_CUBE)
            CHECK(surface > 100);
        ph_scene_destroy(s);
        free(tri);
        tm_free(&m);
    }
}

/* The reference agrees with the analytic shapes far from the surface, so it
 * is not merely agreeing with the library by accident (a reference that always
 * answered 0 would fail here). */
static void test_reference_matches_shapes(void)
{
    for (int which = 0; which < M_COUNT; which++) {
        tm_mesh m;
        build(which, 1, &m);
        size_t nt;
        ref_tri *tri = ref_triangles(&m, &nt);
        unsigned long long rng = 7u + (unsigned)which;
        size_t checked = 0, bad = 0;
        for (int it = 0; it < 3000; it++) {
            const int64_t q[3] = { (int64_t)test_rng_uniform(&rng, -100, 100),
                                   (int64_t)test_rng_uniform(&rng, -100, 100),
                                   (int64_t)test_rng_uniform(&rng, -100, 100) };
            const float p[3] = { (float)q[0] / LATTICE, (float)q[1] / LATTICE, (float)q[2] / LATTICE };
            /* Far from the analytic surfaces: shifting by 0.15 (more than the
             * snapping and faceting error) in any axis keeps the answer. */
            const int sc = shells_containing(which, p);
            if (!shell_far(which, 0, p, 0.15f) || !shell_far(which, 1, p, 0.15f))
                continue;
            bool on;
            const int ref = ref_winding(tri, nt, q, &on);
            checked++;
            if (on || ref != sc)
                fprintf(stderr, "%s: reference %d%s, shapes %d at (%g %g %g)\n", mesh_names[which], ref,
                        on ? " (on the surface)" : "", sc, (double)p[0], (double)p[1], (double)p[2]);
            bad += on || ref != sc;
        }
        CHECK(checked > 1000);
        CHECK_EQ_INT(bad, 0);
        free(tri);
        tm_free(&m);
    }
}

/* ------------------------------------------------------- near the surface */

/* Points just inside and just outside every face, along its normal, are
 * classified so, under both rules; for the nested spheres the winding number
 * counts the shells. */
static void test_near_surface(void)
{
    const float eps = 1e-4f;
    for (int which = 0; which < M_COUNT; which++) {
        tm_mesh m;
        build(which, 0, &m);
        ph_scene *s = make_scene(&m, PH_RULE_EVEN_ODD, 0);
        size_t bad = 0, tested = 0;
        for (size_t f = 0; f < m.nf; f++) {
            const uint32_t b = m.off[f], n = m.off[f + 1] - b;
            double c[3] = { 0, 0, 0 }, nn[3] = { 0, 0, 0 };
            for (uint32_t k = 0; k < n; k++) {
                const float *p = m.pos + 3 * (size_t)m.idx[b + k];
                const float *q = m.pos + 3 * (size_t)m.idx[b + (k + 1) % n];
                for (int a = 0; a < 3; a++)
                    c[a] += p[a] / n;
                nn[0] += ((double)p[1] - q[1]) * ((double)p[2] + q[2]);
                nn[1] += ((double)p[2] - q[2]) * ((double)p[0] + q[0]);
                nn[2] += ((double)p[0] - q[0]) * ((double)p[1] + q[1]);
            }
            const double len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
            if (!(len > 0))
                continue;
            /* Just inside (side -1) this face's shell counts 1; the other
             * shell, if any, from its analytic shape where that is clear. */
            const int own = f >= shell1_first_face ? 1 : 0;
            const float cf[3] = { (float)c[0], (float)c[1], (float)c[2] };
            if (!shell_far(which, 1 - own, cf, 0.15f))
                continue;
            const int other = shell_contains(which, 1 - own, cf);
            for (int side = -1; side <= 1; side += 2) {
                const ph_vec3 p = { (float)(c[0] + side * eps * nn[0] / len),
                                    (float)(c[1] + side * eps * nn[1] / len),
                                    (float)(c[2] + side * eps * nn[2] / len) };
                const int expect = other + (side < 0 ? 1 : 0);
                tested++;
                bad += ph_scene_winding_number(s, p) != expect;
                bad += ph_scene_contains(s, p, PH_INSIDE_PARITY) != ((expect & 1) != 0);
                bad += ph_scene_contains(s, p, PH_INSIDE_WINDING) != (expect != 0);
            }
        }
        if (bad)
            fprintf(stderr, "%s: %zu wrong answers near the surface\n", mesh_names[which], bad);
        CHECK(tested > 100);
        CHECK_EQ_INT(bad, 0);
        ph_scene_destroy(s);
        tm_free(&m);
    }
}

/* Points exactly on the cube's surface (faces, edges, vertices, on and off
 * the lattice) follow the documented rule: the answer of p - e*dir for small
 * e > 0. The fixed direction has three positive components, so that is
 * "inside iff every coordinate is in (-1, 1]". */
static void test_on_surface_cube(void)
{
    CHECK(PH_INSIDE_DIR_X > 0 && PH_INSIDE_DIR_Y > 0 && PH_INSIDE_DIR_Z > 0);
    tm_mesh m;
    build(M_CUBE, 0, &m);
    ph_scene *s = make_scene(&m, PH_RULE_EVEN_ODD, 0);
    const float vals[] = { -1.0f, -0.5f, -0.3f, 0.0f, 0.25f, 0.7f, 1.0f };
    const int nvals = (int)(sizeof vals / sizeof vals[0]);
    size_t tested = 0, bad = 0, inside = 0;
    for (int a = 0; a < 3; a++)
        for (int side = -1; side <= 1; side += 2)
            for (int i = 0; i < nvals; i++)
                for (int j = 0; j < nvals; j++) {
                    float p[3];
                    p[a] = (float)side;
                    p[(a + 1) % 3] = vals[i];
                    p[(a + 2) % 3] = vals[j];
                    const bool expect = p[0] > -1 && p[1] > -1 && p[2] > -1;
                    const ph_vec3 v = { p[0], p[1], p[2] };
                    tested++;
                    inside += expect;
                    bad += ph_scene_contains(s, v, PH_INSIDE_PARITY) != expect;
                    bad += ph_scene_contains(s, v, PH_INSIDE_WINDING) != expect;
                    bad += ph_scene_winding_number(s, v) != (expect ? 1 : 0);
                }
    CHECK(tested == 6 * 49);
    CHECK(inside > 50 && inside < tested - 50);
    CHECK_EQ_INT(bad, 0);
    ph_scene_destroy(s);
    tm_free(&m);
}

/* Vertices of a convex mesh (exactly on the surface) follow the same rule:
 * p - e*dir is inside iff every face at p has dot(dir, normal) > 0. Vertices
 * where some face is nearly parallel to dir are left out as ambiguous. */
static void test_on_surface_sphere_vertices(void)
{
    tm_mesh m;
    tm_uv_sphere(&m, 16, 24, 1.0f);
    ph_scene *s = make_scene(&m, PH_RULE_EVEN_ODD, 0);
    const double d[3] = { PH_INSIDE_DIR_X, PH_INSIDE_DIR_Y, PH_INSIDE_DIR_Z };
    double *mind = malloc(m.nv * sizeof *mind);
    int *allpos = malloc(m.nv * sizeof *allpos);
    for (size_t v = 0; v < m.nv; v++) {
        mind[v] = INFINITY;
        allpos[v] = 1;
    }
    for (size_t f = 0; f < m.nf; f++) {
        const uint32_t b = m.off[f];
        const float *p0 = m.pos + 3 * (size_t)m.idx[b], *p1 = m.pos + 3 * (size_t)m.idx[b + 1],
                    *p2 = m.pos + 3 * (size_t)m.idx[b + 2];
        double u[3], w[3];
        for (int k = 0; k < 3; k++) {
            u[k] = (double)p1[k] - p0[k];
            w[k] = (double)p2[k] - p0[k];
        }
        const double n[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                              u[0] * w[1] - u[1] * w[0] };
        const double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        const double nd = (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / len;
        for (int c = 0; c < 3; c++) {
            const uint32_t v = m.idx[b + c];
            if (fabs(nd) < mind[v])
                mind[v] = fabs(nd);
            if (!(nd > 0))
                allpos[v] = 0;
        }
    }
    size_t tested = 0, bad = 0, inside = 0;
    for (size_t v = 0; v < m.nv; v++) {
        if (mind[v] < 1e-3)
            continue;
        const ph_vec3 p = { m.pos[3 * v], m.pos[3 * v + 1], m.pos[3 * v + 2] };
        tested++;
        inside += allpos[v];
        bad += ph_scene_contains(s, p, PH_INSIDE_PARITY) != (allpos[v] != 0);
    }
    CHECK(tested > 200);
    CHECK(inside > 20 && inside + 20 < tested);
    CHECK_EQ_INT(bad, 0);
    free(mind);
    free(allpos);
    ph_scene_destroy(s);
    tm_free(&m);
}

/* ------------------------------------------------------- counts and signs */

/* Counts along chosen rays through the unit sphere: 2 from outside (winding
 * sum 0: one front, one back), 1 from inside (-1: a back face), 0 for an
 * interval that ends before the surface; the count equals the total of
 * ph_scene_intersect_all; the winding number is +1 inside an outward mesh and
 * -1 inside the same mesh turned inside out. */
static void test_counts_and_signs(void)
{
    tm_mesh a, m, inv;
    tm_uv_sphere(&a, 12, 16, 1.0f);
    tm_init(&m);
    tm_init(&inv);
    append(&m, &a, 1.0f, 0, 0, 0, 0, 0);
    append(&inv, &a, 1.0f, 0, 0, 0, 0, 1);
    ph_scene *s = make_scene(&m, PH_RULE_EVEN_ODD, 0);
    ph_scene *si = make_scene(&inv, PH_RULE_EVEN_ODD, 0);
    int64_t w = 7;
    const ph_ray through = { { -3.0f, 0.1f, 0.05f }, 0.0f, { 1.0f, 0.0f, 0.0f }, INFINITY };
    CHECK_EQ_INT(ph_scene_count_crossings(s, &through, &w), 2);
    CHECK_EQ_INT(w, 0);
    CHECK_EQ_INT(ph_scene_intersect_all(s, &through, NULL, 0, NULL), 2);
    const ph_ray from_in = { { 0.1f, 0.1f, 0.05f }, 0.0f, { 0.3f, 1.0f, 0.2f }, INFINITY };
    CHECK_EQ_INT(ph_scene_count_crossings(s, &from_in, &w), 1);
    CHECK_EQ_INT(w, -1);
    CHECK_EQ_INT(ph_scene_count_crossings(si, &from_in, &w), 1);
    CHECK_EQ_INT(w, 1);
    const ph_ray short_ray = { { -3.0f, 0.1f, 0.05f }, 0.0f, { 1.0f, 0.0f, 0.0f }, 1.5f };
    CHECK_EQ_INT(ph_scene_count_crossings(s, &short_ray, &w), 0);
    CHECK_EQ_INT(w, 0);
    const ph_ray back_half = { { -3.0f, 0.1f, 0.05f }, 3.0f, { 1.0f, 0.0f, 0.0f }, 10.0f };
    CHECK_EQ_INT(ph_scene_count_crossings(s, &back_half, &w), 1);
    CHECK_EQ_INT(w, -1);
    const ph_vec3 centre = { 0.01f, 0.02f, 0.03f }, away = { 2.0f, 0.0f, 0.0f };
    CHECK_EQ_INT(ph_scene_winding_number(s, centre), 1);
    CHECK_EQ_INT(ph_scene_winding_number(s, away), 0);
    CHECK_EQ_INT(ph_scene_winding_number(si, centre), -1);
    CHECK(ph_scene_contains(si, centre, PH_INSIDE_PARITY));
    CHECK(ph_scene_contains(si, centre, PH_INSIDE_WINDING));
    CHECK(!ph_scene_contains(si, away, PH_INSIDE_WINDING));
    /* Bad input: misses and zeros, never a crash. */
    const ph_vec3 nanp = { NAN, 0.0f, 0.0f }, infp = { 0.0f, INFINITY, 0.0f };
    CHECK_EQ_INT(ph_scene_winding_number(s, nanp), 0);
    CHECK_EQ_INT(ph_scene_winding_number(s, infp), 0);
    CHECK_EQ_INT(ph_scene_winding_number(NULL, centre), 0);
    CHECK(!ph_scene_contains(s, centre, (ph_inside_rule)7));
    CHECK_EQ_INT(ph_scene_count_crossings(NULL, &through, &w), 0);
    CHECK_EQ_INT(w, 0);
    CHECK_EQ_INT(ph_scene_count_crossings(s, NULL, NULL), 0);
    const ph_ray zero_dir = { { 0, 0, 0 }, 0.0f, { 0, 0, 0 }, INFINITY };
    CHECK_EQ_INT(ph_scene_count_crossings(s, &zero_dir, &w), 0);
    ph_scene *uncommitted = NULL;
    CHECK_EQ_INT(ph_scene_create(NULL, &uncommitted, NULL), PH_OK);
    CHECK_EQ_INT(ph_scene_winding_number(uncommitted, centre), 0);
    ph_scene_destroy(uncommitted);
    ph_scene_destroy(s);
    ph_scene_destroy(si);
    tm_free(&a);
    tm_free(&m);
    tm_free(&inv);
}

/* A pentagram face winds twice around its centre: under the nonzero rule it
 * is one crossing with a winding of +-2, under even-odd none; the winding
 * number of a point below it counts it twice whatever the scene's rule, so
 * parity calls the point outside and it is not a crossing for it. */
static void test_face_winding_twice(void)
{
    tm_mesh m;
    tm_init(&m);
    uint32_t v[5];
    for (int i = 0; i < 5; i++) {
        const double a = 2 * 3.14159265358979323846 * (2 * i) / 5;
        v[i] = tm_vertex(&m, (float)cos(a), (float)sin(a), 0.0f);
    }
    tm_face(&m, v, 5); /* counter-clockwise about +z, visiting every second corner */
    ph_scene *nz = make_scene(&m, PH_RULE_NONZERO, 0);
    ph_scene *eo = make_scene(&m, PH_RULE_EVEN_ODD, 0);
    const ph_ray up = { { 0.01f, 0.02f, -1.0f }, 0.0f, { 0.0f, 0.0f, 1.0f }, INFINITY };
    int64_t w;
    CHECK_EQ_INT(ph_scene_count_crossings(nz, &up, &w), 1);
    CHECK_EQ_INT(w, -2); /* from below: the back of a face whose normal is +z */
    CHECK_EQ_INT(ph_scene_count_crossings(eo, &up, &w), 0);
    CHECK_EQ_INT(w, 0);
    /* A point below the centre along the fixed direction. */
    const ph_vec3 p = { -PH_INSIDE_DIR_X / PH_INSIDE_DIR_Z + 0.01f,
                        -PH_INSIDE_DIR_Y / PH_INSIDE_DIR_Z + 0.02f, -1.0f };
    CHECK_EQ_INT(ph_scene_winding_number(eo, p), 2);
    CHECK_EQ_INT(ph_scene_winding_number(nz, p), 2);
    CHECK(!ph_scene_contains(eo, p, PH_INSIDE_PARITY));
    CHECK(ph_scene_contains(eo, p, PH_INSIDE_WINDING));
    ph_scene_destroy(nz);
    ph_scene_destroy(eo);
    tm_free(&m);
}

/* Batches give exactly the single-query answers, for any number of threads. */
static void test_batches(void)
{
    tm_mesh m;
    build(M_OVERLAP, 0, &m);
    ph_scene *s = make_scene(&m, PH_RULE_EVEN_ODD, 0);
    const size_t n = 5000;
    ph_vec3 *pts = malloc(n * sizeof *pts);
    ph_ray *rays = malloc(n * sizeof *rays);
    uint8_t *in1 = malloc(n), *in2 = malloc(n), *in3 = malloc(n);
    uint32_t *c1 = malloc(n * sizeof *c1), *c2 = malloc(n * sizeof *c2);
    int64_t *w1 = malloc(n * sizeof *w1);
    unsigned long long rng = 42;
    for (size_t i = 0; i < n; i++) {
        pts[i] = (ph_vec3){ (float)test_rng_uniform(&rng, -1.5, 1.5),
                            (float)test_rng_uniform(&rng, -1.5, 1.5),
                            (float)test_rng_uniform(&rng, -1.5, 1.5) };
        rays[i] = tm_random_ray(&rng, 4.0f);
    }
    for (int rule = 0; rule < 2; rule++) {
        ph_scene_contains_batch(s, pts, n, (ph_inside_rule)rule, in1, 1);
        ph_scene_contains_batch(s, pts, n, (ph_inside_rule)rule, in2, 2);
        ph_scene_contains_batch(s, pts, n, (ph_inside_rule)rule, in3, 0);
        size_t bad = 0, inside = 0;
        for (size_t i = 0; i < n; i++) {
            bad += in1[i] != in2[i] || in1[i] != in3[i];
            bad += in1[i] != (ph_scene_contains(s, pts[i], (ph_inside_rule)rule) ? 1 : 0);
            inside += in1[i];
        }
        CHECK_EQ_INT(bad, 0);
        CHECK(inside > 200);
    }
    ph_scene_count_crossings_batch(s, rays, n, c1, w1, 1);
    ph_scene_count_crossings_batch(s, rays, n, c2, NULL, 2);
    size_t bad = 0, crossings = 0;
    for (size_t i = 0; i < n; i++) {
        int64_t w;
        const size_t c = ph_scene_count_crossings(s, &rays[i], &w);
        bad += c1[i] != c || c2[i] != c || w1[i] != w;
        bad += c != ph_scene_intersect_all(s, &rays[i], NULL, 0, NULL);
        crossings += c;
    }
    CHECK_EQ_INT(bad, 0);
    CHECK(crossings > 1000);
    /* NULL inputs: zeros, no crash. */
    ph_scene_count_crossings_batch(s, NULL, 3, c1, w1, 0);
    CHECK(c1[0] == 0 && c1[2] == 0 && w1[1] == 0);
    ph_scene_contains_batch(s, NULL, 3, PH_INSIDE_PARITY, in1, 0);
    CHECK(in1[0] == 0 && in1[2] == 0);
    ph_scene_contains_batch(s, pts, 0, PH_INSIDE_PARITY, NULL, 0);
    free(pts);
    free(rays);
    free(in1);
    free(in2);
    free(in3);
    free(c1);
    free(c2);
    free(w1);
    ph_scene_destroy(s);
    tm_free(&m);
}

int main(void)
{
    RUN(test_rays_through_vertices_and_edges);
    RUN(test_reference_matches_shapes);
    RUN(test_grid_against_exact_reference);
    RUN(test_near_surface);
    RUN(test_on_surface_cube);
    RUN(test_on_surface_sphere_vertices);
    RUN(test_counts_and_signs);
    RUN(test_face_winding_twice);
    RUN(test_batches);
    return test_report();
}
