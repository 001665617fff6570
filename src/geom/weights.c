/*
 * weights.c - barycentric and generalised barycentric coordinates, and the
 * interpolation of per-vertex attributes with them (the lecture's "weights that
 * can be used to interpolate any other per-vertex quantity").
 *   - Triangles: signed areas of the sub-triangles p b c, a p c, a b p over the
 *     area of a b c, measured along the triangle's normal, which is the
 *     lecture's D(PBC)/D(ABC) in 3D.
 *   - Mean value coordinates (Floater, "Mean value coordinates", CAGD 20(1),
 *     2003), evaluated with the stable formula of Hormann & Floater, "Mean
 *     value coordinates for arbitrary planar polygons", ACM TOG 25(4), 2006:
 *     with s_i = v_i - p, r_i = |s_i|,
 *     A_i = det(s_i, s_i+1) / 2 and D_i = <s_i, s_i+1>,
 *         w_i = (r_i-1 - D_i-1 / r_i) / A_i-1 + (r_i+1 - D_i / r_i) / A_i,
 *     a term dropped when its A is 0, and exact special cases at a vertex
 *     (r_i = 0) and on an edge (A_i = 0 and D_i < 0).
 *   - Wachspress coordinates (Wachspress 1975) in the area form given by Meyer,
 *     Barr, Lee & Desbrun, "Generalized barycentric coordinates on irregular
 *     polygons", JGT 7(1), 2002: w_i = C_i / (A_i-1 A_i) with C_i the signed
 *     area of v_i-1 v_i v_i+1; the same special cases on the boundary.
 *   - Fan weights: the barycentric weights of the fan triangle that holds p.
 *
 * The polygon is flattened by orthogonal projection along its unit Newell
 * normal: every s_i loses its component along the normal. Then det(s_i, s_i+1)
 * is <n, cross(s_i, s_i+1)>, and the weights do not depend on how the polygon
 * is placed in space. Everything is computed in double.
 *
 * Nothing here allocates, whatever n is: each weight needs only its vertex and
 * the two neighbours, so one pass over the polygon finds the special cases and
 * the sum of the raw weights, and a second pass recomputes each raw weight and
 * writes it divided by that sum. The raw weights are never stored in the float
 * output, where they could overflow near the boundary.
 */
#include "geom/internal.h"

#include <math.h>

/* ------------------------------------------------------------ small helpers */


static void sub_d(ph_vec3 a, ph_vec3 b, double out[3])
{
    out[0] = (double)a.x - b.x;
    out[1] = (double)a.y - b.y;
    out[2] = (double)a.z - b.z;
}

static void fill_nan(float *w, size_t n)
{
    for (size_t i = 0; i < n; i++)
        w[i] = NAN;
}

static void fill_zero(float *w, size_t n)
{
    for (size_t i = 0; i < n; i++)
        w[i] = 0.0f;
}

/* Barycentric weights of p in triangle abc, measured along the triangle's
 * normal N: w_a = <cross(b - p, c - p), N> / <N, N> and cyclically. The three
 * sub-triangle normals add up to N for every p, so the weights sum to 1 up to
 * rounding; at p == a the first is exactly 1 and the others exactly 0. False
 * for a zero-area or non-finite triangle. */
static bool barycentric_d(ph_vec3 a, ph_vec3 b, ph_vec3 c, ph_vec3 p, double w[3])
{
    double ab[3], ac[3], sa[3], sb[3], sc[3], nrm[3], x[3];
    sub_d(b, a, ab);
    sub_d(c, a, ac);
    ph__cross_d(ab, ac, nrm);
    const double nn = ph__dot_d(nrm, nrm);
    if (!(nn > 0.0) || !isfinite(nn))
        return false;
    sub_d(a, p, sa);
    sub_d(b, p, sb);
    sub_d(c, p, sc);
    ph__cross_d(sb, sc, x);
    w[0] = ph__dot_d(x, nrm) / nn;
    ph__cross_d(sc, sa, x);
    w[1] = ph__dot_d(x, nrm) / nn;
    ph__cross_d(sa, sb, x);
    w[2] = ph__dot_d(x, nrm) / nn;
    return isfinite(w[0]) && isfinite(w[1]) && isfinite(w[2]);
}

/* ------------------------------------------------- the flattened polygon */

/* A polygon seen from p: unit normal, and each vertex as s_i = v_i - p with its
 * normal component removed. */
typedef struct flat_polygon {
    const ph_vec3 *v;
    size_t         n;
    ph_vec3        p;
    double         unit[3]; /* unit Newell normal */
} flat_polygon;

/* Validates the common inputs. PH_OK when the weights can be computed. */
static ph_status flat_setup(const ph_vec3 *v, size_t n, ph_vec3 p, float *w, flat_polygon *fp)
{
    if (!v || !w)
        return PH_ERROR_INVALID_ARGUMENT;
    if (n < 3) {
        fill_nan(w, n);
        return PH_ERROR_INVALID_ARGUMENT;
    }
    if (!ph_vec3_is_finite(p) || ph__polygon_has_zero_area(v, n)) {
        fill_nan(w, n);
        return PH_ERROR_DEGENERATE;
    }
    double nrm[3];
    ph__newell_normal_d(v, n, nrm);
    const double len = sqrt(ph__dot_d(nrm, nrm));
    if (!(len > 0.0) || !isfinite(len)) {
        fill_nan(w, n);
        return PH_ERROR_DEGENERATE;
    }
    fp->v = v;
    fp->n = n;
    fp->p = p;
    fp->unit[0] = nrm[0] / len;
    fp->unit[1] = nrm[1] / len;
    fp->unit[2] = nrm[2] / len;
    return PH_OK;
}

/* s_i for vertex i (taken modulo n). A vertex equal to p gives exactly 0. */
static void flat_vertex(const flat_polygon *fp, size_t i, double s[3])
{
    sub_d(fp->v[i % fp->n], fp->p, s);
    const double h = ph__dot_d(s, fp->unit);
    s[0] -= h * fp->unit[0];
    s[1] -= h * fp->unit[1];
    s[2] -= h * fp->unit[2];
}

/* A_i = det(s_i, s_i+1) / 2, the signed area of triangle p v_i v_i+1. */
static double flat_area(const flat_polygon *fp, const double a[3], const double b[3])
{
    double x[3];
    ph__cross_d(a, b, x);
    return 0.5 * ph__dot_d(x, fp->unit);
}

/* The exact boundary answers: p at vertex i, or on edge (i, i+1) with
 * distances ri and rj from its ends (linear interpolation along the edge). */
static void write_vertex(float *w, size_t n, size_t i)
{
    fill_zero(w, n);
    w[i] = 1.0f;
}

static void write_edge(float *w, size_t n, size_t i, double ri, double rj)
{
    fill_zero(w, n);
    w[i] = (float)(rj / (ri + rj));
    w[(i + 1) % n] = (float)(ri / (ri + rj));
}

/* One pass of a generalised barycentric formula. raw(...) gives vertex i's
 * unnormalised weight from the flattened neighbours. With scale == 0 the pass
 * sums the raw weights into *sum, or writes the boundary answer and returns
 * true when p is on a vertex or edge; with scale != 0 it writes raw * scale. */
typedef double (*raw_weight_fn)(const flat_polygon *fp, size_t i, const double sp[3],
                                const double s[3], const double sn[3], double rp, double r,
                                double rn, double ap, double a);

static bool weights_pass(const flat_polygon *fp, raw_weight_fn raw, double scale, float *w,
                         double *sum)
{
    const size_t n = fp->n;
    double sp[3], s[3], sn[3];
    flat_vertex(fp, n - 1, sp);
    flat_vertex(fp, 0, s);
    double rp = sqrt(ph__dot_d(sp, sp)), r = sqrt(ph__dot_d(s, s));
    double ap = flat_area(fp, sp, s), dp = ph__dot_d(sp, s);
    if (scale == 0.0) {
        if (rp == 0.0) { write_vertex(w, n, n - 1); return true; }
        if (r == 0.0) { write_vertex(w, n, 0); return true; }
        if (ap == 0.0 && dp < 0.0) { write_edge(w, n, n - 1, rp, r); return true; }
    }
    double total = 0.0;
    for (size_t i = 0; i < n; i++) {
        flat_vertex(fp, i + 1, sn);
        const double rn = sqrt(ph__dot_d(sn, sn));
        const double a = flat_area(fp, s, sn), d = ph__dot_d(s, sn);
        if (scale == 0.0) {
            if (rn == 0.0) { write_vertex(w, n, (i + 1) % n); return true; }
            if (a == 0.0 && d < 0.0) { write_edge(w, n, i, r, rn); return true; }
        }
        const double wi = raw(fp, i, sp, s, sn, rp, r, rn, ap, a);
        if (scale == 0.0)
            total += wi;
        else
            w[i] = (float)(wi * scale);
        /* The dot product D_i-1 is recomputed by the mean value formula from
         * s_i-1 and s_i, so only positions, lengths and areas roll. */
        for (int k = 0; k < 3; k++) {
            sp[k] = s[k];
            s[k] = sn[k];
        }
        rp = r;
        r = rn;
        ap = a;
    }
    *sum = total;
    return false;
}

static ph_status weights_run(const flat_polygon *fp, raw_weight_fn raw, float *w)
{
    double sum = 0.0;
    if (weights_pass(fp, raw, 0.0, w, &sum))
        return PH_OK;
    /* Outside the polygon the raw weights can cancel (mean value) or meet a
     * pole on an edge's line (Wachspress): no weights exist there. */
    if (!(sum != 0.0) || !isfinite(sum)) {
        fill_nan(w, fp->n);
        return PH_ERROR_DEGENERATE;
    }
    weights_pass(fp, raw, 1.0 / sum, w, &sum);
    return PH_OK;
}

/* -------------------------------------------------------- the raw weights */

/* Hormann & Floater's tan(alpha/2) / r form: (r_i-1 - D_i-1 / r_i) / A_i-1 is
 * tan(alpha_i-1 / 2) / r_i up to a factor 2 shared by all weights, with no
 * trigonometry and no cancellation near the boundary. */
static double raw_mean_value(const flat_polygon *fp, size_t i, const double sp[3],
                             const double s[3], const double sn[3], double rp, double r,
                             double rn, double ap, double a)
{
    (void)fp;
    (void)i;
    double wi = 0.0;
    if (ap != 0.0)
        wi += (rp - ph__dot_d(sp, s) / r) / ap;
    if (a != 0.0)
        wi += (rn - ph__dot_d(s, sn) / r) / a;
    return wi;
}

/* C_i / (A_i-1 A_i). C_i is taken from the vertices themselves (exact float
 * differences), not from the s_i, so that it does not depend on p. */
static double raw_wachspress(const flat_polygon *fp, size_t i, const double sp[3],
                             const double s[3], const double sn[3], double rp, double r,
                             double rn, double ap, double a)
{
    (void)sp;
    (void)s;
    (void)sn;
    (void)rp;
    (void)r;
    (void)rn;
    const size_t n = fp->n;
    double e1[3], e2[3], x[3];
    sub_d(fp->v[i], fp->v[(i + n - 1) % n], e1);
    sub_d(fp->v[(i + 1) % n], fp->v[i], e2);
    ph__cross_d(e1, e2, x);
    const double c = 0.5 * ph__dot_d(x, fp->unit);
    return c / (ap * a);
}

/* ------------------------------------------------------------- public API */

ph_status ph_weights_barycentric(ph_vec3 a, ph_vec3 b, ph_vec3 c, ph_vec3 p, float w[3])
{
    if (!w)
        return PH_ERROR_INVALID_ARGUMENT;
    double d[3];
    if (!ph_vec3_is_finite(p) || !barycentric_d(a, b, c, p, d)) {
        fill_nan(w, 3);
        return PH_ERROR_DEGENERATE;
    }
    for (int k = 0; k < 3; k++)
        w[k] = (float)d[k];
    return PH_OK;
}

ph_status ph_weights_mean_value(const ph_vec3 *v, size_t n, ph_vec3 p, float *w)
{
    flat_polygon fp;
    const ph_status st = flat_setup(v, n, p, w, &fp);
    if (st != PH_OK)
        return st;
    return weights_run(&fp, raw_mean_value, w);
}

ph_status ph_weights_wachspress(const ph_vec3 *v, size_t n, ph_vec3 p, float *w)
{
    flat_polygon fp;
    const ph_status st = flat_setup(v, n, p, w, &fp);
    if (st != PH_OK)
        return st;
    return weights_run(&fp, raw_wachspress, w);
}

ph_status ph_weights_fan(const ph_vec3 *v, size_t n, ph_vec3 p, float *w)
{
    if (!v || !w)
        return PH_ERROR_INVALID_ARGUMENT;
    if (n < 3) {
        fill_nan(w, n);
        return PH_ERROR_INVALID_ARGUMENT;
    }
    /* The same rejections as the other weights, although one fan triangle
     * might still be usable: a polygon with a non-finite vertex has no answer. */
    if (!ph_vec3_is_finite(p) || ph__polygon_has_zero_area(v, n)) {
        fill_nan(w, n);
        return PH_ERROR_DEGENERATE;
    }
    /* The first fan triangle holding p (closed: its edges count), else the one
     * whose most negative weight is the least negative. */
    size_t best = 0;
    double best_min = -INFINITY, best_w[3] = { 0.0, 0.0, 0.0 };
    for (size_t i = 1; i + 1 < n; i++) {
        double d[3];
        if (!barycentric_d(v[0], v[i], v[i + 1], p, d))
            continue; /* a sliver of a fan adds nothing a renderer would draw */
        const double lo = fmin(d[0], fmin(d[1], d[2]));
        if (best == 0 || lo > best_min) {
            best = i;
            best_min = lo;
            best_w[0] = d[0];
            best_w[1] = d[1];
            best_w[2] = d[2];
        }
        if (lo >= 0.0)
            break;
    }
    if (best == 0) {
        fill_nan(w, n);
        return PH_ERROR_DEGENERATE;
    }
    fill_zero(w, n);
    w[0] = (float)best_w[0];
    w[best] = (float)best_w[1];
    w[best + 1] = (float)best_w[2];
    return PH_OK;
}

ph_status ph_polygon_weights(ph_weights_kind kind, const ph_vec3 *v, size_t n, ph_vec3 p,
                             float *w)
{
    switch (kind) {
    case PH_WEIGHTS_BARYCENTRIC:
        if (!v || !w)
            return PH_ERROR_INVALID_ARGUMENT;
        if (n != 3) {
            fill_nan(w, n);
            return PH_ERROR_INVALID_ARGUMENT;
        }
        return ph_weights_barycentric(v[0], v[1], v[2], p, w);
    case PH_WEIGHTS_MEAN_VALUE: return ph_weights_mean_value(v, n, p, w);
    case PH_WEIGHTS_WACHSPRESS: return ph_weights_wachspress(v, n, p, w);
    case PH_WEIGHTS_FAN: return ph_weights_fan(v, n, p, w);
    }
    return PH_ERROR_INVALID_ARGUMENT;
}

const char *ph_weights_name(ph_weights_kind kind)
{
    switch (kind) {
    case PH_WEIGHTS_BARYCENTRIC: return "barycentric";
    case PH_WEIGHTS_MEAN_VALUE: return "mean-value";
    case PH_WEIGHTS_WACHSPRESS: return "wachspress";
    case PH_WEIGHTS_FAN: return "fan";
    }
    return "unknown weights";
}

/* ----------------------------------------------------------- interpolation */

void ph_interpolate(const float *w, size_t n, const float *attr, size_t dim, float *out)
{
    if (!out || dim == 0)
        return;
    for (size_t k = 0; k < dim; k++) {
        double acc = 0.0;
        for (size_t i = 0; w && attr && i < n; i++)
            acc += (double)w[i] * attr[i * dim + k];
        out[k] = (float)acc;
    }
}

ph_vec3 ph_interpolate_normal(const float *w, size_t n, const ph_vec3 *normals)
{
    const ph_vec3 zero = { 0.0f, 0.0f, 0.0f };
    if (!w || !normals)
        return zero;
    double acc[3] = { 0.0, 0.0, 0.0 };
    for (size_t i = 0; i < n; i++) {
        acc[0] += (double)w[i] * normals[i].x;
        acc[1] += (double)w[i] * normals[i].y;
        acc[2] += (double)w[i] * normals[i].z;
    }
    const double len = sqrt(ph__dot_d(acc, acc));
    if (!(len > 0.0) || !isfinite(len))
        return zero;
    return ph_vec3_make((float)(acc[0] / len), (float)(acc[1] / len), (float)(acc[2] / len));
}
