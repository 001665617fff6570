/*
 * scene.c - the public scene: meshes copied and validated on add, per-face
 * precompute (Newell normal and the exact zero-area test of geom/newell.c) and
 * the BVH build on commit, and the closest / any / all-hit queries and their
 * batches over OpenMP threads. The geometry is in accel/bvh.c and
 * geom/ray_space.h (Woop, Benthin & Wald, JCGT 2013, generalised to n-gons).
 */
#include "polyhit/scene.h"

#include "accel/bvh.h"
#include "core/internal.h"
#include "geom/internal.h"
#include "geom/ray_space.h"
#include "scene/scene_internal.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#if defined(PH_HAVE_OPENMP)
#  include <omp.h>
#endif

#define PH_BATCH_CHUNK 64           /* rays per static-schedule chunk of a batch */
#define PH_BATCH_MIN_PARALLEL 256   /* smaller batches run on the calling thread */

/* ------------------------------------------------------------- life cycle */

ph_status ph_scene_create(const ph_scene_options *options, ph_scene **out, ph_error *err)
{
    if (!out)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_scene_create: out is NULL");
    *out = NULL;
    ph_scene_options opt;
    if (options)
        opt = *options;
    else
        memset(&opt, 0, sizeof opt);
    if (opt.allocator.alloc_fn && !opt.allocator.free_fn)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "allocator: alloc_fn is set but free_fn is NULL");
    if (opt.rule != PH_RULE_EVEN_ODD && opt.rule != PH_RULE_NONZERO)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "unknown fill rule %d", (int)opt.rule);
    if (opt.quality != PH_BUILD_QUALITY_DEFAULT && opt.quality != PH_BUILD_QUALITY_FAST &&
        opt.quality != PH_BUILD_QUALITY_HIGH)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "unknown build quality %d",
                             (int)opt.quality);
    if (opt.thread_count < 0)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "thread count %d is negative",
                             opt.thread_count);
    ph_scene *s = ph__alloc(&opt.allocator, sizeof *s);
    if (!s)
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory creating a scene");
    memset(s, 0, sizeof *s);
    s->alloc = opt.allocator;
    s->rule = opt.rule;
    s->quality = opt.quality;
    s->thread_count = opt.thread_count;
    *out = s;
    return PH_OK;
}

static void mesh_free(const ph_allocator *a, scene_mesh *m)
{
    if (!m->shared) { /* the scene's own copies: allocated here, freed here */
        ph__free(a, (void *)(uintptr_t)m->positions, m->vertex_count * 3 * sizeof(float));
        ph__free(a, (void *)(uintptr_t)m->face_offsets, (m->face_count + 1) * sizeof(uint32_t));
        ph__free(a, (void *)(uintptr_t)m->corner_vertex, m->corner_count * sizeof(uint32_t));
    }
    memset(m, 0, sizeof *m);
}

void ph_scene_destroy(ph_scene *scene)
{
    if (!scene)
        return;
    const ph_allocator a = scene->alloc;
    for (size_t i = 0; i < scene->mesh_count; i++)
        mesh_free(&a, &scene->meshes[i]);
    ph__free(&a, scene->meshes, scene->mesh_capacity * sizeof(scene_mesh));
    ph__bvh_free(&scene->bvh, &a);
    ph__free(&a, scene, sizeof *scene);
}

/* Checks a mesh's arrays; every message names the mesh, and face and corner
 * where there is one. */
static ph_status mesh_validate(const ph_mesh *m, size_t id, ph_error *err)
{
    if (m->vertex_count >= PH_INDEX_NONE)
        return ph__error_set(err, PH_ERROR_LIMIT, "mesh %zu: %zu vertices (limit %u)", id,
                             m->vertex_count, PH_INDEX_NONE - 1u);
    if (m->face_count >= PH_INDEX_NONE)
        return ph__error_set(err, PH_ERROR_LIMIT, "mesh %zu: %zu faces (limit %u)", id,
                             m->face_count, PH_INDEX_NONE - 1u);
    if (m->corner_count >= PH_INDEX_NONE)
        return ph__error_set(err, PH_ERROR_LIMIT, "mesh %zu: %zu corners (limit %u)", id,
                             m->corner_count, PH_INDEX_NONE - 1u);
    if (m->vertex_count && !m->positions)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "mesh %zu: positions is NULL with %zu vertices", id, m->vertex_count);
    if (m->face_count && !m->face_offsets)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "mesh %zu: face_offsets is NULL with %zu faces", id, m->face_count);
    if (m->corner_count && !m->corner_vertex)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "mesh %zu: corner_vertex is NULL with %zu corners", id, m->corner_count);
    if (m->face_count == 0) {
        if (m->corner_count)
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                 "mesh %zu: %zu corners but no faces", id, m->corner_count);
        return PH_OK;
    }
    if (m->face_offsets[0] != 0)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "mesh %zu: face_offsets[0] is %u, not 0", id, m->face_offsets[0]);
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t b = m->face_offsets[f], e = m->face_offsets[f + 1];
        if (e < b)
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                 "mesh %zu: face %zu: offsets decrease (%u, then %u)", id, f, b, e);
        if (e > m->corner_count)
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                 "mesh %zu: face %zu: corners end at %u, past corner_count %zu",
                                 id, f, e, m->corner_count);
        if (e - b > PH_MESH_MAX_FACE_DEGREE)
            return ph__error_set(err, PH_ERROR_LIMIT, "mesh %zu: face %zu has %u corners (limit %u)",
                                 id, f, e - b, PH_MESH_MAX_FACE_DEGREE);
        for (uint32_t c = b; c < e; c++)
            if (m->corner_vertex[c] >= m->vertex_count)
                return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                     "mesh %zu: face %zu corner %u: vertex index %u out of range "
                                     "(%zu vertices)",
                                     id, f, c - b, m->corner_vertex[c], m->vertex_count);
    }
    if (m->face_offsets[m->face_count] != m->corner_count)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "mesh %zu: face_offsets[%zu] is %u but corner_count is %zu", id,
                             m->face_count, m->face_offsets[m->face_count], m->corner_count);
    return PH_OK;
}

/* ph_scene_add_mesh and ph_scene_add_mesh_shared: the checks, then the mesh
 * as a copy or (shared) as the caller's arrays. */
static ph_status add_mesh(ph_scene *scene, const ph_mesh *mesh, bool shared, uint32_t *mesh_id, ph_error *err)
{
    if (!scene || !mesh)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "%s: %s is NULL",
                             shared ? "ph_scene_add_mesh_shared" : "ph_scene_add_mesh", scene ? "mesh" : "scene");
    if (scene->committed)
        return ph__error_set(err, PH_ERROR_STATE,
                             "scene is committed; meshes can only be added before ph_scene_commit");
    const size_t id = scene->mesh_count;
    if (id >= PH_INDEX_NONE - 1u)
        return ph__error_set(err, PH_ERROR_LIMIT, "too many meshes in one scene");
    ph_status st = mesh_validate(mesh, id, err);
    if (st != PH_OK)
        return st;
    size_t faces, corners;
    if (!ph__add_size(scene->total_faces, mesh->face_count, &faces) || faces >= UINT32_MAX / 2 ||
        !ph__add_size(scene->total_corners, mesh->corner_count, &corners) ||
        corners >= PH_INDEX_NONE)
        return ph__error_set(err, PH_ERROR_LIMIT,
                             "mesh %zu: the scene would hold more than %u faces or %u corners", id,
                             (unsigned)(UINT32_MAX / 2), PH_INDEX_NONE - 1u);
    const ph_allocator *a = &scene->alloc;
    if (scene->mesh_count == scene->mesh_capacity) {
        const size_t cap = scene->mesh_capacity ? 2 * scene->mesh_capacity : 4;
        scene_mesh *grown = ph__realloc_array(a, scene->meshes, scene->mesh_capacity, cap,
                                              sizeof(scene_mesh));
        if (!grown)
            return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "mesh %zu: out of memory", id);
        scene->meshes = grown;
        scene->mesh_capacity = cap;
    }
    scene_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = mesh->vertex_count;
    m.face_count = mesh->face_count;
    m.corner_count = mesh->corner_count;
    if (shared) {
        m.shared = true;
        m.positions = mesh->positions;
        m.face_offsets = mesh->face_offsets;
        m.corner_vertex = mesh->corner_vertex;
    } else {
        float *pos = ph__alloc_array(a, m.vertex_count, 3 * sizeof(float));
        uint32_t *off = ph__alloc_array(a, m.face_count + 1, sizeof(uint32_t));
        uint32_t *cv = ph__alloc_array(a, m.corner_count, sizeof(uint32_t));
        m.positions = pos;
        m.face_offsets = off;
        m.corner_vertex = cv;
        if (!pos || !off || !cv) {
            mesh_free(a, &m);
            return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "mesh %zu: out of memory copying it", id);
        }
        if (m.vertex_count)
            memcpy(pos, mesh->positions, m.vertex_count * 3 * sizeof(float));
        if (m.face_count)
            memcpy(off, mesh->face_offsets, (m.face_count + 1) * sizeof(uint32_t));
        else
            off[0] = 0;
        if (m.corner_count)
            memcpy(cv, mesh->corner_vertex, m.corner_count * sizeof(uint32_t));
    }
    scene->meshes[scene->mesh_count++] = m;
    scene->total_faces = faces;
    scene->total_corners = corners;
    if (mesh_id)
        *mesh_id = (uint32_t)id;
    return PH_OK;
}

ph_status ph_scene_add_mesh(ph_scene *scene, const ph_mesh *mesh, uint32_t *mesh_id, ph_error *err)
{
    return add_mesh(scene, mesh, false, mesh_id, err);
}

ph_status ph_scene_add_mesh_shared(ph_scene *scene, const ph_mesh *mesh, uint32_t *mesh_id, ph_error *err)
{
    return add_mesh(scene, mesh, true, mesh_id, err);
}

#define PH_COMMIT_MIN_PARALLEL 16384 /* fewer faces are precomputed on one thread */

ph_status ph_scene_commit(ph_scene *scene, ph_error *err)
{
    if (!scene)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_scene_commit: scene is NULL");
    if (scene->committed)
        return PH_OK;
    const ph_allocator *a = &scene->alloc;
    ph_scene_stats st;
    memset(&st, 0, sizeof st);
    st.mesh_count = scene->mesh_count;
    st.face_count = scene->total_faces;
    st.first_degenerate_mesh = PH_INDEX_NONE;
    st.first_degenerate_face = PH_INDEX_NONE;
    /* A region, as the build's other temporaries (accel/bvh.c). */
    ph_region src_r;
    ph_bvh_source *src = ph__region_alloc(a, scene->total_faces, sizeof *src, PH_WIDE_ALIGN, &src_r);
    if (!src)
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory committing %zu faces",
                             scene->total_faces);
    /* Per-face precompute, in parallel: each face's degeneracy goes to its
     * own slot (degree 0 marks a skipped face); then one ordered pass
     * compacts the slots, so the result does not depend on the thread count. */
    const int threads = ph__scene_batch_threads(scene, scene->thread_count);
    (void)threads;
    size_t base = 0;
    for (size_t mi = 0; mi < scene->mesh_count; mi++) {
        const scene_mesh *m = &scene->meshes[mi];
        ph_bvh_source *ms = src + base;
        const ptrdiff_t nf = (ptrdiff_t)m->face_count;
#if defined(PH_HAVE_OPENMP)
#  pragma omp parallel for schedule(static) num_threads(threads) \
      if(nf >= PH_COMMIT_MIN_PARALLEL && threads > 1) default(none) shared(m, ms, nf, mi)
#endif
        for (ptrdiff_t f = 0; f < nf; f++) {
            const uint32_t b = m->face_offsets[f];
            const size_t degree = m->face_offsets[f + 1] - b;
            ph_bvh_source *s = &ms[f];
            s->pos = m->positions;
            s->idx = m->corner_vertex + b;
            s->mesh_id = (uint32_t)mi;
            s->face_id = (uint32_t)f;
            s->degree = ph__polygon_has_zero_area_indexed(m->positions, m->corner_vertex + b, degree, NULL)
                            ? 0
                            : (uint32_t)degree;
        }
        base += m->face_count;
    }
    size_t n = 0;
    for (size_t i = 0; i < scene->total_faces; i++) {
        const ph_bvh_source *s = &src[i];
        if (s->degree == 0) {
            if (st.degenerate_count++ == 0) {
                st.first_degenerate_mesh = s->mesh_id;
                st.first_degenerate_face = s->face_id;
            }
            continue;
        }
        if (s->degree == 3)
            st.triangle_count++;
        else if (s->degree == 4)
            st.quad_count++;
        else
            st.polygon_count++;
        src[n++] = *s;
    }
    ph_bvh_params params;
    params.quality = scene->quality;
    params.thread_count = scene->thread_count;
    ph_status status = ph__bvh_build(&scene->bvh, src, n, &params, a, err);
    ph__region_free(a, &src_r);
    if (status != PH_OK)
        return status;
    st.primitive_count = n;
    st.node_count = scene->bvh.node_count;
    st.leaf_count = scene->bvh.leaf_count;
    st.max_depth = scene->bvh.max_depth;
    st.sah_cost = scene->bvh.sah_cost;
    st.kernel = scene->bvh.kernel_name ? scene->bvh.kernel_name : "none";
    /* The BVH holds every coordinate that a query reads (in its blocks, or
     * copied for the records), so the meshes' copies are not needed any
     * more: a committed scene keeps only its acceleration structure. */
    for (size_t mi = 0; mi < scene->mesh_count; mi++)
        mesh_free(a, &scene->meshes[mi]);
    size_t bytes = sizeof *scene + scene->mesh_capacity * sizeof(scene_mesh);
    /* The binary nodes are gone by now: only the wide tree is counted. */
    const ph_bvh *bvh = &scene->bvh;
    bytes += bvh->prims_region.bytes + bvh->vert_count * 3 * sizeof(float) + bvh->wide_region.bytes +
             bvh->blocks_region.bytes + bvh->pblocks_region.bytes + bvh->piece_count * sizeof(ph_bvh_piece) +
             bvh->lane_piece_count * sizeof(uint32_t);
    st.memory_bytes = bytes;
    scene->stats = st;
    scene->committed = true;
    return PH_OK;
}

ph_status ph_scene_get_stats(const ph_scene *scene, ph_scene_stats *out, ph_error *err)
{
    if (!scene || !out)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_scene_get_stats: %s is NULL",
                             scene ? "out" : "scene");
    if (!scene->committed)
        return ph__error_set(err, PH_ERROR_STATE, "scene is not committed");
    *out = scene->stats;
    return PH_OK;
}

/* ---------------------------------------------------------------- queries */

static void hit_clear(ph_hit *hit)
{
    memset(hit, 0, sizeof *hit);
    hit->t = INFINITY;
    hit->mesh_id = PH_INDEX_NONE;
    hit->face_id = PH_INDEX_NONE;
}

/* Rays that can hit nothing are refused before any traversal: a NaN origin
 * would otherwise pass every slab test and visit the whole tree. */
bool ph__scene_ray_prepare(const ph_scene *scene, const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br)
{
    if (!scene || !ray || !scene->committed || scene->bvh.node_count == 0)
        return false;
    return ph__bvh_ray_prepare(ray, rs, br);
}

/* A query through the scene's generic path: ray preparation, kernel and hit
 * fill as three calls, counters kept. Out of line, so that the one-call path
 * below pays for none of its registers. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static bool intersect_generic(const ph_scene *scene, const ph_ray *ray, unsigned flags, ph_hit *hit,
                              ph_trace_stats *stats)
{
    ph_rs_ray rs;
    ph_bvh_ray br;
    ph_bvh_hit bh;
    bool found = false;
    if (ph__scene_ray_prepare(scene, ray, &rs, &br))
        found = ph__bvh_trace(&scene->bvh, &rs, &br, scene->rule, (flags & PH_TRACE_ANY) ? 1 : 0,
                              hit ? &bh : NULL, stats);
    else
        ph__bvh_stats_add(stats, 0, 0, 0);
    if (hit) {
        if (found)
            ph__bvh_hit_fill(&scene->bvh, &bh, hit);
        else
            hit_clear(hit);
    }
    return found;
}

/* The kernel's one-call query (no counters to keep), when the scene has one
 * (committed, a SIMD kernel): true with *found, *hit as the query's answer;
 * false when intersect_generic must answer. */
static inline bool query1(const ph_scene *scene, const ph_ray *ray, int any, ph_hit *hit, bool *found)
{
    if (!scene || !ray || !scene->committed || !scene->bvh.wide_query1)
        return false;
    *found = scene->bvh.wide_query1(&scene->bvh, ray, scene->rule, any, hit);
    if (hit && !*found)
        hit_clear(hit);
    return true;
}

bool ph_scene_intersect_ex(const ph_scene *scene, const ph_ray *ray, unsigned flags, ph_hit *hit,
                           ph_trace_stats *stats)
{
    bool found;
    if (!stats && query1(scene, ray, (flags & PH_TRACE_ANY) ? 1 : 0, hit, &found))
        return found;
    return intersect_generic(scene, ray, flags, hit, stats);
}

bool ph_scene_intersect(const ph_scene *scene, const ph_ray *ray, ph_hit *hit)
{
    bool found;
    if (query1(scene, ray, 0, hit, &found))
        return found;
    return intersect_generic(scene, ray, PH_TRACE_CLOSEST, hit, NULL);
}

bool ph_scene_occluded(const ph_scene *scene, const ph_ray *ray)
{
    bool found;
    if (query1(scene, ray, 1, NULL, &found))
        return found;
    return intersect_generic(scene, ray, PH_TRACE_ANY, NULL, NULL);
}

size_t ph_scene_intersect_all(const ph_scene *scene, const ph_ray *ray, ph_hit *hits,
                              size_t capacity, size_t *count)
{
    ph_rs_ray rs;
    ph_bvh_ray br;
    size_t total = 0;
    if (!hits)
        capacity = 0;
    if (ph__scene_ray_prepare(scene, ray, &rs, &br)) {
        total = ph__bvh_all(&scene->bvh, &rs, &br, scene->rule, hits, capacity);
    }
    if (count)
        *count = total;
    return total;
}

int ph__scene_batch_threads(const ph_scene *scene, int thread_count)
{
    if (thread_count > 0)
        return thread_count;
    if (scene && scene->thread_count > 0)
        return scene->thread_count;
#if defined(PH_HAVE_OPENMP)
    return omp_get_max_threads();
#else
    return 1;
#endif
}

/* Up to 8 rays of a batch through the scene's 8-ray kernel (coherent rays as
 * one packet): closest hits into hits[], or, with hits NULL, occlusion into
 * occluded[]. Each answer is the single-ray query's. */
static void batch8(const ph_scene *scene, const ph_ray *rays, size_t n, ph_hit *hits, uint8_t *occluded)
{
    ph_rs_ray rs[8];
    ph_bvh_hit bh[8];
    const bool ready = scene && scene->committed && scene->bvh.node_count > 0;
    const unsigned found =
        ready ? ph__bvh_trace8(&scene->bvh, rays, (unsigned)n, scene->rule, hits ? 0 : 1, hits ? bh : NULL, rs) : 0;
    for (size_t k = 0; k < n; k++) {
        if (!hits)
            occluded[k] = (uint8_t)(found >> k & 1u);
        else if (found >> k & 1u)
            ph__bvh_hit_fill(&scene->bvh, &bh[k], &hits[k]);
        else
            hit_clear(&hits[k]);
    }
}

/* A batch as groups of 8 consecutive rays, on `threads` threads. */
static void batch(const ph_scene *scene, const ph_ray *rays, size_t count, ph_hit *hits, uint8_t *occluded,
                  int threads)
{
    const ptrdiff_t groups = (ptrdiff_t)((count + 7) / 8);
    /* A parallel region costs about a microsecond even when its if() clause
     * keeps it on one thread: small batches (a renderer's tile of camera
     * rays) skip it. */
    if (count < PH_BATCH_MIN_PARALLEL || threads <= 1) {
        for (size_t i = 0; i < count; i += 8)
            batch8(scene, rays + i, count - i < 8 ? count - i : 8, hits ? hits + i : NULL, occluded ? occluded + i : NULL);
        return;
    }
#if defined(PH_HAVE_OPENMP)
#  pragma omp parallel for schedule(static, PH_BATCH_CHUNK / 8) num_threads(threads) \
      default(none) shared(scene, rays, hits, occluded, count, groups)
#endif
    for (ptrdiff_t g = 0; g < groups; g++) {
        const size_t i = (size_t)g * 8;
        batch8(scene, rays + i, count - i < 8 ? count - i : 8, hits ? hits + i : NULL, occluded ? occluded + i : NULL);
    }
}

void ph_scene_intersect_batch(const ph_scene *scene, const ph_ray *rays, size_t count, ph_hit *hits,
                              int thread_count)
{
    if (!hits || count == 0)
        return;
    if (!rays) {
        for (size_t i = 0; i < count; i++)
            hit_clear(&hits[i]);
        return;
    }
    batch(scene, rays, count, hits, NULL, ph__scene_batch_threads(scene, thread_count));
}

void ph_scene_occluded_batch(const ph_scene *scene, const ph_ray *rays, size_t count,
                             uint8_t *occluded, int thread_count)
{
    if (!occluded || count == 0)
        return;
    if (!rays) {
        memset(occluded, 0, count);
        return;
    }
    batch(scene, rays, count, NULL, occluded, ph__scene_batch_threads(scene, thread_count));
}
