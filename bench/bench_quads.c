/*
 * bench_quads.c - polygons traced natively against their fan triangulation:
 * the same faces, once as polygons (quads and n-gons, each tested by the
 * crossing rule of the ray-space kernel) and once split into the fan
 * triangles (0, k+1, k+2), traced with the same rays. Prints Mrays/s of
 * closest and any hit for both (medians of RUNS alternated runs, one
 * thread), their ratio, and how many rays name a different face.
 *
 *   bench_quads [MESH | --hexagons] [--rays N]
 *
 * Without MESH: a bumpy sphere of 600 x 300 quads (a latitude-longitude grid
 * between the polar caps), made here; with --hexagons the same grid with each
 * pair of neighbouring quads in a row as one hexagon (300 x 300 faces).
 */
#include <polyhit/polyhit.h>

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define RUNS 5               /* medians of this many runs */
#define DEFAULT_RAYS 500000  /* rays per kind */
#define GRID_U 600           /* quads around the default sphere */
#define GRID_V 300           /* quads from pole cap to pole cap */

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "bench_quads: out of memory\n");
        exit(1);
    }
    return p;
}

/* The default mesh: quads (a, d, c, b) of a latitude-longitude grid on a
 * sphere with a few bumps, wound counter-clockwise seen from outside; or, with
 * `hexagons`, each two quads of a row as one hexagon. */
static void make_quad_sphere(ph_mesh *m, int hexagons)
{
    memset(m, 0, sizeof *m);
    m->vertex_count = (size_t)GRID_U * (GRID_V + 1);
    m->positions = xmalloc(m->vertex_count * 3 * sizeof(float));
    for (int j = 0; j <= GRID_V; j++) {
        const double th = 3.141592653589793 * (0.02 + 0.96 * j / GRID_V);
        for (int i = 0; i < GRID_U; i++) {
            const double ph = 6.283185307179586 * i / GRID_U;
            const double r = 1.0 + 0.05 * sin(7 * ph) * sin(5 * th) + 0.02 * sin(23 * ph + 3 * th);
            float *p = m->positions + 3 * ((size_t)j * GRID_U + (size_t)i);
            p[0] = (float)(r * sin(th) * cos(ph));
            p[1] = (float)(r * sin(th) * sin(ph));
            p[2] = (float)(r * cos(th));
        }
    }
    const int step = hexagons ? 2 : 1;
    const uint32_t degree = hexagons ? 6 : 4;
    m->face_count = (size_t)(GRID_U / step) * GRID_V;
    m->corner_count = degree * m->face_count;
    m->face_offsets = xmalloc((m->face_count + 1) * sizeof(uint32_t));
    m->corner_vertex = xmalloc(m->corner_count * sizeof(uint32_t));
    size_t f = 0;
    for (int j = 0; j < GRID_V; j++)
        for (int i = 0; i < GRID_U; i += step, f++) {
            /* Row j's vertex i is a(i), row j + 1's is d(i). */
            const uint32_t a0 = (uint32_t)(j * GRID_U + i), a1 = (uint32_t)(j * GRID_U + (i + 1) % GRID_U);
            const uint32_t a2 = (uint32_t)(j * GRID_U + (i + 2) % GRID_U);
            const uint32_t q[4] = { a0, a0 + GRID_U, a1 + GRID_U, a1 };
            const uint32_t h[6] = { a0, a0 + GRID_U, a1 + GRID_U, a2 + GRID_U, a2, a1 };
            m->face_offsets[f] = (uint32_t)(degree * f);
            memcpy(m->corner_vertex + degree * f, hexagons ? h : q, degree * sizeof(uint32_t));
        }
    m->face_offsets[f] = (uint32_t)(degree * f);
}

/* The fan triangulation of m sharing its positions; tri_face[t]: the face of
 * triangle t. */
static void make_fan(const ph_mesh *m, ph_mesh *t, uint32_t **tri_face)
{
    size_t n = 0;
    for (size_t f = 0; f < m->face_count; f++)
        n += m->face_offsets[f + 1] - m->face_offsets[f] - 2;
    memset(t, 0, sizeof *t);
    t->vertex_count = m->vertex_count;
    t->positions = m->positions;
    t->face_count = n;
    t->corner_count = 3 * n;
    t->face_offsets = xmalloc((n + 1) * sizeof(uint32_t));
    t->corner_vertex = xmalloc(3 * n * sizeof(uint32_t));
    *tri_face = xmalloc(n * sizeof(uint32_t));
    size_t k = 0;
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t b = m->face_offsets[f], d = m->face_offsets[f + 1] - b;
        for (uint32_t i = 1; i + 1 < d; i++, k++) {
            t->face_offsets[k] = (uint32_t)(3 * k);
            t->corner_vertex[3 * k] = m->corner_vertex[b];
            t->corner_vertex[3 * k + 1] = m->corner_vertex[b + i];
            t->corner_vertex[3 * k + 2] = m->corner_vertex[b + i + 1];
            (*tri_face)[k] = (uint32_t)f;
        }
    }
    t->face_offsets[k] = (uint32_t)(3 * k);
}

static ph_scene *commit(const ph_mesh *m)
{
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.thread_count = 1;
    ph_scene *s = NULL;
    ph_error err = { 0 };
    char msg[512];
    if (ph_scene_create(&opt, &s, &err) != PH_OK || ph_scene_add_mesh(s, m, NULL, &err) != PH_OK ||
        ph_scene_commit(s, &err) != PH_OK) {
        fprintf(stderr, "bench_quads: %s\n", ph_error_format(&err, msg, sizeof msg));
        exit(1);
    }
    return s;
}

/* Mrays/s of one pass; closest hits into hits (face ids) or occlusion. */
static double trace(const ph_scene *s, const ph_ray *rays, size_t n, int any, uint32_t *face)
{
    const double t0 = bench_now_ms();
    for (size_t i = 0; i < n; i++) {
        if (any) {
            face[i] = ph_scene_occluded(s, &rays[i]);
        } else {
            ph_hit h;
            ph_scene_intersect(s, &rays[i], &h);
            face[i] = h.face_id;
        }
    }
    return (double)n / ((bench_now_ms() - t0) * 1e3);
}

int main(int argc, char **argv)
{
    const char *path = NULL;
    size_t nrays = DEFAULT_RAYS;
    int hexagons = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--rays") && i + 1 < argc) {
            nrays = strtoull(argv[++i], NULL, 10);
        } else if (!strcmp(argv[i], "--hexagons")) {
            hexagons = 1;
        } else if (argv[i][0] != '-' && !path) {
            path = argv[i];
        } else {
            fprintf(stderr, "usage: bench_quads [MESH | --hexagons] [--rays N]\n");
            return 2;
        }
    }
    if (nrays == 0) {
        fprintf(stderr, "bench_quads: --rays must be at least 1\n");
        return 2;
    }
    ph_mesh poly;
    ph_error err = { 0 };
    char msg[512];
    if (path) {
        if (ph_mesh_load_file(path, NULL, &poly, &err) != PH_OK) {
            fprintf(stderr, "bench_quads: %s\n", ph_error_format(&err, msg, sizeof msg));
            return 1;
        }
    } else {
        make_quad_sphere(&poly, hexagons);
    }
    for (size_t f = 0; f < poly.face_count; f++)
        if (poly.face_offsets[f + 1] - poly.face_offsets[f] < 3) {
            fprintf(stderr, "bench_quads: face %zu has fewer than 3 corners\n", f);
            return 1;
        }
    ph_mesh fan;
    uint32_t *tri_face;
    make_fan(&poly, &fan, &tri_face);
    ph_scene *sp = commit(&poly), *st = commit(&fan);
    ph_scene_stats stp, stt;
    ph_scene_get_stats(sp, &stp, NULL);
    ph_scene_get_stats(st, &stt, NULL);
    ph_aabb box = { { INFINITY, INFINITY, INFINITY }, { -INFINITY, -INFINITY, -INFINITY } };
    for (size_t c = 0; c < poly.corner_count; c++) {
        const float *p = poly.positions + 3 * (size_t)poly.corner_vertex[c];
        box.lo.x = fminf(box.lo.x, p[0]); box.lo.y = fminf(box.lo.y, p[1]); box.lo.z = fminf(box.lo.z, p[2]);
        box.hi.x = fmaxf(box.hi.x, p[0]); box.hi.y = fmaxf(box.hi.y, p[1]); box.hi.z = fmaxf(box.hi.z, p[2]);
    }
    printf("mesh: %s, %zu faces (%zu fan triangles); %zu rays per kind, 1 thread, medians of %d runs\n",
           path ? path : hexagons ? "bumpy hexagon sphere" : "bumpy quad sphere", poly.face_count, fan.face_count, nrays, RUNS);
    printf("memory: polygons %.1f MB, fan %.1f MB; kernels: polygons %s, fan %s\n\n", stp.memory_bytes / 1e6,
           stt.memory_bytes / 1e6, stp.kernel, stt.kernel);
    printf("| ray kind | query | polygons Mrays/s | fan Mrays/s | ratio | different face |\n");
    printf("|---|---|---|---|---|---|\n");
    ph_ray *rays = xmalloc(nrays * sizeof *rays);
    uint32_t *fp = xmalloc(nrays * sizeof(uint32_t)), *ft = xmalloc(nrays * sizeof(uint32_t));
    const ph_ray_kind kinds[3] = { PH_RAYS_PRIMARY, PH_RAYS_RANDOM, PH_RAYS_DIFFUSE };
    for (int k = 0; k < 3; k++) {
        if (ph_rays_generate(kinds[k], sp, box, nrays, 1, rays, 1, &err) != PH_OK) {
            fprintf(stderr, "bench_quads: %s\n", ph_error_format(&err, msg, sizeof msg));
            return 1;
        }
        for (int any = 0; any < 2; any++) {
            double vp[RUNS], vt[RUNS];
            for (int r = 0; r < RUNS; r++) {
                /* Alternate which goes first, as the machine's load drifts. */
                if (r & 1) {
                    vt[r] = trace(st, rays, nrays, any, ft);
                    vp[r] = trace(sp, rays, nrays, any, fp);
                } else {
                    vp[r] = trace(sp, rays, nrays, any, fp);
                    vt[r] = trace(st, rays, nrays, any, ft);
                }
            }
            size_t differ = 0;
            for (size_t i = 0; i < nrays; i++) {
                const uint32_t f = any || ft[i] == PH_INDEX_NONE ? ft[i] : tri_face[ft[i]];
                differ += f != fp[i];
            }
            const double mp = bench_median(vp, RUNS), mt = bench_median(vt, RUNS);
            printf("| %s | %s | %.2f | %.2f | %.2f | %zu |\n", ph_ray_kind_name(kinds[k]),
                   any ? "any" : "closest", mp, mt, mp / mt, differ);
        }
    }
    ph_scene_destroy(sp);
    ph_scene_destroy(st);
    return 0;
}
