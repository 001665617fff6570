/*
 * plane.c - steps 1 and 2 of the lecture (COMP0027 "Polygon Intersection",
 * "Ray Tracing a Polygon"): the plane of a polygon, the parallel test
 * <n, d> != 0, the ray parameter t = (dist - <n, p0>) / <n, d> obtained by
 * substituting the ray r(t) = p0 + t d into the plane <n, x> = dist, and the
 * closed interval test tmin <= t <= tmax.
 *
 * The plane's normal is Newell's (Newell 1972; Sutherland, Sproull &
 * Schumacker 1974), which is defined for every polygon with non-zero area.
 * Dot products and t are evaluated in double: products of two floats are exact
 * there, so <n, d> is zero only when it is (very nearly) zero, and t loses no
 * more than one rounding to the final float.
 */
#include "geom/internal.h"

#include <math.h>
#include <string.h>

/* <n, x> in double; the three products are exact. */
static double dot3_d(ph_vec3 n, ph_vec3 x)
{
    return (double)n.x * x.x + (double)n.y * x.y + (double)n.z * x.z;
}

ph_status ph_plane_from_polygon(const ph_vec3 *v, size_t n, ph_plane *out)
{
    if (out)
        memset(out, 0, sizeof *out);
    if (!v || !out || n < 3)
        return PH_ERROR_INVALID_ARGUMENT;
    double cx = 0.0, cy = 0.0, cz = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!ph_vec3_is_finite(v[i]))
            return PH_ERROR_DEGENERATE;
        cx += v[i].x;
        cy += v[i].y;
        cz += v[i].z;
    }
    double nn[3];
    ph__newell_normal_d(v, n, nn);
    const double len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    if (!(len > 0.0) || !isfinite(len))
        return PH_ERROR_DEGENERATE;
    const double ux = nn[0] / len, uy = nn[1] / len, uz = nn[2] / len;
    const double inv_n = 1.0 / (double)n;
    /* Through the centroid rather than through v[0]: for a slightly non-planar
     * polygon this is the plane that is closest to all vertices on average. */
    const double dist = (ux * cx + uy * cy + uz * cz) * inv_n;
    const float fdist = (float)dist;
    if (!isfinite(fdist))
        return PH_ERROR_DEGENERATE;
    out->n = ph_vec3_make((float)ux, (float)uy, (float)uz);
    out->dist = fdist;
    return PH_OK;
}

float ph_plane_signed_distance(const ph_plane *plane, ph_vec3 x)
{
    if (!plane)
        return NAN;
    return (float)(dot3_d(plane->n, x) - (double)plane->dist);
}

/* Step 1's <n, d> in double. NaN for NULL arguments. */
static double plane_ray_dot_d(const ph_plane *plane, const ph_ray *ray)
{
    if (!plane || !ray)
        return NAN;
    return dot3_d(plane->n, ray->dir);
}

float ph_plane_ray_dot(const ph_plane *plane, const ph_ray *ray)
{
    return (float)plane_ray_dot_d(plane, ray);
}

/* Step 1, "Does the ray intersect the plane?": <n, d> != 0, i.e. the ray is
 * not orthogonal to the plane normal. Decided on the double value so that a
 * dot product too small for a float still counts as meeting the plane. */
bool ph_ray_meets_plane(const ph_plane *plane, const ph_ray *ray)
{
    const double nd = plane_ray_dot_d(plane, ray);
    return nd != 0.0 && isfinite(nd);
}

/* Step 2, "Where does it intersect?": substituting p0 + t d into
 * <n, x> = dist gives t = (dist - <n, p0>) / <n, d>. */
float ph_ray_plane_t(const ph_plane *plane, const ph_ray *ray)
{
    if (!ph_ray_meets_plane(plane, ray))
        return NAN;
    const double num = (double)plane->dist - dot3_d(plane->n, ray->org);
    if (!isfinite(num))
        return NAN;
    return (float)(num / plane_ray_dot_d(plane, ray));
}

/* Step 2's interval test: only hits with tmin <= t <= tmax count (with
 * tmin = 0, nothing behind the camera). Written so that NaN compares false. */
bool ph_interval_contains(const ph_ray *ray, float t)
{
    if (!ray)
        return false;
    return t >= ray->tmin && t <= ray->tmax;
}

/* The intersection point p_int = p0 + t d, rounded once from double. */
ph_vec3 ph_ray_at(const ph_ray *ray, float t)
{
    if (!ray)
        return ph_vec3_make(NAN, NAN, NAN);
    const double td = t;
    return ph_vec3_make((float)(ray->org.x + td * ray->dir.x),
                        (float)(ray->org.y + td * ray->dir.y),
                        (float)(ray->org.z + td * ray->dir.z));
}

/* Steps 1 and 2 of the lecture's intersectPlane(ray, poly, tmin, tmax). A t
 * that overflowed to infinity (a ray almost parallel to the plane) is no
 * point on the plane and is not a hit even when tmax is infinite. */
bool ph_ray_plane_intersect(const ph_plane *plane, const ph_ray *ray, float *t_out,
                            ph_vec3 *p_out)
{
    const float t = ph_ray_plane_t(plane, ray);
    if (!isfinite(t) || !ph_interval_contains(ray, t))
        return false;
    if (t_out)
        *t_out = t;
    if (p_out)
        *p_out = ph_ray_at(ray, t);
    return true;
}
