/*
 * mesh_analysis.c - a mesh's report: face degrees, per-face defects through
 * ph_polygon_analyze, and edge topology from one pass over the directed edges
 * into an open-addressing hash table keyed by the undirected edge (linear
 * probing; Knuth, TAOCP vol. 3, 6.4). An edge is manifold and consistently
 * oriented iff it is used exactly once in each direction (the half-edge view of
 * an oriented 2-manifold; Botsch et al., "Polygon Mesh Processing", 2010, 2.2).
 */
#include "polyhit/analysis.h"
#include "polyhit/geom.h"

#include "core/internal.h"

#include <math.h>
#include <string.h>

#define PH_EDGE_TABLE_LOAD 2 /* table slots per directed edge: load factor <= 1/2 */

typedef struct edge_slot {
    uint64_t key;     /* (min << 32 | max) + 1; 0 marks an empty slot */
    uint32_t forward; /* uses as min -> max */
    uint32_t backward;/* uses as max -> min */
} edge_slot;

static uint64_t mix64(uint64_t z)
{
    /* splitmix64's finaliser (Steele, Lea & Flood, OOPSLA 2014): a cheap, well-mixed hash. */
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static void count_edge(edge_slot *table, size_t mask, uint32_t a, uint32_t b, size_t *distinct)
{
    const uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
    const uint64_t key = (((uint64_t)lo << 32) | hi) + 1;
    size_t i = (size_t)mix64(key) & mask;
    while (table[i].key && table[i].key != key)
        i = (i + 1) & mask;
    if (!table[i].key) {
        table[i].key = key;
        (*distinct)++;
    }
    if (a < b)
        table[i].forward++;
    else
        table[i].backward++;
}

ph_status ph_mesh_analyze(const ph_mesh *mesh, float planarity_tolerance, ph_mesh_report *report,
                          ph_error *err)
{
    if (!mesh || !report)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_mesh_analyze: NULL argument");
    memset(report, 0, sizeof *report);
    for (int k = 0; k < 7; k++)
        report->first_defect_face[k] = SIZE_MAX;
    report->bounds.lo = ph_vec3_make(INFINITY, INFINITY, INFINITY);
    report->bounds.hi = ph_vec3_make(-INFINITY, -INFINITY, -INFINITY);
    report->vertex_count = mesh->vertex_count;
    report->face_count = mesh->face_count;
    report->corner_count = mesh->corner_count;
    report->has_normals = mesh->normals != NULL;
    report->has_uvs = mesh->uvs != NULL;
    report->has_vertex_colors = mesh->vertex_colors != NULL;
    report->has_face_colors = mesh->face_colors != NULL;
    report->material_count = mesh->material_count;
    report->group_count = mesh->group_count;
    if (mesh->face_count && (!mesh->face_offsets || !mesh->corner_vertex || !mesh->positions))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "mesh has faces but no face arrays");

    const ph_allocator *alloc = &mesh->allocator;
    /* Index checks first, so that nothing below reads out of range. */
    size_t max_degree = 0;
    for (size_t f = 0; f < mesh->face_count; f++) {
        const uint32_t b = mesh->face_offsets[f], e = mesh->face_offsets[f + 1];
        if (e < b || e > mesh->corner_count)
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                 "face %zu: corner range %u..%u is not within 0..%zu", f, b, e,
                                 mesh->corner_count);
        if (e - b > max_degree)
            max_degree = e - b;
    }
    for (size_t c = 0; c < mesh->corner_count; c++)
        if (mesh->corner_vertex[c] >= mesh->vertex_count)
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                 "corner %zu: vertex index %u out of range (%zu vertices)", c,
                                 mesh->corner_vertex[c], mesh->vertex_count);
    report->max_degree = max_degree;

    size_t slots = 16;
    while (slots < mesh->corner_count * PH_EDGE_TABLE_LOAD) {
        if (slots > SIZE_MAX / 4)
            return ph__error_set(err, PH_ERROR_LIMIT, "too many edges to analyse");
        slots *= 2;
    }
    edge_slot *table = ph__calloc_array(alloc, slots, sizeof *table);
    ph_vec3 *scratch = ph__alloc_array(alloc, max_degree ? max_degree : 1, sizeof *scratch);
    uint8_t *used = ph__calloc_array(alloc, mesh->vertex_count ? mesh->vertex_count : 1, 1);
    if (!table || !scratch || !used) {
        ph__free(alloc, table, slots * sizeof *table);
        ph__free(alloc, scratch, (max_degree ? max_degree : 1) * sizeof *scratch);
        ph__free(alloc, used, mesh->vertex_count ? mesh->vertex_count : 1);
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory analysing %zu faces",
                             mesh->face_count);
    }

    const float *pos = mesh->positions;
    for (size_t f = 0; f < mesh->face_count; f++) {
        const uint32_t b = mesh->face_offsets[f];
        const size_t n = mesh->face_offsets[f + 1] - b;
        report->faces_by_degree[n < PH_REPORT_MAX_DEGREE ? n : PH_REPORT_MAX_DEGREE - 1]++;
        for (size_t i = 0; i < n; i++) {
            const uint32_t vi = mesh->corner_vertex[b + i];
            used[vi] = 1;
            scratch[i] = ph_vec3_make(pos[3 * (size_t)vi], pos[3 * (size_t)vi + 1], pos[3 * (size_t)vi + 2]);
            count_edge(table, slots - 1, vi, mesh->corner_vertex[b + (i + 1) % n], &report->edge_count);
        }
        ph_polygon_info info;
        const uint32_t defects = ph_polygon_analyze(scratch, n, planarity_tolerance, &info);
        for (int k = 0; k < 7; k++) {
            if (defects & (1u << k)) {
                report->defect_faces[k]++;
                if (report->first_defect_face[k] == SIZE_MAX)
                    report->first_defect_face[k] = f;
            }
        }
        if (defects & PH_DEFECTS_REJECTED)
            report->rejected_faces++;
        else if (!info.convex)
            report->nonconvex_faces++;
    }
    for (size_t s = 0; s < slots; s++) {
        if (!table[s].key)
            continue;
        const uint32_t total = table[s].forward + table[s].backward;
        if (total == 1)
            report->open_edges++;
        else if (total > 2)
            report->nonmanifold_edges++;
        else if (table[s].forward != 1)
            report->misoriented_edges++;
    }
    for (size_t v = 0; v < mesh->vertex_count; v++) {
        const float *p = pos + 3 * v;
        const ph_vec3 q = ph_vec3_make(p[0], p[1], p[2]);
        if (!ph_vec3_is_finite(q)) {
            report->nonfinite_vertices++;
            continue;
        }
        if (!used[v]) {
            report->unused_vertices++;
            continue;
        }
        report->bounds.lo = ph_vec3_make(fminf(report->bounds.lo.x, q.x), fminf(report->bounds.lo.y, q.y),
                                         fminf(report->bounds.lo.z, q.z));
        report->bounds.hi = ph_vec3_make(fmaxf(report->bounds.hi.x, q.x), fmaxf(report->bounds.hi.y, q.y),
                                         fmaxf(report->bounds.hi.z, q.z));
    }
    report->closed = mesh->face_count > 0 && report->open_edges == 0 &&
                     report->nonmanifold_edges == 0 && report->misoriented_edges == 0;
    ph__free(alloc, table, slots * sizeof *table);
    ph__free(alloc, scratch, (max_degree ? max_degree : 1) * sizeof *scratch);
    ph__free(alloc, used, mesh->vertex_count ? mesh->vertex_count : 1);
    return PH_OK;
}
