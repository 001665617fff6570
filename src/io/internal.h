/*
 * io/internal.h - what the mesh loaders share: growing arrays, an index hash
 * map, a text cursor with line numbers, a locale-independent number parser,
 * error reporting with file/line/offset, and the mesh builder that collects
 * vertices, faces and their attributes and hands them over as a ph_mesh.
 * Not installed.
 */
#ifndef PH_IO_INTERNAL_H
#define PH_IO_INTERNAL_H

#include "core/internal.h"
#include "polyhit/mesh.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Counts stay below PH_INDEX_NONE, which marks "no index". */
#define PH__MESH_MAX_COUNT ((size_t)PH_INDEX_NONE - 1u)

/* ------------------------------------------------------------ where and why */

/* Where the parser is: the file name of the messages and the current line
 * (text) or byte offset (binary). Errors are reported through ph__source_error. */
typedef struct ph__source {
    const char *file;   /* name for messages, never NULL ("" for none) */
    ph_error   *err;    /* may be NULL */
    size_t      line;   /* 1-based current line, 0 in binary parts */
    uint64_t    offset; /* byte offset of the current item in binary parts */
} ph__source;

/* Sets err's status, message (printf-style) and position from src; returns status. */
ph_status ph__source_error(const ph__source *src, ph_status status, const char *fmt, ...)
    PH_PRINTF(3, 4);

/* ---------------------------------------------------------- growing arrays */

/* A growing array of elements of one size (given to every call). */
typedef struct ph__array {
    void  *data;     /* capacity elements, count of them used */
    size_t count;    /* elements in use */
    size_t capacity; /* elements allocated */
} ph__array;

/* Makes room for at least capacity elements. False on overflow or no memory. */
bool ph__array_reserve(const ph_allocator *a, ph__array *arr, size_t elem, size_t capacity);
/* Appends n uninitialised elements and returns the first, or NULL (array unchanged). */
void *ph__array_grow(const ph_allocator *a, ph__array *arr, size_t elem, size_t n);
/* Appends n copies of the element at value. False when out of memory. */
bool ph__array_fill(const ph_allocator *a, ph__array *arr, size_t elem, size_t n,
                    const void *value);
/* Shrinks the allocation to count elements (frees it when count is 0) so that
 * its size is what the count implies. False when out of memory (array kept). */
bool ph__array_shrink(const ph_allocator *a, ph__array *arr, size_t elem);
void ph__array_free(const ph_allocator *a, ph__array *arr, size_t elem);

/* ---------------------------------------------------------------- hash map */

/* Open-addressing map from keys to uint32 indices. The keys themselves live in
 * the caller's arrays: the map stores an index and its hash, and asks the caller
 * whether the key at an index equals the one looked up. */
typedef struct ph__map_slot {
    uint32_t index_plus_one; /* 0: empty */
    uint32_t hash;           /* low bits of the key's hash, for growing and a quick test */
} ph__map_slot;

typedef struct ph__index_map {
    ph__map_slot *slots;    /* capacity slots, a power of two */
    size_t        capacity; /* 0 until the first insert */
    size_t        count;    /* occupied slots */
} ph__index_map;

typedef bool (*ph__map_eq_fn)(const void *ctx, uint32_t index, const void *key);

/* Returns the index stored for key, or PH_INDEX_NONE. */
uint32_t ph__map_find(const ph__index_map *m, uint32_t hash, ph__map_eq_fn eq, const void *ctx,
                      const void *key);
/* Stores index under hash (the caller has checked that the key is absent). */
bool ph__map_insert(const ph_allocator *a, ph__index_map *m, uint32_t hash, uint32_t index);
void ph__map_free(const ph_allocator *a, ph__index_map *m);
/* FNV-1a over bytes, then a final mix (good enough for names and positions). */
uint32_t ph__hash_bytes(const void *data, size_t size);

/* ------------------------------------------------------------- text cursor */

/* A cursor over text that is not NUL-terminated. Lines end at '\n' ("\r\n"
 * too: '\r' is blank). Tokens are runs of non-blank bytes. */
typedef struct ph__text {
    const char *p;            /* next byte */
    const char *end;          /* one past the last byte */
    ph__source *src;          /* src->line is the line of p */
    char        comment;      /* a token starting with this byte ends the line; 0: none */
    bool        continuation; /* a '\' before the line end joins the next line (OBJ) */
} ph__text;

/* The next token on the current line, or false at the line's end (p is then
 * at the '\n' or the end of input). */
bool ph__text_token(ph__text *t, const char **tok, size_t *len);
/* True when nothing but blanks and a comment remain on the current line. */
bool ph__text_at_line_end(ph__text *t);
/* Skips the rest of the current line; false at the end of input (no next line). */
bool ph__text_next_line(ph__text *t);
/* The next token, crossing line ends; false at the end of input. */
bool ph__text_token_any(ph__text *t, const char **tok, size_t *len);
/* The rest of the current line without leading and trailing blanks (may be empty;
 * a comment is included). Leaves p at the line end. */
void ph__text_rest(ph__text *t, const char **s, size_t *len);

/* True when token equals word (case-sensitive / ASCII case-insensitive). */
bool ph__token_is(const char *tok, size_t len, const char *word);
bool ph__token_is_nocase(const char *tok, size_t len, const char *word);

/* ------------------------------------------------------------------ numbers */

/* Parses a whole token as a decimal number: [+-] digits [. digits] [(e|E) [+-]
 * digits], or inf / infinity / nan (any case). Locale-independent. The result
 * is within an ulp or two of the exact value, which is well below float
 * precision. *is_integer tells whether the token was written as an integer
 * (no point, exponent or name). False when the token is not such a number. */
bool ph__parse_number(const char *tok, size_t len, double *out, bool *is_integer);
/* Parses a whole token as [+-] digits into an int64 (false on overflow or junk). */
bool ph__parse_int(const char *tok, size_t len, int64_t *out);

/* A token quoted for a message: at most 32 bytes, unprintable bytes as '?'. */
typedef struct ph__quoted { char s[40]; } ph__quoted;
ph__quoted ph__quote(const char *tok, size_t len);

/* ------------------------------------------------------------- mesh builder */

/* Collects a mesh while a file is parsed. Optional attribute arrays start out
 * inactive and are switched on (with defaults for the elements before) the
 * first time a value arrives, so a file with no colours has no colour array. */
typedef struct ph__mesh_builder {
    ph_allocator alloc;       /* the options' hooks, copied into the mesh */
    ph__source  *src;         /* for the messages */
    ph__array positions;      /* elements of float[3]; counts are in elements */
    ph__array vertex_colors;  /* float[3], once has_vertex_colors */
    bool      has_vertex_colors;
    ph__array face_offsets;   /* uint32; starts with the 0 of face 0 */
    ph__array corner_vertex;  /* uint32 */
    ph__array normals;        /* float[3] */
    ph__array corner_normal;  /* uint32 */
    bool      has_corner_normal;
    ph__array uvs;            /* float[2] */
    ph__array corner_uv;      /* uint32 */
    bool      has_corner_uv;
    ph__array face_colors;    /* float[3] */
    bool      has_face_colors;
    ph__array materials;      /* ph_material */
    ph__index_map material_map;
    ph__array face_material;  /* uint32 */
    bool      has_face_material;
    ph__array group_names;    /* char * */
    ph__index_map group_map;
    ph__array face_group;     /* uint32 */
    bool      has_face_group;
    uint32_t  current_material; /* applied to faces as they end; PH_INDEX_NONE: none */
    uint32_t  current_group;    /* likewise for groups */
    size_t    face_start;       /* corner index where the open face began */
} ph__mesh_builder;

/* Checks the options' allocator hooks and sets the builder up. */
ph_status ph__builder_init(ph__mesh_builder *b, const ph_mesh_load_options *opt, ph__source *src);
void ph__builder_free(ph__mesh_builder *b);
/* Moves the collected arrays into *out (shrunk to size) and empties the builder.
 * On failure the builder is freed and *out is left alone. */
ph_status ph__builder_finish(ph__mesh_builder *b, ph_mesh *out);

/* Errors a builder call may return carry src's position. */
ph_status ph__builder_oom(ph__mesh_builder *b);
/* Reserves room for known counts (OFF, PLY headers) so that no regrowth happens. */
ph_status ph__builder_reserve(ph__mesh_builder *b, size_t vertices, size_t faces, size_t corners);
ph_status ph__builder_vertex(ph__mesh_builder *b, float x, float y, float z);
/* Colour of the last vertex added. */
ph_status ph__builder_vertex_color(ph__mesh_builder *b, const float rgb[3]);
ph_status ph__builder_normal(ph__mesh_builder *b, float x, float y, float z);
ph_status ph__builder_uv(ph__mesh_builder *b, float u, float v);
/* Adds a corner to the open face: a vertex index and optional normal / uv
 * indices (PH_INDEX_NONE for none). Indices are not checked here. */
ph_status ph__builder_corner(ph__mesh_builder *b, uint32_t vertex, uint32_t uv, uint32_t normal);
/* Closes the open face: checks its degree (>= 3, <= PH_MESH_MAX_FACE_DEGREE),
 * records the current material and group. */
ph_status ph__builder_end_face(ph__mesh_builder *b);
/* Colour of the last face closed. */
ph_status ph__builder_face_color(ph__mesh_builder *b, const float rgb[3]);
/* Finds or adds the material / group of that name (and makes it current). */
ph_status ph__builder_material(ph__mesh_builder *b, const char *name, size_t len, uint32_t *index);
ph_status ph__builder_use_group(ph__mesh_builder *b, const char *name, size_t len);
/* Corners in the open face so far. */
static inline size_t ph__builder_open_degree(const ph__mesh_builder *b)
{
    return b->corner_vertex.count - b->face_start;
}
static inline size_t ph__builder_vertex_count(const ph__mesh_builder *b)
{
    return b->positions.count;
}
static inline size_t ph__builder_face_count(const ph__mesh_builder *b)
{
    return b->face_offsets.count ? b->face_offsets.count - 1 : 0;
}

#endif /* PH_IO_INTERNAL_H */
