/*
 * geom/internal.h - helpers shared inside the lecture layer and by the scene.
 */
#ifndef PH_GEOM_INTERNAL_H
#define PH_GEOM_INTERNAL_H

#include "polyhit/geom.h"

/* Newell's normal in double, relative to v[0] (sum of cross(v[i]-v[0],
 * v[i+1]-v[0])), which loses less to cancellation than the textbook form and is
 * exactly zero for a polygon whose vertices differ in only one coordinate. */
void ph__newell_normal_d(const ph_vec3 *v, size_t n, double out[3]);

/* Same, for vertices given as pos + 3 * idx[i] (idx may be NULL: identity). */
void ph__newell_normal_indexed_d(const float *pos, const uint32_t *idx, size_t n, double out[3]);

/* True when the polygon has no plane: n < 3, a non-finite coordinate, or a
 * Newell normal that is exactly zero. */
bool ph__polygon_has_zero_area(const ph_vec3 *v, size_t n);

/* Same test for vertices pos + 3 * idx[i] (idx may be NULL: identity). When
 * normal is not NULL it receives the Newell normal (zero when the test failed
 * before computing it). */
bool ph__polygon_has_zero_area_indexed(const float *pos, const uint32_t *idx, size_t n,
                                       double normal[3]);

#endif /* PH_GEOM_INTERNAL_H */
