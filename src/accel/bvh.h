/*
 * accel/bvh.h - the binary BVH over polygon primitives: build (binned SAH) and
 * the scalar reference traversals. Internal; the public face is scene.h.
 *
 * Layout, chosen with a later wide-BVH / SIMD pass in mind:
 *   - nodes are 32 bytes, two per cache line; the two children of an inner
 *     node are adjacent (left at `first`, right at `first + 1`), so a 4- or
 *     8-wide node can be made by collapsing levels without chasing pointers;
 *   - primitives are stored in leaf order: a leaf is a contiguous range of
 *     `prims`, and each primitive's vertex positions are copied, in corner
 *     order, into one contiguous vertex stream `verts`. A leaf therefore reads
 *     one run of memory; triangles are 9 consecutive floats, ready to be
 *     transposed into SIMD lanes. Copies are bit-identical to the mesh's
 *     positions, so faces sharing a vertex still project it identically and the
 *     ray-space test stays watertight.
 *   - the unit normals needed only for the final hit live in their own array.
 */
#ifndef PH_ACCEL_BVH_H
#define PH_ACCEL_BVH_H

#include "polyhit/scene.h"
#include "geom/ray_space.h"

#include <stdint.h>

/* Tunables of the build (Wald 2007 uses 16 bins; more bins buy little). */
#define PH_BVH_BINS_FAST 12          /* bins on the widest axis, fast build */
#define PH_BVH_BINS_DEFAULT 16       /* bins per axis, default build */
#define PH_BVH_BINS_HIGH 32          /* bins per axis, high-quality build */
#define PH_BVH_BINS_MAX 32           /* the largest of the three */
#define PH_BVH_MAX_LEAF_SIZE 8       /* a node with more primitives is always split */
#define PH_BVH_MIN_LEAF_SIZE 1       /* a node with this many primitives is never split */
#define PH_BVH_TRAVERSAL_COST 1.0    /* SAH cost of visiting an inner node ... */
#define PH_BVH_INTERSECT_COST 1.0    /* ... relative to testing one primitive */
#define PH_BVH_SAH_DEPTH_LIMIT 64    /* deeper than this, split at the object median */
#define PH_BVH_STACK_SIZE 128        /* > SAH depth limit + log2(2^32) median levels */
#define PH_BVH_TASK_MIN_PRIMS 4096   /* smaller subtrees are built by one task */
#define PH_BVH_BOX_PAD_REL 0x1p-20f  /* node boxes grow by this times their largest |coordinate| */
#define PH_BVH_PROJ_SLACK 0x1p-20f   /* leaf projection error bound, relative to |p - org| */
#define PH_BVH_CULL_SLACK 0x1p-16f   /* boxes are culled only beyond t (1 + this) of the best hit */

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
    uint32_t vstart;  /* its first vertex in the vertex stream (3 floats each) */
    uint32_t degree;  /* number of corners, >= 3 */
    uint32_t mesh_id; /* the mesh it came from */
    uint32_t face_id; /* its index in that mesh */
} ph_bvh_prim;

/* One primitive as the scene hands it to the build, in any order. */
typedef struct ph_bvh_source {
    const float    *pos;     /* the mesh's positions */
    const uint32_t *idx;     /* the face's corner vertex indices (degree of them) */
    uint32_t        degree;  /* >= 3 */
    uint32_t        mesh_id;
    uint32_t        face_id;
    float           ng[3];   /* unit normal */
} ph_bvh_source;

typedef struct ph_bvh {
    ph_bvh_node *nodes;      /* node_count nodes; nodes[0] is the root */
    size_t       node_count;
    ph_bvh_prim *prims;      /* prim_count primitives in leaf order */
    size_t       prim_count;
    float       *verts;      /* 3 * vert_count floats: the corners of prims in order */
    size_t       vert_count;
    float       *normals;    /* 3 * prim_count floats: unit normal of each prim */
    size_t       leaf_count;
    size_t       max_depth;
    double       sah_cost;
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

/* A ray prepared for the slab test. */
typedef struct ph_bvh_ray {
    float org[3];
    float inv[3];  /* 1 / dir per axis (+-inf for a zero component) */
    float slack[3];/* relative widening of the slab distances per axis, see bvh.c */
} ph_bvh_ray;

void ph__bvh_ray_setup(const ph_ray *ray, ph_bvh_ray *br);

/* A candidate hit inside the traversal. */
typedef struct ph_bvh_hit {
    float    t;
    int      winding;
    float    u, v;
    uint32_t prim;   /* index into prims (leaf order) */
} ph_bvh_hit;

/* Closest hit within [rs->tmin, rs->tmax]; ties go to the smallest (mesh, face).
 * stats may be NULL. */
bool ph__bvh_closest(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                     ph_fill_rule rule, ph_bvh_hit *hit, ph_trace_stats *stats);

/* Any hit within the interval; fills *hit (may be NULL) with the one found. */
bool ph__bvh_any(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_ray *br,
                 ph_fill_rule rule, ph_bvh_hit *hit, ph_trace_stats *stats);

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

/* The public hit for a candidate: ids, unit normal, clamped winding, and for
 * n-gons the fan triangle and its weights. */
void ph__bvh_hit_fill(const ph_bvh *bvh, const ph_rs_ray *rs, const ph_bvh_hit *bh, ph_hit *out);

/* For an n-gon hit (n >= 4): the fan triangle (0, k+1, k+2) of the face that
 * holds the hit, and the barycentric weights of its vertices k+1 and k+2.
 * winding is the face's ray-space winding sign as reported (> 0 front). */
void ph__bvh_fan_weights(const ph_rs_ray *rs, const float *verts, size_t n, int winding,
                         uint16_t *fan, float *u, float *v);

#endif /* PH_ACCEL_BVH_H */
