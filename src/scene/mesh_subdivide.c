/*
 * mesh_subdivide.c - midpoint subdivision (the topological step of Loop's
 * scheme for triangles and of Catmull & Clark's for other faces, without their
 * smoothing: C. Loop, "Smooth Subdivision Surfaces Based on Triangles", 1987;
 * E. Catmull & J. Clark, CAD 10(6), 1978), used to make large benchmark meshes
 * whose surface is exactly the original one.
 */
#include "polyhit/mesh_ops.h"

#include "core/internal.h"
#include "scene/edge_map.h"

#include <string.h>

#define PH_INDEX_LIMIT 0xFFFFFFFEull /* largest count an index array may address */

/* One level. Vertices: old, then one per edge, then one per face of degree >= 4. */
static ph_status subdivide_once(const ph_mesh *in, ph_mesh *out, ph_error *err)
{
    const ph_allocator *a = &in->allocator;
    memset(out, 0, sizeof *out);
    out->allocator = in->allocator;
    ph_edge_map edges;
    ph_status st = ph__edge_map_init(&edges, in->corner_count, a, err);
    if (st != PH_OK)
        return st;
    /* Count the result first, so every array is allocated once, exactly.
     * Edge midpoints are numbered in order of first use, after the old
     * vertices; face centres come after all midpoints. */
    uint64_t centres = 0, nf = 0, nc = 0;
    for (size_t f = 0; f < in->face_count; f++) {
        const uint32_t b = in->face_offsets[f], n = in->face_offsets[f + 1] - b;
        for (uint32_t i = 0; i < n; i++) {
            bool fresh;
            ph_edge_slot *s = ph__edge_map_use(&edges, in->corner_vertex[b + i],
                                               in->corner_vertex[b + (i + 1) % n], &fresh);
            if (fresh) /* past the index limit the result is refused below */
                s->value = (uint32_t)(in->vertex_count + edges.count - 1);
        }
        if (n == 3) {
            nf += 4;
            nc += 12;
        } else if (n >= 4) {
            centres++;
            nf += n;
            nc += 4ull * n;
        }
    }
    const uint64_t nv = (uint64_t)in->vertex_count + edges.count + centres;
    if (nv > PH_INDEX_LIMIT || nf > PH_INDEX_LIMIT || nc > PH_INDEX_LIMIT) {
        ph__edge_map_free(&edges);
        return ph__error_set(err, PH_ERROR_LIMIT,
                             "subdivision would make %llu vertices, %llu faces, %llu corners (limit %llu)",
                             (unsigned long long)nv, (unsigned long long)nf, (unsigned long long)nc,
                             PH_INDEX_LIMIT);
    }
    out->vertex_count = (size_t)nv;
    out->face_count = (size_t)nf;
    out->corner_count = (size_t)nc;
    out->positions = ph__alloc_array(a, out->vertex_count, 3 * sizeof(float));
    out->face_offsets = ph__alloc_array(a, out->face_count + 1, sizeof(uint32_t));
    out->corner_vertex = ph__alloc_array(a, out->corner_count, sizeof(uint32_t));
    if (!out->positions || !out->face_offsets || !out->corner_vertex) {
        ph__edge_map_free(&edges);
        ph_mesh_destroy(out);
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory subdividing to %zu faces",
                             (size_t)nf);
    }
    if (in->vertex_count) /* an empty mesh has NULL positions, which memcpy must not see */
        memcpy(out->positions, in->positions, in->vertex_count * 3 * sizeof(float));
    float *pos = out->positions;
    /* Edge midpoints. */
    for (size_t s = 0; s <= edges.mask; s++) {
        const ph_edge_slot *e = &edges.slots[s];
        if (!e->key)
            continue;
        const uint64_t k = e->key - 1;
        const float *p = in->positions + 3 * (size_t)(k >> 32);
        const float *q = in->positions + 3 * (size_t)(k & 0xFFFFFFFFu);
        float *m = pos + 3 * (size_t)e->value;
        for (int c = 0; c < 3; c++)
            m[c] = 0.5f * (p[c] + q[c]);
    }
    size_t vnext = in->vertex_count + edges.count, fo = 0, co = 0;
    out->face_offsets[0] = 0;
    uint32_t *cv = out->corner_vertex;
    for (size_t f = 0; f < in->face_count; f++) {
        const uint32_t b = in->face_offsets[f], n = in->face_offsets[f + 1] - b;
        if (n < 3)
            continue; /* faces without area contribute nothing */
        const uint32_t *v = in->corner_vertex + b;
#define MID(i) (ph__edge_map_use(&edges, v[(i) % n], v[((i) + 1) % n], NULL)->value)
        if (n == 3) {
            const uint32_t m0 = MID(0), m1 = MID(1), m2 = MID(2);
            const uint32_t tris[4][3] = { { v[0], m0, m2 }, { m0, v[1], m1 }, { m2, m1, v[2] }, { m0, m1, m2 } };
            for (int t = 0; t < 4; t++) {
                memcpy(cv + co, tris[t], sizeof tris[t]);
                co += 3;
                out->face_offsets[++fo] = (uint32_t)co;
            }
        } else {
            const uint32_t centre = (uint32_t)vnext++;
            double c[3] = { 0, 0, 0 };
            for (uint32_t i = 0; i < n; i++)
                for (int k = 0; k < 3; k++)
                    c[k] += in->positions[3 * (size_t)v[i] + (size_t)k];
            for (int k = 0; k < 3; k++)
                pos[3 * (size_t)centre + (size_t)k] = (float)(c[k] / n);
            for (uint32_t i = 0; i < n; i++) {
                const uint32_t q[4] = { v[i], MID(i), centre, MID(i + n - 1) };
                memcpy(cv + co, q, sizeof q);
                co += 4;
                out->face_offsets[++fo] = (uint32_t)co;
            }
        }
#undef MID
    }
    ph__edge_map_free(&edges);
    (void)fo; /* fo == out->face_count and co == out->corner_count by the count above */
    return PH_OK;
}

ph_status ph_mesh_subdivide_midpoint(const ph_mesh *mesh, unsigned levels, ph_mesh *out,
                                     ph_error *err)
{
    if (!mesh || !out)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_mesh_subdivide_midpoint: NULL argument");
    memset(out, 0, sizeof *out);
    if (levels == 0)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "levels must be at least 1");
    ph_status st = ph_mesh_validate(mesh, err);
    if (st != PH_OK)
        return st;
    ph_mesh cur;
    st = subdivide_once(mesh, &cur, err);
    for (unsigned l = 1; st == PH_OK && l < levels; l++) {
        ph_mesh next;
        st = subdivide_once(&cur, &next, err);
        ph_mesh_destroy(&cur);
        cur = next;
    }
    if (st != PH_OK)
        return st;
    *out = cur;
    return PH_OK;
}
