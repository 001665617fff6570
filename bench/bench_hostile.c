/*
 * bench_hostile.c - the cost of hostile queries against normal ones on the
 * same scene (a UV sphere of 20,000 quads and a torus): rays with NaN or
 * infinite origins, zero, NaN and denormal directions, tmin > tmax, grazing
 * rays along faces, rays from 1e30 away, and a scene holding faces with NaN
 * and huge coordinates. Prints each kind's time per ray and its ratio to the
 * normal rays; the promise is "never more than a few times normal". Asserts
 * nothing (timings are never tests).
 */
#include <polyhit/polyhit.h>

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define RAYS 20000
#define RUNS 3

static unsigned long long rng = 12345;
static double uniform(void)
{
    return bench_rng_uniform(&rng, -1.0, 1.0);
}

static ph_scene *make_scene(int hostile_faces)
{
    const int st = 100, sl = 200;
    const size_t nv = (size_t)(st + 1) * (size_t)sl + 3;
    float *pos = malloc(nv * 3 * sizeof(float));
    uint32_t *off = malloc(((size_t)st * (size_t)sl + 3) * sizeof(uint32_t));
    uint32_t *idx = malloc(((size_t)st * (size_t)sl * 4 + 6) * sizeof(uint32_t));
    size_t v = 0, f = 0, c = 0;
    for (int i = 0; i <= st; i++)
        for (int j = 0; j < sl; j++, v++) {
            const double th = 3.14159265358979 * i / st, ph = 6.28318530717959 * j / sl;
            pos[3 * v] = (float)(sin(th) * cos(ph));
            pos[3 * v + 1] = (float)(sin(th) * sin(ph));
            pos[3 * v + 2] = (float)cos(th);
        }
    off[0] = 0;
    for (int i = 0; i < st; i++)
        for (int j = 0; j < sl; j++) {
            idx[c++] = (uint32_t)(i * sl + j);
            idx[c++] = (uint32_t)((i + 1) * sl + j);
            idx[c++] = (uint32_t)((i + 1) * sl + (j + 1) % sl);
            idx[c++] = (uint32_t)(i * sl + (j + 1) % sl);
            off[++f] = (uint32_t)c;
        }
    if (hostile_faces) {
        const float bad[9] = { NAN, 0, 0, 1e30f, 1e30f, 0, -1e30f, 1e30f, 1e-40f };
        memcpy(pos + 3 * v, bad, sizeof bad);
        idx[c++] = (uint32_t)v; idx[c++] = (uint32_t)v + 1; idx[c++] = (uint32_t)v + 2;
        off[++f] = (uint32_t)c;
        idx[c++] = 0; idx[c++] = (uint32_t)v + 1; idx[c++] = (uint32_t)v + 2;
        off[++f] = (uint32_t)c;
        v += 3;
    }
    ph_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = v;
    m.positions = pos;
    m.face_count = f;
    m.face_offsets = off;
    m.corner_count = c;
    m.corner_vertex = idx;
    ph_scene *s = NULL;
    ph_scene_create(NULL, &s, NULL);
    ph_scene_add_mesh(s, &m, NULL, NULL);
    ph_scene_commit(s, NULL);
    free(pos);
    free(off);
    free(idx);
    return s;
}

typedef enum kind {
    K_NORMAL, K_NAN_ORG, K_INF_ORG, K_ZERO_DIR, K_NAN_DIR, K_DENORMAL_DIR, K_EMPTY_INTERVAL,
    K_GRAZING, K_FAR_ORIGIN, K_KINDS
} kind;
static const char *const names[K_KINDS] = { "normal", "NaN origin", "inf origin", "zero direction",
    "NaN direction", "denormal direction", "tmin > tmax", "grazing (along z = 0)", "origin 1e30 away" };

static void make_rays(kind k, ph_ray *r)
{
    for (size_t i = 0; i < RAYS; i++) {
        ph_vec3 o = { (float)(3 * uniform()), (float)(3 * uniform()), 3 };
        ph_vec3 t = { (float)uniform(), (float)uniform(), (float)uniform() };
        ph_vec3 d = { t.x - o.x, t.y - o.y, t.z - o.z };
        r[i] = (ph_ray){ o, 0, d, INFINITY };
        switch (k) {
        case K_NAN_ORG: r[i].org.x = NAN; break;
        case K_INF_ORG: r[i].org.y = INFINITY; break;
        case K_ZERO_DIR: r[i].dir = (ph_vec3){ 0, 0, 0 }; break;
        case K_NAN_DIR: r[i].dir.z = NAN; break;
        case K_DENORMAL_DIR: r[i].dir = (ph_vec3){ d.x * 1e-40f, d.y * 1e-40f, d.z * 1e-40f }; break;
        case K_EMPTY_INTERVAL: r[i].tmin = 2; r[i].tmax = 1; break;
        case K_GRAZING: r[i].org = (ph_vec3){ -3, (float)uniform(), 0 }; r[i].dir = (ph_vec3){ 1, 0, 0 }; break;
        case K_FAR_ORIGIN: r[i].org = (ph_vec3){ 1e30f, 1e30f, 1e30f };
                           r[i].dir = (ph_vec3){ t.x - 1e30f, t.y - 1e30f, t.z - 1e30f }; break;
        default: break;
        }
    }
}

static double time_rays(const ph_scene *s, const ph_ray *r, ph_hit *h)
{
    double best = 1e300;
    for (int run = 0; run < RUNS; run++) {
        const double t0 = bench_now_ms();
        ph_scene_intersect_batch(s, r, RAYS, h, 1);
        const double t = bench_now_ms() - t0;
        if (t < best)
            best = t;
    }
    return best * 1e6 / RAYS; /* ns a ray */
}

int main(void)
{
    ph_ray *r = malloc(RAYS * sizeof *r);
    ph_hit *h = malloc(RAYS * sizeof *h);
    for (int hostile = 0; hostile < 2; hostile++) {
        ph_scene *s = make_scene(hostile);
        printf("%s scene, %d rays a kind, 1 thread, best of %d:\n",
               hostile ? "sphere + NaN/1e30 faces" : "sphere", RAYS, RUNS);
        double normal = 0;
        for (int k = 0; k < K_KINDS; k++) {
            make_rays((kind)k, r);
            const double ns = time_rays(s, r, h);
            if (k == K_NORMAL)
                normal = ns;
            printf("  %-24s %8.1f ns/ray  %5.2fx normal\n", names[k], ns, ns / normal);
            fflush(stdout);
        }
        ph_scene_destroy(s);
    }
    free(r);
    free(h);
    return 0;
}
