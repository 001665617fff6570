/*
 * polyhit/scene.h - scenes of polygon meshes behind a BVH, and the ray queries
 * on them: closest hit, any hit (occlusion), all hits along a ray, and batches
 * of each over threads.
 *
 * Life cycle: ph_scene_create, then ph_scene_add_mesh once per mesh, then
 * ph_scene_commit (per-face precompute and BVH build), then any number of
 * queries, then ph_scene_destroy.
 *
 * Faces keep their degree: triangles, quads and n-gons are intersected as what
 * they are, with the watertight ray-space test (see ph_intersect_watertight in
 * geom.h): a ray through a shared edge or vertex of a consistently oriented
 * mesh hits exactly one of the faces around it, and a ray crosses a closed
 * surface exactly once per crossing.
 *
 * Thread safety: a committed scene is immutable; any number of threads may
 * query it at once. ph_scene_add_mesh, ph_scene_commit and ph_scene_destroy
 * need exclusive access to the scene (no query or other call may run on it at
 * the same time). Different scenes are independent.
 *
 * Queries never allocate and never print. A query on a scene that is not
 * committed (or on NULL) is a miss.
 */
#ifndef POLYHIT_SCENE_H
#define POLYHIT_SCENE_H

#include "core.h"
#include "geom.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* An opaque scene. */
typedef struct ph_scene ph_scene;

/* How much effort the BVH build spends on tree quality. */
typedef enum ph_build_quality {
    PH_BUILD_QUALITY_DEFAULT = 0, /* binned SAH over all three axes */
    PH_BUILD_QUALITY_FAST,        /* binned SAH over the widest axis only, fewer bins */
    PH_BUILD_QUALITY_HIGH         /* for static scenes: more bins, and large faces entered
                                     several times (split references) when that lowers the
                                     tree's SAH cost; builds twice (docs/scene.md) */
} ph_build_quality;

/* Options for ph_scene_create. A zero-initialised struct means the defaults. */
typedef struct ph_scene_options {
    ph_allocator     allocator;    /* hooks for every allocation of the scene; zero: malloc */
    ph_fill_rule     rule;         /* what winding numbers are inside; zero: even-odd */
    ph_build_quality quality;      /* BVH build effort; zero: default */
    int              thread_count; /* threads for the build and for batches; 0: OpenMP's default */
} ph_scene_options;

/* The answer of a closest-hit query. Layout frozen: 36 bytes. */
typedef struct ph_hit {
    float    t;        /* ray parameter of the hit; +INFINITY on a miss */
    uint32_t mesh_id;  /* the id ph_scene_add_mesh returned; PH_INDEX_NONE on a miss */
    uint32_t face_id;  /* index of the face in its own mesh; PH_INDEX_NONE on a miss */
    float    u;        /* triangles: barycentric weight of vertex 1 (as Embree);
                          n-gons: weight of vertex fan+1 in the fan triangle (0, fan+1, fan+2) */
    float    v;        /* triangles: barycentric weight of vertex 2; n-gons: of vertex fan+2 */
    ph_vec3  ng;       /* unit geometric (Newell) normal of the face, towards its front side */
    int8_t   winding;  /* winding number of the face around the ray: > 0 front, < 0 back;
                          0 on a miss. Clamped to [-127, 127]. */
    uint8_t  reserved; /* always 0 */
    uint16_t fan;      /* n-gons: the fan triangle (0, fan+1, fan+2) that holds the hit;
                          triangles: 0 */
} ph_hit;

#ifndef __cplusplus
_Static_assert(sizeof(ph_hit) == 36, "ph_hit layout is frozen");
_Static_assert(offsetof(ph_hit, t) == 0 && offsetof(ph_hit, mesh_id) == 4 &&
               offsetof(ph_hit, face_id) == 8 && offsetof(ph_hit, u) == 12 &&
               offsetof(ph_hit, v) == 16 && offsetof(ph_hit, ng) == 20 &&
               offsetof(ph_hit, winding) == 32 && offsetof(ph_hit, fan) == 34,
               "ph_hit field offsets are frozen");
#endif

/* What a committed scene holds. */
typedef struct ph_scene_stats {
    size_t   mesh_count;        /* meshes added */
    size_t   face_count;        /* faces of all meshes, degenerate ones included */
    size_t   primitive_count;   /* faces in the BVH: face_count - degenerate_count */
    size_t   degenerate_count;  /* faces skipped: fewer than 3 corners, a non-finite
                                   coordinate, or an exactly zero Newell normal */
    uint32_t first_degenerate_mesh; /* mesh of the first skipped face; PH_INDEX_NONE if none */
    uint32_t first_degenerate_face; /* face of the first skipped face; PH_INDEX_NONE if none */
    size_t   triangle_count;    /* primitives with 3 corners */
    size_t   quad_count;        /* primitives with 4 corners */
    size_t   polygon_count;     /* primitives with 5 or more corners */
    size_t   node_count;        /* BVH nodes, leaves included */
    size_t   leaf_count;        /* BVH leaves */
    size_t   max_depth;         /* depth of the deepest leaf; the root has depth 0 */
    double   sah_cost;          /* surface area heuristic cost of the tree */
    size_t   memory_bytes;      /* bytes the scene holds, approximately */
    const char *kernel;         /* the single-ray traversal chosen at commit for this CPU:
                                   "scalar", "avx2", "avx512", or "avx2-quads" / "avx512-quads"
                                   (the same with the quad leaf inlined, for scenes mostly of
                                   quads); "none" for a scene without faces. A static string */
} ph_scene_stats;

/* Counters of one or more queries, for cost pictures and benchmarks. */
typedef struct ph_trace_stats {
    uint64_t rays;             /* queries counted */
    uint64_t nodes_visited;    /* BVH nodes whose box the ray entered */
    uint64_t boxes_tested;     /* ray-box tests */
    uint64_t primitives_tested;/* leaf primitive tests */
} ph_trace_stats;

/* Flags for ph_scene_intersect_ex. */
#define PH_TRACE_CLOSEST 0u /* closest hit, as ph_scene_intersect */
#define PH_TRACE_ANY     1u /* any hit, as ph_scene_occluded; hit->t is that hit's t */

/* Creates an empty scene. options may be NULL (defaults). On success *out is a
 * new scene the caller destroys with ph_scene_destroy; on failure *out is NULL.
 * Errors: PH_ERROR_INVALID_ARGUMENT (out NULL, alloc_fn without free_fn, a rule
 * or quality out of range, a negative thread count), PH_ERROR_OUT_OF_MEMORY. */
PH_API ph_status ph_scene_create(const ph_scene_options *options, ph_scene **out, ph_error *err);

/* Adds a mesh to a scene that is not yet committed. The scene copies the
 * positions, face offsets and corner indices it needs; the mesh may be freed
 * or changed right after the call. Every face offset and corner index is
 * checked: a failure names the mesh, face and corner, e.g. "mesh 0: face 3
 * corner 1: vertex index 57 out of range (40 vertices)". Faces with fewer than
 * three corners are accepted and counted as degenerate at commit. On success
 * *mesh_id (may be NULL) gets the mesh's id: 0 for the first mesh, then 1, ...
 * Errors: PH_ERROR_INVALID_ARGUMENT (NULL scene or mesh, NULL arrays with
 * non-zero counts, bad offsets or indices), PH_ERROR_LIMIT (a face of more than
 * PH_MESH_MAX_FACE_DEGREE corners, or 2^32 - 1 or more faces or corners in the
 * scene), PH_ERROR_STATE (the scene is committed), PH_ERROR_OUT_OF_MEMORY. On any
 * failure the scene is unchanged. */
PH_API ph_status ph_scene_add_mesh(ph_scene *scene, const ph_mesh *mesh, uint32_t *mesh_id,
                                   ph_error *err);

/* As ph_scene_add_mesh, with the same checks and errors, but without the copy:
 * the scene reads the mesh's positions, face offsets and corner indices where
 * they are when it is committed. They must stay allocated and unchanged until
 * ph_scene_commit has succeeded or the scene is destroyed (a commit that
 * failed reads them again when retried). A committed scene never reads them
 * again: the BVH holds its own copy of every coordinate, so the mesh may then
 * be freed. The scene never frees them. This saves the copy's time and its
 * memory, the mesh's size, until the commit (Embree's shared buffers). */
PH_API ph_status ph_scene_add_mesh_shared(ph_scene *scene, const ph_mesh *mesh, uint32_t *mesh_id,
                                          ph_error *err);

/* Commits the scene: computes each face's plane and degeneracy, skips and
 * counts degenerate faces, and builds the BVH (in parallel when OpenMP is
 * available). Committing an empty scene is fine (every query misses), and
 * committing again is a no-op. On failure (PH_ERROR_OUT_OF_MEMORY, or
 * PH_ERROR_INVALID_ARGUMENT for a NULL scene) the scene stays uncommitted and
 * unchanged, and commit may be called again. On success the scene frees its
 * copies of the meshes: the BVH holds every coordinate the queries read, so
 * a committed scene's memory is its acceleration structure. Commit also picks the scene's
 * traversal kernels from the CPU's features (AVX-512, AVX2 or the scalar
 * reference; every kernel gives bit-identical answers): the environment
 * variable PH_FORCE_SCALAR=1, read here, or the CMake option PH_FORCE_SCALAR
 * forces the scalar reference. */
PH_API ph_status ph_scene_commit(ph_scene *scene, ph_error *err);

/* Frees the scene and everything it holds. NULL does nothing. */
PH_API void ph_scene_destroy(ph_scene *scene);

/* Fills *out with the scene's counts. Errors: PH_ERROR_INVALID_ARGUMENT (NULL),
 * PH_ERROR_STATE (not committed). */
PH_API ph_status ph_scene_get_stats(const ph_scene *scene, ph_scene_stats *out, ph_error *err);

/* The closest hit of the ray in [tmin, tmax]: true and *hit filled on a hit,
 * false and *hit set to a miss (t = +INFINITY, ids PH_INDEX_NONE) otherwise.
 * hit may be NULL. When several faces are hit at the very same t, the one with
 * the smallest (mesh_id, face_id) wins, so the answer never depends on the tree.
 * Rays with a NaN or infinite origin, a zero or non-finite direction, a NaN
 * bound or tmin > tmax miss. */
PH_API bool ph_scene_intersect(const ph_scene *scene, const ph_ray *ray, ph_hit *hit);

/* True iff the ray hits any face in [tmin, tmax]; stops at the first one found. */
PH_API bool ph_scene_occluded(const ph_scene *scene, const ph_ray *ray);

/* Every hit of the ray in [tmin, tmax], sorted by t (ties by mesh_id, then
 * face_id), each face at most once: each surface crossing is reported exactly
 * once. Writes the min(capacity, total) nearest hits to hits (may be NULL when
 * capacity is 0) and returns the total number of hits, also when it exceeds
 * capacity. *count (may be NULL) gets the same total. */
PH_API size_t ph_scene_intersect_all(const ph_scene *scene, const ph_ray *ray, ph_hit *hits,
                                     size_t capacity, size_t *count);

/* ph_scene_intersect or ph_scene_occluded (flags PH_TRACE_CLOSEST or
 * PH_TRACE_ANY) that also adds its work to *stats (may be NULL): zero the
 * counters first, then sum over any number of rays. The answer is the same as
 * without stats. */
PH_API bool ph_scene_intersect_ex(const ph_scene *scene, const ph_ray *ray, unsigned flags,
                                  ph_hit *hit, ph_trace_stats *stats);

/* Closest hits of count rays into hits[0..count) (both arrays the caller's),
 * over thread_count threads (0: the scene's thread_count option, then OpenMP's
 * default). Each hit is exactly what ph_scene_intersect gives for its ray,
 * whatever the number of threads. Rays are taken 8 consecutive at a time:
 * coherent ones among them (neighbouring pixels of a camera, shadow rays from
 * neighbouring points towards a light) are traced together as a packet, which
 * is faster (order camera rays so that neighbours are adjacent); so are rays
 * from neighbouring points in directions apart (diffuse bounces off
 * neighbouring pixels' hits), each testing the boxes on its own, on scenes of
 * up to about 64 MB of nodes and faces; the others are traced each on its own
 * but interleaved, which overlaps their waits for memory: incoherent rays
 * (random directions, diffuse bounces) are also faster in a batch than one
 * ph_scene_intersect call at a time, most on scenes larger than the caches.
 * No allocation through the scene's hooks: the batch kernel's traversal
 * stacks take about 100 KiB of each tracing thread's stack. */
PH_API void ph_scene_intersect_batch(const ph_scene *scene, const ph_ray *rays, size_t count,
                                     ph_hit *hits, int thread_count);

/* Occlusion of count rays: occluded[i] = 1 when ray i hits anything, else 0.
 * Threads as for ph_scene_intersect_batch. */
PH_API void ph_scene_occluded_batch(const ph_scene *scene, const ph_ray *rays, size_t count,
                                    uint8_t *occluded, int thread_count);

/* ------------------------------------------- crossings and point containment
 *
 * Because every surface crossing of a ray is reported exactly once (also
 * through shared edges and vertices), counting hits is a reliable way to count
 * crossings, and crossing parity or the signed sum of windings along a ray is a
 * reliable point-in-solid test. docs/inside.md explains the rules below.
 *
 * Winding sign: a hit's winding (ph_hit.winding) is > 0 when the ray meets the
 * face's front side (dot(dir, normal) < 0: the ray enters a consistently
 * outward-oriented closed mesh there) and < 0 at a back face (it leaves). A
 * face that is a simple polygon (every face of a real mesh) winds exactly +1
 * or -1 around a ray through it; a self-overlapping polygon may wind +-2 or
 * more, and then counts as that many sheets of surface in the winding sums
 * below. */

/* The fixed direction of the containment rays: (1, sqrt 2, sqrt 3) / sqrt 6,
 * rounded to float. No small-integer plane is parallel to it (1, sqrt 2 and
 * sqrt 3 are independent over the rationals), so axis-aligned and other
 * "designed" faces are never seen edge-on; answers are reproducible because
 * the direction never changes. */
#define PH_INSIDE_DIR_X 0.408248290f
#define PH_INSIDE_DIR_Y 0.577350269f
#define PH_INSIDE_DIR_Z 0.707106781f

/* How ph_scene_contains decides inside from the crossings of the ray from the
 * point in the fixed direction. */
typedef enum ph_inside_rule {
    PH_INSIDE_PARITY = 0, /* inside iff the winding sum is odd (odd number of crossings
                             for simple faces): right for one closed mesh of either
                             orientation; nested or overlapping meshes cancel */
    PH_INSIDE_WINDING     /* inside iff the winding number is non-zero: right for
                             nested and overlapping closed meshes, consistently oriented */
} ph_inside_rule;

/* Counts the surface crossings of the ray within the closed interval
 * [tmin, tmax]: the number of faces it hits under the scene's fill rule, each
 * at most once, which is the total ph_scene_intersect_all returns. When
 * winding_sum is not NULL it gets the sum of the hits' winding numbers (not
 * their signs): +1 for each front face entered, -1 for each back face, and
 * +-k for a face whose polygon winds k times around the ray (possible only
 * for self-overlapping faces, and only under PH_RULE_NONZERO: under even-odd
 * a face of even winding is not hit and adds nothing). Rays that can hit
 * nothing (see ph_scene_intersect) give 0 and a sum of 0. Never allocates;
 * thread-safe on a committed scene. */
PH_API size_t ph_scene_count_crossings(const ph_scene *scene, const ph_ray *ray,
                                       int64_t *winding_sum);

/* Crossing counts of count rays: counts[i] (the caller's array) gets ray i's
 * count, and winding_sums[i] its winding sum when winding_sums is not NULL.
 * Threads as for ph_scene_intersect_batch; the results do not depend on the
 * number of threads. A NULL rays array gives zeros. */
PH_API void ph_scene_count_crossings_batch(const ph_scene *scene, const ph_ray *rays, size_t count,
                                           uint32_t *counts, int64_t *winding_sums,
                                           int thread_count);

/* The winding number of the scene's surfaces around a point: minus the winding
 * sum of the ray from the point in the fixed direction (PH_INSIDE_DIR_*), over
 * [0, +inf), with every face of non-zero winding counted whatever the scene's
 * fill rule. The sign is chosen so that a closed mesh whose faces are
 * counter-clockwise seen from outside (normals outward) gives +1 inside and 0
 * outside; an inward-oriented one gives -1 inside; nested or overlapping
 * closed meshes add up (2 inside both of two outward spheres).
 *
 * A point exactly on the surface: the ray starts at t = 0, which is in the
 * closed interval, so a face through the point counts, exactly once like any
 * crossing. The point therefore gets the answer of the points p - e*dir just
 * behind it on the ray's line, for every small enough e > 0 (in exact
 * arithmetic they see the very same crossings: the ray-space projection does
 * not depend on where on the line the origin is). For an outward mesh this
 * means: on the surface where dir leaves the solid (dot(dir, normal) > 0),
 * inside; where dir enters it (dot(dir, normal) < 0), outside. On a face that
 * dir grazes, on an edge or at a vertex, the same rule applied to the line.
 * Float rounding of the ray-space projection can change the answer only for
 * points within a few ulps of the surface.
 *
 * A point with a NaN or infinite coordinate, or a scene that is not
 * committed (or NULL), gives 0. Never allocates; thread-safe. */
PH_API int64_t ph_scene_winding_number(const ph_scene *scene, ph_vec3 point);

/* True iff the point is inside under `rule`: PH_INSIDE_PARITY, an odd
 * ph_scene_winding_number (for simple faces: an odd number of crossings);
 * PH_INSIDE_WINDING, a non-zero one. The answer is meaningful for closed
 * meshes (ph_mesh_report.closed); for other meshes it is still the parity or
 * winding along the fixed ray, which is not a property of the point. Points on
 * the surface as ph_scene_winding_number. An unknown rule gives false. */
PH_API bool ph_scene_contains(const ph_scene *scene, ph_vec3 point, ph_inside_rule rule);

/* Containment of count points: inside[i] (the caller's array) = 1 when point
 * i is inside under rule, else 0. Threads as for ph_scene_intersect_batch;
 * the results do not depend on the number of threads. */
PH_API void ph_scene_contains_batch(const ph_scene *scene, const ph_vec3 *points, size_t count,
                                    ph_inside_rule rule, uint8_t *inside, int thread_count);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_SCENE_H */
