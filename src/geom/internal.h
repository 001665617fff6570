/*
 * geom/internal.h - helpers shared inside the lecture layer and by the scene.
 */
#ifndef PH_GEOM_INTERNAL_H
#define PH_GEOM_INTERNAL_H

#include "polyhit/geom.h"

#include <math.h>

/* Newell's normal in double, relative to v[0] (sum of cross(v[i]-v[0],
 * v[i+1]-v[0])), which loses less to cancellation than the textbook form and is
 * exactly zero for a polygon whose vertices differ in only one coordinate. */
void ph__newell_normal_d(const ph_vec3 *v, size_t n, double out[3]);

/* Same, for vertices given as pos + 3 * idx[i] (idx may be NULL: identity). */
void ph__newell_normal_indexed_d(const float *pos, const uint32_t *idx, size_t n, double out[3]);

/* ph__newell_normal_indexed_d of one quad p[0..3] (12 floats), bit for bit:
 * the loop's two fan terms, added to +0.0 in its order. */
static inline void ph__newell_normal_quad_d(const float *p, double out[3])
{
    const double ax = (double)p[3] - p[0], ay = (double)p[4] - p[1], az = (double)p[5] - p[2];
    const double bx = (double)p[6] - p[0], by = (double)p[7] - p[1], bz = (double)p[8] - p[2];
    const double cx = (double)p[9] - p[0], cy = (double)p[10] - p[1], cz = (double)p[11] - p[2];
    out[0] = (0.0 + (ay * bz - az * by)) + (by * cz - bz * cy);
    out[1] = (0.0 + (az * bx - ax * bz)) + (bz * cx - bx * cz);
    out[2] = (0.0 + (ax * by - ay * bx)) + (bx * cy - by * cx);
}

/* ph__newell_normal_indexed_d of one triangle, bit for bit (the sum starts at
 * +0.0, so a -0.0 term becomes +0.0 there too), inlined for a scene hit's
 * normal, which is recomputed from the triangle's corners on every hit. */
static inline void ph__newell_normal_tri_d(const float *p0, const float *p1, const float *p2, double out[3])
{
    const double ax = (double)p1[0] - p0[0], ay = (double)p1[1] - p0[1], az = (double)p1[2] - p0[2];
    const double bx = (double)p2[0] - p0[0], by = (double)p2[1] - p0[1], bz = (double)p2[2] - p0[2];
    out[0] = 0.0 + (ay * bz - az * by);
    out[1] = 0.0 + (az * bx - ax * bz);
    out[2] = 0.0 + (ax * by - ay * bx);
}

/* polyhit's one zero-area rule, used by analysis, intersection and scenes
 * alike: the Newell normal is zero or not finite, or the area |N|/2 is at most
 * PH_ZERO_AREA_TOLERANCE * diagonal^2 (diagonal: of the bounding box). */
bool ph__area_is_negligible(const double normal[3], double diagonal);

/* True when the polygon has no plane: n < 3, a coordinate outside the
 * supported range (non-finite or beyond PH_COORD_LIMIT), or zero area by
 * ph__area_is_negligible. */
bool ph__polygon_has_zero_area(const ph_vec3 *v, size_t n);

/* Same test for vertices pos + 3 * idx[i] (idx may be NULL: identity). When
 * normal is not NULL it receives the Newell normal (zero when the test failed
 * before computing it). */
bool ph__polygon_has_zero_area_indexed(const float *pos, const uint32_t *idx, size_t n,
                                       double normal[3]);

/* A coordinate in polyhit's supported range (finite, |x| <= PH_COORD_LIMIT). */
static inline bool ph__coord_ok(float x)
{
    return fabsf(x) <= PH_COORD_LIMIT; /* false for NaN; one compare */
}

static inline bool ph__vec3_ok(ph_vec3 p)
{
    return ph__coord_ok(p.x) && ph__coord_ok(p.y) && ph__coord_ok(p.z);
}

/* Small double-precision vector helpers of the lecture layer. */
static inline double ph__dot_d(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void ph__cross_d(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

#endif /* PH_GEOM_INTERNAL_H */
