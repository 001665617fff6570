/*
 * rayfile.c - polyhit's ray, hit, points, occlusion, inside and count files in their binary
 * (fixed-size little-endian records) and text (one record a line) forms; the
 * formats are specified in include/polyhit/rays.h and docs/formats.md.
 */
#include "polyhit/rays.h"

#include "core/internal.h"
#include "io/file.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(sizeof(ph_hit_record) == 16, "ph_hit_record matches one hit-file record");
_Static_assert(sizeof(ph_vec3) == 12, "ph_vec3 matches one points-file record");

#define PH_RAY_FILE_LIMIT ((size_t)1 << 40) /* 1 TiB: larger inputs are a limit error */
#define PH_TEXT_TOKEN_MAX 64                /* longest number accepted in a text file */

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
#  define PH_HOST_BIG_ENDIAN 1
#else
#  define PH_HOST_BIG_ENDIAN 0
#endif

/* Swaps 4-byte words in place on big-endian hosts (the files are little-endian). */
static void le32_words(void *p, size_t words)
{
#if PH_HOST_BIG_ENDIAN
    unsigned char *b = p;
    for (size_t i = 0; i < words; i++, b += 4) {
        unsigned char t0 = b[0], t1 = b[1];
        b[0] = b[3]; b[1] = b[2]; b[2] = t1; b[3] = t0;
    }
#else
    (void)p;
    (void)words;
#endif
}

ph_file_form ph_file_form_for_name(const char *name)
{
    if (!name)
        return PH_FORM_BINARY;
    size_t n = strlen(name);
    if (n >= 4 && name[n - 4] == '.' && tolower((unsigned char)name[n - 3]) == 't' &&
        tolower((unsigned char)name[n - 2]) == 'x' && tolower((unsigned char)name[n - 1]) == 't')
        return PH_FORM_TEXT;
    return PH_FORM_BINARY;
}

/* ------------------------------------------------------------ text lines */

typedef struct text_cursor {
    const char *p, *end;
    size_t line; /* 1-based number of the current line */
} text_cursor;

/* Splits the current line into at most `max` number tokens parsed as floats
 * (strtof, so text round-trips floats exactly) and, when `dout` is not NULL,
 * as doubles too (exact for integers such as face indices).
 * Returns the count, or -1 for a token that is not a number (the bad token is
 * copied to `bad`), or max + 1 when there are more tokens. Comments ('#' to the
 * end of the line) are ignored. Advances to the next line. */
static int text_line_floats(text_cursor *c, float *out, double *dout, int max, bool *is_miss,
                            char bad[PH_TEXT_TOKEN_MAX])
{
    int n = 0;
    *is_miss = false;
    bool words = false;
    while (c->p < c->end && *c->p != '\n') {
        char ch = *c->p;
        if (ch == '#') {
            while (c->p < c->end && *c->p != '\n') c->p++;
            break;
        }
        if (ch == ' ' || ch == '\t' || ch == '\r' || ch == ',') {
            c->p++;
            continue;
        }
        const char *s = c->p;
        while (c->p < c->end && !strchr(" \t\r\n,#", *c->p)) c->p++;
        size_t len = (size_t)(c->p - s);
        char tok[PH_TEXT_TOKEN_MAX];
        size_t keep = len < PH_TEXT_TOKEN_MAX - 1 ? len : PH_TEXT_TOKEN_MAX - 1;
        memcpy(tok, s, keep);
        tok[keep] = '\0';
        if (len == 4 && !strncmp(s, "miss", 4) && n == 0 && !words) {
            *is_miss = true;
            words = true;
            continue;
        }
        char *endp = NULL;
        float v = strtof(tok, &endp);
        if (len >= PH_TEXT_TOKEN_MAX - 1 || endp == tok || *endp != '\0' || words) {
            memcpy(bad, tok, keep + 1);
            while (c->p < c->end && *c->p != '\n') c->p++;
            if (c->p < c->end) c->p++;
            c->line++;
            return -1;
        }
        if (n < max) {
            out[n] = v;
            if (dout)
                dout[n] = strtod(tok, NULL);
        }
        n++;
    }
    if (c->p < c->end) c->p++; /* the newline */
    c->line++;
    if (*is_miss && n > 0) {
        snprintf(bad, PH_TEXT_TOKEN_MAX, "miss");
        return -1;
    }
    return n > max ? max + 1 : n;
}

/* A growing array of fixed-size records. */
typedef struct grow {
    const ph_allocator *alloc;
    unsigned char *data;
    size_t count, cap, elem;
} grow;

static bool grow_push(grow *g, const void *rec)
{
    if (g->count == g->cap) {
        size_t ncap = g->cap ? g->cap * 2 : 256;
        if (ncap < g->cap) return false;
        void *nd = ph__realloc_array(g->alloc, g->data, g->cap, ncap, g->elem);
        if (!nd) return false;
        g->data = nd;
        g->cap = ncap;
    }
    memcpy(g->data + g->count * g->elem, rec, g->elem);
    g->count++;
    return true;
}

static void grow_free(grow *g)
{
    ph__free(g->alloc, g->data, g->cap * g->elem);
    g->data = NULL;
}

/* Hands the records to the caller in a block of exactly count * elem bytes (the
 * size ph_array_free is given). Returns false when that block cannot be made;
 * an empty array is NULL. */
static bool grow_take(grow *g, void **out, size_t *count)
{
    *out = NULL;
    *count = 0;
    if (g->count == 0) {
        grow_free(g);
        return true;
    }
    if (g->cap != g->count) {
        void *nd = ph__realloc_array(g->alloc, g->data, g->cap, g->count, g->elem);
        if (!nd) {
            grow_free(g);
            return false;
        }
        g->data = nd;
        g->cap = g->count;
    }
    *out = g->data;
    *count = g->count;
    g->data = NULL;
    return true;
}

/* ------------------------------------------------------------- readers */

#define PH_TEXT_NUMBERS_MAX 8 /* numbers on one line of any text record */

/* A record file: its binary record (`words` little-endian 4-byte words) and
 * how one text line becomes a record. */
typedef struct record_format {
    const char *what;  /* "ray", "hit", "point": for messages */
    size_t      words; /* 4-byte words a binary record */
    int         max;   /* at most this many numbers on a text line */
    /* Fills rec from a line of n numbers (f as floats, d as doubles), or from
     * the word "miss" when miss is set; false with a message otherwise. */
    bool (*from_text)(const float *f, const double *d, int n, bool miss, void *rec, char *msg,
                      size_t msg_size);
} record_format;

static bool ray_from_text(const float *f, const double *d, int n, bool miss, void *rec, char *msg,
                          size_t msg_size)
{
    (void)d;
    ph_ray *r = rec;
    if (miss) {
        snprintf(msg, msg_size, "'miss' is not a number");
        return false;
    }
    if (n == 6) {
        r->org = (ph_vec3){ f[0], f[1], f[2] };
        r->tmin = 0.0f;
        r->dir = (ph_vec3){ f[3], f[4], f[5] };
        r->tmax = INFINITY;
        return true;
    }
    if (n == 8) {
        r->org = (ph_vec3){ f[0], f[1], f[2] };
        r->tmin = f[3];
        r->dir = (ph_vec3){ f[4], f[5], f[6] };
        r->tmax = f[7];
        return true;
    }
    snprintf(msg, msg_size,
             "a ray needs 6 numbers (ox oy oz dx dy dz) or 8 (ox oy oz tmin dx dy dz tmax), found %s%d",
             n > 8 ? "more than " : "", n > 8 ? 8 : n);
    return false;
}

static bool hit_from_text(const float *f, const double *d, int n, bool miss, void *rec, char *msg,
                          size_t msg_size)
{
    ph_hit_record *h = rec;
    if (miss) {
        *h = (ph_hit_record){ INFINITY, PH_FACE_NONE, 0.0f, 0.0f };
        return true;
    }
    if (n != 4) {
        snprintf(msg, msg_size, "a hit needs 4 numbers (t face u v) or the word miss, found %s%d",
                 n > 4 ? "more than " : "", n > 4 ? 4 : n);
        return false;
    }
    if (!(d[1] >= 0.0 && d[1] < 4294967295.0 && d[1] == floor(d[1]))) {
        snprintf(msg, msg_size, "face %.17g is not a face index", d[1]);
        return false;
    }
    *h = (ph_hit_record){ f[0], (uint32_t)d[1], f[2], f[3] };
    return true;
}

static bool point_from_text(const float *f, const double *d, int n, bool miss, void *rec, char *msg,
                            size_t msg_size)
{
    (void)d;
    if (miss) {
        snprintf(msg, msg_size, "'miss' is not a number");
        return false;
    }
    if (n != 3) {
        snprintf(msg, msg_size, "a point needs 3 numbers (x y z), found %s%d", n > 3 ? "more than " : "",
                 n > 3 ? 3 : n);
        return false;
    }
    *(ph_vec3 *)rec = (ph_vec3){ f[0], f[1], f[2] };
    return true;
}

static const record_format ray_format = { "ray", 8, 8, ray_from_text };
static const record_format hit_format = { "hit", 4, 4, hit_from_text };
static const record_format point_format = { "point", 3, 3, point_from_text };

/* The one parser behind every record file. On success *out holds *count
 * records allocated with alloc (NULL when there are none). */
static ph_status parse_records(const record_format *fmt, const void *data, size_t size,
                               ph_file_form form, const char *name, const ph_allocator *alloc,
                               void **out, size_t *count, ph_error *err)
{
    if (!out || !count || (!data && size))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "reading %ss: NULL argument", fmt->what);
    *out = NULL;
    *count = 0;
    const size_t elem = 4 * fmt->words;
    if (form == PH_FORM_AUTO)
        form = ph_file_form_for_name(name);
    if (form == PH_FORM_BINARY) {
        if (size % elem != 0)
            return ph__error_at(err, PH_ERROR_PARSE, name ? name : "", 0, 0, (uint64_t)(size - size % elem),
                                "%s file size %zu is not a multiple of %zu bytes (incomplete last %s)",
                                fmt->what, size, elem, fmt->what);
        const size_t n = size / elem;
        if (n == 0)
            return PH_OK;
        void *recs = ph__alloc_array(alloc, n, elem);
        if (!recs)
            return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory for %zu %ss", n, fmt->what);
        memcpy(recs, data, n * elem);
        le32_words(recs, n * fmt->words);
        *out = recs;
        *count = n;
        return PH_OK;
    }
    grow g = { alloc, NULL, 0, 0, elem };
    text_cursor c = { data, (const char *)data + size, 1 };
    union { ph_ray ray; ph_hit_record hit; ph_vec3 point; } rec; /* room for any record */
    while (c.p < c.end) {
        float f[PH_TEXT_NUMBERS_MAX];
        double d[PH_TEXT_NUMBERS_MAX];
        bool miss;
        char bad[PH_TEXT_TOKEN_MAX], msg[160];
        const size_t line = c.line;
        const int n = text_line_floats(&c, f, d, fmt->max, &miss, bad);
        if (n == 0 && !miss)
            continue;
        bool ok = n >= 0;
        if (!ok)
            snprintf(msg, sizeof msg, "'%s' is not a number", bad);
        else
            ok = fmt->from_text(f, d, n, miss, &rec, msg, sizeof msg);
        if (!ok) {
            grow_free(&g);
            return ph__error_at(err, PH_ERROR_PARSE, name ? name : "", line, 0, PH__NO_OFFSET, "%s", msg);
        }
        if (!grow_push(&g, &rec)) {
            grow_free(&g);
            return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory reading %ss", fmt->what);
        }
    }
    if (!grow_take(&g, out, count))
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory reading %ss", fmt->what);
    return PH_OK;
}

/* Reads a whole record file (form from its name) and parses it. */
static ph_status read_records(const record_format *fmt, const char *path, const ph_allocator *alloc,
                              void **out, size_t *count, ph_error *err)
{
    char *data;
    size_t size;
    ph_status st = ph__file_read_all(path, alloc, PH_RAY_FILE_LIMIT, &data, &size, err);
    if (st != PH_OK)
        return st;
    st = parse_records(fmt, data, size, PH_FORM_AUTO, path, alloc, out, count, err);
    ph__free(alloc, data, size + 1);
    return st;
}

ph_status ph_rays_parse(const void *data, size_t size, ph_file_form form, const char *name,
                        const ph_allocator *alloc, ph_ray **rays, size_t *count, ph_error *err)
{
    return parse_records(&ray_format, data, size, form, name, alloc, (void **)rays, count, err);
}

ph_status ph_rays_read_file(const char *path, const ph_allocator *alloc, ph_ray **rays,
                            size_t *count, ph_error *err)
{
    return read_records(&ray_format, path, alloc, (void **)rays, count, err);
}

ph_status ph_hits_parse(const void *data, size_t size, ph_file_form form, const char *name,
                        const ph_allocator *alloc, ph_hit_record **hits, size_t *count,
                        ph_error *err)
{
    return parse_records(&hit_format, data, size, form, name, alloc, (void **)hits, count, err);
}

ph_status ph_hits_read_file(const char *path, const ph_allocator *alloc, ph_hit_record **hits,
                            size_t *count, ph_error *err)
{
    return read_records(&hit_format, path, alloc, (void **)hits, count, err);
}

ph_status ph_points_parse(const void *data, size_t size, ph_file_form form, const char *name,
                          const ph_allocator *alloc, ph_vec3 **points, size_t *count,
                          ph_error *err)
{
    return parse_records(&point_format, data, size, form, name, alloc, (void **)points, count, err);
}

ph_status ph_points_read_file(const char *path, const ph_allocator *alloc, ph_vec3 **points,
                              size_t *count, ph_error *err)
{
    return read_records(&point_format, path, alloc, (void **)points, count, err);
}

/* Writes `count` records of `words` 4-byte words each, little-endian. */
static bool write_le_words(FILE *f, const void *recs, size_t count, size_t words)
{
#if PH_HOST_BIG_ENDIAN
    unsigned char buf[64];
    const unsigned char *p = recs;
    for (size_t i = 0; i < count; i++, p += words * 4) {
        memcpy(buf, p, words * 4);
        le32_words(buf, words);
        if (fwrite(buf, 4, words, f) != words) return false;
    }
    return true;
#else
    (void)words;
    return count == 0 || fwrite(recs, words * 4, count, f) == count;
#endif
}

/* ------------------------------------------------------------- writers */

/* Prints record i of an array in the text form. */
typedef void (*text_record_fn)(FILE *f, const void *records, size_t i);

/* The one writer behind every record file: a temporary file renamed into
 * place; text (one record a line after `header`, may be NULL) when the name
 * ends in .txt, else `words` little-endian 4-byte words a record (0: one byte
 * a record). */
static ph_status write_records(const char *path, const void *recs, size_t count, size_t words,
                               const char *header, text_record_fn text, const char *fn,
                               ph_error *err)
{
    if (!recs && count)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "%s: NULL records", fn);
    ph_atomic_file af;
    ph_status st = ph__atomic_open(&af, path, err);
    if (st != PH_OK)
        return st;
    bool ok = true;
    if (ph_file_form_for_name(path) == PH_FORM_TEXT) {
        if (header)
            fputs(header, af.f);
        for (size_t i = 0; i < count; i++)
            text(af.f, recs, i);
    } else if (words == 0) {
        ok = count == 0 || fwrite(recs, 1, count, af.f) == count;
    } else {
        ok = write_le_words(af.f, recs, count, words);
    }
    if (!ok) {
        ph__atomic_abort(&af);
        return ph__error_at(err, PH_ERROR_IO, path, 0, 0, PH__NO_OFFSET,
                           "write failed");
    }
    return ph__atomic_commit(&af, err);
}

static void text_ray(FILE *f, const void *recs, size_t i)
{
    const ph_ray *r = (const ph_ray *)recs + i;
    fprintf(f, "%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", (double)r->org.x, (double)r->org.y,
            (double)r->org.z, (double)r->tmin, (double)r->dir.x, (double)r->dir.y, (double)r->dir.z,
            (double)r->tmax);
}

static void text_hit(FILE *f, const void *recs, size_t i)
{
    const ph_hit_record *h = (const ph_hit_record *)recs + i;
    if (h->face == PH_FACE_NONE)
        fputs("miss\n", f);
    else
        fprintf(f, "%.9g %u %.9g %.9g\n", (double)h->t, (unsigned)h->face, (double)h->u, (double)h->v);
}

static void text_byte(FILE *f, const void *recs, size_t i)
{
    fprintf(f, "%u\n", (unsigned)((const uint8_t *)recs)[i]);
}

static void text_count(FILE *f, const void *recs, size_t i)
{
    fprintf(f, "%u\n", (unsigned)((const uint32_t *)recs)[i]);
}

ph_status ph_rays_write_file(const char *path, const ph_ray *rays, size_t count, ph_error *err)
{
    return write_records(path, rays, count, 8, "# polyhit rays: ox oy oz tmin dx dy dz tmax\n", text_ray,
                         "ph_rays_write_file", err);
}

ph_status ph_hits_write_file(const char *path, const ph_hit_record *hits, size_t count,
                             ph_error *err)
{
    return write_records(path, hits, count, 4, "# polyhit hits: t face u v, or miss\n", text_hit,
                         "ph_hits_write_file", err);
}

static void text_point(FILE *f, const void *recs, size_t i)
{
    const ph_vec3 *p = (const ph_vec3 *)recs + i;
    fprintf(f, "%.9g %.9g %.9g\n", (double)p->x, (double)p->y, (double)p->z);
}

ph_status ph_points_write_file(const char *path, const ph_vec3 *points, size_t count,
                               ph_error *err)
{
    return write_records(path, points, count, 3, "# polyhit points: x y z\n", text_point,
                         "ph_points_write_file", err);
}

ph_status ph_bytes_write_file(const char *path, const uint8_t *values, size_t count, ph_error *err)
{
    return write_records(path, values, count, 0, NULL, text_byte, "ph_bytes_write_file", err);
}

ph_status ph_counts_write_file(const char *path, const uint32_t *values, size_t count, ph_error *err)
{
    return write_records(path, values, count, 1, NULL, text_count, "ph_counts_write_file", err);
}

void ph_array_free(const ph_allocator *alloc, void *ptr, size_t bytes)
{
    ph__free(alloc, ptr, bytes);
}
