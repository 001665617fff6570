/*
 * check_inside.c - an independent check of `polyhit inside` on a closed mesh.
 *
 *   check_inside make MESH N OUT.pts [--near] [--seed S]
 *       writes N points: uniform in the mesh's box grown by 5 %, or with
 *       --near, mesh vertices moved by a random offset of up to 1e-3 of the
 *       box diagonal (points close to the surface, many within a face's
 *       width of an edge or vertex)
 *   check_inside check MESH POINTS INSIDE [--rule parity|winding]
 *       recomputes every point's answer and compares it with INSIDE (the
 *       bytes `polyhit inside` wrote); prints points=, inside=, disagree=
 *       and exits 1 on any disagreement
 *
 * The reference shares nothing with the library's query path: the ray runs
 * along +x (the library's fixed direction is (1, sqrt 2, sqrt 3) / sqrt 6),
 * faces are split into fan triangles and projected by dropping x (no shear),
 * arithmetic is double, and candidates come from a uniform 2D grid over
 * (y, z) instead of a BVH. Each triangle's winding around the point's
 * projection is counted with the half-open crossing rule (Hormann & Agathos
 * 2001); every shared edge is evaluated in one canonical direction and
 * negated for the other face, so the reference is watertight too. Where the
 * two disagree, the generalized winding number (Jacobson, Kavan & Sorkine-
 * Hornung, SIGGRAPH 2013: the sum of the triangles' solid angles by Van
 * Oosterom & Strackee's formula, over 4 pi) is printed for the first few, as a
 * third opinion.
 */
#include <polyhit/polyhit.h>

#include "bench_util.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GRID_PER_SQRT_FACE 1.0  /* grid cells per axis: this times sqrt(triangles) */
#define NEAR_OFFSET 1e-3        /* --near: largest offset, relative to the box diagonal */
#define SHOW_DISAGREEMENTS 10   /* disagreements printed with their solid-angle winding */

typedef struct tri {
    uint32_t v[3];
} tri;

typedef struct ref {
    const float *pos;
    tri *tris;
    size_t ntri;
    double lo[2], cell[2];
    int g;
    uint32_t *start, *items; /* CSR: cell c holds items[start[c] .. start[c + 1]) */
} ref;

static int cell_of(const ref *r, int axis, double v)
{
    int c = (int)floor((v - r->lo[axis]) / r->cell[axis]);
    return c < 0 ? 0 : c >= r->g ? r->g - 1 : c;
}

static void ref_build(ref *r, const ph_mesh *m)
{
    memset(r, 0, sizeof *r);
    r->pos = m->positions;
    size_t n = 0;
    for (size_t f = 0; f < m->face_count; f++)
        n += m->face_offsets[f + 1] - m->face_offsets[f] - 2;
    r->tris = malloc(n * sizeof *r->tris);
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t b = m->face_offsets[f], d = m->face_offsets[f + 1] - b;
        for (uint32_t i = 1; i + 1 < d; i++) {
            tri t = { { m->corner_vertex[b], m->corner_vertex[b + i], m->corner_vertex[b + i + 1] } };
            r->tris[r->ntri++] = t;
        }
    }
    double lo[2] = { INFINITY, INFINITY }, hi[2] = { -INFINITY, -INFINITY };
    for (size_t v = 0; v < m->vertex_count; v++)
        for (int a = 0; a < 2; a++) {
            const double c = m->positions[3 * v + 1 + a];
            lo[a] = c < lo[a] ? c : lo[a];
            hi[a] = c > hi[a] ? c : hi[a];
        }
    r->g = (int)(GRID_PER_SQRT_FACE * sqrt((double)r->ntri)) + 1;
    for (int a = 0; a < 2; a++) {
        r->lo[a] = lo[a];
        r->cell[a] = (hi[a] - lo[a]) / r->g + 1e-30;
    }
    const size_t cells = (size_t)r->g * (size_t)r->g;
    r->start = calloc(cells + 1, sizeof *r->start);
    for (int pass = 0; pass < 2; pass++) {
        uint32_t *fill = pass ? calloc(cells, sizeof *fill) : NULL;
        for (size_t t = 0; t < r->ntri; t++) {
            double tl[2] = { INFINITY, INFINITY }, th[2] = { -INFINITY, -INFINITY };
            for (int k = 0; k < 3; k++)
                for (int a = 0; a < 2; a++) {
                    const double c = r->pos[3 * (size_t)r->tris[t].v[k] + 1 + a];
                    tl[a] = c < tl[a] ? c : tl[a];
                    th[a] = c > th[a] ? c : th[a];
                }
            for (int i = cell_of(r, 0, tl[0]); i <= cell_of(r, 0, th[0]); i++)
                for (int j = cell_of(r, 1, tl[1]); j <= cell_of(r, 1, th[1]); j++) {
                    const size_t c = (size_t)i * (size_t)r->g + (size_t)j;
                    if (pass == 0)
                        r->start[c + 1]++;
                    else
                        r->items[r->start[c] + fill[c]++] = (uint32_t)t;
                }
        }
        if (pass == 0) {
            for (size_t c = 0; c < cells; c++)
                r->start[c + 1] += r->start[c];
            r->items = malloc((size_t)r->start[cells] * sizeof *r->items + 1);
        }
        free(fill);
    }
}

/* Signed crossing of the +y ray from the origin by the projected edge from
 * vertex i to vertex j (coordinates relative to the point), half-open in z.
 * The edge function is always evaluated from the smaller vertex index. */
static int edge_crossing(const ref *r, uint32_t i, uint32_t j, double qy, double qz)
{
    const float *pi = r->pos + 3 * (size_t)i, *pj = r->pos + 3 * (size_t)j;
    const double iy = pi[1] - qy, iz = pi[2] - qz, jy = pj[1] - qy, jz = pj[2] - qz;
    const bool up = iz <= 0 && jz > 0, down = jz <= 0 && iz > 0;
    if (!up && !down)
        return 0;
    const double e = i < j ? iy * jz - iz * jy : -(jy * iz - jz * iy);
    if (up)
        return e > 0 ? 1 : 0;
    return e < 0 ? -1 : 0;
}

/* The winding number by signed crossings of the ray q + s (1, 0, 0), s >= 0. */
static long ref_winding(const ref *r, const float q[3])
{
    const size_t c = (size_t)cell_of(r, 0, q[1]) * (size_t)r->g + (size_t)cell_of(r, 1, q[2]);
    if (q[1] < r->lo[0] || q[2] < r->lo[1] || q[1] > r->lo[0] + r->g * r->cell[0] ||
        q[2] > r->lo[1] + r->g * r->cell[1])
        return 0;
    long w = 0;
    for (uint32_t k = r->start[c]; k < r->start[c + 1]; k++) {
        const tri *t = &r->tris[r->items[k]];
        const int tw = edge_crossing(r, t->v[0], t->v[1], q[1], q[2]) +
                       edge_crossing(r, t->v[1], t->v[2], q[1], q[2]) +
                       edge_crossing(r, t->v[2], t->v[0], q[1], q[2]);
        if (tw == 0)
            continue;
        const float *a = r->pos + 3 * (size_t)t->v[0], *b = r->pos + 3 * (size_t)t->v[1],
                    *cc = r->pos + 3 * (size_t)t->v[2];
        double u[3], v[3];
        for (int i = 0; i < 3; i++) {
            u[i] = (double)b[i] - a[i];
            v[i] = (double)cc[i] - a[i];
        }
        const double nx = u[1] * v[2] - u[2] * v[1], ny = u[2] * v[0] - u[0] * v[2],
                     nz = u[0] * v[1] - u[1] * v[0];
        const double x = a[0] - (ny * ((double)q[1] - a[1]) + nz * ((double)q[2] - a[2])) / nx;
        if (x >= q[0])
            w += tw;
    }
    return w;
}

/* The generalized winding number: sum of solid angles over 4 pi. */
static double solid_angle_winding(const ref *r, const float q[3])
{
    double sum = 0;
    for (size_t t = 0; t < r->ntri; t++) {
        double p[3][3], l[3];
        for (int k = 0; k < 3; k++) {
            const float *v = r->pos + 3 * (size_t)r->tris[t].v[k];
            for (int i = 0; i < 3; i++)
                p[k][i] = (double)v[i] - q[i];
            l[k] = sqrt(p[k][0] * p[k][0] + p[k][1] * p[k][1] + p[k][2] * p[k][2]);
        }
        const double det = p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
                           p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
                           p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
        const double d01 = p[0][0] * p[1][0] + p[0][1] * p[1][1] + p[0][2] * p[1][2];
        const double d12 = p[1][0] * p[2][0] + p[1][1] * p[2][1] + p[1][2] * p[2][2];
        const double d20 = p[2][0] * p[0][0] + p[2][1] * p[0][1] + p[2][2] * p[0][2];
        sum += 2 * atan2(det, l[0] * l[1] * l[2] + d01 * l[2] + d12 * l[0] + d20 * l[1]);
    }
    return sum / (4 * 3.14159265358979323846);
}

static int usage(void)
{
    fprintf(stderr, "usage: check_inside make MESH N OUT.pts [--near] [--seed S]\n"
                    "       check_inside check MESH POINTS INSIDE [--rule parity|winding]\n");
    return 2;
}

int main(int argc, char **argv)
{
    if (argc < 5)
        return usage();
    ph_error err = { 0 };
    char msg[600];
    ph_mesh mesh;
    if (ph_mesh_load_file(argv[2], NULL, &mesh, &err) != PH_OK) {
        fprintf(stderr, "check_inside: %s\n", ph_error_format(&err, msg, sizeof msg));
        return 1;
    }
    int rc = 0;
    if (!strcmp(argv[1], "make")) {
        const size_t n = strtoull(argv[3], NULL, 10);
        bool near = false;
        unsigned long long seed = 1;
        for (int i = 5; i < argc; i++) {
            if (!strcmp(argv[i], "--near"))
                near = true;
            else if (!strcmp(argv[i], "--seed") && i + 1 < argc)
                seed = strtoull(argv[++i], NULL, 10);
        }
        double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
        for (size_t v = 0; v < mesh.vertex_count; v++)
            for (int a = 0; a < 3; a++) {
                lo[a] = fmin(lo[a], mesh.positions[3 * v + a]);
                hi[a] = fmax(hi[a], mesh.positions[3 * v + a]);
            }
        const double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                 (hi[2] - lo[2]) * (hi[2] - lo[2]));
        ph_vec3 *pts = malloc(n * sizeof *pts);
        for (size_t i = 0; i < n; i++) {
            float p[3];
            if (near) {
                const size_t v = (size_t)(bench_rng_next(&seed) % mesh.vertex_count);
                for (int a = 0; a < 3; a++)
                    p[a] = (float)(mesh.positions[3 * v + a] +
                                   bench_rng_uniform(&seed, -1, 1) * NEAR_OFFSET * diag);
            } else {
                for (int a = 0; a < 3; a++) {
                    const double g = 0.05 * (hi[a] - lo[a]);
                    p[a] = (float)bench_rng_uniform(&seed, lo[a] - g, hi[a] + g);
                }
            }
            pts[i] = (ph_vec3){ p[0], p[1], p[2] };
        }
        if (ph_points_write_file(argv[4], pts, n, &err) != PH_OK) {
            fprintf(stderr, "check_inside: %s\n", ph_error_format(&err, msg, sizeof msg));
            rc = 1;
        }
        free(pts);
    } else if (!strcmp(argv[1], "check") && argc >= 5) {
        const bool winding = argc > 6 && !strcmp(argv[5], "--rule") && !strcmp(argv[6], "winding");
        ph_vec3 *pts = NULL;
        size_t n = 0;
        if (ph_points_read_file(argv[3], NULL, &pts, &n, &err) != PH_OK) {
            fprintf(stderr, "check_inside: %s\n", ph_error_format(&err, msg, sizeof msg));
            ph_mesh_destroy(&mesh);
            return 1;
        }
        FILE *f = fopen(argv[4], "rb");
        uint8_t *in = malloc(n + 1);
        const size_t got = f ? fread(in, 1, n + 1, f) : 0;
        if (f)
            fclose(f);
        if (got != n) {
            fprintf(stderr, "check_inside: %s holds %zu answers for %zu points\n", argv[4], got, n);
            rc = 1;
        } else {
            ref r;
            ref_build(&r, &mesh);
            uint8_t *mine = malloc(n);
            const ptrdiff_t pn = (ptrdiff_t)n;
#pragma omp parallel for schedule(dynamic, 4096)
            for (ptrdiff_t i = 0; i < pn; i++) {
                const float q[3] = { pts[i].x, pts[i].y, pts[i].z };
                const long w = ref_winding(&r, q);
                mine[i] = winding ? w != 0 : (w & 1) != 0;
            }
            size_t inside = 0, disagree = 0;
            for (size_t i = 0; i < n; i++) {
                inside += in[i];
                if (in[i] == mine[i])
                    continue;
                if (disagree++ < SHOW_DISAGREEMENTS) {
                    const float q[3] = { pts[i].x, pts[i].y, pts[i].z };
                    printf("point %zu (%.9g %.9g %.9g): polyhit %u, reference %u, solid-angle "
                           "winding %.6f\n", i, (double)q[0], (double)q[1], (double)q[2], in[i],
                           mine[i], solid_angle_winding(&r, q));
                }
            }
            printf("points=%zu inside=%zu disagree=%zu\n", n, inside, disagree);
            rc = disagree ? 1 : 0;
            free(mine);
            free(r.tris);
            free(r.start);
            free(r.items);
        }
        free(in);
        ph_array_free(NULL, pts, n * sizeof *pts);
    } else {
        rc = usage();
    }
    ph_mesh_destroy(&mesh);
    return rc;
}
