/*
 * bvh.c - the binary bounding volume hierarchy over polygon faces that the
 * wide tree (bvh_wide.c) is collapsed from, and the queries' entry points.
 *
 * Build: the binned surface area heuristic of Wald, "On fast Construction of
 * SAH-based Bounding Volume Hierarchies" (IEEE Symposium on Interactive Ray
 * Tracing, 2007): primitive centroids are binned into K equal intervals of the
 * node's centroid bounds per axis, the SAH cost of the K-1 planes between bins
 * is evaluated from prefix and suffix sweeps over the bins, and the cheapest
 * plane splits the node unless a leaf is cheaper (MacDonald & Booth 1990's cost
 * model). Subtrees are built in parallel with OpenMP tasks. Node slots are
 * assigned deterministically (a subtree of m primitives owns 2m - 2 slots for
 * its descendants), so the tree is the same for any number of threads; a final
 * pass compacts it in depth-first order. Each primitive's build record (box and
 * centroid, 48 bytes) is partitioned together with the index permutation, so
 * a node's binning reads one contiguous run; the bins hold their boxes and the
 * partition gathers the children's centroid bounds, so no node needs a pass
 * of its own over its primitives to find its bounds.
 *
 * Traversal (bvh_wide.c, bvh_wide_simd.h) runs on the wide tree. The ray-box
 * slab test is made conservative as in
 * Ize, "Robust BVH Ray Traversal" (JCGT 2(2), 2013): the exit distance is
 * scaled by 1 + 2 gamma(3), which bounds the rounding of the slab arithmetic,
 * so a box never culls a ray that really meets it. The leaf test decides on
 * rounded ray-space coordinates, though, and may accept a ray that misses the
 * exact face by a few ulps of |p - org| (and of |p|); a box must not cull those
 * either, or a ray through a shared edge on a box boundary could escape. So
 * the boxes are padded at build by a few ulps of their coordinates, and each
 * slab distance t is widened by PH_BVH_PROJ_SLACK t |d| / |d_axis|, which is
 * the parameter shift of a box grown by that error at distance t. Likewise
 * the leaf's t carries rounding, so boxes are culled against the best hit only
 * beyond a small relative slack: the closest hit is the exact minimum over the
 * faces, ties broken by (mesh, face), whatever the tree. Leaves run the shared
 * watertight ray-space kernel (geom/ray_space.h) on triangles, quads and n-gons
 * natively.
 */
#include "accel/bvh.h"

#include "core/internal.h"
#include "geom/internal.h"

#include <math.h>
#include <string.h>
#if defined(__SSE2__)
#  include <emmintrin.h>
#endif

/* The traversal loops inline the leaf kernel, whose size puts it just past
 * the compiler's own inlining limits. */
#if defined(__GNUC__)
#  define PH_FLATTEN __attribute__((flatten))
#else
#  define PH_FLATTEN
#endif

#if defined(PH_HAVE_OPENMP)
#  include <omp.h>
#  define PH_OMP(x) _Pragma(#x)
#else
#  define PH_OMP(x)
#endif


/* ---------------------------------------------------------------- build */

/* Bounds of a set of primitives: their boxes' union and their centroids'
 * bounds, 4 floats a row (the 4th unused) so that the loops over them become
 * vector min/max instructions. */
typedef struct bvh_bounds {
    _Alignas(16) float lo[4];
    float hi[4], clo[4], chi[4];
} bvh_bounds;

typedef struct bvh_bin {
    bvh_bounds b;
    uint32_t   count;
} bvh_bin;

/* Floats of a primitive's build record: lo xyz 0, hi xyz 0, centre xyz 0. */
#define PH_BVH_REC 12

typedef struct build_ctx {
    float       *rec;   /* PH_BVH_REC floats per primitive, partitioned in place with idx, so
                         * that every pass over a node reads one contiguous run */
    uint32_t    *idx;   /* permutation of primitives, partitioned in place */
    ph_bvh_node *nodes; /* 2n - 1 slots */
    int          bins;
    bool         all_axes;
} build_ctx;

static void box_empty(float lo[3], float hi[3])
{
    for (int a = 0; a < 3; a++) {
        lo[a] = INFINITY;
        hi[a] = -INFINITY;
    }
}

static void box_grow(float lo[3], float hi[3], const float *plo, const float *phi)
{
    for (int a = 0; a < 3; a++) {
        lo[a] = plo[a] < lo[a] ? plo[a] : lo[a];
        hi[a] = phi[a] > hi[a] ? phi[a] : hi[a];
    }
}

static void bounds_empty(bvh_bounds *b)
{
    for (int a = 0; a < 4; a++) {
        b->lo[a] = b->clo[a] = INFINITY;
        b->hi[a] = b->chi[a] = -INFINITY;
    }
}

#if defined(__SSE2__)
/* _mm_min_ps(x, y) is x < y ? x : y lane by lane, the scalar loops' own
 * expression, so both give the same bounds. */
static inline void bounds_add(bvh_bounds *b, const float *pb, const float *pc)
{
    const __m128 c = _mm_loadu_ps(pc);
    _mm_store_ps(b->lo, _mm_min_ps(_mm_loadu_ps(pb), _mm_load_ps(b->lo)));
    _mm_store_ps(b->hi, _mm_max_ps(_mm_loadu_ps(pb + 4), _mm_load_ps(b->hi)));
    _mm_store_ps(b->clo, _mm_min_ps(c, _mm_load_ps(b->clo)));
    _mm_store_ps(b->chi, _mm_max_ps(c, _mm_load_ps(b->chi)));
}

#else
/* Grows b by one primitive (box pb, centroid pc). */
static inline void bounds_add(bvh_bounds *b, const float *pb, const float *pc)
{
    for (int a = 0; a < 4; a++) {
        b->lo[a] = pb[a] < b->lo[a] ? pb[a] : b->lo[a];
        b->hi[a] = pb[4 + a] > b->hi[a] ? pb[4 + a] : b->hi[a];
        b->clo[a] = pc[a] < b->clo[a] ? pc[a] : b->clo[a];
        b->chi[a] = pc[a] > b->chi[a] ? pc[a] : b->chi[a];
    }
}

#endif

/* The box rows only (lo, hi): what binning and the sweeps need; children's
 * centroid bounds come from the partition. */
static inline void box_add(bvh_bounds *b, const float *pb)
{
#if defined(__SSE2__)
    _mm_store_ps(b->lo, _mm_min_ps(_mm_loadu_ps(pb), _mm_load_ps(b->lo)));
    _mm_store_ps(b->hi, _mm_max_ps(_mm_loadu_ps(pb + 4), _mm_load_ps(b->hi)));
#else
    for (int a = 0; a < 4; a++) {
        b->lo[a] = pb[a] < b->lo[a] ? pb[a] : b->lo[a];
        b->hi[a] = pb[4 + a] > b->hi[a] ? pb[4 + a] : b->hi[a];
    }
#endif
}

static inline void point_add(bvh_bounds *b, const float *p)
{
#if defined(__SSE2__)
    const __m128 v = _mm_loadu_ps(p);
    _mm_store_ps(b->lo, _mm_min_ps(v, _mm_load_ps(b->lo)));
    _mm_store_ps(b->hi, _mm_max_ps(v, _mm_load_ps(b->hi)));
#else
    for (int a = 0; a < 4; a++) {
        b->lo[a] = p[a] < b->lo[a] ? p[a] : b->lo[a];
        b->hi[a] = p[a] > b->hi[a] ? p[a] : b->hi[a];
    }
#endif
}

static inline void box_union(bvh_bounds *b, const bvh_bounds *o)
{
    box_add(b, o->lo);
}

static bvh_bounds bounds_of(const build_ctx *c, uint32_t begin, uint32_t end)
{
    bvh_bounds b;
    bounds_empty(&b);
    for (uint32_t i = begin; i < end; i++) {
        const float *r = c->rec + PH_BVH_REC * (size_t)i;
        bounds_add(&b, r, r + 8);
    }
    return b;
}

/* Half the surface area (the SAH needs only ratios). */
static double box_half_area(const float lo[3], const float hi[3])
{
    const double dx = (double)hi[0] - lo[0], dy = (double)hi[1] - lo[1], dz = (double)hi[2] - lo[2];
    if (!(dx >= 0.0 && dy >= 0.0 && dz >= 0.0))
        return 0.0;
    return dx * dy + dy * dz + dz * dx;
}

/* The SAH's intersection cost of n primitives: leaves are tested a block of
 * PH_WIDE_LANES primitives at a time, so 1..4 primitives cost one test (the
 * cost model of triangle blocks, as in Embree's BVH builders). */
static inline double leaf_blocks(uint32_t n)
{
    return (double)((n + PH_WIDE_LANES - 1) / PH_WIDE_LANES);
}

/* The bin of a centroid coordinate. Binning and partitioning both call this,
 * so they agree on every primitive. */
static inline int bin_of(float c, float lo, float scale, int k)
{
    const float f = (c - lo) * scale;
    /* Compare before converting: a denormal extent makes scale (and f) inf,
     * and converting inf or NaN to int is undefined (a fuzzed STL did it). */
    return f > 0.0f ? (f < (float)k ? (int)f : k - 1) : 0;
}

typedef bvh_bin bvh_bin_set[3][PH_BVH_BINS_MAX];

/* Bins primitives [begin, end) into `bins` (already emptied). */
static void bin_range(const build_ctx *c, uint32_t begin, uint32_t end, const bvh_bounds *nb,
                      const float scale[3], const bool use[3], bvh_bin_set bins)
{
    const int k = c->bins;
#if defined(__SSE2__)
    if (use[0] && use[1] && use[2]) {
        /* The three bin indices at once: the operations of bin_of, lane by
         * lane (a NaN or negative f truncates to a value that max clamps to
         * 0, as bin_of's f > 0 test does). */
        const __m128 vlo = _mm_loadu_ps(nb->clo);
        const __m128 vscale = _mm_setr_ps(scale[0], scale[1], scale[2], 0.0f);
        const __m128i vk = _mm_set1_epi32(k - 1), vzero = _mm_setzero_si128();
        for (uint32_t i = begin; i < end; i++) {
            const float *pb = c->rec + PH_BVH_REC * (size_t)i;
            const float *pc = pb + 8;
            __m128i bi = _mm_cvttps_epi32(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(pc), vlo), vscale));
            /* SSE2 has no 32-bit integer min/max: compare and select. */
            bi = _mm_and_si128(bi, _mm_cmpgt_epi32(bi, vzero));
            const __m128i over = _mm_cmpgt_epi32(bi, vk);
            bi = _mm_or_si128(_mm_andnot_si128(over, bi), _mm_and_si128(over, vk));
            _Alignas(16) int32_t b3[4];
            _mm_store_si128((__m128i *)(void *)b3, bi);
            for (int a = 0; a < 3; a++) {
                bvh_bin *bn = &bins[a][b3[a]];
                box_add(&bn->b, pb);
                bn->count++;
            }
        }
        return;
    }
#endif
    for (uint32_t i = begin; i < end; i++) {
        const float *pb = c->rec + PH_BVH_REC * (size_t)i;
        const float *pc = pb + 8;
        for (int a = 0; a < 3; a++) {
            if (!use[a])
                continue;
            bvh_bin *bn = &bins[a][bin_of(pc[a], nb->clo[a], scale[a], k)];
            box_add(&bn->b, pb);
            bn->count++;
        }
    }
}

static void bins_empty(bvh_bin_set bins, int k)
{
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < k; b++) {
            bounds_empty(&bins[a][b].b);
            bins[a][b].count = 0;
        }
}

/* The cheapest binned SAH plane: axis and last bin of the left side, and the
 * boxes of both sides (their centroid bounds come from the partition).
 * Returns false when no plane separates the centroids. *cost is sum(area *
 * count). One pass over the primitives fills the bins of all axes; near the
 * root, where a node holds most of the primitives, the pass is split over
 * PH_BVH_PAR_BIN_TASKS tasks whose bins are merged after (unions and sums do
 * not depend on the order, so the bins are the same). */
static bool sah_split(const build_ctx *c, uint32_t begin, uint32_t end, const bvh_bounds *nb,
                      int *axis_out, int *bin_out, double *cost_out, bvh_bounds *left, bvh_bounds *right)
{
    const int k = c->bins;
    bvh_bin bins[3][PH_BVH_BINS_MAX];
    float scale[3];
    bool use[3];
    int widest = 0;
    for (int a = 0; a < 3; a++) {
        const float ext = nb->chi[a] - nb->clo[a];
        use[a] = ext > 0.0f && isfinite(ext);
        scale[a] = use[a] ? (float)k / ext : 0.0f;
        if (ext > nb->chi[widest] - nb->clo[widest])
            widest = a;
    }
    if (!c->all_axes)
        for (int a = 0; a < 3; a++)
            use[a] = use[a] && a == widest;
    bins_empty(bins, k);
#if defined(PH_HAVE_OPENMP)
    if (end - begin >= PH_BVH_PAR_BIN_MIN && omp_in_parallel() && omp_get_num_threads() > 1) {
        bvh_bin_set part[PH_BVH_PAR_BIN_TASKS];
        const uint32_t n = end - begin, step = (n + PH_BVH_PAR_BIN_TASKS - 1) / PH_BVH_PAR_BIN_TASKS;
        for (int t = 0; t < PH_BVH_PAR_BIN_TASKS; t++) {
            const uint32_t b0 = begin + (uint32_t)t * step;
            const uint32_t b1 = b0 + step < end ? b0 + step : end;
            bvh_bin (*pt)[PH_BVH_BINS_MAX] = part[t];
            PH_OMP(omp task default(none) firstprivate(c, b0, b1, nb, pt, k) shared(scale, use))
            {
                bins_empty(pt, k);
                if (b0 < b1)
                    bin_range(c, b0, b1, nb, scale, use, pt);
            }
        }
        PH_OMP(omp taskwait)
        for (int t = 0; t < PH_BVH_PAR_BIN_TASKS; t++)
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < k; b++) {
                    box_union(&bins[a][b].b, &part[t][a][b].b);
                    bins[a][b].count += part[t][a][b].count;
                }
    } else
#endif
        bin_range(c, begin, end, nb, scale, use, bins);
    bool found = false;
    double best = INFINITY;
    for (int a = 0; a < 3; a++) {
        if (!use[a])
            continue;
        /* Suffix sweep first, storing right-side bounds and costs; then the
         * prefix sweep. */
        bvh_bounds right_b[PH_BVH_BINS_MAX];
        double right_cost[PH_BVH_BINS_MAX];
        uint32_t right_count[PH_BVH_BINS_MAX];
        bvh_bounds acc;
        bounds_empty(&acc);
        uint32_t n = 0;
        /* An empty bin changes neither the box nor the count, so its cost is
         * its neighbour's (small nodes leave most bins empty). */
        double cost_here = 0.0;
        for (int b = k - 1; b > 0; b--) {
            if (bins[a][b].count) {
                box_union(&acc, &bins[a][b].b);
                n += bins[a][b].count;
                cost_here = box_half_area(acc.lo, acc.hi) * leaf_blocks(n);
            }
            right_b[b] = acc;
            right_cost[b] = cost_here;
            right_count[b] = n;
        }
        bounds_empty(&acc);
        n = 0;
        double left_cost = 0.0;
        for (int b = 0; b < k - 1; b++) {
            if (bins[a][b].count) {
                box_union(&acc, &bins[a][b].b);
                n += bins[a][b].count;
                left_cost = box_half_area(acc.lo, acc.hi) * leaf_blocks(n);
            }
            if (n == 0 || right_count[b + 1] == 0)
                continue;
            const double cost = left_cost + right_cost[b + 1];
            if (cost < best) {
                best = cost;
                *axis_out = a;
                *bin_out = b;
                *left = acc;
                *right = right_b[b + 1];
                found = true;
            }
        }
    }
    *cost_out = best;
    return found;
}

static void make_leaf(ph_bvh_node *nd, uint32_t begin, uint32_t end)
{
    nd->first = begin;
    nd->count = end - begin;
}

/* Builds the subtree of prims idx[begin .. end), whose bounds are *nb. */
static void build_node(const build_ctx *c, uint32_t node, uint32_t begin, uint32_t end,
                       uint32_t free_base, uint32_t depth, bvh_bounds nb)
{
    ph_bvh_node *nd = &c->nodes[node];
    memcpy(nd->lo, nb.lo, sizeof nd->lo);
    memcpy(nd->hi, nb.hi, sizeof nd->hi);
    const uint32_t n = end - begin;
    if (n <= PH_BVH_MIN_LEAF_SIZE) {
        make_leaf(nd, begin, end);
        return;
    }
    uint32_t mid;
    int axis = 0, bin = 0;
    double cost = 0.0;
    bvh_bounds lb, rb;
    if (depth < PH_BVH_SAH_DEPTH_LIMIT && sah_split(c, begin, end, &nb, &axis, &bin, &cost, &lb, &rb)) {
        const double area = box_half_area(nb.lo, nb.hi);
        const double split_cost = area > 0.0
            ? PH_BVH_TRAVERSAL_COST + PH_BVH_INTERSECT_COST * cost / area
            : INFINITY;
        if (n <= 4 && !(split_cost < PH_BVH_INTERSECT_COST * leaf_blocks(n))) {
            make_leaf(nd, begin, end);
            return;
        }
        const float ext = nb.chi[axis] - nb.clo[axis];
        const float scale = (float)c->bins / ext;
        uint32_t i = begin, j = end;
        bvh_bounds lc, rc; /* the sides' centroid bounds (their clo, chi rows) */
        bounds_empty(&lc);
        bounds_empty(&rc);
        while (i < j) {
            float *ri = c->rec + PH_BVH_REC * (size_t)i;
            if (bin_of(ri[8 + axis], nb.clo[axis], scale, c->bins) <= bin) {
                point_add(&lc, ri + 8);
                i++;
            } else {
                j--;
                point_add(&rc, ri + 8);
                float *rj = c->rec + PH_BVH_REC * (size_t)j, tmp_rec[PH_BVH_REC];
                memcpy(tmp_rec, ri, sizeof tmp_rec);
                memcpy(ri, rj, sizeof tmp_rec);
                memcpy(rj, tmp_rec, sizeof tmp_rec);
                const uint32_t t = c->idx[i];
                c->idx[i] = c->idx[j];
                c->idx[j] = t;
            }
        }
        mid = i;
        memcpy(lb.clo, lc.lo, sizeof lb.clo);
        memcpy(lb.chi, lc.hi, sizeof lb.chi);
        memcpy(rb.clo, rc.lo, sizeof rb.clo);
        memcpy(rb.chi, rc.hi, sizeof rb.chi);
    } else {
        /* All centroids coincide (or the tree is pathologically deep): a leaf
         * if small enough, else halve the range, which bounds the depth. */
        if (n <= PH_BVH_MAX_LEAF_SIZE) {
            make_leaf(nd, begin, end);
            return;
        }
        mid = begin + n / 2;
        lb = bounds_of(c, begin, mid);
        rb = bounds_of(c, mid, end);
    }
    const uint32_t left = free_base, right = free_base + 1;
    const uint32_t nl = mid - begin;
    nd->first = left;
    nd->count = 0;
    /* The left subtree's descendants take 2 nl - 2 slots after the pair. */
    const uint32_t left_base = free_base + 2, right_base = free_base + 2 * nl;
    if (n >= PH_BVH_TASK_MIN_PRIMS) {
        PH_OMP(omp task default(none) firstprivate(c, left, begin, mid, left_base, depth, lb))
        build_node(c, left, begin, mid, left_base, depth + 1, lb);
        build_node(c, right, mid, end, right_base, depth + 1, rb);
        PH_OMP(omp taskwait)
    } else {
        build_node(c, left, begin, mid, left_base, depth + 1, lb);
        build_node(c, right, mid, end, right_base, depth + 1, rb);
    }
}

/* Walks the sparse tree: counts nodes, leaves, depth and SAH cost, and when
 * `out` is set writes the compact depth-first copy (children stay adjacent). */
static size_t compact(const ph_bvh_node *tmp, ph_bvh_node *out, size_t *leaves, size_t *max_depth,
                      double *sah)
{
    typedef struct { uint32_t src, dst, depth; } item;
    item stack[PH_BVH_STACK_SIZE * 2];
    size_t sp = 0, next = 1, leaf_count = 0, depth_max = 0;
    double cost = 0.0;
    const double root_area = box_half_area(tmp[0].lo, tmp[0].hi);
    stack[sp++] = (item){ 0, 0, 0 };
    while (sp) {
        const item it = stack[--sp];
        const ph_bvh_node *s = &tmp[it.src];
        const double area = box_half_area(s->lo, s->hi);
        if (it.depth > depth_max)
            depth_max = it.depth;
        if (out)
            out[it.dst] = *s;
        if (s->count) {
            leaf_count++;
            cost += PH_BVH_INTERSECT_COST * leaf_blocks(s->count) * area;
            continue;
        }
        cost += PH_BVH_TRAVERSAL_COST * area;
        const uint32_t pair = (uint32_t)next;
        next += 2;
        if (out)
            out[it.dst].first = pair;
        /* Right pushed first so the left subtree is laid out next. */
        stack[sp++] = (item){ s->first + 1, pair + 1, it.depth + 1 };
        stack[sp++] = (item){ s->first, pair, it.depth + 1 };
    }
    *leaves = leaf_count;
    *max_depth = depth_max;
    *sah = root_area > 0.0 ? cost / root_area : 0.0;
    return next;
}

void ph__bvh_free(ph_bvh *bvh, const ph_allocator *a)
{
    if (!bvh)
        return;
    if (bvh->nodes)
        ph__free(a, bvh->nodes, bvh->node_count * sizeof *bvh->nodes);
    if (bvh->prims_mem)
        ph__free(a, bvh->prims_mem, bvh->prims_bytes);
    ph__bvh_free_wide(bvh, a);
    memset(bvh, 0, sizeof *bvh);
}

ph_status ph__bvh_build(ph_bvh *out, const ph_bvh_source *src, size_t n,
                        const ph_bvh_params *params, const ph_allocator *a, ph_error *err)
{
    memset(out, 0, sizeof *out);
    if (n == 0)
        return PH_OK;
    if (n > UINT32_MAX / 2)
        return ph__error_set(err, PH_ERROR_LIMIT, "%zu primitives exceed the BVH limit of %u", n,
                             (unsigned)(UINT32_MAX / 2));
    size_t corners = 0;
    for (size_t i = 0; i < n; i++)
        corners += src[i].degree;
    if (corners >= UINT32_MAX)
        return ph__error_set(err, PH_ERROR_LIMIT, "%zu corners exceed the BVH limit", corners);
    if (n > PH_WIDE_INDEX_MASK)
        return ph__error_set(err, PH_ERROR_LIMIT, "%zu primitives exceed the wide BVH limit of %u", n,
                             (unsigned)PH_WIDE_INDEX_MASK);

    const size_t tmp_nodes = 2 * n - 1;
    float *rec = ph__alloc_array(a, n, PH_BVH_REC * sizeof(float));
    uint32_t *idx = ph__alloc_array(a, n, sizeof(uint32_t));
    ph_bvh_node *tmp = ph__alloc_array(a, tmp_nodes, sizeof(ph_bvh_node));
    if (!rec || !idx || !tmp)
        goto oom;

    for (size_t i = 0; i < n; i++) {
        float lo[3], hi[3];
        box_empty(lo, hi);
        for (uint32_t j = 0; j < src[i].degree; j++) {
            const float *p = src[i].pos + 3 * (size_t)src[i].idx[j];
            box_grow(lo, hi, p, p);
        }
        float *r = rec + PH_BVH_REC * i;
        memcpy(r, lo, sizeof lo);
        r[3] = 0.0f;
        memcpy(r + 4, hi, sizeof hi);
        r[7] = 0.0f;
        for (int k = 0; k < 3; k++)
            r[8 + k] = 0.5f * lo[k] + 0.5f * hi[k];
        r[11] = 0.0f;
        idx[i] = (uint32_t)i;
    }

    build_ctx ctx;
    ctx.rec = rec;
    ctx.idx = idx;
    ctx.nodes = tmp;
    switch (params ? params->quality : PH_BUILD_QUALITY_DEFAULT) {
    case PH_BUILD_QUALITY_FAST: ctx.bins = PH_BVH_BINS_FAST; ctx.all_axes = false; break;
    case PH_BUILD_QUALITY_HIGH: ctx.bins = PH_BVH_BINS_HIGH; ctx.all_axes = true; break;
    default: ctx.bins = PH_BVH_BINS_DEFAULT; ctx.all_axes = true; break;
    }
    const bvh_bounds root = bounds_of(&ctx, 0, (uint32_t)n);
#if defined(PH_HAVE_OPENMP)
    {
        const int threads = params && params->thread_count > 0 ? params->thread_count
                                                               : omp_get_max_threads();
        const build_ctx *cp = &ctx;
        const uint32_t count = (uint32_t)n;
        PH_OMP(omp parallel num_threads(threads) default(none) shared(cp, count, root) if(count >= PH_BVH_TASK_MIN_PRIMS))
        {
            PH_OMP(omp single)
            build_node(cp, 0, 0, count, 1, 0, root);
        }
    }
#else
    build_node(&ctx, 0, 0, (uint32_t)n, 1, 0, root);
#endif

    size_t leaves, depth;
    double sah;
    const size_t node_count = compact(tmp, NULL, &leaves, &depth, &sah);
    out->nodes = ph__alloc_array(a, node_count, sizeof(ph_bvh_node));
    out->prims = ph__bvh_alloc_aligned(a, n, sizeof(ph_bvh_prim), &out->prims_mem, &out->prims_bytes);
    out->node_count = node_count;
    out->prim_count = n;
    if (!out->nodes || !out->prims)
        goto oom;
    compact(tmp, out->nodes, &leaves, &depth, &sah);
    for (size_t i = 0; i < node_count; i++) {
        ph_bvh_node *nd = &out->nodes[i];
        float m = 0.0f;
        for (int k = 0; k < 3; k++)
            m = fmaxf(m, fmaxf(fabsf(nd->lo[k]), fabsf(nd->hi[k])));
        const float pad = m * PH_BVH_BOX_PAD_REL;
        for (int k = 0; k < 3; k++) {
            nd->lo[k] -= pad;
            nd->hi[k] += pad;
        }
    }
    memcpy(out->root_lo, out->nodes[0].lo, sizeof out->root_lo);
    memcpy(out->root_hi, out->nodes[0].hi, sizeof out->root_hi);
    out->leaf_count = leaves;
    out->max_depth = depth;
    out->sah_cost = sah;

    for (size_t i = 0; i < n; i++) {
        const ph_bvh_source *s = &src[idx[i]];
        ph_bvh_prim *p = &out->prims[i];
        p->vstart = UINT32_MAX; /* set by the wide build for primitives outside blocks */
        p->degree = s->degree;
        p->mesh_id = s->mesh_id;
        p->face_id = s->face_id;
        memcpy(p->ng, s->ng, sizeof p->ng);
        p->pad = 0;
    }
    ph__free(a, rec, n * PH_BVH_REC * sizeof(float));
    ph__free(a, tmp, tmp_nodes * sizeof(ph_bvh_node));
    {
        const ph_status st = ph__bvh_build_wide(out, src, idx, a, err);
        ph__free(a, idx, n * sizeof(uint32_t));
        if (st != PH_OK)
            ph__bvh_free(out, a);
        return st;
    }

oom:
    ph__free(a, rec, n * PH_BVH_REC * sizeof(float));
    ph__free(a, idx, n * sizeof(uint32_t));
    ph__free(a, tmp, tmp_nodes * sizeof(ph_bvh_node));
    ph__bvh_free(out, a);
    return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory building the BVH (%zu faces)", n);
}

/* ------------------------------------------------------------ traversal */

void ph__bvh_ray_setup(const ph_ray *ray, ph_bvh_ray *br)
{
    const float d[3] = { ray->dir.x, ray->dir.y, ray->dir.z };
    br->org[0] = ray->org.x;
    br->org[1] = ray->org.y;
    br->org[2] = ray->org.z;
    /* The callers pass finite directions, so plain comparisons (inlined, where
     * fmaxf is a library call) give fmaxf's value. */
    const float ax = fabsf(d[0]), ay = fabsf(d[1]), az = fabsf(d[2]);
    const float axy = ax > ay ? ax : ay;
    const float dmax = axy > az ? axy : az;
    for (int a = 0; a < 3; a++) {
        br->inv[a] = 1.0f / d[a]; /* +-0 gives +-inf, which the slab test expects */
        /* A ray parallel to a slab projects that axis exactly up to the one
         * subtraction that the box padding covers: no widening there. */
        br->slack[a] = d[a] != 0.0f ? PH_BVH_PROJ_SLACK * dmax * fabsf(br->inv[a]) : 0.0f;
    }
    /* The SIMD kernels' folded slab test. With tmin >= 0 only distances >= 0
     * matter (a negative entry is clamped to tmin, a negative exit culls), and
     * for t >= 0 the widened entry t - |t| s is t (1 - s), the widened exit
     * t (1 + s) times the far-side rounding bound. (plane - org) * inv_near is
     * below t (1 - s) as long as the extra factor 1 - PH_BVH_FOLD_MARGIN
     * exceeds the 4 roundings of the product and the factor; negative
     * distances stay negative as long as s < 1. So the fold is taken only for
     * s <= PH_BVH_FOLD_MAX_SLACK; other rays (directions within 2^-21 of an
     * axis plane, but not in it) take the unfolded test of the scalar kernel. */
    br->folded = true;
    for (int a = 0; a < 3; a++) {
        const float s = br->slack[a];
        br->folded = br->folded && s <= PH_BVH_FOLD_MAX_SLACK;
        br->inv_near[a] = br->inv[a] * ((1.0f - s) * (1.0f - PH_BVH_FOLD_MARGIN));
        br->inv_far[a] = br->inv[a] * ((1.0f + s) * (1.0f + PH_BVH_FOLD_MARGIN) * PH_SLAB_FAR_SCALE);
        br->near_row[a] = 2 * a + (signbit(br->inv[a]) ? 1 : 0);
    }
}

bool ph__bvh_ray_prepare_ref(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br)
{
    if (!(ray->tmin <= ray->tmax)) /* also a NaN bound */
        return false;
    if (!ph__rs_setup(ray, rs))
        return false;
    ph__bvh_ray_setup(ray, br);
    return true;
}

#if defined(__SSE2__)
/* The axes (kx, ky) of ph__rs_setup for each dominant axis kz and the sign of
 * dir[kz] (negative: swapped, which keeps the handedness). */
static const uint8_t rs_axes[3][2][2] = { { { 1, 2 }, { 2, 1 } }, { { 2, 0 }, { 0, 2 } }, { { 0, 1 }, { 1, 0 } } };

bool ph__bvh_ray_prepare(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br)
{
    if (!(ray->tmin <= ray->tmax))
        return false;
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 o = _mm_setr_ps(ray->org.x, ray->org.y, ray->org.z, 0.0f);
    const __m128 d = _mm_setr_ps(ray->dir.x, ray->dir.y, ray->dir.z, 1.0f);
    const __m128 ad = _mm_and_ps(d, abs_mask);
    const __m128 lim = _mm_set1_ps(PH_COORD_LIMIT);
    /* ph__rs_setup's range: every |org| and |dir| component at most the
     * limit (NaN fails), the dominant |dir| component at least its inverse. */
    if (_mm_movemask_ps(_mm_and_ps(_mm_cmple_ps(_mm_and_ps(o, abs_mask), lim), _mm_cmple_ps(ad, lim))) != 0xF)
        return false;
    float adv[4], dv[4];
    _mm_storeu_ps(adv, ad);
    _mm_storeu_ps(dv, d);
    int kz = adv[1] > adv[0] ? 1 : 0;
    kz = adv[2] > adv[kz] ? 2 : kz;
    const float dmax = adv[kz];
    if (!(dmax >= 1.0f / PH_COORD_LIMIT))
        return false;
    const int neg = dv[kz] < 0.0f;
    const int kx = rs_axes[kz][neg][0], ky = rs_axes[kz][neg][1];
    float q[4];
    _mm_storeu_ps(q, _mm_div_ps(_mm_setr_ps(dv[kx], dv[ky], 1.0f, 1.0f), _mm_set1_ps(dv[kz])));
    rs->org[0] = ray->org.x;
    rs->org[1] = ray->org.y;
    rs->org[2] = ray->org.z;
    rs->dir[0] = dv[0];
    rs->dir[1] = dv[1];
    rs->dir[2] = dv[2];
    rs->kx = kx;
    rs->ky = ky;
    rs->kz = kz;
    rs->sx = q[0];
    rs->sy = q[1];
    rs->sz = q[2];
    rs->tmin = ray->tmin;
    rs->tmax = ray->tmax;
    /* ph__bvh_ray_setup, lane by lane in its order of operations. */
    const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), d);
    const __m128 slack = _mm_and_ps(_mm_mul_ps(_mm_set1_ps(PH_BVH_PROJ_SLACK * dmax), _mm_and_ps(inv, abs_mask)),
                                    _mm_cmpneq_ps(d, _mm_setzero_ps()));
    const __m128 one = _mm_set1_ps(1.0f);
    _mm_storeu_ps(br->org, o);
    _mm_storeu_ps(br->inv, inv);
    _mm_storeu_ps(br->slack, slack);
    _mm_storeu_ps(br->inv_near,
                  _mm_mul_ps(inv, _mm_mul_ps(_mm_sub_ps(one, slack), _mm_set1_ps(1.0f - PH_BVH_FOLD_MARGIN))));
    _mm_storeu_ps(br->inv_far,
                  _mm_mul_ps(inv, _mm_mul_ps(_mm_mul_ps(_mm_add_ps(one, slack), _mm_set1_ps(1.0f + PH_BVH_FOLD_MARGIN)),
                                             _mm_set1_ps(PH_SLAB_FAR_SCALE))));
    br->folded = (_mm_movemask_ps(_mm_cmple_ps(slack, _mm_set1_ps(PH_BVH_FOLD_MAX_SLACK))) & 7) == 7;
    const int sgn = _mm_movemask_ps(inv);
    for (int a = 0; a < 3; a++)
        br->near_row[a] = 2 * a + (sgn >> a & 1);
    return true;
}
#else
bool ph__bvh_ray_prepare(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br)
{
    return ph__bvh_ray_prepare_ref(ray, rs, br);
}
#endif

static inline bool public_hit_before(const ph_hit *a, const ph_hit *b)
{
    if (a->t != b->t)
        return a->t < b->t;
    return a->mesh_id != b->mesh_id ? a->mesh_id < b->mesh_id : a->face_id < b->face_id;
}

void ph__bvh_hit_fill(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_hit *bh, ph_hit *out)
{
    out->t = bh->t;
    out->mesh_id = bh->mesh_id;
    out->face_id = bh->face_id;
    out->winding = (int8_t)(bh->winding > 127 ? 127 : bh->winding < -127 ? -127 : bh->winding);
    out->reserved = 0;
    if ((bh->ref & (PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) == (PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) {
        /* A blocked polygon: its normal and fan weights from its corners, as
         * the commit and a recorded polygon's hit compute them. */
        const uint32_t *blk = ph__poly_block(bvh, (bh->ref & ~(PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) >> 2);
        const uint32_t d = blk[0];
        float v[3 * PH_POLY_MAX_DEGREE];
        ph__poly_corners(blk, d, bh->ref & 3u, v);
        double nd[3];
        float ng[3];
        if (d == 4)
            ph__newell_normal_quad_d(v, nd);
        else
            ph__newell_normal_indexed_d(v, NULL, d, nd);
        ph__bvh_unit_normal(nd, ng);
        out->ng.x = ng[0];
        out->ng.y = ng[1];
        out->ng.z = ng[2];
        ph__bvh_fan_weights(rs, v, d, bh->winding, &out->fan, &out->u, &out->v);
        return;
    }
    if (bh->ref & PH_BVH_HIT_LANE) {
        /* A blocked triangle: its normal from its corners, as the scene's
         * commit computed it from the same floats. */
        const ph_tri_block *blk = &bvh->blocks[(bh->ref & ~PH_BVH_HIT_LANE) >> 2];
        const uint32_t l = bh->ref & 3u;
        float v[9];
        for (int c = 0; c < 3; c++)
            for (int a = 0; a < 3; a++)
                v[3 * c + a] = blk->v[c][a][l];
        double nd[3];
        float ng[3];
        ph__newell_normal_tri_d(v, v + 3, v + 6, nd);
        ph__bvh_unit_normal(nd, ng);
        out->ng.x = ng[0];
        out->ng.y = ng[1];
        out->ng.z = ng[2];
        out->u = bh->u;
        out->v = bh->v;
        out->fan = 0;
        return;
    }
    const ph_bvh_prim *p = &bvh->prims[bh->ref];
    out->ng.x = p->ng[0];
    out->ng.y = p->ng[1];
    out->ng.z = p->ng[2];
    if (p->degree == 3) {
        out->u = bh->u;
        out->v = bh->v;
        out->fan = 0;
    } else {
        ph__bvh_fan_weights(rs, bvh->verts + 3 * (size_t)p->vstart, p->degree, bh->winding,
                            &out->fan, &out->u, &out->v);
    }
}

PH_FLATTEN bool ph__bvh_closest(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                                ph_fill_rule rule, ph_bvh_hit *hit, ph_trace_stats *stats)
{
    if (!bvh->wide_trace) {
        if (stats)
            stats->rays++;
        return false;
    }
    return bvh->wide_trace(bvh, rs, br, rule, 0, hit, stats);
}

PH_FLATTEN bool ph__bvh_any(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                            ph_fill_rule rule, ph_bvh_hit *hit, ph_trace_stats *stats)
{
    if (!bvh->wide_trace) {
        if (stats)
            stats->rays++;
        return false;
    }
    return bvh->wide_trace(bvh, rs, br, rule, 1, hit, stats);
}

typedef struct all_ctx {
    const ph_rs_ray *rs;
    ph_hit          *all;
    size_t           capacity, found;
} all_ctx;

/* Keeps the `capacity` nearest in (t, mesh, face) order; counts them all. */
static bool all_visit(void *user, const ph_bvh *bvh, const ph_bvh_hit *h)
{
    all_ctx *c = user;
    c->found++;
    if (c->capacity == 0)
        return true;
    ph_hit full;
    ph__bvh_hit_fill(bvh, c->rs, h, &full);
    const size_t m = c->found - 1 < c->capacity ? c->found - 1 : c->capacity;
    if (m == c->capacity && !public_hit_before(&full, &c->all[m - 1]))
        return true;
    size_t pos = m < c->capacity ? m : c->capacity - 1;
    while (pos > 0 && public_hit_before(&full, &c->all[pos - 1])) {
        c->all[pos] = c->all[pos - 1];
        pos--;
    }
    c->all[pos] = full;
    return true;
}

size_t ph__bvh_all(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                   ph_fill_rule rule, ph_hit *hits, size_t capacity)
{
    all_ctx c = { rs, hits, capacity, 0 };
    ph__bvh_visit(bvh, rs, br, rule, all_visit, &c);
    return c.found;
}

void ph__bvh_fan_weights(const ph_rs_ray *rs, const float *verts, size_t n, int winding,
                         uint16_t *fan, float *u, float *v)
{
    /* The fan triangles share their diagonals, which the ray-space test
     * evaluates identically from both sides, so for a convex face exactly one
     * of them holds the hit. A concave face's fan may overlap itself with
     * opposite orientations; the first triangle wound like the face is taken. */
    ph_rs_ray r = *rs;
    r.tmin = -INFINITY;
    r.tmax = INFINITY;
    for (size_t k = 0; k + 2 < n; k++) {
        ph_ray_space_hit h;
        if (ph__rs_triangle(&r, verts, verts + 3 * (k + 1), verts + 3 * (k + 2), PH_RULE_NONZERO, &h) &&
            (h.winding > 0) == (winding > 0)) {
            *fan = (uint16_t)k;
            *u = h.u;
            *v = h.v;
            return;
        }
    }
    *fan = 0;
    *u = 0.0f;
    *v = 0.0f;
}
