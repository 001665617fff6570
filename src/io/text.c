/*
 * text.c - the lexing the text formats share: a line-aware token cursor over
 * buffers that are not NUL-terminated, and a locale-independent decimal number
 * parser. Conversion follows Clinger, "How to Read Floating Point Numbers
 * Accurately" (PLDI 1990): up to 19 significant digits are gathered exactly in
 * a 64-bit integer; when it and the power of ten are both exact in a double
 * (mantissa < 2^53, |exponent| <= 22) one multiplication or division gives the
 * correctly rounded result (his fast path); otherwise the power of ten is
 * built by binary powering in long double, which keeps the error far below
 * the float precision the meshes are stored in.
 */
#include "io/internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#define PH__MAX_EXACT_DIGITS 19   /* decimal digits that always fit in a uint64 */
#define PH__FAST_PATH_POW10 22    /* 10^22 is the largest power of ten exact in a double */
#define PH__EXPONENT_CLAMP 100000 /* beyond this an exponent only says inf or 0 */
#define PH__QUOTE_MAX 32          /* bytes of a token shown in a message */

ph_status ph__source_error(const ph__source *src, ph_status status, const char *fmt, ...)
{
    ph_error *err = src->err;
    if (!err)
        return status;
    char msg[PH_ERROR_MESSAGE_SIZE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    /* Text parts have a line; binary parts (line 0) have a byte offset, 0 included. */
    return ph__error_at(err, status, src->file, src->line, 0,
                        src->line ? PH__NO_OFFSET : src->offset, "%s", msg);
}

ph__quoted ph__quote(const char *tok, size_t len)
{
    ph__quoted q;
    size_t n = len < PH__QUOTE_MAX ? len : PH__QUOTE_MAX;
    for (size_t i = 0; i < n; i++) {
        const unsigned char c = (unsigned char)tok[i];
        q.s[i] = (c >= 0x20 && c < 0x7f) ? (char)c : '?';
    }
    if (len > n) {
        memcpy(q.s + n, "...", 3);
        n += 3;
    }
    q.s[n] = '\0';
    return q;
}

/* ------------------------------------------------------------- text cursor */

static bool is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/* Skips blanks, continuations and a comment; stops at '\n', the end, or a token. */
static void skip_blanks(ph__text *t)
{
    for (;;) {
        while (t->p < t->end && is_blank(*t->p))
            t->p++;
        if (t->p == t->end)
            return;
        if (t->comment && *t->p == t->comment) {
            const char *nl = memchr(t->p, '\n', (size_t)(t->end - t->p));
            t->p = nl ? nl : t->end;
            return;
        }
        if (t->continuation && *t->p == '\\') {
            const char *q = t->p + 1;
            while (q < t->end && is_blank(*q))
                q++;
            if (q < t->end && *q == '\n') {
                t->p = q + 1;
                t->src->line++;
                continue;
            }
            if (q == t->end) {
                t->p = q;
                return;
            }
        }
        return;
    }
}

bool ph__text_token(ph__text *t, const char **tok, size_t *len)
{
    skip_blanks(t);
    if (t->p == t->end || *t->p == '\n')
        return false;
    const char *s = t->p;
    while (t->p < t->end && !is_blank(*t->p) && *t->p != '\n')
        t->p++;
    *tok = s;
    *len = (size_t)(t->p - s);
    return true;
}

bool ph__text_at_line_end(ph__text *t)
{
    skip_blanks(t);
    return t->p == t->end || *t->p == '\n';
}

bool ph__text_next_line(ph__text *t)
{
    /* Continuations inside the skipped rest must still count their lines. */
    while (!ph__text_at_line_end(t)) {
        const char *tok;
        size_t len;
        ph__text_token(t, &tok, &len);
    }
    if (t->p == t->end)
        return false;
    t->p++;
    t->src->line++;
    return true;
}

bool ph__text_token_any(ph__text *t, const char **tok, size_t *len)
{
    for (;;) {
        if (ph__text_token(t, tok, len))
            return true;
        if (!ph__text_next_line(t))
            return false;
    }
}

void ph__text_rest(ph__text *t, const char **s, size_t *len)
{
    while (t->p < t->end && is_blank(*t->p))
        t->p++;
    const char *b = t->p;
    while (t->p < t->end && *t->p != '\n')
        t->p++;
    const char *e = t->p;
    while (e > b && is_blank(e[-1]))
        e--;
    *s = b;
    *len = (size_t)(e - b);
}

bool ph__token_is(const char *tok, size_t len, const char *word)
{
    return strlen(word) == len && memcmp(tok, word, len) == 0;
}

static char lower(char c)
{
    return (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c;
}

bool ph__token_is_nocase(const char *tok, size_t len, const char *word)
{
    if (strlen(word) != len)
        return false;
    for (size_t i = 0; i < len; i++)
        if (lower(tok[i]) != lower(word[i]))
            return false;
    return true;
}

/* ------------------------------------------------------------------ numbers */

static bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}

bool ph__parse_int(const char *tok, size_t len, int64_t *out)
{
    size_t i = 0;
    bool neg = false;
    if (i < len && (tok[i] == '+' || tok[i] == '-'))
        neg = tok[i++] == '-';
    if (i == len)
        return false;
    uint64_t v = 0;
    for (; i < len; i++) {
        if (!is_digit(tok[i]))
            return false;
        const uint64_t d = (uint64_t)(tok[i] - '0');
        if (v > (UINT64_C(9223372036854775808) - d) / 10)
            return false;
        v = v * 10 + d;
    }
    if (!neg && v > (uint64_t)INT64_MAX)
        return false;
    *out = neg ? (v == UINT64_C(9223372036854775808) ? INT64_MIN : -(int64_t)v) : (int64_t)v;
    return true;
}

static long double pow10_ld(long e)
{
    long double r = 1.0L, p = 10.0L;
    for (unsigned long n = (unsigned long)e; n; n >>= 1) {
        if (n & 1u)
            r *= p;
        p *= p;
    }
    return r;
}

bool ph__parse_number(const char *tok, size_t len, double *out, bool *is_integer)
{
    size_t i = 0;
    bool neg = false;
    if (i < len && (tok[i] == '+' || tok[i] == '-'))
        neg = tok[i++] == '-';
    const size_t rest = len - i;
    if (rest == 3 && ph__token_is_nocase(tok + i, 3, "nan")) {
        *out = neg ? -(double)NAN : (double)NAN;
        *is_integer = false;
        return true;
    }
    if ((rest == 3 && ph__token_is_nocase(tok + i, 3, "inf")) ||
        (rest == 8 && ph__token_is_nocase(tok + i, 8, "infinity"))) {
        *out = neg ? -(double)INFINITY : (double)INFINITY;
        *is_integer = false;
        return true;
    }
    uint64_t mant = 0;
    int digits = 0;      /* significant digits kept in mant */
    long drop = 0;       /* decimal exponent correction for digits not kept / after the point */
    bool any = false, integer = true;
    for (; i < len && is_digit(tok[i]); i++) {
        any = true;
        if (digits < PH__MAX_EXACT_DIGITS) {
            mant = mant * 10 + (uint64_t)(tok[i] - '0');
            if (mant)
                digits++;
        } else if (drop < PH__EXPONENT_CLAMP) {
            drop++;
        }
    }
    if (i < len && tok[i] == '.') {
        integer = false;
        for (i++; i < len && is_digit(tok[i]); i++) {
            any = true;
            if (digits < PH__MAX_EXACT_DIGITS) {
                mant = mant * 10 + (uint64_t)(tok[i] - '0');
                if (mant)
                    digits++;
                if (drop > -PH__EXPONENT_CLAMP)
                    drop--;
            }
        }
    }
    if (!any)
        return false;
    long e = 0;
    if (i < len && (tok[i] == 'e' || tok[i] == 'E')) {
        integer = false;
        i++;
        bool eneg = false;
        if (i < len && (tok[i] == '+' || tok[i] == '-'))
            eneg = tok[i++] == '-';
        if (i == len || !is_digit(tok[i]))
            return false;
        for (; i < len && is_digit(tok[i]); i++)
            if (e < PH__EXPONENT_CLAMP)
                e = e * 10 + (tok[i] - '0');
        if (eneg)
            e = -e;
    }
    if (i != len)
        return false;
    e += drop;
    double v;
    if (mant == 0) {
        v = 0.0;
    } else if (mant < (UINT64_C(1) << 53) && e >= -PH__FAST_PATH_POW10 &&
               e <= PH__FAST_PATH_POW10) {
        const double m = (double)mant;
        const double p = (double)pow10_ld(e < 0 ? -e : e); /* exact up to 10^22 */
        v = e < 0 ? m / p : m * p;
    } else if (e > 4 * 308) {
        v = (double)INFINITY;
    } else if (e < -4 * 330) {
        v = 0.0;
    } else {
        /* Two steps keep the intermediate inside long double's range even where
         * it is as narrow as double's (10^-330 alone would underflow). */
        long double m = (long double)mant;
        if (e < 0) {
            const long e1 = -e / 2, e2 = -e - e1;
            m = m / pow10_ld(e1) / pow10_ld(e2);
        } else {
            m = m * pow10_ld(e);
        }
        v = (double)m;
    }
    *out = neg ? -v : v;
    *is_integer = integer;
    return true;
}
