/*
 * cmd_hit.c - `polyhit hit`: the lecture's three steps for one ray and one
 * polygon given on the command line (COMP0027 "Polygon Intersection"), printed
 * for a student or as one JSON object.
 *
 * Every number shown is computed by the library's own step functions
 * (include/polyhit/geom.h); the command only parses, calls and prints. The few
 * values it computes itself (the per-edge half-space values, the 2D signed
 * areas) use the same public helpers, in the same float arithmetic.
 */
#include "cli.h"
#include "commands.h"

#include <polyhit/polyhit.h>

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define HIT_MAX_VERTICES 100000u /* a command line never needs more; keeps the O(n^2) checks cheap */
#define HIT_MAX_ATTR_DIM 64u     /* floats per vertex in --attr */
#define HIT_FLOAT_DIGITS 9       /* %.9g round-trips every float */

/* ------------------------------------------------------------- usage */

static void hit_help(FILE *f)
{
    fputs(
        "usage: polyhit hit --ray \"RAY\" --polygon \"VERTICES\" [OPTIONS]\n"
        "\n"
        "Prints the lecture's steps for one ray and one polygon:\n"
        "  analysis  the polygon's Newell normal, area, plane <n, x> = dist, convexity, defects\n"
        "  step 1    does the ray meet the plane?   <n, d> != 0\n"
        "  step 2    where?                         t = (dist - <n, p0>) / <n, d>,\n"
        "            then the interval test tmin <= t <= tmax and the point p = p0 + t d\n"
        "  step 3    is p inside the polygon?       half-space, crossing, winding number,\n"
        "            barycentric, Moller-Trumbore and the watertight ray-space test\n"
        "  weights   the (generalised) barycentric weights of p, and the interpolated\n"
        "            attributes when --attr or --normals is given\n"
        "\n"
        "Required:\n"
        "  --ray \"ox oy oz  dx dy dz [tmin tmax]\"\n"
        "        the ray r(t) = p0 + t d: origin p0, direction d (need not be unit length),\n"
        "        and optionally the closed interval [tmin, tmax] (default 0 inf).\n"
        "        tmin and tmax may be inf or -inf; every other number must be finite.\n"
        "  --polygon \"x y z, x y z, x y z, ...\"\n"
        "        three or more vertices, counter-clockwise seen from the front side.\n"
        "        Commas separate vertices, spaces separate coordinates.\n"
        "\n"
        "Optional:\n"
        "  --attr \"a b c, a b c, ...\"\n"
        "        one tuple per vertex (any number of values, the same for every vertex),\n"
        "        e.g. an RGB colour or a uv pair; printed interpolated at the hit.\n"
        "  --normals \"x y z, x y z, ...\"\n"
        "        one normal per vertex; interpolated at the hit and renormalised.\n"
        "  --method all|half-space|crossing|winding|barycentric|moller-trumbore|watertight\n"
        "        which inside test to show in step 3 (default all). The verdict at the end\n"
        "        uses this method; with `all` it uses the watertight test.\n"
        "  --rule evenodd|nonzero\n"
        "        fill rule of the watertight test for polygons that wind around a point\n"
        "        more than once (default evenodd, as the crossing test).\n"
        "  --weights auto|barycentric|mean-value|wachspress|fan\n"
        "        weights used to interpolate (default auto: barycentric for triangles,\n"
        "        mean value coordinates for other polygons).\n"
        "  --json  print one JSON object instead of text (keys in docs/cli.md).\n"
        "  --help  print this help.\n"
        "\n"
        "Numbers are read as C doubles (1, -0.5, 2e-3, inf) and stored as floats.\n"
        "Exit status: 0 when the steps were printed (hit or miss: read the verdict),\n"
        "2 for a usage error (a message on stderr names the problem).\n"
        "\n"
        "Examples:\n"
        "  # A ray straight down onto the unit square: <n, d> = -1, t = 1, inside.\n"
        "  polyhit hit --ray \"0.2 0.3 1  0 0 -1\" --polygon \"0 0 0, 1 0 0, 1 1 0, 0 1 0\"\n"
        "\n"
        "  # The lecture's RGB triangle, hit at its centroid: each colour is 1/3.\n"
        "  polyhit hit --ray \"1 1 1  0 0 -1\" --polygon \"0 0 0, 3 0 0, 0 3 0\" \\\n"
        "              --attr \"1 0 0, 0 1 0, 0 0 1\"\n",
        f);
}

/* One line on stderr and the usage exit status. */
static int hit_usage_error(const char *fmt, ...)
{
    va_list ap;
    fputs("polyhit hit: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs(" (see polyhit hit --help)\n", stderr);
    return 2;
}

/* ----------------------------------------------------------- parsing */

/* A list of tuples: count tuples of dim floats each, flat. */
typedef struct hit_tuples {
    float *val;
    size_t count;
    size_t dim;
} hit_tuples;

static void hit_tuples_free(hit_tuples *t)
{
    free(t->val);
    t->val = NULL;
    t->count = t->dim = 0;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Parses the whitespace-separated numbers of s[0 .. len) into out (at most cap;
 * *count gets how many there were, even beyond cap). Returns 0, or writes a
 * message to msg and returns -1. allow_inf_from: index from which +-inf is
 * accepted (SIZE_MAX: never). */
static int parse_numbers(const char *s, size_t len, float *out, size_t cap, size_t *count,
                         size_t allow_inf_from, char *msg, size_t msg_size)
{
    size_t i = 0, k = 0;
    char buf[128];
    for (;;) {
        while (i < len && is_space(s[i]))
            i++;
        if (i >= len)
            break;
        size_t j = i;
        while (j < len && !is_space(s[j]))
            j++;
        const size_t wl = j - i;
        if (wl >= sizeof buf) {
            snprintf(msg, msg_size, "number %zu is too long", k + 1);
            return -1;
        }
        memcpy(buf, s + i, wl);
        buf[wl] = '\0';
        char *end = NULL;
        errno = 0;
        const double d = strtod(buf, &end);
        if (end == buf || *end != '\0') {
            snprintf(msg, msg_size, "'%s' is not a number", buf);
            return -1;
        }
        if (isnan(d)) {
            snprintf(msg, msg_size, "'%s' is NaN", buf);
            return -1;
        }
        const bool inf_ok = k >= allow_inf_from;
        if (isinf(d) && !inf_ok) {
            snprintf(msg, msg_size, "'%s' is infinite", buf);
            return -1;
        }
        if (!isinf(d) && (d > 3.4028234663852886e38 || d < -3.4028234663852886e38)) {
            snprintf(msg, msg_size, "'%s' is too large for a float", buf);
            return -1;
        }
        if (k < cap)
            out[k] = (float)d;
        k++;
        i = j;
    }
    *count = k;
    return 0;
}

/* Parses "a b c, a b c, ..." into tuples. want_dim 0 means "any, the same for
 * every tuple". what names the list in messages ("--polygon"), item names one
 * tuple ("vertex"). Returns 0 or prints a usage error and returns 2 (or 1 for
 * out of memory). */
static int parse_tuples(const char *opt, const char *item, const char *s, size_t want_dim,
                        hit_tuples *out)
{
    out->val = NULL;
    out->count = out->dim = 0;
    size_t tuples = 1;
    for (const char *c = s; *c; c++)
        if (*c == ',')
            tuples++;
    if (tuples > HIT_MAX_VERTICES)
        return hit_usage_error("%s: more than %u %ss", opt, HIT_MAX_VERTICES, item);
    const size_t dim_cap = want_dim ? want_dim : HIT_MAX_ATTR_DIM;
    out->val = calloc(tuples * dim_cap, sizeof(float)); /* both factors are bounded above */
    if (!out->val) {
        fprintf(stderr, "polyhit hit: out of memory\n");
        return 1;
    }
    const char *p = s;
    for (size_t t = 0; t < tuples; t++) {
        const char *comma = strchr(p, ',');
        const size_t len = comma ? (size_t)(comma - p) : strlen(p);
        size_t k = 0;
        char msg[192];
        if (parse_numbers(p, len, out->val + t * dim_cap, dim_cap, &k, SIZE_MAX, msg,
                          sizeof msg) != 0) {
            hit_tuples_free(out);
            return hit_usage_error("%s: %s %zu: %s", opt, item, t, msg);
        }
        if (k == 0) {
            hit_tuples_free(out);
            return hit_usage_error("%s: %s %zu is empty (a stray comma?)", opt, item, t);
        }
        if (want_dim && k != want_dim) {
            hit_tuples_free(out);
            return hit_usage_error("%s: %s %zu has %zu number%s, expected %zu", opt, item, t, k,
                                   k == 1 ? "" : "s", want_dim);
        }
        if (!want_dim) {
            if (k > HIT_MAX_ATTR_DIM) {
                hit_tuples_free(out);
                return hit_usage_error("%s: %s %zu has %zu values, at most %u are supported", opt,
                                       item, t, k, HIT_MAX_ATTR_DIM);
            }
            if (t == 0) {
                out->dim = k;
            } else if (k != out->dim) {
                const size_t first = out->dim;
                hit_tuples_free(out);
                return hit_usage_error("%s: %s %zu has %zu value(s) but %s 0 has %zu", opt, item,
                                       t, k, item, first);
            }
        }
        p = comma ? comma + 1 : p + len;
    }
    out->count = tuples;
    if (want_dim) {
        out->dim = want_dim;
    } else if (out->dim != dim_cap) {
        /* Compact from the parsing stride to dim floats a tuple. */
        for (size_t t = 1; t < tuples; t++)
            memmove(out->val + t * out->dim, out->val + t * dim_cap, out->dim * sizeof(float));
    }
    return 0;
}

/* ------------------------------------------------------ the report */

enum { TEST_HALF_SPACE, TEST_LECTURE, TEST_CROSSING, TEST_WINDING, TEST_BARYCENTRIC,
       TEST_MOLLER_TRUMBORE, TEST_WATERTIGHT, TEST_COUNT };

typedef struct hit_report {
    ph_ray         ray;
    const ph_vec3 *v;
    size_t         n;
    const float   *attr;
    size_t         attr_dim;
    const ph_vec3 *normals;

    ph_polygon_info info;
    ph_vec3        newell;
    bool           have_plane;
    ph_plane       plane;

    /* step 1 */
    float ndotd;
    bool  meets;
    /* step 2 */
    float   ndotp0;
    float   t;
    bool    have_point;
    bool    in_interval;
    ph_vec3 p;
    /* step 3 */
    bool    shown[TEST_COUNT];
    int     axis;
    ph_vec2 p2d;
    float  *edge_value;     /* n values <cross(n, e_i), p - v_i> */
    bool    inside_half_space, inside_lecture, inside_crossing, inside_winding;
    size_t  lecture_edge;   /* first edge where the slide's d < d2 rejects p; n if none */
    float   lecture_d, lecture_d2;
    int     winding_number;
    float   area_abc, area_pbc, area_apc, area_abp;
    float   bary[3];
    bool    inside_bary;
    bool    mt_hit;
    float   mt_t, mt_u, mt_v;
    ph_fill_rule     rule;
    bool             wt_hit;
    ph_ray_space_hit wt;        /* filled on a hit */
    int              wt_winding;/* winding number around the unbounded line of the ray */
    /* verdict */
    ph_method      method;      /* for the verdict */
    bool           hit;
    ph_polygon_hit ph;
    /* weights */
    ph_weights_kind kind;
    ph_status       weights_status;
    float          *w;
    float          *attr_out;
    ph_vec3         normal_out;
} hit_report;

static const char *axis_name(int axis)
{
    return axis == 0 ? "x" : axis == 1 ? "y" : "z";
}

static void hit_compute(hit_report *r, int test_sel)
{
    r->newell = ph_polygon_newell_normal(r->v, r->n);
    ph_polygon_analyze(r->v, r->n, 0.0f, &r->info);
    r->have_plane = ph_plane_from_polygon(r->v, r->n, &r->plane) == PH_OK;
    for (int k = 0; k < TEST_COUNT; k++)
        r->shown[k] = test_sel < 0 || test_sel == k;
    /* The lecture's pseudocode is shown next to the corrected half-space test. */
    if (test_sel == TEST_HALF_SPACE)
        r->shown[TEST_LECTURE] = true;

    if (r->have_plane) {
        r->ndotd = ph_plane_ray_dot(&r->plane, &r->ray);
        r->meets = ph_ray_meets_plane(&r->plane, &r->ray);
        /* In double, as ph_ray_plane_t evaluates it (plane.c). */
        r->ndotp0 = (float)((double)r->plane.n.x * r->ray.org.x + (double)r->plane.n.y * r->ray.org.y +
                            (double)r->plane.n.z * r->ray.org.z);
        if (r->meets) {
            r->t = ph_ray_plane_t(&r->plane, &r->ray);
            r->have_point = isfinite(r->t);
            r->in_interval = ph_interval_contains(&r->ray, r->t);
            if (r->have_point)
                r->p = ph_ray_at(&r->ray, r->t);
        }
    }

    /* The 2D tests run on the plane point even when it is outside the interval:
     * a student can then see "inside, but behind the origin". */
    if (r->have_point) {
        const ph_vec3 nn = r->plane.n;
        r->axis = ph_dominant_axis(nn);
        r->p2d = ph_project_drop_axis(r->p, nn);
        for (size_t i = 0; i < r->n; i++) {
            const ph_vec3 a = r->v[i], b = r->v[(i + 1) % r->n];
            const ph_vec3 hs = ph_vec3_cross(nn, ph_vec3_sub(b, a));
            r->edge_value[i] = ph_vec3_dot(hs, ph_vec3_sub(r->p, a));
        }
        r->inside_half_space = ph_inside_half_space(r->v, r->n, nn, r->p);
        r->inside_lecture = ph_inside_half_space_lecture(r->v, r->n, nn, r->p);
        /* The slide's d = <v[i], edge> and d2 = <p, edge>, for the first edge
         * that rejects p, to show where its test goes wrong. */
        r->lecture_edge = r->n;
        for (size_t i = 0; i < r->n; i++) {
            const ph_vec3 e = ph_vec3_sub(r->v[(i + 1) % r->n], r->v[i]);
            const float d = ph_vec3_dot(r->v[i], e), d2 = ph_vec3_dot(r->p, e);
            if (d < d2) {
                r->lecture_edge = i;
                r->lecture_d = d;
                r->lecture_d2 = d2;
                break;
            }
        }
        r->inside_crossing = ph_inside_crossing(r->v, r->n, nn, r->p);
        r->winding_number = ph_winding_number(r->v, r->n, nn, r->p);
        r->inside_winding = ph_inside_winding(r->v, r->n, nn, r->p);
        if (r->n == 3) {
            const ph_vec2 a = ph_project_drop_axis(r->v[0], nn);
            const ph_vec2 b = ph_project_drop_axis(r->v[1], nn);
            const ph_vec2 c = ph_project_drop_axis(r->v[2], nn);
            r->area_abc = ph_signed_area_2d(a, b, c);
            r->area_pbc = ph_signed_area_2d(r->p2d, b, c);
            r->area_apc = ph_signed_area_2d(a, r->p2d, c);
            r->area_abp = ph_signed_area_2d(a, b, r->p2d);
            r->inside_bary = ph_inside_barycentric(r->v[0], r->v[1], r->v[2], r->p, r->bary);
        }
    }

    /* The whole-ray tests need no plane from steps 1 and 2. */
    if (r->n == 3)
        r->mt_hit = ph_intersect_moller_trumbore(&r->ray, r->v[0], r->v[1], r->v[2], &r->mt_t,
                                                 &r->mt_u, &r->mt_v);
    r->wt_hit = ph_intersect_watertight(&r->ray, r->v, r->n, r->rule, &r->wt);
    {
        /* The winding number alone: the same test on the unbounded line, under
         * the nonzero rule, reports it whenever it is not zero. */
        ph_ray line = r->ray;
        line.tmin = -INFINITY;
        line.tmax = INFINITY;
        ph_ray_space_hit h;
        r->wt_winding = ph_intersect_watertight(&line, r->v, r->n, PH_RULE_NONZERO, &h) ? h.winding
                                                                                          : 0;
    }

    ph_polygon poly = { r->v, r->n, r->attr, r->attr_dim };
    r->hit = ph_intersect_polygon(&r->ray, &poly, r->method, r->rule, &r->ph);

    r->weights_status = PH_ERROR_STATE;
    if (r->hit) {
        r->weights_status = ph_polygon_weights(r->kind, r->v, r->n, r->ph.point, r->w);
        if (r->weights_status == PH_OK) {
            if (r->attr)
                ph_interpolate(r->w, r->n, r->attr, r->attr_dim, r->attr_out);
            if (r->normals)
                r->normal_out = ph_interpolate_normal(r->w, r->n, r->normals);
        }
    }
}

/* ------------------------------------------------------ formatting */

/* The shortest decimal that reads back as the same float ("0.2", not
 * "0.200000003"). buf must hold 32 bytes. */
static const char *fmt_f(char *buf, float x)
{
    if (isinf(x)) {
        strcpy(buf, x > 0 ? "inf" : "-inf");
        return buf;
    }
    if (isnan(x)) {
        strcpy(buf, "nan");
        return buf;
    }
    int prec = 1;
    for (; prec < HIT_FLOAT_DIGITS; prec++) {
        snprintf(buf, 32, "%.*g", prec, (double)x);
        if (strtof(buf, NULL) == x)
            break;
    }
    /* %g switches to an exponent when the exponent reaches the precision
     * ("1e+01" for 10); more digits give the plain form, which reads better. */
    const double ax = fabs((double)x);
    while (strchr(buf, 'e') && ax >= 1e-4 && ax < 1e9 && prec < HIT_FLOAT_DIGITS)
        snprintf(buf, 32, "%.*g", ++prec, (double)x);
    if (prec == HIT_FLOAT_DIGITS)
        snprintf(buf, 32, "%.*g", prec, (double)x);
    return buf;
}

/* A small ring of buffers so that one printf can format several values. A
 * float takes at most 15 characters, so a triple fits in 64. */
#define FMT_RING_SLOTS 24
#define FMT_SLOT_SIZE 64
typedef struct fmt_ring {
    char buf[FMT_RING_SLOTS][FMT_SLOT_SIZE];
    int  next;
} fmt_ring;

static char *ring_slot(fmt_ring *fr)
{
    char *b = fr->buf[fr->next];
    fr->next = (fr->next + 1) % FMT_RING_SLOTS;
    return b;
}

static const char *F(fmt_ring *fr, float x)
{
    return fmt_f(ring_slot(fr), x);
}

/* A factor in a product: negative numbers in parentheses, "1*(-1)". */
static const char *FP(fmt_ring *fr, float x)
{
    char *b = ring_slot(fr);
    char tmp[32];
    fmt_f(tmp, x);
    snprintf(b, FMT_SLOT_SIZE, tmp[0] == '-' ? "(%s)" : "%s", tmp);
    return b;
}

static const char *V(fmt_ring *fr, ph_vec3 a)
{
    char *b = ring_slot(fr);
    char x[32], y[32], z[32];
    snprintf(b, FMT_SLOT_SIZE, "(%s, %s, %s)", fmt_f(x, a.x), fmt_f(y, a.y), fmt_f(z, a.z));
    return b;
}

static const char *yes_no(bool b)
{
    return b ? "yes" : "no";
}

static const char *inside_word(bool b)
{
    return b ? "inside" : "outside";
}

static void print_defects(FILE *f, const ph_polygon_info *info)
{
    if (!info->defects) {
        fputs("none", f);
        return;
    }
    bool first = true;
    for (unsigned k = 0; k < 7; k++) {
        const uint32_t bit = 1u << k;
        if (!(info->defects & bit))
            continue;
        fprintf(f, "%s%s (vertex %zu)", first ? "" : ", ", ph_defect_name(bit),
                info->defect_vertex[k]);
        first = false;
    }
}

/* Why the watertight test missed, for a winding number w around the line. */
static const char *wt_miss_reason(const hit_report *r)
{
    const int w = r->wt_winding;
    if (w == 0)
        return "";
    const bool inside = r->rule == PH_RULE_NONZERO ? w != 0 : (w & 1) != 0;
    return inside ? " (inside, but t is outside the interval)" : " (even: outside under even-odd)";
}

static void print_text(FILE *f, const hit_report *r)
{
    fmt_ring fr = { .next = 0 };
    const ph_ray *ray = &r->ray;
    fprintf(f, "Ray      r(t) = p0 + t d,  p0 = %s,  d = %s,  interval [%s, %s]\n",
            V(&fr, ray->org), V(&fr, ray->dir), F(&fr, ray->tmin), F(&fr, ray->tmax));
    fprintf(f, "Polygon  %zu vertices:", r->n);
    for (size_t i = 0; i < r->n; i++)
        fprintf(f, " v%zu = %s", i, V(&fr, r->v[i]));
    fputs("\n\n", f);

    fputs("Polygon analysis\n", f);
    fprintf(f, "  Newell normal N = %s  (|N| = twice the area)\n", V(&fr, r->newell));
    fprintf(f, "  area          %s\n", F(&fr, r->info.area));
    if (r->have_plane) {
        fprintf(f, "  plane         <n, x> = dist with n = N/|N| = %s, dist = %s\n",
                V(&fr, r->plane.n), F(&fr, r->plane.dist));
    } else {
        fputs("  plane         none: the polygon has no area or a non-finite coordinate\n", f);
    }
    fprintf(f, "  planarity     max distance of a vertex from the plane %s (tolerance %s of the diagonal %s)\n",
            F(&fr, r->info.planarity_error), F(&fr, PH_PLANARITY_TOLERANCE), F(&fr, r->info.diagonal));
    fprintf(f, "  convex        %s\n", yes_no(r->info.convex));
    fputs("  defects       ", f);
    print_defects(f, &r->info);
    if (r->info.defects & PH_DEFECTS_REJECTED)
        fputs("  -> rejected: no ray can hit this polygon", f);
    fputs("\n\n", f);

    fputs("Step 1: does the ray meet the plane?  <n, d> != 0\n", f);
    if (!r->have_plane) {
        fputs("  skipped: the polygon has no plane\n\n", f);
    } else {
        const ph_vec3 n = r->plane.n, d = ray->dir;
        fprintf(f, "  <n, d> = %s*%s + %s*%s + %s*%s = %s\n", FP(&fr, n.x), FP(&fr, d.x),
                FP(&fr, n.y), FP(&fr, d.y), FP(&fr, n.z), FP(&fr, d.z), F(&fr, r->ndotd));
        if (r->meets)
            fprintf(f, "  not parallel: the ray meets the plane (from the %s side, since <n, d> %s 0)\n\n",
                    r->ndotd < 0.0f ? "front" : "back", r->ndotd < 0.0f ? "<" : ">");
        else
            fputs("  parallel: <n, d> = 0, the ray never meets the plane (a ray lying in the plane\n"
                  "  counts as parallel too)\n\n", f);
    }

    fputs("Step 2: where?  t = (dist - <n, p0>) / <n, d>, then tmin <= t <= tmax\n", f);
    if (!r->meets) {
        fputs("  skipped: step 1 found no intersection with the plane\n\n", f);
    } else {
        fprintf(f, "  <n, p0> = %s\n", F(&fr, r->ndotp0));
        fprintf(f, "  t = (%s - %s) / %s = %s\n", F(&fr, r->plane.dist), FP(&fr, r->ndotp0),
                FP(&fr, r->ndotd), F(&fr, r->t));
        fprintf(f, "  interval test: %s <= %s <= %s is %s", F(&fr, ray->tmin), F(&fr, r->t),
                F(&fr, ray->tmax), r->in_interval ? "true" : "false");
        if (!r->in_interval)
            fprintf(f, " (%s)", r->t < ray->tmin ? (ray->tmin == 0.0f ? "the plane is behind the origin"
                                                                     : "t is before tmin")
                                                 : "t is beyond tmax");
        fputc('\n', f);
        if (r->have_point)
            fprintf(f, "  point p = p0 + t d = %s\n", V(&fr, r->p));
        fputc('\n', f);
    }

    fputs("Step 3: is p inside the polygon?\n", f);
    if (!r->have_point) {
        fputs("  2D tests skipped: there is no point p (no plane, or step 1 failed)\n", f);
    } else {
        fprintf(f, "  2D projection: drop %s (the largest component of n), p -> (%s, %s)%s\n",
                axis_name(r->axis), F(&fr, r->p2d.x), F(&fr, r->p2d.y),
                r->in_interval ? "" : "\n  (p is outside the interval, so these verdicts cannot make a hit)");
        if (r->shown[TEST_HALF_SPACE]) {
            fprintf(f, "  half-space           %-7s <cross(n, v[i+1]-v[i]), p - v[i]> >= 0 for every edge:",
                    inside_word(r->inside_half_space));
            for (size_t i = 0; i < r->n; i++)
                fprintf(f, " %s", F(&fr, r->edge_value[i]));
            fputc('\n', f);
            if (!r->info.convex)
                fputs("                               (the polygon is not convex: this is the intersection of\n"
                      "                               the edges' half-spaces, not the polygon)\n", f);
        }
        if (r->shown[TEST_LECTURE]) {
            fprintf(f, "  lecture pseudocode   %-7s contrast only: the slide dots p with the edge instead of with\n"
                       "                               the half-space normal cross(n, edge) (docs/03-inside.md)\n",
                    inside_word(r->inside_lecture));
            if (r->lecture_edge < r->n)
                fprintf(f, "                               edge %zu: d = <v%zu, edge> = %s < d2 = <p, edge> = %s, so it rejects p\n",
                        r->lecture_edge, r->lecture_edge, F(&fr, r->lecture_d), F(&fr, r->lecture_d2));
        }
        if (r->shown[TEST_CROSSING])
            fprintf(f, "  crossing (even-odd)  %-7s a ray along +x from p crosses the edges an %s number of times\n",
                    inside_word(r->inside_crossing), r->inside_crossing ? "odd" : "even");
        if (r->shown[TEST_WINDING])
            fprintf(f, "  winding (nonzero)    %-7s winding number %d\n", inside_word(r->inside_winding),
                    r->winding_number);
        if (r->shown[TEST_BARYCENTRIC]) {
            if (r->n != 3) {
                fputs("  barycentric          skipped (triangles only)\n", f);
            } else {
                fprintf(f, "  barycentric          %-7s a1 = %s, a2 = %s, a3 = %s (inside iff 0 <= a_i <= 1)\n"
                           "                               from the signed areas D(ABC) = %s, D(PBC) = %s,"
                           " D(APC) = %s, D(ABP) = %s\n",
                        inside_word(r->inside_bary), F(&fr, r->bary[0]), F(&fr, r->bary[1]),
                        F(&fr, r->bary[2]), F(&fr, r->area_abc), F(&fr, r->area_pbc),
                        F(&fr, r->area_apc), F(&fr, r->area_abp));
            }
        }
    }
    /* Whole-ray tests: they do all three steps at once, with or without a plane point. */
    if (r->shown[TEST_MOLLER_TRUMBORE]) {
        if (r->n != 3)
            fputs("  Moller-Trumbore      skipped (triangles only)\n", f);
        else if (r->mt_hit)
            fprintf(f, "  Moller-Trumbore      hit     t = %s, u = %s, v = %s (whole-ray test, float)\n",
                    F(&fr, r->mt_t), F(&fr, r->mt_u), F(&fr, r->mt_v));
        else
            fputs("  Moller-Trumbore      miss    (whole-ray test, float)\n", f);
    }
    if (r->shown[TEST_WATERTIGHT]) {
        if (r->wt_hit)
            fprintf(f, "  watertight           hit     winding number %d (%s rule), %s face, t = %s\n",
                    r->wt.winding, ph_fill_rule_name(r->rule),
                    r->wt.winding > 0 ? "front" : "back", F(&fr, r->wt.t));
        else
            fprintf(f, "  watertight           miss    winding number %d around the ray's line (%s rule)%s\n",
                    r->wt_winding, ph_fill_rule_name(r->rule), wt_miss_reason(r));
    }
    fputc('\n', f);

    fprintf(f, "Verdict (%s%s): ", ph_method_name(r->method),
            r->method == PH_METHOD_WATERTIGHT ? (r->rule == PH_RULE_NONZERO ? ", nonzero" : ", even-odd") : "");
    if (r->hit)
        fprintf(f, "HIT at t = %s, point %s, %s side, normal %s\n", F(&fr, r->ph.t),
                V(&fr, r->ph.point), r->ph.front ? "front" : "back", V(&fr, r->ph.normal));
    else
        fputs("MISS\n", f);

    if (r->hit) {
        fprintf(f, "\nWeights (%s) at the hit point:", ph_weights_name(r->kind));
        if (r->weights_status != PH_OK) {
            fprintf(f, " not available (%s)\n", ph_status_string(r->weights_status));
        } else {
            float sum = 0.0f;
            for (size_t i = 0; i < r->n; i++) {
                fprintf(f, " w%zu = %s", i, F(&fr, r->w[i]));
                sum += r->w[i];
            }
            fprintf(f, "  (sum %s)\n", F(&fr, sum));
            if (r->kind == PH_WEIGHTS_WACHSPRESS && !r->info.convex)
                fputs("  (Wachspress coordinates are meant for convex polygons)\n", f);
            if (r->attr) {
                fputs("Interpolated attribute: (", f);
                for (size_t k = 0; k < r->attr_dim; k++)
                    fprintf(f, "%s%s", k ? ", " : "", F(&fr, r->attr_out[k]));
                fputs(")  = sum of w_i * attr_i\n", f);
            }
            if (r->normals)
                fprintf(f, "Interpolated normal: %s  (sum of w_i * n_i, renormalised)\n",
                        V(&fr, r->normal_out));
        }
    }
}

/* ------------------------------------------------------------ JSON */

static void json_f(FILE *f, float x)
{
    char buf[32];
    if (!isfinite(x))
        fputs("null", f); /* JSON has no inf or NaN */
    else
        fputs(fmt_f(buf, x), f);
}

static void json_v(FILE *f, ph_vec3 a)
{
    fputc('[', f);
    json_f(f, a.x);
    fputs(", ", f);
    json_f(f, a.y);
    fputs(", ", f);
    json_f(f, a.z);
    fputc(']', f);
}

static void json_floats(FILE *f, const float *x, size_t n)
{
    fputc('[', f);
    for (size_t i = 0; i < n; i++) {
        if (i)
            fputs(", ", f);
        json_f(f, x[i]);
    }
    fputc(']', f);
}

static const char *json_b(bool b)
{
    return b ? "true" : "false";
}

static void print_json(FILE *f, const hit_report *r)
{
    fputs("{\n  \"ray\": {\"origin\": ", f);
    json_v(f, r->ray.org);
    fputs(", \"direction\": ", f);
    json_v(f, r->ray.dir);
    fputs(", \"tmin\": ", f);
    json_f(f, r->ray.tmin);
    fputs(", \"tmax\": ", f);
    json_f(f, r->ray.tmax);
    fputs("},\n  \"polygon\": [", f);
    for (size_t i = 0; i < r->n; i++) {
        if (i)
            fputs(", ", f);
        json_v(f, r->v[i]);
    }
    fputs("],\n  \"analysis\": {\"newell_normal\": ", f);
    json_v(f, r->newell);
    fputs(", \"area\": ", f);
    json_f(f, r->info.area);
    fputs(", \"plane\": ", f);
    if (r->have_plane) {
        fputs("{\"n\": ", f);
        json_v(f, r->plane.n);
        fputs(", \"dist\": ", f);
        json_f(f, r->plane.dist);
        fputc('}', f);
    } else {
        fputs("null", f);
    }
    fputs(", \"planarity_error\": ", f);
    json_f(f, r->info.planarity_error);
    fprintf(f, ", \"convex\": %s, \"defects\": [", json_b(r->info.convex));
    bool first = true;
    for (unsigned k = 0; k < 7; k++) {
        const uint32_t bit = 1u << k;
        if (r->info.defects & bit) {
            fprintf(f, "%s\"%s\"", first ? "" : ", ", ph_defect_name(bit));
            first = false;
        }
    }
    fprintf(f, "], \"rejected\": %s},\n", json_b((r->info.defects & PH_DEFECTS_REJECTED) != 0));

    fputs("  \"step1\": {\"n_dot_d\": ", f);
    if (r->have_plane)
        json_f(f, r->ndotd);
    else
        fputs("null", f);
    fprintf(f, ", \"meets_plane\": %s, \"side\": %s},\n", json_b(r->meets),
            !r->meets ? "null" : r->ndotd < 0.0f ? "\"front\"" : "\"back\"");

    fputs("  \"step2\": ", f);
    if (!r->meets) {
        fputs("null,\n", f);
    } else {
        fputs("{\"n_dot_p0\": ", f);
        json_f(f, r->ndotp0);
        fputs(", \"t\": ", f);
        json_f(f, r->t);
        fprintf(f, ", \"in_interval\": %s, \"point\": ", json_b(r->in_interval));
        if (r->have_point)
            json_v(f, r->p);
        else
            fputs("null", f);
        fputs("},\n", f);
    }

    fputs("  \"step3\": {", f);
    if (r->have_point) {
        fprintf(f, "\"dropped_axis\": \"%s\", \"point_2d\": [", axis_name(r->axis));
        json_f(f, r->p2d.x);
        fputs(", ", f);
        json_f(f, r->p2d.y);
        fputs("]", f);
    } else {
        fputs("\"dropped_axis\": null, \"point_2d\": null", f);
    }
    const bool pt = r->have_point;
    if (r->shown[TEST_HALF_SPACE]) {
        fputs(",\n    \"half-space\": ", f);
        if (pt) {
            fprintf(f, "{\"inside\": %s, \"convex\": %s, \"edge_values\": ", json_b(r->inside_half_space),
                    json_b(r->info.convex));
            json_floats(f, r->edge_value, r->n);
            fputc('}', f);
        } else {
            fputs("null", f);
        }
    }
    if (r->shown[TEST_LECTURE]) {
        fputs(",\n    \"half-space-lecture\": ", f);
        if (pt)
            fprintf(f, "{\"inside\": %s}", json_b(r->inside_lecture));
        else
            fputs("null", f);
    }
    if (r->shown[TEST_CROSSING]) {
        fputs(",\n    \"crossing\": ", f);
        if (pt)
            fprintf(f, "{\"inside\": %s}", json_b(r->inside_crossing));
        else
            fputs("null", f);
    }
    if (r->shown[TEST_WINDING]) {
        fputs(",\n    \"winding\": ", f);
        if (pt)
            fprintf(f, "{\"inside\": %s, \"winding_number\": %d}", json_b(r->inside_winding),
                    r->winding_number);
        else
            fputs("null", f);
    }
    if (r->shown[TEST_BARYCENTRIC]) {
        fputs(",\n    \"barycentric\": ", f);
        if (pt && r->n == 3) {
            fprintf(f, "{\"inside\": %s, \"weights\": ", json_b(r->inside_bary));
            json_floats(f, r->bary, 3);
            fputs(", \"area_abc\": ", f);
            json_f(f, r->area_abc);
            fputc('}', f);
        } else {
            fputs("null", f);
        }
    }
    if (r->shown[TEST_MOLLER_TRUMBORE]) {
        fputs(",\n    \"moller-trumbore\": ", f);
        if (r->n != 3) {
            fputs("null", f);
        } else if (r->mt_hit) {
            fputs("{\"hit\": true, \"t\": ", f);
            json_f(f, r->mt_t);
            fputs(", \"u\": ", f);
            json_f(f, r->mt_u);
            fputs(", \"v\": ", f);
            json_f(f, r->mt_v);
            fputc('}', f);
        } else {
            fputs("{\"hit\": false}", f);
        }
    }
    if (r->shown[TEST_WATERTIGHT]) {
        fprintf(f, ",\n    \"watertight\": {\"hit\": %s, \"rule\": \"%s\", \"winding\": %d",
                json_b(r->wt_hit), ph_fill_rule_name(r->rule), r->wt_hit ? r->wt.winding : r->wt_winding);
        if (r->wt_hit) {
            fprintf(f, ", \"front\": %s, \"t\": ", json_b(r->wt.winding > 0));
            json_f(f, r->wt.t);
        }
        fputc('}', f);
    }
    fputs("},\n", f);

    fprintf(f, "  \"hit\": {\"method\": \"%s\", \"rule\": \"%s\", \"hit\": %s", ph_method_name(r->method),
            ph_fill_rule_name(r->rule), json_b(r->hit));
    if (r->hit) {
        fputs(", \"t\": ", f);
        json_f(f, r->ph.t);
        fputs(", \"point\": ", f);
        json_v(f, r->ph.point);
        fputs(", \"normal\": ", f);
        json_v(f, r->ph.normal);
        fprintf(f, ", \"front\": %s", json_b(r->ph.front));
    }
    fputs("},\n", f);

    fputs("  \"weights\": ", f);
    if (r->hit && r->weights_status == PH_OK) {
        fprintf(f, "{\"kind\": \"%s\", \"values\": ", ph_weights_name(r->kind));
        json_floats(f, r->w, r->n);
        fputc('}', f);
    } else {
        fputs("null", f);
    }
    const bool have_w = r->hit && r->weights_status == PH_OK;
    fputs(",\n  \"attr\": ", f);
    if (have_w && r->attr)
        json_floats(f, r->attr_out, r->attr_dim);
    else
        fputs("null", f);
    fputs(",\n  \"normal\": ", f);
    if (have_w && r->normals)
        json_v(f, r->normal_out);
    else
        fputs("null", f);
    fputs("\n}\n", f);
}

/* ------------------------------------------------------------ main */

static const struct {
    const char *name;
    int         test;   /* TEST_* shown, -1 for all */
    ph_method   method; /* used for the verdict */
} hit_methods[] = {
    { "all",             -1,                   PH_METHOD_WATERTIGHT },
    { "half-space",      TEST_HALF_SPACE,      PH_METHOD_HALF_SPACE },
    { "crossing",        TEST_CROSSING,        PH_METHOD_CROSSING },
    { "winding",         TEST_WINDING,         PH_METHOD_WINDING },
    { "barycentric",     TEST_BARYCENTRIC,     PH_METHOD_BARYCENTRIC },
    { "moller-trumbore", TEST_MOLLER_TRUMBORE, PH_METHOD_MOLLER_TRUMBORE },
    { "watertight",      TEST_WATERTIGHT,      PH_METHOD_WATERTIGHT },
};

static const struct {
    const char *name;
    int         kind; /* ph_weights_kind, -1 for auto */
} hit_weights[] = {
    { "auto",        -1 },
    { "barycentric", PH_WEIGHTS_BARYCENTRIC },
    { "mean-value",  PH_WEIGHTS_MEAN_VALUE },
    { "wachspress",  PH_WEIGHTS_WACHSPRESS },
    { "fan",         PH_WEIGHTS_FAN },
};

int ph_cmd_hit(int argc, char **argv)
{
    const char *ray_s = NULL, *poly_s = NULL, *attr_s = NULL, *normals_s = NULL;
    const char *method_s = "all", *rule_s = "evenodd", *weights_s = "auto";
    bool json = false;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) {
            hit_help(stdout);
            return 0;
        }
        if (!strcmp(arg, "--json")) {
            json = true;
            continue;
        }
        static const char *const names[] = { "--ray", "--polygon", "--attr", "--normals",
                                             "--method", "--rule", "--weights" };
        const char **slots[] = { &ray_s, &poly_s, &attr_s, &normals_s, &method_s, &rule_s, &weights_s };
        bool matched = false, bad = false;
        for (size_t k = 0; k < sizeof names / sizeof names[0] && !matched; k++)
            matched = cli_opt(argc, argv, &i, names[k], slots[k], &bad, "hit");
        if (bad)
            return 2;
        if (!matched)
            return hit_usage_error("unknown option '%s'", arg);
    }
    if (!ray_s)
        return hit_usage_error("missing --ray \"ox oy oz  dx dy dz [tmin tmax]\"");
    if (!poly_s)
        return hit_usage_error("missing --polygon \"x y z, x y z, x y z, ...\"");

    int test_sel = -2;
    ph_method method = PH_METHOD_WATERTIGHT;
    for (size_t k = 0; k < sizeof hit_methods / sizeof hit_methods[0]; k++)
        if (!strcmp(method_s, hit_methods[k].name)) {
            test_sel = hit_methods[k].test;
            method = hit_methods[k].method;
        }
    if (test_sel == -2)
        return hit_usage_error("unknown --method '%s' (all, half-space, crossing, winding, "
                               "barycentric, moller-trumbore, watertight)", method_s);
    ph_fill_rule rule;
    if (!cli_parse_rule("hit", rule_s, &rule))
        return 2;
    int kind = -2;
    for (size_t k = 0; k < sizeof hit_weights / sizeof hit_weights[0]; k++)
        if (!strcmp(weights_s, hit_weights[k].name))
            kind = hit_weights[k].kind;
    if (kind == -2)
        return hit_usage_error("unknown --weights '%s' (auto, barycentric, mean-value, wachspress, fan)",
                               weights_s);

    /* The ray: 6 or 8 numbers; only tmin and tmax may be infinite. */
    float rv[8];
    size_t rn = 0;
    char msg[192];
    if (parse_numbers(ray_s, strlen(ray_s), rv, 8, &rn, 6, msg, sizeof msg) != 0)
        return hit_usage_error("--ray: %s", msg);
    if (rn != 6 && rn != 8)
        return hit_usage_error("--ray: expected 6 numbers (origin, direction) or 8 (with tmin tmax), got %zu", rn);
    for (size_t k = 0; k < 6 && k < rn; k++)
        if (isinf(rv[k]))
            return hit_usage_error("--ray: %s %zu is infinite", k < 3 ? "origin coordinate" : "direction coordinate",
                                   k % 3);
    ph_ray ray;
    ray.org = ph_vec3_make(rv[0], rv[1], rv[2]);
    ray.dir = ph_vec3_make(rv[3], rv[4], rv[5]);
    ray.tmin = rn == 8 ? rv[6] : 0.0f;
    ray.tmax = rn == 8 ? rv[7] : INFINITY;
    if (ray.dir.x == 0.0f && ray.dir.y == 0.0f && ray.dir.z == 0.0f)
        return hit_usage_error("--ray: the direction is the zero vector");
    if (ray.tmin > ray.tmax)
        return hit_usage_error("--ray: tmin %g is greater than tmax %g (the interval is empty)",
                               (double)ray.tmin, (double)ray.tmax);

    hit_tuples poly = { 0 }, attr = { 0 }, normals = { 0 };
    int rc = parse_tuples("--polygon", "vertex", poly_s, 3, &poly);
    if (rc)
        return rc;
    if (poly.count < 3) {
        hit_tuples_free(&poly);
        return hit_usage_error("--polygon: %zu vertices given, a polygon needs at least 3", poly.count);
    }
    const size_t n = poly.count;
    if (attr_s) {
        rc = parse_tuples("--attr", "tuple", attr_s, 0, &attr);
        if (!rc && attr.count != n)
            rc = hit_usage_error("--attr: %zu tuples for %zu vertices (one tuple per vertex)", attr.count, n);
    }
    if (!rc && normals_s) {
        rc = parse_tuples("--normals", "normal", normals_s, 3, &normals);
        if (!rc && normals.count != n)
            rc = hit_usage_error("--normals: %zu normals for %zu vertices (one per vertex)", normals.count, n);
    }
    if (!rc && kind == PH_WEIGHTS_BARYCENTRIC && n != 3)
        rc = hit_usage_error("--weights barycentric needs a triangle (the polygon has %zu vertices)", n);
    if (rc) {
        hit_tuples_free(&poly);
        hit_tuples_free(&attr);
        hit_tuples_free(&normals);
        return rc;
    }

    /* ph_vec3 is three packed floats (core.h), so the flat arrays are vertex arrays. */
    ph_vec3 *verts = malloc(n * sizeof *verts);
    ph_vec3 *nrm = normals_s ? malloc(n * sizeof *nrm) : NULL;
    hit_report *r = calloc(1, sizeof *r);
    float *edge_value = calloc(n, sizeof(float));
    float *w = calloc(n, sizeof(float));
    float *attr_out = calloc(attr.dim ? attr.dim : 1, sizeof(float));
    int status = 0;
    if (!verts || (normals_s && !nrm) || !r || !edge_value || !w || !attr_out) {
        fprintf(stderr, "polyhit hit: out of memory\n");
        status = 1;
    } else {
        for (size_t i = 0; i < n; i++) {
            verts[i] = ph_vec3_make(poly.val[3 * i], poly.val[3 * i + 1], poly.val[3 * i + 2]);
            if (nrm)
                nrm[i] = ph_vec3_make(normals.val[3 * i], normals.val[3 * i + 1], normals.val[3 * i + 2]);
        }
        r->ray = ray;
        r->v = verts;
        r->n = n;
        r->attr = attr_s ? attr.val : NULL;
        r->attr_dim = attr_s ? attr.dim : 0;
        r->normals = nrm;
        r->rule = rule;
        r->method = method;
        r->kind = kind >= 0 ? (ph_weights_kind)kind
                            : (n == 3 ? PH_WEIGHTS_BARYCENTRIC : PH_WEIGHTS_MEAN_VALUE);
        r->edge_value = edge_value;
        r->w = w;
        r->attr_out = attr_out;
        hit_compute(r, test_sel);
        if (json)
            print_json(stdout, r);
        else
            print_text(stdout, r);
        if (fflush(stdout) != 0 || ferror(stdout)) {
            fprintf(stderr, "polyhit hit: cannot write the output\n");
            status = 1;
        }
    }
    free(verts);
    free(nrm);
    free(r);
    free(edge_value);
    free(w);
    free(attr_out);
    hit_tuples_free(&poly);
    hit_tuples_free(&attr);
    hit_tuples_free(&normals);
    return status;
}
