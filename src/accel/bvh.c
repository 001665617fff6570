/*
 * bvh.c - a binary bounding volume hierarchy over polygon faces.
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
 * pass compacts it in depth-first order.
 *
 * Traversal: iterative with an explicit stack, near child first for the closest
 * hit, early exit for any hit. The ray-box slab test is made conservative as in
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

#include <math.h>
#include <string.h>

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

typedef struct bvh_bin {
    float    lo[3], hi[3];
    uint32_t count;
} bvh_bin;

typedef struct build_ctx {
    const float *box;   /* 6 floats per primitive: lo xyz, hi xyz */
    const float *cent;  /* 3 floats per primitive: box centre */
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

/* The cheapest binned SAH plane: axis and last bin of the left side. Returns
 * false when no plane separates the centroids. *cost is sum(area * count). */
static bool sah_split(const build_ctx *c, uint32_t begin, uint32_t end, const float clo[3],
                      const float chi[3], int *axis_out, int *bin_out, double *cost_out)
{
    const int k = c->bins;
    bvh_bin bins[3][PH_BVH_BINS_MAX];
    float scale[3];
    bool use[3];
    int widest = 0;
    for (int a = 0; a < 3; a++) {
        const float ext = chi[a] - clo[a];
        use[a] = ext > 0.0f && isfinite(ext);
        scale[a] = use[a] ? (float)k / ext : 0.0f;
        if (ext > chi[widest] - clo[widest])
            widest = a;
    }
    if (!c->all_axes)
        for (int a = 0; a < 3; a++)
            use[a] = use[a] && a == widest;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < k; b++) {
            box_empty(bins[a][b].lo, bins[a][b].hi);
            bins[a][b].count = 0;
        }
    for (uint32_t i = begin; i < end; i++) {
        const uint32_t p = c->idx[i];
        const float *pb = c->box + 6 * (size_t)p;
        const float *pc = c->cent + 3 * (size_t)p;
        for (int a = 0; a < 3; a++) {
            if (!use[a])
                continue;
            bvh_bin *bn = &bins[a][bin_of(pc[a], clo[a], scale[a], k)];
            box_grow(bn->lo, bn->hi, pb, pb + 3);
            bn->count++;
        }
    }
    bool found = false;
    double best = INFINITY;
    for (int a = 0; a < 3; a++) {
        if (!use[a])
            continue;
        /* Suffix sweep first, storing right-side costs; then the prefix sweep. */
        double right_cost[PH_BVH_BINS_MAX];
        uint32_t right_count[PH_BVH_BINS_MAX];
        float lo[3], hi[3];
        box_empty(lo, hi);
        uint32_t n = 0;
        for (int b = k - 1; b > 0; b--) {
            box_grow(lo, hi, bins[a][b].lo, bins[a][b].hi);
            n += bins[a][b].count;
            right_cost[b] = n ? box_half_area(lo, hi) * leaf_blocks(n) : 0.0;
            right_count[b] = n;
        }
        box_empty(lo, hi);
        n = 0;
        for (int b = 0; b < k - 1; b++) {
            box_grow(lo, hi, bins[a][b].lo, bins[a][b].hi);
            n += bins[a][b].count;
            if (n == 0 || right_count[b + 1] == 0)
                continue;
            const double cost = box_half_area(lo, hi) * leaf_blocks(n) + right_cost[b + 1];
            if (cost < best) {
                best = cost;
                *axis_out = a;
                *bin_out = b;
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

static void build_node(const build_ctx *c, uint32_t node, uint32_t begin, uint32_t end,
                       uint32_t free_base, uint32_t depth)
{
    ph_bvh_node *nd = &c->nodes[node];
    float lo[3], hi[3], clo[3], chi[3];
    box_empty(lo, hi);
    box_empty(clo, chi);
    for (uint32_t i = begin; i < end; i++) {
        const uint32_t p = c->idx[i];
        const float *pb = c->box + 6 * (size_t)p;
        const float *pc = c->cent + 3 * (size_t)p;
        box_grow(lo, hi, pb, pb + 3);
        box_grow(clo, chi, pc, pc);
    }
    memcpy(nd->lo, lo, sizeof lo);
    memcpy(nd->hi, hi, sizeof hi);
    const uint32_t n = end - begin;
    if (n <= PH_BVH_MIN_LEAF_SIZE) {
        make_leaf(nd, begin, end);
        return;
    }
    uint32_t mid;
    int axis = 0, bin = 0;
    double cost = 0.0;
    if (depth < PH_BVH_SAH_DEPTH_LIMIT && sah_split(c, begin, end, clo, chi, &axis, &bin, &cost)) {
        const double area = box_half_area(lo, hi);
        const double split_cost = area > 0.0
            ? PH_BVH_TRAVERSAL_COST + PH_BVH_INTERSECT_COST * cost / area
            : INFINITY;
        if (n <= PH_BVH_MAX_LEAF_SIZE && !(split_cost < PH_BVH_INTERSECT_COST * leaf_blocks(n))) {
            make_leaf(nd, begin, end);
            return;
        }
        const float ext = chi[axis] - clo[axis];
        const float scale = (float)c->bins / ext;
        uint32_t i = begin, j = end;
        while (i < j) {
            const float *pc = c->cent + 3 * (size_t)c->idx[i];
            if (bin_of(pc[axis], clo[axis], scale, c->bins) <= bin) {
                i++;
            } else {
                j--;
                const uint32_t t = c->idx[i];
                c->idx[i] = c->idx[j];
                c->idx[j] = t;
            }
        }
        mid = i;
    } else {
        /* All centroids coincide (or the tree is pathologically deep): a leaf
         * if small enough, else halve the range, which bounds the depth. */
        if (n <= PH_BVH_MAX_LEAF_SIZE) {
            make_leaf(nd, begin, end);
            return;
        }
        mid = begin + n / 2;
    }
    const uint32_t left = free_base, right = free_base + 1;
    const uint32_t nl = mid - begin;
    nd->first = left;
    nd->count = 0;
    /* The left subtree's descendants take 2 nl - 2 slots after the pair. */
    const uint32_t left_base = free_base + 2, right_base = free_base + 2 * nl;
    if (n >= PH_BVH_TASK_MIN_PRIMS) {
        PH_OMP(omp task default(none) firstprivate(c, left, begin, mid, left_base, depth))
        build_node(c, left, begin, mid, left_base, depth + 1);
        build_node(c, right, mid, end, right_base, depth + 1);
        PH_OMP(omp taskwait)
    } else {
        build_node(c, left, begin, mid, left_base, depth + 1);
        build_node(c, right, mid, end, right_base, depth + 1);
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
    ph__free(a, bvh->nodes, bvh->node_count * sizeof *bvh->nodes);
    ph__free(a, bvh->prims, bvh->prim_count * sizeof *bvh->prims);
    ph__free(a, bvh->verts, bvh->vert_count * 3 * sizeof(float));
    ph__free(a, bvh->normals, bvh->prim_count * 3 * sizeof(float));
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

    const size_t tmp_nodes = 2 * n - 1;
    float *box = ph__alloc_array(a, n, 6 * sizeof(float));
    float *cent = ph__alloc_array(a, n, 3 * sizeof(float));
    uint32_t *idx = ph__alloc_array(a, n, sizeof(uint32_t));
    ph_bvh_node *tmp = ph__alloc_array(a, tmp_nodes, sizeof(ph_bvh_node));
    if (!box || !cent || !idx || !tmp)
        goto oom;

    for (size_t i = 0; i < n; i++) {
        float lo[3], hi[3];
        box_empty(lo, hi);
        for (uint32_t j = 0; j < src[i].degree; j++) {
            const float *p = src[i].pos + 3 * (size_t)src[i].idx[j];
            box_grow(lo, hi, p, p);
        }
        memcpy(box + 6 * i, lo, sizeof lo);
        memcpy(box + 6 * i + 3, hi, sizeof hi);
        for (int k = 0; k < 3; k++)
            cent[3 * i + k] = 0.5f * lo[k] + 0.5f * hi[k];
        idx[i] = (uint32_t)i;
    }

    build_ctx ctx;
    ctx.box = box;
    ctx.cent = cent;
    ctx.idx = idx;
    ctx.nodes = tmp;
    switch (params ? params->quality : PH_BUILD_QUALITY_DEFAULT) {
    case PH_BUILD_QUALITY_FAST: ctx.bins = PH_BVH_BINS_FAST; ctx.all_axes = false; break;
    case PH_BUILD_QUALITY_HIGH: ctx.bins = PH_BVH_BINS_HIGH; ctx.all_axes = true; break;
    default: ctx.bins = PH_BVH_BINS_DEFAULT; ctx.all_axes = true; break;
    }
#if defined(PH_HAVE_OPENMP)
    {
        const int threads = params && params->thread_count > 0 ? params->thread_count
                                                               : omp_get_max_threads();
        const build_ctx *cp = &ctx;
        const uint32_t count = (uint32_t)n;
        PH_OMP(omp parallel num_threads(threads) default(none) shared(cp, count) if(count >= PH_BVH_TASK_MIN_PRIMS))
        {
            PH_OMP(omp single)
            build_node(cp, 0, 0, count, 1, 0);
        }
    }
#else
    build_node(&ctx, 0, 0, (uint32_t)n, 1, 0);
#endif

    size_t leaves, depth;
    double sah;
    const size_t node_count = compact(tmp, NULL, &leaves, &depth, &sah);
    out->nodes = ph__alloc_array(a, node_count, sizeof(ph_bvh_node));
    out->prims = ph__alloc_array(a, n, sizeof(ph_bvh_prim));
    out->verts = ph__alloc_array(a, corners, 3 * sizeof(float));
    out->normals = ph__alloc_array(a, n, 3 * sizeof(float));
    out->node_count = node_count;
    out->prim_count = n;
    out->vert_count = corners;
    if (!out->nodes || !out->prims || !out->verts || !out->normals)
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
    out->leaf_count = leaves;
    out->max_depth = depth;
    out->sah_cost = sah;

    uint32_t v = 0;
    for (size_t i = 0; i < n; i++) {
        const ph_bvh_source *s = &src[idx[i]];
        ph_bvh_prim *p = &out->prims[i];
        p->vstart = v;
        p->degree = s->degree;
        p->mesh_id = s->mesh_id;
        p->face_id = s->face_id;
        for (uint32_t j = 0; j < s->degree; j++)
            memcpy(out->verts + 3 * (size_t)(v + j), s->pos + 3 * (size_t)s->idx[j], 3 * sizeof(float));
        memcpy(out->normals + 3 * i, s->ng, 3 * sizeof(float));
        v += s->degree;
    }
    ph__free(a, box, n * 6 * sizeof(float));
    ph__free(a, cent, n * 3 * sizeof(float));
    ph__free(a, idx, n * sizeof(uint32_t));
    ph__free(a, tmp, tmp_nodes * sizeof(ph_bvh_node));
    {
        const ph_status st = ph__bvh_build_wide(out, a, err);
        if (st != PH_OK)
            ph__bvh_free(out, a);
        return st;
    }

oom:
    ph__free(a, box, n * 6 * sizeof(float));
    ph__free(a, cent, n * 3 * sizeof(float));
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
    const float dmax = fmaxf(fabsf(d[0]), fmaxf(fabsf(d[1]), fabsf(d[2])));
    for (int a = 0; a < 3; a++) {
        br->inv[a] = 1.0f / d[a]; /* +-0 gives +-inf, which the slab test expects */
        /* A ray parallel to a slab projects that axis exactly up to the one
         * subtraction that the box padding covers: no widening there. */
        br->slack[a] = d[a] != 0.0f ? PH_BVH_PROJ_SLACK * dmax * fabsf(br->inv[a]) : 0.0f;
    }
}

/* Conservative slab test against [tmin, tmax]. The near plane of each slab is
 * chosen by the sign of the direction (a -0 direction picks as -inf does), so
 * a ray parallel to a slab and lying in its boundary plane produces NaN only
 * in a term that the comparisons then ignore: the box is not culled. */
static inline bool slab(const ph_bvh_ray *br, const ph_bvh_node *nd, float tmin, float tmax,
                        float *tnear)
{
    float tn = tmin, tf = INFINITY;
    for (int a = 0; a < 3; a++) {
        const bool neg = signbit(br->inv[a]);
        float t0 = ((neg ? nd->hi[a] : nd->lo[a]) - br->org[a]) * br->inv[a];
        float t1 = ((neg ? nd->lo[a] : nd->hi[a]) - br->org[a]) * br->inv[a];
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

#define hit_before ph__bvh_hit_before
#define leaf_test ph__bvh_leaf_test

static inline bool public_hit_before(const ph_hit *a, const ph_hit *b)
{
    if (a->t != b->t)
        return a->t < b->t;
    return a->mesh_id != b->mesh_id ? a->mesh_id < b->mesh_id : a->face_id < b->face_id;
}

void ph__bvh_hit_fill(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_hit *bh, ph_hit *out)
{
    const ph_bvh_prim *p = &bvh->prims[bh->prim];
    const float *ng = bvh->normals + 3 * (size_t)bh->prim;
    out->t = bh->t;
    out->mesh_id = p->mesh_id;
    out->face_id = p->face_id;
    out->ng.x = ng[0];
    out->ng.y = ng[1];
    out->ng.z = ng[2];
    out->winding = (int8_t)(bh->winding > 127 ? 127 : bh->winding < -127 ? -127 : bh->winding);
    out->reserved = 0;
    if (p->degree == 3) {
        out->u = bh->u;
        out->v = bh->v;
        out->fan = 0;
    } else {
        ph__bvh_fan_weights(rs, bvh->verts + 3 * (size_t)p->vstart, p->degree, bh->winding,
                            &out->fan, &out->u, &out->v);
    }
}

typedef struct stack_item {
    uint32_t node;
    float    tnear;
} stack_item;

enum { MODE_CLOSEST, MODE_ANY, MODE_ALL, MODE_VISIT };

/* One traversal loop for the three queries; `mode` is a constant at each call
 * site, so the compiler specialises it. */
static inline size_t traverse(const ph_bvh *bvh, const ph_rs_ray *rs0, const ph_bvh_ray *br,
                              ph_fill_rule rule, int mode, ph_bvh_hit *hits, ph_hit *all,
                              size_t capacity, ph_trace_stats *stats, ph_bvh_visit_fn visit,
                              void *user)
{
    if (bvh->node_count == 0)
        return 0;
    ph_rs_ray rs = *rs0;
    const ph_bvh_node *nodes = bvh->nodes;
    uint64_t visited = 0, boxes = 1, tested = 0;
    size_t found = 0;
    stack_item stack[PH_BVH_STACK_SIZE];
    size_t sp = 0;
    uint32_t cur = 0;
    float tn;
    const float cull_tmin = rs.tmin - fabsf(rs.tmin) * PH_BVH_CULL_SLACK;
    float cull_tmax = rs.tmax + fabsf(rs.tmax) * PH_BVH_CULL_SLACK;
    if (!slab(br, &nodes[0], cull_tmin, cull_tmax, &tn))
        goto done;
    for (;;) {
        const ph_bvh_node *nd = &nodes[cur];
        visited++;
        if (nd->count) {
            const uint32_t end = nd->first + nd->count;
            for (uint32_t k = nd->first; k < end; k++) {
                ph_bvh_hit h;
                tested++;
                if (!leaf_test(bvh, &rs, k, rule, &h))
                    continue;
                if (mode == MODE_ANY) {
                    if (hits)
                        hits[0] = h;
                    found = 1;
                    goto done;
                } else if (mode == MODE_CLOSEST) {
                    if (!found || hit_before(bvh, &h, &hits[0])) {
                        hits[0] = h;
                        found = 1;
                        rs.tmax = h.t; /* closed interval: ties still reach the leaves */
                        cull_tmax = h.t + fabsf(h.t) * PH_BVH_CULL_SLACK;
                    }
                } else if (mode == MODE_VISIT) {
                    found++;
                    if (!visit(user, bvh, &h))
                        goto done;
                } else {
                    /* Keep the `capacity` nearest in order; count them all. */
                    found++;
                    if (capacity == 0)
                        continue;
                    ph_hit full;
                    ph__bvh_hit_fill(bvh, &rs, &h, &full);
                    size_t m = found - 1 < capacity ? found - 1 : capacity;
                    if (m == capacity && !public_hit_before(&full, &all[m - 1]))
                        continue;
                    size_t pos = m < capacity ? m : capacity - 1;
                    while (pos > 0 && public_hit_before(&full, &all[pos - 1])) {
                        all[pos] = all[pos - 1];
                        pos--;
                    }
                    all[pos] = full;
                }
            }
        } else {
            const uint32_t l = nd->first;
            float tl, tr;
            const bool hl = slab(br, &nodes[l], cull_tmin, cull_tmax, &tl);
            const bool hr = slab(br, &nodes[l + 1], cull_tmin, cull_tmax, &tr);
            boxes += 2;
            if (hl && hr) {
                if (tr < tl) {
                    stack[sp].node = l;
                    stack[sp].tnear = tl;
                    cur = l + 1;
                } else {
                    stack[sp].node = l + 1;
                    stack[sp].tnear = tr;
                    cur = l;
                }
                sp++;
                continue;
            }
            if (hl) {
                cur = l;
                continue;
            }
            if (hr) {
                cur = l + 1;
                continue;
            }
        }
        /* Pop, skipping boxes that a closer hit has since put out of reach. */
        for (;;) {
            if (sp == 0)
                goto done;
            sp--;
            if (stack[sp].tnear <= cull_tmax) {
                cur = stack[sp].node;
                break;
            }
        }
    }
done:
    if (stats) {
        stats->rays++;
        stats->nodes_visited += visited;
        stats->boxes_tested += boxes;
        stats->primitives_tested += tested;
    }
    return found;
}

PH_FLATTEN bool ph__bvh_closest(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                     ph_fill_rule rule, ph_bvh_hit *hit, ph_trace_stats *stats)
{
    if (bvh->wide_trace)
        return bvh->wide_trace(bvh, rs, br, rule, 0, hit, stats);
    return traverse(bvh, rs, br, rule, MODE_CLOSEST, hit, NULL, 0, stats, NULL, NULL) != 0;
}

PH_FLATTEN bool ph__bvh_any(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                 ph_fill_rule rule, ph_bvh_hit *hit, ph_trace_stats *stats)
{
    if (bvh->wide_trace)
        return bvh->wide_trace(bvh, rs, br, rule, 1, hit, stats);
    return traverse(bvh, rs, br, rule, MODE_ANY, hit, NULL, 0, stats, NULL, NULL) != 0;
}

PH_FLATTEN size_t ph__bvh_all(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                   ph_fill_rule rule, ph_hit *hits, size_t capacity)
{
    return traverse(bvh, rs, br, rule, MODE_ALL, NULL, hits, capacity, NULL, NULL, NULL);
}

PH_FLATTEN size_t ph__bvh_visit(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                                ph_fill_rule rule, ph_bvh_visit_fn visit, void *user)
{
    return traverse(bvh, rs, br, rule, MODE_VISIT, NULL, NULL, 0, NULL, visit, user);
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
