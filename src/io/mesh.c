/*
 * mesh.c - the format-independent part of mesh loading: telling a format from
 * its magic bytes and name (the signatures as each format's own description
 * gives them: Bourke's PLY and OFF pages, the 3D Systems STL specification),
 * dispatch, reading files with material libraries resolved next to the OBJ,
 * destruction, and the consistency check for meshes filled by hand.
 */
#include "io/internal.h"
#include "io/file.h"

#include <string.h>

#define PH__STL_HEADER 84u   /* 80-byte header + uint32 triangle count */
#define PH__STL_TRIANGLE 50u /* 12 floats + uint16 attribute */

void ph_mesh_destroy(ph_mesh *mesh)
{
    if (!mesh)
        return;
    const ph_allocator *a = &mesh->allocator;
    const size_t f = sizeof(float), u = sizeof(uint32_t);
    ph__free(a, mesh->positions, 3 * f * mesh->vertex_count);
    ph__free(a, mesh->vertex_colors, 3 * f * mesh->vertex_count);
    ph__free(a, mesh->face_offsets, u * (mesh->face_count + 1));
    ph__free(a, mesh->corner_vertex, u * mesh->corner_count);
    ph__free(a, mesh->normals, 3 * f * mesh->normal_count);
    ph__free(a, mesh->corner_normal, u * mesh->corner_count);
    ph__free(a, mesh->uvs, 2 * f * mesh->uv_count);
    ph__free(a, mesh->corner_uv, u * mesh->corner_count);
    ph__free(a, mesh->face_colors, 3 * f * mesh->face_count);
    ph__free(a, mesh->materials, sizeof(ph_material) * mesh->material_count);
    ph__free(a, mesh->face_material, u * mesh->face_count);
    if (mesh->group_names) {
        for (size_t i = 0; i < mesh->group_count; i++)
            if (mesh->group_names[i])
                ph__free(a, mesh->group_names[i], strlen(mesh->group_names[i]) + 1);
        ph__free(a, mesh->group_names, sizeof(char *) * mesh->group_count);
    }
    ph__free(a, mesh->face_group, u * mesh->face_count);
    memset(mesh, 0, sizeof *mesh);
}

static ph_status check_indices(const uint32_t *idx, size_t n, size_t limit, bool none_ok,
                               const char *what, ph_error *err)
{
    for (size_t i = 0; i < n; i++) {
        if (idx[i] == PH_INDEX_NONE && none_ok)
            continue;
        if (idx[i] >= limit)
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                 "%s %zu: index %u out of range (%zu)", what, i, idx[i], limit);
    }
    return PH_OK;
}

ph_status ph_mesh_validate(const ph_mesh *m, ph_error *err)
{
    if (!m)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "mesh is NULL");
    if (m->vertex_count > PH__MESH_MAX_COUNT || m->face_count > PH__MESH_MAX_COUNT ||
        m->corner_count > PH__MESH_MAX_COUNT || m->normal_count > PH__MESH_MAX_COUNT ||
        m->uv_count > PH__MESH_MAX_COUNT || m->material_count > PH__MESH_MAX_COUNT ||
        m->group_count > PH__MESH_MAX_COUNT)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "a count exceeds %zu",
                             PH__MESH_MAX_COUNT);
    if (m->vertex_count && !m->positions)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "positions is NULL");
    if (!m->face_offsets)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "face_offsets is NULL");
    if (m->corner_count && !m->corner_vertex)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "corner_vertex is NULL");
    if (m->face_offsets[0] != 0)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "face_offsets[0] is %u, not 0",
                             m->face_offsets[0]);
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t b = m->face_offsets[f], e = m->face_offsets[f + 1];
        if (e < b || e - b < 3)
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                 "face %zu: offsets %u to %u (at least 3 corners needed)", f, b,
                                 e);
        if (e - b > PH_MESH_MAX_FACE_DEGREE)
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                 "face %zu has %u corners (at most %u)", f, e - b,
                                 PH_MESH_MAX_FACE_DEGREE);
    }
    if (m->face_offsets[m->face_count] != m->corner_count)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "face_offsets[%zu] is %u, but corner_count is %zu", m->face_count,
                             m->face_offsets[m->face_count], m->corner_count);
    for (size_t f = 0; f < m->face_count; f++)
        for (uint32_t c = m->face_offsets[f]; c < m->face_offsets[f + 1]; c++)
            if (m->corner_vertex[c] >= m->vertex_count)
                return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                                     "corner %u (face %zu): vertex index %u out of range "
                                     "(%zu vertices)",
                                     c, f, m->corner_vertex[c], m->vertex_count);
    ph_status st;
    if (m->normal_count && !m->normals)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "normals is NULL");
    if (m->corner_normal) {
        if ((st = check_indices(m->corner_normal, m->corner_count, m->normal_count, true,
                                "corner_normal", err)) != PH_OK)
            return st;
    } else if (m->normals && m->normal_count != m->vertex_count) {
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "per-vertex normals: %zu normals for %zu vertices", m->normal_count,
                             m->vertex_count);
    }
    if (m->uv_count && !m->uvs)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "uvs is NULL");
    if (m->corner_uv) {
        if ((st = check_indices(m->corner_uv, m->corner_count, m->uv_count, true, "corner_uv",
                                err)) != PH_OK)
            return st;
    } else if (m->uvs && m->uv_count != m->vertex_count) {
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "per-vertex uvs: %zu uvs for %zu vertices", m->uv_count,
                             m->vertex_count);
    }
    if (m->material_count && !m->materials)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "materials is NULL");
    if (m->face_material && (st = check_indices(m->face_material, m->face_count,
                                                m->material_count, true, "face_material",
                                                err)) != PH_OK)
        return st;
    if (m->group_count && !m->group_names)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "group_names is NULL");
    for (size_t g = 0; g < m->group_count; g++)
        if (!m->group_names[g])
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "group_names[%zu] is NULL", g);
    if (m->face_group && (st = check_indices(m->face_group, m->face_count, m->group_count, true,
                                             "face_group", err)) != PH_OK)
        return st;
    return PH_OK;
}

/* ---------------------------------------------------------------- detection */

static bool ext_is(const char *name, const char *ext)
{
    const size_t n = strlen(name), e = strlen(ext);
    return n > e && ph__token_is_nocase(name + n - e, e, ext);
}

static ph_mesh_format format_from_name(const char *name)
{
    if (!name)
        return PH_MESH_FORMAT_AUTO;
    if (ext_is(name, ".obj"))
        return PH_MESH_FORMAT_OBJ;
    if (ext_is(name, ".off"))
        return PH_MESH_FORMAT_OFF;
    if (ext_is(name, ".ply"))
        return PH_MESH_FORMAT_PLY;
    if (ext_is(name, ".stl"))
        return PH_MESH_FORMAT_STL;
    return PH_MESH_FORMAT_AUTO;
}

static bool is_off_keyword(const char *t, size_t n)
{
    /* [ST][C][N][4][n]OFF, as Geomview's OFF page orders the prefixes. */
    size_t i = 0;
    if (n - i >= 2 && t[i] == 'S' && t[i + 1] == 'T')
        i += 2;
    if (i < n && t[i] == 'C')
        i++;
    if (i < n && t[i] == 'N')
        i++;
    if (i < n && t[i] == '4')
        i++;
    if (i < n && t[i] == 'n')
        i++;
    return n - i == 3 && memcmp(t + i, "OFF", 3) == 0;
}

static ph_mesh_format format_from_content(const char *p, size_t size)
{
    if (size >= 4 && memcmp(p, "ply", 3) == 0 && (p[3] == '\n' || p[3] == '\r'))
        return PH_MESH_FORMAT_PLY;
    if (size >= PH__STL_HEADER) {
        const unsigned char *c = (const unsigned char *)p + 80;
        const uint64_t n = (uint64_t)c[0] | (uint64_t)c[1] << 8 | (uint64_t)c[2] << 16 |
                           (uint64_t)c[3] << 24;
        if (PH__STL_HEADER + PH__STL_TRIANGLE * n == (uint64_t)size)
            return PH_MESH_FORMAT_STL;
    }
    ph__source src = { "", NULL, 1, 0 };
    ph__text t = { p, p + size, &src, '#', false };
    const char *tok;
    size_t len;
    if (!ph__text_token_any(&t, &tok, &len))
        return PH_MESH_FORMAT_AUTO;
    if (is_off_keyword(tok, len))
        return PH_MESH_FORMAT_OFF;
    if (ph__token_is_nocase(tok, len, "solid"))
        return PH_MESH_FORMAT_STL;
    static const char *const obj_words[] = { "v", "vt", "vn", "f", "o", "g", "s", "mtllib",
                                             "usemtl" };
    for (size_t i = 0; i < sizeof obj_words / sizeof obj_words[0]; i++)
        if (ph__token_is(tok, len, obj_words[i]))
            return PH_MESH_FORMAT_OBJ;
    return PH_MESH_FORMAT_AUTO;
}

ph_mesh_format ph_mesh_detect_format(const void *data, size_t size, const char *name_hint)
{
    ph_mesh_format f = data ? format_from_content(data, size) : PH_MESH_FORMAT_AUTO;
    return f != PH_MESH_FORMAT_AUTO ? f : format_from_name(name_hint);
}

static ph_status load_as(ph_mesh_format f, const void *data, size_t size,
                         const ph_mesh_load_options *opt, ph_mesh *out, ph_error *err)
{
    switch (f) {
    case PH_MESH_FORMAT_OBJ: return ph_mesh_load_obj_memory(data, size, opt, out, err);
    case PH_MESH_FORMAT_OFF: return ph_mesh_load_off_memory(data, size, opt, out, err);
    case PH_MESH_FORMAT_PLY: return ph_mesh_load_ply_memory(data, size, opt, out, err);
    case PH_MESH_FORMAT_STL: return ph_mesh_load_stl_memory(data, size, opt, out, err);
    case PH_MESH_FORMAT_AUTO: break;
    }
    if (out)
        memset(out, 0, sizeof *out);
    return ph__error_at(err, PH_ERROR_UNSUPPORTED, opt && opt->file_name ? opt->file_name : "", 0, 0, PH__NO_OFFSET,
                       "cannot tell the mesh format (expected OBJ, OFF, PLY or STL)");
}

ph_status ph_mesh_load_memory(const void *data, size_t size, const ph_mesh_load_options *opt,
                              ph_mesh *out, ph_error *err)
{
    ph_mesh_format f = opt ? opt->format : PH_MESH_FORMAT_AUTO;
    if (f == PH_MESH_FORMAT_AUTO)
        f = ph_mesh_detect_format(data, size, opt ? opt->file_name : NULL);
    return load_as(f, data, size, opt, out, err);
}

/* ------------------------------------------------------------------- files */

typedef struct file_resolver {
    const char   *dir;     /* the OBJ's directory, with its trailing separator */
    size_t        dir_len;
    ph_allocator  alloc;
    bool          out_of_memory; /* a library was lost to a failed allocation */
} file_resolver;

static const void *resolve_file(void *user, const char *name, size_t *size)
{
    file_resolver *r = user;
    const size_t n = strlen(name);
    const bool absolute = name[0] == '/' || name[0] == '\\' || (n > 1 && name[1] == ':');
    const size_t prefix = absolute ? 0 : r->dir_len;
    size_t bytes;
    if (!ph__add_size(prefix, n, &bytes) || !ph__add_size(bytes, 1, &bytes))
        return NULL;
    char *path = ph__alloc(&r->alloc, bytes);
    if (!path) {
        r->out_of_memory = true;
        return NULL;
    }
    memcpy(path, r->dir, prefix);
    memcpy(path + prefix, name, n + 1);
    char *data = NULL;
    *size = 0;
    /* A library that cannot be read is treated as missing: many OBJ files name
     * libraries that were never shipped with them. */
    ph_status st = ph__file_read_all(path, &r->alloc, 0, &data, size, NULL);
    ph__free(&r->alloc, path, bytes);
    if (st == PH_ERROR_OUT_OF_MEMORY)
        r->out_of_memory = true;
    if (st != PH_OK)
        return NULL;
    return data; /* never NULL on success: an empty library is a 1-byte block */
}

static void release_file(void *user, const void *data, size_t size)
{
    file_resolver *r = user;
    ph__free(&r->alloc, (void *)(uintptr_t)data, size + 1);
}

ph_status ph_mesh_load_file(const char *path, const ph_mesh_load_options *opt, ph_mesh *out,
                            ph_error *err)
{
    if (out)
        memset(out, 0, sizeof *out);
    if (!path || !out)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "%s is NULL", path ? "out" : "path");
    ph_mesh_load_options o;
    if (opt)
        o = *opt;
    else
        memset(&o, 0, sizeof o);
    if ((o.allocator.alloc_fn != NULL) != (o.allocator.free_fn != NULL) ||
        (o.allocator.realloc_fn && !o.allocator.free_fn))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "allocator: alloc_fn and free_fn must be set together");
    char *data;
    size_t size;
    ph_status st = ph__file_read_all(path, &o.allocator, 0, &data, &size, err);
    if (st != PH_OK)
        return st;
    o.file_name = path;
    ph_mesh_format f = o.format;
    if (f == PH_MESH_FORMAT_AUTO)
        f = format_from_name(path);
    if (f == PH_MESH_FORMAT_AUTO && data)
        f = format_from_content(data, size);
    file_resolver r;
    memset(&r, 0, sizeof r);
    if (f == PH_MESH_FORMAT_OBJ && !o.mtl_resolve) {
        const char *slash = strrchr(path, '/');
        const char *back = strrchr(path, '\\');
        if (back && (!slash || back > slash))
            slash = back;
        r.dir = path;
        r.dir_len = slash ? (size_t)(slash - path) + 1 : 0;
        r.alloc = o.allocator;
        r.out_of_memory = false;
        o.mtl_resolve = resolve_file;
        o.mtl_release = release_file;
        o.mtl_user = &r;
    }
    st = load_as(f, data, size, &o, out, err);
    ph__free(&o.allocator, data, size + 1);
    if (st == PH_OK && o.mtl_resolve == resolve_file && r.out_of_memory) {
        /* A missing library is fine, one lost to memory is not: the colours
         * would silently differ. */
        ph_mesh_destroy(out);
        return ph__error_at(err, PH_ERROR_OUT_OF_MEMORY, path, 0, 0, PH__NO_OFFSET,
                           "out of memory reading a material library");
    }
    return st;
}
