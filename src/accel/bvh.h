/*
 * accel/bvh.h - the BVH over polygon primitives: the binary binned-SAH build,
 * its collapse into an 8-wide tree, the scalar reference traversal and the
 * SIMD kernels. Internal; the public face is scene.h.
 *
 * Layout:
 *   - the binary tree's nodes are 32 bytes, the two children of an inner node
 *     adjacent, so the wide tree is made by collapsing levels; the binary
 *     nodes are freed once it exists;
 *   - wide nodes are 256 bytes on cache lines: the 8 children's boxes as six
 *     rows of 8 floats, then 8 child references;
 *   - a leaf of triangles is a run of blocks of 4 transposed triangles that
 *     also hold their lanes' (mesh, face) ids: the only copy of those
 *     triangles; a leaf of polygons of one degree from 4 to
 *     PH_POLY_MAX_DEGREE is a run of polygon blocks, the same for 4 faces of
 *     that degree. Other leaves (larger faces, or mixed degrees) keep a
 *     32-byte record per primitive (ids, normal, degree) and their corners
 *     copied, in order, into the vertex stream `verts`. Copies are
 *     bit-identical to the mesh's positions, so faces sharing a vertex still
 *     project it identically and the ray-space test stays watertight.
 */
#ifndef PH_ACCEL_BVH_H
#define PH_ACCEL_BVH_H

#include "polyhit/scene.h"
#include "core/internal.h"
#include "geom/ray_space.h"

#include <stdint.h>

/* Tunables of the build (Wald 2007 uses 16 bins; more bins buy little). */
#define PH_BVH_BINS_FAST 12          /* bins on the widest axis, fast build */
#define PH_BVH_BINS_DEFAULT 16       /* bins per axis, default build */
#define PH_BVH_BINS_HIGH 32          /* bins per axis, high-quality build */
#define PH_BVH_BINS_MAX 32           /* the largest of the three */
#define PH_BVH_MAX_LEAF_SIZE 8       /* the largest leaf (a child reference counts up to 8): of the
                                        collapse's choice, or of centroids that all coincide */
#define PH_BVH_MIN_LEAF_SIZE 1       /* a node with this many primitives is never split */
#define PH_BVH_TRAVERSAL_COST 1.0    /* SAH cost of visiting an inner node ... */
#define PH_BVH_INTERSECT_COST 1.0    /* ... relative to testing one primitive */
#define PH_BVH_SAH_DEPTH_LIMIT 64    /* deeper than this, split at the object median */
#define PH_BVH_STACK_SIZE 128        /* > SAH depth limit + log2(2^32) median levels */
#define PH_BVH_TASK_MIN_PRIMS 4096   /* smaller subtrees are built by one task */
#define PH_BVH_SLOT_CHUNK 256        /* binary node slots a build thread takes at a time */
#define PH_BVH_PAR_BIN_MIN 65536     /* larger nodes bin their primitives in parallel tasks */
#define PH_BVH_PAR_BIN_TASKS 8       /* ... this many, over equal ranges */
#define PH_BVH_BIN_PAIR_MIN 256      /* larger nodes bin even and odd records apart, merged after */
#define PH_BVH_INIT_CHUNKS 64        /* ranges of the record pass, bounds merged in order */
#define PH_BVH_BOX_PAD_REL 0x1p-20f  /* node boxes grow by this times their largest |coordinate| */
#define PH_BVH_PROJ_SLACK 0x1p-20f   /* leaf projection error bound, relative to |p - org| */
#define PH_BVH_CULL_SLACK 0x1p-16f   /* boxes are culled only beyond t (1 + this) of the best hit */
#define PH_BVH_FOLD_MARGIN 0x1p-21f  /* extra widening of the folded SIMD slab test (> 4 roundings) */
#define PH_BVH_FOLD_MAX_SLACK 0.5f   /* the folded slab test needs slack < 1 on every axis */

/* A node. Inner: count == 0 and children at first, first + 1. Leaf: count > 0
 * primitives starting at prims[first]. */
typedef struct ph_bvh_node {
    float    lo[3];  /* box minimum */
    uint32_t first;  /* inner: left child; leaf: first primitive */
    float    hi[3];  /* box maximum */
    uint32_t count;  /* inner: 0; leaf: number of primitives */
} ph_bvh_node;

/* A primitive in leaf order. */
typedef struct ph_bvh_prim {
    uint32_t vstart;  /* its first vertex in the vertex stream (3 floats each), when not in a block */
    uint32_t degree;  /* number of corners, >= 3 */
    uint32_t mesh_id; /* the mesh it came from */
    uint32_t face_id; /* its index in that mesh */
    float    ng[3];   /* unit normal */
    uint32_t piece;   /* its piece (ph_bvh.pieces), or PH_BVH_NO_PIECE; 32 bytes in all */
} ph_bvh_prim;

/* One primitive as the scene hands it to the build, in any order. */
typedef struct ph_bvh_source {
    const float    *pos;     /* the mesh's positions */
    const uint32_t *idx;     /* the face's corner vertex indices (degree of them) */
    uint32_t        degree;  /* >= 3 */
    uint32_t        mesh_id;
    uint32_t        face_id;
} ph_bvh_source;

/* The references of a PH_BUILD_QUALITY_HIGH build (accel/bvh_split.c): the
 * faces, large ones several times, each reference with the box of its part
 * of the face. */
typedef struct ph_bvh_refs {
    ph_bvh_source *src;        /* count references: a face's are consecutive copies of its source */
    float        (*box)[6];    /* each reference's box: lo, hi */
    uint32_t      *face_first; /* a split face's first reference; UINT32_MAX for a face not split */
    size_t         count;      /* 0: no face was split */
    ph_region      src_region, box_region, face_first_region; /* the allocations of the three arrays */
} ph_bvh_refs;

/* Splits the large faces of src[0..n) into references within the build's
 * budget; out->count stays 0 when none is split. Errors: out of memory. */
ph_status ph__bvh_split_refs(const ph_bvh_source *src, size_t n, int threads, const ph_allocator *a,
                             ph_bvh_refs *out, ph_error *err);
void ph__bvh_refs_free(ph_bvh_refs *r, const ph_allocator *a);

/* A reference of a split face, for the queries that list every hit: the
 * face is reported from the first of its references whose (padded) box the
 * ray enters. */
typedef struct ph_bvh_piece {
    float    lo[3];
    uint32_t first; /* the face's first piece */
    float    hi[3];
    uint32_t pad;
} ph_bvh_piece;

#define PH_BVH_NO_PIECE UINT32_MAX

/* The wide BVH (accel/bvh_wide.c): the binary tree collapsed into nodes of up
 * to PH_WIDE children, each node holding its children's boxes as one SIMD
 * register per bound and axis, so that one ray meets all of them in a few
 * instructions. Once the wide tree exists the binary nodes are freed; every
 * traversal runs on the wide tree. */
#define PH_WIDE 8                   /* children of a wide node: one AVX register of boxes */
#define PH_WIDE_LANES 4             /* triangles in one leaf block */
#define PH_WIDE_STACK_SIZE 1024     /* > (PH_WIDE - 1) * the deepest binary leaf + 1 */
#define PH_WIDE_ALIGN 64            /* nodes start on cache lines: one node is 4 lines */
#define PH_WIDE_FILL_PARALLEL_MIN 1024 /* fewer leaves are filled on one thread */
#define PH_WIDE_FILL_CHUNK 256      /* leaves per scheduling chunk of the parallel fill */
#define PH_WIDE_PLAN_TASK_DEPTH 6   /* the collapse's plan runs as tasks down to this depth */
#define PH_WIDE_COLLAPSE_TASK_MIN 256 /* subtrees of this many wide nodes or more are collapsed as tasks */

/* A child reference. Inner child: ph__wide_ref_of(the index of its wide
 * node), top bit clear.
 * Leaf: PH_WIDE_LEAF | (PH_WIDE_BLOCKS when its primitives are triangles held
 * in triangle blocks, PH_WIDE_BLOCKS | PH_WIDE_POLYS when they are polygons of
 * one degree from 4 to PH_POLY_MAX_DEGREE held in polygon blocks) |
 * (count - 1) << PH_WIDE_COUNT_SHIFT | index, where index is its first
 * triangle block, its first polygon block's unit (see ph_bvh.pblocks), or
 * else its first primitive in leaf order. */
#define PH_WIDE_LEAF 0x80000000u
#define PH_WIDE_BLOCKS 0x40000000u
#define PH_WIDE_COUNT_SHIFT 27
#define PH_WIDE_COUNT_MASK 7u
#define PH_WIDE_POLYS 0x04000000u
#define PH_WIDE_INDEX_MASK 0x03FFFFFFu  /* so at most 2^26 triangle blocks, polygon units and records */
#define PH_WIDE_EMPTY 0xFFFFFFFFu       /* ref of an unused child slot */

static inline uint32_t ph__wide_ref_count(uint32_t ref)
{
    return ((ref >> PH_WIDE_COUNT_SHIFT) & PH_WIDE_COUNT_MASK) + 1u;
}

typedef struct ph_wide_node {
    /* Children's boxes by row: lo x, hi x, lo y, hi y, lo z, hi z. A ray picks
     * its near and far row per axis once from its direction's signs. Unused
     * slots hold lo = +inf, hi = -inf, which no ray meets. */
    float    b[6][PH_WIDE];
    uint32_t ref[PH_WIDE];  /* see PH_WIDE_LEAF */
    uint16_t n;             /* children in use, packed at the front */
    /* Of them, the inner children: slots 0 .. inner - 1, whose nodes are
     * consecutive in ph_bvh.wide (ref[c] = ref[0] + c * PH_WIDE_REF_STEP),
     * before the leaves, so that a kernel can reach an inner child from its
     * slot and ref[0] without loading its reference (ph__wide_inner_ref). */
    uint16_t inner;
    /* The order in which a ray of octant o (ph__wide_octant) takes the hit
     * children: the slots by their boxes' centres along the octant's
     * diagonal, nearest first, then the unused ones; the slot of rank j in
     * bits 3j..3j+2 of the little-endian 24-bit word at order[3 o]
     * (ph__wide_order). The last 4 bytes are unused (to 256 bytes, four
     * cache lines), so that a 4-byte load at order[3 o] stays in the array. */
    uint8_t  order[3 * 8 + 4];
} ph_wide_node;
_Static_assert(sizeof(ph_wide_node) == 256, "a wide node is four cache lines");

/* An inner child's reference is its node's byte offset in ph_bvh.wide over
 * PH_WIDE_REF_SCALE, so that a kernel reaches the node by one scaled-index
 * address (wide + ref * 8) where an index would take a shift and an add on
 * the path from one node's box test to the next node's loads. */
#define PH_WIDE_REF_SCALE 8u
#define PH_WIDE_REF_STEP ((uint32_t)(sizeof(ph_wide_node) / PH_WIDE_REF_SCALE))

static inline uint32_t ph__wide_ref_of(uint32_t index)
{
    return index * PH_WIDE_REF_STEP;
}

/* The reference of inner child `slot` (< wn->inner) of wn: ref[0] is read
 * with the node, where ref[slot] would wait for the slot. */
static inline uint32_t ph__wide_inner_ref(const ph_wide_node *wn, uint32_t slot)
{
    return wn->ref[0] + slot * PH_WIDE_REF_STEP;
}

static inline const ph_wide_node *ph__wide_node_at(const ph_wide_node *wide, uint32_t ref)
{
    return (const ph_wide_node *)(const void *)((const char *)wide + (size_t)ref * PH_WIDE_REF_SCALE);
}

/* The octant of a ray with entry rows near_row (ph_bvh_ray): bit a set when
 * its direction's axis a is negative (its entry plane the box's hi row). */
static inline uint32_t ph__wide_octant(const int near_row[3])
{
    return (uint32_t)(near_row[0] & 1) | (uint32_t)(near_row[1] & 1) << 1 | (uint32_t)(near_row[2] & 1) << 2;
}

/* The 24-bit order word of node wn for octant o. */
static inline uint32_t ph__wide_order(const ph_wide_node *wn, uint32_t o)
{
    const uint8_t *p = wn->order + 3 * o;
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16;
}

/* Up to PH_WIDE_LANES triangles of one leaf, transposed: v[corner][axis][lane].
 * Coordinates are bit-identical copies of the mesh's, so projecting a lane
 * gives exactly the floats ph__rs_project gives. Lanes past the leaf's
 * triangles repeat its last one. These are the only copy of a blocked
 * triangle's corners. */
typedef struct ph_tri_block {
    float    v[3][3][PH_WIDE_LANES];
    uint32_t mesh_id[PH_WIDE_LANES]; /* ids of each lane's face: a blocked triangle */
    uint32_t face_id[PH_WIDE_LANES]; /* has no primitive record */
} ph_tri_block;

/* Polygon blocks: up to PH_WIDE_LANES faces of one degree d, 4 <= d <=
 * PH_POLY_MAX_DEGREE, transposed like ph_tri_block, in ph_bvh.pblocks. A
 * block starts on a 64-byte unit: word 0 holds d, then the corners from word
 * 4 (corner c, axis a, lane l at word 4 + 12 c + 4 a + l; corners in the
 * face's order, bit-identical copies of the mesh's), then the lanes' mesh ids
 * and face ids, 4 words each; ph__poly_block_units(d) units in all. These are
 * the only copy of a blocked polygon's corners. */
#define PH_POLY_MAX_DEGREE 8u
#define PH_POLY_UNIT_WORDS 16u  /* 64 bytes */

static inline uint32_t ph__poly_block_units(uint32_t d)
{
    return (4u + 12u * d + 8u + PH_POLY_UNIT_WORDS - 1u) / PH_POLY_UNIT_WORDS;
}

struct ph_bvh;
struct ph_bvh_ray;
struct ph_bvh_hit;
/* A closest-hit (any == 0) or any-hit (any == 1) traversal of the wide tree. */
typedef bool (*ph_wide_trace_fn)(const struct ph_bvh *bvh, const ph_rs_ray *rs,
                                 const struct ph_bvh_ray *br, ph_fill_rule rule, int any,
                                 struct ph_bvh_hit *hit, ph_trace_stats *stats);
/* One ray's whole query (any == 0: closest hit, 1: any hit): returns whether
 * it hits, and then writes *hit (may be NULL) as ph__bvh_ray_prepare,
 * ph__bvh_trace and ph__bvh_hit_fill in turn give it. */
typedef bool (*ph_wide_query1_fn)(const struct ph_bvh *bvh, const ph_ray *ray, ph_fill_rule rule, int any,
                                  ph_hit *hit);
/* Up to 8 rays at once (n <= 8), prepared as ph__bvh_ray_prepare prepares
 * them: closest hits (any == 0) into hits[], or occlusion (any == 1; hits is
 * not used); returns the rays that hit, with their preparation in rs[] (for
 * ph__bvh_hit_fill). Each ray's answer is the single-ray kernel's. */
typedef unsigned (*ph_wide_trace8_fn)(const struct ph_bvh *bvh, const ph_ray *rays, unsigned n, ph_fill_rule rule,
                                      int any, struct ph_bvh_hit *hits, ph_rs_ray *rs);
typedef unsigned (*ph_wide_prepare8_fn)(const ph_ray *rays, unsigned n, ph_rs_ray *rs, struct ph_bvh_ray *br);
typedef bool (*ph_wide_prepare1_fn)(const ph_ray *ray, ph_rs_ray *rs, struct ph_bvh_ray *br);

typedef struct ph_bvh {
    ph_bvh_node *nodes;      /* NULL once built: the wide tree is collapsed from the build's own nodes */
    size_t       node_count; /* binary nodes (kept for the statistics) */
    ph_bvh_prim *prims;      /* prim_count records of the primitives outside blocks (PH_WIDE_ALIGN aligned) */
    ph_region    prims_region; /* the allocation holding `prims` */
    size_t       prim_count;
    float       *verts;      /* 3 * vert_count floats: corners of the primitives not in blocks */
    size_t       vert_count;
    size_t       leaf_count;
    size_t       max_depth;
    double       sah_cost;
    float        root_lo[3], root_hi[3]; /* the root's padded box */
    ph_wide_node *wide;      /* wide_count wide nodes (PH_WIDE_ALIGN aligned); wide[0] is the root */
    size_t       wide_count;
    ph_region    wide_region; /* the allocation holding `wide` */
    ph_tri_block *blocks;    /* block_count triangle blocks (PH_WIDE_ALIGN aligned) */
    ph_region    blocks_region; /* the allocation holding `blocks` */
    size_t       block_count;
    uint32_t    *pblocks;    /* polygon blocks, punit_count units of 64 bytes (PH_WIDE_ALIGN aligned) */
    ph_region    pblocks_region;
    size_t       punit_count;
    size_t       trace_bytes; /* the nodes' and blocks' bytes, which traversal reads */
    size_t       quad_block_count; /* polygon blocks of degree 4 (ph_bvh.block_count counts triangle blocks) */
    ph_bvh_piece *pieces;    /* piece_count references of split faces (PH_BUILD_QUALITY_HIGH), or NULL */
    size_t       piece_count;
    uint32_t    *lane_piece; /* with pieces: the piece of each triangle-block lane (block * 4 + lane),
                                then of each polygon-block lane ((block_count + unit) * 4 + lane);
                                records keep theirs in ph_bvh_prim.piece */
    size_t       lane_piece_count;
    ph_wide_trace_fn wide_trace; /* the kernel chosen at build for this CPU */
    ph_wide_query1_fn wide_query1; /* its whole single-ray query; NULL for the scalar kernel */
    ph_wide_trace8_fn wide_trace8; /* its 8-ray form; NULL for the scalar kernel (rays one by one) */
    ph_wide_prepare8_fn wide_prepare8; /* that form's ray preparation (NULL likewise), for the tests */
    ph_wide_prepare1_fn wide_prepare1; /* the single-ray query's own preparation (NULL likewise), for the tests */
    const char  *kernel_name;
} ph_bvh;

/* Build parameters. */
typedef struct ph_bvh_params {
    ph_build_quality quality;
    int              thread_count; /* 0: OpenMP default */
} ph_bvh_params;

/* Builds a BVH over n sources into *out (zeroed first). All allocation happens on
 * the calling thread through `a`; on failure nothing is left allocated. */
ph_status ph__bvh_build(ph_bvh *out, const ph_bvh_source *src, size_t n,
                        const ph_bvh_params *params, const ph_allocator *a, ph_error *err);

/* Frees what ph__bvh_build allocated and zeroes *bvh. */
void ph__bvh_free(ph_bvh *bvh, const ph_allocator *a);

/* A ray prepared for the slab test. The arrays have a fourth, unused lane,
 * so that they are written as whole SSE registers. */
typedef struct ph_bvh_ray {
    float org[4];
    float inv[4];  /* 1 / dir per axis (+-inf for a zero component) */
    float slack[4];/* relative widening of the slab distances per axis, see bvh.c */
    /* The SIMD kernels' slab test: entry and exit distances are (plane - org)
     * times these, which fold the widening by slack (and the far side's
     * rounding bound) into one multiply; see ph__bvh_ray_setup. */
    float inv_near[4], inv_far[4];
    int   near_row[3];  /* row of ph_wide_node.b holding each axis's entry plane */
    bool  folded;       /* the folded test is conservative for this ray (tmin >= 0 aside) */
} ph_bvh_ray;

/* The slab test's preparation of a ray that ph__rs_setup accepted. */
void ph__bvh_ray_setup(const ph_ray *ray, ph_bvh_ray *br);

/* Prepares a ray for every traversal: false for a ray that can hit nothing
 * (a NaN bound, tmin > tmax, or what ph__rs_setup refuses), else *rs as
 * ph__rs_setup and *br as ph__bvh_ray_setup make them, bit for bit (with SSE2
 * in a few vector operations, which a ray's setup is a measurable share of;
 * ph__bvh_ray_prepare_ref is the two calls). On false, *rs and *br are
 * unspecified. */
bool ph__bvh_ray_prepare(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br);
bool ph__bvh_ray_prepare_ref(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br);

/* Collapses the binary tree `nodes` (root at 0, children adjacent, in an
 * array of node_slots slots; the statistics in *bvh already set) into the
 * wide tree of *bvh, fills the
 * triangle blocks and the records and corner copies of the other primitives
 * from the sources (order[i]: the source of leaf-order primitive i, degree[i]
 * its corners) on up to `threads` threads (the same bytes for any number),
 * and picks the traversal kernel (PH_FORCE_SCALAR in the environment or at
 * build time forces the scalar one). With piece (NULL when no face is split:
 * piece[s], the piece of source s or PH_BVH_NO_PIECE) it also records each
 * lane's piece (bvh->lane_piece). Called by ph__bvh_build, which hands over
 * its temporaries in *rel: build_wide frees them, whatever it returns. */
#define PH_BVH_RELEASE_MAX 1
typedef struct ph_bvh_release {
    /* Freed on the calling thread (the allocator hooks' promise) while a
     * second thread runs the collapse, which reads none of them. */
    ph_region early[PH_BVH_RELEASE_MAX];
    /* The binary tree (`nodes`), freed once the collapse has read it, on the
     * calling thread while the others start the fill. */
    ph_region nodes;
} ph_bvh_release;
ph_status ph__bvh_build_wide(ph_bvh *bvh, const ph_bvh_node *nodes, size_t node_slots, const ph_bvh_source *src,
                             const uint32_t *order, const uint32_t *degree, const uint32_t *piece, int threads,
                             ph_bvh_release *rel, const ph_allocator *a, ph_error *err);
void ph__bvh_free_wide(ph_bvh *bvh, const ph_allocator *a);

/* The kernels: the scalar reference and the SIMD ones (NULL when not built). */
bool ph__wide_trace_scalar(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                           ph_fill_rule rule, int any, struct ph_bvh_hit *hit, ph_trace_stats *stats);
bool ph__wide_trace_avx2(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                         ph_fill_rule rule, int any, struct ph_bvh_hit *hit, ph_trace_stats *stats);
bool ph__wide_trace_avx512(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                           ph_fill_rule rule, int any, struct ph_bvh_hit *hit, ph_trace_stats *stats);

bool ph__wide_query1_avx2(const ph_bvh *bvh, const ph_ray *ray, ph_fill_rule rule, int any, ph_hit *hit);
bool ph__wide_query1_avx512(const ph_bvh *bvh, const ph_ray *ray, ph_fill_rule rule, int any, ph_hit *hit);
/* The same answers, with the quad leaf inlined into the traversal instead of
 * the triangle leaf: faster on scenes mostly of quads, slower on triangles. */
bool ph__wide_query1_quads_avx2(const ph_bvh *bvh, const ph_ray *ray, ph_fill_rule rule, int any, ph_hit *hit);
bool ph__wide_query1_quads_avx512(const ph_bvh *bvh, const ph_ray *ray, ph_fill_rule rule, int any, ph_hit *hit);
unsigned ph__wide_trace8_avx2(const ph_bvh *bvh, const ph_ray *rays, unsigned n, ph_fill_rule rule, int any,
                              struct ph_bvh_hit *hits, ph_rs_ray *rs);
unsigned ph__wide_trace8_avx512(const ph_bvh *bvh, const ph_ray *rays, unsigned n, ph_fill_rule rule, int any,
                                struct ph_bvh_hit *hits, ph_rs_ray *rs);
/* The 8-ray kernels' preparation of up to 8 rays: the rays that
 * ph__bvh_ray_prepare accepts, with rs[] and br[] as it fills them (for the
 * tests; padding of br zeroed). */
unsigned ph__bvh_ray_prepare8_avx2(const ph_ray *rays, unsigned n, ph_rs_ray *rs, ph_bvh_ray *br);
unsigned ph__bvh_ray_prepare8_avx512(const ph_ray *rays, unsigned n, ph_rs_ray *rs, ph_bvh_ray *br);
/* The single-ray query's preparation of one ray (simd_query1's, which keeps
 * the slab operands in registers): what ph__bvh_ray_prepare accepts and
 * fills, bit for bit (for the tests). */
bool ph__bvh_ray_prepare1_avx2(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br);
bool ph__bvh_ray_prepare1_avx512(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br);

/* Selects a kernel by name for tests ("scalar", "avx2", "avx512", and
 * "avx2-quads", "avx512-quads": the same with ph__wide_query1_quads_*);
 * returns false, leaving the choice as it was, when that kernel cannot run
 * here. The build selects the widest this CPU runs, in its quads form when
 * the tree has more quad blocks than triangle blocks. */
bool ph__bvh_select_kernel(ph_bvh *bvh, const char *name);

/* A candidate hit inside the traversal. It carries its ids, so comparing
 * two hits reads no memory. */
typedef struct ph_bvh_hit {
    float    t;
    int      winding;
    float    u, v;     /* weights of the triangle's (a polygon's fan triangle's) corners 1 and 2 */
    uint32_t fan;      /* polygons: the fan triangle (0, fan+1, fan+2) that holds the hit */
    uint32_t mesh_id, face_id;
    uint32_t ref;    /* PH_BVH_HIT_LANE | block << 2 | lane (PH_BVH_HIT_LANE | PH_BVH_HIT_POLY | unit << 2
                        | lane for a polygon block), or an index into prims */
} ph_bvh_hit;

#define PH_BVH_HIT_LANE 0x80000000u
#define PH_BVH_HIT_POLY 0x40000000u /* with PH_BVH_HIT_LANE: a lane of a polygon block */

/* (t, mesh, face) order of two candidate hits. */
static inline bool ph__bvh_hit_before(const ph_bvh *bvh, const ph_bvh_hit *a, const ph_bvh_hit *b)
{
    (void)bvh;
    if (a->t != b->t)
        return a->t < b->t;
    return a->mesh_id != b->mesh_id ? a->mesh_id < b->mesh_id : a->face_id < b->face_id;
}

/* The unit normal that the scene reports, from a face's Newell normal in
 * double (ph__newell_normal_indexed_d, which ph__polygon_has_zero_area_indexed
 * also returns). The scene's commit
 * and the hit of a blocked triangle both call this on the same floats. */
static inline void ph__bvh_unit_normal(const double nd[3], float ng[3])
{
    const double len = sqrt(nd[0] * nd[0] + nd[1] * nd[1] + nd[2] * nd[2]);
    for (int k = 0; k < 3; k++)
        ng[k] = (float)(nd[k] / len);
}

/* A candidate from the shared kernel's answer h and the face's ids. */
static inline void ph__bvh_hit_set(ph_bvh_hit *out, const ph_ray_space_hit *h, uint32_t mesh_id, uint32_t face_id,
                                   uint32_t ref)
{
    out->t = h->t;
    out->winding = h->winding;
    out->u = h->u;
    out->v = h->v;
    out->fan = h->fan;
    out->mesh_id = mesh_id;
    out->face_id = face_id;
    out->ref = ref;
}

/* The shared watertight kernel on primitive k (leaf order). */
static inline bool ph__bvh_leaf_test(const ph_bvh *bvh, const ph_rs_ray *rs, uint32_t k,
                                     ph_fill_rule rule, ph_bvh_hit *out)
{
    const ph_bvh_prim *p = &bvh->prims[k];
    const float *v = bvh->verts + 3 * (size_t)p->vstart;
    ph_ray_space_hit h;
    bool hit;
    if (p->degree == 3)
        hit = ph__rs_triangle(rs, v, v + 3, v + 6, rule, &h);
    else
        hit = ph__rs_polygon(rs, v, NULL, p->degree, rule, &h);
    if (!hit)
        return false;
    ph__bvh_hit_set(out, &h, p->mesh_id, p->face_id, k);
    return true;
}

/* A polygon block's degree, corners and ids (see ph__poly_block_units). */
static inline const uint32_t *ph__poly_block(const ph_bvh *bvh, uint32_t unit)
{
    return bvh->pblocks + (size_t)unit * PH_POLY_UNIT_WORDS;
}

static inline const float *ph__poly_row(const uint32_t *blk, uint32_t c, uint32_t a)
{
    return (const float *)(const void *)(blk + 4u + 12u * c + 4u * a);
}

static inline uint32_t ph__poly_mesh_id(const uint32_t *blk, uint32_t d, uint32_t l)
{
    return blk[4u + 12u * d + l];
}

static inline uint32_t ph__poly_face_id(const uint32_t *blk, uint32_t d, uint32_t l)
{
    return blk[8u + 12u * d + l];
}

/* Corners of lane l, as the face lists them (3 d floats). */
static inline void ph__poly_corners(const uint32_t *blk, uint32_t d, uint32_t l, float *v)
{
    for (uint32_t c = 0; c < d; c++)
        for (uint32_t a = 0; a < 3; a++)
            v[3 * c + a] = ph__poly_row(blk, c, a)[l];
}

/* The shared watertight kernel on lane l of a triangle block: the same call
 * as ph__bvh_leaf_test on the same floats. */
static inline bool ph__bvh_lane_test(const ph_bvh *bvh, uint32_t block, uint32_t l, const ph_rs_ray *rs,
                                     ph_fill_rule rule, ph_bvh_hit *out)
{
    const ph_tri_block *blk = &bvh->blocks[block];
    float v[9];
    for (int c = 0; c < 3; c++)
        for (int a = 0; a < 3; a++)
            v[3 * c + a] = blk->v[c][a][l];
    ph_ray_space_hit h;
    if (!ph__rs_triangle(rs, v, v + 3, v + 6, rule, &h))
        return false;
    ph__bvh_hit_set(out, &h, blk->mesh_id[l], blk->face_id[l], PH_BVH_HIT_LANE | block << 2 | l);
    return true;
}

/* The shared watertight kernel on lane l of the polygon block at `unit`: the
 * same call as ph__bvh_leaf_test on the same floats. */
static inline bool ph__bvh_poly_lane_test(const ph_bvh *bvh, uint32_t unit, uint32_t l, const ph_rs_ray *rs,
                                          ph_fill_rule rule, ph_bvh_hit *out)
{
    const uint32_t *blk = ph__poly_block(bvh, unit);
    const uint32_t d = blk[0];
    float v[3 * PH_POLY_MAX_DEGREE];
    ph__poly_corners(blk, d, l, v);
    ph_ray_space_hit h;
    if (!ph__rs_polygon(rs, v, NULL, d, rule, &h))
        return false;
    ph__bvh_hit_set(out, &h, ph__poly_mesh_id(blk, d, l), ph__poly_face_id(blk, d, l),
                    PH_BVH_HIT_LANE | PH_BVH_HIT_POLY | unit << 2 | l);
    return true;
}

/* 1 + 2 gamma(3) with gamma(n) = n u / (1 - n u), u = 2^-24, rounded up to the
 * next float (1 + 4 ulp): Ize 2013, section 3. */
#define PH_SLAB_FAR_SCALE (1.0f + 4.0f * 0x1p-23f)

/* Adds one query's counts to *stats (may be NULL). */
static inline void ph__bvh_stats_add(ph_trace_stats *stats, uint64_t visited, uint64_t boxes, uint64_t tested)
{
    if (!stats)
        return;
    stats->rays++;
    stats->nodes_visited += visited;
    stats->boxes_tested += boxes;
    stats->primitives_tested += tested;
}

/* The closest hit within [rs->tmin, rs->tmax] (any == 0; ties go to the
 * smallest (mesh, face)), or any hit there (any == 1), through the scene's
 * kernel; *hit (may be NULL) receives it, stats may be NULL. */
bool ph__bvh_trace(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br, ph_fill_rule rule, int any,
                   ph_bvh_hit *hit, ph_trace_stats *stats);

/* ph__bvh_ray_prepare on up to 8 rays (n <= 8) as the kernel's 8-ray form
 * prepares them: returns the rays accepted, with rs[] and br[] (padding
 * zeroed) filled for them. For the tests. */
unsigned ph__bvh_ray_prepare8(const ph_bvh *bvh, const ph_ray *rays, unsigned n, ph_rs_ray *rs, ph_bvh_ray *br);

/* ph__bvh_ray_prepare and ph__bvh_trace on up to 8 rays (n <= 8) at once,
 * through the kernel's 8-ray form (coherent rays as a packet, the others
 * interleaved): closest hits
 * (any == 0) into hits[], or occlusion (any == 1; hits is not used); returns
 * the rays that hit, with their preparation in rs[], each as the single-ray
 * calls give them. */
unsigned ph__bvh_trace8(const ph_bvh *bvh, const ph_ray *rays, unsigned n, ph_fill_rule rule, int any,
                        ph_bvh_hit *hits, ph_rs_ray *rs);

/* Every hit: keeps the `capacity` nearest, sorted by (t, mesh, face), in
 * hits[] and returns the total count. */
size_t ph__bvh_all(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                   ph_fill_rule rule, ph_hit *hits, size_t capacity);

/* Calls visit(user, bvh, hit) for every hit within the interval, in no
 * particular order, each face at most once; stops early when visit returns
 * false. Returns the number of hits visited. The building block of crossing
 * counts and other whole-ray queries. */
typedef bool (*ph_bvh_visit_fn)(void *user, const ph_bvh *bvh, const ph_bvh_hit *hit);
size_t ph__bvh_visit(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                     ph_fill_rule rule, ph_bvh_visit_fn visit, void *user);

/* The public hit for a candidate: ids, weights, fan triangle, unit normal
 * and clamped winding. */
void ph__bvh_hit_fill(const ph_bvh *bvh, const ph_bvh_hit *bh, ph_hit *out);

/* ph__bvh_hit_fill's fields but the normal. */
static inline void ph__bvh_hit_fill_fields(const ph_bvh_hit *bh, ph_hit *out)
{
    out->t = bh->t;
    out->mesh_id = bh->mesh_id;
    out->face_id = bh->face_id;
    out->u = bh->u;
    out->v = bh->v;
    out->winding = (int8_t)(bh->winding > 127 ? 127 : bh->winding < -127 ? -127 : bh->winding);
    out->reserved = 0;
    out->fan = (uint16_t)bh->fan; /* < PH_MESH_MAX_FACE_DEGREE - 2 */
}

#endif /* PH_ACCEL_BVH_H */
