/*
 * stl.c - STL reader, after the 3D Systems "StereoLithography Interface
 * Specification" (1988, 1989): ascii solids of facets, and the binary form of
 * an 80-byte header, a little-endian triangle count and 50 bytes a triangle.
 * STL stores every triangle's corners by value; the reader welds corners at
 * bitwise-equal positions (-0 taken as +0) through the builder's hash map, in
 * expected linear time, so that the mesh is indexed and neighbours share their
 * edge's vertices (which is what the watertight test needs to be crack-free).
 */
#include "io/internal.h"

#include <string.h>

#define PH__STL_HEADER 84u   /* 80-byte header + uint32 triangle count */
#define PH__STL_TRIANGLE 50u /* normal, three corners (12 floats), uint16 attribute */

typedef struct stl_reader {
    ph__mesh_builder b;
    ph__source       src;
    ph__index_map    weld;
} stl_reader;

static bool position_eq(const void *ctx, uint32_t index, const void *key)
{
    const ph__mesh_builder *b = ctx;
    return memcmp((const float *)b->positions.data + 3 * (size_t)index, key,
                  3 * sizeof(float)) == 0;
}

/* Adds a corner at p, reusing the vertex already at exactly that position. */
static ph_status weld_corner(stl_reader *r, const float p[3])
{
    float key[3];
    for (int i = 0; i < 3; i++)
        key[i] = p[i] == 0.0f ? 0.0f : p[i]; /* -0 == +0 must weld; NaNs weld by bits */
    const uint32_t h = ph__hash_bytes(key, sizeof key);
    uint32_t v = ph__map_find(&r->weld, h, position_eq, &r->b, key);
    ph_status st;
    if (v == PH_INDEX_NONE) {
        v = (uint32_t)ph__builder_vertex_count(&r->b);
        if ((st = ph__builder_vertex(&r->b, key[0], key[1], key[2])) != PH_OK)
            return st;
        if (!ph__map_insert(&r->b.alloc, &r->weld, h, v)) {
            r->b.positions.count -= 1;
            return ph__builder_oom(&r->b);
        }
    }
    return ph__builder_corner(&r->b, v, PH_INDEX_NONE, PH_INDEX_NONE);
}

static float le_float(const unsigned char *p)
{
    const uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                       (uint32_t)p[3] << 24;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static ph_status read_binary(stl_reader *r, const unsigned char *data, size_t n)
{
    ph_status st;
    if ((st = ph__builder_reserve(&r->b, 0, n, 3 * n)) != PH_OK)
        return st;
    for (size_t i = 0; i < n; i++) {
        const unsigned char *t = data + PH__STL_HEADER + PH__STL_TRIANGLE * i;
        r->src.offset = (uint64_t)(t - data);
        for (int c = 0; c < 3; c++) {
            const unsigned char *q = t + 12 + 12 * c; /* after the facet normal */
            const float p[3] = { le_float(q), le_float(q + 4), le_float(q + 8) };
            if ((st = weld_corner(r, p)) != PH_OK)
                return st;
        }
        if ((st = ph__builder_end_face(&r->b)) != PH_OK)
            return st;
    }
    return PH_OK;
}

/* Expects the keyword `word` as the next token. */
static ph_status expect(stl_reader *r, ph__text *t, const char *word, const char *where)
{
    const char *tok;
    size_t len;
    if (!ph__text_token_any(t, &tok, &len))
        return ph__source_error(&r->src, PH_ERROR_PARSE, "the file ends %s (expected '%s')",
                                where, word);
    if (!ph__token_is_nocase(tok, len, word))
        return ph__source_error(&r->src, PH_ERROR_PARSE, "expected '%s', found '%s'", word,
                                ph__quote(tok, len).s);
    return PH_OK;
}

static ph_status read_coords(stl_reader *r, ph__text *t, const char *what, float p[3])
{
    for (int i = 0; i < 3; i++) {
        const char *tok;
        size_t len;
        double v;
        bool integer;
        if (!ph__text_token_any(t, &tok, &len))
            return ph__source_error(&r->src, PH_ERROR_PARSE, "the file ends inside '%s'", what);
        if (!ph__parse_number(tok, len, &v, &integer))
            return ph__source_error(&r->src, PH_ERROR_PARSE, "malformed number '%s' in '%s'",
                                    ph__quote(tok, len).s, what);
        p[i] = (float)v;
    }
    return PH_OK;
}

static ph_status read_facet(stl_reader *r, ph__text *t)
{
    ph_status st;
    float p[3];
    if ((st = expect(r, t, "normal", "inside a facet")) != PH_OK ||
        (st = read_coords(r, t, "facet normal", p)) != PH_OK ||
        (st = expect(r, t, "outer", "inside a facet")) != PH_OK ||
        (st = expect(r, t, "loop", "inside a facet")) != PH_OK)
        return st;
    const size_t line = r->src.line;
    for (;;) {
        const char *tok;
        size_t len;
        if (!ph__text_token_any(t, &tok, &len))
            return ph__source_error(&r->src, PH_ERROR_PARSE,
                                    "the file ends inside a loop (expected 'endloop')");
        if (ph__token_is_nocase(tok, len, "endloop"))
            break;
        if (!ph__token_is_nocase(tok, len, "vertex"))
            return ph__source_error(&r->src, PH_ERROR_PARSE,
                                    "expected 'vertex' or 'endloop', found '%s'",
                                    ph__quote(tok, len).s);
        if ((st = read_coords(r, t, "vertex", p)) != PH_OK || (st = weld_corner(r, p)) != PH_OK)
            return st;
    }
    const size_t end_line = r->src.line;
    r->src.line = line; /* a short loop is reported where it starts */
    st = ph__builder_end_face(&r->b);
    r->src.line = end_line;
    if (st != PH_OK)
        return st;
    return expect(r, t, "endfacet", "inside a facet");
}

static ph_status read_ascii(stl_reader *r, const char *data, size_t size)
{
    ph__text t = { data, data + size, &r->src, 0, false };
    const char *tok;
    size_t len;
    ph_status st;
    if ((st = expect(r, &t, "solid", "before any solid")) != PH_OK)
        return st;
    ph__text_next_line(&t); /* the solid's name */
    for (;;) {
        if (!ph__text_token_any(&t, &tok, &len))
            return ph__source_error(&r->src, PH_ERROR_PARSE,
                                    "the file ends inside a solid (expected 'endsolid')");
        if (ph__token_is_nocase(tok, len, "endsolid")) {
            ph__text_next_line(&t);
            if (!ph__text_token_any(&t, &tok, &len))
                return PH_OK;
            if (!ph__token_is_nocase(tok, len, "solid"))
                return ph__source_error(&r->src, PH_ERROR_PARSE,
                                        "expected 'solid' or the end after 'endsolid', found '%s'",
                                        ph__quote(tok, len).s);
            ph__text_next_line(&t);
            continue;
        }
        if (!ph__token_is_nocase(tok, len, "facet"))
            return ph__source_error(&r->src, PH_ERROR_PARSE,
                                    "expected 'facet' or 'endsolid', found '%s'",
                                    ph__quote(tok, len).s);
        if ((st = read_facet(r, &t)) != PH_OK)
            return st;
    }
}

ph_status ph_mesh_load_stl_memory(const void *data, size_t size, const ph_mesh_load_options *opt,
                                  ph_mesh *out, ph_error *err)
{
    if (out)
        memset(out, 0, sizeof *out);
    stl_reader r;
    memset(&r, 0, sizeof r);
    r.src.file = opt && opt->file_name ? opt->file_name : "";
    r.src.err = err;
    if (!out || (!data && size))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "%s is NULL", out ? "data" : "out");
    ph_status st = ph__builder_init(&r.b, opt, &r.src);
    const unsigned char *u = data;
    uint64_t claimed = 0;
    bool binary = false;
    if (size >= PH__STL_HEADER) {
        claimed = (uint64_t)u[80] | (uint64_t)u[81] << 8 | (uint64_t)u[82] << 16 |
                  (uint64_t)u[83] << 24;
        binary = PH__STL_HEADER + PH__STL_TRIANGLE * claimed == (uint64_t)size;
    }
    if (st != PH_OK) {
        /* nothing more to do */
    } else if (binary) {
        if (claimed > PH__MESH_MAX_COUNT / 3)
            st = ph__source_error(&r.src, PH_ERROR_LIMIT, "%llu triangles (at most %zu)",
                                  (unsigned long long)claimed, PH__MESH_MAX_COUNT / 3);
        else
            st = read_binary(&r, u, (size_t)claimed);
    } else {
        size_t i = 0;
        while (i < size && (u[i] == ' ' || u[i] == '\t' || u[i] == '\r' || u[i] == '\n'))
            i++;
        const bool solid = size - i >= 5 && ph__token_is_nocase((const char *)u + i, 5, "solid");
        /* A NUL byte does not occur in ascii STL: such a file is a binary one
         * whose size disagrees with its count (truncated, or with junk after). */
        if (solid && !memchr(u, 0, size)) {
            r.src.line = 1;
            st = read_ascii(&r, data, size);
        } else if (size >= PH__STL_HEADER) {
            r.src.offset = 80;
            st = ph__source_error(&r.src, PH_ERROR_PARSE,
                                  "binary STL: the header claims %llu triangles (%llu bytes), "
                                  "but the file has %zu bytes",
                                  (unsigned long long)claimed,
                                  (unsigned long long)(PH__STL_HEADER + PH__STL_TRIANGLE * claimed),
                                  size);
        } else {
            st = ph__source_error(&r.src, PH_ERROR_PARSE,
                                  "not an STL file: no 'solid' and too short for binary STL "
                                  "(%zu bytes)",
                                  size);
        }
    }
    ph__map_free(&r.b.alloc, &r.weld);
    if (st == PH_OK) {
        r.src.line = 0;
        r.src.offset = 0;
        return ph__builder_finish(&r.b, out);
    }
    ph__builder_free(&r.b);
    return st;
}
