/*
 * bench_scene.c - build time and ray throughput of a scene: a sphere made of
 * an octahedron whose faces are subdivided into a triangle grid and projected
 * to the unit sphere (8 * 354^2 = 1,002,528 triangles by default), traced with
 * random rays from a sphere around it towards points in its box. Prints the
 * median of 5 runs for each measurement, for 1 and 2 threads.
 *
 *   bench_scene [grid]   (grid = subdivisions per octant edge, default 354)
 */
#include <polyhit/polyhit.h>

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define RUNS 5             /* medians of this many runs */
#define RAY_COUNT 1000000  /* rays per run */

static unsigned long long rng_state = 12345;

static double rnd(void)
{
    return bench_rng_uniform(&rng_state, 0.0, 1.0);
}

/* Unshared vertices: 3 per triangle (the scene copies positions anyway). */
static void make_sphere(int k, ph_mesh *m)
{
    const size_t tris = (size_t)8 * k * k;
    memset(m, 0, sizeof *m);
    m->vertex_count = 3 * tris;
    m->positions = malloc(m->vertex_count * 3 * sizeof(float));
    m->face_count = tris;
    m->face_offsets = malloc((tris + 1) * sizeof(uint32_t));
    m->corner_count = 3 * tris;
    m->corner_vertex = malloc(3 * tris * sizeof(uint32_t));
    size_t t = 0;
    for (int s = 0; s < 8; s++) {
        const int sx = s & 1 ? -1 : 1, sy = s & 2 ? -1 : 1, sz = s & 4 ? -1 : 1;
        for (int a = 0; a < k; a++)
            for (int b = 0; a + b < k; b++)
                for (int up = 0; up < 2; up++) {
                    if (up && a + b + 2 > k)
                        continue;
                    const int tri[2][3][2] = { { { a, b }, { a + 1, b }, { a, b + 1 } },
                                               { { a + 1, b }, { a + 1, b + 1 }, { a, b + 1 } } };
                    const int flip = (sx * sy * sz) < 0;
                    for (int q = 0; q < 3; q++) {
                        const int *p = tri[up][flip ? 2 - q : q];
                        const double x = sx * p[0], y = sy * p[1], z = sz * (k - p[0] - p[1]);
                        const double len = sqrt(x * x + y * y + z * z);
                        float *out = m->positions + 3 * (3 * t + (size_t)q);
                        out[0] = (float)(x / len);
                        out[1] = (float)(y / len);
                        out[2] = (float)(z / len);
                        m->corner_vertex[3 * t + (size_t)q] = (uint32_t)(3 * t + (size_t)q);
                    }
                    m->face_offsets[t] = (uint32_t)(3 * t);
                    t++;
                }
    }
    m->face_offsets[tris] = (uint32_t)(3 * tris);
}

int main(int argc, char **argv)
{
    const int k = argc > 1 ? atoi(argv[1]) : 354;
    if (k < 1) {
        fprintf(stderr, "usage: bench_scene [grid >= 1]\n");
        return 2;
    }
    ph_mesh mesh;
    make_sphere(k, &mesh);
    ph_ray *rays = malloc(RAY_COUNT * sizeof *rays);
    ph_hit *hits = malloc(RAY_COUNT * sizeof *hits);
    uint8_t *occ = malloc(RAY_COUNT);
    for (size_t i = 0; i < RAY_COUNT; i++) {
        const double z = 2 * rnd() - 1, a = 6.283185307179586 * rnd(), q = sqrt(1 - z * z);
        const ph_vec3 o = { (float)(3 * q * cos(a)), (float)(3 * q * sin(a)), (float)(3 * z) };
        const ph_vec3 t = { (float)(2 * rnd() - 1), (float)(2 * rnd() - 1), (float)(2 * rnd() - 1) };
        rays[i].org = o;
        rays[i].tmin = 0.0f;
        rays[i].dir = ph_vec3_sub(t, o);
        rays[i].tmax = INFINITY;
    }
    printf("mesh: octahedral sphere, %zu triangles; %d random rays; medians of %d runs\n",
           mesh.face_count, RAY_COUNT, RUNS);
    printf("threads  build_ms  closest_mrays  occluded_mrays  hit_rate\n");
    for (int threads = 1; threads <= 2; threads++) {
        double build[RUNS], closest[RUNS], occluded[RUNS];
        size_t hit_count = 0;
        for (int run = 0; run < RUNS; run++) {
            ph_scene_options opt;
            memset(&opt, 0, sizeof opt);
            opt.thread_count = threads;
            ph_scene *scene = NULL;
            ph_error err = { 0 };
            char msg[512];
            if (ph_scene_create(&opt, &scene, &err) != PH_OK ||
                ph_scene_add_mesh(scene, &mesh, NULL, &err) != PH_OK) {
                fprintf(stderr, "bench_scene: %s\n", ph_error_format(&err, msg, sizeof msg));
                return 1;
            }
            double t0 = bench_now_ms();
            if (ph_scene_commit(scene, &err) != PH_OK) {
                fprintf(stderr, "bench_scene: %s\n", ph_error_format(&err, msg, sizeof msg));
                return 1;
            }
            build[run] = bench_now_ms() - t0;
            t0 = bench_now_ms();
            ph_scene_intersect_batch(scene, rays, RAY_COUNT, hits, threads);
            closest[run] = RAY_COUNT / ((bench_now_ms() - t0) * 1e3);
            t0 = bench_now_ms();
            ph_scene_occluded_batch(scene, rays, RAY_COUNT, occ, threads);
            occluded[run] = RAY_COUNT / ((bench_now_ms() - t0) * 1e3);
            hit_count = 0;
            for (size_t i = 0; i < RAY_COUNT; i++)
                hit_count += hits[i].t < INFINITY;
            ph_scene_destroy(scene);
        }
        printf("%7d  %8.1f  %13.2f  %14.2f  %8.3f\n", threads, bench_median(build, RUNS),
               bench_median(closest, RUNS), bench_median(occluded, RUNS), (double)hit_count / RAY_COUNT);
    }
    free(mesh.positions);
    free(mesh.face_offsets);
    free(mesh.corner_vertex);
    free(rays);
    free(hits);
    free(occ);
    return 0;
}
