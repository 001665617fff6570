/*
 * test_accel_simd.c - the SIMD traversals of the wide BVH against the scalar
 * references. For random rays and for rays from inside closed meshes aimed
 * exactly at every vertex and edge midpoint, on triangle, quad, concave-quad,
 * hexagon and random-soup meshes and under both fill rules, every kernel that
 * this CPU can run (scalar wide, AVX2, AVX-512, and the last two in the form
 * that inlines the quad leaf) gives bit-identical closest hits (t, face, u,
 * v, winding) to a brute-force loop of the shared kernel over every face, the
 * same any-hit answers, the brute-force hit count from the all-hits visitor,
 * and no escapes; the whole single-ray query (ph_bvh.wide_query1) gives the
 * same hit record, byte for byte, as the traversal and the fill in turn.
 * Rays with tmin < 0 and rays almost parallel to an axis plane exercise the
 * SIMD kernels' hand-over to the scalar one, and rays from far away through
 * the thin corners of boxes the box tests' widening of entry and exit.
 */
#include "scene_meshes.h"

#include "accel/bvh.h"
#include "geom/internal.h"

#include <math.h>

static const char *const kernels[] = { "scalar", "avx2", "avx512", "avx2-quads", "avx512-quads" };
#define KERNELS 5

static void bvh_of(const tm_mesh *m, ph_bvh *bvh)
{
    ph_bvh_source *src = calloc(m->nf ? m->nf : 1, sizeof *src);
    size_t n = 0;
    for (size_t f = 0; f < m->nf; f++) {
        ph_bvh_source *s = &src[n++];
        s->pos = m->pos;
        s->idx = m->idx + m->off[f];
        s->degree = m->off[f + 1] - m->off[f];
        s->mesh_id = 0;
        s->face_id = (uint32_t)f;
    }
    ph_bvh_params params = { PH_BUILD_QUALITY_DEFAULT, 1 };
    ph_error err = { 0 };
    CHECK_EQ_INT(ph__bvh_build(bvh, src, n, &params, NULL, &err), PH_OK);
    free(src);
}

static uint32_t bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

typedef struct answer {
    bool        hit, any;
    ph_bvh_hit  h;
    uint32_t    face;
    size_t      all;
} answer;

static answer trace(const ph_bvh *bvh, const ph_ray *ray, ph_fill_rule rule)
{
    answer a;
    memset(&a, 0, sizeof a);
    ph_rs_ray rs;
    ph_bvh_ray br;
    if (!ph__rs_setup(ray, &rs))
        return a;
    ph__bvh_ray_setup(ray, &br);
    a.hit = ph__bvh_trace(bvh, &rs, &br, rule, 0, &a.h, NULL);
    a.any = ph__bvh_trace(bvh, &rs, &br, rule, 1, NULL, NULL);
    a.face = a.hit ? a.h.face_id : 0;
    if (bvh->wide_query1) {
        /* The whole query: the same answers, and the same record as the
         * fill of the traversal's hit (both zeroed first, so that padding
         * compares equal). */
        ph_hit q, f;
        memset(&q, 0, sizeof q);
        memset(&f, 0, sizeof f);
        const bool qh = bvh->wide_query1(bvh, ray, rule, 0, &q);
        CHECK(qh == a.hit);
        if (qh && a.hit) {
            ph__bvh_hit_fill(bvh, &a.h, &f);
            CHECK(memcmp(&q, &f, sizeof q) == 0);
        }
        CHECK(bvh->wide_query1(bvh, ray, rule, 1, NULL) == a.any);
    }
    a.all = ph__bvh_all(bvh, &rs, &br, rule, NULL, 0);
    return a;
}

/* The reference: the shared kernel on every face of the mesh, the smallest
 * (t, face). */
static answer brute(const tm_mesh *m, const ph_ray *ray, ph_fill_rule rule)
{
    answer a;
    memset(&a, 0, sizeof a);
    ph_rs_ray rs;
    if (!ph__rs_setup(ray, &rs))
        return a;
    for (size_t f = 0; f < m->nf; f++) {
        ph_ray_space_hit h;
        const uint32_t b = m->off[f];
        if (!ph__rs_polygon(&rs, m->pos, m->idx + b, m->off[f + 1] - b, rule, &h))
            continue;
        a.all++;
        if (a.hit && !(h.t < a.h.t))
            continue;
        a.hit = a.any = true;
        a.h.t = h.t;
        a.h.u = h.u;
        a.h.v = h.v;
        a.h.winding = h.winding;
        a.face = (uint32_t)f;
    }
    return a;
}

static bool same(const answer *x, const answer *y)
{
    if (x->hit != y->hit || x->any != y->any || x->all != y->all)
        return false;
    if (!x->hit)
        return true;
    return bits(x->h.t) == bits(y->h.t) && x->face == y->face && bits(x->h.u) == bits(y->h.u) &&
           bits(x->h.v) == bits(y->h.v) && x->h.winding == y->h.winding;
}

typedef struct tally {
    long rays, mismatches, escapes, any_mismatch;
} tally;

/* One ray on every kernel: all must agree with the brute-force reference. */
static void check_ray(ph_bvh *bvh, const tm_mesh *m, const ph_ray *ray, ph_fill_rule rule, bool must_hit,
                      tally *t)
{
    ph_wide_trace_fn saved = bvh->wide_trace;
    const answer ref = brute(m, ray, rule);
    t->rays++;
    for (int k = 0; k < KERNELS; k++) {
        if (!ph__bvh_select_kernel(bvh, kernels[k]))
            continue;
        const answer a = trace(bvh, ray, rule);
        if (!same(&a, &ref))
            t->mismatches++;
        if (a.any != a.hit)
            t->any_mismatch++;
        if (must_hit && !a.hit)
            t->escapes++;
    }
    bvh->wide_trace = saved;
}

static void check_mesh(const char *name, const tm_mesh *m, const ph_vec3 *inside, int ninside,
                       unsigned long long seed)
{
    ph_bvh bvh;
    bvh_of(m, &bvh);
    int runnable = 0;
    for (int k = 0; k < KERNELS; k++)
        runnable += ph__bvh_select_kernel(&bvh, kernels[k]);
    CHECK(runnable >= 1);
    float lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (size_t v = 0; v < m->nv; v++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fminf(lo[a], m->pos[3 * v + a]);
            hi[a] = fmaxf(hi[a], m->pos[3 * v + a]);
        }
    for (int r = 0; r < 2; r++) {
        const ph_fill_rule rule = r ? PH_RULE_NONZERO : PH_RULE_EVEN_ODD;
        tally t = { 0, 0, 0, 0 };
        /* Random rays from outside towards points in the box, some with
         * finite intervals. */
        for (int i = 0; i < 1500; i++) {
            float o[3], p[3];
            for (int a = 0; a < 3; a++) {
                const float c = 0.5f * (lo[a] + hi[a]), e = hi[a] - lo[a];
                o[a] = c + (float)test_rng_uniform(&seed, -1.5, 1.5) * e;
                p[a] = lo[a] + (float)test_rng_uniform(&seed, 0.0, 1.0) * e;
            }
            ph_ray ray = { { o[0], o[1], o[2] }, 0.0f, { p[0] - o[0], p[1] - o[1], p[2] - o[2] },
                           i % 4 == 3 ? 1.0f : INFINITY };
            check_ray(&bvh, m, &ray, rule, false, &t);
            /* The same ray from tmin < 0, and with its x direction almost in
             * the y-z plane: both leave the folded slab test. */
            ray.tmin = -0.5f;
            check_ray(&bvh, m, &ray, rule, false, &t);
            ray.tmin = 0.0f;
            ray.dir.x = (fabsf(ray.dir.y) + fabsf(ray.dir.z)) * (i % 2 ? 0x1p-23f : -0x1p-30f);
            check_ray(&bvh, m, &ray, rule, false, &t);
        }
        /* From inside, exactly through every vertex and edge midpoint. */
        float *tg;
        const size_t nt = tm_exact_targets(m, &tg);
        for (int q = 0; q < ninside; q++) {
            const ph_vec3 o = inside[q];
            for (size_t i = 0; i < nt; i++) {
                const float *p = tg + 3 * i;
                ph_ray ray = { o, 0.0f, { p[0] - o.x, p[1] - o.y, p[2] - o.z }, INFINITY };
                check_ray(&bvh, m, &ray, rule, true, &t);
            }
        }
        free(tg);
        if (t.mismatches || t.escapes || t.any_mismatch)
            fprintf(stderr, "%s (%s): %ld rays, %ld mismatches, %ld escapes, %ld any/closest disagreements\n",
                    name, r ? "nonzero" : "even-odd", t.rays, t.mismatches, t.escapes, t.any_mismatch);
        CHECK(t.rays > 0);
        CHECK_EQ_INT(t.mismatches, 0);
        CHECK_EQ_INT(t.escapes, 0);
        CHECK_EQ_INT(t.any_mismatch, 0);
    }
    ph__bvh_free(&bvh, NULL);
}

static const ph_vec3 centre[2] = { { 0.0f, 0.0f, 0.0f }, { 0.1f, -0.05f, 0.07f } };

/* Triangles on floats (uv sphere) and on an integer lattice (octahedral
 * sphere, where many edge functions are exactly zero and the SIMD lanes hand
 * over to the scalar kernel's double path). */
static void test_triangles(void)
{
    tm_mesh m;
    tm_uv_sphere(&m, 20, 32, 1.0f);
    check_mesh("uv sphere", &m, centre, 2, 1);
    tm_free(&m);
    tm_octa_sphere(&m, 10);
    check_mesh("octahedral sphere", &m, centre, 2, 2);
    tm_free(&m);
}

/* Quads, concave quads and hexagons: the scalar leaf path inside the SIMD
 * traversal. */
static void test_polygons(void)
{
    tm_mesh m, tri;
    tm_cube(&m, 7, 0);
    check_mesh("quad cube", &m, centre, 2, 3);
    tm_free(&m);
    tm_cube(&m, 5, 1);
    check_mesh("concave-quad cube", &m, centre, 2, 4);
    tm_free(&m);
    tm_octa_sphere(&tri, 6);
    tm_dual(&tri, &m);
    check_mesh("hexagon sphere", &m, centre, 2, 5);
    tm_free(&m);
    tm_free(&tri);
    const ph_vec3 torus_in[1] = { { 0.8f, 0.0f, 0.0f } };
    tm_torus(&m, 32, 16, 0.8f, 0.3f, 0);
    check_mesh("quad torus", &m, torus_in, 1, 6);
    tm_free(&m);
}

/* Overlapping random triangles: many hits per ray and close ties in t. */
static void test_soup(void)
{
    tm_mesh m;
    tm_init(&m);
    unsigned long long s = 99;
    for (int i = 0; i < 3000; i++) {
        uint32_t v[3];
        for (int c = 0; c < 3; c++)
            v[c] = tm_vertex(&m, (float)test_rng_uniform(&s, -1, 1), (float)test_rng_uniform(&s, -1, 1),
                             (float)test_rng_uniform(&s, -1, 1));
        tm_tri(&m, v[0], v[1], v[2]);
    }
    check_mesh("triangle soup", &m, NULL, 0, 7);
    tm_free(&m);
}

/* Soups of random polygons of one degree each, 4 to 8 corners about a random
 * centre: mostly self-intersecting, with fan triangles wound both ways, so a
 * face's hit lies on its first fan triangle wound like the face and not, as
 * often, on its first wound one (in polygon blocks, which one degree fills). */
static void test_polygon_soups(void)
{
    unsigned long long s = 4242;
    for (uint32_t d = 4; d <= PH_POLY_MAX_DEGREE; d++) {
        tm_mesh m;
        tm_init(&m);
        for (int i = 0; i < 1500; i++) {
            float c[3];
            for (int a = 0; a < 3; a++)
                c[a] = (float)test_rng_uniform(&s, -1, 1);
            uint32_t v[PH_POLY_MAX_DEGREE];
            for (uint32_t k = 0; k < d; k++)
                v[k] = tm_vertex(&m, c[0] + (float)test_rng_uniform(&s, -0.2, 0.2),
                                 c[1] + (float)test_rng_uniform(&s, -0.2, 0.2),
                                 c[2] + (float)test_rng_uniform(&s, -0.2, 0.2));
            tm_face(&m, v, d);
        }
        char name[40];
        snprintf(name, sizeof name, "soup of %u-gons", d);
        check_mesh(name, &m, NULL, 0, 11 + d);
        tm_free(&m);
    }
}

/* Whether node wn's child orders (ph_wide_node.order) are right: for each
 * octant, a permutation of the 8 slots, the used ones first, nearest first
 * along a direction of that octant (by lo + hi summed over the axes, each
 * negated where the direction is negative). */
static bool node_orders_ok(const ph_wide_node *wn)
{
    for (uint32_t o = 0; o < 8; o++) {
        const uint32_t w = ph__wide_order(wn, o);
        uint32_t seen = 0;
        double prev = -INFINITY;
        for (uint32_t j = 0; j < PH_WIDE; j++) {
            const uint32_t k = w >> (3 * j) & 7u;
            if (seen >> k & 1u || (j < wn->n) != (k < wn->n))
                return false;
            seen |= 1u << k;
            if (k >= wn->n)
                continue;
            double key = 0.0;
            for (int a = 0; a < 3; a++) {
                const double s = o >> a & 1u ? -1.0 : 1.0;
                key += s * ((double)wn->b[2 * a][k] + (double)wn->b[2 * a + 1][k]);
            }
            if (key < prev)
                return false;
            prev = key;
        }
    }
    return true;
}

/* The face id and the corner count of the l-th face of leaf `ref` (triangle
 * blocks, polygon blocks or records); false for a leaf index out of its
 * array. */
static bool leaf_face(const ph_bvh *b, uint32_t ref, uint32_t l, uint32_t *face, uint32_t *degree)
{
    const uint32_t first = ref & PH_WIDE_INDEX_MASK;
    if (!(ref & PH_WIDE_BLOCKS)) {
        if (first + l >= b->prim_count || !b->prims)
            return false;
        *face = b->prims[first + l].face_id;
        *degree = b->prims[first + l].degree;
        return (size_t)b->prims[first + l].vstart + *degree <= b->vert_count;
    }
    if (!(ref & PH_WIDE_POLYS)) {
        if (first + l / PH_WIDE_LANES >= b->block_count)
            return false;
        *face = b->blocks[first + l / PH_WIDE_LANES].face_id[l % PH_WIDE_LANES];
        *degree = 3;
        return true;
    }
    if (first >= b->punit_count)
        return false;
    const uint32_t d = ph__poly_block(b, first)[0];
    if (d < 4 || d > PH_POLY_MAX_DEGREE)
        return false;
    const uint32_t unit = first + l / PH_WIDE_LANES * ph__poly_block_units(d);
    if (unit + ph__poly_block_units(d) > b->punit_count)
        return false;
    *face = ph__poly_block(b, unit)[8 + 12 * d + l % PH_WIDE_LANES];
    *degree = d;
    return true;
}

/* Axis a of corner c of that face (leaf_face accepted it). */
static float leaf_corner(const ph_bvh *b, uint32_t ref, uint32_t l, uint32_t c, int a)
{
    const uint32_t first = ref & PH_WIDE_INDEX_MASK;
    if (!(ref & PH_WIDE_BLOCKS))
        return b->verts[3 * ((size_t)b->prims[first + l].vstart + c) + (size_t)a];
    if (!(ref & PH_WIDE_POLYS))
        return b->blocks[first + l / PH_WIDE_LANES].v[c][a][l % PH_WIDE_LANES];
    const uint32_t d = ph__poly_block(b, first)[0];
    const uint32_t *blk = ph__poly_block(b, first + l / PH_WIDE_LANES * ph__poly_block_units(d));
    return ph__poly_row(blk, c, (uint32_t)a)[l % PH_WIDE_LANES];
}

/* The tree's structure: every wide node is reached once from the root; every
 * face lies in exactly one leaf (in triangle blocks, polygon blocks or
 * records), and each of its corners inside the box of every child slot on
 * its path from the root; unused slots and lanes are empty; each node's inner
 * children fill its first `inner` slots, on consecutive nodes
 * (ph__wide_inner_ref), and its leaves the slots after them; each node's
 * child orders are right (node_orders_ok). */
static void check_tree(const ph_bvh *b, size_t faces)
{
    uint32_t *seen = calloc(faces, sizeof *seen);
    typedef struct item { uint32_t node; float lo[3], hi[3]; } item;
    item *stack = malloc((b->wide_count + 1) * sizeof *stack);
    size_t sp = 0;
    int bad_box = 0, bad_ref = 0, bad_order = 0, bad_inner = 0;
    size_t reached = 0;
    stack[sp++] = (item){ 0, { -INFINITY, -INFINITY, -INFINITY }, { INFINITY, INFINITY, INFINITY } };
    while (sp && reached++ < b->wide_count) {
        const item it = stack[--sp];
        const ph_wide_node *wn = &b->wide[it.node];
        bad_order += !node_orders_ok(wn);
        for (uint32_t k = 0; k < PH_WIDE; k++) {
            const uint32_t ref = wn->ref[k];
            if (k >= wn->n) {
                bad_ref += ref != PH_WIDE_EMPTY;
                continue;
            }
            bad_inner += k < wn->inner ? ref != ph__wide_inner_ref(wn, k) || (ref & PH_WIDE_LEAF)
                                       : !(ref & PH_WIDE_LEAF);
            item child;
            for (int a = 0; a < 3; a++) { /* the path's boxes, intersected */
                child.lo[a] = fmaxf(it.lo[a], wn->b[2 * a][k]);
                child.hi[a] = fminf(it.hi[a], wn->b[2 * a + 1][k]);
            }
            if (!(ref & PH_WIDE_LEAF)) {
                bad_ref += ref % PH_WIDE_REF_STEP != 0 || ref / PH_WIDE_REF_STEP >= b->wide_count;
                if (ref % PH_WIDE_REF_STEP == 0 && ref / PH_WIDE_REF_STEP < b->wide_count) {
                    child.node = ref / PH_WIDE_REF_STEP;
                    stack[sp++] = child;
                }
                continue;
            }
            const uint32_t count = ph__wide_ref_count(ref);
            for (uint32_t l = 0; l < count; l++) {
                uint32_t f, d;
                if (!leaf_face(b, ref, l, &f, &d) || f >= faces) {
                    bad_ref++;
                    continue;
                }
                seen[f]++;
                for (uint32_t c = 0; c < d; c++)
                    for (int a = 0; a < 3; a++) {
                        const float x = leaf_corner(b, ref, l, c, a);
                        bad_box += !(x >= child.lo[a] && x <= child.hi[a]);
                    }
            }
        }
    }
    int not_once = 0;
    for (size_t f = 0; f < faces; f++)
        not_once += seen[f] != 1;
    CHECK(reached == b->wide_count && sp == 0);
    CHECK_EQ_INT(bad_ref, 0);
    CHECK_EQ_INT(bad_box, 0);
    CHECK_EQ_INT(bad_order, 0);
    CHECK_EQ_INT(bad_inner, 0);
    CHECK_EQ_INT(not_once, 0);
    free(stack);
    free(seen);
}

/* Whether n bytes at a and b are the same (arrays of no elements may be NULL). */
static bool same_bytes(const void *a, const void *b, size_t n)
{
    return n == 0 || memcmp(a, b, n) == 0;
}

/* The build's sources for the faces of m, in order (free them). */
static ph_bvh_source *mesh_sources(const tm_mesh *m)
{
    ph_bvh_source *src = calloc(m->nf, sizeof *src);
    for (size_t f = 0; f < m->nf; f++) {
        src[f].pos = m->pos;
        src[f].idx = m->idx + m->off[f];
        src[f].degree = m->off[f + 1] - m->off[f];
        src[f].face_id = (uint32_t)f;
    }
    return src;
}

/* One mesh of parallel_build_same_tree below. */
static void parallel_build_same_tree(const tm_mesh *mp)
{
    const tm_mesh m = *mp;
    CHECK(m.nf >= PH_BVH_PAR_BIN_MIN);
    ph_bvh_source *src = mesh_sources(&m);
    ph_bvh ref;
    ph_bvh_params p1 = { PH_BUILD_QUALITY_DEFAULT, 1 };
    CHECK_EQ_INT(ph__bvh_build(&ref, src, m.nf, &p1, NULL, NULL), PH_OK);
    for (int t = 2; t <= 3; t++) {
        ph_bvh b;
        ph_bvh_params pt = { PH_BUILD_QUALITY_DEFAULT, t };
        CHECK_EQ_INT(ph__bvh_build(&b, src, m.nf, &pt, NULL, NULL), PH_OK);
        CHECK(b.wide_count == ref.wide_count && b.block_count == ref.block_count);
        CHECK(b.wide_count == ref.wide_count && same_bytes(b.wide, ref.wide, ref.wide_count * sizeof *ref.wide));
        CHECK(b.block_count == ref.block_count &&
              same_bytes(b.blocks, ref.blocks, ref.block_count * sizeof *ref.blocks));
        CHECK(b.punit_count == ref.punit_count &&
              same_bytes(b.pblocks, ref.pblocks, ref.punit_count * PH_POLY_UNIT_WORDS * sizeof(uint32_t)));
        CHECK(b.vert_count == ref.vert_count && same_bytes(b.verts, ref.verts, ref.vert_count * 3 * sizeof(float)));
        /* The records, through the leaves that hold them (the wide nodes, and
         * so their references, are the same). */
        int records_differ = 0;
        if (b.wide_count == ref.wide_count)
            for (size_t w = 0; w < ref.wide_count; w++)
                for (uint32_t c = 0; c < ref.wide[w].n; c++) {
                    const uint32_t r = ref.wide[w].ref[c];
                    if ((r & PH_WIDE_LEAF) && !(r & PH_WIDE_BLOCKS))
                        records_differ += memcmp(&b.prims[r & PH_WIDE_INDEX_MASK], &ref.prims[r & PH_WIDE_INDEX_MASK],
                                                 ph__wide_ref_count(r) * sizeof *ref.prims) != 0;
                }
        CHECK_EQ_INT(records_differ, 0);
        ph__bvh_free(&b, NULL);
    }
    check_tree(&ref, m.nf);
    ph__bvh_free(&ref, NULL);
    free(src);
}

/* A torus of quads with every fifth one split into two triangles. */
static void mixed_torus(tm_mesh *m, int nu, int nv)
{
    tm_mesh q;
    tm_torus(&q, nu, nv, 2.0f, 0.7f, 0);
    tm_init(m);
    for (size_t v = 0; v < q.nv; v++)
        tm_vertex(m, q.pos[3 * v], q.pos[3 * v + 1], q.pos[3 * v + 2]);
    for (size_t f = 0; f < q.nf; f++) {
        const uint32_t *c = q.idx + q.off[f];
        if (f % 5 == 0) {
            tm_tri(m, c[0], c[1], c[2]);
            tm_tri(m, c[0], c[2], c[3]);
        } else {
            tm_face(m, c, q.off[f + 1] - q.off[f]);
        }
    }
    tm_free(&q);
}

/* Meshes large enough for the parallel binning and partition of the top
 * levels (over fixed ranges) and for the collapse's tasks build the same
 * tree, byte for byte, on 1, 2 and 3 threads, and a sound one (check_tree):
 * a sphere, a strip given in order along x, whose top nodes leave whole
 * ranges on one side, and two with polygons: a torus of quads and
 * triangles (triangle blocks, quad blocks and the records of leaves that mix
 * them) and a sphere of hexagons with six squares (hexagon blocks and
 * records). */
static void test_parallel_build_same_tree(void)
{
    tm_mesh m, t;
    tm_octa_sphere(&m, 96); /* 73,728 triangles: above PH_BVH_PAR_BIN_MIN */
    parallel_build_same_tree(&m);
    tm_free(&m);
    tm_strip(&m, 36000);
    parallel_build_same_tree(&m);
    tm_free(&m);
    mixed_torus(&m, 300, 200);
    parallel_build_same_tree(&m);
    tm_free(&m);
    tm_octa_sphere(&t, 130);
    tm_dual(&t, &m);
    tm_free(&t);
    parallel_build_same_tree(&m);
    tm_free(&m);
}

/* Faces of very different sizes, whose subtrees' costs tie in double (a tiny
 * subtree's cost is below an ulp of a huge one's): the collapse's plan then
 * keeps a split for more slots without gain, and the nodes and leaves it
 * counts for it must be those the collapse makes (check_tree: every wide
 * node reached, none left unwritten), on 1 and 2 threads. */
static void test_collapse_counts_with_cost_ties(void)
{
    /* A huge triangle, a large one to its right, then 9 small ones: the
     * binary tree holds the large one and the small ones' subtree (which
     * cannot be one leaf) as the left and right child of one node, beside
     * the huge leaf; the large leaf's cost hides every choice inside the
     * small ones' subtree. */
    tm_mesh m;
    tm_init(&m);
    const float big[2][2] = { { -1e16f, 1e15f }, { -1e13f, 1e12f } }; /* x, size */
    for (int h = 0; h < 2; h++) {
        const float x = big[h][0], e = big[h][1];
        tm_tri(&m, tm_vertex(&m, x, 0, 0), tm_vertex(&m, x + e, 0, 0), tm_vertex(&m, x, e, e));
    }
    for (int f = 0; f < 9; f++) {
        const float x = (float)f;
        tm_tri(&m, tm_vertex(&m, x, 0, 0), tm_vertex(&m, x + 0.5f, 0, 0), tm_vertex(&m, x, 0.5f, 0.5f));
    }
    ph_bvh_source *src = mesh_sources(&m);
    for (int t = 1; t <= 2; t++) {
        ph_bvh b;
        ph_bvh_params p = { PH_BUILD_QUALITY_DEFAULT, t };
        CHECK_EQ_INT(ph__bvh_build(&b, src, m.nf, &p, NULL, NULL), PH_OK);
        check_tree(&b, m.nf);
        ph__bvh_free(&b, NULL);
    }
    free(src);
    tm_free(&m);
}

/* ph__bvh_ray_prepare (the vector setup every scene query uses) accepts
 * exactly the rays that the reference (the interval check, ph__rs_setup and
 * ph__bvh_ray_setup) accepts and produces the same floats, bit for bit, on
 * random rays mixed with zeros of both signs, denormals, values at and beyond
 * the supported range, infinities and NaNs in every component. */
static bool same_prep(const ph_rs_ray *rs_a, const ph_bvh_ray *br_a, const ph_rs_ray *rs_b, const ph_bvh_ray *br_b)
{
    bool same = rs_a->kx == rs_b->kx && rs_a->ky == rs_b->ky && rs_a->kz == rs_b->kz &&
                bits(rs_a->sx) == bits(rs_b->sx) && bits(rs_a->sy) == bits(rs_b->sy) &&
                bits(rs_a->sz) == bits(rs_b->sz) && bits(rs_a->tmin) == bits(rs_b->tmin) &&
                bits(rs_a->tmax) == bits(rs_b->tmax) && br_a->folded == br_b->folded;
    for (int k = 0; k < 3; k++)
        same = same && bits(rs_a->org[k]) == bits(rs_b->org[k]) && bits(rs_a->dir[k]) == bits(rs_b->dir[k]) &&
               bits(br_a->org[k]) == bits(br_b->org[k]) && bits(br_a->inv[k]) == bits(br_b->inv[k]) &&
               bits(br_a->slack[k]) == bits(br_b->slack[k]) && bits(br_a->inv_near[k]) == bits(br_b->inv_near[k]) &&
               bits(br_a->inv_far[k]) == bits(br_b->inv_far[k]) && br_a->near_row[k] == br_b->near_row[k];
    return same;
}

/* ph__bvh_ray_prepare (SSE2) and the 8-ray kernels' preparation of groups of
 * up to 8 rays (for every kernel this CPU runs) accept the same rays as the
 * reference (ph__rs_setup and ph__bvh_ray_setup) and give the same fields bit
 * for bit, on rays with random and special components (zeros of both signs,
 * subnormals, the range limits, infinities, NaN), and the octant of the
 * direction's signs; so does each SIMD kernel's single-ray preparation. */
static void test_ray_prepare_matches_reference(void)
{
    const float special[] = { 0.0f, -0.0f, 1e-45f, -1e-45f, 1e-38f, 0x1p-62f, -0x1p-62f, 0x1p-63f,
                              0x1p62f, -0x1p62f, 0x1p63f, INFINITY, -INFINITY, NAN, 1.0f, -1.0f,
                              0.5f, 3.0f, -7.25f, 1e30f };
    const size_t ns = sizeof special / sizeof special[0];
    unsigned long long seed = 99;
    size_t accepted = 0, checked = 0, groups = 0, singles = 0, simd_groups = 0;
    ph_bvh bvh;
    tm_mesh m;
    tm_uv_sphere(&m, 4, 6, 1.0f);
    bvh_of(&m, &bvh);
    for (int g = 0; g < 25000; g++) {
        ph_ray rays[8];
        const unsigned n = g % 5 == 4 ? 1u + (unsigned)g % 7u : 8u;
        for (unsigned i = 0; i < n; i++) {
            float f[8];
            for (int k = 0; k < 8; k++) {
                const unsigned long long r = test_rng_next(&seed);
                f[k] = r % 4 == 0 ? special[(r >> 8) % ns] : (float)test_rng_uniform(&seed, -10.0, 10.0);
            }
            ph_ray ray = { { f[0], f[1], f[2] }, f[6], { f[3], f[4], f[5] }, f[7] };
            if (i % 3 == 0) { /* the usual interval */
                ray.tmin = 0.0f;
                ray.tmax = INFINITY;
            }
            rays[i] = ray;
        }
        ph_rs_ray rs_b[8];
        ph_bvh_ray br_b[8];
        unsigned ref = 0;
        for (unsigned i = 0; i < n; i++) {
            ph_rs_ray rs_a;
            ph_bvh_ray br_a;
            const bool a = ph__bvh_ray_prepare(&rays[i], &rs_a, &br_a);
            const bool b = ph__bvh_ray_prepare_ref(&rays[i], &rs_b[i], &br_b[i]);
            checked++;
            CHECK(a == b);
            if (!a || !b)
                continue;
            ref |= 1u << i;
            accepted++;
            CHECK(same_prep(&rs_a, &br_a, &rs_b[i], &br_b[i]));
            /* The octant whose child order the kernels take: a bit for each
             * negative direction axis (-0.0 too). */
            CHECK(ph__wide_octant(br_a.near_row) ==
                  ((signbit(rays[i].dir.x) ? 1u : 0u) | (signbit(rays[i].dir.y) ? 2u : 0u) |
                   (signbit(rays[i].dir.z) ? 4u : 0u)));
        }
        for (int k = 0; k < KERNELS; k++) {
            if (!ph__bvh_select_kernel(&bvh, kernels[k]))
                continue;
            ph_rs_ray rs8[8];
            ph_bvh_ray br8[8];
            const unsigned got = ph__bvh_ray_prepare8(&bvh, rays, n, rs8, br8);
            CHECK(got == ref);
            for (unsigned i = 0; i < n; i++)
                if (got >> i & ref >> i & 1u)
                    CHECK(same_prep(&rs8[i], &br8[i], &rs_b[i], &br_b[i]));
            /* The single-ray query's own preparation, ray by ray. */
            simd_groups += bvh.wide_prepare8 != NULL;
            if (bvh.wide_prepare1) {
                for (unsigned i = 0; i < n; i++) {
                    ph_rs_ray rs1;
                    ph_bvh_ray br1;
                    const bool ok1 = bvh.wide_prepare1(&rays[i], &rs1, &br1);
                    CHECK(ok1 == (ref >> i & 1u));
                    if (ok1 && ref >> i & 1u)
                        CHECK(same_prep(&rs1, &br1, &rs_b[i], &br_b[i]));
                }
                singles++;
            }
            groups++;
        }
    }
    /* Both outcomes were exercised, and every kernel here at least once. */
    CHECK(accepted > 10000);
    CHECK(checked - accepted > 10000);
    CHECK(groups >= 25000);
    CHECK(singles == simd_groups); /* every SIMD kernel has its single-ray preparation */
    ph__bvh_free(&bvh, NULL);
    tm_free(&m);
}

/* The inlined triangle and quad normals that a blocked face's hit recomputes
 * equal the commit's Newell normal (ph__newell_normal_indexed_d) bit for bit,
 * signs of zero included, on lattice triangles (exact zeros and -0.0 terms,
 * axis-aligned and degenerate ones) and on random ones. */
static void test_triangle_normal_matches_newell(void)
{
    unsigned long long seed = 7;
    for (int i = 0; i < 100000; i++) {
        float v[9];
        for (int k = 0; k < 9; k++)
            v[k] = i % 2 ? (float)(int)test_rng_uniform(&seed, -2.0, 3.0)
                         : (float)test_rng_uniform(&seed, -1e3, 1e3);
        double a[3], b[3];
        ph__newell_normal_indexed_d(v, NULL, 3, a);
        ph__newell_normal_tri_d(v, v + 3, v + 6, b);
        CHECK(memcmp(a, b, sizeof a) == 0);
        float q[12];
        memcpy(q, v, sizeof v);
        for (int k = 9; k < 12; k++)
            q[k] = i % 2 ? (float)(int)test_rng_uniform(&seed, -2.0, 3.0) : (float)test_rng_uniform(&seed, -1e3, 1e3);
        ph__newell_normal_indexed_d(q, NULL, 4, a);
        ph__newell_normal_quad_d(q, b);
        CHECK(memcmp(a, b, sizeof a) == 0);
    }
}

/* A soup of n polygons whose degrees cycle through degrees[0 .. nd): star-
 * shaped (every third one concave; every fifth of odd degree a
 * self-intersecting star like the pentagram), slightly non-planar, at random
 * places and orientations. */
static void polygon_soup(tm_mesh *m, int n, const uint32_t *degrees, int nd, unsigned long long seed)
{
    tm_init(m);
    for (int i = 0; i < n; i++) {
        const uint32_t d = degrees[i % nd];
        float c[3], u[3], v[3], w[3];
        for (int a = 0; a < 3; a++) {
            c[a] = (float)test_rng_uniform(&seed, -1.0, 1.0);
            u[a] = (float)test_rng_uniform(&seed, -1.0, 1.0);
            w[a] = (float)test_rng_uniform(&seed, -1.0, 1.0);
        }
        /* v = w x u, then w = u x v: an orthogonal frame (not normalised). */
        v[0] = w[1] * u[2] - w[2] * u[1];
        v[1] = w[2] * u[0] - w[0] * u[2];
        v[2] = w[0] * u[1] - w[1] * u[0];
        const float lu = sqrtf(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        const float lv = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (!(lu > 1e-3f && lv > 1e-3f)) {
            i--;
            continue;
        }
        const float r = (float)test_rng_uniform(&seed, 0.05, 0.25);
        uint32_t idx[16];
        for (uint32_t k = 0; k < d; k++) {
            const double step = i % 5 == 4 && d % 2 ? 2.0 : 1.0; /* an odd star visits every other corner */
            const double ang = 6.283185307179586 * step * k / d;
            const double rr = r * (i % 3 == 2 && k % 2 ? 0.4 : 1.0);
            const float x = (float)(rr * cos(ang)), y = (float)(rr * sin(ang));
            const float z = (float)test_rng_uniform(&seed, -0.02, 0.02);
            float p[3];
            for (int a = 0; a < 3; a++)
                p[a] = c[a] + x * u[a] / lu + y * v[a] / lv + z * w[a];
            idx[k] = tm_vertex(m, p[0], p[1], p[2]);
        }
        tm_face(m, idx, d);
    }
}

/* Polygon blocks of every degree they hold (4 to 8), alone and mixed with
 * triangles and with faces too large for a block (9 and 12 corners, which
 * keep records): the SIMD kernels agree with the scalar kernel on every ray
 * (see check_mesh). */
static void test_polygon_degrees(void)
{
    for (uint32_t d = 4; d <= 9; d++) {
        tm_mesh m;
        polygon_soup(&m, 600, &d, 1, 100 + d);
        char name[32];
        snprintf(name, sizeof name, "%u-gon soup", (unsigned)d);
        check_mesh(name, &m, NULL, 0, 200 + d);
        tm_free(&m);
    }
    const uint32_t mixed[] = { 3, 4, 5, 6, 7, 8, 12 };
    tm_mesh m;
    polygon_soup(&m, 1400, mixed, 7, 77);
    check_mesh("mixed-degree soup", &m, NULL, 0, 78);
    tm_free(&m);
}

/* Rays from far away through the thin corner of a face's box: aimed just
 * inside the face near one of its corners that is a corner of the box, a ray
 * crosses the box in a sliver where its entry (on one axis) and its exit (on
 * another) lie a few ulps of t apart. The box test widens the entry down and
 * the exit up by the projection's slack (bvh.c), so it culls none of these
 * rays: every kernel finds what the brute-force loop finds (check_ray), and
 * the loop finds most of the rays hitting. A box test whose exit or entry
 * lacked its widening culls some of them: the widening of one axis' distances
 * is checked only where the entry and the exit come from different axes (a
 * ray through a flat box's middle enters and leaves it on the flat axis, with
 * the same factor on both). One face per scene (tm_sliver_face), so that the
 * leaf's box is the face's own. */
static void test_box_slivers(void)
{
    unsigned long long seed = 31;
    long aimed = 0, hits = 0;
    tally t = { 0, 0, 0, 0 };
    for (int f = 0; f < TM_SLIVER_FACES; f++) {
        tm_mesh m;
        float c[3];
        const int d = tm_sliver_face(&m, f, c);
        ph_bvh bvh;
        bvh_of(&m, &bvh);
        for (int k = 0; k < d; k++) {
            for (int e = 8; e <= 26; e++) {
                float p[3];
                tm_sliver_point(m.pos + 3 * k, c, e, p);
                for (int j = 3; j <= 12; j += 3) {
                    for (int r = 0; r < 8; r++) {
                        /* From 2^j away, from every side. */
                        const ph_ray ray = tm_far_ray_to(p, ldexp(1.0, j), &seed);
                        if (e + j <= 18) { /* the aim's rounding well within 2^-e */
                            aimed++;
                            hits += brute(&m, &ray, PH_RULE_NONZERO).hit;
                        }
                        check_ray(&bvh, &m, &ray, PH_RULE_NONZERO, false, &t);
                    }
                }
            }
        }
        ph__bvh_free(&bvh, NULL);
        tm_free(&m);
    }
    if (t.mismatches || t.any_mismatch || hits < aimed * 99 / 100)
        fprintf(stderr, "box slivers: %ld rays (%ld of %ld well aimed hit), %ld mismatches, %ld any/closest disagreements\n",
                t.rays, hits, aimed, t.mismatches, t.any_mismatch);
    CHECK_EQ_INT(t.mismatches, 0);
    CHECK_EQ_INT(t.any_mismatch, 0);
    CHECK(aimed > t.rays / 8);
    CHECK(hits >= aimed * 99 / 100);
}

int main(void)
{
    RUN(test_ray_prepare_matches_reference);
    RUN(test_box_slivers);
    RUN(test_triangle_normal_matches_newell);
    RUN(test_triangles);
    RUN(test_polygons);
    RUN(test_polygon_degrees);
    RUN(test_soup);
    RUN(test_polygon_soups);
    RUN(test_parallel_build_same_tree);
    RUN(test_collapse_counts_with_cost_ties);
    return test_report();
}
