/*
 * off.c - Geomview OFF reader, after the OFF page of the Geomview manual
 * (section 4.2.2 "OFF Files"): the header keyword [ST][C][N][4][n]OFF, a counts
 * line, one vertex per line (x y z, then normal, colour and texture
 * coordinates as the prefixes say) and one face per line ("n i0 .. in-1" and an
 * optional colour). The counts in the header are checked against the bytes
 * that follow before anything is allocated for them.
 */
#include "io/internal.h"

#include <string.h>

#define PH__OFF_MIN_VERTEX_BYTES 6u /* "0 0 0\n": three numbers and their separators */
#define PH__OFF_MIN_FACE_BYTES 8u   /* "3 0 1 2\n" */
#define PH__OFF_MAX_VERTEX_NUMBERS 12u /* x y z + normal 3 + colour 4 + texture 2 */
#define PH__OFF_MAX_FACE_COLOR 4u      /* r g b a */
#define PH__COLOR_INT_SCALE 255.0      /* integer colour components run 0..255 */

typedef struct off_header {
    bool texture; /* ST */
    bool color;   /* C */
    bool normal;  /* N */
    bool four;    /* 4: homogeneous coordinates */
    bool ndim;    /* n: the dimension follows */
} off_header;

static bool parse_keyword(const char *t, size_t n, off_header *h)
{
    memset(h, 0, sizeof *h);
    size_t i = 0;
    if (n - i >= 2 && t[i] == 'S' && t[i + 1] == 'T') {
        h->texture = true;
        i += 2;
    }
    if (i < n && t[i] == 'C') {
        h->color = true;
        i++;
    }
    if (i < n && t[i] == 'N') {
        h->normal = true;
        i++;
    }
    if (i < n && t[i] == '4') {
        h->four = true;
        i++;
    }
    if (i < n && t[i] == 'n') {
        h->ndim = true;
        i++;
    }
    return n - i == 3 && memcmp(t + i, "OFF", 3) == 0;
}

/* A colour from 3 or 4 components: integers mean 0..255, anything else 0..1. */
static void to_color(const double *v, const bool *integer, float rgb[3])
{
    const bool ints = integer[0] && integer[1] && integer[2];
    for (int i = 0; i < 3; i++)
        rgb[i] = (float)(ints ? v[i] / PH__COLOR_INT_SCALE : v[i]);
}

static ph_status read_count(ph__source *src, ph__text *t, const char *what, bool any,
                            size_t *out)
{
    const char *tok;
    size_t len;
    int64_t v;
    if (!(any ? ph__text_token_any(t, &tok, &len) : ph__text_token(t, &tok, &len)))
        return ph__source_error(src, PH_ERROR_PARSE, "missing %s count in the counts line", what);
    if (!ph__parse_int(tok, len, &v) || v < 0)
        return ph__source_error(src, PH_ERROR_PARSE, "malformed %s count '%s'", what,
                                ph__quote(tok, len).s);
    if ((uint64_t)v > PH__MESH_MAX_COUNT)
        return ph__source_error(src, PH_ERROR_LIMIT, "%lld %s (at most %zu)", (long long)v, what,
                                PH__MESH_MAX_COUNT);
    *out = (size_t)v;
    return PH_OK;
}

static ph_status read_vertex(ph__mesh_builder *b, ph__text *t, const off_header *h, size_t i,
                             size_t nv)
{
    ph__source *src = b->src;
    const char *tok;
    size_t len;
    double v[PH__OFF_MAX_VERTEX_NUMBERS];
    bool integer[PH__OFF_MAX_VERTEX_NUMBERS];
    size_t n = 0;
    if (!ph__text_token_any(t, &tok, &len))
        return ph__source_error(src, PH_ERROR_PARSE,
                                "expected %zu vertices, the file ends after %zu", nv, i);
    do {
        if (n == PH__OFF_MAX_VERTEX_NUMBERS)
            return ph__source_error(src, PH_ERROR_PARSE, "vertex %zu has too many numbers", i);
        if (!ph__parse_number(tok, len, &v[n], &integer[n]))
            return ph__source_error(src, PH_ERROR_PARSE, "malformed number '%s' in vertex %zu",
                                    ph__quote(tok, len).s, i);
        n++;
    } while (ph__text_token(t, &tok, &len));
    const size_t base = 3 + (h->normal ? 3u : 0u) + (h->texture ? 2u : 0u);
    const size_t ncolor = n >= base ? n - base : 0;
    if (n < base || (h->color && ncolor != 3 && ncolor != 4) || (!h->color && ncolor != 0))
        return ph__source_error(src, PH_ERROR_PARSE,
                                "vertex %zu has %zu numbers, expected %zu%s", i, n, base,
                                h->color ? " + 3 or 4 colour components" : "");
    ph_status st = ph__builder_vertex(b, (float)v[0], (float)v[1], (float)v[2]);
    size_t k = 3;
    if (st == PH_OK && h->normal) {
        st = ph__builder_normal(b, (float)v[k], (float)v[k + 1], (float)v[k + 2]);
        k += 3;
    }
    if (st == PH_OK && h->color) {
        float rgb[3];
        to_color(v + k, integer + k, rgb);
        st = ph__builder_vertex_color(b, rgb);
        k += ncolor;
    }
    if (st == PH_OK && h->texture)
        st = ph__builder_uv(b, (float)v[k], (float)v[k + 1]);
    return st;
}

static ph_status read_face(ph__mesh_builder *b, ph__text *t, size_t i, size_t nf, size_t nv)
{
    ph__source *src = b->src;
    const char *tok;
    size_t len;
    int64_t k;
    if (!ph__text_token_any(t, &tok, &len))
        return ph__source_error(src, PH_ERROR_PARSE, "expected %zu faces, the file ends after %zu",
                                nf, i);
    if (!ph__parse_int(tok, len, &k) || k < 0)
        return ph__source_error(src, PH_ERROR_PARSE, "malformed vertex count '%s' of face %zu",
                                ph__quote(tok, len).s, i);
    if (k < 3)
        return ph__source_error(src, PH_ERROR_PARSE,
                                "face %zu has %lld vertices (at least 3 needed)",
                                i, (long long)k);
    if (k > (int64_t)PH_MESH_MAX_FACE_DEGREE)
        return ph__source_error(src, PH_ERROR_LIMIT, "face %zu has %lld vertices (at most %u)", i,
                                (long long)k, PH_MESH_MAX_FACE_DEGREE);
    ph_status st;
    for (int64_t j = 0; j < k; j++) {
        int64_t v;
        if (!ph__text_token(t, &tok, &len))
            return ph__source_error(src, PH_ERROR_PARSE,
                                    "face %zu: the line ends after %lld of its %lld vertex indices",
                                    i, (long long)j, (long long)k);
        if (!ph__parse_int(tok, len, &v))
            return ph__source_error(src, PH_ERROR_PARSE, "malformed face index '%s'",
                                    ph__quote(tok, len).s);
        if (v < 0 || (uint64_t)v >= (uint64_t)nv)
            return ph__source_error(src, PH_ERROR_PARSE,
                                    "face index %lld out of range (%zu vertices)",
                                    (long long)v, nv);
        if ((st = ph__builder_corner(b, (uint32_t)v, PH_INDEX_NONE, PH_INDEX_NONE)) != PH_OK)
            return st;
    }
    if ((st = ph__builder_end_face(b)) != PH_OK)
        return st;
    double c[PH__OFF_MAX_FACE_COLOR];
    bool integer[PH__OFF_MAX_FACE_COLOR];
    size_t n = 0;
    while (ph__text_token(t, &tok, &len)) {
        if (n == PH__OFF_MAX_FACE_COLOR || !ph__parse_number(tok, len, &c[n], &integer[n]))
            return ph__source_error(src, PH_ERROR_PARSE,
                                    "face %zu: unexpected '%s' after the vertex indices", i,
                                    ph__quote(tok, len).s);
        n++;
    }
    if (n == 2)
        return ph__source_error(src, PH_ERROR_PARSE,
                                "face %zu: a colour needs 3 or 4 components, got 2", i);
    if (n >= 3) {
        float rgb[3];
        to_color(c, integer, rgb);
        return ph__builder_face_color(b, rgb);
    }
    return PH_OK; /* none, or one colour-map index, which is not kept */
}

ph_status ph_mesh_load_off_memory(const void *data, size_t size, const ph_mesh_load_options *opt,
                                  ph_mesh *out, ph_error *err)
{
    if (out)
        memset(out, 0, sizeof *out);
    ph__source src = { opt && opt->file_name ? opt->file_name : "", err, 0, 0 };
    if (!out || (!data && size))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "%s is NULL", out ? "data" : "out");
    ph__mesh_builder b;
    ph_status st = ph__builder_init(&b, opt, &src);
    if (st != PH_OK) {
        ph__builder_free(&b);
        return st;
    }
    src.line = 1;
    const char *p = data;
    ph__text t = { p, p + size, &src, '#', false };
    if (size >= 3 && memcmp(p, "\xEF\xBB\xBF", 3) == 0)
        t.p += 3;
    off_header h;
    const char *tok;
    size_t len;
    size_t nv = 0, nf = 0;
    if (!ph__text_token_any(&t, &tok, &len)) {
        st = ph__source_error(&src, PH_ERROR_PARSE, "empty file: expected an OFF header");
        goto fail;
    }
    if (parse_keyword(tok, len, &h)) {
        if (h.four || h.ndim) {
            st = ph__source_error(&src, PH_ERROR_UNSUPPORTED,
                                  "'%s': only 3D vertices are supported (no 4OFF or nOFF)",
                                  ph__quote(tok, len).s);
            goto fail;
        }
        const char *save = t.p;
        if (ph__text_token(&t, &tok, &len) && ph__token_is(tok, len, "BINARY")) {
            st = ph__source_error(&src, PH_ERROR_UNSUPPORTED, "binary OFF is not supported");
            goto fail;
        }
        t.p = save; /* some writers put the counts on the header line */
    } else {
        int64_t dummy;
        if (!ph__parse_int(tok, len, &dummy)) {
            st = ph__source_error(&src, PH_ERROR_PARSE,
                                  "not an OFF file: expected a header such as 'OFF', found '%s'",
                                  ph__quote(tok, len).s);
            goto fail;
        }
        memset(&h, 0, sizeof h);
        t.p = tok; /* a file without the optional header starts with its counts */
    }
    if ((st = read_count(&src, &t, "vertex", true, &nv)) != PH_OK ||
        (st = read_count(&src, &t, "face", false, &nf)) != PH_OK)
        goto fail;
    if (ph__text_token(&t, &tok, &len)) {
        int64_t ne;
        if (!ph__parse_int(tok, len, &ne) || ne < 0) {
            st = ph__source_error(&src, PH_ERROR_PARSE, "malformed edge count '%s'",
                                  ph__quote(tok, len).s);
            goto fail;
        }
        if (ph__text_token(&t, &tok, &len)) {
            st = ph__source_error(&src, PH_ERROR_PARSE, "unexpected '%s' after the counts",
                                  ph__quote(tok, len).s);
            goto fail;
        }
    }
    {
        /* Both counts are below 2^32, so the products fit in 64 bits. */
        const uint64_t need = (uint64_t)nv * PH__OFF_MIN_VERTEX_BYTES +
                              (uint64_t)nf * PH__OFF_MIN_FACE_BYTES;
        const uint64_t left = (uint64_t)(t.end - t.p) + 1; /* the last line needs no '\n' */
        if (need > left) {
            st = ph__source_error(&src, PH_ERROR_PARSE,
                                  "the header claims %zu vertices and %zu faces, but only %llu "
                                  "bytes follow",
                                  nv, nf, (unsigned long long)(left - 1));
            goto fail;
        }
    }
    if ((st = ph__builder_reserve(&b, nv, nf, 3 * nf)) != PH_OK)
        goto fail;
    for (size_t i = 0; i < nv; i++)
        if ((st = read_vertex(&b, &t, &h, i, nv)) != PH_OK)
            goto fail;
    for (size_t i = 0; i < nf; i++)
        if ((st = read_face(&b, &t, i, nf, nv)) != PH_OK)
            goto fail;
    /* What follows the faces (an edge list in some writers) is not used. */
    src.line = 0;
    return ph__builder_finish(&b, out);
fail:
    ph__builder_free(&b);
    return st;
}
