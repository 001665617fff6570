/*
 * fuzz_common.h - what every fuzz target does with a mesh that loaded: check
 * it, report on it, commit it into a scene and trace a few rays at it, so that
 * the scene and the BVH see hostile meshes too (NaN and huge coordinates,
 * repeated vertices, faces of thousands of corners); small meshes' answers are
 * checked against a brute-force loop and the high-quality build.
 *
 * The targets follow libFuzzer's interface, LLVMFuzzerTestOneInput (Serebryany,
 * "Continuous fuzzing with libFuzzer and AddressSanitizer", SecDev 2016); the
 * same object files are linked either with libFuzzer or with replay_driver.c.
 */
#ifndef PH_FUZZ_COMMON_H
#define PH_FUZZ_COMMON_H

#include <polyhit/polyhit.h>

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Meshes above these sizes are only validated and committed: analysis,
 * subdivision and many rays would make each input slow and the fuzzer blind. */
#define FUZZ_MAX_ANALYZE_CORNERS 4096
#define FUZZ_MAX_SUBDIVIDE_CORNERS 512
#define FUZZ_RAYS 16
#define FUZZ_ALL_HITS 32

/* A failed invariant: abort, which libFuzzer and the replay driver report. */
#define FUZZ_ASSERT(c) do { if (!(c)) abort(); } while (0)

/* Ray k of the fuzz rays at mesh m (centre c of its finite box): from the
 * centre in fixed directions, and through vertices, where kernels go wrong. */
static inline ph_ray fuzz_ray(int k, ph_vec3 c, const ph_mesh *m)
{
    const float a = 0.3927f * (float)k;
    ph_ray r = { c, 0.0f, { cosf(a), sinf(a), 0.5f - (float)(k & 3) * 0.25f }, INFINITY };
    if (k & 1 && m->vertex_count) {
        const float *p = m->positions + 3 * ((size_t)k % m->vertex_count);
        r.dir.x = p[0] - c.x; r.dir.y = p[1] - c.y; r.dir.z = p[2] - c.z;
    }
    return r;
}

/* The centre of the box of m's finite vertices ([-1, 1]^3 if none). */
static inline ph_vec3 fuzz_centre(const ph_mesh *m)
{
    ph_aabb box = { { INFINITY, INFINITY, INFINITY }, { -INFINITY, -INFINITY, -INFINITY } };
    for (size_t i = 0; i < m->vertex_count; i++) {
        const float *p = m->positions + 3 * i;
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
            continue;
        box.lo.x = fminf(box.lo.x, p[0]); box.hi.x = fmaxf(box.hi.x, p[0]);
        box.lo.y = fminf(box.lo.y, p[1]); box.hi.y = fmaxf(box.hi.y, p[1]);
        box.lo.z = fminf(box.lo.z, p[2]); box.hi.z = fmaxf(box.hi.z, p[2]);
    }
    if (!(box.lo.x <= box.hi.x))
        box.lo.x = box.lo.y = box.lo.z = -1, box.hi.x = box.hi.y = box.hi.z = 1;
    const ph_vec3 c = { 0.5f * box.lo.x + 0.5f * box.hi.x, 0.5f * box.lo.y + 0.5f * box.hi.y,
                        0.5f * box.lo.z + 0.5f * box.hi.z };
    return c;
}

static inline void fuzz_trace(const ph_scene *scene, const ph_mesh *m)
{
    const ph_vec3 c = fuzz_centre(m);
    ph_hit hits[FUZZ_ALL_HITS];
    for (int k = 0; k < FUZZ_RAYS; k++) {
        const ph_ray r = fuzz_ray(k, c, m);
        ph_hit h;
        const bool hit = ph_scene_intersect(scene, &r, &h);
        const bool occ = ph_scene_occluded(scene, &r);
        FUZZ_ASSERT(hit == occ);
        size_t total = ph_scene_intersect_all(scene, &r, hits, FUZZ_ALL_HITS, NULL);
        FUZZ_ASSERT((total > 0) == hit);
        if (hit) {
            FUZZ_ASSERT(h.face_id < m->face_count);
            FUZZ_ASSERT(h.t >= r.tmin && h.t <= r.tmax);
            FUZZ_ASSERT(hits[0].t == h.t); /* the closest hit is the first of all hits */
        }
        for (size_t i = 1; i < total && i < FUZZ_ALL_HITS; i++)
            FUZZ_ASSERT(hits[i - 1].t <= hits[i].t);
    }
}

/* Two scenes of the same mesh built differently (the default and the
 * high-quality build, which may split faces into several references): the
 * same closest hit, the same occlusion, the same number of hits. */
static inline void fuzz_compare(const ph_scene *a, const ph_scene *b, const ph_mesh *m)
{
    const ph_vec3 c = fuzz_centre(m);
    for (int k = 0; k < FUZZ_RAYS; k++) {
        const ph_ray r = fuzz_ray(k, c, m);
        ph_hit ha, hb;
        const bool xa = ph_scene_intersect(a, &r, &ha), xb = ph_scene_intersect(b, &r, &hb);
        FUZZ_ASSERT(xa == xb);
        if (xa)
            FUZZ_ASSERT(ha.t == hb.t && ha.mesh_id == hb.mesh_id && ha.face_id == hb.face_id);
        FUZZ_ASSERT(ph_scene_occluded(a, &r) == ph_scene_occluded(b, &r));
        size_t na = 0, nb = 0;
        ph_scene_intersect_all(a, &r, NULL, 0, &na);
        ph_scene_intersect_all(b, &r, NULL, 0, &nb);
        FUZZ_ASSERT(na == nb);
    }
}

/* The scene of mesh m alone against a brute-force loop over its faces with
 * ph_intersect_watertight, the lecture-layer test of one polygon (the scene's
 * default fill rule, even-odd; faces that ph_polygon_analyze rejects skipped,
 * as the scene skips them): the same closest hit for ray r (t, then the
 * lowest face on a tie, as the scene orders hits). The BVH only decides which
 * faces are tested, so its boxes must never cull a hit that the face's own
 * test reports. For meshes of at most FUZZ_MAX_ANALYZE_CORNERS corners. */
static inline void fuzz_brute_ray(const ph_scene *scene, const ph_mesh *m, const ph_ray *r)
{
    static ph_vec3 v[FUZZ_MAX_ANALYZE_CORNERS];
    bool found = false;
    float best_t = 0.0f;
    size_t best_face = 0;
    for (size_t f = 0; f < m->face_count; f++) {
        const size_t b = m->face_offsets[f], n = m->face_offsets[f + 1] - b;
        for (size_t i = 0; i < n; i++) {
            const float *p = m->positions + 3 * (size_t)m->corner_vertex[b + i];
            v[i] = ph_vec3_make(p[0], p[1], p[2]);
        }
        ph_polygon_info info;
        if (ph_polygon_analyze(v, n, 0.0f, &info) & PH_DEFECTS_REJECTED)
            continue;
        ph_ray_space_hit h;
        if (ph_intersect_watertight(r, v, n, PH_RULE_EVEN_ODD, &h) && (!found || h.t < best_t)) {
            best_t = h.t;
            best_face = f;
            found = true;
        }
    }
    ph_hit h;
    const bool hit = ph_scene_intersect(scene, r, &h);
    FUZZ_ASSERT(hit == found);
    if (hit)
        FUZZ_ASSERT(h.t == best_t && h.face_id == best_face);
}

static inline void fuzz_brute(const ph_scene *scene, const ph_mesh *m)
{
    const ph_vec3 c = fuzz_centre(m);
    for (int k = 0; k < FUZZ_RAYS; k++) {
        const ph_ray r = fuzz_ray(k, c, m);
        fuzz_brute_ray(scene, m, &r);
    }
}

/* Everything a loaded mesh goes through; frees it. */
static inline void fuzz_use_mesh(ph_mesh *m)
{
    ph_error err;
    memset(&err, 0, sizeof err);
    FUZZ_ASSERT(ph_mesh_validate(m, &err) == PH_OK); /* loaders' meshes always pass */
    if (m->corner_count <= FUZZ_MAX_ANALYZE_CORNERS) {
        ph_mesh_report rep;
        if (ph_mesh_analyze(m, 1e-4f, &rep, &err) == PH_OK)
            FUZZ_ASSERT(rep.face_count == m->face_count);
    }
    if (m->corner_count <= FUZZ_MAX_SUBDIVIDE_CORNERS) {
        ph_mesh sub;
        if (ph_mesh_subdivide_midpoint(m, 1, &sub, &err) == PH_OK) {
            FUZZ_ASSERT(ph_mesh_validate(&sub, &err) == PH_OK);
            ph_mesh_destroy(&sub);
        }
    }
    ph_scene *scene = NULL;
    if (ph_scene_create(NULL, &scene, &err) == PH_OK) {
        if (ph_scene_add_mesh(scene, m, NULL, &err) == PH_OK &&
            ph_scene_commit(scene, &err) == PH_OK) {
            ph_scene_stats st;
            FUZZ_ASSERT(ph_scene_get_stats(scene, &st, &err) == PH_OK);
            FUZZ_ASSERT(st.primitive_count + st.degenerate_count == m->face_count);
            fuzz_trace(scene, m);
            if (m->corner_count <= FUZZ_MAX_ANALYZE_CORNERS)
                fuzz_brute(scene, m);
            ph_scene_options hq;
            memset(&hq, 0, sizeof hq);
            hq.quality = PH_BUILD_QUALITY_HIGH;
            ph_scene *high = NULL;
            if (m->corner_count <= FUZZ_MAX_ANALYZE_CORNERS && ph_scene_create(&hq, &high, &err) == PH_OK &&
                ph_scene_add_mesh(high, m, NULL, &err) == PH_OK && ph_scene_commit(high, &err) == PH_OK)
                fuzz_compare(scene, high, m);
            ph_scene_destroy(high);
        }
        ph_scene_destroy(scene);
    }
    ph_mesh_destroy(m);
}

/* A material library for OBJ input: the bytes after the first NUL, if any. */
typedef struct fuzz_mtl { const uint8_t *data; size_t size; } fuzz_mtl;

static inline const void *fuzz_mtl_resolve(void *user, const char *name, size_t *size)
{
    (void)name;
    const fuzz_mtl *m = user;
    if (!m->data)
        return NULL;
    *size = m->size;
    return m->data;
}

/* Loads data with `load`, the options naming `name`; OBJ gets the library
 * after a NUL byte. A failure must leave the mesh zeroed and name a status. */
typedef ph_status (*fuzz_loader)(const void *, size_t, const ph_mesh_load_options *, ph_mesh *,
                                 ph_error *);

static inline void fuzz_load(fuzz_loader load, const uint8_t *data, size_t size, const char *name)
{
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.file_name = name;
    fuzz_mtl mtl = { NULL, 0 };
    const uint8_t *nul = size ? memchr(data, 0, size) : NULL;
    if (nul && load == ph_mesh_load_obj_memory) {
        mtl.data = nul + 1;
        mtl.size = size - (size_t)(nul + 1 - data);
        size = (size_t)(nul - data);
        opt.mtl_resolve = fuzz_mtl_resolve;
        opt.mtl_user = &mtl;
    }
    ph_mesh m;
    ph_error err;
    memset(&err, 0, sizeof err);
    const ph_status st = load(data, size, &opt, &m, &err);
    if (st == PH_OK) {
        fuzz_use_mesh(&m);
        return;
    }
    FUZZ_ASSERT(err.status == st && err.message[0] != '\0');
    const ph_mesh zero = { 0 };
    FUZZ_ASSERT(memcmp(&m, &zero, sizeof m) == 0);
    char line[512];
    ph_error_format(&err, line, sizeof line);
    FUZZ_ASSERT(strchr(line, '\n') == NULL);
}

#endif /* PH_FUZZ_COMMON_H */
