/*
 * bvh_wide.c - the 8-wide BVH: collapse of the binary SAH tree, triangle leaf
 * blocks, the scalar reference traversal, and the run-time choice of kernel.
 *
 * Collapse: the binary tree's nodes are grouped into wide nodes by the
 * SAH-optimal dynamic programme of Ylitie, Karras & Laine (below), which also
 * makes small binary subtrees single leaves; the binary build therefore
 * splits down to one block (bvh.c). The children's boxes are the binary
 * nodes' padded boxes, so every slab test of the wide tree is the
 * conservative test of bvh.c, lane by lane. A leaf of triangles has its
 * triangles transposed into blocks of PH_WIDE_LANES, a leaf of polygons of
 * one degree from 4 to PH_POLY_MAX_DEGREE into polygon blocks (see
 * bvh_wide_simd.h for the kernels' lane tests, bit-identical to the shared
 * scalar kernel); other leaves keep records and corner copies. The collapse
 * makes the wide nodes in the order of one depth-first walk, its large
 * subtrees as tasks that start at the node and leaf slots the walk would give
 * them (the plan counts each subtree's nodes and leaves); the leaves' blocks
 * and records are then handed out in that order and filled in a parallel
 * loop, each into its own slots, so the bytes do not depend on the thread
 * count.
 *
 * The scalar reference tests one child box and one primitive at a time with
 * the shared kernels; closest hit visits children nearest first, any hit stops
 * at the first hit. The visitor (every hit, for crossing counts and all-hit
 * lists) walks the same tree without order or culling against a best hit.
 * Kernels are chosen once per scene, at build, from the CPU's features
 * (__builtin_cpu_supports), the scalar one when PH_FORCE_SCALAR=1 is in the
 * environment or the library was configured with PH_FORCE_SCALAR.
 */
#include "accel/bvh.h"

#include "core/internal.h"
#include "geom/internal.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if defined(PH_HAVE_OPENMP)
#  define PH_OMP(x) _Pragma(#x)
#else
#  define PH_OMP(x)
#endif

/* ---------------------------------------------------------------- build */

static double node_area(const ph_bvh_node *nd)
{
    const double dx = (double)nd->hi[0] - nd->lo[0], dy = (double)nd->hi[1] - nd->lo[1],
                 dz = (double)nd->hi[2] - nd->lo[2];
    return dx * dy + dy * dz + dz * dx;
}

/* A leaf whose blocks (or records and corners) are filled after the
 * collapse: the collapse notes the leaves in its own fixed order, and
 * leaves_place hands out their slots in that order, so the fill can run over
 * threads and still write the same bytes. */
typedef struct wide_leaf {
    uint32_t first;        /* its primitives, leaf-order positions [first, first + count) */
    uint8_t  count;
    uint8_t  kind;         /* LEAF_RECORDS, LEAF_TRIANGLES or LEAF_POLYGONS */
    uint32_t at;           /* where its reference goes: wide node * PH_WIDE + slot */
    uint32_t dst;          /* its first triangle block or polygon unit, or first record */
    uint32_t vstart;       /* first corner in verts (records only); UINT32_MAX for blocks */
    uint32_t degree;       /* blocks: the corners of each of its faces (3: triangle blocks) */
} wide_leaf;

/* How a leaf stores its primitives: triangle blocks when all are triangles,
 * polygon blocks when all have one degree from 4 to PH_POLY_MAX_DEGREE, else
 * records and corner copies. */
enum { LEAF_RECORDS, LEAF_TRIANGLES, LEAF_POLYGONS };

static int leaf_kind(const uint32_t *degree, const ph_bvh_node *c)
{
    const uint32_t d = degree[c->first];
    for (uint32_t i = 1; i < c->count; i++)
        if (degree[c->first + i] != d)
            return LEAF_RECORDS;
    return d == 3 ? LEAF_TRIANGLES : d <= PH_POLY_MAX_DEGREE ? LEAF_POLYGONS : LEAF_RECORDS;
}

/* Fills the blocks of a block leaf whose primitives, all of degree d, are at
 * leaf-order positions [first, first + count): triangle blocks from `block`
 * (d = 3) or polygon blocks from unit `block`. Lanes past the leaf's
 * primitives repeat its last one. */
static void fill_block_leaf(ph_bvh *bvh, const ph_bvh_source *src, const uint32_t *order, const uint32_t *piece,
                            uint32_t d, uint32_t block, uint32_t first, uint32_t count)
{
    const uint32_t units = d == 3 ? 0 : ph__poly_block_units(d);
    for (uint32_t i = 0; i < count; i += PH_WIDE_LANES) {
        const uint32_t k = i / PH_WIDE_LANES;
        ph_tri_block *tb = d == 3 ? &bvh->blocks[block + k] : NULL;
        uint32_t *pb = d == 3 ? NULL : bvh->pblocks + ((size_t)block + (size_t)k * units) * PH_POLY_UNIT_WORDS;
        if (pb) {
            memset(pb, 0, units * PH_POLY_UNIT_WORDS * sizeof *pb);
            pb[0] = d;
        }
        uint32_t *mesh_id = tb ? tb->mesh_id : pb + 4 + 12 * d, *face_id = tb ? tb->face_id : pb + 8 + 12 * d;
        for (uint32_t l = 0; l < PH_WIDE_LANES; l++) {
            const uint32_t p = first + (i + l < count ? i + l : count - 1);
            const ph_bvh_source *s = &src[order[p]];
            mesh_id[l] = s->mesh_id;
            face_id[l] = s->face_id;
            if (piece) {
                const size_t lane = d == 3 ? ((size_t)block + k) * PH_WIDE_LANES + l
                                           : (bvh->block_count + block + (size_t)k * units) * PH_WIDE_LANES + l;
                bvh->lane_piece[lane] = piece[order[p]];
            }
            for (uint32_t c = 0; c < d; c++) {
                const float *v = s->pos + 3 * (size_t)s->idx[c];
                for (uint32_t a = 0; a < 3; a++) {
                    float *row = tb ? tb->v[c][a] : (float *)(void *)(pb + 4 + 12 * c + 4 * a);
                    row[l] = v[a];
                }
            }
        }
    }
}

/* The slots the leaves take, in order: triangle blocks, polygon block
 * units, records and corners. */
typedef struct leaf_slots {
    size_t blocks, punits, prims, verts;
    size_t quad_blocks; /* polygon blocks of degree 4 */
} leaf_slots;

/* Hands out the slots of leaves[0 .. n) in order and sets each leaf's
 * reference in its wide node: triangles and polygons of one degree go to
 * blocks; otherwise the corners get copied to the vertex stream. The copies
 * are made later by fill_leaf. The counts can pass the references' index
 * limit; the caller checks them before anything reads the references. */
static void leaves_place(ph_wide_node *wide, wide_leaf *leaves, size_t n, const uint32_t *degree,
                         leaf_slots *ls)
{
    memset(ls, 0, sizeof *ls);
    for (size_t i = 0; i < n; i++) {
        wide_leaf *l = &leaves[i];
        const size_t nblocks = ((size_t)l->count + PH_WIDE_LANES - 1) / PH_WIDE_LANES;
        uint32_t ref = PH_WIDE_LEAF | (uint32_t)(l->count - 1u) << PH_WIDE_COUNT_SHIFT;
        if (l->kind == LEAF_TRIANGLES) {
            l->dst = (uint32_t)ls->blocks;
            l->vstart = UINT32_MAX;
            ref |= PH_WIDE_BLOCKS;
            ls->blocks += nblocks;
        } else if (l->kind == LEAF_POLYGONS) {
            l->dst = (uint32_t)ls->punits;
            l->vstart = UINT32_MAX;
            ref |= PH_WIDE_BLOCKS | PH_WIDE_POLYS;
            ls->punits += nblocks * ph__poly_block_units(l->degree);
            if (l->degree == 4)
                ls->quad_blocks += nblocks;
        } else {
            l->dst = (uint32_t)ls->prims;
            l->vstart = (uint32_t)ls->verts;
            ls->prims += l->count;
            for (uint32_t k = 0; k < l->count; k++)
                ls->verts += degree[l->first + k];
        }
        wide[l->at / PH_WIDE].ref[l->at % PH_WIDE] = ref | (l->dst & PH_WIDE_INDEX_MASK);
    }
}

/* The fill gathers through two levels of indices (source, then its corner
 * indices, then the positions), each a likely cache miss on large meshes;
 * each level is prefetched this many leaves ahead, so the loads overlap. */
#define PH_WIDE_PREFETCH_SRC 12    /* leaves ahead: the sources */
#define PH_WIDE_PREFETCH_IDX 8     /* ... their corner index runs */
#define PH_WIDE_PREFETCH_POS 4     /* ... their corners' positions */

#if defined(__GNUC__)
#  define PH_PREFETCH(p) __builtin_prefetch(p)
#else
#  define PH_PREFETCH(p) ((void)(p))
#endif

/* Prefetches level `what` (0 sources, 1 index runs, 2 positions) of leaf l;
 * the levels after the first read what the earlier ones fetched. */
static inline void prefetch_leaf(const ph_bvh_source *src, const uint32_t *order, const wide_leaf *l, int what)
{
    for (uint32_t i = 0; i < l->count; i++) {
        const ph_bvh_source *s = &src[order[l->first + i]];
        if (what == 0) {
            PH_PREFETCH(s);
        } else if (what == 1) {
            PH_PREFETCH(s->idx);
        } else {
            const uint32_t m = s->degree < 4 ? s->degree : 4;
            for (uint32_t c = 0; c < m; c++)
                PH_PREFETCH(s->pos + 3 * (size_t)s->idx[c]);
        }
    }
}

/* Copies leaf l's triangles or polygons into its blocks, or makes its
 * records and copies their corners. */
static void fill_leaf(ph_bvh *bvh, const ph_bvh_source *src, const uint32_t *order, const uint32_t *piece,
                      const wide_leaf *l)
{
    if (l->vstart == UINT32_MAX) {
        fill_block_leaf(bvh, src, order, piece, l->degree, l->dst, l->first, l->count);
        return;
    }
    uint32_t v = l->vstart;
    for (uint32_t i = 0; i < l->count; i++) {
        ph_bvh_prim *p = &bvh->prims[l->dst + i];
        const ph_bvh_source *s = &src[order[l->first + i]];
        p->vstart = v;
        p->degree = s->degree;
        p->mesh_id = s->mesh_id;
        p->face_id = s->face_id;
        /* The unit Newell normal, as the scene's zero-area test computes the
         * Newell normal (only records keep theirs; block lanes recompute it). */
        double nd[3];
        if (s->degree == 3)
            ph__newell_normal_tri_d(s->pos + 3 * (size_t)s->idx[0], s->pos + 3 * (size_t)s->idx[1],
                                    s->pos + 3 * (size_t)s->idx[2], nd);
        else
            ph__newell_normal_indexed_d(s->pos, s->idx, s->degree, nd);
        ph__bvh_unit_normal(nd, p->ng);
        p->piece = piece ? piece[order[l->first + i]] : PH_BVH_NO_PIECE;
        for (uint32_t j = 0; j < p->degree; j++)
            memcpy(bvh->verts + 3 * ((size_t)v + j), s->pos + 3 * (size_t)s->idx[j], 3 * sizeof(float));
        v += p->degree;
    }
}

static void node_clear(ph_wide_node *wn)
{
    memset(wn, 0, sizeof *wn);
    for (int r = 0; r < 6; r++)
        for (uint32_t k = 0; k < PH_WIDE; k++)
            wn->b[r][k] = r & 1 ? -INFINITY : INFINITY;
    for (uint32_t k = 0; k < PH_WIDE; k++)
        wn->ref[k] = PH_WIDE_EMPTY;
}

static void node_set_box(ph_wide_node *wn, uint32_t k, const ph_bvh_node *c)
{
    for (int a = 0; a < 3; a++) {
        wn->b[2 * a][k] = c->lo[a];
        wn->b[2 * a + 1][k] = c->hi[a];
    }
}

/* Fills wn->order (see ph_wide_node) once its n boxes are set: for each
 * octant, the used slots by the sum over the axes of their boxes' lo + hi,
 * each negated where the octant's direction is negative (twice the centre's
 * coordinate along the octant's diagonal), then the unused ones. A ray of
 * that octant takes its hit children in this order instead of sorting their
 * entry distances, as the GPU traversal of Ylitie, Karras & Laine
 * ("Efficient incoherent ray traversal on GPUs through compressed wide
 * BVHs", HPG 2017, section 4) does by placing the children; here each node
 * keeps all 8 orders. It decides only the order of the visits. The slots are
 * sorted by Batcher's odd-even merge network of 19 compare-exchanges, without
 * branches (a sort's compares mispredict on such data); the opposite octant
 * o ^ 7 negates every key exactly, so its order is the reverse. */
#define ORDER_CX(i, j)                                                            \
    do {                                                                          \
        const bool sw_ = key[j] < key[i];                                         \
        const double ki_ = key[i], kj_ = key[j];                                  \
        const uint32_t si_ = slot[i], sj_ = slot[j];                              \
        key[i] = sw_ ? kj_ : ki_;                                                 \
        key[j] = sw_ ? ki_ : kj_;                                                 \
        slot[i] = sw_ ? sj_ : si_;                                                \
        slot[j] = sw_ ? si_ : sj_;                                                \
    } while (0)

static void node_set_order(ph_wide_node *wn)
{
    const uint32_t n = wn->n;
    for (uint32_t o = 0; o < 4; o++) {
        /* Unused slots key +inf, after every used one. */
        double key[PH_WIDE];
        uint32_t slot[PH_WIDE];
        for (uint32_t k = 0; k < PH_WIDE; k++) {
            double sum = 0.0;
            for (uint32_t a = 0; a < 3; a++) {
                const double c = (double)wn->b[2 * a][k] + (double)wn->b[2 * a + 1][k];
                sum += o >> a & 1u ? -c : c;
            }
            key[k] = k < n ? sum : INFINITY;
            slot[k] = k;
        }
        ORDER_CX(0, 1); ORDER_CX(2, 3); ORDER_CX(4, 5); ORDER_CX(6, 7);
        ORDER_CX(0, 2); ORDER_CX(1, 3); ORDER_CX(4, 6); ORDER_CX(5, 7);
        ORDER_CX(1, 2); ORDER_CX(5, 6);
        ORDER_CX(0, 4); ORDER_CX(1, 5); ORDER_CX(2, 6); ORDER_CX(3, 7);
        ORDER_CX(2, 4); ORDER_CX(3, 5);
        ORDER_CX(1, 2); ORDER_CX(3, 4); ORDER_CX(5, 6);
        uint32_t w = 0, wr = 0;
        for (uint32_t j = 0; j < PH_WIDE; j++) {
            w |= slot[j] << (3 * j);
            wr |= slot[j < n ? n - 1 - j : j] << (3 * j);
        }
        for (uint32_t i = 0; i < 3; i++) {
            wn->order[3 * o + i] = (uint8_t)(w >> (8 * i));
            wn->order[3 * (o ^ 7u) + i] = (uint8_t)(wr >> (8 * i));
        }
    }
}
#undef ORDER_CX

/* ------------------------------------------------------------ SAH-optimal collapse
 *
 * Which binary nodes become the children of each wide node is chosen by the
 * dynamic programme of Ylitie, Karras & Laine, "Efficient Incoherent Ray
 * Traversal on GPUs Through Compressed Wide BVHs" (HPG 2017, section 3.1),
 * which minimises the wide tree's SAH cost over the ways of collapsing the
 * binary tree, a binary subtree of at most PH_BVH_MAX_LEAF_SIZE primitives also
 * becoming one leaf. With C(n, i) the least cost of the subtree at n when it
 * may fill i child slots of its wide parent:
 *   C(n, 1) = min(leaf(n), A(n) c_node + D(n, PH_WIDE)),
 *   C(n, i) = min(C(n, i - 1), D(n, i)) for i > 1,
 *   D(n, j) = min over 0 < k < j of C(left, k) + C(right, j - k),
 * where leaf(n) = A(n) c_prim blocks(n) (the build's own leaf cost; a binary
 * leaf is always a leaf). The costs live on the recursion's stack; each
 * binary node keeps its choices, PH_WIDE + 2 bytes. */
#define PLAN_LEAF 0         /* plan[n][PLAN_LEAF]: 1 if n in one slot is a leaf */
#define PLAN_INNER (PH_WIDE + 1) /* plan[n][PLAN_INNER]: slots of n's left child when n is a wide node */

typedef uint8_t collapse_plan[PH_WIDE + 2]; /* [i], 2 <= i <= PH_WIDE: left child's slots when
                                               n fills i slots (0: n takes one slot) */

/* What the subtree at a binary node of depth <= PH_WIDE_TOP_DEPTH makes as
 * one wide node (its own included) and its leaves, for the collapse's tasks.
 * Indexed by the node's path: 1 for the root, 2 p and 2 p + 1 for the
 * children of p. */
#define PH_WIDE_TOP_DEPTH 12
#define PH_WIDE_TOP_PATHS (2u << PH_WIDE_TOP_DEPTH)
typedef struct plan_top {
    uint32_t wide, leaves;
} plan_top;

/* The path of child `side` (0 left, 1 right) of the node of path `path`; 0
 * below the table (and below a node without a path). */
static inline uint32_t path_child(uint32_t path, uint32_t side)
{
    return path && path < PH_WIDE_TOP_PATHS / 2 ? 2u * path + side : 0u;
}

static double plan_leaf_cost(double area, uint32_t n)
{
    return area * PH_BVH_INTERSECT_COST * (double)((n + PH_WIDE_LANES - 1) / PH_WIDE_LANES);
}

/* What plan_node gives for each number of slots i: the least cost, and the
 * wide nodes and leaves that the collapse then makes (index i - 1). */
typedef struct plan_costs {
    double   cost[PH_WIDE];
    uint32_t wide[PH_WIDE], leaves[PH_WIDE];
} plan_costs;

/* Plans the subtree at binary node b (depth `depth`, path `path` as in
 * plan_top, 0 below PH_WIDE_TOP_DEPTH): its choices into plan[b] (and its
 * descendants'), its costs and counts into *pc, its primitive count into
 * *count, and at paths within the table what it makes as one wide node into
 * top[path]. Above depth PH_WIDE_PLAN_TASK_DEPTH the left subtree is a task
 * (each subtree writes only its own nodes' plans and paths, so the plan is
 * the same for any number of threads). */
static void plan_node(const ph_bvh_node *nodes, collapse_plan *plan, plan_top *top, uint32_t b, uint32_t path,
                      plan_costs *pc, uint32_t *count, uint32_t depth)
{
    const ph_bvh_node *nd = &nodes[b];
    const double area = node_area(nd);
    if (nd->count) {
        *count = nd->count;
        plan[b][PLAN_LEAF] = 1;
        for (uint32_t i = 0; i < PH_WIDE; i++) {
            pc->cost[i] = plan_leaf_cost(area, nd->count);
            pc->wide[i] = 0;
            pc->leaves[i] = 1;
        }
        if (path)
            top[path] = (plan_top){ 0, 1 };
        return;
    }
    plan_costs l, r;
    uint32_t nl, nr;
    const uint32_t left = nd->first, next = depth + 1;
    const uint32_t lp = path_child(path, 0), rp = path_child(path, 1);
    if (depth < PH_WIDE_PLAN_TASK_DEPTH) {
        PH_OMP(omp task default(none) firstprivate(nodes, plan, top, left, lp, next) shared(l, nl))
        plan_node(nodes, plan, top, left, lp, &l, &nl, next);
        plan_node(nodes, plan, top, left + 1, rp, &r, &nr, next);
        PH_OMP(omp taskwait)
    } else {
        plan_node(nodes, plan, top, left, lp, &l, &nl, next);
        plan_node(nodes, plan, top, left + 1, rp, &r, &nr, next);
    }
    *count = nl + nr;
    double dist[PH_WIDE + 1];
    uint8_t arg[PH_WIDE + 1];
    for (uint32_t j = 2; j <= PH_WIDE; j++) {
        dist[j] = INFINITY;
        arg[j] = 1;
        for (uint32_t k = 1; k < j; k++) {
            const double c = l.cost[k - 1] + r.cost[j - k - 1];
            if (c < dist[j]) {
                dist[j] = c;
                arg[j] = (uint8_t)k;
            }
        }
    }
    const double c_inner = area * PH_BVH_TRAVERSAL_COST + dist[PH_WIDE];
    const double c_leaf = *count <= PH_BVH_MAX_LEAF_SIZE ? plan_leaf_cost(area, *count) : INFINITY;
    uint8_t *p = plan[b];
    p[PLAN_LEAF] = c_leaf <= c_inner;
    p[PLAN_INNER] = arg[PH_WIDE];
    /* As one wide node over its children's slots, and in one slot: that or
     * a leaf. */
    const uint32_t kw = arg[PH_WIDE];
    const plan_top as_node = { 1u + l.wide[kw - 1] + r.wide[PH_WIDE - kw - 1],
                               l.leaves[kw - 1] + r.leaves[PH_WIDE - kw - 1] };
    if (path)
        top[path] = as_node;
    pc->cost[0] = c_leaf <= c_inner ? c_leaf : c_inner;
    pc->wide[0] = c_leaf <= c_inner ? 0u : as_node.wide;
    pc->leaves[0] = c_leaf <= c_inner ? 1u : as_node.leaves;
    p[1] = 0;
    for (uint32_t i = 2; i <= PH_WIDE; i++) {
        if (dist[i] < pc->cost[i - 2]) {
            pc->cost[i - 1] = dist[i];
            pc->wide[i - 1] = l.wide[arg[i] - 1] + r.wide[i - arg[i] - 1];
            pc->leaves[i - 1] = l.leaves[arg[i] - 1] + r.leaves[i - arg[i] - 1];
            p[i] = arg[i];
        } else {
            /* No better than in i - 1 slots: the same split, which
             * plan_gather then takes with its right child in one slot
             * more, so the counts are those of that split with i slots
             * (the cost is the same, C being non-increasing in the slots). */
            const uint32_t k = p[i - 1];
            pc->cost[i - 1] = pc->cost[i - 2];
            pc->wide[i - 1] = k ? l.wide[k - 1] + r.wide[i - k - 1] : pc->wide[0];
            pc->leaves[i - 1] = k ? l.leaves[k - 1] + r.leaves[i - k - 1] : pc->leaves[0];
            p[i] = p[i - 1];
        }
    }
}

/* The binary nodes that fill at most `slots` slots for the subtree at b (of
 * path `path`, as in plan_top), in order, into kids[*n ..]; leaf[k]: whether
 * kid k is a leaf, kpath[k] its path. */
static void plan_gather(const ph_bvh_node *nodes, const collapse_plan *plan, uint32_t b, uint32_t path,
                        uint32_t slots, uint32_t *kids, bool *leaf, uint32_t *kpath, uint32_t *n)
{
    const uint32_t k = nodes[b].count || slots < 2 ? 0u : plan[b][slots];
    if (k == 0) {
        kids[*n] = b;
        leaf[*n] = plan[b][PLAN_LEAF] != 0;
        kpath[*n] = path;
        (*n)++;
        return;
    }
    const uint32_t lp = path_child(path, 0), rp = path_child(path, 1);
    plan_gather(nodes, plan, nodes[b].first, lp, k, kids, leaf, kpath, n);
    plan_gather(nodes, plan, nodes[b].first + 1, rp, slots - k, kids, leaf, kpath, n);
}

/* The first primitive and the number of primitives of the subtree at b
 * (contiguous in leaf order: the build partitions in place). */
static void subtree_range(const ph_bvh_node *nodes, uint32_t b, uint32_t *first, uint32_t *count)
{
    uint32_t lo = b, hi = b;
    while (!nodes[lo].count)
        lo = nodes[lo].first;
    while (!nodes[hi].count)
        hi = nodes[hi].first + 1;
    *first = nodes[lo].first;
    *count = nodes[hi].first + nodes[hi].count - nodes[lo].first;
}

/* What the collapse reads, and the arrays it writes: each walk writes only
 * the wide nodes and leaf entries from its own first ones. */
typedef struct collapse_ctx {
    const ph_bvh_node   *nodes;  /* the binary tree */
    const collapse_plan *plan;
    const plan_top      *top;
    const uint32_t      *degree; /* corners of each primitive, in leaf order */
    ph_wide_node        *wide;   /* the wide nodes, made in place (ph_bvh.wide) */
    wide_leaf           *leaves; /* every leaf, in the walk's order */
} collapse_ctx;

/* A walk's next wide node and next leaf entry. */
typedef struct collapse_at {
    uint32_t wide, leaf;
} collapse_at;

/* An inner child that collapse_node made: its binary node, path and wide node. */
typedef struct collapse_kid {
    uint32_t b, path, w;
} collapse_kid;

/* The leaf entry of leaf child `slot` of wide node w: the binary subtree at b
 * (its primitives are contiguous in leaf order: the build partitions in
 * place). Its slots come later (leaves_place). */
static void leaf_note(const collapse_ctx *cc, collapse_at *at, uint32_t b, uint32_t w, uint32_t slot)
{
    ph_bvh_node range = cc->nodes[b];
    subtree_range(cc->nodes, b, &range.first, &range.count);
    wide_leaf *l = &cc->leaves[at->leaf++];
    l->first = range.first;
    l->count = (uint8_t)range.count;
    l->kind = (uint8_t)leaf_kind(cc->degree, &range);
    l->at = w * PH_WIDE + slot;
    l->degree = cc->degree[range.first];
}

/* Fills wide node w from binary inner node b (path `path`) as planned; its
 * inner children, in slot order, into kids[] (returns how many), each with
 * the wide node it will fill. The inner children take the node's first slots
 * and the next wide nodes, the leaves the slots after them, each in the
 * plan's order (ph_wide_node.inner). */
static uint32_t collapse_node(const collapse_ctx *cc, collapse_at *at, uint32_t b, uint32_t path, uint32_t w,
                              collapse_kid kids[PH_WIDE])
{
    const ph_bvh_node *nodes = cc->nodes;
    uint32_t kb[PH_WIDE], kp[PH_WIDE];
    bool leaf[PH_WIDE];
    uint32_t n = 0, inner = 0;
    const uint32_t k = cc->plan[b][PLAN_INNER];
    const uint32_t lp = path_child(path, 0), rp = path_child(path, 1);
    plan_gather(nodes, cc->plan, nodes[b].first, lp, k, kb, leaf, kp, &n);
    plan_gather(nodes, cc->plan, nodes[b].first + 1, rp, PH_WIDE - k, kb, leaf, kp, &n);
    ph_wide_node *wn = &cc->wide[w];
    node_clear(wn);
    wn->n = (uint16_t)n;
    uint32_t used = 0;
    for (int pass = 0; pass < 2; pass++) { /* the inner children, then the leaves */
        for (uint32_t c = 0; c < n; c++) {
            if (leaf[c] != (pass == 1))
                continue;
            node_set_box(wn, used, &nodes[kb[c]]);
            if (leaf[c]) {
                leaf_note(cc, at, kb[c], w, used);
            } else {
                const uint32_t kw = at->wide++;
                wn->ref[used] = ph__wide_ref_of(kw);
                kids[inner++] = (collapse_kid){ kb[c], kp[c], kw };
            }
            used++;
        }
    }
    wn->inner = (uint16_t)inner;
    return inner;
}

/* Collapses the subtree of wide node w (binary node b) depth first, the last
 * inner child first, on one thread: its nodes and leaves go from *at on. The
 * work stack holds, while a node at wide depth d is collapsed, at most
 * PH_WIDE - 1 siblings for each of its d ancestors and its own PH_WIDE
 * children, and d is below the binary tree's depth (< PH_BVH_STACK_SIZE). */
static void collapse_walk(const collapse_ctx *cc, collapse_at *at, uint32_t b, uint32_t path, uint32_t w)
{
    collapse_kid work[PH_WIDE * PH_BVH_STACK_SIZE];
    size_t wp = 0;
    work[wp++] = (collapse_kid){ b, path, w };
    while (wp) {
        const collapse_kid cur = work[--wp];
        wp += collapse_node(cc, at, cur.b, cur.path, cur.w, &work[wp]);
    }
}

/* collapse_walk's nodes and leaves, in its order, with the subtrees of inner
 * children that make PH_WIDE_COLLAPSE_TASK_MIN wide nodes or more as tasks:
 * the plan's counts (plan_top) give each child's first node and leaf as the
 * walk would reach them, the last child first. */
static void collapse_tree(const collapse_ctx *cc, collapse_at at, uint32_t b, uint32_t path, uint32_t w)
{
    collapse_kid kids[PH_WIDE];
    uint32_t c = collapse_node(cc, &at, b, path, w, kids);
    while (c--) {
        const collapse_kid k = kids[c];
        if (k.path && cc->top[k.path].wide >= PH_WIDE_COLLAPSE_TASK_MIN) {
            const collapse_at from = at;
            PH_OMP(omp task default(none) firstprivate(cc, from, k))
            collapse_tree(cc, from, k.b, k.path, k.w);
            at.wide += cc->top[k.path].wide - 1u;
            at.leaf += cc->top[k.path].leaves;
        } else {
            collapse_walk(cc, &at, k.b, k.path, k.w);
        }
    }
}

void ph__bvh_free_wide(ph_bvh *bvh, const ph_allocator *a)
{
    ph__region_free(a, &bvh->wide_region);
    ph__region_free(a, &bvh->blocks_region);
    ph__region_free(a, &bvh->pblocks_region);
    if (bvh->verts)
        ph__free(a, bvh->verts, bvh->vert_count * 3 * sizeof(float));
    if (bvh->lane_piece)
        ph__free(a, bvh->lane_piece, bvh->lane_piece_count * sizeof *bvh->lane_piece);
    bvh->lane_piece = NULL;
    bvh->lane_piece_count = 0;
    bvh->wide = NULL;
    bvh->blocks = NULL;
    bvh->pblocks = NULL;
    bvh->verts = NULL;
    bvh->wide_count = bvh->block_count = bvh->vert_count = 0;
    bvh->punit_count = bvh->quad_block_count = 0;
    bvh->wide_trace = NULL;
    bvh->wide_query1 = NULL;
    bvh->wide_trace8 = NULL;
    bvh->wide_prepare8 = NULL;
    bvh->wide_prepare1 = NULL;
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
        bvh->wide_query1 = NULL;
        bvh->wide_trace8 = NULL;
        bvh->wide_prepare8 = NULL;
        bvh->wide_prepare1 = NULL;
        bvh->kernel_name = "scalar";
        return true;
    }
#if defined(PH_HAVE_X86_KERNELS)
    /* The SIMD kernels: an instruction set, and the single-ray query in its
     * plain or its quads form. */
    static const struct {
        const char *name;
        bool        avx512, quads;
    } simd[] = { { "avx2", false, false }, { "avx2-quads", false, true },
                 { "avx512", true, false }, { "avx512-quads", true, true } };
    __builtin_cpu_init();
    for (size_t k = 0; k < sizeof simd / sizeof simd[0]; k++) {
        if (strcmp(name, simd[k].name) != 0)
            continue;
        const bool avx512 = simd[k].avx512, quads = simd[k].quads;
        if (avx512 ? !(__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl"))
                 : !__builtin_cpu_supports("avx2"))
            return false;
        bvh->wide_trace = avx512 ? ph__wide_trace_avx512 : ph__wide_trace_avx2;
        bvh->wide_query1 = avx512 ? (quads ? ph__wide_query1_quads_avx512 : ph__wide_query1_avx512)
                                : (quads ? ph__wide_query1_quads_avx2 : ph__wide_query1_avx2);
        bvh->wide_trace8 = avx512 ? ph__wide_trace8_avx512 : ph__wide_trace8_avx2;
        bvh->wide_prepare8 = avx512 ? ph__bvh_ray_prepare8_avx512 : ph__bvh_ray_prepare8_avx2;
        bvh->wide_prepare1 = avx512 ? ph__bvh_ray_prepare1_avx512 : ph__bvh_ray_prepare1_avx2;
        bvh->kernel_name = simd[k].name;
        return true;
    }
#endif
    return false;
}

/* Frees the blocks of rel that are still held: the early ones, and with
 * `nodes` the binary tree too. */
static void release(const ph_allocator *a, ph_bvh_release *rel, bool nodes)
{
    for (int i = 0; i < PH_BVH_RELEASE_MAX; i++)
        ph__region_free(a, &rel->early[i]);
    if (nodes)
        ph__region_free(a, &rel->nodes);
}

/* Runs the collapse from the root (wide node 0, its children from wide node
 * 1 on) on up to `threads` threads, and frees rel's early blocks on the
 * calling thread meanwhile (the same nodes for any number of threads). */
static void collapse_all(const collapse_ctx *cc, ph_bvh_release *rel, int threads, bool parallel,
                         const ph_allocator *a)
{
    (void)threads;
    (void)parallel;
    PH_OMP(omp parallel num_threads(threads) if(parallel) default(none) shared(cc, rel, a))
    {
        PH_OMP(omp master)
        release(a, rel, false);
        PH_OMP(omp single)
        collapse_tree(cc, (collapse_at){ 1, 0 }, 0, 1, 0);
    }
}

ph_status ph__bvh_build_wide(ph_bvh *bvh, const ph_bvh_node *nodes, size_t node_slots, const ph_bvh_source *src,
                             const uint32_t *order, const uint32_t *degree, const uint32_t *piece, int threads,
                             ph_bvh_release *rel, const ph_allocator *a, ph_error *err)
{
    if (bvh->node_count == 0) {
        release(a, rel, true);
        return PH_OK;
    }
    const bool parallel = threads > 1 && bvh->prim_count >= PH_WIDE_FILL_PARALLEL_MIN;
    ph_status st;
    collapse_ctx cc;
    memset(&cc, 0, sizeof cc);
    cc.nodes = nodes;
    cc.degree = degree;
    /* The collapse's temporaries are regions, as the build's (bvh.c); the
     * plan has a slot for each of the tree's, and like the tree it is written
     * from the front; the collapse makes at most one leaf of each binary
     * leaf. */
    ph_region leaves_r, plan_r;
    plan_top *top = ph__alloc_array(a, PH_WIDE_TOP_PATHS, sizeof *top);
    cc.leaves = ph__region_alloc(a, bvh->leaf_count, sizeof *cc.leaves, PH_WIDE_ALIGN, &leaves_r);
    collapse_plan *plan = ph__region_alloc(a, node_slots, sizeof *plan, PH_WIDE_ALIGN, &plan_r);
    cc.plan = plan;
    cc.top = top;
    if (!top || !cc.leaves || !plan)
        goto oom;
    uint32_t wide_count;
    size_t leaf_count;
    {
        plan_costs pc;
        uint32_t count;
        (void)threads;
        PH_OMP(omp parallel num_threads(threads) if(parallel) default(none) shared(nodes, plan, top, pc, count))
        PH_OMP(omp single)
        plan_node(nodes, plan, top, 0, 1, &pc, &count, 0);
        /* The root is a wide node, over one leaf when the plan makes it one. */
        wide_count = plan[0][PLAN_LEAF] ? 1u : top[1].wide;
        leaf_count = plan[0][PLAN_LEAF] ? 1u : top[1].leaves;
    }
    /* An inner child's reference (ph__wide_ref_of) keeps its top bit clear. */
    if (wide_count >= PH_WIDE_LEAF / PH_WIDE_REF_STEP) {
        st = ph__error_set(err, PH_ERROR_LIMIT, "%u wide BVH nodes exceed the limit of %u", (unsigned)wide_count,
                           (unsigned)(PH_WIDE_LEAF / PH_WIDE_REF_STEP - 1));
        goto fail;
    }
    /* The wide nodes are made in place, in an array of their exact number, so
     * that a commit of the same tree gets the mapping that the last one freed
     * (ph__region_alloc). */
    bvh->wide = ph__region_alloc(a, wide_count, sizeof(ph_wide_node), PH_WIDE_ALIGN, &bvh->wide_region);
    cc.wide = bvh->wide;
    if (!bvh->wide)
        goto oom;
    if (plan[0][PLAN_LEAF]) {
        /* A root leaf: one wide node with one leaf child. */
        collapse_at at = { 1, 0 };
        node_clear(&cc.wide[0]);
        cc.wide[0].n = 1;
        node_set_box(&cc.wide[0], 0, &nodes[0]);
        leaf_note(&cc, &at, 0, 0, 0);
    } else {
        collapse_all(&cc, rel, threads, parallel, a);
    }
    ph__region_free(a, &plan_r);
    ph__free(a, top, PH_WIDE_TOP_PATHS * sizeof *top);
    top = NULL;
    bvh->wide_count = wide_count;
    /* The leaves' slots, in the collapse's order. */
    leaf_slots ls;
    leaves_place(cc.wide, cc.leaves, leaf_count, degree, &ls);
    const size_t blocks = ls.blocks, punits = ls.punits, records = ls.prims, corners = ls.verts;
    if (blocks > PH_WIDE_INDEX_MASK || punits > PH_WIDE_INDEX_MASK || records > PH_WIDE_INDEX_MASK) {
        st = ph__error_set(err, PH_ERROR_LIMIT,
                           "%zu triangle blocks, %zu polygon block units or %zu records exceed the wide BVH "
                           "limit of %u",
                           blocks, punits, records, (unsigned)PH_WIDE_INDEX_MASK);
        goto fail;
    }
    bvh->blocks = blocks ? ph__region_alloc(a, blocks, sizeof *bvh->blocks, PH_WIDE_ALIGN, &bvh->blocks_region)
                         : NULL;
    bvh->block_count = blocks;
    bvh->pblocks = punits ? ph__region_alloc(a, punits, PH_POLY_UNIT_WORDS * sizeof(uint32_t), PH_WIDE_ALIGN,
                                             &bvh->pblocks_region)
                          : NULL;
    bvh->punit_count = punits;
    bvh->trace_bytes = (size_t)wide_count * sizeof(ph_wide_node) + blocks * sizeof(ph_tri_block) +
                       punits * PH_POLY_UNIT_WORDS * sizeof(uint32_t);
    bvh->quad_block_count = ls.quad_blocks;
    bvh->verts = corners ? ph__alloc_array(a, corners, 3 * sizeof(float)) : NULL;
    bvh->vert_count = corners;
    bvh->prims = records ? ph__region_alloc(a, records, sizeof *bvh->prims, PH_WIDE_ALIGN, &bvh->prims_region)
                         : NULL;
    if (piece && blocks + punits) {
        bvh->lane_piece_count = (blocks + punits) * PH_WIDE_LANES;
        bvh->lane_piece = ph__alloc_array(a, bvh->lane_piece_count, sizeof *bvh->lane_piece);
    }
    if ((blocks && !bvh->blocks) || (punits && !bvh->pblocks) || (corners && !bvh->verts) ||
        (records && !bvh->prims) || (bvh->lane_piece_count && !bvh->lane_piece))
        goto oom;
    {
        /* The fill gathers every corner through the permutation (cache
         * misses on large meshes); each leaf writes only its own slots. The
         * calling thread first frees what is left of rel (the binary tree,
         * which nothing reads any more), the others start filling. Then the
         * nodes' child orders. */
        ph_bvh *bv = bvh;
        const wide_leaf *leaves = cc.leaves;
        const ptrdiff_t nl = (ptrdiff_t)leaf_count, nw = (ptrdiff_t)wide_count;
        (void)threads;
        PH_OMP(omp parallel num_threads(threads) if(nl >= PH_WIDE_FILL_PARALLEL_MIN && threads > 1) \
               default(none) shared(bv, leaves, nl, nw, src, order, piece, rel, a))
        {
            PH_OMP(omp master)
            release(a, rel, true);
            PH_OMP(omp for schedule(static) nowait)
            for (ptrdiff_t i = 0; i < nw; i++)
                node_set_order(&bv->wide[i]);
            PH_OMP(omp for schedule(dynamic, PH_WIDE_FILL_CHUNK))
            for (ptrdiff_t i = 0; i < nl; i++) {
                if (i + PH_WIDE_PREFETCH_SRC < nl)
                    prefetch_leaf(src, order, &leaves[i + PH_WIDE_PREFETCH_SRC], 0);
                if (i + PH_WIDE_PREFETCH_IDX < nl)
                    prefetch_leaf(src, order, &leaves[i + PH_WIDE_PREFETCH_IDX], 1);
                if (i + PH_WIDE_PREFETCH_POS < nl)
                    prefetch_leaf(src, order, &leaves[i + PH_WIDE_PREFETCH_POS], 2);
                fill_leaf(bv, src, order, piece, &leaves[i]);
            }
        }
    }
    ph__region_free(a, &leaves_r);
    /* Only the primitives outside blocks have a record. */
    ph__bvh_select_kernel(bvh, "scalar");
    if (!env_forces_scalar()) {
        const bool quads = bvh->quad_block_count > bvh->block_count;
        if (!ph__bvh_select_kernel(bvh, quads ? "avx512-quads" : "avx512"))
            ph__bvh_select_kernel(bvh, quads ? "avx2-quads" : "avx2");
    }
    return PH_OK;
oom:
    st = ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory building the wide BVH");
fail:
    /* What is left of the temporaries (the freed ones are zeroed) and what
     * was made of the wide tree. */
    ph__region_free(a, &plan_r);
    ph__region_free(a, &leaves_r);
    ph__free(a, top, PH_WIDE_TOP_PATHS * sizeof *top);
    release(a, rel, true);
    ph__bvh_free_wide(bvh, a);
    return st;
}

/* ------------------------------------------------------------ scalar reference */

/* The conservative slab test of bvh.c on the box [lo, hi]. */
static inline bool slab_box(const ph_bvh_ray *br, const float lo[3], const float hi[3], float tmin, float tmax,
                            float *tnear)
{
    float tn = tmin, tf = INFINITY;
    for (int a = 0; a < 3; a++) {
        /* An axis whose slack reaches 1 (a direction component below the
         * projection's error, relative to the largest) bounds nothing: and
         * t (1 -+ s) would no longer grow with t, so a box could be entered
         * while a larger one that holds it is not, and a split face's count
         * (count_visit) would wait for a piece whose leaf is never visited. */
        if (!(br->slack[a] < 1.0f))
            continue;
        const bool neg = signbit(br->inv[a]);
        float t0 = ((neg ? hi[a] : lo[a]) - br->org[a]) * br->inv[a];
        float t1 = ((neg ? lo[a] : hi[a]) - br->org[a]) * br->inv[a];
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

/* The slab test on child k of a wide node. */
static inline bool slab_lane(const ph_bvh_ray *br, const ph_wide_node *wn, uint32_t k, float tmin,
                             float tmax, float *tnear)
{
    const float lo[3] = { wn->b[0][k], wn->b[2][k], wn->b[4][k] }, hi[3] = { wn->b[1][k], wn->b[3][k], wn->b[5][k] };
    return slab_box(br, lo, hi, tmin, tmax, tnear);
}

typedef struct wide_item {
    uint32_t ref;   /* a child reference, or 0 for the root */
    float    tnear;
} wide_item;

/* Calls fn(user, hit) for every hit of the leaf `ref` (in lane order); stops
 * and returns false when fn does. */
static inline bool leaf_each(const ph_bvh *bvh, const ph_rs_ray *rs, uint32_t ref, ph_fill_rule rule,
                             bool (*fn)(void *, const ph_bvh *, const ph_bvh_hit *), void *user,
                             uint64_t *tested)
{
    const uint32_t count = ph__wide_ref_count(ref), index = ref & PH_WIDE_INDEX_MASK;
    const uint32_t units = (ref & PH_WIDE_BLOCKS) && (ref & PH_WIDE_POLYS)
                               ? ph__poly_block_units(ph__poly_block(bvh, index)[0])
                               : 0; /* a polygon leaf's block stride */
    *tested += count;
    for (uint32_t i = 0; i < count; i++) {
        ph_bvh_hit h;
        const uint32_t k = i / PH_WIDE_LANES, lane = i % PH_WIDE_LANES;
        bool hit;
        if (!(ref & PH_WIDE_BLOCKS))
            hit = ph__bvh_leaf_test(bvh, rs, index + i, rule, &h);
        else if (ref & PH_WIDE_POLYS)
            hit = ph__bvh_poly_lane_test(bvh, index + k * units, lane, rs, rule, &h);
        else
            hit = ph__bvh_lane_test(bvh, index + k, lane, rs, rule, &h);
        if (hit && !fn(user, bvh, &h))
            return false;
    }
    return true;
}

typedef struct best_ctx {
    ph_rs_ray  rs;
    ph_bvh_hit best;
    bool       found, any;
    float      cull_tmax;
} best_ctx;

static bool best_visit(void *user, const ph_bvh *bvh, const ph_bvh_hit *h)
{
    best_ctx *c = user;
    if (c->any) {
        c->best = *h;
        c->found = true;
        return false;
    }
    if (!c->found || ph__bvh_hit_before(bvh, h, &c->best)) {
        c->best = *h;
        c->found = true;
        c->rs.tmax = h->t; /* closed interval: ties still reach the leaves */
        c->cull_tmax = h->t + fabsf(h->t) * PH_BVH_CULL_SLACK;
    }
    return true;
}

/* The reference: each child's slab test one at a time, children pushed
 * farthest first, each primitive through the shared scalar kernel. */
bool ph__wide_trace_scalar(const ph_bvh *bvh, const ph_rs_ray *rs0, const ph_bvh_ray *br,
                           ph_fill_rule rule, int any, ph_bvh_hit *hit, ph_trace_stats *stats)
{
    best_ctx c;
    c.rs = *rs0;
    c.found = false;
    c.any = any != 0;
    const ph_wide_node *wide = bvh->wide;
    uint64_t visited = 0, boxes = 1, tested = 0;
    wide_item stack[PH_WIDE_STACK_SIZE];
    size_t sp = 0;
    float tn;
    const float cull_tmin = c.rs.tmin - fabsf(c.rs.tmin) * PH_BVH_CULL_SLACK;
    c.cull_tmax = c.rs.tmax + fabsf(c.rs.tmax) * PH_BVH_CULL_SLACK;
    if (!wide || !slab_box(br, bvh->root_lo, bvh->root_hi, cull_tmin, c.cull_tmax, &tn))
        goto done;
    stack[sp].ref = 0;
    stack[sp].tnear = tn;
    sp++;
    while (sp) {
        const wide_item it = stack[--sp];
        if (!(it.tnear <= c.cull_tmax))
            continue;
        visited++;
        if (it.ref & PH_WIDE_LEAF) {
            if (!leaf_each(bvh, &c.rs, it.ref, rule, best_visit, &c, &tested))
                goto done;
            continue;
        }
        const ph_wide_node *wn = ph__wide_node_at(wide, it.ref);
        wide_item kids[PH_WIDE];
        uint32_t m = 0;
        boxes += wn->n;
        for (uint32_t k = 0; k < wn->n; k++) {
            float t;
            if (!slab_lane(br, wn, k, cull_tmin, c.cull_tmax, &t))
                continue;
            /* Insertion sort, farthest first, so the nearest is pushed last. */
            uint32_t j = m++;
            while (j > 0 && kids[j - 1].tnear < t) {
                kids[j] = kids[j - 1];
                j--;
            }
            kids[j].ref = wn->ref[k];
            kids[j].tnear = t;
        }
        for (uint32_t j = 0; j < m; j++)
            stack[sp++] = kids[j];
    }
done:
    ph__bvh_stats_add(stats, visited, boxes, tested);
    if (c.found && hit)
        *hit = c.best;
    return c.found;
}

typedef struct visit_ctx {
    ph_bvh_visit_fn    fn;
    void              *user;
    size_t             count;
    const ph_bvh_ray  *br;
    float              cull_tmin, cull_tmax;
} visit_ctx;

/* The piece (ph_bvh.pieces) that hit h came from, or PH_BVH_NO_PIECE. */
static uint32_t hit_piece(const ph_bvh *bvh, const ph_bvh_hit *h)
{
    if (!(h->ref & PH_BVH_HIT_LANE))
        return bvh->prims[h->ref].piece;
    const uint32_t lane = h->ref & 3u;
    if (h->ref & PH_BVH_HIT_POLY)
        return bvh->lane_piece[(bvh->block_count + ((h->ref & ~(PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) >> 2)) *
                                   PH_WIDE_LANES + lane];
    return bvh->lane_piece[((h->ref & ~PH_BVH_HIT_LANE) >> 2) * PH_WIDE_LANES + lane];
}

static bool count_visit(void *user, const ph_bvh *bvh, const ph_bvh_hit *h)
{
    visit_ctx *v = user;
    if (bvh->pieces) {
        /* A split face counts from the first of its pieces whose box the
         * ray enters: the traversal visits that piece's leaf (whose box holds
         * the piece's padded box), where the face gives this same hit. The
         * ray meets the box of at least one piece, as the pieces' boxes
         * cover the face. */
        const uint32_t p = hit_piece(bvh, h);
        if (p != PH_BVH_NO_PIECE) {
            float t;
            if (!slab_box(v->br, bvh->pieces[p].lo, bvh->pieces[p].hi, v->cull_tmin, v->cull_tmax, &t))
                return true;
            for (uint32_t j = bvh->pieces[p].first; j < p; j++)
                if (slab_box(v->br, bvh->pieces[j].lo, bvh->pieces[j].hi, v->cull_tmin, v->cull_tmax, &t))
                    return true;
        }
    }
    v->count++;
    return v->fn(v->user, bvh, h);
}

/* Every hit, in no particular order: the wide tree without ordering or
 * culling against a best hit, so each leaf whose box meets the interval is
 * tested once and each face, living in exactly one leaf (a split face: once,
 * see count_visit), is reported once. */
size_t ph__bvh_visit(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                     ph_fill_rule rule, ph_bvh_visit_fn visit, void *user)
{
    const ph_wide_node *wide = bvh->wide;
    uint64_t tested = 0;
    uint32_t stack[PH_WIDE_STACK_SIZE];
    size_t sp = 0;
    float tn;
    const float cull_tmin = rs->tmin - fabsf(rs->tmin) * PH_BVH_CULL_SLACK;
    const float cull_tmax = rs->tmax + fabsf(rs->tmax) * PH_BVH_CULL_SLACK;
    visit_ctx v = { visit, user, 0, br, cull_tmin, cull_tmax };
    if (!wide || !slab_box(br, bvh->root_lo, bvh->root_hi, cull_tmin, cull_tmax, &tn))
        return 0;
    stack[sp++] = 0;
    while (sp) {
        const uint32_t ref = stack[--sp];
        if (ref & PH_WIDE_LEAF) {
            if (!leaf_each(bvh, rs, ref, rule, count_visit, &v, &tested))
                break;
            continue;
        }
        const ph_wide_node *wn = ph__wide_node_at(wide, ref);
        for (uint32_t k = 0; k < wn->n; k++) {
            float t;
            if (slab_lane(br, wn, k, cull_tmin, cull_tmax, &t))
                stack[sp++] = wn->ref[k];
        }
    }
    return v.count;
}
