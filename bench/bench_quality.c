/*
 * bench_quality.c - what the build qualities cost and buy: for each of
 * PH_BUILD_QUALITY_FAST, _DEFAULT and _HIGH, the build time (median of RUNS
 * commits), the tree (SAH cost, leaves, references against faces, memory)
 * and Mrays/s of closest and any hit for camera, random and diffuse rays
 * (medians of RUNS passes, alternated between the qualities), on one thread.
 *
 *   bench_quality [MESH] [--rays N]
 *
 * Without MESH: a scene of 3,000 long thin boxes ("planks", 8 x 0.3 x 0.15)
 * at random places and orientations in a 40 x 40 x 10 region, 36,000
 * triangles, made here: long diagonal faces whose boxes overlap many others,
 * the case the high-quality build's split references are for.
 */
#include <polyhit/polyhit.h>

#include "accel/bvh.h"
#include "bench_util.h"
#include "scene/scene_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RUNS 5              /* medians of this many builds and passes */
#define DEFAULT_RAYS 500000 /* rays per kind */
#define PLANKS 3000

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "bench_quality: out of memory\n");
        exit(1);
    }
    return p;
}

/* The default scene: PLANKS boxes of 12 triangles, wound outwards. */
static void make_planks(ph_mesh *m)
{
    memset(m, 0, sizeof *m);
    m->vertex_count = 8 * (size_t)PLANKS;
    m->face_count = 12 * (size_t)PLANKS;
    m->corner_count = 3 * m->face_count;
    m->positions = xmalloc(m->vertex_count * 3 * sizeof(float));
    m->face_offsets = xmalloc((m->face_count + 1) * sizeof(uint32_t));
    m->corner_vertex = xmalloc(m->corner_count * sizeof(uint32_t));
    static const int quad[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
                                    { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
    unsigned long long seed = 5;
    size_t f = 0;
    for (int i = 0; i < PLANKS; i++) {
        const double c[3] = { bench_rng_uniform(&seed, -20, 20), bench_rng_uniform(&seed, -20, 20),
                              bench_rng_uniform(&seed, -5, 5) };
        const double a = bench_rng_uniform(&seed, 0, 3.141592653589793), b = bench_rng_uniform(&seed, -0.6, 0.6);
        const double w = bench_rng_uniform(&seed, 0, 3.141592653589793);
        /* The plank's frame: its long axis e0 at yaw a and pitch b, twisted by w. */
        const double e0[3] = { cos(a) * cos(b), sin(a) * cos(b), sin(b) };
        const double u0[3] = { -sin(a), cos(a), 0 };
        const double v0[3] = { e0[1] * u0[2] - e0[2] * u0[1], e0[2] * u0[0] - e0[0] * u0[2],
                               e0[0] * u0[1] - e0[1] * u0[0] };
        double e1[3], e2[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = cos(w) * u0[k] + sin(w) * v0[k];
            e2[k] = -sin(w) * u0[k] + cos(w) * v0[k];
        }
        const double len = bench_rng_uniform(&seed, 4, 12);
        float *p = m->positions + 24 * (size_t)i;
        for (int q = 0; q < 8; q++) {
            const double s0 = (q & 1 ? 0.5 : -0.5) * len, s1 = q & 2 ? 0.15 : -0.15, s2 = q & 4 ? 0.075 : -0.075;
            for (int k = 0; k < 3; k++)
                p[3 * q + k] = (float)(c[k] + s0 * e0[k] + s1 * e1[k] + s2 * e2[k]);
        }
        const uint32_t v = 8 * (uint32_t)i;
        for (int s = 0; s < 6; s++) {
            const uint32_t t[2][3] = { { v + quad[s][0], v + quad[s][1], v + quad[s][2] },
                                       { v + quad[s][0], v + quad[s][2], v + quad[s][3] } };
            for (int h = 0; h < 2; h++, f++) {
                m->face_offsets[f] = (uint32_t)(3 * f);
                memcpy(m->corner_vertex + 3 * f, t[h], sizeof t[h]);
            }
        }
    }
    m->face_offsets[f] = (uint32_t)(3 * f);
}

static ph_scene *commit(const ph_mesh *m, ph_build_quality q, double *ms)
{
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.thread_count = 1;
    opt.quality = q;
    ph_scene *s = NULL;
    ph_error err = { 0 };
    char msg[512];
    if (ph_scene_create(&opt, &s, &err) != PH_OK || ph_scene_add_mesh(s, m, NULL, &err) != PH_OK) {
        fprintf(stderr, "bench_quality: %s\n", ph_error_format(&err, msg, sizeof msg));
        exit(1);
    }
    const double t0 = bench_now_ms();
    if (ph_scene_commit(s, &err) != PH_OK) {
        fprintf(stderr, "bench_quality: %s\n", ph_error_format(&err, msg, sizeof msg));
        exit(1);
    }
    *ms = bench_now_ms() - t0;
    return s;
}

static double trace(const ph_scene *s, const ph_ray *rays, size_t n, int any)
{
    const double t0 = bench_now_ms();
    size_t hits = 0;
    for (size_t i = 0; i < n; i++) {
        if (any) {
            hits += ph_scene_occluded(s, &rays[i]);
        } else {
            ph_hit h;
            hits += ph_scene_intersect(s, &rays[i], &h);
        }
    }
    const double ms = bench_now_ms() - t0;
    return hits ? (double)n / (ms * 1e3) : 0.0;
}

int main(int argc, char **argv)
{
    const char *path = NULL;
    size_t nrays = DEFAULT_RAYS;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--rays") && i + 1 < argc) {
            nrays = strtoull(argv[++i], NULL, 10);
        } else if (argv[i][0] != '-' && !path) {
            path = argv[i];
        } else {
            fprintf(stderr, "usage: bench_quality [MESH] [--rays N]\n");
            return 2;
        }
    }
    if (nrays == 0) {
        fprintf(stderr, "bench_quality: --rays must be at least 1\n");
        return 2;
    }
    ph_mesh mesh;
    ph_error err = { 0 };
    char msg[512];
    if (path) {
        if (ph_mesh_load_file(path, NULL, &mesh, &err) != PH_OK) {
            fprintf(stderr, "bench_quality: %s\n", ph_error_format(&err, msg, sizeof msg));
            return 1;
        }
    } else {
        make_planks(&mesh);
    }
    ph_aabb box = { { INFINITY, INFINITY, INFINITY }, { -INFINITY, -INFINITY, -INFINITY } };
    for (size_t v = 0; v < mesh.vertex_count; v++) {
        const float *p = mesh.positions + 3 * v;
        box.lo = ph_vec3_make(fminf(box.lo.x, p[0]), fminf(box.lo.y, p[1]), fminf(box.lo.z, p[2]));
        box.hi = ph_vec3_make(fmaxf(box.hi.x, p[0]), fmaxf(box.hi.y, p[1]), fmaxf(box.hi.z, p[2]));
    }
    const ph_build_quality qs[3] = { PH_BUILD_QUALITY_FAST, PH_BUILD_QUALITY_DEFAULT, PH_BUILD_QUALITY_HIGH };
    const char *qn[3] = { "fast", "default", "high" };
    ph_scene *sc[3];
    printf("mesh: %s, %zu faces; %zu rays per kind, 1 thread, medians of %d\n\n",
           path ? path : "planks (made here)", mesh.face_count, nrays, RUNS);
    printf("| quality | build ms | SAH cost | leaves | references / faces | memory MB |\n|---|---|---|---|---|---|\n");
    for (int q = 0; q < 3; q++) {
        double ms[RUNS];
        for (int r = 0; r < RUNS; r++) {
            sc[q] = commit(&mesh, qs[q], &ms[r]);
            if (r + 1 < RUNS)
                ph_scene_destroy(sc[q]);
        }
        ph_scene_stats st;
        ph_scene_get_stats(sc[q], &st, NULL);
        printf("| %s | %.1f | %.3f | %zu | %.3f | %.1f |\n", qn[q], bench_median(ms, RUNS), st.sah_cost, st.leaf_count,
               (double)sc[q]->bvh.prim_count / (double)st.primitive_count, st.memory_bytes / 1e6);
    }
    printf("\n| ray kind | query | fast Mrays/s | default Mrays/s | high Mrays/s | high / default |\n");
    printf("|---|---|---|---|---|---|\n");
    ph_ray *rays = xmalloc(nrays * sizeof *rays);
    const ph_ray_kind kinds[3] = { PH_RAYS_PRIMARY, PH_RAYS_RANDOM, PH_RAYS_DIFFUSE };
    for (int k = 0; k < 3; k++) {
        if (ph_rays_generate(kinds[k], sc[1], box, nrays, 1, rays, 1, &err) != PH_OK) {
            fprintf(stderr, "bench_quality: %s\n", ph_error_format(&err, msg, sizeof msg));
            return 1;
        }
        for (int any = 0; any < 2; any++) {
            double v[3][RUNS], med[3];
            for (int r = 0; r < RUNS; r++)
                for (int j = 0; j < 3; j++) {
                    const int q = (j + r) % 3; /* the order rotates, as the machine's load drifts */
                    v[q][r] = trace(sc[q], rays, nrays, any);
                }
            for (int q = 0; q < 3; q++)
                med[q] = bench_median(v[q], RUNS);
            printf("| %s | %s | %.2f | %.2f | %.2f | %.2f |\n", ph_ray_kind_name(kinds[k]), any ? "any" : "closest",
                   med[0], med[1], med[2], med[2] / med[1]);
        }
    }
    for (int q = 0; q < 3; q++)
        ph_scene_destroy(sc[q]);
    free(rays);
    if (!path) {
        free(mesh.positions);
        free(mesh.face_offsets);
        free(mesh.corner_vertex);
    } else {
        ph_mesh_destroy(&mesh);
    }
    return 0;
}
