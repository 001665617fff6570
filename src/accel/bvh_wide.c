/*
 * bvh_wide.c - the 8-wide BVH: collapse of the binary SAH tree, triangle leaf
 * blocks, the scalar reference traversal, and the run-time choice of kernel.
 *
 * Collapse as in Wald, Benthin & Boulos, "Getting Rid of Packets: Efficient
 * SIMD Single-Ray Traversal using Multi-branching BVHs" (IEEE Symposium on
 * Interactive Ray Tracing, 2008): a wide node takes its binary node's two
 * children and repeatedly replaces the inner child of largest surface area by
 * its own two children until it has PH_WIDE children or only leaves. The
 * children's boxes are the binary nodes' padded boxes, so every slab test of
 * the wide tree is the conservative test of bvh.c, lane by lane. Leaves are
 * the binary leaves, unchanged; a leaf of triangles also gets its triangles
 * transposed into blocks of PH_WIDE_LANES for the SIMD kernels, whose lane
 * test is only a filter: a lane that may be inside is confirmed by the shared
 * scalar kernel, so every answer is the scalar kernel's, bit for bit.
 *
 * Closest hit visits children nearest first (a sort of the hit lanes by entry
 * distance, pushed far to near); any hit stops at the first confirmed hit.
 * Kernels are chosen once per scene, at build, from the CPU's features
 * (__builtin_cpu_supports), the scalar one when PH_FORCE_SCALAR=1 is in the
 * environment or the library was configured with PH_FORCE_SCALAR.
 */
#include "accel/bvh.h"

#include "core/internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- build */

static double node_area(const ph_bvh_node *nd)
{
    const double dx = (double)nd->hi[0] - nd->lo[0], dy = (double)nd->hi[1] - nd->lo[1],
                 dz = (double)nd->hi[2] - nd->lo[2];
    return dx * dy + dy * dz + dz * dx;
}

/* Fills wide node w from binary inner node b; pushes its inner children on
 * the work stack with the wide slots they will fill. */
static uint32_t collapse_node(ph_bvh *bvh, uint32_t b, uint32_t w, uint32_t *next_wide,
                              uint32_t (*work)[2], size_t *wp, uint32_t *next_block)
{
    const ph_bvh_node *nodes = bvh->nodes;
    uint32_t kids[PH_WIDE];
    uint32_t n = 2;
    kids[0] = nodes[b].first;
    kids[1] = nodes[b].first + 1;
    while (n < PH_WIDE) {
        int best = -1;
        double best_area = -1.0;
        for (uint32_t k = 0; k < n; k++) {
            const ph_bvh_node *c = &nodes[kids[k]];
            if (c->count == 0 && node_area(c) > best_area) {
                best_area = node_area(c);
                best = (int)k;
            }
        }
        if (best < 0)
            break;
        const uint32_t split = kids[best];
        kids[best] = nodes[split].first;
        kids[n++] = nodes[split].first + 1;
    }
    ph_wide_node *wn = &bvh->wide[w];
    memset(wn, 0, sizeof *wn);
    for (int a = 0; a < 3; a++)
        for (uint32_t k = 0; k < PH_WIDE; k++) {
            wn->lo[a][k] = INFINITY;
            wn->hi[a][k] = -INFINITY;
        }
    wn->n = n;
    for (uint32_t k = 0; k < n; k++) {
        const ph_bvh_node *c = &nodes[kids[k]];
        for (int a = 0; a < 3; a++) {
            wn->lo[a][k] = c->lo[a];
            wn->hi[a][k] = c->hi[a];
        }
        if (c->count) {
            wn->child[k] = c->first;
            wn->count[k] = (uint8_t)c->count;
            bool tris = true;
            for (uint32_t i = 0; i < c->count; i++)
                tris = tris && bvh->prims[c->first + i].degree == 3;
            if (tris) {
                wn->aux[k] = *next_block;
                *next_block += (c->count + PH_WIDE_LANES - 1) / PH_WIDE_LANES;
            } else {
                wn->aux[k] = PH_WIDE_NO_BLOCK;
            }
        } else {
            const uint32_t slot = (*next_wide)++;
            wn->child[k] = slot;
            wn->count[k] = 0;
            wn->aux[k] = 0;
            work[*wp][0] = kids[k];
            work[*wp][1] = slot;
            (*wp)++;
        }
    }
    return n;
}

static void fill_blocks(ph_bvh *bvh)
{
    for (size_t w = 0; w < bvh->wide_count; w++) {
        const ph_wide_node *wn = &bvh->wide[w];
        for (uint32_t k = 0; k < wn->n; k++) {
            if (!wn->count[k] || wn->aux[k] == PH_WIDE_NO_BLOCK)
                continue;
            const uint32_t first = wn->child[k], count = wn->count[k];
            for (uint32_t i = 0; i < count; i += PH_WIDE_LANES) {
                ph_tri_block *blk = &bvh->blocks[wn->aux[k] + i / PH_WIDE_LANES];
                for (uint32_t l = 0; l < PH_WIDE_LANES; l++) {
                    const uint32_t p = first + (i + l < count ? i + l : count - 1);
                    const float *v = bvh->verts + 3 * (size_t)bvh->prims[p].vstart;
                    blk->prim[l] = p;
                    for (int c = 0; c < 3; c++)
                        for (int a = 0; a < 3; a++)
                            blk->v[c][a][l] = v[3 * c + a];
                }
            }
        }
    }
}

void ph__bvh_free_wide(ph_bvh *bvh, const ph_allocator *a)
{
    ph__free(a, bvh->wide, bvh->wide_capacity * sizeof *bvh->wide);
    ph__free(a, bvh->blocks, bvh->block_count * sizeof *bvh->blocks);
    bvh->wide = NULL;
    bvh->blocks = NULL;
    bvh->wide_count = bvh->wide_capacity = bvh->block_count = 0;
    bvh->wide_trace = NULL;
}

static bool env_forces_scalar(void)
{
#if defined(PH_FORCE_SCALAR)
    return true;
#else
    const char *e = getenv("PH_FORCE_SCALAR");
    return e && e[0] && strcmp(e, "0") != 0;
#endif
}

bool ph__bvh_select_kernel(ph_bvh *bvh, const char *name)
{
    if (!bvh->wide)
        return false;
    if (!strcmp(name, "scalar")) {
        bvh->wide_trace = ph__wide_trace_scalar;
        bvh->kernel_name = "scalar";
        return true;
    }
#if defined(PH_HAVE_X86_KERNELS)
    __builtin_cpu_init();
    if (!strcmp(name, "avx2") && __builtin_cpu_supports("avx2")) {
        bvh->wide_trace = ph__wide_trace_avx2;
        bvh->kernel_name = "avx2";
        return true;
    }
    if (!strcmp(name, "avx512") && __builtin_cpu_supports("avx512f") &&
        __builtin_cpu_supports("avx512vl")) {
        bvh->wide_trace = ph__wide_trace_avx512;
        bvh->kernel_name = "avx512";
        return true;
    }
#endif
    return false;
}

ph_status ph__bvh_build_wide(ph_bvh *bvh, const ph_allocator *a, ph_error *err)
{
    if (bvh->node_count == 0)
        return PH_OK;
    /* Every wide node consumes at least one binary inner node. */
    const size_t inner = bvh->node_count - bvh->leaf_count;
    const size_t cap = inner > 0 ? inner : 1;
    if (cap >= (size_t)1 << 28)
        return ph__error_set(err, PH_ERROR_LIMIT, "%zu BVH nodes exceed the wide BVH limit", cap);
    bvh->wide = ph__alloc_array(a, cap, sizeof *bvh->wide);
    if (!bvh->wide)
        goto oom;
    bvh->wide_capacity = cap;
    uint32_t next_wide = 1, next_block = 0;
    if (bvh->nodes[0].count) {
        /* A root leaf: one wide node with one leaf child. */
        ph_wide_node *wn = &bvh->wide[0];
        memset(wn, 0, sizeof *wn);
        for (int ax = 0; ax < 3; ax++)
            for (uint32_t k = 0; k < PH_WIDE; k++) {
                wn->lo[ax][k] = k ? INFINITY : bvh->nodes[0].lo[ax];
                wn->hi[ax][k] = k ? -INFINITY : bvh->nodes[0].hi[ax];
            }
        wn->n = 1;
        wn->child[0] = bvh->nodes[0].first;
        wn->count[0] = (uint8_t)bvh->nodes[0].count;
        bool tris = true;
        for (uint32_t i = 0; i < wn->count[0]; i++)
            tris = tris && bvh->prims[wn->child[0] + i].degree == 3;
        wn->aux[0] = tris ? 0 : PH_WIDE_NO_BLOCK;
        next_block = tris ? (wn->count[0] + PH_WIDE_LANES - 1) / PH_WIDE_LANES : 0;
    } else {
        uint32_t (*work)[2] = ph__alloc_array(a, cap, sizeof *work);
        if (!work)
            goto oom;
        size_t wp = 0;
        work[wp][0] = 0;
        work[wp][1] = 0;
        wp++;
        while (wp) {
            wp--;
            const uint32_t b = work[wp][0], w = work[wp][1];
            collapse_node(bvh, b, w, &next_wide, work, &wp, &next_block);
        }
        ph__free(a, work, cap * sizeof *work);
    }
    bvh->wide_count = next_wide;
    if (next_wide < cap) {
        /* The bound above is loose (a wide node takes up to 7 binary ones). */
        ph_wide_node *shrunk = ph__realloc_array(a, bvh->wide, cap, next_wide, sizeof *bvh->wide);
        if (shrunk) {
            bvh->wide = shrunk;
            bvh->wide_capacity = next_wide;
        }
    }
    bvh->blocks = ph__alloc_array(a, next_block ? next_block : 1, sizeof *bvh->blocks);
    if (!bvh->blocks)
        goto oom;
    bvh->block_count = next_block ? next_block : 1;
    memset(bvh->blocks, 0, sizeof *bvh->blocks);
    fill_blocks(bvh);
    bvh->wide_trace = ph__wide_trace_scalar;
    bvh->kernel_name = "scalar";
    if (!env_forces_scalar() && !ph__bvh_select_kernel(bvh, "avx512"))
        ph__bvh_select_kernel(bvh, "avx2");
    return PH_OK;
oom:
    ph__bvh_free_wide(bvh, a);
    return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory building the wide BVH");
}

/* ------------------------------------------------------------ scalar reference */

/* The slab test of bvh.c on child k of a wide node. */
static inline bool slab_lane(const ph_bvh_ray *br, const ph_wide_node *wn, uint32_t k, float tmin,
                             float tmax, float *tnear)
{
    float tn = tmin, tf = INFINITY;
    for (int a = 0; a < 3; a++) {
        const bool neg = signbit(br->inv[a]);
        float t0 = ((neg ? wn->hi[a][k] : wn->lo[a][k]) - br->org[a]) * br->inv[a];
        float t1 = ((neg ? wn->lo[a][k] : wn->hi[a][k]) - br->org[a]) * br->inv[a];
        /* t0 - |t0| slack and t1 + |t1| slack, written as products so that the
         * +-inf of an axis the ray is parallel to (slack 0) stays +-inf instead
         * of becoming inf * 0 = NaN, which the comparisons would ignore and the
         * axis would then never cull. */
        t0 *= 1.0f - copysignf(br->slack[a], t0);
        t1 *= 1.0f + copysignf(br->slack[a], t1);
        tn = t0 > tn ? t0 : tn;
        tf = t1 < tf ? t1 : tf;
    }
    tf *= PH_SLAB_FAR_SCALE;
    tf = tmax < tf ? tmax : tf;
    *tnear = tn;
    return tn <= tf;
}

typedef struct wide_item {
    uint32_t ref;   /* inner: wide node; leaf: (wide node << 3 | child) with the top bit */
    float    tnear;
} wide_item;

#define WIDE_LEAF_BIT 0x80000000u

bool ph__wide_trace_scalar(const ph_bvh *bvh, const ph_rs_ray *rs0, const ph_bvh_ray *br,
                           ph_fill_rule rule, int any, ph_bvh_hit *hit, ph_trace_stats *stats)
{
    ph_rs_ray rs = *rs0;
    const ph_wide_node *wide = bvh->wide;
    uint64_t visited = 0, boxes = 1, tested = 0;
    bool found = false;
    ph_bvh_hit best;
    wide_item stack[PH_WIDE_STACK_SIZE];
    size_t sp = 0;
    float tn;
    const float cull_tmin = rs.tmin - fabsf(rs.tmin) * PH_BVH_CULL_SLACK;
    float cull_tmax = rs.tmax + fabsf(rs.tmax) * PH_BVH_CULL_SLACK;
    if (!ph__bvh_slab_root(bvh, br, cull_tmin, cull_tmax, &tn))
        goto done;
    stack[sp].ref = 0;
    stack[sp].tnear = tn;
    sp++;
    while (sp) {
        const wide_item it = stack[--sp];
        if (!(it.tnear <= cull_tmax))
            continue;
        visited++;
        if (it.ref & WIDE_LEAF_BIT) {
            const ph_wide_node *wn = &wide[(it.ref & ~WIDE_LEAF_BIT) >> 3];
            const uint32_t k = it.ref & 7u, first = wn->child[k], end = first + wn->count[k];
            for (uint32_t p = first; p < end; p++) {
                ph_bvh_hit h;
                tested++;
                if (!ph__bvh_leaf_test(bvh, &rs, p, rule, &h))
                    continue;
                if (any) {
                    best = h;
                    found = true;
                    goto done;
                }
                if (!found || ph__bvh_hit_before(bvh, &h, &best)) {
                    best = h;
                    found = true;
                    rs.tmax = h.t;
                    cull_tmax = h.t + fabsf(h.t) * PH_BVH_CULL_SLACK;
                }
            }
            continue;
        }
        const ph_wide_node *wn = &wide[it.ref];
        wide_item kids[PH_WIDE];
        uint32_t m = 0;
        boxes += wn->n;
        for (uint32_t k = 0; k < wn->n; k++) {
            float t;
            if (!slab_lane(br, wn, k, cull_tmin, cull_tmax, &t))
                continue;
            kids[m].ref = wn->count[k] ? (WIDE_LEAF_BIT | it.ref << 3 | k) : wn->child[k];
            kids[m].tnear = t;
            /* Insertion sort, farthest first, so the nearest is pushed last. */
            uint32_t j = m++;
            while (j > 0 && kids[j - 1].tnear < t) {
                kids[j] = kids[j - 1];
                j--;
            }
            kids[j].ref = wn->count[k] ? (WIDE_LEAF_BIT | it.ref << 3 | k) : wn->child[k];
            kids[j].tnear = t;
        }
        for (uint32_t j = 0; j < m; j++)
            stack[sp++] = kids[j];
    }
done:
    if (stats) {
        stats->rays++;
        stats->nodes_visited += visited;
        stats->boxes_tested += boxes;
        stats->primitives_tested += tested;
    }
    if (found && hit)
        *hit = best;
    return found;
}
