/*
 * ply.c - Stanford PLY reader, after Greg Turk's description of the format
 * ("The PLY Polygon File Format", 1994; also Paul Bourke's PLY page): a text
 * header of elements with typed scalar and list properties, then the element
 * instances in ascii or in little- or big-endian binary. Every property is
 * decoded (or skipped) by its declared type, so unknown elements and lists
 * are stepped over exactly. Header counts are checked against the bytes that
 * follow before anything is allocated for them.
 */
#include "io/internal.h"

#include <math.h>

#include <string.h>

#define PH__COLOR_INT_SCALE 255.0 /* integer colour components run 0..255 */

typedef enum ply_type {
    PLY_NONE = 0,
    PLY_INT8, PLY_UINT8, PLY_INT16, PLY_UINT16, PLY_INT32, PLY_UINT32, PLY_FLOAT32, PLY_FLOAT64
} ply_type;

typedef enum ply_role {
    ROLE_NONE = 0,
    ROLE_X, ROLE_Y, ROLE_Z, ROLE_NX, ROLE_NY, ROLE_NZ,
    ROLE_U, ROLE_V, ROLE_S, ROLE_T, ROLE_TU, ROLE_TV,
    ROLE_R, ROLE_G, ROLE_B,
    ROLE_INDICES,
    ROLE_COUNT_
} ply_role;

typedef struct ply_property {
    ply_type    type;       /* scalar type, or the item type of a list */
    ply_type    count_type; /* PLY_NONE for a scalar */
    ply_role    role;
} ply_property;

typedef struct ply_element {
    const char *name;
    size_t      name_len;
    uint64_t    count;
    size_t      first;      /* index of its first property */
    size_t      props;      /* number of properties */
    size_t      line;       /* header line that declares it, for messages */
} ply_element;

typedef enum ply_format { PLY_ASCII, PLY_LE, PLY_BE } ply_format;

typedef struct ply_reader {
    ph__mesh_builder     b;
    ph__source           src;
    ph__text             text;      /* header, and the body when ascii */
    ply_format           format;
    const unsigned char *base, *p, *end; /* the binary body */
    ph__array            elements;  /* ply_element */
    ph__array            props;     /* ply_property */
    size_t               vertex_count;
} ply_reader;

static const struct { const char *name; ply_type type; } ply_type_names[] = {
    { "char", PLY_INT8 },   { "int8", PLY_INT8 },     { "uchar", PLY_UINT8 },
    { "uint8", PLY_UINT8 }, { "short", PLY_INT16 },   { "int16", PLY_INT16 },
    { "ushort", PLY_UINT16 }, { "uint16", PLY_UINT16 }, { "int", PLY_INT32 },
    { "int32", PLY_INT32 }, { "uint", PLY_UINT32 },   { "uint32", PLY_UINT32 },
    { "float", PLY_FLOAT32 }, { "float32", PLY_FLOAT32 }, { "double", PLY_FLOAT64 },
    { "float64", PLY_FLOAT64 },
};

static size_t type_size(ply_type t)
{
    switch (t) {
    case PLY_INT8: case PLY_UINT8: return 1;
    case PLY_INT16: case PLY_UINT16: return 2;
    case PLY_INT32: case PLY_UINT32: case PLY_FLOAT32: return 4;
    case PLY_FLOAT64: return 8;
    case PLY_NONE: break;
    }
    return 0;
}

static bool type_is_integer(ply_type t)
{
    return t != PLY_FLOAT32 && t != PLY_FLOAT64;
}

static ply_type parse_type(const char *tok, size_t len)
{
    for (size_t i = 0; i < sizeof ply_type_names / sizeof ply_type_names[0]; i++)
        if (ph__token_is(tok, len, ply_type_names[i].name))
            return ply_type_names[i].type;
    return PLY_NONE;
}

static ply_role vertex_role(const char *n, size_t len)
{
    static const struct { const char *name; ply_role role; } roles[] = {
        { "x", ROLE_X }, { "y", ROLE_Y }, { "z", ROLE_Z },
        { "nx", ROLE_NX }, { "ny", ROLE_NY }, { "nz", ROLE_NZ },
        { "u", ROLE_U }, { "v", ROLE_V }, { "s", ROLE_S }, { "t", ROLE_T },
        { "texture_u", ROLE_TU }, { "texture_v", ROLE_TV },
        { "red", ROLE_R }, { "green", ROLE_G }, { "blue", ROLE_B },
    };
    for (size_t i = 0; i < sizeof roles / sizeof roles[0]; i++)
        if (ph__token_is(n, len, roles[i].name))
            return roles[i].role;
    return ROLE_NONE;
}

/* ------------------------------------------------------------------ header */

static ph_status header_error(ply_reader *r, const char *msg, const char *tok, size_t len)
{
    return ph__source_error(&r->src, PH_ERROR_PARSE, "%s '%s'", msg, ph__quote(tok, len).s);
}

static ph_status parse_header(ply_reader *r)
{
    ph__text *t = &r->text;
    const char *tok;
    size_t len;
    if (!ph__text_token(t, &tok, &len) || !ph__token_is(tok, len, "ply") ||
        !ph__text_at_line_end(t))
        return ph__source_error(&r->src, PH_ERROR_PARSE, "not a PLY file: no 'ply' line");
    bool have_format = false;
    ply_element *el = NULL;
    for (;;) {
        if (!ph__text_next_line(t))
            return ph__source_error(&r->src, PH_ERROR_PARSE, "the header has no 'end_header'");
        if (!ph__text_token(t, &tok, &len))
            continue;
        if (ph__token_is(tok, len, "comment") || ph__token_is(tok, len, "obj_info"))
            continue;
        if (ph__token_is(tok, len, "end_header")) {
            if (!ph__text_at_line_end(t))
                return ph__source_error(&r->src, PH_ERROR_PARSE, "junk after 'end_header'");
            if (!have_format)
                return ph__source_error(&r->src, PH_ERROR_PARSE, "the header has no 'format'");
            if (t->p < t->end)
                t->p++; /* the body starts after end_header's '\n' */
            return PH_OK;
        }
        if (ph__token_is(tok, len, "format")) {
            const char *ver;
            size_t vlen;
            if (!ph__text_token(t, &tok, &len))
                return ph__source_error(&r->src, PH_ERROR_PARSE, "'format' without a value");
            if (ph__token_is(tok, len, "ascii"))
                r->format = PLY_ASCII;
            else if (ph__token_is(tok, len, "binary_little_endian"))
                r->format = PLY_LE;
            else if (ph__token_is(tok, len, "binary_big_endian"))
                r->format = PLY_BE;
            else
                return header_error(r, "unknown format", tok, len);
            if (!ph__text_token(t, &ver, &vlen) || !ph__token_is(ver, vlen, "1.0"))
                return ph__source_error(&r->src, PH_ERROR_UNSUPPORTED,
                                        "only PLY version 1.0 is supported");
            have_format = true;
        } else if (ph__token_is(tok, len, "element")) {
            const char *name, *ctok;
            size_t nlen, clen;
            int64_t count;
            if (!ph__text_token(t, &name, &nlen) || !ph__text_token(t, &ctok, &clen))
                return ph__source_error(&r->src, PH_ERROR_PARSE,
                                        "'element' needs a name and a count");
            if (!ph__parse_int(ctok, clen, &count) || count < 0)
                return header_error(r, "malformed element count", ctok, clen);
            el = ph__array_grow(&r->b.alloc, &r->elements, sizeof *el, 1);
            if (!el)
                return ph__builder_oom(&r->b);
            el->name = name;
            el->name_len = nlen;
            el->count = (uint64_t)count;
            el->first = r->props.count;
            el->props = 0;
            el->line = r->src.line;
        } else if (ph__token_is(tok, len, "property")) {
            if (!el)
                return ph__source_error(&r->src, PH_ERROR_PARSE, "'property' before any 'element'");
            ply_property pr = { PLY_NONE, PLY_NONE, ROLE_NONE };
            const char *ttok, *name;
            size_t tlen, nlen;
            if (!ph__text_token(t, &ttok, &tlen))
                return ph__source_error(&r->src, PH_ERROR_PARSE, "'property' without a type");
            if (ph__token_is(ttok, tlen, "list")) {
                if (!ph__text_token(t, &ttok, &tlen) ||
                    (pr.count_type = parse_type(ttok, tlen)) == PLY_NONE)
                    return ph__source_error(&r->src, PH_ERROR_PARSE,
                                            "'property list' needs a count type");
                if (!type_is_integer(pr.count_type))
                    return header_error(r, "list count type must be an integer type", ttok, tlen);
                if (!ph__text_token(t, &ttok, &tlen))
                    return ph__source_error(&r->src, PH_ERROR_PARSE,
                                            "'property list' needs an item type");
            }
            if ((pr.type = parse_type(ttok, tlen)) == PLY_NONE)
                return header_error(r, "unknown property type", ttok, tlen);
            if (!ph__text_token(t, &name, &nlen))
                return ph__source_error(&r->src, PH_ERROR_PARSE, "'property' without a name");
            const bool is_vertex = ph__token_is(el->name, el->name_len, "vertex");
            const bool is_face = ph__token_is(el->name, el->name_len, "face");
            if (pr.count_type == PLY_NONE && is_vertex)
                pr.role = vertex_role(name, nlen);
            if (pr.count_type == PLY_NONE && is_face) {
                const ply_role role = vertex_role(name, nlen);
                if (role == ROLE_R || role == ROLE_G || role == ROLE_B)
                    pr.role = role;
            }
            if (pr.count_type != PLY_NONE && is_face &&
                (ph__token_is(name, nlen, "vertex_indices") ||
                 ph__token_is(name, nlen, "vertex_index"))) {
                if (!type_is_integer(pr.type))
                    return header_error(r, "face indices must have an integer type", ttok, tlen);
                pr.role = ROLE_INDICES;
            }
            ply_property *slot = ph__array_grow(&r->b.alloc, &r->props, sizeof pr, 1);
            if (!slot)
                return ph__builder_oom(&r->b);
            *slot = pr;
            el->props++;
        } else {
            return header_error(r, "unknown header line", tok, len);
        }
        if (!ph__text_at_line_end(t))
            return ph__source_error(&r->src, PH_ERROR_PARSE, "junk at the end of a header line");
    }
}

/* -------------------------------------------------------------------- body */

static ph_status binary_error(ply_reader *r, const char *what)
{
    r->src.line = 0;
    r->src.offset = (uint64_t)(r->p - r->base);
    return ph__source_error(&r->src, PH_ERROR_PARSE, "%s", what);
}

static double decode(const unsigned char *p, ply_type t, bool big)
{
    unsigned char b[8];
    const size_t n = type_size(t);
    for (size_t i = 0; i < n; i++)
        b[i] = big ? p[n - 1 - i] : p[i];
    uint64_t u = 0;
    for (size_t i = n; i-- > 0;)
        u = u << 8 | b[i];
    switch (t) {
    case PLY_INT8: return (double)(int8_t)(uint8_t)u;
    case PLY_UINT8: return (double)(uint8_t)u;
    case PLY_INT16: return (double)(int16_t)(uint16_t)u;
    case PLY_UINT16: return (double)(uint16_t)u;
    case PLY_INT32: return (double)(int32_t)(uint32_t)u;
    case PLY_UINT32: return (double)(uint32_t)u;
    case PLY_FLOAT32: {
        const uint32_t w = (uint32_t)u;
        float f;
        memcpy(&f, &w, sizeof f);
        return (double)f;
    }
    case PLY_FLOAT64: {
        double d;
        memcpy(&d, &u, sizeof d);
        return d;
    }
    case PLY_NONE: break;
    }
    return 0.0;
}

/* Reads one value of type t; integer types must hold integers. */
static ph_status read_value(ply_reader *r, ply_type t, const char *what, double *out)
{
    if (r->format == PLY_ASCII) {
        const char *tok;
        size_t len;
        bool integer;
        if (!ph__text_token_any(&r->text, &tok, &len))
            return ph__source_error(&r->src, PH_ERROR_PARSE, "the file ends inside %s", what);
        if (!ph__parse_number(tok, len, out, &integer) || (type_is_integer(t) && !integer))
            return ph__source_error(&r->src, PH_ERROR_PARSE, "malformed %s '%s' in %s",
                                    type_is_integer(t) ? "integer" : "number",
                                    ph__quote(tok, len).s, what);
        return PH_OK;
    }
    const size_t n = type_size(t);
    if ((size_t)(r->end - r->p) < n)
        return binary_error(r, "the file ends inside an element");
    *out = decode(r->p, t, r->format == PLY_BE);
    r->p += n;
    return PH_OK;
}

/* Steps over count items of type t (a list the loader does not use). */
static ph_status skip_items(ply_reader *r, ply_type t, uint64_t count, const char *what)
{
    if (r->format != PLY_ASCII) {
        const uint64_t left = (uint64_t)(r->end - r->p);
        if (count > left / type_size(t))
            return binary_error(r, "a list runs past the end of the file");
        r->p += count * type_size(t);
        return PH_OK;
    }
    for (uint64_t i = 0; i < count; i++) {
        double v;
        ph_status st = read_value(r, t, what, &v);
        if (st != PH_OK)
            return st;
    }
    return PH_OK;
}

#define PH__PLY_MAX_LIST_COUNT 9007199254740992.0 /* 2^53 */

static ph_status read_list_count(ply_reader *r, const ply_property *pr, const char *what,
                                 uint64_t *count)
{
    double v;
    const unsigned char *at = r->p;
    ph_status st = read_value(r, pr->count_type, what, &v);
    if (st != PH_OK)
        return st;
    if (v < 0) {
        r->p = at;
        return r->format == PLY_ASCII
                   ? ph__source_error(&r->src, PH_ERROR_PARSE, "negative list length %.0f in %s",
                                      v, what)
                   : binary_error(r, "negative list length");
    }
    /* A float count type (or an ascii "1e80") can hold NaN or values no
     * uint64 holds; converting those is undefined (found by fuzzing). Every
     * real count is far below 2^53, where doubles are still exact integers. */
    if (!(v <= PH__PLY_MAX_LIST_COUNT) || v != floor(v)) {
        r->p = at;
        return r->format == PLY_ASCII
                   ? ph__source_error(&r->src, PH_ERROR_PARSE, "list length %g in %s is not a count",
                                      v, what)
                   : binary_error(r, "list length is not a count");
    }
    *count = (uint64_t)v;
    return PH_OK;
}

/* The element's properties; NULL when it has none (a header may declare no
 * property at all, and then the array is NULL: no arithmetic on it). */
static const ply_property *element_props(const ply_reader *r, const ply_element *el)
{
    return el->props ? (const ply_property *)r->props.data + el->first : NULL;
}

static ph_status read_vertices(ply_reader *r, const ply_element *el)
{
    const ply_property *props = element_props(r, el);
    bool has[ROLE_COUNT_] = { false };
    ply_type types[ROLE_COUNT_] = { PLY_NONE };
    for (size_t i = 0; i < el->props; i++) {
        has[props[i].role] = true;
        types[props[i].role] = props[i].type;
    }
    if (!has[ROLE_X] || !has[ROLE_Y] || !has[ROLE_Z])
        return ph__source_error(&r->src, PH_ERROR_PARSE,
                                "element 'vertex' lacks one of the properties x, y, z");
    const bool normals = has[ROLE_NX] && has[ROLE_NY] && has[ROLE_NZ];
    const bool colors = has[ROLE_R] && has[ROLE_G] && has[ROLE_B];
    ply_role ru = ROLE_NONE, rv = ROLE_NONE;
    if (has[ROLE_U] && has[ROLE_V]) {
        ru = ROLE_U;
        rv = ROLE_V;
    } else if (has[ROLE_S] && has[ROLE_T]) {
        ru = ROLE_S;
        rv = ROLE_T;
    } else if (has[ROLE_TU] && has[ROLE_TV]) {
        ru = ROLE_TU;
        rv = ROLE_TV;
    }
    ph_status st;
    for (uint64_t v = 0; v < el->count; v++) {
        double val[ROLE_COUNT_] = { 0.0 };
        r->src.offset = (uint64_t)(r->p - r->base);
        for (size_t i = 0; i < el->props; i++) {
            const ply_property *pr = &props[i];
            if (pr->count_type != PLY_NONE) {
                uint64_t n = 0;
                if ((st = read_list_count(r, pr, "a vertex", &n)) != PH_OK ||
                    (st = skip_items(r, pr->type, n, "a vertex")) != PH_OK)
                    return st;
                continue;
            }
            if ((st = read_value(r, pr->type, "a vertex", &val[pr->role])) != PH_OK)
                return st;
        }
        if ((st = ph__builder_vertex(&r->b, (float)val[ROLE_X], (float)val[ROLE_Y],
                                     (float)val[ROLE_Z])) != PH_OK)
            return st;
        if (normals && (st = ph__builder_normal(&r->b, (float)val[ROLE_NX], (float)val[ROLE_NY],
                                                (float)val[ROLE_NZ])) != PH_OK)
            return st;
        if (ru != ROLE_NONE &&
            (st = ph__builder_uv(&r->b, (float)val[ru], (float)val[rv])) != PH_OK)
            return st;
        if (colors) {
            float rgb[3];
            for (int k = 0; k < 3; k++) {
                const ply_role role = (ply_role)(ROLE_R + k);
                const double c = val[role];
                rgb[k] = (float)(type_is_integer(types[role]) ? c / PH__COLOR_INT_SCALE : c);
            }
            if ((st = ph__builder_vertex_color(&r->b, rgb)) != PH_OK)
                return st;
        }
    }
    return PH_OK;
}

static ph_status read_faces(ply_reader *r, const ply_element *el)
{
    const ply_property *props = element_props(r, el);
    bool has[ROLE_COUNT_] = { false };
    ply_type types[ROLE_COUNT_] = { PLY_NONE };
    for (size_t i = 0; i < el->props; i++) {
        has[props[i].role] = true;
        types[props[i].role] = props[i].type;
    }
    if (!has[ROLE_INDICES])
        return ph__source_error(&r->src, PH_ERROR_PARSE,
                                "element 'face' has no list 'vertex_indices' or 'vertex_index'");
    const bool colors = has[ROLE_R] && has[ROLE_G] && has[ROLE_B];
    const size_t nv = r->vertex_count;
    ph_status st;
    for (uint64_t f = 0; f < el->count; f++) {
        double val[ROLE_COUNT_] = { 0.0 };
        for (size_t i = 0; i < el->props; i++) {
            const ply_property *pr = &props[i];
            if (pr->role != ROLE_INDICES && pr->count_type != PLY_NONE) {
                uint64_t n = 0;
                if ((st = read_list_count(r, pr, "a face", &n)) != PH_OK ||
                    (st = skip_items(r, pr->type, n, "a face")) != PH_OK)
                    return st;
                continue;
            }
            if (pr->role != ROLE_INDICES) {
                if ((st = read_value(r, pr->type, "a face", &val[pr->role])) != PH_OK)
                    return st;
                continue;
            }
            const unsigned char *at = r->p;
            uint64_t n = 0;
            if ((st = read_list_count(r, pr, "a face", &n)) != PH_OK)
                return st;
            if (n < 3 || n > PH_MESH_MAX_FACE_DEGREE) {
                r->p = at;
                r->src.offset = (uint64_t)(at - r->base);
                return ph__source_error(&r->src, n < 3 ? PH_ERROR_PARSE : PH_ERROR_LIMIT,
                                        "face %llu has %llu vertices (%s)", (unsigned long long)f,
                                        (unsigned long long)n,
                                        n < 3 ? "at least 3 needed" : "too many");
            }
            if (r->format != PLY_ASCII && (uint64_t)(r->end - r->p) < n * type_size(pr->type))
                return binary_error(r, "a face runs past the end of the file");
            for (uint64_t k = 0; k < n; k++) {
                double v;
                at = r->p;
                if ((st = read_value(r, pr->type, "a face", &v)) != PH_OK)
                    return st;
                if (v < 0 || v >= (double)nv) {
                    r->p = at;
                    r->src.offset = (uint64_t)(at - r->base);
                    return ph__source_error(&r->src, PH_ERROR_PARSE,
                                            "face index %.0f out of range (%zu vertices)", v, nv);
                }
                if ((st = ph__builder_corner(&r->b, (uint32_t)v, PH_INDEX_NONE, PH_INDEX_NONE)) !=
                    PH_OK)
                    return st;
            }
            if ((st = ph__builder_end_face(&r->b)) != PH_OK)
                return st;
        }
        if (colors) {
            float rgb[3];
            for (int k = 0; k < 3; k++) {
                const ply_role role = (ply_role)(ROLE_R + k);
                rgb[k] = (float)(type_is_integer(types[role]) ? val[role] / PH__COLOR_INT_SCALE
                                                              : val[role]);
            }
            if ((st = ph__builder_face_color(&r->b, rgb)) != PH_OK)
                return st;
        }
    }
    return PH_OK;
}

static ph_status skip_element(ply_reader *r, const ply_element *el)
{
    const ply_property *props = element_props(r, el);
    size_t fixed = 0;
    bool lists = false;
    for (size_t i = 0; i < el->props; i++) {
        lists |= props[i].count_type != PLY_NONE;
        fixed += type_size(props[i].type);
    }
    if (r->format != PLY_ASCII && !lists) { /* one step over all instances */
        if (el->count > (uint64_t)(r->end - r->p) / fixed)
            return binary_error(r, "an element runs past the end of the file");
        r->p += el->count * fixed;
        return PH_OK;
    }
    ph_status st;
    for (uint64_t i = 0; i < el->count; i++)
        for (size_t k = 0; k < el->props; k++) {
            uint64_t n = 1;
            if (props[k].count_type != PLY_NONE &&
                (st = read_list_count(r, &props[k], "an element", &n)) != PH_OK)
                return st;
            if ((st = skip_items(r, props[k].type, n, "an element")) != PH_OK)
                return st;
        }
    return PH_OK;
}

/* The fewest bytes one instance can take: each ascii value needs a digit and a
 * separator; each binary scalar its size, each list at least its count. */
static uint64_t min_instance_bytes(const ply_reader *r, const ply_element *el)
{
    uint64_t n = 0;
    const ply_property *props = element_props(r, el);
    for (size_t i = 0; i < el->props; i++) {
        if (r->format == PLY_ASCII)
            n += 2;
        else
            n += type_size(props[i].count_type != PLY_NONE ? props[i].count_type : props[i].type);
    }
    return n;
}

static ph_status check_counts(ply_reader *r, size_t *faces)
{
    const ply_element *els = r->elements.data;
    const uint64_t left = (uint64_t)(r->text.end - r->text.p) + (r->format == PLY_ASCII);
    const size_t header_end_line = r->src.line;
    uint64_t need = 0;
    bool seen_vertex = false, seen_face = false;
    *faces = 0;
    for (size_t i = 0; i < r->elements.count; i++) {
        const ply_element *el = &els[i];
        const uint64_t per = min_instance_bytes(r, el);
        const bool vertex = ph__token_is(el->name, el->name_len, "vertex");
        const bool face = ph__token_is(el->name, el->name_len, "face");
        r->src.line = el->line;
        if ((vertex || face) && el->count > PH__MESH_MAX_COUNT)
            return ph__source_error(&r->src, PH_ERROR_LIMIT, "%llu %s (at most %zu)",
                                    (unsigned long long)el->count, vertex ? "vertices" : "faces",
                                    PH__MESH_MAX_COUNT);
        if ((vertex && seen_vertex) || (face && seen_face))
            return ph__source_error(&r->src, PH_ERROR_PARSE, "the header has two '%s' elements",
                                    vertex ? "vertex" : "face");
        seen_vertex |= vertex;
        seen_face |= face;
        if (vertex)
            r->vertex_count = (size_t)el->count;
        if (face)
            *faces = (size_t)el->count;
        if (per == 0)
            continue; /* no properties: instances take no bytes and are never read */
        if (el->count > (left - need) / per)
            return ph__source_error(&r->src, PH_ERROR_PARSE,
                                    "the header claims %llu '%.*s' elements, more than the %llu "
                                    "bytes that follow can hold",
                                    (unsigned long long)el->count, (int)el->name_len, el->name,
                                    (unsigned long long)(left - (r->format == PLY_ASCII)));
        need += el->count * per;
    }
    r->src.line = header_end_line;
    return PH_OK;
}

ph_status ph_mesh_load_ply_memory(const void *data, size_t size, const ph_mesh_load_options *opt,
                                  ph_mesh *out, ph_error *err)
{
    if (out)
        memset(out, 0, sizeof *out);
    ply_reader r;
    memset(&r, 0, sizeof r);
    r.src.file = opt && opt->file_name ? opt->file_name : "";
    r.src.err = err;
    if (!out || (!data && size))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "%s is NULL", out ? "data" : "out");
    ph_status st = ph__builder_init(&r.b, opt, &r.src);
    if (st != PH_OK)
        goto done;
    r.src.line = 1;
    const char *text = data;
    r.text.p = text;
    r.text.end = text + size;
    r.text.src = &r.src;
    if ((st = parse_header(&r)) != PH_OK)
        goto done;
    size_t faces;
    if ((st = check_counts(&r, &faces)) != PH_OK)
        goto done;
    /* Faces of unknown degree: reserve for triangles, the common case. */
    if ((st = ph__builder_reserve(&r.b, r.vertex_count, faces, 3 * faces)) != PH_OK)
        goto done;
    r.base = data;
    r.p = (const unsigned char *)r.text.p;
    r.end = r.base + size;
    r.src.line = r.format == PLY_ASCII ? r.src.line + 1 : 0;
    const ply_element *els = r.elements.data;
    for (size_t i = 0; i < r.elements.count && st == PH_OK; i++) {
        const ply_element *el = &els[i];
        const bool vertex = ph__token_is(el->name, el->name_len, "vertex");
        /* Instances without properties take no bytes and are skipped, but
         * vertices must have x, y and z (which read_vertices reports). */
        if (el->props == 0 && !(vertex && el->count > 0))
            continue;
        if (vertex)
            st = read_vertices(&r, el);
        else if (ph__token_is(el->name, el->name_len, "face"))
            st = read_faces(&r, el);
        else
            st = skip_element(&r, el);
    }
    /* Data after the last element is ignored, as other readers do. */
done:
    ph__array_free(&r.b.alloc, &r.elements, sizeof(ply_element));
    ph__array_free(&r.b.alloc, &r.props, sizeof(ply_property));
    if (st == PH_OK) {
        r.src.line = 0;
        r.src.offset = 0;
        return ph__builder_finish(&r.b, out);
    }
    ph__builder_free(&r.b);
    return st;
}
