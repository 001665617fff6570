/*
 * builder.c - the mesh builder the loaders share: amortised-doubling growing
 * arrays (Cormen et al., "Introduction to Algorithms", 3rd ed., 17.4 dynamic
 * tables), an open-addressing hash map with linear probing (Knuth, TAOCP vol. 3,
 * 6.4, algorithm L) for material and group names and for welding STL vertices,
 * and the bookkeeping that turns a stream of vertices, corners and faces into a
 * ph_mesh whose arrays are exactly as large as their counts say.
 */
#include "io/internal.h"

#include <string.h>

#define PH__ARRAY_MIN_CAPACITY 16 /* first allocation, in elements */
#define PH__MAP_MIN_CAPACITY 64   /* first table size, a power of two */
#define PH__MAP_MAX_LOAD_NUM 7    /* grow when count + 1 > capacity * 7/10 */
#define PH__MAP_MAX_LOAD_DEN 10

/* ------------------------------------------------------------------ arrays */

bool ph__array_reserve(const ph_allocator *a, ph__array *arr, size_t elem, size_t capacity)
{
    if (capacity <= arr->capacity)
        return true;
    size_t bytes;
    if (!ph__mul_size(capacity, elem, &bytes))
        return false;
    void *p = ph__realloc(a, arr->data, arr->capacity * elem, bytes);
    if (!p)
        return false;
    arr->data = p;
    arr->capacity = capacity;
    return true;
}

void *ph__array_grow(const ph_allocator *a, ph__array *arr, size_t elem, size_t n)
{
    size_t need;
    if (!ph__add_size(arr->count, n, &need))
        return NULL;
    if (need > arr->capacity) {
        size_t cap = arr->capacity < PH__ARRAY_MIN_CAPACITY ? PH__ARRAY_MIN_CAPACITY
                                                            : arr->capacity;
        while (cap < need) {
            if (cap > SIZE_MAX / 2) {
                cap = need;
                break;
            }
            cap *= 2;
        }
        if (!ph__array_reserve(a, arr, elem, cap))
            return NULL;
    }
    void *p = (char *)arr->data + arr->count * elem;
    arr->count = need;
    return p;
}

bool ph__array_fill(const ph_allocator *a, ph__array *arr, size_t elem, size_t n,
                    const void *value)
{
    if (n == 0)
        return true;
    char *p = ph__array_grow(a, arr, elem, n);
    if (!p)
        return false;
    for (size_t i = 0; i < n; i++)
        memcpy(p + i * elem, value, elem);
    return true;
}

bool ph__array_shrink(const ph_allocator *a, ph__array *arr, size_t elem)
{
    if (arr->count == arr->capacity)
        return true;
    if (arr->count == 0) {
        ph__array_free(a, arr, elem);
        return true;
    }
    void *p = ph__realloc(a, arr->data, arr->capacity * elem, arr->count * elem);
    if (!p)
        return false;
    arr->data = p;
    arr->capacity = arr->count;
    return true;
}

void ph__array_free(const ph_allocator *a, ph__array *arr, size_t elem)
{
    ph__free(a, arr->data, arr->capacity * elem);
    arr->data = NULL;
    arr->count = arr->capacity = 0;
}

/* ---------------------------------------------------------------- hash map */

uint32_t ph__hash_bytes(const void *data, size_t size)
{
    const unsigned char *p = data;
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < size; i++) {
        h ^= p[i];
        h *= 16777619u;
    }
    /* FNV-1a's low bits mix poorly for short keys; finish with a murmur3 fmix. */
    h ^= h >> 16;
    h *= 0x85ebca6bu;
    h ^= h >> 13;
    h *= 0xc2b2ae35u;
    h ^= h >> 16;
    return h;
}

uint32_t ph__map_find(const ph__index_map *m, uint32_t hash, ph__map_eq_fn eq, const void *ctx,
                      const void *key)
{
    if (m->capacity == 0)
        return PH_INDEX_NONE;
    const size_t mask = m->capacity - 1;
    for (size_t i = hash & mask;; i = (i + 1) & mask) {
        const ph__map_slot *s = &m->slots[i];
        if (s->index_plus_one == 0)
            return PH_INDEX_NONE;
        if (s->hash == hash && eq(ctx, s->index_plus_one - 1, key))
            return s->index_plus_one - 1;
    }
}

static void map_place(ph__map_slot *slots, size_t capacity, ph__map_slot s)
{
    const size_t mask = capacity - 1;
    size_t i = s.hash & mask;
    while (slots[i].index_plus_one != 0)
        i = (i + 1) & mask;
    slots[i] = s;
}

bool ph__map_insert(const ph_allocator *a, ph__index_map *m, uint32_t hash, uint32_t index)
{
    /* The load bound keeps probes short and guarantees an empty slot, so that
     * lookups always terminate. */
    size_t limit;
    if (!ph__mul_size(m->capacity, PH__MAP_MAX_LOAD_NUM, &limit))
        return false;
    if ((m->count + 1) * PH__MAP_MAX_LOAD_DEN > limit) {
        size_t cap = m->capacity ? m->capacity : PH__MAP_MIN_CAPACITY / 2;
        if (cap > SIZE_MAX / 4)
            return false;
        cap *= 2;
        ph__map_slot *slots = ph__calloc_array(a, cap, sizeof *slots);
        if (!slots)
            return false;
        for (size_t i = 0; i < m->capacity; i++)
            if (m->slots[i].index_plus_one)
                map_place(slots, cap, m->slots[i]);
        ph__free(a, m->slots, m->capacity * sizeof *m->slots);
        m->slots = slots;
        m->capacity = cap;
    }
    ph__map_slot s = { index + 1u, hash };
    map_place(m->slots, m->capacity, s);
    m->count++;
    return true;
}

void ph__map_free(const ph_allocator *a, ph__index_map *m)
{
    ph__free(a, m->slots, m->capacity * sizeof *m->slots);
    m->slots = NULL;
    m->capacity = m->count = 0;
}

/* ------------------------------------------------------------------ builder */

ph_status ph__builder_oom(ph__mesh_builder *b)
{
    return ph__source_error(b->src, PH_ERROR_OUT_OF_MEMORY, "out of memory");
}

static ph_status builder_limit(ph__mesh_builder *b, const char *what)
{
    return ph__source_error(b->src, PH_ERROR_LIMIT, "more than %zu %s", PH__MESH_MAX_COUNT, what);
}

ph_status ph__builder_init(ph__mesh_builder *b, const ph_mesh_load_options *opt, ph__source *src)
{
    memset(b, 0, sizeof *b);
    b->src = src;
    b->current_material = PH_INDEX_NONE;
    b->current_group = PH_INDEX_NONE;
    if (opt)
        b->alloc = opt->allocator;
    if ((b->alloc.alloc_fn != NULL) != (b->alloc.free_fn != NULL) ||
        (b->alloc.realloc_fn && !b->alloc.free_fn))
        return ph__error_set(src->err, PH_ERROR_INVALID_ARGUMENT,
                             "allocator: alloc_fn and free_fn must be set together");
    const uint32_t zero = 0;
    if (!ph__array_fill(&b->alloc, &b->face_offsets, sizeof zero, 1, &zero))
        return ph__builder_oom(b);
    return PH_OK;
}

void ph__builder_free(ph__mesh_builder *b)
{
    const ph_allocator *a = &b->alloc;
    ph__array_free(a, &b->positions, 3 * sizeof(float));
    ph__array_free(a, &b->vertex_colors, 3 * sizeof(float));
    ph__array_free(a, &b->face_offsets, sizeof(uint32_t));
    ph__array_free(a, &b->corner_vertex, sizeof(uint32_t));
    ph__array_free(a, &b->normals, 3 * sizeof(float));
    ph__array_free(a, &b->corner_normal, sizeof(uint32_t));
    ph__array_free(a, &b->uvs, 2 * sizeof(float));
    ph__array_free(a, &b->corner_uv, sizeof(uint32_t));
    ph__array_free(a, &b->face_colors, 3 * sizeof(float));
    ph__array_free(a, &b->materials, sizeof(ph_material));
    ph__map_free(a, &b->material_map);
    ph__array_free(a, &b->face_material, sizeof(uint32_t));
    char **names = b->group_names.data;
    for (size_t i = 0; i < b->group_names.count; i++)
        ph__free(a, names[i], strlen(names[i]) + 1);
    ph__array_free(a, &b->group_names, sizeof(char *));
    ph__map_free(a, &b->group_map);
    ph__array_free(a, &b->face_group, sizeof(uint32_t));
}

ph_status ph__builder_reserve(ph__mesh_builder *b, size_t vertices, size_t faces, size_t corners)
{
    const ph_allocator *a = &b->alloc;
    size_t offsets;
    if (!ph__add_size(faces, 1, &offsets) ||
        !ph__array_reserve(a, &b->positions, 3 * sizeof(float), vertices) ||
        !ph__array_reserve(a, &b->face_offsets, sizeof(uint32_t), offsets) ||
        !ph__array_reserve(a, &b->corner_vertex, sizeof(uint32_t), corners))
        return ph__builder_oom(b);
    return PH_OK;
}

ph_status ph__builder_vertex(ph__mesh_builder *b, float x, float y, float z)
{
    if (ph__builder_vertex_count(b) >= PH__MESH_MAX_COUNT)
        return builder_limit(b, "vertices");
    float *p = ph__array_grow(&b->alloc, &b->positions, 3 * sizeof(float), 1);
    if (!p)
        return ph__builder_oom(b);
    p[0] = x;
    p[1] = y;
    p[2] = z;
    if (b->has_vertex_colors) {
        const float white[3] = { PH_MESH_DEFAULT_COLOR, PH_MESH_DEFAULT_COLOR,
                                 PH_MESH_DEFAULT_COLOR };
        if (!ph__array_fill(&b->alloc, &b->vertex_colors, sizeof white, 1, white)) {
            b->positions.count--;
            return ph__builder_oom(b);
        }
    }
    return PH_OK;
}

/* Switches an optional array on: fills it with `value` for the `count` elements
 * that came before the first real value. */
static bool activate(ph__mesh_builder *b, bool *active, ph__array *arr, size_t elem,
                     size_t count, const void *value)
{
    if (*active)
        return true;
    if (!ph__array_reserve(&b->alloc, arr, elem, count > 0 ? count : 1) ||
        !ph__array_fill(&b->alloc, arr, elem, count, value))
        return false;
    *active = true;
    return true;
}

ph_status ph__builder_vertex_color(ph__mesh_builder *b, const float rgb[3])
{
    const size_t n = ph__builder_vertex_count(b);
    if (n == 0)
        return PH_OK;
    const float white[3] = { PH_MESH_DEFAULT_COLOR, PH_MESH_DEFAULT_COLOR, PH_MESH_DEFAULT_COLOR };
    if (!activate(b, &b->has_vertex_colors, &b->vertex_colors, sizeof white, n, white))
        return ph__builder_oom(b);
    memcpy((float *)b->vertex_colors.data + 3 * (n - 1), rgb, sizeof white);
    return PH_OK;
}

ph_status ph__builder_normal(ph__mesh_builder *b, float x, float y, float z)
{
    if (b->normals.count >= PH__MESH_MAX_COUNT)
        return builder_limit(b, "normals");
    float *p = ph__array_grow(&b->alloc, &b->normals, 3 * sizeof(float), 1);
    if (!p)
        return ph__builder_oom(b);
    p[0] = x;
    p[1] = y;
    p[2] = z;
    return PH_OK;
}

ph_status ph__builder_uv(ph__mesh_builder *b, float u, float v)
{
    if (b->uvs.count >= PH__MESH_MAX_COUNT)
        return builder_limit(b, "texture coordinates");
    float *p = ph__array_grow(&b->alloc, &b->uvs, 2 * sizeof(float), 1);
    if (!p)
        return ph__builder_oom(b);
    p[0] = u;
    p[1] = v;
    return PH_OK;
}

ph_status ph__builder_corner(ph__mesh_builder *b, uint32_t vertex, uint32_t uv, uint32_t normal)
{
    const ph_allocator *a = &b->alloc;
    const size_t c = b->corner_vertex.count;
    const uint32_t none = PH_INDEX_NONE;
    if (c >= PH__MESH_MAX_COUNT)
        return builder_limit(b, "face corners");
    if (ph__builder_open_degree(b) >= PH_MESH_MAX_FACE_DEGREE)
        return ph__source_error(b->src, PH_ERROR_LIMIT, "face has more than %u vertices",
                                PH_MESH_MAX_FACE_DEGREE);
    if ((uv != PH_INDEX_NONE && !activate(b, &b->has_corner_uv, &b->corner_uv, 4, c, &none)) ||
        (normal != PH_INDEX_NONE &&
         !activate(b, &b->has_corner_normal, &b->corner_normal, 4, c, &none)))
        return ph__builder_oom(b);
    /* Grow every array before writing any, so that a failure leaves them equal. */
    if (!ph__array_reserve(a, &b->corner_vertex, 4, c + 1) ||
        (b->has_corner_uv && !ph__array_reserve(a, &b->corner_uv, 4, c + 1)) ||
        (b->has_corner_normal && !ph__array_reserve(a, &b->corner_normal, 4, c + 1)))
        return ph__builder_oom(b);
    ph__array_fill(a, &b->corner_vertex, 4, 1, &vertex);
    if (b->has_corner_uv)
        ph__array_fill(a, &b->corner_uv, 4, 1, &uv);
    if (b->has_corner_normal)
        ph__array_fill(a, &b->corner_normal, 4, 1, &normal);
    return PH_OK;
}

ph_status ph__builder_end_face(ph__mesh_builder *b)
{
    const ph_allocator *a = &b->alloc;
    const size_t degree = ph__builder_open_degree(b);
    const size_t f = ph__builder_face_count(b);
    const uint32_t none = PH_INDEX_NONE;
    if (degree < 3)
        return ph__source_error(b->src, PH_ERROR_PARSE,
                                "face with %zu vertices (at least 3 needed)", degree);
    if (f >= PH__MESH_MAX_COUNT)
        return builder_limit(b, "faces");
    if ((b->current_material != PH_INDEX_NONE &&
         !activate(b, &b->has_face_material, &b->face_material, 4, f, &none)) ||
        (b->current_group != PH_INDEX_NONE &&
         !activate(b, &b->has_face_group, &b->face_group, 4, f, &none)))
        return ph__builder_oom(b);
    const float white[3] = { PH_MESH_DEFAULT_COLOR, PH_MESH_DEFAULT_COLOR, PH_MESH_DEFAULT_COLOR };
    if (!ph__array_reserve(a, &b->face_offsets, 4, f + 2) ||
        (b->has_face_material && !ph__array_reserve(a, &b->face_material, 4, f + 1)) ||
        (b->has_face_group && !ph__array_reserve(a, &b->face_group, 4, f + 1)) ||
        (b->has_face_colors && !ph__array_reserve(a, &b->face_colors, sizeof white, f + 1)))
        return ph__builder_oom(b);
    const uint32_t end = (uint32_t)b->corner_vertex.count;
    ph__array_fill(a, &b->face_offsets, 4, 1, &end);
    if (b->has_face_material)
        ph__array_fill(a, &b->face_material, 4, 1, &b->current_material);
    if (b->has_face_group)
        ph__array_fill(a, &b->face_group, 4, 1, &b->current_group);
    if (b->has_face_colors)
        ph__array_fill(a, &b->face_colors, sizeof white, 1, white);
    b->face_start = b->corner_vertex.count;
    return PH_OK;
}

ph_status ph__builder_face_color(ph__mesh_builder *b, const float rgb[3])
{
    const size_t n = ph__builder_face_count(b);
    if (n == 0)
        return PH_OK;
    const float white[3] = { PH_MESH_DEFAULT_COLOR, PH_MESH_DEFAULT_COLOR, PH_MESH_DEFAULT_COLOR };
    if (!activate(b, &b->has_face_colors, &b->face_colors, sizeof white, n, white))
        return ph__builder_oom(b);
    memcpy((float *)b->face_colors.data + 3 * (n - 1), rgb, sizeof white);
    return PH_OK;
}

/* Names are kept as C strings: a NUL byte in the file ends them there. */
static size_t name_length(const char *name, size_t len)
{
    const char *nul = memchr(name, '\0', len);
    return nul ? (size_t)(nul - name) : len;
}

typedef struct name_key {
    const char *s;
    size_t      len;
} name_key;

static bool material_eq(const void *ctx, uint32_t index, const void *key)
{
    const ph_material *m = (const ph_material *)ctx + index;
    const name_key *k = key;
    return strlen(m->name) == k->len && memcmp(m->name, k->s, k->len) == 0;
}

ph_status ph__builder_material(ph__mesh_builder *b, const char *name, size_t len, uint32_t *index)
{
    const size_t max = sizeof(((ph_material *)0)->name) - 1;
    len = name_length(name, len);
    name_key key = { name, len < max ? len : max };
    const uint32_t h = ph__hash_bytes(key.s, key.len);
    uint32_t i = ph__map_find(&b->material_map, h, material_eq, b->materials.data, &key);
    if (i == PH_INDEX_NONE) {
        if (b->materials.count >= PH__MESH_MAX_COUNT)
            return builder_limit(b, "materials");
        if (!ph__array_reserve(&b->alloc, &b->materials, sizeof(ph_material),
                               b->materials.count + 1))
            return ph__builder_oom(b);
        i = (uint32_t)b->materials.count;
        if (!ph__map_insert(&b->alloc, &b->material_map, h, i))
            return ph__builder_oom(b);
        ph_material *m = ph__array_grow(&b->alloc, &b->materials, sizeof *m, 1);
        memset(m, 0, sizeof *m);
        memcpy(m->name, key.s, key.len);
        m->kd[0] = m->kd[1] = m->kd[2] = PH_MESH_DEFAULT_COLOR;
    }
    *index = i;
    return PH_OK;
}

static bool group_eq(const void *ctx, uint32_t index, const void *key)
{
    const char *g = ((char *const *)ctx)[index];
    const name_key *k = key;
    return strlen(g) == k->len && memcmp(g, k->s, k->len) == 0;
}

ph_status ph__builder_use_group(ph__mesh_builder *b, const char *name, size_t len)
{
    len = name_length(name, len);
    name_key key = { name, len };
    const uint32_t h = ph__hash_bytes(name, len);
    uint32_t i = ph__map_find(&b->group_map, h, group_eq, b->group_names.data, &key);
    if (i == PH_INDEX_NONE) {
        if (b->group_names.count >= PH__MESH_MAX_COUNT)
            return builder_limit(b, "groups");
        if (!ph__array_reserve(&b->alloc, &b->group_names, sizeof(char *),
                               b->group_names.count + 1))
            return ph__builder_oom(b);
        char *copy = ph__alloc(&b->alloc, len + 1);
        if (!copy)
            return ph__builder_oom(b);
        i = (uint32_t)b->group_names.count;
        if (!ph__map_insert(&b->alloc, &b->group_map, h, i)) {
            ph__free(&b->alloc, copy, len + 1);
            return ph__builder_oom(b);
        }
        memcpy(copy, name, len);
        copy[len] = '\0';
        char **slot = ph__array_grow(&b->alloc, &b->group_names, sizeof(char *), 1);
        *slot = copy;
    }
    b->current_group = i;
    return PH_OK;
}

ph_status ph__builder_finish(ph__mesh_builder *b, ph_mesh *out)
{
    const ph_allocator *a = &b->alloc;
    if (ph__builder_open_degree(b) != 0) /* a loader bug, never a file's fault */
        return ph__source_error(b->src, PH_ERROR_STATE, "unfinished face");
    /* Attributes no corner refers to mean nothing: drop them rather than let
     * them pass for per-vertex attributes (a NULL corner array means that). */
    if (!b->has_corner_normal && b->normals.count != b->positions.count)
        ph__array_free(a, &b->normals, 3 * sizeof(float));
    if (!b->has_corner_uv && b->uvs.count != b->positions.count)
        ph__array_free(a, &b->uvs, 2 * sizeof(float));
    if (!ph__array_shrink(a, &b->positions, 3 * sizeof(float)) ||
        !ph__array_shrink(a, &b->vertex_colors, 3 * sizeof(float)) ||
        !ph__array_shrink(a, &b->face_offsets, sizeof(uint32_t)) ||
        !ph__array_shrink(a, &b->corner_vertex, sizeof(uint32_t)) ||
        !ph__array_shrink(a, &b->normals, 3 * sizeof(float)) ||
        !ph__array_shrink(a, &b->corner_normal, sizeof(uint32_t)) ||
        !ph__array_shrink(a, &b->uvs, 2 * sizeof(float)) ||
        !ph__array_shrink(a, &b->corner_uv, sizeof(uint32_t)) ||
        !ph__array_shrink(a, &b->face_colors, 3 * sizeof(float)) ||
        !ph__array_shrink(a, &b->materials, sizeof(ph_material)) ||
        !ph__array_shrink(a, &b->face_material, sizeof(uint32_t)) ||
        !ph__array_shrink(a, &b->group_names, sizeof(char *)) ||
        !ph__array_shrink(a, &b->face_group, sizeof(uint32_t))) {
        ph__builder_free(b);
        return ph__builder_oom(b);
    }
    memset(out, 0, sizeof *out);
    out->vertex_count = b->positions.count;
    out->positions = b->positions.data;
    out->vertex_colors = b->vertex_colors.data;
    out->face_count = b->face_offsets.count - 1;
    out->face_offsets = b->face_offsets.data;
    out->corner_count = b->corner_vertex.count;
    out->corner_vertex = b->corner_vertex.data;
    out->normal_count = b->normals.count;
    out->normals = b->normals.data;
    out->corner_normal = b->corner_normal.data;
    out->uv_count = b->uvs.count;
    out->uvs = b->uvs.data;
    out->corner_uv = b->corner_uv.data;
    out->face_colors = b->face_colors.data;
    out->material_count = b->materials.count;
    out->materials = b->materials.data;
    out->face_material = b->face_material.data;
    out->group_count = b->group_names.count;
    out->group_names = b->group_names.data;
    out->face_group = b->face_group.data;
    out->allocator = b->alloc;
    ph__map_free(a, &b->material_map);
    ph__map_free(a, &b->group_map);
    memset(&b->positions, 0, sizeof *b - offsetof(ph__mesh_builder, positions));
    return PH_OK;
}
