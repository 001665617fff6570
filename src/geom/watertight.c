/*
 * watertight.c - the public entry point of the ray-space polygon test; the
 * kernel and its derivation live in geom/ray_space.h (Woop, Benthin & Wald,
 * JCGT 2013, generalised to n-gons by a winding number in ray space).
 */
#include "geom/internal.h"
#include "geom/ray_space.h"

bool ph_intersect_watertight(const ph_ray *ray, const ph_vec3 *v, size_t n, ph_fill_rule rule,
                             ph_ray_space_hit *out)
{
    if (!ray || !v || n < 3)
        return false;
    /* A polygon with no area has no plane to hit. In ray space rounding can make
     * a collinear triangle look like a thin one (pbrt-v4 found this case), so the
     * test is made on the world-space vertices, exactly, in double. */
    if (ph__polygon_has_zero_area(v, n))
        return false;
    ph_rs_ray rs;
    if (!ph__rs_setup(ray, &rs))
        return false;
    return ph__rs_polygon(&rs, &v[0].x, NULL, n, rule, out);
}
