/*
 * moller_trumbore.c - Moller & Trumbore, "Fast, Minimum Storage Ray-Triangle
 * Intersection", Journal of Graphics Tools 2(1), 1997.
 *
 * All three steps at once: solving p0 + t d = (1 - u - v) a + u b + v c by
 * Cramer's rule with scalar triple products, P = d x e2, det = <e1, P>,
 * u = <T, P> / det, Q = T x e1, v = <d, Q> / det, t = <e2, Q> / det, where
 * e1 = b - a, e2 = c - a, T = p0 - a. det = 0 is step 1 (the ray is parallel to
 * the plane), u, v >= 0, u + v <= 1 is the barycentric inside test and
 * tmin <= t <= tmax the interval test.
 *
 * Deliberately the classic form: single precision, no back-face culling, and
 * no epsilon around det (an epsilon depends on the scene's scale). Each face
 * computes its own u and v, so the two triangles of a shared edge round
 * differently there and a ray can pass between them; ph_intersect_watertight
 * is the test that cannot leak.
 */
#include "geom/internal.h"

bool ph_intersect_moller_trumbore(const ph_ray *ray, ph_vec3 a, ph_vec3 b, ph_vec3 c, float *t,
                                  float *u, float *v)
{
    if (!ray)
        return false;
    const ph_vec3 e1 = ph_vec3_sub(b, a);
    const ph_vec3 e2 = ph_vec3_sub(c, a);
    const ph_vec3 pvec = ph_vec3_cross(ray->dir, e2);
    const float det = ph_vec3_dot(e1, pvec);
    /* The comparisons below are written so that NaN (from NaN or infinite
     * input) makes them fail: a miss. */
    if (!(det != 0.0f))
        return false;
    const float inv_det = 1.0f / det;
    const ph_vec3 tvec = ph_vec3_sub(ray->org, a);
    const float uu = ph_vec3_dot(tvec, pvec) * inv_det;
    if (!(uu >= 0.0f && uu <= 1.0f))
        return false;
    const ph_vec3 qvec = ph_vec3_cross(tvec, e1);
    const float vv = ph_vec3_dot(ray->dir, qvec) * inv_det;
    if (!(vv >= 0.0f && uu + vv <= 1.0f))
        return false;
    const float tt = ph_vec3_dot(e2, qvec) * inv_det;
    if (!(tt >= ray->tmin && tt <= ray->tmax))
        return false;
    if (t) *t = tt;
    if (u) *u = uu;
    if (v) *v = vv;
    return true;
}
