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
 * model). Subtrees are built in parallel with OpenMP tasks. Each thread takes
 * its nodes' slots from a chunk of its own (take_pair), so the slots are
 * written densely from the front; which slot a node gets depends on the
 * schedule, but nothing reads a slot's number, only the links, so the tree
 * and the wide tree collapsed from it are the same for any number of
 * threads. Each primitive's build record (box, index and degree, 32 bytes)
 * is partitioned in place level by level, so a node's binning reads one
 * contiguous run; the bins hold their boxes and the partition gathers the
 * children's centroid bounds, so no node needs a pass of its own over its
 * primitives to find its bounds. The SAH sweep visits the
 * non-empty bins only, and nodes of at most 8 primitives (one 8-lane leaf
 * test, see build_node) become leaves without binning. Nodes of at least
 * PH_BVH_PAR_BIN_MIN primitives bin and partition over fixed ranges as
 * tasks.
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
 * the leaf's t carries rounding (it is clamped to the face's box, so the hit
 * point lies in the face's box up to that rounding, ph__rs_tri_t), so boxes
 * are culled against the best hit only beyond a small relative slack: the
 * closest hit is the exact minimum over the faces, ties broken by (mesh,
 * face), whatever the tree. Leaves run the shared
 * watertight ray-space kernel (geom/ray_space.h) on triangles, quads and n-gons
 * natively.
 */
#include "accel/bvh.h"
#include "accel/bvh_prepare.h"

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
#  define PH_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#  define PH_FLATTEN
#  define PH_ALWAYS_INLINE inline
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

/* A box alone: what a bin and the sweeps carry. */
typedef struct bvh_box {
    _Alignas(16) float lo[4];
    float hi[4];
} bvh_box;

/* Floats of a primitive's build record: lo xyz, the primitive's index, hi
 * xyz, its degree (as a float, exact below PH_BVH_REC_DEGREE_MAX; larger ones
 * are looked up again). The centroid is not stored: 0.5 lo + 0.5 hi is recomputed where it
 * is needed (two exact halvings and one rounded sum, the same float every
 * time), which keeps a record to 32 bytes, and the index travels with the
 * record, so the partition moves one array. The index is kept as the bits
 * PH_BVH_REC_TAG | index (index < 2^27): a normal float between 2 and 512, so
 * the 4th lane of the vector arithmetic on a record never meets a denormal
 * (slow on some CPUs) or a NaN. */
#define PH_BVH_REC_TAG 0x40000000u
#define PH_BVH_REC_DEGREE_MAX 0x1p24f
#define PH_BVH_REC 8

typedef struct build_ctx {
    float       *rec;   /* PH_BVH_REC floats per primitive, partitioned in place: a node's
                         * records are one contiguous run, and the leaves' end in leaf order */
    ph_bvh_node *nodes; /* 2n - 1 slots, and PH_BVH_SLOT_CHUNK for each thread's last chunk */
    uint32_t    *slot_next;   /* the first slot no thread has taken */
    uint32_t   (*slot_chunk)[16]; /* each thread's chunk: its next slot and its end (a cache line each) */
    int          bins;
    bool         all_axes;
} build_ctx;

/* The calling thread's slot chunk (see take_pair). */
static uint32_t *thread_chunk(const build_ctx *c)
{
    int t = 0;
#if defined(PH_HAVE_OPENMP)
    t = omp_get_thread_num();
#endif
    return c->slot_chunk[t];
}

/* Two adjacent free slots for a node's children: from `chunk`, the calling
 * thread's chunk of PH_BVH_SLOT_CHUNK slots, and a new chunk from
 * *slot_next when that one is used up. Every chunk but each thread's last is
 * used in full. (No task scheduling point lies in here, so the thread's
 * chunk is its own.) */
static uint32_t take_pair(const build_ctx *c, uint32_t *chunk)
{
    if (chunk[0] == chunk[1]) {
        uint32_t base;
        PH_OMP(omp atomic capture)
        {
            base = *c->slot_next;
            *c->slot_next += PH_BVH_SLOT_CHUNK;
        }
        chunk[0] = base;
        chunk[1] = base + PH_BVH_SLOT_CHUNK;
    }
    const uint32_t left = chunk[0];
    chunk[0] += 2;
    return left;
}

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

static inline void bbox_empty(bvh_box *b)
{
    for (int a = 0; a < 4; a++) {
        b->lo[a] = INFINITY;
        b->hi[a] = -INFINITY;
    }
}

#if defined(__SSE2__)
static inline __m128 rec_centroid(const float *r)
{
    const __m128 half = _mm_set1_ps(0.5f);
    return _mm_add_ps(_mm_mul_ps(_mm_loadu_ps(r), half), _mm_mul_ps(_mm_loadu_ps(r + 4), half));
}
#endif

/* _mm_min_ps(x, y) is x < y ? x : y lane by lane, the scalar loops' own
 * expression, so both give the same bounds. Grows b by record r's box and
 * centroid. */
static inline void bounds_add_rec(bvh_bounds *b, const float *r)
{
#if defined(__SSE2__)
    const __m128 c = rec_centroid(r);
    _mm_store_ps(b->lo, _mm_min_ps(_mm_loadu_ps(r), _mm_load_ps(b->lo)));
    _mm_store_ps(b->hi, _mm_max_ps(_mm_loadu_ps(r + 4), _mm_load_ps(b->hi)));
    _mm_store_ps(b->clo, _mm_min_ps(c, _mm_load_ps(b->clo)));
    _mm_store_ps(b->chi, _mm_max_ps(c, _mm_load_ps(b->chi)));
#else
    for (int a = 0; a < 3; a++) {
        const float c = 0.5f * r[a] + 0.5f * r[4 + a];
        b->lo[a] = r[a] < b->lo[a] ? r[a] : b->lo[a];
        b->hi[a] = r[4 + a] > b->hi[a] ? r[4 + a] : b->hi[a];
        b->clo[a] = c < b->clo[a] ? c : b->clo[a];
        b->chi[a] = c > b->chi[a] ? c : b->chi[a];
    }
#endif
}

/* Grows box b by box o (4 floats lo, 4 floats hi; lane 3 is carried along
 * unused). */
static inline void box_add(bvh_box *b, const float *o)
{
#if defined(__SSE2__)
    _mm_store_ps(b->lo, _mm_min_ps(_mm_loadu_ps(o), _mm_load_ps(b->lo)));
    _mm_store_ps(b->hi, _mm_max_ps(_mm_loadu_ps(o + 4), _mm_load_ps(b->hi)));
#else
    for (int a = 0; a < 3; a++) {
        b->lo[a] = o[a] < b->lo[a] ? o[a] : b->lo[a];
        b->hi[a] = o[4 + a] > b->hi[a] ? o[4 + a] : b->hi[a];
    }
#endif
}

static bvh_bounds bounds_of(const float *rec, uint32_t begin, uint32_t end)
{
    bvh_bounds b;
    bounds_empty(&b);
    for (uint32_t i = begin; i < end; i++)
        bounds_add_rec(&b, rec + PH_BVH_REC * (size_t)i);
    return b;
}

/* Grows b by the bounds o (boxes and centroid bounds). */
static void bounds_merge(bvh_bounds *b, const bvh_bounds *o)
{
    for (int a = 0; a < 3; a++) {
        b->lo[a] = o->lo[a] < b->lo[a] ? o->lo[a] : b->lo[a];
        b->hi[a] = o->hi[a] > b->hi[a] ? o->hi[a] : b->hi[a];
        b->clo[a] = o->clo[a] < b->clo[a] ? o->clo[a] : b->clo[a];
        b->chi[a] = o->chi[a] > b->chi[a] ? o->chi[a] : b->chi[a];
    }
}

/* Half the surface area (the SAH needs only ratios) of a 16-byte aligned box
 * (lo and hi rows of 4 floats, the 4th unused) that is not empty (lo <= hi on
 * every axis), in double; the SSE2 path does the scalar path's operations in
 * the same order, two axes per instruction. The sweeps' boxes are unions of
 * non-empty bins, so they take this form without box4_half_area's test. */
static inline double box4_half_area_nonempty(const float *lo, const float *hi)
{
#if defined(__SSE2__)
    const __m128 l = _mm_load_ps(lo), h = _mm_load_ps(hi);
    const __m128d d01 = _mm_sub_pd(_mm_cvtps_pd(h), _mm_cvtps_pd(l));                       /* dx dy */
    const __m128d d23 = _mm_sub_pd(_mm_cvtps_pd(_mm_movehl_ps(h, h)), _mm_cvtps_pd(_mm_movehl_ps(l, l))); /* dz . */
    const __m128d p = _mm_mul_pd(d01, _mm_shuffle_pd(d01, d23, 1)); /* dx dy, dy dz */
    const __m128d s2 = _mm_add_sd(p, _mm_unpackhi_pd(p, p));
    return _mm_cvtsd_f64(_mm_add_sd(s2, _mm_mul_sd(d23, d01)));
#else
    const double dx = (double)hi[0] - lo[0], dy = (double)hi[1] - lo[1], dz = (double)hi[2] - lo[2];
    return dx * dy + dy * dz + dz * dx;
#endif
}

/* The same for any box: 0 for an empty one. */
static inline double box4_half_area(const float *lo, const float *hi)
{
    for (int a = 0; a < 3; a++)
        if (!(lo[a] <= hi[a]))
            return 0.0;
    return box4_half_area_nonempty(lo, hi);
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

/* A bin's primitive count, padded to a box's size. */
typedef struct bvh_bin_count {
    uint32_t n;
    uint32_t pad[sizeof(bvh_box) / sizeof(uint32_t) - 1];
} bvh_bin_count;

/* The bins of all three axes: boxes and primitive counts, the counts with
 * the boxes' stride, so that one byte offset addresses a bin's box and its
 * count. */
typedef struct bvh_bin_set {
    bvh_box       box[3][PH_BVH_BINS_MAX];
    bvh_bin_count count[3][PH_BVH_BINS_MAX];
} bvh_bin_set;

static void bins_empty(bvh_bin_set *bins, int k)
{
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < k; b++) {
            bbox_empty(&bins->box[a][b]);
            bins->count[a][b].n = 0;
        }
}

/* Adds the k bins of each axis of `from` to those of `to` (unions and sums:
 * the same bins whatever the order of the records). */
static void bins_merge(bvh_bin_set *to, const bvh_bin_set *from, int k)
{
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < k; b++) {
            box_add(&to->box[a][b], from->box[a][b].lo);
            to->count[a][b].n += from->count[a][b].n;
        }
}

#if defined(__SSE2__)
/* The operations of bin_of on a record's three centroid coordinates at once
 * (a NaN or negative f truncates to a value that max clamps to 0, as bin_of's
 * f > 0 test does), and the record's box added to its bin on each axis. */
typedef struct bin_consts {
    __m128  lo, scale, max, zero, half;
    __m128i axis_base;
} bin_consts;

static PH_ALWAYS_INLINE void bin_record(const bin_consts *k, const float *pb, bvh_bin_set *bins)
{
    const __m128 lo = _mm_load_ps(pb), hi = _mm_load_ps(pb + 4);
    const __m128 f = _mm_mul_ps(_mm_sub_ps(_mm_add_ps(_mm_mul_ps(lo, k->half), _mm_mul_ps(hi, k->half)), k->lo),
                                k->scale);
    /* bin_of's clamp in float: max(f, 0) is 0 for f <= 0 and for NaN (maxps
     * returns its second operand then), and min(., k - 1) truncates to
     * k - 1 exactly when f >= k - 1. Flat bin number a * PH_BVH_BINS_MAX + b
     * per lane, shifted once into each axis's byte offset into the boxes and
     * the counts. */
    const __m128i bi =
        _mm_slli_epi32(_mm_add_epi32(_mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(f, k->zero), k->max)), k->axis_base), 5);
    _Static_assert(sizeof(bvh_box) == 32 && sizeof(bvh_bin_count) == 32, "the shift by 5 is the stride");
    const size_t off[3] = { (uint32_t)_mm_cvtsi128_si32(bi), (uint32_t)_mm_cvtsi128_si32(_mm_shuffle_epi32(bi, 0x55)),
                            (uint32_t)_mm_cvtsi128_si32(_mm_shuffle_epi32(bi, 0xAA)) };
    char *boxes = (char *)bins->box, *counts = (char *)bins->count;
    for (int a = 0; a < 3; a++) {
        float *bx = (float *)(void *)(boxes + off[a]);
        _mm_store_ps(bx, _mm_min_ps(lo, _mm_load_ps(bx)));
        _mm_store_ps(bx + 4, _mm_max_ps(hi, _mm_load_ps(bx + 4)));
        ((bvh_bin_count *)(void *)(counts + off[a]))->n++;
    }
}
#endif

/* Bins primitives [begin, end) into `bins` (already emptied). */
static void bin_range(const build_ctx *c, const float *rec, uint32_t begin, uint32_t end, const bvh_bounds *nb,
                      const float scale[3], const bool use[3], bvh_bin_set *bins)
{
    const int k = c->bins;
#if defined(__SSE2__)
    if (use[0] && use[1] && use[2]) {
        const bin_consts kc = { _mm_loadu_ps(nb->clo), _mm_setr_ps(scale[0], scale[1], scale[2], 0.0f),
                                _mm_set1_ps((float)(k - 1)), _mm_setzero_ps(), _mm_set1_ps(0.5f),
                                _mm_setr_epi32(0, PH_BVH_BINS_MAX, 2 * PH_BVH_BINS_MAX, 0) };
        uint32_t i = begin;
        if (end - begin >= PH_BVH_BIN_PAIR_MIN) {
            /* Neighbouring records often fall in the same bins, and each
             * one's update would wait for the last one's stores: even and
             * odd records go to two sets of bins, merged after (unions and
             * sums, in a fixed order). */
            bvh_bin_set odd;
            bins_empty(&odd, k);
            for (; i + 1 < end; i += 2) {
                bin_record(&kc, rec + PH_BVH_REC * (size_t)i, bins);
                bin_record(&kc, rec + PH_BVH_REC * (size_t)i + PH_BVH_REC, &odd);
            }
            bins_merge(bins, &odd, k);
        }
        for (; i < end; i++)
            bin_record(&kc, rec + PH_BVH_REC * (size_t)i, bins);
        return;
    }
#endif
    for (uint32_t i = begin; i < end; i++) {
        const float *pb = rec + PH_BVH_REC * (size_t)i;
        for (int a = 0; a < 3; a++) {
            if (!use[a])
                continue;
            const int b = bin_of(0.5f * pb[a] + 0.5f * pb[4 + a], nb->clo[a], scale[a], k);
            box_add(&bins->box[a][b], pb);
            bins->count[a][b].n++;
        }
    }
}

/* The cheapest binned SAH plane: axis and last bin of the left side, and the
 * boxes of both sides (their centroid bounds come from the partition).
 * Returns false when no plane separates the centroids. *cost is sum(area *
 * count). One pass over the primitives fills the bins of all axes; near the
 * root, where a node holds most of the primitives, the pass is split over
 * PH_BVH_PAR_BIN_TASKS tasks whose bins are merged after (unions and sums do
 * not depend on the order, so the bins are the same). */
static bool sah_split(const build_ctx *c, const float *rec, uint32_t begin, uint32_t end, const bvh_bounds *nb,
                      int *axis_out, int *bin_out, double *cost_out, bvh_bounds *left, bvh_bounds *right)
{
    const int k = c->bins;
    bvh_bin_set bins;
    bvh_bin_set part[PH_BVH_PAR_BIN_TASKS];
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
    bins_empty(&bins, k);
    if (end - begin >= PH_BVH_PAR_BIN_MIN) {
        /* Always the same ranges, merged in the same order, whether or not
         * they run as tasks: the bins are the same floats (signed zeros
         * included) for any number of threads. */
        const uint32_t n = end - begin, step = (n + PH_BVH_PAR_BIN_TASKS - 1) / PH_BVH_PAR_BIN_TASKS;
#if defined(PH_HAVE_OPENMP)
        const bool tasks = omp_in_parallel() && omp_get_num_threads() > 1;
#endif
        for (int t = 0; t < PH_BVH_PAR_BIN_TASKS; t++) {
            const uint32_t b0 = begin + (uint32_t)t * step < end ? begin + (uint32_t)t * step : end;
            const uint32_t b1 = b0 + step < end ? b0 + step : end;
            bvh_bin_set *pt = &part[t];
            PH_OMP(omp task default(none) firstprivate(c, rec, b0, b1, nb, pt, k) shared(scale, use) if(tasks))
            {
                bins_empty(pt, k);
                if (b0 < b1)
                    bin_range(c, rec, b0, b1, nb, scale, use, pt);
            }
        }
        PH_OMP(omp taskwait)
        for (int t = 0; t < PH_BVH_PAR_BIN_TASKS; t++)
            bins_merge(&bins, &part[t], k);
    } else {
        bin_range(c, rec, begin, end, nb, scale, use, &bins);
    }
    bool found = false;
    double best = INFINITY;
    for (int a = 0; a < 3; a++) {
        if (!use[a])
            continue;
        /* Only the non-empty bins: an empty bin changes neither box nor count,
         * so the planes between two non-empty bins all cost the same, and the
         * first of them (right after the left one, which a sweep over all
         * bins with a strict < would keep) partitions exactly like the
         * others. Small nodes leave most bins empty. */
        int full[PH_BVH_BINS_MAX];
        int m = 0;
        for (int b = 0; b < k; b++) { /* without a branch: whether a bin is empty is random */
            full[m] = b;
            m += bins.count[a][b].n != 0;
        }
        if (m < 2)
            continue;
        /* Suffix sweep first, storing right-side boxes and costs; then the
         * prefix sweep. */
        bvh_box right_b[PH_BVH_BINS_MAX];
        double right_cost[PH_BVH_BINS_MAX];
        bvh_box acc;
        bbox_empty(&acc);
        uint32_t n = 0;
        for (int p = m - 1; p > 0; p--) {
            const int b = full[p];
            box_add(&acc, bins.box[a][b].lo);
            n += bins.count[a][b].n;
            right_b[p] = acc;
            right_cost[p] = box4_half_area_nonempty(acc.lo, acc.hi) * leaf_blocks(n);
        }
        bbox_empty(&acc);
        n = 0;
        for (int p = 0; p < m - 1; p++) {
            const int b = full[p];
            box_add(&acc, bins.box[a][b].lo);
            n += bins.count[a][b].n;
            /* Costs are >= 0, so a right side alone at the best cost cannot
             * win (ties keep the earlier plane): its left area is not needed. */
            if (!(right_cost[p + 1] < best))
                continue;
            const double left_cost = box4_half_area_nonempty(acc.lo, acc.hi) * leaf_blocks(n);
            /* The left cost only grows along the sweep: no later plane wins. */
            if (!(left_cost < best))
                break;
            const double cost = left_cost + right_cost[p + 1];
            if (cost < best) {
                best = cost;
                *axis_out = a;
                *bin_out = b;
                memcpy(left->lo, acc.lo, sizeof left->lo);
                memcpy(left->hi, acc.hi, sizeof left->hi);
                memcpy(right->lo, right_b[p + 1].lo, sizeof right->lo);
                memcpy(right->hi, right_b[p + 1].hi, sizeof right->hi);
                found = true;
            }
        }
    }
    *cost_out = best;
    return found;
}

/* Record r's centroid, 0.5 lo + 0.5 hi (lane 3 unused). */
static inline void rec_centroid_to(const float *r, float cen[4])
{
#if defined(__SSE2__)
    _mm_store_ps(cen, rec_centroid(r));
#else
    for (int a = 0; a < 4; a++)
        cen[a] = 0.5f * r[a] + 0.5f * r[4 + a];
#endif
}

/* Grows the lo, hi rows of b by point p (16-byte aligned). */
static inline void point_add(bvh_bounds *b, const float *p)
{
#if defined(__SSE2__)
    const __m128 v = _mm_load_ps(p);
    _mm_store_ps(b->lo, _mm_min_ps(v, _mm_load_ps(b->lo)));
    _mm_store_ps(b->hi, _mm_max_ps(v, _mm_load_ps(b->hi)));
#else
    for (int a = 0; a < 3; a++) {
        b->lo[a] = p[a] < b->lo[a] ? p[a] : b->lo[a];
        b->hi[a] = p[a] > b->hi[a] ? p[a] : b->hi[a];
    }
#endif
}

/* Swaps records p and q (which may be the same record). */
static inline void rec_swap(float *p, float *q)
{
    float x[PH_BVH_REC];
    memcpy(x, p, sizeof x);
    memmove(p, q, sizeof x);
    memcpy(q, x, sizeof x);
}

/* Partitions records [i0, i1) of rec in place, by the branch-free form of
 * Lomuto's scheme (Bentley, "Programming Pearls", 2nd ed., column 11): the
 * record at i is swapped with the first right one, at l, and l moves on when
 * the record is a left, so that [i0, l) holds the lefts, [l, i) the rights
 * (when l == i both stores write the record back). Every record is loaded and
 * stored whatever its side, which is unpredictable. Grows the sides' centroid
 * bounds lb, rb (their clo, chi) and returns l. */
static uint32_t partition_span(float *rec, uint32_t i0, uint32_t i1, int axis, float thr, float lo, float scale,
                               bvh_bounds *lb, bvh_bounds *rb)
{
    uint32_t l = i0;
#if defined(__SSE2__)
    /* The side test takes f from the centroid it already has (the same
     * operations as bin_of's caller: lane `axis` of (0.5 lo + 0.5 hi - clo)
     * scale), and each side's bounds grow by one max or min against a side
     * constant: with M = -inf on the left, +inf on the right and N = -M,
     * max(c, M) is c on the left and +inf on the right, min(c, N) is c or
     * -inf, max(c, N) and min(c, M) the other way round, so each bound grows
     * by c or by the identity of its min or max (centroids are finite: the
     * commit rejects other corners). */
    static const _Alignas(16) float side[2][4] = { { -INFINITY, -INFINITY, -INFINITY, -INFINITY },
                                                   { INFINITY, INFINITY, INFINITY, INFINITY } };
    const __m128 half = _mm_set1_ps(0.5f);
    const __m128 vlo = _mm_set1_ps(lo), vscale = _mm_set1_ps(scale), vthr = _mm_set1_ps(thr);
    __m128 lmin = _mm_load_ps(lb->clo), lmax = _mm_load_ps(lb->chi), rmin = _mm_load_ps(rb->clo),
           rmax = _mm_load_ps(rb->chi);
    for (uint32_t i = i0; i < i1; i++) {
        float *p = rec + PH_BVH_REC * (size_t)i, *q = rec + PH_BVH_REC * (size_t)l;
        const __m128 r0 = _mm_load_ps(p), r1 = _mm_load_ps(p + 4);
        const __m128 q0 = _mm_load_ps(q), q1 = _mm_load_ps(q + 4);
        const __m128 cen = _mm_add_ps(_mm_mul_ps(r0, half), _mm_mul_ps(r1, half));
        const __m128 f = _mm_mul_ps(_mm_sub_ps(cen, vlo), vscale);
        const uint32_t right = (uint32_t)_mm_movemask_ps(_mm_cmpge_ps(f, vthr)) >> axis & 1u;
        const __m128 m = _mm_load_ps(side[right]), nm = _mm_load_ps(side[right ^ 1u]);
        lmin = _mm_min_ps(lmin, _mm_max_ps(cen, m));
        lmax = _mm_max_ps(lmax, _mm_min_ps(cen, nm));
        rmin = _mm_min_ps(rmin, _mm_max_ps(cen, nm));
        rmax = _mm_max_ps(rmax, _mm_min_ps(cen, m));
        _mm_store_ps(p, q0);
        _mm_store_ps(p + 4, q1);
        _mm_store_ps(q, r0);
        _mm_store_ps(q + 4, r1);
        l += 1u - right;
    }
    _mm_store_ps(lb->clo, lmin);
    _mm_store_ps(lb->chi, lmax);
    _mm_store_ps(rb->clo, rmin);
    _mm_store_ps(rb->chi, rmax);
#else
    bvh_bounds lc, rc; /* the sides' centroid bounds (their lo, hi rows) */
    memcpy(lc.lo, lb->clo, sizeof lc.lo);
    memcpy(lc.hi, lb->chi, sizeof lc.hi);
    memcpy(rc.lo, rb->clo, sizeof rc.lo);
    memcpy(rc.hi, rb->chi, sizeof rc.hi);
    for (uint32_t i = i0; i < i1; i++) {
        float *p = rec + PH_BVH_REC * (size_t)i, *q = rec + PH_BVH_REC * (size_t)l;
        _Alignas(16) float cen[4];
        rec_centroid_to(p, cen);
        const uint32_t left = !((cen[axis] - lo) * scale >= thr);
        point_add(left ? &lc : &rc, cen);
        rec_swap(p, q);
        l += left;
    }
    memcpy(lb->clo, lc.lo, sizeof lb->clo);
    memcpy(lb->chi, lc.hi, sizeof lb->chi);
    memcpy(rb->clo, rc.lo, sizeof rb->clo);
    memcpy(rb->chi, rc.hi, sizeof rb->chi);
#endif
    return l;
}

/* The position of the k-th record of the runs r[0 .. n) (each [first, end),
 * none empty, in order), and in *at the run that holds it. */
static uint32_t run_seek(const uint32_t (*r)[2], int n, uint32_t k, int *at)
{
    int i = 0;
    while (i < n && k >= r[i][1] - r[i][0]) {
        k -= r[i][1] - r[i][0];
        i++;
    }
    *at = i;
    return i < n ? r[i][0] + k : 0;
}

/* Swaps the k-th record of the runs `a` with the k-th of the runs `b`, for k
 * in [k0, k1) (both lists hold at least k1 records). */
static void swap_runs(float *rec, const uint32_t (*a)[2], int na, const uint32_t (*b)[2], int nb, uint32_t k0,
                      uint32_t k1)
{
    int ia, ib;
    uint32_t pa = run_seek(a, na, k0, &ia), pb = run_seek(b, nb, k0, &ib);
    for (uint32_t k = k0; k < k1; k++) {
        if (pa == a[ia][1])
            pa = a[++ia][0];
        if (pb == b[ib][1])
            pb = b[++ib][0];
        rec_swap(rec + PH_BVH_REC * (size_t)pa++, rec + PH_BVH_REC * (size_t)pb++);
    }
}

/* Partitions records [begin, end) of rec in place: first those whose
 * centroid falls in a bin below `thr` of the axis, then the others; returns
 * the first of the others and sets both sides' centroid bounds (clo, chi). A
 * bin index is below thr = bin + 1 exactly when f = (c - lo) scale is not >=
 * thr (bin_of truncates f clamped to [0, k - 1], and bin < k - 1), NaN
 * included.
 *
 * A node of at least PH_BVH_PAR_BIN_MIN records was binned over
 * PH_BVH_PAR_BIN_TASKS fixed ranges; each range is then partitioned on its
 * own, as a task, and the rights that lie below the node's split are swapped
 * with the lefts above it, the k-th of one with the k-th of the other, in
 * tasks over fixed shares of them (a simple form of the parallel partitions
 * that Frias & Petit compare in "Parallel Partition Revisited", WEA 2008:
 * the parts partitioned on their own, then the misplaced records exchanged). The
 * ranges, the shares and the merge of the bounds in range order do not depend
 * on the number of threads, so neither do the records' order and the bounds'
 * floats. */
static uint32_t partition(float *rec, uint32_t begin, uint32_t end, int axis, float thr, float lo, float scale,
                          bvh_bounds *lb, bvh_bounds *rb)
{
    for (int a = 0; a < 4; a++) {
        lb->clo[a] = rb->clo[a] = INFINITY;
        lb->chi[a] = rb->chi[a] = -INFINITY;
    }
    if (end - begin < PH_BVH_PAR_BIN_MIN)
        return partition_span(rec, begin, end, axis, thr, lo, scale, lb, rb);
    enum { T = PH_BVH_PAR_BIN_TASKS };
    bvh_bounds lc[T], rc[T];
    uint32_t range[T][2], split[T];
    const uint32_t n = end - begin, step = (n + T - 1) / T;
#if defined(PH_HAVE_OPENMP)
    const bool tasks = omp_in_parallel() && omp_get_num_threads() > 1;
#endif
    for (int t = 0; t < T; t++) {
        /* The ranges of sah_split's binning tasks. */
        const uint32_t b0 = begin + (uint32_t)t * step < end ? begin + (uint32_t)t * step : end;
        const uint32_t b1 = b0 + step < end ? b0 + step : end;
        range[t][0] = b0;
        range[t][1] = b1;
        bvh_bounds *pl = &lc[t], *pr = &rc[t];
        uint32_t *ps = &split[t];
        bounds_empty(pl);
        bounds_empty(pr);
        PH_OMP(omp task default(none) firstprivate(rec, b0, b1, axis, thr, lo, scale, pl, pr, ps) if(tasks))
        *ps = partition_span(rec, b0, b1, axis, thr, lo, scale, pl, pr);
    }
    PH_OMP(omp taskwait)
    uint32_t mid = begin;
    for (int t = 0; t < T; t++) { /* the ranges' boxes are empty: lb's, rb's stay */
        bounds_merge(lb, &lc[t]);
        bounds_merge(rb, &rc[t]);
        mid += split[t] - range[t][0];
    }
    /* The rights below mid and the lefts from mid on, as runs in order. */
    uint32_t low[T][2], high[T][2];
    int nl = 0, nh = 0;
    uint32_t moves = 0;
    for (int t = 0; t < T; t++) {
        const uint32_t e = range[t][1] < mid ? range[t][1] : mid;
        if (split[t] < e) {
            low[nl][0] = split[t];
            low[nl][1] = e;
            moves += e - split[t];
            nl++;
        }
        const uint32_t s = range[t][0] > mid ? range[t][0] : mid;
        if (s < split[t]) {
            high[nh][0] = s;
            high[nh][1] = split[t];
            nh++;
        }
    }
    const uint32_t share = (moves + T - 1) / T;
    for (uint32_t k0 = 0; k0 < moves; k0 += share) {
        const uint32_t k1 = moves - k0 > share ? k0 + share : moves;
        const uint32_t (*pl)[2] = low, (*ph)[2] = high;
        PH_OMP(omp task default(none) firstprivate(rec, pl, nl, ph, nh, k0, k1) if(tasks))
        swap_runs(rec, pl, nl, ph, nh, k0, k1);
    }
    PH_OMP(omp taskwait)
    return mid;
}

/* A subtree's share of the statistics: its SAH cost (unnormalised, on the
 * exact boxes), its leaves and its deepest leaf's depth. Children's shares
 * are summed in a fixed order, so they do not depend on the thread count. */
typedef struct tree_stats {
    double   cost;
    uint32_t leaves, depth;
} tree_stats;

/* Stores box nb in node nd, padded by a few ulps of its largest coordinate
 * (see the top of this file). */
static void node_store_box(ph_bvh_node *nd, const bvh_bounds *nb)
{
    float m = 0.0f;
    for (int k = 0; k < 3; k++)
        m = fmaxf(m, fmaxf(fabsf(nb->lo[k]), fabsf(nb->hi[k])));
    const float pad = m * PH_BVH_BOX_PAD_REL;
    for (int k = 0; k < 3; k++) {
        nd->lo[k] = nb->lo[k] - pad;
        nd->hi[k] = nb->hi[k] + pad;
    }
}

/* A leaf of records [begin, end). */
static tree_stats make_leaf(ph_bvh_node *nd, uint32_t begin, uint32_t end, double area, uint32_t depth)
{
    nd->first = begin;
    nd->count = end - begin;
    const tree_stats st = { PH_BVH_INTERSECT_COST * leaf_blocks(end - begin) * area, 1, depth };
    return st;
}

/* Builds the subtree of records [begin .. end), whose bounds are *nb, into
 * node `node`; its descendants' slots come from take_pair. A subtree of
 * fewer than PH_BVH_TASK_MIN_PRIMS primitives runs on one thread, without a
 * task scheduling point, and passes that thread's chunk down (`chunk`; NULL
 * above, where each node looks it up). */
static tree_stats build_node(const build_ctx *c, uint32_t node, uint32_t begin, uint32_t end, uint32_t *chunk,
                             uint32_t depth, bvh_bounds nb)
{
    ph_bvh_node *nd = &c->nodes[node];
    node_store_box(nd, &nb);
    const uint32_t n = end - begin;
    const double area = box4_half_area(nb.lo, nb.hi);
    /* A node of at most PH_BVH_MAX_LEAF_SIZE primitives is a leaf whatever
     * the SAH says, as long as visiting a node costs at least one block test:
     * the SIMD kernels test a leaf's one or two blocks in one pass of 8 lanes,
     * so the leaf costs about one block test and any split the traversal step
     * plus two leaves. (Splitting down to one block, the SAH's own model, cost
     * 12.7% more build instructions on armadillo-sub2, 8% more memory, and
     * 1.5-3% more instructions a ray: docs/performance.md, eighth pass.) */
    if (n <= PH_BVH_MIN_LEAF_SIZE ||
        (n <= PH_BVH_MAX_LEAF_SIZE && PH_BVH_TRAVERSAL_COST >= PH_BVH_INTERSECT_COST)) {
        return make_leaf(nd, begin, end, area, depth);
    }
    uint32_t mid;
    int axis = 0, bin = 0;
    double cost = 0.0;
    bvh_bounds lb, rb;
    if (depth < PH_BVH_SAH_DEPTH_LIMIT &&
        sah_split(c, c->rec, begin, end, &nb, &axis, &bin, &cost, &lb, &rb)) {
        /* Larger nodes are always split while a split exists: which
         * subtrees of at most PH_BVH_MAX_LEAF_SIZE primitives become one leaf
         * (two small leaves together) the collapse decides by the SAH over the
         * finished tree (bvh_wide.c). */
        const float ext = nb.chi[axis] - nb.clo[axis];
        const float scale = (float)c->bins / ext;
        mid = partition(c->rec, begin, end, axis, (float)(bin + 1), nb.clo[axis], scale, &lb, &rb);
    } else {
        /* All centroids coincide (or the tree is pathologically deep): a leaf
         * if small enough, else halve the range, which bounds the depth. */
        if (n <= PH_BVH_MAX_LEAF_SIZE) {
            return make_leaf(nd, begin, end, area, depth);
        }
        mid = begin + n / 2;
        lb = bounds_of(c->rec, begin, mid);
        rb = bounds_of(c->rec, mid, end);
    }
    nd->count = 0;
    tree_stats ls, rs;
    if (n >= PH_BVH_TASK_MIN_PRIMS) {
        const uint32_t left = take_pair(c, thread_chunk(c)), right = left + 1;
        nd->first = left;
        /* Both children are tasks: a taskwait waits for every child task of
         * the current one, so a right child built inline would make the
         * binning's taskwait in sah_split wait for (and often run) the whole
         * left subtree, leaving the other threads idle. */
        PH_OMP(omp task default(none) firstprivate(c, left, begin, mid, depth, lb) shared(ls))
        ls = build_node(c, left, begin, mid, NULL, depth + 1, lb);
        PH_OMP(omp task default(none) firstprivate(c, right, mid, end, depth, rb) shared(rs))
        rs = build_node(c, right, mid, end, NULL, depth + 1, rb);
        PH_OMP(omp taskwait)
    } else {
        if (!chunk)
            chunk = thread_chunk(c);
        const uint32_t left = take_pair(c, chunk);
        nd->first = left;
        ls = build_node(c, left, begin, mid, chunk, depth + 1, lb);
        rs = build_node(c, left + 1, mid, end, chunk, depth + 1, rb);
    }
    const tree_stats st = { PH_BVH_TRAVERSAL_COST * area + ls.cost + rs.cost, ls.leaves + rs.leaves,
                            ls.depth > rs.depth ? ls.depth : rs.depth };
    return st;
}

void ph__bvh_free(ph_bvh *bvh, const ph_allocator *a)
{
    if (!bvh)
        return;
    if (bvh->nodes)
        ph__free(a, bvh->nodes, bvh->node_count * sizeof *bvh->nodes);
    ph__region_free(a, &bvh->prims_region);
    if (bvh->pieces)
        ph__free(a, bvh->pieces, bvh->piece_count * sizeof *bvh->pieces);
    ph__bvh_free_wide(bvh, a);
    memset(bvh, 0, sizeof *bvh);
}

/* The build records of sources [b0, b1), with the boxes `box` when not NULL
 * (split references), else the faces' own. */
static void make_records(const ph_bvh_source *src, const float (*box)[6], float *rec, size_t b0, size_t b1)
{
    for (size_t i = b0; i < b1; i++) {
        float lo[3], hi[3];
        if (box) {
            memcpy(lo, box[i], sizeof lo);
            memcpy(hi, box[i] + 3, sizeof hi);
        } else {
            box_empty(lo, hi);
            for (uint32_t j = 0; j < src[i].degree; j++) {
                const float *p = src[i].pos + 3 * (size_t)src[i].idx[j];
                box_grow(lo, hi, p, p);
            }
        }
        float *r = rec + PH_BVH_REC * i;
        const uint32_t id = PH_BVH_REC_TAG | (uint32_t)i;
        memcpy(r, lo, sizeof lo);
        memcpy(r + 3, &id, sizeof id);
        memcpy(r + 4, hi, sizeof hi);
        /* The degree travels too, so that the leaf-order degrees need no
         * gather through the permutation. */
        r[7] = src[i].degree < PH_BVH_REC_DEGREE_MAX ? (float)src[i].degree : PH_BVH_REC_DEGREE_MAX;
    }
}

static ph_status build_over(ph_bvh *out, const ph_bvh_source *src, size_t n, const ph_bvh_refs *refs,
                            const ph_bvh_params *params, int threads, const ph_allocator *a, ph_error *err);

/* The pieces of the split faces (refs), padded as the nodes' boxes are, and
 * piece[r] for each reference r. */
static bool make_pieces(ph_bvh *out, const ph_bvh_refs *refs, uint32_t *piece, const ph_allocator *a)
{
    size_t np = 0;
    for (size_t r = 0; r < refs->count; r++)
        piece[r] = refs->face_first[r] == UINT32_MAX ? PH_BVH_NO_PIECE : (uint32_t)np++;
    out->pieces = ph__alloc_array(a, np, sizeof *out->pieces);
    if (!out->pieces)
        return false;
    out->piece_count = np;
    for (size_t r = 0; r < refs->count; r++) {
        if (piece[r] == PH_BVH_NO_PIECE)
            continue;
        bvh_bounds b;
        memcpy(b.lo, refs->box[r], 3 * sizeof(float));
        memcpy(b.hi, refs->box[r] + 3, 3 * sizeof(float));
        ph_bvh_node nd;
        node_store_box(&nd, &b);
        ph_bvh_piece *pc = &out->pieces[piece[r]];
        memcpy(pc->lo, nd.lo, sizeof pc->lo);
        memcpy(pc->hi, nd.hi, sizeof pc->hi);
        pc->first = piece[refs->face_first[r]];
        pc->pad = 0;
    }
    return true;
}

ph_status ph__bvh_build(ph_bvh *out, const ph_bvh_source *src, size_t n,
                        const ph_bvh_params *params, const ph_allocator *a, ph_error *err)
{
    memset(out, 0, sizeof *out);
    if (n == 0)
        return PH_OK;
#if defined(PH_HAVE_OPENMP)
    const int threads = params && params->thread_count > 0 ? params->thread_count : omp_get_max_threads();
#else
    const int threads = 1;
#endif
    if (!params || params->quality != PH_BUILD_QUALITY_HIGH || n > UINT32_MAX / 2)
        return build_over(out, src, n, NULL, params, threads, a, err);
    /* The high-quality build: the tree over the faces and the tree over
     * their split references (bvh_split.c), of which the one of lower SAH
     * cost is kept. Splitting pays where large or long faces overlap many
     * others, and costs where the faces are small and alike. */
    ph_bvh_refs refs;
    ph_status st = ph__bvh_split_refs(src, n, threads, a, &refs, err);
    if (st != PH_OK)
        return st;
    if (!refs.count)
        return build_over(out, src, n, NULL, params, threads, a, err);
    st = build_over(out, refs.src, refs.count, &refs, params, threads, a, err);
    ph__bvh_refs_free(&refs, a);
    if (st != PH_OK)
        return st;
    ph_bvh plain;
    st = build_over(&plain, src, n, NULL, params, threads, a, err);
    if (st != PH_OK) {
        ph__bvh_free(out, a);
        return st;
    }
    if (plain.sah_cost <= out->sah_cost) {
        ph__bvh_free(out, a);
        *out = plain;
    } else {
        ph__bvh_free(&plain, a);
    }
    return PH_OK;
}

/* The build over n sources; refs: the split references that src is, or NULL. */
static ph_status build_over(ph_bvh *out, const ph_bvh_source *src, size_t n, const ph_bvh_refs *refs,
                            const ph_bvh_params *params, int threads, const ph_allocator *a, ph_error *err)
{
    memset(out, 0, sizeof *out);
    if (n > UINT32_MAX / 2)
        return ph__error_set(err, PH_ERROR_LIMIT, "%zu primitives exceed the BVH limit of %u", n,
                             (unsigned)(UINT32_MAX / 2));
    size_t corners = 0;
    for (size_t i = 0; i < n; i++)
        corners += src[i].degree;
    if (corners >= UINT32_MAX)
        return ph__error_set(err, PH_ERROR_LIMIT, "%zu corners exceed the BVH limit", corners);
    /* Each triangle block holds PH_WIDE_LANES faces and a reference can name
     * PH_WIDE_INDEX_MASK + 1 of them; the collapse checks the other kinds. */
    if (n > (size_t)PH_WIDE_INDEX_MASK * PH_WIDE_LANES)
        return ph__error_set(err, PH_ERROR_LIMIT, "%zu primitives exceed the wide BVH limit of %zu", n,
                             (size_t)PH_WIDE_INDEX_MASK * PH_WIDE_LANES);

    /* The build's temporaries are regions: on a large mesh, hundreds of MB
     * written once through, whose faults in small pages cost more than the
     * build's own work on some hosts (docs/performance.md, fourteenth pass).
     * The binary tree's slots are written from the front (take_pair): a tree
     * of L leaves uses 2 L - 1 of the 2 n - 1 that one may need (about a
     * sixth where leaves hold 6 faces on average), and the pages past them
     * are never touched. */
    const int team = threads > 1 ? threads : 1;
    const size_t tmp_nodes = 2 * n - 1 + (size_t)team * PH_BVH_SLOT_CHUNK;
    ph_region rec_r, idx_r, deg_r, tmp_r, piece_r;
    memset(&piece_r, 0, sizeof piece_r);
    uint32_t (*chunks)[16] = ph__alloc_array(a, (size_t)team, sizeof *chunks);
    float *rec = ph__region_alloc(a, n, PH_BVH_REC * sizeof(float), PH_WIDE_ALIGN, &rec_r);
    uint32_t *idx = ph__region_alloc(a, n, sizeof(uint32_t), PH_WIDE_ALIGN, &idx_r);
    uint32_t *deg = ph__region_alloc(a, n, sizeof(uint32_t), PH_WIDE_ALIGN, &deg_r);
    ph_bvh_node *tmp = ph__region_alloc(a, tmp_nodes, sizeof(ph_bvh_node), PH_WIDE_ALIGN, &tmp_r);
    if (!rec || !idx || !deg || !tmp || !chunks)
        goto oom;
    memset(chunks, 0, (size_t)team * sizeof *chunks);
    uint32_t slot_next = 1; /* slot 0 is the root's */
    bvh_bounds root;

    build_ctx ctx;
    ctx.rec = rec;
    ctx.nodes = tmp;
    ctx.slot_next = &slot_next;
    ctx.slot_chunk = chunks;
    switch (params ? params->quality : PH_BUILD_QUALITY_DEFAULT) {
    case PH_BUILD_QUALITY_FAST: ctx.bins = PH_BVH_BINS_FAST; ctx.all_axes = false; break;
    case PH_BUILD_QUALITY_HIGH: ctx.bins = PH_BVH_BINS_HIGH; ctx.all_axes = true; break;
    default: ctx.bins = PH_BVH_BINS_DEFAULT; ctx.all_axes = true; break;
    }
    const float (*boxes)[6] = refs ? (const float (*)[6])refs->box : NULL;
    /* One parallel region for the record pass, the build and the leaf-order
     * pass: every region start and barrier is a wait for the slowest thread,
     * costly when another process holds a core. */
    bvh_bounds part[PH_BVH_INIT_CHUNKS];
    tree_stats st;
    {
        const build_ctx *cp = &ctx;
        const size_t step = (n + PH_BVH_INIT_CHUNKS - 1) / PH_BVH_INIT_CHUNKS;
        const ptrdiff_t np = (ptrdiff_t)n;
        (void)threads;
        PH_OMP(omp parallel num_threads(threads) if(n >= PH_BVH_TASK_MIN_PRIMS && threads > 1) \
               default(none) shared(part, src, boxes, rec, idx, deg, n, step, np, cp, root, st))
        {
            /* Records and the root's bounds in PH_BVH_INIT_CHUNKS fixed ranges,
             * their bounds merged in range order: the same floats (signed zeros
             * included) for any number of threads. */
            PH_OMP(omp for schedule(static))
            for (int t = 0; t < PH_BVH_INIT_CHUNKS; t++) {
                const size_t b0 = (size_t)t * step < n ? (size_t)t * step : n;
                const size_t b1 = b0 + step < n ? b0 + step : n;
                make_records(src, boxes, rec, b0, b1);
                part[t] = bounds_of(rec, (uint32_t)b0, (uint32_t)b1);
            }
            PH_OMP(omp single)
            {
                bounds_empty(&root);
                for (int t = 0; t < PH_BVH_INIT_CHUNKS; t++)
                    bounds_merge(&root, &part[t]);
                st = build_node(cp, 0, 0, (uint32_t)n, NULL, 0, root);
            }
            /* The permutation and the degrees in leaf order, out of the records. */
            PH_OMP(omp for schedule(static))
            for (ptrdiff_t i = 0; i < np; i++) {
                memcpy(&idx[i], rec + PH_BVH_REC * i + 3, sizeof idx[i]);
                idx[i] &= ~PH_BVH_REC_TAG;
                const float d = rec[PH_BVH_REC * i + 7];
                deg[i] = d < PH_BVH_REC_DEGREE_MAX ? (uint32_t)d : src[idx[i]].degree;
            }
        }
    }
    ph__free(a, chunks, (size_t)team * sizeof *chunks);
    chunks = NULL;
    const double root_area = box4_half_area(root.lo, root.hi);
    out->node_count = 2 * (size_t)st.leaves - 1; /* a full binary tree */
    out->prim_count = n;
    memcpy(out->root_lo, tmp[0].lo, sizeof out->root_lo);
    memcpy(out->root_hi, tmp[0].hi, sizeof out->root_hi);
    out->leaf_count = st.leaves;
    out->max_depth = st.depth;
    out->sah_cost = root_area > 0.0 ? st.cost / root_area : 0.0;
    uint32_t *piece = NULL;
    if (refs) {
        piece = ph__region_alloc(a, n, sizeof *piece, PH_WIDE_ALIGN, &piece_r);
        if (!piece || !make_pieces(out, refs, piece, a))
            goto oom;
    }
    {
        /* The records and the binary tree go to the wide build, which frees
         * them while its other threads work. */
        ph_bvh_release rel = { { rec_r }, tmp_r };
        const ph_status wst = ph__bvh_build_wide(out, tmp, tmp_nodes, src, idx, deg, piece, threads, &rel, a, err);
        ph__region_free(a, &piece_r);
        ph__region_free(a, &idx_r);
        ph__region_free(a, &deg_r);
        if (wst != PH_OK)
            ph__bvh_free(out, a);
        return wst;
    }

oom:
    ph__free(a, chunks, (size_t)team * sizeof *chunks);
    ph__region_free(a, &rec_r);
    ph__region_free(a, &idx_r);
    ph__region_free(a, &deg_r);
    ph__region_free(a, &tmp_r);
    ph__region_free(a, &piece_r);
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
bool ph__bvh_ray_prepare(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br)
{
    return ph__bvh_ray_prepare_vec(ray, rs, br);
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

void ph__bvh_hit_fill(const ph_bvh *bvh, const ph_bvh_hit *bh, ph_hit *out)
{
    ph__bvh_hit_fill_fields(bh, out);
    float ng[3];
    if ((bh->ref & (PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) == (PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) {
        /* A blocked polygon: its normal from its corners, as the commit
         * computed it from the same floats. */
        const uint32_t *blk = ph__poly_block(bvh, (bh->ref & ~(PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) >> 2);
        const uint32_t d = blk[0];
        float v[3 * PH_POLY_MAX_DEGREE];
        double nd[3];
        if (d == 4) { /* quads, the common case, with their degree a constant */
            ph__poly_corners(blk, 4, bh->ref & 3u, v);
            ph__newell_normal_quad_d(v, nd);
        } else {
            ph__poly_corners(blk, d, bh->ref & 3u, v);
            ph__newell_normal_indexed_d(v, NULL, d, nd);
        }
        ph__bvh_unit_normal(nd, ng);
    } else if (bh->ref & PH_BVH_HIT_LANE) {
        /* A blocked triangle, likewise. */
        const ph_tri_block *blk = &bvh->blocks[(bh->ref & ~PH_BVH_HIT_LANE) >> 2];
        const uint32_t l = bh->ref & 3u;
        float v[9];
        for (int c = 0; c < 3; c++)
            for (int a = 0; a < 3; a++)
                v[3 * c + a] = blk->v[c][a][l];
        double nd[3];
        ph__newell_normal_tri_d(v, v + 3, v + 6, nd);
        ph__bvh_unit_normal(nd, ng);
    } else {
        const ph_bvh_prim *p = &bvh->prims[bh->ref];
        ng[0] = p->ng[0];
        ng[1] = p->ng[1];
        ng[2] = p->ng[2];
    }
    out->ng.x = ng[0];
    out->ng.y = ng[1];
    out->ng.z = ng[2];
}

PH_FLATTEN bool ph__bvh_trace(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br, ph_fill_rule rule,
                              int any, ph_bvh_hit *hit, ph_trace_stats *stats)
{
    if (!bvh->wide_trace) {
        ph__bvh_stats_add(stats, 0, 0, 0);
        return false;
    }
    return bvh->wide_trace(bvh, rs, br, rule, any, hit, stats);
}

unsigned ph__bvh_ray_prepare8(const ph_bvh *bvh, const ph_ray *rays, unsigned n, ph_rs_ray *rs, ph_bvh_ray *br)
{
    if (bvh->wide_prepare8)
        return bvh->wide_prepare8(rays, n, rs, br);
    unsigned ok = 0;
    for (unsigned i = 0; i < n; i++) {
        memset(&br[i], 0, sizeof br[i]);
        if (ph__bvh_ray_prepare(&rays[i], &rs[i], &br[i]))
            ok |= 1u << i;
    }
    return ok;
}

unsigned ph__bvh_trace8(const ph_bvh *bvh, const ph_ray *rays, unsigned n, ph_fill_rule rule, int any,
                        ph_bvh_hit *hits, ph_rs_ray *rs)
{
    if (bvh->wide_trace8)
        return bvh->wide_trace8(bvh, rays, n, rule, any, hits, rs);
    unsigned found = 0;
    for (unsigned i = 0; i < n; i++) {
        ph_bvh_ray br;
        if (ph__bvh_ray_prepare(&rays[i], &rs[i], &br) &&
            ph__bvh_trace(bvh, &rs[i], &br, rule, any, any ? NULL : &hits[i], NULL))
            found |= 1u << i;
    }
    return found;
}

typedef struct all_ctx {
    ph_hit *all;
    size_t  capacity, found;
} all_ctx;

/* Keeps the `capacity` nearest in (t, mesh, face) order; counts them all. */
static bool all_visit(void *user, const ph_bvh *bvh, const ph_bvh_hit *h)
{
    all_ctx *c = user;
    c->found++;
    if (c->capacity == 0)
        return true;
    ph_hit full;
    ph__bvh_hit_fill(bvh, h, &full);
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
    all_ctx c = { hits, capacity, 0 };
    ph__bvh_visit(bvh, rs, br, rule, all_visit, &c);
    return c.found;
}
