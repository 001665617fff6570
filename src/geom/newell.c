/*
 * newell.c - Newell's polygon normal (M. E. Newell, 1972; described in
 * Sutherland, Sproull & Schumacker, "A Characterization of Ten Hidden-Surface
 * Algorithms", 1974): the vector whose components are twice the areas of the
 * polygon's projections onto the three coordinate planes. It is defined for any
 * polygon, planar or not, convex or not, and its length is twice the area.
 */
#include "geom/internal.h"

#include <math.h>

void ph__newell_normal_indexed_d(const float *pos, const uint32_t *idx, size_t n, double out[3])
{
    out[0] = out[1] = out[2] = 0.0;
    if (n < 3)
        return;
    const float *p0 = pos + 3 * (idx ? (size_t)idx[0] : 0);
    /* Summing cross(v[i]-v[0], v[i+1]-v[0]) over the fan is Newell's sum
     * translated to v[0]: the same vector, with smaller terms. */
    const float *p1 = pos + 3 * (idx ? (size_t)idx[1] : 1);
    double ax = (double)p1[0] - p0[0], ay = (double)p1[1] - p0[1], az = (double)p1[2] - p0[2];
    for (size_t i = 2; i < n; i++) {
        const float *p = pos + 3 * (idx ? (size_t)idx[i] : i);
        const double bx = (double)p[0] - p0[0], by = (double)p[1] - p0[1], bz = (double)p[2] - p0[2];
        out[0] += ay * bz - az * by;
        out[1] += az * bx - ax * bz;
        out[2] += ax * by - ay * bx;
        ax = bx; ay = by; az = bz;
    }
}

void ph__newell_normal_d(const ph_vec3 *v, size_t n, double out[3])
{
    ph__newell_normal_indexed_d(&v[0].x, NULL, n, out);
}

ph_vec3 ph_polygon_newell_normal(const ph_vec3 *v, size_t n)
{
    double d[3] = { 0.0, 0.0, 0.0 };
    if (v && n >= 3)
        ph__newell_normal_d(v, n, d);
    return ph_vec3_make((float)d[0], (float)d[1], (float)d[2]);
}

bool ph__area_is_negligible(const double normal[3], double diagonal)
{
    const double len = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(len > 0.0) || !isfinite(len))
        return true;
    return 0.5 * len <= (double)PH_ZERO_AREA_TOLERANCE * diagonal * diagonal;
}

/* The rule's last step for both forms below: with every corner in range
 * (ok), the area test of the Newell normal d against the diagonal of the box
 * [lo, hi]; d (zero when not ok) goes to normal. */
static bool zero_area_verdict(bool ok, const double d[3], const double lo[3], const double hi[3], double normal[3])
{
    bool zero = true;
    if (ok) {
        const double e[3] = { hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] };
        zero = ph__area_is_negligible(d, sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
    }
    if (normal) {
        normal[0] = d[0];
        normal[1] = d[1];
        normal[2] = d[2];
    }
    return zero;
}

/* ph__polygon_has_zero_area_indexed for a triangle: the same tests on the
 * same values (the triangle form of the Newell normal is bit-identical to the
 * loop's), without the loops' branches; a scene commit runs it on every
 * triangle. */
static bool triangle_has_zero_area(const float *p0, const float *p1, const float *p2, double normal[3])
{
    bool ok = true;
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        ok = ok & ph__coord_ok(p0[k]) & ph__coord_ok(p1[k]) & ph__coord_ok(p2[k]);
        const float l01 = p1[k] < p0[k] ? p1[k] : p0[k], h01 = p1[k] > p0[k] ? p1[k] : p0[k];
        lo[k] = p2[k] < l01 ? p2[k] : l01;
        hi[k] = p2[k] > h01 ? p2[k] : h01;
    }
    double d[3] = { 0.0, 0.0, 0.0 };
    if (ok)
        ph__newell_normal_tri_d(p0, p1, p2, d);
    return zero_area_verdict(ok, d, lo, hi, normal);
}

bool ph__polygon_has_zero_area_indexed(const float *pos, const uint32_t *idx, size_t n,
                                       double normal[3])
{
    if (pos && n == 3)
        return triangle_has_zero_area(pos + 3 * (idx ? (size_t)idx[0] : 0), pos + 3 * (idx ? (size_t)idx[1] : 1),
                                      pos + 3 * (idx ? (size_t)idx[2] : 2), normal);
    double d[3] = { 0.0, 0.0, 0.0 };
    double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    bool zero = !pos || n < 3;
    for (size_t i = 0; i < n && !zero; i++) {
        const float *p = pos + 3 * (idx ? (size_t)idx[i] : i);
        zero = !ph__coord_ok(p[0]) || !ph__coord_ok(p[1]) || !ph__coord_ok(p[2]);
        for (int k = 0; k < 3 && !zero; k++) { /* finite here: plain compares */
            lo[k] = p[k] < lo[k] ? p[k] : lo[k];
            hi[k] = p[k] > hi[k] ? p[k] : hi[k];
        }
    }
    if (!zero)
        ph__newell_normal_indexed_d(pos, idx, n, d);
    return zero_area_verdict(!zero, d, lo, hi, normal);
}

bool ph__polygon_has_zero_area(const ph_vec3 *v, size_t n)
{
    return ph__polygon_has_zero_area_indexed(v ? &v[0].x : NULL, NULL, n, NULL);
}
