/*
 * mesh_analysis.c - a mesh's report: face degrees, per-face defects through
 * ph_polygon_analyze, and edge topology from one pass over the directed edges
 * into a hash table keyed by the undirected edge (scene/edge_map.c). An edge
 * is manifold and consistently oriented iff it is used exactly once in each
 * direction (the half-edge view of an oriented 2-manifold; Botsch et al.,
 * "Polygon Mesh Processing", 2010, 2.2).
 */
#include "polyhit/analysis.h"
#include "polyhit/geom.h"

#include "core/internal.h"
#include "scene/edge_map.h"

#include <math.h>
#include <string.h>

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

    ph_edge_map edges;
    ph_status st = ph__edge_map_init(&edges, mesh->corner_count, alloc, err);
    if (st != PH_OK)
        return st;
    const size_t scratch_n = max_degree ? max_degree : 1, used_n = mesh->vertex_count ? mesh->vertex_count : 1;
    ph_vec3 *scratch = ph__alloc_array(alloc, scratch_n, sizeof *scratch);
    uint8_t *used = ph__calloc_array(alloc, used_n, 1);
    if (!scratch || !used) {
        ph__edge_map_free(&edges);
        ph__free(alloc, scratch, scratch_n * sizeof *scratch);
        ph__free(alloc, used, used_n);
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
            ph__edge_map_use(&edges, vi, mesh->corner_vertex[b + (i + 1) % n], NULL);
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
    report->edge_count = edges.count;
    for (size_t s = 0; s <= edges.mask; s++) {
        const ph_edge_slot *e = &edges.slots[s];
        if (!e->key)
            continue;
        const uint32_t total = e->forward + e->backward;
        if (total == 1)
            report->open_edges++;
        else if (total > 2)
            report->nonmanifold_edges++;
        else if (e->forward != 1)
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
    ph__edge_map_free(&edges);
    ph__free(alloc, scratch, scratch_n * sizeof *scratch);
    ph__free(alloc, used, used_n);
    return PH_OK;
}
