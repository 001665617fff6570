/*
 * obj.c - Wavefront OBJ and MTL reader, after the format's own description
 * ("Object Files (.obj)", Wavefront Advanced Visualizer manual, appendix B1,
 * and "Material Library File (.mtl)", appendix B1 part 2). Polygonal geometry
 * only: v (with the common "x y z r g b" colour extension), vt, vn, f, the
 * grouping statements o and g, and the material statements mtllib / usemtl
 * with newmtl / Kd from the library. Free-form geometry and display attributes
 * are skipped. Every index is resolved and range-checked as its face is read.
 */
#include "io/internal.h"

#include <string.h>

#define PH__OBJ_MAX_V_NUMBERS 7 /* the most numbers a v statement may carry (x y z w r g b) */
#define PH__UTF8_BOM "\xEF\xBB\xBF"

typedef struct obj_reader {
    ph__mesh_builder            b;
    ph__source                  src;
    const ph_mesh_load_options *opt;
} obj_reader;

static void skip_bom(ph__text *t)
{
    if (t->end - t->p >= 3 && memcmp(t->p, PH__UTF8_BOM, 3) == 0)
        t->p += 3;
}

/* Reads up to max numbers from the rest of the line; *n is how many. */
static ph_status read_numbers(ph__text *t, const char *what, double *v, size_t max, size_t *n)
{
    const char *tok;
    size_t len;
    *n = 0;
    while (ph__text_token(t, &tok, &len)) {
        if (*n == max)
            return ph__source_error(t->src, PH_ERROR_PARSE, "'%s' has more than %zu numbers",
                                    what, max);
        bool integer;
        if (!ph__parse_number(tok, len, &v[*n], &integer))
            return ph__source_error(t->src, PH_ERROR_PARSE, "malformed number '%s' in '%s'",
                                    ph__quote(tok, len).s, what);
        (*n)++;
    }
    return PH_OK;
}

/* Resolves a 1-based or negative (relative) OBJ index against count elements. */
static ph_status resolve(ph__source *src, const char *tok, size_t len, size_t count,
                         const char *what, const char *unit, uint32_t *out)
{
    int64_t i;
    if (!ph__parse_int(tok, len, &i))
        return ph__source_error(src, PH_ERROR_PARSE, "malformed %s index '%s'", what,
                                ph__quote(tok, len).s);
    if (i > 0 && (uint64_t)i <= (uint64_t)count) {
        *out = (uint32_t)(i - 1);
        return PH_OK;
    }
    if (i < 0 && (uint64_t)(-(i + 1)) < (uint64_t)count) { /* -(i+1) cannot overflow */
        *out = (uint32_t)(count - (size_t)(-(i + 1)) - 1);
        return PH_OK;
    }
    if (i == 0)
        return ph__source_error(src, PH_ERROR_PARSE,
                                "%s index 0 is invalid (OBJ indices start at 1)", what);
    return ph__source_error(src, PH_ERROR_PARSE, "%s index %lld out of range (%zu %s)", what,
                            (long long)i, count, unit);
}

/* One corner: v, v/vt, v//vn or v/vt/vn. */
static ph_status read_corner(obj_reader *r, const char *tok, size_t len)
{
    const char *parts[3] = { tok, NULL, NULL };
    size_t lens[3] = { len, 0, 0 };
    size_t n = 1;
    for (size_t i = 0; i < len; i++) {
        if (tok[i] != '/')
            continue;
        if (n == 3)
            return ph__source_error(&r->src, PH_ERROR_PARSE, "malformed face corner '%s'",
                                    ph__quote(tok, len).s);
        lens[n - 1] = (size_t)(tok + i - parts[n - 1]);
        parts[n] = tok + i + 1;
        lens[n] = (size_t)(tok + len - parts[n]);
        n++;
    }
    if (lens[0] == 0 || (n == 2 && lens[1] == 0) || (n == 3 && lens[2] == 0))
        return ph__source_error(&r->src, PH_ERROR_PARSE, "malformed face corner '%s'",
                                ph__quote(tok, len).s);
    uint32_t v, vt = PH_INDEX_NONE, vn = PH_INDEX_NONE;
    ph_status st = resolve(&r->src, parts[0], lens[0], ph__builder_vertex_count(&r->b), "face",
                           "vertices", &v);
    if (st == PH_OK && n >= 2 && lens[1] > 0)
        st = resolve(&r->src, parts[1], lens[1], r->b.uvs.count, "texture coordinate",
                     "texture coordinates", &vt);
    if (st == PH_OK && n == 3)
        st = resolve(&r->src, parts[2], lens[2], r->b.normals.count, "normal", "normals",
                     &vn);
    if (st != PH_OK)
        return st;
    return ph__builder_corner(&r->b, v, vt, vn);
}

/* The name after o, g, usemtl: the rest of the line, without a trailing comment. */
static void read_name(ph__text *t, const char **s, size_t *len)
{
    ph__text_rest(t, s, len);
    const char *hash = memchr(*s, '#', *len);
    if (hash) {
        *len = (size_t)(hash - *s);
        while (*len > 0 && ((*s)[*len - 1] == ' ' || (*s)[*len - 1] == '\t'))
            (*len)--;
    }
}

static ph_status parse_mtl(obj_reader *r, const char *name, const char *data, size_t size)
{
    ph__source src = { name, r->src.err, 1, 0 };
    ph__source *saved = r->b.src;
    r->b.src = &src;
    ph__text t = { data, data + size, &src, '#', true };
    skip_bom(&t);
    ph_status st = PH_OK;
    uint32_t current = PH_INDEX_NONE;
    do {
        const char *kw;
        size_t kwlen;
        if (!ph__text_token(&t, &kw, &kwlen))
            continue;
        if (ph__token_is(kw, kwlen, "newmtl")) {
            const char *s;
            size_t len;
            read_name(&t, &s, &len);
            if (len == 0) {
                st = ph__source_error(&src, PH_ERROR_PARSE, "'newmtl' without a name");
                break;
            }
            if ((st = ph__builder_material(&r->b, s, len, &current)) != PH_OK)
                break;
        } else if (ph__token_is(kw, kwlen, "Kd")) {
            const char *tok;
            size_t len;
            /* "Kd spectral file" and "Kd xyz x y z" have no RGB: skipped. */
            const char *save = t.p;
            if (ph__text_token(&t, &tok, &len) &&
                (ph__token_is(tok, len, "spectral") || ph__token_is(tok, len, "xyz")))
                continue;
            t.p = save;
            double v[3];
            size_t n;
            if ((st = read_numbers(&t, "Kd", v, 3, &n)) != PH_OK)
                break;
            if (n != 1 && n != 3) {
                st = ph__source_error(&src, PH_ERROR_PARSE, "'Kd' needs 3 numbers, got %zu", n);
                break;
            }
            if (current == PH_INDEX_NONE) {
                st = ph__source_error(&src, PH_ERROR_PARSE, "'Kd' before any 'newmtl'");
                break;
            }
            ph_material *m = (ph_material *)r->b.materials.data + current;
            for (int i = 0; i < 3; i++)
                m->kd[i] = (float)v[n == 3 ? i : 0];
        }
    } while (ph__text_next_line(&t));
    r->b.src = saved;
    return st;
}

/* Tries one library name through the resolver; *found tells whether it existed. */
static ph_status load_mtl(obj_reader *r, const char *s, size_t len, bool *found)
{
    *found = false;
    char *name = ph__alloc(&r->b.alloc, len + 1);
    if (!name)
        return ph__builder_oom(&r->b);
    memcpy(name, s, len);
    name[len] = '\0';
    size_t size = 0;
    const void *data = r->opt->mtl_resolve(r->opt->mtl_user, name, &size);
    ph_status st = PH_OK;
    if (data) {
        *found = true;
        st = parse_mtl(r, name, data, size);
        if (r->opt->mtl_release)
            r->opt->mtl_release(r->opt->mtl_user, data, size);
    }
    ph__free(&r->b.alloc, name, len + 1);
    return st;
}

static ph_status statement_mtllib(obj_reader *r, ph__text *t)
{
    const char *s;
    size_t len;
    read_name(t, &s, &len);
    if (!r->opt || !r->opt->mtl_resolve || len == 0)
        return PH_OK;
    /* The format allows several names on one line, and exporters also write
     * names with spaces: try the whole rest first, then each word. */
    bool found;
    ph_status st = load_mtl(r, s, len, &found);
    if (st != PH_OK || found || !memchr(s, ' ', len))
        return st;
    ph__source sub_src = r->src;
    ph__text words = { s, s + len, &sub_src, 0, false };
    const char *w;
    size_t wl;
    while (ph__text_token(&words, &w, &wl))
        if ((st = load_mtl(r, w, wl, &found)) != PH_OK)
            return st;
    return PH_OK;
}

static ph_status statement(obj_reader *r, ph__text *t, const char *kw, size_t kwlen)
{
    ph__mesh_builder *b = &r->b;
    double v[PH__OBJ_MAX_V_NUMBERS];
    size_t n;
    ph_status st;
    if (ph__token_is(kw, kwlen, "v")) {
        if ((st = read_numbers(t, "v", v, PH__OBJ_MAX_V_NUMBERS, &n)) != PH_OK)
            return st;
        if (n != 3 && n != 4 && n != 6 && n != 7)
            return ph__source_error(&r->src, PH_ERROR_PARSE,
                                    "'v' needs 3 numbers (or x y z r g b), got %zu", n);
        if ((st = ph__builder_vertex(b, (float)v[0], (float)v[1], (float)v[2])) != PH_OK)
            return st;
        if (n >= 6) {
            const float rgb[3] = { (float)v[n - 3], (float)v[n - 2], (float)v[n - 1] };
            return ph__builder_vertex_color(b, rgb);
        }
        return PH_OK;
    }
    if (ph__token_is(kw, kwlen, "vt")) {
        if ((st = read_numbers(t, "vt", v, 3, &n)) != PH_OK)
            return st;
        if (n == 0)
            return ph__source_error(&r->src, PH_ERROR_PARSE, "'vt' needs 1 to 3 numbers, got 0");
        return ph__builder_uv(b, (float)v[0], n > 1 ? (float)v[1] : 0.0f);
    }
    if (ph__token_is(kw, kwlen, "vn")) {
        if ((st = read_numbers(t, "vn", v, 3, &n)) != PH_OK)
            return st;
        if (n != 3)
            return ph__source_error(&r->src, PH_ERROR_PARSE, "'vn' needs 3 numbers, got %zu", n);
        return ph__builder_normal(b, (float)v[0], (float)v[1], (float)v[2]);
    }
    if (ph__token_is(kw, kwlen, "f")) {
        const char *tok;
        size_t len;
        const size_t line = r->src.line; /* a continued face is reported where it starts */
        while (ph__text_token(t, &tok, &len)) {
            if ((st = read_corner(r, tok, len)) != PH_OK)
                return st;
        }
        const size_t end_line = r->src.line;
        r->src.line = line;
        st = ph__builder_end_face(b);
        r->src.line = end_line;
        return st;
    }
    if (ph__token_is(kw, kwlen, "o") || ph__token_is(kw, kwlen, "g")) {
        const char *s;
        size_t len;
        read_name(t, &s, &len);
        if (len == 0) {
            s = "default";
            len = 7;
        }
        return ph__builder_use_group(b, s, len);
    }
    if (ph__token_is(kw, kwlen, "usemtl")) {
        const char *s;
        size_t len;
        read_name(t, &s, &len);
        if (len == 0)
            return ph__source_error(&r->src, PH_ERROR_PARSE, "'usemtl' without a name");
        return ph__builder_material(b, s, len, &b->current_material);
    }
    if (ph__token_is(kw, kwlen, "mtllib"))
        return statement_mtllib(r, t);
    return PH_OK; /* l, p, s, vp, curves, display attributes: not polygon geometry */
}

/* face_colors from the materials' Kd, once every material is known (a library
 * may come after the usemtl that names its material). */
static ph_status colour_faces(ph__mesh_builder *b)
{
    if (!b->has_face_material)
        return PH_OK;
    const size_t n = ph__builder_face_count(b);
    float *c = ph__array_grow(&b->alloc, &b->face_colors, 3 * sizeof(float), n);
    if (!c)
        return ph__builder_oom(b);
    b->has_face_colors = true;
    const uint32_t *fm = b->face_material.data;
    const ph_material *m = b->materials.data;
    for (size_t f = 0; f < n; f++)
        for (int i = 0; i < 3; i++)
            c[3 * f + i] = fm[f] == PH_INDEX_NONE ? PH_MESH_DEFAULT_COLOR : m[fm[f]].kd[i];
    return PH_OK;
}

ph_status ph_mesh_load_obj_memory(const void *data, size_t size, const ph_mesh_load_options *opt,
                                  ph_mesh *out, ph_error *err)
{
    if (out)
        memset(out, 0, sizeof *out);
    obj_reader r;
    r.opt = opt;
    r.src.file = opt && opt->file_name ? opt->file_name : "";
    r.src.err = err;
    r.src.line = 0;
    r.src.offset = 0;
    if (!out || (!data && size))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "%s is NULL", out ? "data" : "out");
    ph_status st = ph__builder_init(&r.b, opt, &r.src);
    if (st != PH_OK) {
        ph__builder_free(&r.b);
        return st;
    }
    r.src.line = 1;
    const char *p = data;
    ph__text t = { p, p + size, &r.src, '#', true };
    skip_bom(&t);
    if (size)
        do {
            const char *kw;
            size_t kwlen;
            if (!ph__text_token(&t, &kw, &kwlen))
                continue;
            if ((st = statement(&r, &t, kw, kwlen)) != PH_OK)
                break;
        } while (ph__text_next_line(&t));
    if (st == PH_OK)
        st = colour_faces(&r.b);
    if (st == PH_OK) {
        /* Normals or uvs that no corner uses are not per-vertex attributes. */
        if (!r.b.has_corner_normal)
            ph__array_free(&r.b.alloc, &r.b.normals, 3 * sizeof(float));
        if (!r.b.has_corner_uv)
            ph__array_free(&r.b.alloc, &r.b.uvs, 2 * sizeof(float));
        r.src.line = 0;
        return ph__builder_finish(&r.b, out);
    }
    ph__builder_free(&r.b);
    return st;
}
