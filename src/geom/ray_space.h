/*
 * geom/ray_space.h - the watertight ray-space polygon kernel, shared by the
 * lecture-layer function ph_intersect_watertight and by the scene's leaf tests.
 *
 * Woop, Benthin & Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013:
 * permute the axes so that the ray direction's largest component becomes z
 * (swapping x and y when that component is negative, which keeps handedness),
 * then shear so that the ray is the +z axis through the origin. A vertex p maps
 * to A = p - org, (A[kx] - Sx A[kz], A[ky] - Sy A[kz], Sz A[kz]); on the ray,
 * the third coordinate is t.
 *
 * polyhit generalises the triangle test to any polygon: the ray hits the
 * polygon iff the polygon's winding number around the 2D origin is inside under
 * the fill rule. The winding number counts crossings of the +x axis (Hormann &
 * Agathos 2001) with
 *   - a half-open rule on y: an edge a->b crosses upward iff ay <= 0 < by, and
 *     downward iff by <= 0 < ay, so a vertex on the axis belongs to one side;
 *   - a strict rule on the edge function e(a, b) = ax*by - ay*bx (e > 0: the
 *     origin is left of a->b): an upward edge counts +1 iff e > 0, a downward one
 *     -1 iff e < 0, and e == 0 counts nothing.
 * Both decisions depend only on the edge's two projected endpoints, and for the
 * reversed edge b->a of a neighbouring face they give exactly the opposite
 * answer (fl(x*y) = fl(y*x) and fl(p - q) = -fl(q - p) without FMA
 * contraction), so the shared edge's contributions cancel and a ray through it
 * lands in exactly one of the two faces. A non-zero float e always has the exact
 * sign, because rounding is monotonic; only e == 0 (and the NaN of an overflow)
 * is re-evaluated in double, where the products of two floats are exact and
 * the sign is therefore exact.
 *
 * The kernel must be compiled without FMA contraction (-ffp-contract=off).
 */
#ifndef PH_GEOM_RAY_SPACE_H
#define PH_GEOM_RAY_SPACE_H

#include "polyhit/geom.h"

#include <math.h>

#if defined(__GNUC__)
#  define PH__RS_LIKELY(x) __builtin_expect(!!(x), 1)
#else
#  define PH__RS_LIKELY(x) (x)
#endif

/* A ray prepared for ray-space tests: computed once per ray. */
typedef struct ph_rs_ray {
    float org[3];   /* ray origin */
    float dir[3];   /* ray direction (for the box clamp of n-gons) */
    int   kx, ky, kz; /* axis permutation: kz is the dominant axis of dir */
    float sx, sy, sz; /* shear: dir[kx]/dir[kz], dir[ky]/dir[kz], 1/dir[kz] */
    float tmin, tmax; /* the closed interval */
} ph_rs_ray;

/* Prepares a ray. Returns false (a ray that hits nothing) outside the
 * supported range (geom.h, PH_COORD_LIMIT): an origin coordinate beyond it or
 * not finite, a direction that is not finite or whose largest component is
 * not in [1 / PH_COORD_LIMIT, PH_COORD_LIMIT] (zero directions included). */
static inline bool ph__rs_setup(const ph_ray *ray, ph_rs_ray *rs)
{
    const float d[3] = { ray->dir.x, ray->dir.y, ray->dir.z };
    const float ad[3] = { fabsf(d[0]), fabsf(d[1]), fabsf(d[2]) };
    int kz = 0;
    if (ad[1] > ad[kz]) kz = 1;
    if (ad[2] > ad[kz]) kz = 2;
    if (!(ad[kz] >= 1.0f / PH_COORD_LIMIT && ad[kz] <= PH_COORD_LIMIT) || !isfinite(ad[0]) ||
        !isfinite(ad[1]) || !isfinite(ad[2]))
        return false;
    const float o[3] = { ray->org.x, ray->org.y, ray->org.z };
    for (int k = 0; k < 3; k++)
        if (!(o[k] >= -PH_COORD_LIMIT && o[k] <= PH_COORD_LIMIT))
            return false;
    int kx = kz == 2 ? 0 : kz + 1;
    int ky = kx == 2 ? 0 : kx + 1;
    if (d[kz] < 0.0f) {
        int tmp = kx;
        kx = ky;
        ky = tmp;
    }
    rs->org[0] = ray->org.x;
    rs->org[1] = ray->org.y;
    rs->org[2] = ray->org.z;
    rs->dir[0] = d[0];
    rs->dir[1] = d[1];
    rs->dir[2] = d[2];
    rs->kx = kx;
    rs->ky = ky;
    rs->kz = kz;
    rs->sx = d[kx] / d[kz];
    rs->sy = d[ky] / d[kz];
    rs->sz = 1.0f / d[kz];
    rs->tmin = ray->tmin;
    rs->tmax = ray->tmax;
    return true;
}

/* Projects vertex p into ray space: out[0], out[1] in the 2D plane, out[2] = the
 * ray parameter of p's foot on the ray's axis. A vertex always projects to the
 * same three floats for the same ray, whichever face asks. */
static inline void ph__rs_project(const ph_rs_ray *rs, const float *p, float out[3])
{
    const float a[3] = { p[0] - rs->org[0], p[1] - rs->org[1], p[2] - rs->org[2] };
    const float az = a[rs->kz];
    out[0] = a[rs->kx] - rs->sx * az;
    out[1] = a[rs->ky] - rs->sy * az;
    out[2] = rs->sz * az;
}

/* The 2D edge function e(a, b) = ax*by - ay*bx in float (twice the signed area
 * of the triangle (origin, a, b)). */
static inline float ph__rs_edge(float ax, float ay, float bx, float by)
{
    return ax * by - ay * bx;
}

/* The exact sign (-1, 0, +1) of the edge function, given its float value e. */
static inline int ph__rs_edge_sign(float e, float ax, float ay, float bx, float by)
{
    if (e > 0.0f) return 1;
    if (e < 0.0f) return -1;
    /* Zero, or NaN from inf - inf when both products overflowed (coordinates
     * near 1e30): the double products are exact and do not overflow. A NaN
     * coordinate stays NaN and counts nothing. */
    const double d = (double)ax * (double)by - (double)ay * (double)bx;
    return (d > 0.0) - (d < 0.0);
}

/* One edge's contribution to the winding number around the origin, given the
 * sign of its edge function (computed lazily by the caller only when the edge
 * crosses the x axis). */
static inline int ph__rs_crossing(float ay, float by)
{
    if (ay <= 0.0f)
        return by > 0.0f ? 1 : 0;   /* upward */
    return by <= 0.0f ? -1 : 0;     /* downward */
}

static inline bool ph__rs_rule_inside(int winding, ph_fill_rule rule)
{
    return rule == PH_RULE_NONZERO ? winding != 0 : (winding & 1) != 0;
}

/* The winding number in ray space has the opposite sign to the one polyhit
 * reports: a polygon counter-clockwise about its normal, hit from the front,
 * appears clockwise looking along the ray. Reported windings are > 0 for front. */
#define PH__RS_FRONT_SIGN (-1)

/* Vertex i of a face: pos + 3 * (idx ? idx[i] : i). */
static inline const float *ph__rs_vertex(const float *pos, const uint32_t *idx, size_t i)
{
    return pos + 3 * (idx ? (size_t)idx[i] : i);
}

/* t and the weights of b and c for projected triangle corners a, b, c, from
 * the edge functions in double (exact products of floats). False when the
 * projected triangle has no area. */
static inline bool ph__rs_triangle_d(const float a[3], const float b[3], const float c[3], float *t,
                                     float *u, float *v)
{
    const double da = (double)b[0] * c[1] - (double)b[1] * c[0];
    const double db = (double)c[0] * a[1] - (double)c[1] * a[0];
    const double dc = (double)a[0] * b[1] - (double)a[1] * b[0];
    const double dd = da + db + dc;
    if (!(dd != 0.0))
        return false;
    *t = (float)((da * a[2] + db * b[2] + dc * c[2]) / dd);
    *u = (float)(db / dd);
    *v = (float)(dc / dd);
    return true;
}

/* Projected triangle a, b, c: its winding number around the origin by the
 * crossing rule, and in e[] the edge functions of the edges opposite a, b
 * and c (the unnormalised barycentric weights of a, b and c). */
static inline int ph__rs_tri_winding(const float a[3], const float b[3], const float c[3], float e[3])
{
    e[0] = ph__rs_edge(b[0], b[1], c[0], c[1]);
    e[1] = ph__rs_edge(c[0], c[1], a[0], a[1]);
    e[2] = ph__rs_edge(a[0], a[1], b[0], b[1]);
    int w = 0;
    const int cab = ph__rs_crossing(a[1], b[1]);
    const int cbc = ph__rs_crossing(b[1], c[1]);
    const int cca = ph__rs_crossing(c[1], a[1]);
    if (cab && ph__rs_edge_sign(e[2], a[0], a[1], b[0], b[1]) == cab) w += cab;
    if (cbc && ph__rs_edge_sign(e[0], b[0], b[1], c[0], c[1]) == cbc) w += cbc;
    if (cca && ph__rs_edge_sign(e[1], c[0], c[1], a[0], a[1]) == cca) w += cca;
    return w;
}

/* t and the weights of b and c of projected triangle a, b, c with edge
 * functions e[] (ph__rs_tri_winding): in float, or when an edge function is
 * zero (on an edge or a vertex) or the determinant overflows, from the exact
 * double products. False when the projected triangle has no area. */
static inline bool ph__rs_tri_tuv(const float a[3], const float b[3], const float c[3], const float e[3],
                                  float *t, float *u, float *v)
{
    const float det = e[0] + e[1] + e[2];
    if (PH__RS_LIKELY(e[0] != 0.0f && e[1] != 0.0f && e[2] != 0.0f && isfinite(det) && det != 0.0f)) {
        const float inv = 1.0f / det;
        *t = (e[0] * a[2] + e[1] * b[2] + e[2] * c[2]) * inv;
        *u = e[1] * inv;
        *v = e[2] * inv;
        return true;
    }
    return ph__rs_triangle_d(a, b, c, t, u, v);
}

/* A hit into *out (may be NULL): t, the reported winding of ray-space
 * winding number w, the weights and the fan triangle. */
static inline void ph__rs_hit_out(ph_ray_space_hit *out, float t, int w, float u, float v, size_t fan)
{
    if (out) {
        out->t = t;
        out->winding = PH__RS_FRONT_SIGN * w;
        out->u = u;
        out->v = v;
        out->fan = (uint32_t)fan;
    }
}

/* Whether o + t d lies in box [lo, hi] on every axis as float arithmetic
 * sees it: fl(lo - o) <= fl(t d) <= fl(hi - o). Rounding is monotonic, so
 * this holds for any box that contains [lo, hi] too, and since fl(p - o) is
 * monotonic in p, the SIMD kernels can take the minimum and maximum of the
 * corners' offsets p - o, which they have, instead of the box's. A point in
 * an axis plane through the origin passes only at t d == 0 on that axis
 * (t == 0, unless t d underflows). No division. */
static inline bool ph__rs_within(const ph_rs_ray *rs, const float lo[3], const float hi[3], float t)
{
    bool within = true;
    for (int k = 0; k < 3; k++) {
        const float p = t * rs->dir[k];
        within = within && lo[k] - rs->org[k] <= p && p <= hi[k] - rs->org[k];
    }
    return within;
}

/* t, clamped to the interval in which the ray crosses the bounding box of
 * face pos/idx (n corners), in double. For a polygon that lies in an axis
 * plane (a flat box) t becomes where the ray meets that plane, rounded once,
 * so a face through the ray's origin is met at exactly t = 0 (points on such
 * faces, docs/inside.md). Elsewhere the clamp acts only within rounding of
 * the box. A ray through a corner or an edge of the box may leave it, in
 * double, before it enters: then t is clamped between the two, which is
 * within rounding of that corner or edge (clamping only when entry <= exit
 * once let a far t through, and the closest hit then missed a face that the
 * all-hit list had first). A NaN t becomes the lower end. */
static inline float ph__rs_box_clamp(const ph_rs_ray *rs, const float *pos, const uint32_t *idx, size_t n,
                                     float t)
{
    float lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (size_t i = 0; i < n; i++) {
        const float *w = ph__rs_vertex(pos, idx, i);
        for (int k = 0; k < 3; k++) { /* fmin/fmax without the calls: a NaN is skipped */
            lo[k] = w[k] < lo[k] ? w[k] : lo[k];
            hi[k] = w[k] > hi[k] ? w[k] : hi[k];
        }
    }
    if (ph__rs_within(rs, lo, hi, t))
        return t;
    double enter = -INFINITY, leave = INFINITY;
    for (int k = 0; k < 3; k++) {
        if (rs->dir[k] == 0.0f)
            continue;
        double a = ((double)lo[k] - rs->org[k]) / rs->dir[k], b = ((double)hi[k] - rs->org[k]) / rs->dir[k];
        if (a > b) {
            const double s = a;
            a = b;
            b = s;
        }
        enter = a > enter ? a : enter;
        leave = b < leave ? b : leave;
    }
    const double t_lo = leave < enter ? leave : enter, t_hi = leave < enter ? enter : leave;
    double tp = t;
    tp = tp >= t_lo ? tp : t_lo;
    tp = tp <= t_hi ? tp : t_hi;
    return (float)tp;
}

/* What ph__rs_tri_t found. */
enum { PH__RS_TRI_NONE = 0, PH__RS_TRI_DONE = 1, PH__RS_TRI_CLAMP = 2 };

/* t and the weights of b and c of the triangle with corners p0, p1, p2,
 * projected to a, b, c with edge functions e[] (ph__rs_tri_winding).
 * PH__RS_TRI_NONE when the projected triangle has no area; PH__RS_TRI_DONE
 * when the point lies in the triangle's box (in the sense of ph__rs_within),
 * so that t is final; else PH__RS_TRI_CLAMP: t still needs ph__rs_box_clamp
 * (over the triangle's corners, or a polygon's, whose box contains them).
 * The clamp keeps every hit point within its face's box: t is Woop et al.'s
 * interpolation of depths by weights that are exact in sign only, and on a
 * sliver at large coordinates their rounding can move t by far more than the
 * face's extent (a point off the face that the BVH's padded boxes would
 * cull, so that the scene and the face's own test would disagree). */
static inline int ph__rs_tri_t(const ph_rs_ray *rs, const float *p0, const float *p1, const float *p2,
                               const float a[3], const float b[3], const float c[3], const float e[3],
                               float *t, float *u, float *v)
{
    if (!ph__rs_tri_tuv(a, b, c, e, t, u, v))
        return PH__RS_TRI_NONE;
    float lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        const float m = p0[k] < p1[k] ? p0[k] : p1[k], x = p0[k] > p1[k] ? p0[k] : p1[k];
        lo[k] = m < p2[k] ? m : p2[k];
        hi[k] = x > p2[k] ? x : p2[k];
    }
    return ph__rs_within(rs, lo, hi, *t) ? PH__RS_TRI_DONE : PH__RS_TRI_CLAMP;
}

/* Triangle pa, pb, pc (3 floats each). On a hit within the interval fills
 * *out. */
static inline bool ph__rs_triangle(const ph_rs_ray *rs, const float *pa, const float *pb,
                                   const float *pc, ph_fill_rule rule, ph_ray_space_hit *out)
{
    float a[3], b[3], c[3], e[3];
    ph__rs_project(rs, pa, a);
    ph__rs_project(rs, pb, b);
    ph__rs_project(rs, pc, c);
    const int w = ph__rs_tri_winding(a, b, c, e);
    if (!ph__rs_rule_inside(w, rule))
        return false;
    float t, u, v;
    const int r = ph__rs_tri_t(rs, pa, pb, pc, a, b, c, e, &t, &u, &v);
    if (r == PH__RS_TRI_NONE)
        return false;
    if (r == PH__RS_TRI_CLAMP) {
        const float corners[9] = { pa[0], pa[1], pa[2], pb[0], pb[1], pb[2], pc[0], pc[1], pc[2] };
        t = ph__rs_box_clamp(rs, corners, NULL, 3, t);
    }
    if (!(t >= rs->tmin && t <= rs->tmax))
        return false;
    ph__rs_hit_out(out, t, w, u, v, 0);
    return true;
}

/* A polygon's fan triangle with corners p0, p1, p2: ph__rs_tri_t of its
 * projection, as ph__rs_triangle computes it. */
static inline int ph__rs_fan_tri(const ph_rs_ray *rs, const float *p0, const float *p1, const float *p2,
                                 float *t, float *u, float *v)
{
    float a[3], b[3], c[3], e[3];
    ph__rs_project(rs, p0, a);
    ph__rs_project(rs, p1, b);
    ph__rs_project(rs, p2, c);
    e[0] = ph__rs_edge(b[0], b[1], c[0], c[1]);
    e[1] = ph__rs_edge(c[0], c[1], a[0], a[1]);
    e[2] = ph__rs_edge(a[0], a[1], b[0], b[1]);
    return ph__rs_tri_t(rs, p0, p1, p2, a, b, c, e, t, u, v);
}

/* The hit of polygon pos/idx (n corners) on its fan triangle (0, k+1, k+2):
 * that triangle's t (clamped by ph__rs_box_clamp) and weights. False when
 * the projected triangle has no area. */
static inline bool ph__rs_fan_hit(const ph_rs_ray *rs, const float *pos, const uint32_t *idx, size_t n,
                                  size_t k, float *t, float *u, float *v)
{
    const int r = ph__rs_fan_tri(rs, ph__rs_vertex(pos, idx, 0), ph__rs_vertex(pos, idx, k + 1),
                                 ph__rs_vertex(pos, idx, k + 2), t, u, v);
    if (r == PH__RS_TRI_CLAMP)
        *t = ph__rs_box_clamp(rs, pos, idx, n, *t);
    return r != PH__RS_TRI_NONE;
}

/* Any polygon of n >= 3 vertices, vertex i at ph__rs_vertex(pos, idx, i). The
 * winding number w comes from one pass over the edges. For a hit, a second
 * pass over the fan triangles (0, k+1, k+2) finds the first whose own winding
 * number has w's sign, and t, u and v are that triangle's (ph__rs_fan_hit):
 * the hit point lies on the fan triangulation of the polygon (for a planar
 * polygon, on the polygon). One such triangle exists: the polygon's boundary
 * is the sum of its fan triangles' boundaries, each diagonal run once each
 * way, and the crossing rule's contributions of an edge and of its reverse
 * cancel exactly (the same floats, opposite signs), so w is the sum of the
 * fan triangles' windings, on edges and vertices too. No allocation. */
static inline bool ph__rs_polygon(const ph_rs_ray *rs, const float *pos, const uint32_t *idx,
                                  size_t n, ph_fill_rule rule, ph_ray_space_hit *out)
{
    if (n == 3)
        return ph__rs_triangle(rs, ph__rs_vertex(pos, idx, 0), ph__rs_vertex(pos, idx, 1),
                               ph__rs_vertex(pos, idx, 2), rule, out);
    if (n < 3)
        return false;
    float first[3], a[3], b[3];
    ph__rs_project(rs, ph__rs_vertex(pos, idx, 0), first);
    a[0] = first[0]; a[1] = first[1]; a[2] = first[2];
    int w = 0;
    for (size_t i = 1; i <= n; i++) {
        if (i < n) {
            ph__rs_project(rs, ph__rs_vertex(pos, idx, i), b);
        } else {
            b[0] = first[0]; b[1] = first[1]; b[2] = first[2];
        }
        const int c = ph__rs_crossing(a[1], b[1]);
        if (c && ph__rs_edge_sign(ph__rs_edge(a[0], a[1], b[0], b[1]), a[0], a[1], b[0], b[1]) == c)
            w += c;
        a[0] = b[0]; a[1] = b[1]; a[2] = b[2];
    }
    if (!ph__rs_rule_inside(w, rule))
        return false;
    ph__rs_project(rs, ph__rs_vertex(pos, idx, 1), a);
    for (size_t k = 0; k + 2 < n; k++) {
        float e[3];
        ph__rs_project(rs, ph__rs_vertex(pos, idx, k + 2), b);
        const int wk = ph__rs_tri_winding(first, a, b, e);
        if (wk != 0 && (wk > 0) == (w > 0)) {
            float t, u, v;
            if (!ph__rs_fan_hit(rs, pos, idx, n, k, &t, &u, &v) || !(t >= rs->tmin && t <= rs->tmax))
                return false;
            ph__rs_hit_out(out, t, w, u, v, k);
            return true;
        }
        a[0] = b[0]; a[1] = b[1]; a[2] = b[2];
    }
    return false; /* not reached: see above */
}

#endif /* PH_GEOM_RAY_SPACE_H */
