/*
 * embree_compare.c - polyhit against Intel Embree 3 on identical rays.
 *
 * Loads one mesh with polyhit's loader, builds a polyhit scene and an Embree
 * scene of the same faces (n-gons fan-triangulated for Embree, which has no
 * general polygons), generates the three ray kinds of ph_rays_generate
 * (primary: a close camera view; random; diffuse bounces), and times closest
 * hit (ph_scene_intersect / rtcIntersect1) and any hit (ph_scene_occluded /
 * rtcOccluded1) at each thread count, interleaving the two libraries within
 * every repeat, with the same OpenMP static schedule over the rays. Each kind
 * is also traced in groups of 8 consecutive rays: ph_scene_intersect_batch
 * against rtcIntersect8 and ph_scene_occluded_batch against rtcOccluded8
 * (coherent camera rays as packets in both libraries; the incoherent kinds
 * interleaved in polyhit's, and in Embree's taken by its hybrid traversal,
 * which drops to single rays when a packet scatters). Prints medians as
 * markdown rows and as `csv,` lines that bench/run.sh collects. Each ratio is the ratio of the two medians;
 * next to it, in parentheses, the lowest and highest ratio of a single repeat
 * (the two libraries' runs of one repeat follow each other, so a repeat's
 * ratio sees the host as it was then): when that span is wider than the gap
 * being read off a cell, the host decided it, not the code. The csv lines
 * end with the spans (the build's line then with the faults and system
 * times, below).
 *
 * Watertightness: from a point inside a closed mesh (found by crossing parity
 * along several rays), one ray aimed exactly at every vertex and every edge
 * midpoint, direction = target - origin in float; a ray that reports no hit
 * escaped. Counted for polyhit, Embree's default mode and RTC_SCENE_FLAG_ROBUST.
 *
 * Builds: besides each build's time, the page faults it took and the system
 * time it spent (getrusage, the whole process: every thread), medians over
 * the repeats. They show how much of a build is the kernel handing out and
 * zeroing fresh memory, which on a virtual machine depends on the host as
 * much as on the library: one fault maps a page of 4 KiB or, for a
 * transparent huge page, of 2 MiB. polyhit keeps the mappings of a
 * destroyed scene's arrays, up to 32 MiB, for the next commit; Embree's
 * smaller arrays come from glibc's heap, which keeps or trims freed memory by
 * thresholds that move with the whole process's allocations, so that
 * Embree's build of a small mesh took 0 faults or about 1,000 depending on
 * what polyhit had allocated before it. The program therefore fixes glibc's
 * thresholds at their largest (mallopt: blocks up to 32 MiB from the heap,
 * which is never trimmed), so that Embree's builds always reuse warm memory.
 *
 * Memory: polyhit's ph_scene_stats.memory_bytes (what a committed scene
 * holds: its acceleration structure, the mesh copies being freed at commit);
 * Embree's through rtcSetDeviceMemoryMonitorFunction, the peak bytes that the
 * build holds (Embree shares the caller's vertex buffer, which is not
 * counted).
 *
 *   embree_compare MESH [--rays N] [--repeats R] [--threads 1,2] [--name NAME]
 *                  [--watertight-max-faces N]   (default 1000000)
 */
#include <polyhit/polyhit.h>

#include "bench_util.h"

#include <embree3/rtcore.h>

#include <malloc.h>
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#ifdef _OPENMP
#  include <omp.h>
#endif

#define CHUNK 64          /* rays per static-schedule chunk, both libraries */
#define MAX_THREADS 8     /* thread counts on the command line */
#define MAX_REPEATS 31
#define PARITY_RAYS 7     /* rays that must agree that a point is inside */

/* The process's minor page faults and system time (ms) so far. */
static void usage_now(double *faults, double *sys_ms)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    *faults = (double)ru.ru_minflt;
    *sys_ms = (double)ru.ru_stime.tv_sec * 1e3 + (double)ru.ru_stime.tv_usec * 1e-3;
}

/* The lowest and highest of emb[r] / ph[r] over the repeats: the per-repeat
 * ratios of Embree's time to polyhit's (> 1: polyhit faster). */
static void ratio_span(const double *emb, const double *ph, int n, double span[2])
{
    span[0] = INFINITY;
    span[1] = -INFINITY;
    for (int r = 0; r < n; r++) {
        const double q = emb[r] / ph[r];
        span[0] = q < span[0] ? q : span[0];
        span[1] = q > span[1] ? q : span[1];
    }
}

/* ------------------------------------------------------------ Embree side */

static _Atomic long long emb_bytes, emb_peak;

static bool memory_monitor(void *user, ssize_t bytes, bool post)
{
    (void)user;
    (void)post;
    const long long now = atomic_fetch_add(&emb_bytes, (long long)bytes) + (long long)bytes;
    long long peak = atomic_load(&emb_peak);
    while (now > peak && !atomic_compare_exchange_weak(&emb_peak, &peak, now))
        ;
    return true;
}

typedef struct tri_soup {
    float    *pos;    /* the mesh's positions, padded by one float for Embree's SIMD loads */
    uint32_t *tri;    /* 3 per triangle */
    uint32_t *face;   /* face of each triangle */
    size_t    vertex_count, tri_count;
} tri_soup;

static void soup_make(const ph_mesh *m, tri_soup *s)
{
    s->vertex_count = m->vertex_count;
    s->pos = malloc((3 * m->vertex_count + 1) * sizeof(float));
    memcpy(s->pos, m->positions, 3 * m->vertex_count * sizeof(float));
    s->pos[3 * m->vertex_count] = 0.0f;
    size_t n = 0;
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t d = m->face_offsets[f + 1] - m->face_offsets[f];
        n += d >= 3 ? d - 2 : 0;
    }
    s->tri = malloc(3 * n * sizeof(uint32_t) + 1);
    s->face = malloc(n * sizeof(uint32_t) + 1);
    s->tri_count = n;
    n = 0;
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t b = m->face_offsets[f], d = m->face_offsets[f + 1] - b;
        for (uint32_t k = 0; d >= 3 && k + 2 < d; k++) {
            s->tri[3 * n] = m->corner_vertex[b];
            s->tri[3 * n + 1] = m->corner_vertex[b + k + 1];
            s->tri[3 * n + 2] = m->corner_vertex[b + k + 2];
            s->face[n++] = (uint32_t)f;
        }
    }
}

static RTCScene emb_build(RTCDevice dev, const tri_soup *s, bool robust)
{
    RTCScene sc = rtcNewScene(dev);
    if (robust)
        rtcSetSceneFlags(sc, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, s->pos, 0,
                               3 * sizeof(float), s->vertex_count);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, s->tri, 0,
                               3 * sizeof(uint32_t), s->tri_count);
    rtcCommitGeometry(g);
    rtcAttachGeometry(sc, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(sc);
    return sc;
}

static void emb_ray(const ph_ray *r, struct RTCRay *e)
{
    e->org_x = r->org.x; e->org_y = r->org.y; e->org_z = r->org.z;
    e->dir_x = r->dir.x; e->dir_y = r->dir.y; e->dir_z = r->dir.z;
    e->tnear = r->tmin;
    e->tfar = r->tmax;
    e->time = 0.0f;
    e->mask = 0xFFFFFFFFu;
    e->id = 0;
    e->flags = 0;
}

/* Triangle hit by Embree (its primID; PH_INDEX_NONE for a miss). The timed
 * loops keep this, as polyhit's keep its hit's face_id, and map it to the
 * mesh's face (emb_faces) after the clock stops: a lookup of the soup's face
 * table for every hit would be timed against Embree alone. */
static uint32_t emb_closest(RTCScene sc, const ph_ray *r)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    emb_ray(r, &rh.ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(sc, &ctx, &rh);
    return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? PH_INDEX_NONE : rh.hit.primID;
}

/* Embree's triangles in prim[0..n) as the faces they come from, in place. */
static void emb_faces(const tri_soup *s, uint32_t *prim, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (prim[i] != PH_INDEX_NONE)
            prim[i] = s->face[prim[i]];
}

static bool emb_occluded(RTCScene sc, const ph_ray *r)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRay ray;
    emb_ray(r, &ray);
    rtcOccluded1(sc, &ctx, &ray);
    return ray.tfar == -INFINITY;
}

/* Rays i .. i+7 (fewer at the end) as one packet: the closest hit's
 * triangle (emb_closest) into prim[] (when prim is not NULL), else occlusion
 * into occ[]. */
static void emb_packet8(RTCScene sc, const ph_ray *r, size_t n, uint32_t *prim, uint8_t *occ)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit8 p;
    int valid[8];
    for (size_t k = 0; k < 8; k++) {
        const ph_ray *q = &r[k < n ? k : 0];
        valid[k] = k < n ? -1 : 0;
        p.ray.org_x[k] = q->org.x; p.ray.org_y[k] = q->org.y; p.ray.org_z[k] = q->org.z;
        p.ray.dir_x[k] = q->dir.x; p.ray.dir_y[k] = q->dir.y; p.ray.dir_z[k] = q->dir.z;
        p.ray.tnear[k] = q->tmin;
        p.ray.tfar[k] = q->tmax;
        p.ray.time[k] = 0.0f;
        p.ray.mask[k] = 0xFFFFFFFFu;
        p.ray.id[k] = (unsigned)k;
        p.ray.flags[k] = 0;
        p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    if (!prim) {
        rtcOccluded8(valid, sc, &ctx, &p.ray);
        for (size_t k = 0; k < n; k++)
            occ[k] = p.ray.tfar[k] == -INFINITY;
        return;
    }
    rtcIntersect8(valid, sc, &ctx, &p);
    for (size_t k = 0; k < n; k++)
        prim[k] = p.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? PH_INDEX_NONE : p.hit.primID[k];
}

/* ------------------------------------------------------------ timing */

enum { ENGINE_POLYHIT, ENGINE_EMBREE };
enum { QUERY_CLOSEST, QUERY_ANY, QUERY_GROUP8, QUERY_GROUP8_ANY };

typedef struct run_ctx {
    const ph_scene *ph;
    RTCScene        emb;
    const ph_ray   *rays;
    size_t          n;
    uint32_t       *face;  /* per ray: the face (polyhit) or triangle (Embree) hit, closest */
    uint8_t        *occ;   /* per ray: occluded (any) */
} run_ctx;

static double run(const run_ctx *c, int engine, int query, int threads)
{
    const ptrdiff_t n = (ptrdiff_t)c->n;
    const double t0 = bench_now_ms();
    if ((query == QUERY_GROUP8 || query == QUERY_GROUP8_ANY) && engine == ENGINE_POLYHIT) {
        /* polyhit's batch queries on groups of 8 (coherent rays as packets,
         * the others interleaved). */
        const ptrdiff_t packets = (n + 7) / 8;
#pragma omp parallel for schedule(static, CHUNK / 8) num_threads(threads)
        for (ptrdiff_t p = 0; p < packets; p++) {
            const size_t i = (size_t)p * 8, m = c->n - i < 8 ? c->n - i : 8;
            if (query == QUERY_GROUP8_ANY) {
                ph_scene_occluded_batch(c->ph, c->rays + i, m, c->occ + i, 1);
                continue;
            }
            ph_hit h[8];
            ph_scene_intersect_batch(c->ph, c->rays + i, m, h, 1);
            for (size_t k = 0; k < m; k++)
                c->face[i + k] = h[k].face_id;
        }
    } else if (query == QUERY_GROUP8 || query == QUERY_GROUP8_ANY) {
        const ptrdiff_t packets = (n + 7) / 8;
#pragma omp parallel for schedule(static, CHUNK / 8) num_threads(threads)
        for (ptrdiff_t p = 0; p < packets; p++) {
            const size_t i = (size_t)p * 8, m = c->n - i < 8 ? c->n - i : 8;
            emb_packet8(c->emb, c->rays + i, m, query == QUERY_GROUP8 ? c->face + i : NULL, c->occ + i);
        }
    } else if (engine == ENGINE_POLYHIT && query == QUERY_CLOSEST) {
#pragma omp parallel for schedule(static, CHUNK) num_threads(threads)
        for (ptrdiff_t i = 0; i < n; i++) {
            ph_hit h;
            ph_scene_intersect(c->ph, &c->rays[i], &h);
            c->face[i] = h.face_id;
        }
    } else if (engine == ENGINE_POLYHIT) {
#pragma omp parallel for schedule(static, CHUNK) num_threads(threads)
        for (ptrdiff_t i = 0; i < n; i++)
            c->occ[i] = ph_scene_occluded(c->ph, &c->rays[i]);
    } else if (query == QUERY_CLOSEST) {
#pragma omp parallel for schedule(static, CHUNK) num_threads(threads)
        for (ptrdiff_t i = 0; i < n; i++)
            c->face[i] = emb_closest(c->emb, &c->rays[i]);
    } else {
#pragma omp parallel for schedule(static, CHUNK) num_threads(threads)
        for (ptrdiff_t i = 0; i < n; i++)
            c->occ[i] = emb_occluded(c->emb, &c->rays[i]);
    }
    return bench_now_ms() - t0;
}

/* ------------------------------------------------------------ watertightness */

static bool parity_inside(const ph_scene *sc, ph_vec3 p, uint64_t salt)
{
    ph_ray dirs[PARITY_RAYS];
    const ph_aabb unit = { { -1, -1, -1 }, { 1, 1, 1 } };
    if (ph_rays_generate(PH_RAYS_RANDOM, NULL, unit, PARITY_RAYS, salt, dirs, 1, NULL) != PH_OK)
        return false;
    for (int k = 0; k < PARITY_RAYS; k++) {
        ph_ray r = { p, 0.0f, dirs[k].dir, INFINITY };
        if (ph_scene_intersect_all(sc, &r, NULL, 0, NULL) % 2 == 0)
            return false;
    }
    return true;
}

/* An interior point: the box centre if it is inside, else points along the
 * box's diagonals and then pseudo-random points, the first that every parity
 * ray puts inside. */
static bool find_interior(const ph_scene *sc, ph_aabb b, ph_vec3 *out)
{
    uint64_t s = 77;
    for (int i = 0; i < 4000; i++) {
        float f[3];
        for (int k = 0; k < 3; k++) {
            s = s * 6364136223846793005ULL + 1442695040888963407ULL;
            f[k] = i == 0 ? 0.5f : (float)((s >> 40) * (1.0 / 16777216.0));
        }
        const ph_vec3 p = ph_vec3_make(b.lo.x + (b.hi.x - b.lo.x) * f[0], b.lo.y + (b.hi.y - b.lo.y) * f[1],
                                       b.lo.z + (b.hi.z - b.lo.z) * f[2]);
        if (parity_inside(sc, p, (uint64_t)i + 1)) {
            *out = p;
            return true;
        }
    }
    return false;
}

static void watertight(const ph_mesh *m, const ph_scene *sc, RTCScene emb, RTCScene emb_robust, ph_aabb b,
                       const char *name)
{
    ph_mesh_report rep;
    if (ph_mesh_analyze(m, 0.0f, &rep, NULL) != PH_OK || !rep.closed) {
        printf("watertight %s: not a closed mesh, skipped\n", name);
        return;
    }
    ph_vec3 o;
    if (!find_interior(sc, b, &o)) {
        printf("watertight %s: no interior point found\n", name);
        return;
    }
    /* Targets: every vertex, then the midpoint of every directed edge. */
    const size_t nt = m->vertex_count + m->corner_count;
    ph_ray *rays = malloc(nt * sizeof *rays);
    size_t n = 0;
    for (size_t v = 0; v < m->vertex_count; v++) {
        const float *p = m->positions + 3 * v;
        rays[n++] = (ph_ray){ o, 0.0f, ph_vec3_make(p[0] - o.x, p[1] - o.y, p[2] - o.z), INFINITY };
    }
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t bgn = m->face_offsets[f], d = m->face_offsets[f + 1] - bgn;
        for (uint32_t k = 0; k < d; k++) {
            const float *p = m->positions + 3 * (size_t)m->corner_vertex[bgn + k];
            const float *q = m->positions + 3 * (size_t)m->corner_vertex[bgn + (k + 1) % d];
            const ph_vec3 mid = ph_vec3_make(0.5f * (p[0] + q[0]), 0.5f * (p[1] + q[1]), 0.5f * (p[2] + q[2]));
            rays[n++] = (ph_ray){ o, 0.0f, ph_vec3_sub(mid, o), INFINITY };
        }
    }
    long long esc[3] = { 0, 0, 0 };
    const ptrdiff_t count = (ptrdiff_t)n;
#pragma omp parallel for schedule(static, CHUNK) reduction(+ : esc[:3])
    for (ptrdiff_t i = 0; i < count; i++) {
        esc[0] += !ph_scene_intersect(sc, &rays[i], NULL);
        esc[1] += emb_closest(emb, &rays[i]) == PH_INDEX_NONE;
        esc[2] += emb_closest(emb_robust, &rays[i]) == PH_INDEX_NONE;
    }
    printf("| %s | %zu | %lld (%.3f%%) | %lld (%.3f%%) | %lld (%.3f%%) |\n", name, n, esc[0],
           100.0 * (double)esc[0] / (double)n, esc[1], 100.0 * (double)esc[1] / (double)n, esc[2],
           100.0 * (double)esc[2] / (double)n);
    printf("csv,watertight,%s,%zu,%lld,%lld,%lld\n", name, n, esc[0], esc[1], esc[2]);
    free(rays);
}

/* ------------------------------------------------------------ main */

int main(int argc, char **argv)
{
    const char *path = NULL, *name = NULL;
    size_t nrays = 1000000;
    int repeats = 5, threads[MAX_THREADS] = { 1, 2 }, nthreads = 2;
    size_t tight_max = 1000000; /* faces above which the watertightness pass is skipped */
    /* glibc's thresholds fixed (see the top of this file): a failure only
     * leaves them moving. */
    (void)mallopt(M_MMAP_THRESHOLD, 32 << 20);
    (void)mallopt(M_TRIM_THRESHOLD, 1 << 30);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--rays") && i + 1 < argc) {
            nrays = (size_t)strtoull(argv[++i], NULL, 10);
        } else if (!strcmp(argv[i], "--repeats") && i + 1 < argc) {
            repeats = atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--watertight-max-faces") && i + 1 < argc) {
            tight_max = (size_t)strtoull(argv[++i], NULL, 10);
        } else if (!strcmp(argv[i], "--name") && i + 1 < argc) {
            name = argv[++i];
        } else if (!strcmp(argv[i], "--threads") && i + 1 < argc) {
            nthreads = 0;
            for (char *s = argv[++i]; *s && nthreads < MAX_THREADS;) {
                threads[nthreads++] = (int)strtol(s, &s, 10);
                if (*s == ',')
                    s++;
            }
        } else if (argv[i][0] != '-' && !path) {
            path = argv[i];
        } else {
            fprintf(stderr, "usage: embree_compare MESH [--rays N] [--repeats R] [--threads 1,2] [--name NAME]\n");
            return 2;
        }
    }
    if (!path || repeats < 1 || repeats > MAX_REPEATS || nrays == 0) {
        fprintf(stderr, "usage: embree_compare MESH [--rays N] [--repeats R<=31] [--threads 1,2] [--name NAME]\n");
        return 2;
    }
    if (!name) {
        const char *slash = strrchr(path, '/');
        name = slash ? slash + 1 : path;
    }
    ph_mesh mesh;
    ph_error err;
    if (ph_mesh_load_file(path, NULL, &mesh, &err) != PH_OK) {
        fprintf(stderr, "embree_compare: %s\n", err.message);
        return 1;
    }
    tri_soup soup;
    soup_make(&mesh, &soup);
    ph_aabb box = { { INFINITY, INFINITY, INFINITY }, { -INFINITY, -INFINITY, -INFINITY } };
    for (size_t v = 0; v < mesh.vertex_count; v++) {
        const float *p = mesh.positions + 3 * v;
        box.lo = ph_vec3_make(fminf(box.lo.x, p[0]), fminf(box.lo.y, p[1]), fminf(box.lo.z, p[2]));
        box.hi = ph_vec3_make(fmaxf(box.hi.x, p[0]), fmaxf(box.hi.y, p[1]), fmaxf(box.hi.z, p[2]));
    }
    printf("mesh %s: %zu faces, %zu triangles for Embree, %zu rays per kind, %d repeats (medians)\n",
           name, mesh.face_count, soup.tri_count, nrays, repeats);

    ph_ray *rays[3];
    uint32_t *face_ph = malloc(nrays * sizeof(uint32_t)), *face_emb = malloc(nrays * sizeof(uint32_t));
    uint8_t *occ_ph = malloc(nrays), *occ_emb = malloc(nrays);
    ph_scene *ref = NULL;
    ph_scene_options ref_opt;
    memset(&ref_opt, 0, sizeof ref_opt);
    if (ph_scene_create(&ref_opt, &ref, &err) != PH_OK || ph_scene_add_mesh(ref, &mesh, NULL, &err) != PH_OK ||
        ph_scene_commit(ref, &err) != PH_OK) {
        fprintf(stderr, "embree_compare: %s\n", err.message);
        return 1;
    }
    for (int k = 0; k < 3; k++) {
        rays[k] = malloc(nrays * sizeof(ph_ray));
        if (ph_rays_generate((ph_ray_kind)k, ref, box, nrays, 1, rays[k], 0, &err) != PH_OK) {
            fprintf(stderr, "embree_compare: %s\n", err.message);
            return 1;
        }
    }

    for (int ti = 0; ti < nthreads; ti++) {
        const int th = threads[ti];
        char cfg[32];
        snprintf(cfg, sizeof cfg, "threads=%d", th);
        RTCDevice dev = rtcNewDevice(cfg);
        rtcSetDeviceMemoryMonitorFunction(dev, memory_monitor, NULL);
        double b_ph[MAX_REPEATS], b_emb[MAX_REPEATS];
        double f_ph[MAX_REPEATS], f_emb[MAX_REPEATS], s_ph[MAX_REPEATS], s_emb[MAX_REPEATS]; /* faults, sys ms */
        ph_scene *sc = NULL;
        RTCScene emb = NULL;
        long long emb_mem = 0;
        size_t ph_mem = 0;
        for (int r = 0; r < repeats; r++) {
            ph_scene_options opt;
            memset(&opt, 0, sizeof opt);
            opt.thread_count = th;
            ph_scene_destroy(sc);
            sc = NULL;
            double f0, s0, f1, s1;
            usage_now(&f0, &s0);
            double t0 = bench_now_ms();
            ph_scene_create(&opt, &sc, NULL);
            ph_scene_add_mesh_shared(sc, &mesh, NULL, NULL); /* as Embree's shared buffers */
            ph_scene_commit(sc, NULL);
            b_ph[r] = bench_now_ms() - t0;
            usage_now(&f1, &s1);
            f_ph[r] = f1 - f0;
            s_ph[r] = s1 - s0;
            if (emb)
                rtcReleaseScene(emb);
            atomic_store(&emb_bytes, 0);
            atomic_store(&emb_peak, 0);
            usage_now(&f0, &s0);
            t0 = bench_now_ms();
            emb = emb_build(dev, &soup, false);
            b_emb[r] = bench_now_ms() - t0;
            usage_now(&f1, &s1);
            f_emb[r] = f1 - f0;
            s_emb[r] = s1 - s0;
            emb_mem = atomic_load(&emb_bytes);
        }
        ph_scene_stats st;
        ph_scene_get_stats(sc, &st, NULL);
        ph_mem = st.memory_bytes;
        const double bp = bench_median(b_ph, repeats), be = bench_median(b_emb, repeats);
        double span_b[2];
        ratio_span(b_ph, b_emb, repeats, span_b); /* polyhit's time over Embree's, as the median's ratio */
        printf("\n%d thread%s: build polyhit %.1f ms, Embree %.1f ms (polyhit/Embree time %.2f, %.2f-%.2f); memory "
               "polyhit %.1f MB (%.0f B/face), Embree %.1f MB (%.0f B/triangle); polyhit kernel %s\n",
               th, th > 1 ? "s" : "", bp, be, bp / be, span_b[0], span_b[1], (double)ph_mem / 1e6,
               (double)ph_mem / (double)mesh.face_count, (double)emb_mem / 1e6,
               (double)emb_mem / (double)soup.tri_count, st.kernel);
        const double fp = bench_median(f_ph, repeats), fe = bench_median(f_emb, repeats);
        const double sp = bench_median(s_ph, repeats), se = bench_median(s_emb, repeats);
        printf("a build's page faults: polyhit %.0f, Embree %.0f; its system time: polyhit %.1f ms, Embree %.1f ms\n",
               fp, fe, sp, se);
        printf("csv,build,%s,%d,%.3f,%.3f,%zu,%lld,%.4f,%.4f,%.0f,%.0f,%.2f,%.2f\n", name, th, bp, be, ph_mem,
               emb_mem, span_b[0], span_b[1], fp, fe, sp, se);
        printf("| ray kind | polyhit closest | Embree closest | ratio | polyhit any | Embree any | ratio | hit rate | "
               "disagree closest / any |\n|---|---|---|---|---|---|---|---|---|\n");
        for (int k = 0; k < 3; k++) {
            run_ctx c = { sc, emb, rays[k], nrays, face_ph, occ_ph };
            run_ctx e = c;
            e.face = face_emb;
            e.occ = occ_emb;
            double tc[2][MAX_REPEATS], ta[2][MAX_REPEATS];
            for (int r = 0; r < repeats; r++) {
                /* Alternate which library goes first, so drift favours neither. */
                const int first = r & 1;
                for (int o = 0; o < 2; o++) {
                    const int eng = o ^ first;
                    tc[eng][r] = run(eng ? &e : &c, eng, QUERY_CLOSEST, th);
                }
                for (int o = 0; o < 2; o++) {
                    const int eng = o ^ first;
                    ta[eng][r] = run(eng ? &e : &c, eng, QUERY_ANY, th);
                }
            }
            size_t dis_c = 0, dis_a = 0, hits = 0;
            emb_faces(&soup, face_emb, nrays);
            for (size_t i = 0; i < nrays; i++) {
                dis_c += face_ph[i] != face_emb[i];
                dis_a += occ_ph[i] != occ_emb[i];
                hits += face_ph[i] != PH_INDEX_NONE;
            }
            const double mc[2] = { bench_median(tc[0], repeats), bench_median(tc[1], repeats) };
            const double ma[2] = { bench_median(ta[0], repeats), bench_median(ta[1], repeats) };
            const double rc[2] = { nrays / mc[0] / 1e3, nrays / mc[1] / 1e3 };
            const double ra[2] = { nrays / ma[0] / 1e3, nrays / ma[1] / 1e3 };
            double span_c[2], span_a[2];
            ratio_span(tc[1], tc[0], repeats, span_c);
            ratio_span(ta[1], ta[0], repeats, span_a);
            printf("| %s | %.2f | %.2f | %.2f (%.2f-%.2f) | %.2f | %.2f | %.2f (%.2f-%.2f) | %.0f%% | %zu / %zu |\n",
                   ph_ray_kind_name((ph_ray_kind)k), rc[0], rc[1], rc[0] / rc[1], span_c[0], span_c[1], ra[0],
                   ra[1], ra[0] / ra[1], span_a[0], span_a[1], 100.0 * (double)hits / (double)nrays, dis_c, dis_a);
            printf("csv,trace,%s,%d,%s,%.4f,%.4f,%.4f,%.4f,%zu,%zu,%.4f,%.4f,%.4f,%.4f\n", name, th,
                   ph_ray_kind_name((ph_ray_kind)k), rc[0], rc[1], ra[0], ra[1], dis_c, dis_a, span_c[0], span_c[1],
                   span_a[0], span_a[1]);
            /* The same rays in groups of 8. */
            double tp[MAX_REPEATS], tq[MAX_REPEATS], ap[MAX_REPEATS], aq[MAX_REPEATS];
            for (int r = 0; r < repeats; r++) {
                const int first = r & 1;
                for (int o = 0; o < 2; o++) {
                    if ((o ^ first) == ENGINE_EMBREE)
                        tp[r] = run(&e, ENGINE_EMBREE, QUERY_GROUP8, th);
                    else
                        tq[r] = run(&c, ENGINE_POLYHIT, QUERY_GROUP8, th);
                }
                for (int o = 0; o < 2; o++) {
                    if ((o ^ first) == ENGINE_EMBREE)
                        ap[r] = run(&e, ENGINE_EMBREE, QUERY_GROUP8_ANY, th);
                    else
                        aq[r] = run(&c, ENGINE_POLYHIT, QUERY_GROUP8_ANY, th);
                }
            }
            size_t dis_p = 0, dis_pa = 0;
            emb_faces(&soup, face_emb, nrays);
            for (size_t i = 0; i < nrays; i++) {
                dis_p += face_ph[i] != face_emb[i];
                dis_pa += occ_ph[i] != occ_emb[i];
            }
            const double rp = nrays / bench_median(tp, repeats) / 1e3, rq = nrays / bench_median(tq, repeats) / 1e3;
            const double rpa = nrays / bench_median(ap, repeats) / 1e3, rqa = nrays / bench_median(aq, repeats) / 1e3;
            double span_p[2], span_pa[2];
            ratio_span(tp, tq, repeats, span_p);
            ratio_span(ap, aq, repeats, span_pa);
            printf("| %s, groups of 8: polyhit batch / rtcIntersect8, rtcOccluded8 | %.2f | %.2f | "
                   "%.2f (%.2f-%.2f) | %.2f | %.2f | %.2f (%.2f-%.2f) | | %zu / %zu |\n",
                   ph_ray_kind_name((ph_ray_kind)k), rq, rp, rq / rp, span_p[0], span_p[1], rqa, rpa, rqa / rpa,
                   span_pa[0], span_pa[1], dis_p, dis_pa);
            printf("csv,group8,%s,%d,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", name, th,
                   ph_ray_kind_name((ph_ray_kind)k), rq, rp, rqa, rpa, span_p[0], span_p[1], span_pa[0],
                   span_pa[1]);
        }
        if (ti + 1 == nthreads && mesh.face_count <= tight_max) {
            RTCScene robust = emb_build(dev, &soup, true);
            printf("\n| mesh | rays at vertices and edge midpoints | escaped polyhit | escaped Embree default | "
                   "escaped Embree robust |\n|---|---|---|---|---|\n");
            watertight(&mesh, sc, emb, robust, box, name);
            rtcReleaseScene(robust);
        }
        rtcReleaseScene(emb);
        ph_scene_destroy(sc);
        rtcReleaseDevice(dev);
    }
    for (int k = 0; k < 3; k++)
        free(rays[k]);
    free(face_ph);
    free(face_emb);
    free(occ_ph);
    free(occ_emb);
    free(soup.pos);
    free(soup.tri);
    free(soup.face);
    ph_scene_destroy(ref);
    ph_mesh_destroy(&mesh);
    return 0;
}
