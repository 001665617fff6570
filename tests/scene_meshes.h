/*
 * scene_meshes.h - meshes generated in code for the scene tests, and a brute
 * force reference that runs the same ray-space kernel over every face.
 *
 * Closed meshes share their vertices by index (integer lattices where
 * possible), and every face is counter-clockwise seen from outside, so the
 * exactly-once property of the kernel applies to them.
 */
#ifndef PH_TEST_SCENE_MESHES_H
#define PH_TEST_SCENE_MESHES_H

#include "test.h"

#include <polyhit/polyhit.h>

#include "geom/internal.h"
#include "geom/ray_space.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* A growable mesh; tm_view gives a ph_mesh that points into it. */
typedef struct tm_mesh {
    float    *pos;
    size_t    nv, cap_v;
    uint32_t *off;
    size_t    nf, cap_f;
    uint32_t *idx;
    size_t    nc, cap_c;
} tm_mesh;

static inline void *tm_grow(void *p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap)
        return p;
    size_t c = *cap ? *cap : 16;
    while (c < need)
        c *= 2;
    void *q = realloc(p, c * elem);
    if (!q) {
        fprintf(stderr, "test: out of memory\n");
        exit(2);
    }
    *cap = c;
    return q;
}

static inline void tm_init(tm_mesh *m)
{
    memset(m, 0, sizeof *m);
    m->off = tm_grow(NULL, &m->cap_f, 1, sizeof(uint32_t));
    m->off[0] = 0;
}

static inline void tm_free(tm_mesh *m)
{
    free(m->pos);
    free(m->off);
    free(m->idx);
    memset(m, 0, sizeof *m);
}

static inline uint32_t tm_vertex(tm_mesh *m, float x, float y, float z)
{
    m->pos = tm_grow(m->pos, &m->cap_v, 3 * (m->nv + 1), sizeof(float));
    m->pos[3 * m->nv] = x;
    m->pos[3 * m->nv + 1] = y;
    m->pos[3 * m->nv + 2] = z;
    return (uint32_t)m->nv++;
}

static inline void tm_face(tm_mesh *m, const uint32_t *v, size_t n)
{
    m->idx = tm_grow(m->idx, &m->cap_c, m->nc + n, sizeof(uint32_t));
    for (size_t i = 0; i < n; i++)
        m->idx[m->nc++] = v[i];
    m->off = tm_grow(m->off, &m->cap_f, m->nf + 2, sizeof(uint32_t));
    m->off[++m->nf] = (uint32_t)m->nc;
}

static inline void tm_tri(tm_mesh *m, uint32_t a, uint32_t b, uint32_t c)
{
    const uint32_t v[3] = { a, b, c };
    tm_face(m, v, 3);
}

static inline void tm_quad(tm_mesh *m, uint32_t a, uint32_t b, uint32_t c, uint32_t d)
{
    const uint32_t v[4] = { a, b, c, d };
    tm_face(m, v, 4);
}

/* A strip of 2 n triangles from x = -3 to 3 (|y| <= 1.5, bumpy in z), given in
 * order along x: above PH_BVH_PAR_BIN_MIN faces the build's top nodes split
 * it into ranges that lie wholly on one side. */
static inline void tm_strip(tm_mesh *m, int n)
{
    tm_init(m);
    for (int i = 0; i <= n; i++) {
        const float x = -3.0f + 6.0f * (float)i / (float)n, z = 0.2f * sinf(37.0f * x);
        tm_vertex(m, x, -1.5f, z);
        tm_vertex(m, x, 1.5f, -z);
    }
    for (uint32_t i = 0; i < (uint32_t)n; i++) {
        tm_tri(m, 2 * i, 2 * i + 2, 2 * i + 3);
        tm_tri(m, 2 * i, 2 * i + 3, 2 * i + 1);
    }
}

static inline ph_mesh tm_view(const tm_mesh *m)
{
    ph_mesh pm;
    memset(&pm, 0, sizeof pm);
    pm.vertex_count = m->nv;
    pm.positions = m->pos;
    pm.face_count = m->nf;
    pm.face_offsets = m->off;
    pm.corner_count = m->nc;
    pm.corner_vertex = m->idx;
    return pm;
}

/* Each face replaced by its fan triangles (0, k+1, k+2); fan_of[t] = face. */
static inline void tm_fan(const tm_mesh *src, tm_mesh *dst, uint32_t *fan_face, uint32_t *fan_index)
{
    tm_init(dst);
    for (size_t i = 0; i < src->nv; i++)
        tm_vertex(dst, src->pos[3 * i], src->pos[3 * i + 1], src->pos[3 * i + 2]);
    for (size_t f = 0; f < src->nf; f++) {
        const uint32_t *v = src->idx + src->off[f];
        const size_t n = src->off[f + 1] - src->off[f];
        for (size_t k = 0; k + 2 < n; k++) {
            if (fan_face) fan_face[dst->nf] = (uint32_t)f;
            if (fan_index) fan_index[dst->nf] = (uint32_t)k;
            tm_tri(dst, v[0], v[k + 1], v[k + 2]);
        }
    }
}

/* UV sphere of triangles: single-vertex poles, the rest quads split in two. */
static inline void tm_uv_sphere(tm_mesh *m, int stacks, int slices, float r)
{
    tm_init(m);
    const double pi = 3.14159265358979323846;
    const uint32_t north = tm_vertex(m, 0, 0, r);
    for (int i = 1; i < stacks; i++) {
        const double th = pi * i / stacks;
        for (int j = 0; j < slices; j++) {
            const double ph = 2 * pi * j / slices;
            tm_vertex(m, (float)(r * sin(th) * cos(ph)), (float)(r * sin(th) * sin(ph)),
                      (float)(r * cos(th)));
        }
    }
    const uint32_t south = tm_vertex(m, 0, 0, -r);
#define RING(i, j) (1u + (uint32_t)((i) - 1) * (uint32_t)slices + (uint32_t)((j) % slices))
    for (int j = 0; j < slices; j++)
        tm_tri(m, north, RING(1, j), RING(1, j + 1));
    for (int i = 1; i + 1 < stacks; i++)
        for (int j = 0; j < slices; j++) {
            tm_tri(m, RING(i, j), RING(i + 1, j), RING(i + 1, j + 1));
            tm_tri(m, RING(i, j), RING(i + 1, j + 1), RING(i, j + 1));
        }
    for (int j = 0; j < slices; j++)
        tm_tri(m, RING(stacks - 1, j), south, RING(stacks - 1, j + 1));
#undef RING
}

/* A torus around z (major radius R, minor r) of quads, or of triangles when
 * `triangles` is set. */
static inline void tm_torus(tm_mesh *m, int nu, int nv, float R, float r, int triangles)
{
    tm_init(m);
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            const double u = 2 * pi * i / nu, v = 2 * pi * j / nv;
            tm_vertex(m, (float)((R + r * cos(v)) * cos(u)), (float)((R + r * cos(v)) * sin(u)),
                      (float)(r * sin(v)));
        }
#define TV(i, j) ((uint32_t)(((i) % nu) * nv + ((j) % nv)))
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            const uint32_t a = TV(i, j), b = TV(i + 1, j), c = TV(i + 1, j + 1), d = TV(i, j + 1);
            if (triangles) {
                tm_tri(m, a, b, c);
                tm_tri(m, a, c, d);
            } else {
                tm_quad(m, a, b, c, d);
            }
        }
#undef TV
}

/* Lattice-point index for the cube and octahedron generators. */
typedef struct tm_lattice {
    int       k;
    uint32_t *id;
} tm_lattice;

static inline void tm_lattice_init(tm_lattice *l, int k)
{
    const size_t n = (size_t)(2 * k + 1) * (2 * k + 1) * (2 * k + 1);
    l->k = k;
    l->id = malloc(n * sizeof(uint32_t));
    for (size_t i = 0; i < n; i++)
        l->id[i] = UINT32_MAX;
}

static inline uint32_t *tm_lattice_at(tm_lattice *l, int x, int y, int z)
{
    const int s = 2 * l->k + 1;
    return &l->id[((size_t)(x + l->k) * s + (size_t)(y + l->k)) * s + (size_t)(z + l->k)];
}

/* The cube [-1, 1]^3, each side a k x k grid of quads, counter-clockwise from
 * outside. Vertices sit on the lattice 2i - k (so every coordinate is exact)
 * and are shared by index between sides. With `darts`, each cell becomes a
 * concave quad (reflex vertex first) and a convex one around an extra inner
 * vertex. */
static inline void tm_cube(tm_mesh *m, int k, int darts)
{
    tm_init(m);
    const size_t side = (size_t)(2 * k + 1);
    uint32_t *map = malloc(side * side * side * sizeof(uint32_t));
    for (size_t i = 0; i < side * side * side; i++)
        map[i] = UINT32_MAX;
    for (int axis = 0; axis < 3; axis++)
        for (int s = -1; s <= 1; s += 2) {
            const int t1 = (axis + 1) % 3, t2 = (axis + 2) % 3;
            for (int i = 0; i < k; i++)
                for (int j = 0; j < k; j++) {
                    uint32_t c[4];
                    float pc[4][3];
                    const int du[4] = { 0, 1, 1, 0 }, dv[4] = { 0, 0, 1, 1 };
                    for (int q = 0; q < 4; q++) {
                        int p[3];
                        const int u = 2 * (i + du[q]) - k, v = 2 * (j + dv[q]) - k;
                        p[axis] = s * k;
                        /* (t1, t2, +axis) is right-handed; on the -axis side
                         * swapping the tangents keeps counter-clockwise. */
                        p[t1] = s > 0 ? u : v;
                        p[t2] = s > 0 ? v : u;
                        const size_t key = ((size_t)(p[0] + k) * side + (size_t)(p[1] + k)) * side +
                                           (size_t)(p[2] + k);
                        for (int a = 0; a < 3; a++)
                            pc[q][a] = (float)p[a] / (float)k;
                        if (map[key] == UINT32_MAX)
                            map[key] = tm_vertex(m, pc[q][0], pc[q][1], pc[q][2]);
                        c[q] = map[key];
                    }
                    if (!darts) {
                        tm_face(m, c, 4);
                        continue;
                    }
                    float pp[3];
                    for (int a = 0; a < 3; a++)
                        pp[a] = pc[0][a] + 0.6f * (pc[1][a] - pc[0][a]) + 0.3f * (pc[3][a] - pc[0][a]);
                    const uint32_t pv = tm_vertex(m, pp[0], pp[1], pp[2]);
                    const uint32_t dart[4] = { pv, c[0], c[1], c[2] }; /* reflex at pv */
                    const uint32_t kite[4] = { c[0], pv, c[2], c[3] };
                    tm_face(m, dart, 4);
                    tm_face(m, kite, 4);
                }
        }
    free(map);
}

/* The octahedron |x| + |y| + |z| = k on the integer lattice, triangulated and
 * projected to the unit sphere. */
static inline void tm_octa_sphere(tm_mesh *m, int k)
{
    tm_init(m);
    tm_lattice l;
    tm_lattice_init(&l, k);
    for (int sx = -1; sx <= 1; sx += 2)
        for (int sy = -1; sy <= 1; sy += 2)
            for (int sz = -1; sz <= 1; sz += 2)
                for (int a = 0; a < k; a++)
                    for (int b = 0; a + b < k; b++)
                        for (int up = 0; up < 2; up++) {
                            if (up && a + b + 2 > k)
                                continue;
                            int tri[3][2];
                            if (!up) {
                                tri[0][0] = a; tri[0][1] = b;
                                tri[1][0] = a + 1; tri[1][1] = b;
                                tri[2][0] = a; tri[2][1] = b + 1;
                            } else {
                                tri[0][0] = a + 1; tri[0][1] = b;
                                tri[1][0] = a + 1; tri[1][1] = b + 1;
                                tri[2][0] = a; tri[2][1] = b + 1;
                            }
                            uint32_t v[3];
                            int P[3][3];
                            for (int q = 0; q < 3; q++) {
                                P[q][0] = sx * tri[q][0];
                                P[q][1] = sy * tri[q][1];
                                P[q][2] = sz * (k - tri[q][0] - tri[q][1]);
                                uint32_t *slot = tm_lattice_at(&l, P[q][0], P[q][1], P[q][2]);
                                if (*slot == UINT32_MAX) {
                                    const double len = sqrt((double)P[q][0] * P[q][0] +
                                                            (double)P[q][1] * P[q][1] +
                                                            (double)P[q][2] * P[q][2]);
                                    *slot = tm_vertex(m, (float)(P[q][0] / len),
                                                      (float)(P[q][1] / len),
                                                      (float)(P[q][2] / len));
                                }
                                v[q] = *slot;
                            }
                            /* Orient outward, exactly, in integers. */
                            const long long e1[3] = { P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2] };
                            const long long e2[3] = { P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2] };
                            const long long n[3] = { e1[1] * e2[2] - e1[2] * e2[1],
                                                     e1[2] * e2[0] - e1[0] * e2[2],
                                                     e1[0] * e2[1] - e1[1] * e2[0] };
                            const long long d = n[0] * (P[0][0] + P[1][0] + P[2][0]) +
                                                n[1] * (P[0][1] + P[1][1] + P[2][1]) +
                                                n[2] * (P[0][2] + P[1][2] + P[2][2]);
                            if (d > 0)
                                tm_tri(m, v[0], v[1], v[2]);
                            else
                                tm_tri(m, v[0], v[2], v[1]);
                        }
    free(l.id);
}

/* The dual of a closed triangle mesh: one face per vertex through the
 * (sphere-projected) centroids of the triangles around it, in counter-clockwise
 * order. From tm_octa_sphere this gives hexagons and six squares. */
static inline void tm_dual(const tm_mesh *tri, tm_mesh *out)
{
    tm_init(out);
    const size_t nt = tri->nf;
    for (size_t t = 0; t < nt; t++) {
        double c[3] = { 0, 0, 0 };
        for (int q = 0; q < 3; q++)
            for (int a = 0; a < 3; a++)
                c[a] += tri->pos[3 * tri->idx[3 * t + (size_t)q] + (size_t)a];
        const double len = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        tm_vertex(out, (float)(c[0] / len), (float)(c[1] / len), (float)(c[2] / len));
    }
    /* Incident triangles per vertex. */
    size_t *start = calloc(tri->nv + 1, sizeof(size_t));
    uint32_t *inc = malloc(3 * nt * sizeof(uint32_t));
    for (size_t c = 0; c < 3 * nt; c++)
        start[tri->idx[c] + 1]++;
    for (size_t v = 0; v < tri->nv; v++)
        start[v + 1] += start[v];
    size_t *fill = malloc(tri->nv * sizeof(size_t));
    for (size_t v = 0; v < tri->nv; v++)
        fill[v] = start[v];
    for (size_t c = 0; c < 3 * nt; c++)
        inc[fill[tri->idx[c]]++] = (uint32_t)(c / 3);
    uint32_t ring[64];
    for (size_t v = 0; v < tri->nv; v++) {
        const size_t deg = start[v + 1] - start[v];
        uint32_t t = inc[start[v]];
        size_t n = 0;
        while (n < deg && n < 64) {
            ring[n++] = t;
            /* Predecessor of v in t; the next triangle holds the edge v -> pred. */
            int q = 0;
            while (tri->idx[3 * t + (size_t)q] != v) q++;
            const uint32_t pred = tri->idx[3 * t + (size_t)((q + 2) % 3)];
            uint32_t next = UINT32_MAX;
            for (size_t i = start[v]; i < start[v + 1]; i++) {
                const uint32_t u = inc[i];
                int r = 0;
                while (tri->idx[3 * u + (size_t)r] != v) r++;
                if (tri->idx[3 * u + (size_t)((r + 1) % 3)] == pred)
                    next = u;
            }
            t = next;
        }
        tm_face(out, ring, n);
    }
    free(start);
    free(inc);
    free(fill);
}

/* A planar tiling of n x n convex hexagons (integer vertices, shared by
 * index; translations (3, 1) and (0, 2)), scaled into about [-1, 1]^2 and
 * placed on the plane z = 0.25 x + 0.5 y. */
static inline void tm_hexgrid(tm_mesh *m, int n)
{
    tm_init(m);
    static const int hx[6] = { 0, 2, 3, 2, 0, -1 }, hy[6] = { 0, 0, 1, 2, 2, 1 };
    const int w = 3 * n + 4, h = 3 * n + 4;
    uint32_t *map = malloc((size_t)w * (size_t)h * sizeof(uint32_t));
    for (int i = 0; i < w * h; i++)
        map[i] = UINT32_MAX;
    const float scale = 2.0f / (float)(3 * n);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            uint32_t v[6];
            for (int q = 0; q < 6; q++) {
                const int x = 3 * i + hx[q] + 1, y = i + 2 * j + hy[q] - n + 1 + n;
                uint32_t *slot = &map[(size_t)y * (size_t)w + (size_t)x];
                if (*slot == UINT32_MAX) {
                    const float fx = (float)x * scale - 1.0f, fy = (float)(y - n) * scale - 0.5f;
                    *slot = tm_vertex(m, fx, fy, 0.25f * fx + 0.5f * fy);
                }
                v[q] = *slot;
            }
            tm_face(m, v, 6);
        }
    free(map);
}

/* A height field of 2 g g triangles over [0, g]^2: vertex (i, j) at height
 * 0.25 sin(0.1 i) cos(0.13 j), each cell cut along its diagonal. */
static inline void tm_height_grid(tm_mesh *m, int g)
{
    tm_init(m);
    for (int j = 0; j <= g; j++)
        for (int i = 0; i <= g; i++)
            tm_vertex(m, (float)i, (float)j, 0.25f * sinf(0.1f * (float)i) * cosf(0.13f * (float)j));
    const uint32_t n = (uint32_t)g;
    for (uint32_t j = 0; j < n; j++)
        for (uint32_t i = 0; i < n; i++) {
            const uint32_t v = j * (n + 1) + i;
            tm_tri(m, v, v + 1, v + n + 2);
            tm_tri(m, v, v + n + 2, v + n + 1);
        }
}

/* Ray i onto tm_height_grid(g): from above, slightly tilted; most hit. */
static inline ph_ray tm_height_grid_ray(int i, int g)
{
    const float x = 0.5f + (float)(i % (g - 1)) + 0.37f * (float)(i % 7);
    const float y = 0.5f + (float)(i * 7 % (g - 1)) + 0.11f * (float)(i % 5);
    const ph_ray ray = { { x, y, 5.0f }, 0.0f, { 0.01f * (float)(i % 11 - 5), 0.02f, -1.0f }, INFINITY };
    return ray;
}

/* n random triangles with vertices in [-1, 1]^3. */
static inline void tm_soup(tm_mesh *m, int n, unsigned long long seed)
{
    tm_init(m);
    for (int i = 0; i < n; i++) {
        const float cx = (float)test_rng_uniform(&seed, -1, 1), cy = (float)test_rng_uniform(&seed, -1, 1),
                    cz = (float)test_rng_uniform(&seed, -1, 1);
        uint32_t v[3];
        for (int q = 0; q < 3; q++)
            v[q] = tm_vertex(m, cx + (float)test_rng_uniform(&seed, -0.2, 0.2),
                             cy + (float)test_rng_uniform(&seed, -0.2, 0.2),
                             cz + (float)test_rng_uniform(&seed, -0.2, 0.2));
        tm_face(m, v, 3);
    }
}

/* n long thin boxes ("planks", 1.6 x 0.06 x 0.03) at random places and
 * orientations in [-1, 1]^3, each as 6 quads or (triangles) 12 triangles:
 * long diagonal faces whose boxes overlap many others, where a
 * high-quality build splits references. */
static inline void tm_planks(tm_mesh *m, int n, int triangles, unsigned long long seed)
{
    tm_init(m);
    for (int i = 0; i < n; i++) {
        const double c[3] = { test_rng_uniform(&seed, -0.6, 0.6), test_rng_uniform(&seed, -0.6, 0.6),
                              test_rng_uniform(&seed, -0.6, 0.6) };
        /* An orthonormal frame from two random angles and a twist. */
        const double a = test_rng_uniform(&seed, 0, 6.283185307179586), b = test_rng_uniform(&seed, -1.2, 1.2);
        const double w = test_rng_uniform(&seed, 0, 6.283185307179586);
        const double e0[3] = { cos(a) * cos(b), sin(a) * cos(b), sin(b) };
        const double u0[3] = { -sin(a), cos(a), 0 };
        const double v0[3] = { e0[1] * u0[2] - e0[2] * u0[1], e0[2] * u0[0] - e0[0] * u0[2],
                               e0[0] * u0[1] - e0[1] * u0[0] };
        double e1[3], e2[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = cos(w) * u0[k] + sin(w) * v0[k];
            e2[k] = -sin(w) * u0[k] + cos(w) * v0[k];
        }
        uint32_t v[8];
        for (int q = 0; q < 8; q++) {
            const double s0 = (q & 1 ? 0.8 : -0.8), s1 = (q & 2 ? 0.03 : -0.03), s2 = (q & 4 ? 0.015 : -0.015);
            v[q] = tm_vertex(m, (float)(c[0] + s0 * e0[0] + s1 * e1[0] + s2 * e2[0]),
                             (float)(c[1] + s0 * e0[1] + s1 * e1[1] + s2 * e2[1]),
                             (float)(c[2] + s0 * e0[2] + s1 * e1[2] + s2 * e2[2]));
        }
        /* Outward, counter-clockwise seen from outside. */
        static const int quad[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
                                        { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
        for (int f = 0; f < 6; f++) {
            if (triangles) {
                tm_tri(m, v[quad[f][0]], v[quad[f][1]], v[quad[f][2]]);
                tm_tri(m, v[quad[f][0]], v[quad[f][2]], v[quad[f][3]]);
            } else {
                tm_quad(m, v[quad[f][0]], v[quad[f][1]], v[quad[f][2]], v[quad[f][3]]);
            }
        }
    }
}

/* The one-face scenes of the box-sliver tests (test_accel_simd,
 * test_accel_packet), f < TM_SLIVER_FACES: three flat triangles, one in each
 * axis plane, a triangle in general position whose first corner is its box's
 * lowest, and a flat quad. Every corner of each is a corner of the face's box
 * in at least two axes. Returns the degree; *c gets the corners' mean. */
#define TM_SLIVER_FACES 5
static inline int tm_sliver_face(tm_mesh *m, int f, float c[3])
{
    static const float faces[TM_SLIVER_FACES][4][3] = {
        { { 0.0f, 0.0f, 0.25f }, { 1.0f, 0.0f, 0.25f }, { 0.0f, 1.0f, 0.25f } },
        { { -0.5f, 0.0f, 0.0f }, { -0.5f, 1.5f, 0.0f }, { -0.5f, 0.0f, 0.75f } },
        { { 0.0f, 2.0f, 0.0f }, { 0.0f, 2.0f, 1.0f }, { 0.5f, 2.0f, 0.0f } },
        { { -0.25f, -0.5f, 0.125f }, { 1.0f, 0.5f, 0.375f }, { 0.25f, 1.0f, 0.75f } },
        { { 0.0f, 0.0f, -1.0f }, { 2.0f, 0.0f, -1.0f }, { 2.0f, 1.0f, -1.0f }, { 0.0f, 1.0f, -1.0f } },
    };
    const int d = f == 4 ? 4 : 3;
    tm_init(m);
    uint32_t v[4];
    for (int a = 0; a < 3; a++)
        c[a] = 0.0f;
    for (int k = 0; k < d; k++) {
        v[k] = tm_vertex(m, faces[f][k][0], faces[f][k][1], faces[f][k][2]);
        for (int a = 0; a < 3; a++)
            c[a] += faces[f][k][a] / (float)d;
    }
    tm_face(m, v, (size_t)d);
    return d;
}

/* A point inside a sliver face, 2^-e of the way from its corner q to c. */
static inline void tm_sliver_point(const float *q, const float c[3], int e, float p[3])
{
    for (int a = 0; a < 3; a++)
        p[a] = q[a] + ldexpf(c[a] - q[a], -e);
}

/* A random direction, uniform over the sphere (rejection from the cube), in
 * u[], and its squared length in (1e-2, 1] returned. */
static inline double tm_random_dir(unsigned long long *seed, double u[3])
{
    double n2;
    do {
        n2 = 0.0;
        for (int a = 0; a < 3; a++) {
            u[a] = test_rng_uniform(seed, -1.0, 1.0);
            n2 += u[a] * u[a];
        }
    } while (!(n2 > 1e-2 && n2 <= 1.0));
    return n2;
}

/* A ray towards p from about dist away, in a random direction: the origin
 * rounded to floats, the direction p - origin (so the ray passes p within
 * about dist 2^-24). */
static inline ph_ray tm_far_ray_to(const float p[3], double dist, unsigned long long *seed)
{
    double u[3];
    const double s = dist / sqrt(tm_random_dir(seed, u));
    ph_ray r = { { (float)(p[0] - s * u[0]), (float)(p[1] - s * u[1]), (float)(p[2] - s * u[2]) },
                 0.0f, { 0.0f, 0.0f, 0.0f }, INFINITY };
    r.dir.x = (float)((double)p[0] - r.org.x);
    r.dir.y = (float)((double)p[1] - r.org.y);
    r.dir.z = (float)((double)p[2] - r.org.z);
    return r;
}

/* ----------------------------------------------------------- brute force */

/* The scene's answer computed over every face of every mesh, in order. */
typedef struct bf_scene {
    const tm_mesh *const *meshes;
    size_t count;
    ph_fill_rule rule;
} bf_scene;

static inline bool bf_ray_ok(const ph_ray *r, ph_rs_ray *rs)
{
    if (!isfinite(r->org.x) || !isfinite(r->org.y) || !isfinite(r->org.z) || isnan(r->tmin) ||
        isnan(r->tmax) || !(r->tmin <= r->tmax))
        return false;
    return ph__rs_setup(r, rs);
}

static inline int bf_hit_cmp(const void *pa, const void *pb)
{
    const ph_hit *a = pa, *b = pb;
    if (a->t != b->t) return a->t < b->t ? -1 : 1;
    if (a->mesh_id != b->mesh_id) return a->mesh_id < b->mesh_id ? -1 : 1;
    return a->face_id < b->face_id ? -1 : a->face_id > b->face_id;
}

/* All hits, sorted as the scene sorts them; returns the count. hits gets at
 * most capacity of them (t, mesh, face, weights, fan triangle and winding). */
static inline size_t bf_all(const bf_scene *s, const ph_ray *r, ph_hit *hits, size_t capacity)
{
    ph_rs_ray rs;
    if (!bf_ray_ok(r, &rs))
        return 0;
    size_t n = 0;
    for (size_t mi = 0; mi < s->count; mi++) {
        const tm_mesh *m = s->meshes[mi];
        for (size_t f = 0; f < m->nf; f++) {
            const uint32_t *idx = m->idx + m->off[f];
            const size_t deg = m->off[f + 1] - m->off[f];
            if (ph__polygon_has_zero_area_indexed(m->pos, idx, deg, NULL))
                continue;
            ph_ray_space_hit h;
            if (!ph__rs_polygon(&rs, m->pos, idx, deg, s->rule, &h))
                continue;
            if (n < capacity) {
                memset(&hits[n], 0, sizeof hits[n]);
                hits[n].t = h.t;
                hits[n].mesh_id = (uint32_t)mi;
                hits[n].face_id = (uint32_t)f;
                hits[n].u = h.u;
                hits[n].v = h.v;
                hits[n].fan = (uint16_t)h.fan;
                hits[n].winding = (int8_t)h.winding;
            }
            n++;
        }
    }
    qsort(hits, n < capacity ? n : capacity, sizeof *hits, bf_hit_cmp);
    return n;
}

/* The points that rays from inside a closed mesh aim at exactly, where
 * kernels go wrong: every vertex, then every edge's midpoint (once per face
 * corner, so shared edges twice). Returns their number; *out (3 floats a
 * point) is the caller's to free. */
static inline size_t tm_exact_targets(const tm_mesh *m, float **out)
{
    float *t = malloc((m->nv + m->nc + 1) * 3 * sizeof *t);
    if (!t) {
        fprintf(stderr, "tm_exact_targets: out of memory\n");
        exit(1);
    }
    size_t n = 0;
    for (size_t v = 0; v < m->nv; v++, n++)
        memcpy(t + 3 * n, m->pos + 3 * v, 3 * sizeof *t);
    for (size_t f = 0; f < m->nf; f++) {
        const uint32_t b = m->off[f], d = m->off[f + 1] - b;
        for (uint32_t c = 0; c < d; c++, n++) {
            const float *p = m->pos + 3 * (size_t)m->idx[b + c];
            const float *q = m->pos + 3 * (size_t)m->idx[b + (c + 1) % d];
            for (int a = 0; a < 3; a++)
                t[3 * n + a] = 0.5f * (p[a] + q[a]);
        }
    }
    *out = t;
    return n;
}

/* A random ray: from a sphere of radius `far` towards a point of the box
 * [-1.2, 1.2]^3, or (every third) from a point in the box in a random
 * direction; some with finite tmax or positive tmin. */
static inline ph_ray tm_random_ray(unsigned long long *s, float far)
{
    ph_ray r;
    ph_vec3 o, t;
    const int kind = (int)(test_rng_next(s) % 6);
    if (kind < 3) {
        double z = test_rng_uniform(s, -1, 1), a = test_rng_uniform(s, 0, 6.283185307179586);
        double q = sqrt(1 - z * z);
        o = ph_vec3_make((float)(far * q * cos(a)), (float)(far * q * sin(a)), (float)(far * z));
    } else {
        o = ph_vec3_make((float)test_rng_uniform(s, -1.2, 1.2), (float)test_rng_uniform(s, -1.2, 1.2),
                         (float)test_rng_uniform(s, -1.2, 1.2));
    }
    t = ph_vec3_make((float)test_rng_uniform(s, -1.2, 1.2), (float)test_rng_uniform(s, -1.2, 1.2),
                     (float)test_rng_uniform(s, -1.2, 1.2));
    r.org = o;
    r.dir = ph_vec3_sub(t, o);
    r.tmin = kind == 4 ? 0.3f : 0.0f;
    r.tmax = kind == 5 ? 0.7f : INFINITY;
    return r;
}

#endif /* PH_TEST_SCENE_MESHES_H */
