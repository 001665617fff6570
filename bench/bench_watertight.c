/*
 * bench_watertight.c - the heavy watertightness check: millions of rays from
 * fixed origins through closed meshes. For a closed, consistently oriented
 * surface the sum of the windings of all crossings along a ray from a point
 * is minus the winding number of that point, whatever the direction; a ray
 * whose sum differs from the rest found a crack (an escape) or counted a
 * crossing twice. Generated UV spheres (also offset to 1e4 and 1e6) and the
 * closed meshes named on the command line (default: the closed CGAL meshes
 * in /work/main/bench/data) are checked from their box centre and from a
 * corner outside. Prints rays shot and inconsistent rays per mesh; asserts
 * nothing.
 *
 *   bench_watertight [-n RAYS_PER_ORIGIN] [mesh ...]
 */
#include <polyhit/polyhit.h>

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_RAYS 1000000
#define MAX_HITS 256

static unsigned long long rng = 0x9e3779b97f4a7c15ULL;

static double uniform(void)
{
    return bench_rng_uniform(&rng, -1.0, 1.0);
}

/* Shoots n rays from o in random directions; returns the rays whose winding
 * sum differs from the most common one, which goes to *winding. */
#define SUM_RANGE 64
static long check_origin(const ph_scene *s, ph_vec3 o, long n, long *shot, int *winding)
{
    ph_hit *hits = malloc(MAX_HITS * sizeof *hits);
    long counts[2 * SUM_RANGE + 1] = { 0 }, total = 0;
    for (long i = 0; i < n; i++) {
        const ph_ray r = { o, 0, { (float)uniform(), (float)uniform(), (float)uniform() }, INFINITY };
        if (r.dir.x == 0 && r.dir.y == 0 && r.dir.z == 0)
            continue;
        const size_t c = ph_scene_intersect_all(s, &r, hits, MAX_HITS, NULL);
        int sum = 0;
        for (size_t k = 0; k < c && k < MAX_HITS; k++)
            sum += hits[k].winding;
        if (sum < -SUM_RANGE) sum = -SUM_RANGE;
        if (sum > SUM_RANGE) sum = SUM_RANGE;
        counts[sum + SUM_RANGE]++;
        total++;
    }
    free(hits);
    int best = 0;
    for (int k = 1; k <= 2 * SUM_RANGE; k++)
        if (counts[k] > counts[best])
            best = k;
    *shot += total;
    *winding = best - SUM_RANGE;
    return total - counts[best];
}

static void run(const char *name, const ph_mesh *m, long n)
{
    ph_scene *s = NULL;
    ph_error err = { 0 };
    if (ph_scene_create(NULL, &s, &err) != PH_OK || ph_scene_add_mesh(s, m, NULL, &err) != PH_OK ||
        ph_scene_commit(s, &err) != PH_OK) {
        char line[512];
        printf("%-28s error: %s\n", name, ph_error_format(&err, line, sizeof line));
        ph_scene_destroy(s);
        return;
    }
    ph_aabb b = { { INFINITY, INFINITY, INFINITY }, { -INFINITY, -INFINITY, -INFINITY } };
    for (size_t i = 0; i < m->vertex_count; i++) {
        const float *p = m->positions + 3 * i;
        b.lo.x = fminf(b.lo.x, p[0]); b.hi.x = fmaxf(b.hi.x, p[0]);
        b.lo.y = fminf(b.lo.y, p[1]); b.hi.y = fmaxf(b.hi.y, p[1]);
        b.lo.z = fminf(b.lo.z, p[2]); b.hi.z = fmaxf(b.hi.z, p[2]);
    }
    const ph_vec3 c = { 0.5f * (b.lo.x + b.hi.x), 0.5f * (b.lo.y + b.hi.y), 0.5f * (b.lo.z + b.hi.z) };
    const ph_vec3 out = { b.lo.x - 0.37f * (b.hi.x - b.lo.x), b.lo.y - 0.41f * (b.hi.y - b.lo.y),
                          b.lo.z - 0.43f * (b.hi.z - b.lo.z) };
    long shot = 0;
    int w_in, w_out;
    const long bad_in = check_origin(s, c, n, &shot, &w_in);
    const long bad_out = check_origin(s, out, n, &shot, &w_out);
    printf("%-28s faces %9zu  rays %9ld  centre winding %2d, inconsistent %ld  outside winding %2d, inconsistent %ld\n",
           name, m->face_count, shot, -w_in, bad_in, -w_out, bad_out);
    ph_scene_destroy(s);
}

/* A UV sphere of quads (triangles at the poles), radius r, centre (off, off, off). */
static void uv_sphere(ph_mesh *m, int stacks, int slices, float r, double off, float *pos,
                      uint32_t *offs, uint32_t *idx)
{
    const double pi = 3.14159265358979323846;
    size_t nv = 0, nf = 0, nc = 0;
    pos[nv * 3] = (float)off; pos[nv * 3 + 1] = (float)off; pos[nv * 3 + 2] = (float)(off + r); nv++;
    for (int i = 1; i < stacks; i++)
        for (int j = 0; j < slices; j++, nv++) {
            const double th = pi * i / stacks, ph = 2 * pi * j / slices;
            pos[nv * 3] = (float)(off + r * sin(th) * cos(ph));
            pos[nv * 3 + 1] = (float)(off + r * sin(th) * sin(ph));
            pos[nv * 3 + 2] = (float)(off + r * cos(th));
        }
    pos[nv * 3] = (float)off; pos[nv * 3 + 1] = (float)off; pos[nv * 3 + 2] = (float)(off - r);
    const uint32_t south = (uint32_t)nv++;
#define RING(i, j) (1u + (uint32_t)((i) - 1) * (uint32_t)slices + (uint32_t)((j) % slices))
    offs[0] = 0;
    for (int j = 0; j < slices; j++) {
        idx[nc++] = 0; idx[nc++] = RING(1, j); idx[nc++] = RING(1, j + 1);
        offs[++nf] = (uint32_t)nc;
    }
    for (int i = 1; i + 1 < stacks; i++)
        for (int j = 0; j < slices; j++) {
            idx[nc++] = RING(i, j); idx[nc++] = RING(i + 1, j);
            idx[nc++] = RING(i + 1, j + 1); idx[nc++] = RING(i, j + 1);
            offs[++nf] = (uint32_t)nc;
        }
    for (int j = 0; j < slices; j++) {
        idx[nc++] = RING(stacks - 1, j); idx[nc++] = south; idx[nc++] = RING(stacks - 1, j + 1);
        offs[++nf] = (uint32_t)nc;
    }
#undef RING
    memset(m, 0, sizeof *m);
    m->vertex_count = nv;
    m->positions = pos;
    m->face_count = nf;
    m->face_offsets = offs;
    m->corner_count = nc;
    m->corner_vertex = idx;
}

int main(int argc, char **argv)
{
    long n = DEFAULT_RAYS;
    int first = 1;
    if (argc > 2 && strcmp(argv[1], "-n") == 0) {
        n = atol(argv[2]);
        first = 3;
    }
    static const double offsets[] = { 0.0, 1e4, 1e6 };
    const int stacks = 64, slices = 96;
    float *pos = malloc(sizeof(float) * 3 * (size_t)(stacks * slices + 2));
    uint32_t *offs = malloc(sizeof(uint32_t) * (size_t)(stacks * slices + 1));
    uint32_t *idx = malloc(sizeof(uint32_t) * 4 * (size_t)(stacks * slices));
    for (int o = 0; o < 3; o++) {
        ph_mesh m;
        const float r = offsets[o] >= 1e6 ? 1000.0f : offsets[o] >= 1e4 ? 10.0f : 1.0f;
        uv_sphere(&m, stacks, slices, r, offsets[o], pos, offs, idx);
        char name[64];
        snprintf(name, sizeof name, "uv sphere at %g", offsets[o]);
        run(name, &m, n);
    }
    free(pos);
    free(offs);
    free(idx);
    static const char *const defaults[] = {
        "/work/main/bench/data/armadillo.off", "/work/main/bench/data/refined_elephant.off",
        "/work/main/bench/data/torus_quad.off", "/work/main/bench/data/cube_quad.off",
        "/work/main/bench/data/ChineseDragon-10kv.off", NULL };
    const char *const *files = first < argc ? (const char *const *)argv + first : defaults;
    for (size_t i = 0; files[i]; i++) {
        ph_mesh m;
        ph_error err = { 0 };
        if (ph_mesh_load_file(files[i], NULL, &m, &err) != PH_OK) {
            printf("%-28s skipped: %s\n", files[i], err.message);
            continue;
        }
        ph_mesh_report rep;
        const char *base = strrchr(files[i], '/');
        if (ph_mesh_analyze(&m, 1e-4f, &rep, NULL) == PH_OK && !rep.closed)
            printf("%-28s note: not closed (%zu open edges); sums may differ legitimately\n",
                   base ? base + 1 : files[i], rep.open_edges);
        run(base ? base + 1 : files[i], &m, n);
        ph_mesh_destroy(&m);
    }
    return 0;
}
