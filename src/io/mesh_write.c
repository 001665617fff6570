/*
 * mesh_write.c - writing a mesh as ASCII OFF (the Geomview object file format:
 * "OFF", then "vertices faces edges", the vertices, and one "n i0 i1 ..." line a
 * face).
 */
#include "polyhit/mesh_ops.h"

#include "core/internal.h"
#include "io/file.h"

ph_status ph_mesh_write_off(const char *path, const ph_mesh *mesh, ph_error *err)
{
    if (!mesh)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_mesh_write_off: NULL mesh");
    ph_status st = ph_mesh_validate(mesh, err);
    if (st != PH_OK)
        return st;
    ph_atomic_file af;
    st = ph__atomic_open(&af, path, err);
    if (st != PH_OK)
        return st;
    FILE *f = af.f;
    fprintf(f, "OFF\n%zu %zu 0\n", mesh->vertex_count, mesh->face_count);
    for (size_t i = 0; i < mesh->vertex_count; i++) {
        const float *p = mesh->positions + 3 * i;
        fprintf(f, "%.9g %.9g %.9g\n", (double)p[0], (double)p[1], (double)p[2]);
    }
    for (size_t fi = 0; fi < mesh->face_count; fi++) {
        const uint32_t b = mesh->face_offsets[fi], e = mesh->face_offsets[fi + 1];
        fprintf(f, "%u", (unsigned)(e - b));
        for (uint32_t c = b; c < e; c++)
            fprintf(f, " %u", (unsigned)mesh->corner_vertex[c]);
        fputc('\n', f);
    }
    return ph__atomic_commit(&af, err);
}
