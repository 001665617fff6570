/*
 * intersect.c - the lecture's intersectPoly(ray, poly, tmin, tmax) (COMP0027
 * "Polygon Intersection", pseudocode slide): the polygon's plane, step 1
 * (<n, d> != 0), step 2 (t and the interval test), then step 3 with the inside
 * test the caller chooses. The two whole-ray tests (Moller & Trumbore 1997;
 * Woop, Benthin & Wald 2013) do steps 2 and 3 themselves and supply their own
 * t; the plane still rejects degenerate polygons and gives the normal and the
 * side that was hit.
 */
#include "geom/internal.h"

#include <math.h>

bool ph_intersect_polygon(const ph_ray *ray, const ph_polygon *poly, ph_method method,
                          ph_fill_rule rule, ph_polygon_hit *hit)
{
    if (!ray || !poly || !poly->v || poly->n < 3)
        return false;
    const ph_vec3 *v = poly->v;
    const size_t n = poly->n;
    if ((method == PH_METHOD_BARYCENTRIC || method == PH_METHOD_MOLLER_TRUMBORE) && n != 3)
        return false;

    /* Step 0: the plane. Zero area or non-finite vertices: nothing to hit
     * (this also rejects collinear triangles that rounding would make look
     * thin to the later tests). */
    ph_plane plane;
    if (ph_plane_from_polygon(v, n, &plane) != PH_OK)
        return false;

    /* Step 1: parallel and in-plane rays miss, whatever the method. */
    if (!ph_ray_meets_plane(&plane, ray))
        return false;

    float t = NAN;
    ph_vec3 p = ph_vec3_make(NAN, NAN, NAN);
    switch (method) {
    case PH_METHOD_HALF_SPACE:
    case PH_METHOD_CROSSING:
    case PH_METHOD_WINDING:
    case PH_METHOD_BARYCENTRIC: {
        /* Step 2: where, and is it in the interval? */
        if (!ph_ray_plane_intersect(&plane, ray, &t, &p))
            return false;
        /* Step 3: is the point inside? */
        bool inside = false;
        if (method == PH_METHOD_HALF_SPACE)
            inside = ph_inside_half_space(v, n, plane.n, p);
        else if (method == PH_METHOD_CROSSING)
            inside = ph_inside_crossing(v, n, plane.n, p);
        else if (method == PH_METHOD_WINDING)
            inside = ph_inside_winding(v, n, plane.n, p);
        else
            inside = ph_inside_barycentric(v[0], v[1], v[2], p, NULL);
        if (!inside)
            return false;
        break;
    }
    case PH_METHOD_MOLLER_TRUMBORE:
        if (!ph_intersect_moller_trumbore(ray, v[0], v[1], v[2], &t, NULL, NULL))
            return false;
        p = ph_ray_at(ray, t);
        break;
    case PH_METHOD_WATERTIGHT: {
        ph_ray_space_hit rs;
        if (!ph_intersect_watertight(ray, v, n, rule, &rs))
            return false;
        t = rs.t;
        p = ph_ray_at(ray, t);
        break;
    }
    case PH_METHOD_COUNT:
    default:
        return false;
    }

    if (hit) {
        hit->t = t;
        hit->point = p;
        hit->normal = plane.n;
        /* The sign in double: a float <n, d> could underflow to zero. */
        const double nd = (double)plane.n.x * ray->dir.x + (double)plane.n.y * ray->dir.y +
                          (double)plane.n.z * ray->dir.z;
        hit->front = nd < 0.0;
    }
    return true;
}
