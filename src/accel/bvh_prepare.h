/*
 * accel/bvh_prepare.h - ph__bvh_ray_prepare's SSE2 body, inline, so that the
 * kernels' single-ray entries (bvh_wide_simd.h) prepare a ray without a call
 * and keep its fields in registers; bvh.c's ph__bvh_ray_prepare is this
 * function. Internal.
 */
#ifndef PH_ACCEL_BVH_PREPARE_H
#define PH_ACCEL_BVH_PREPARE_H

#include "accel/bvh.h"

#if defined(__SSE2__)
#  include <emmintrin.h>

/* The axes (kx, ky) of ph__rs_setup for each dominant axis kz and the sign of
 * dir[kz] (negative: swapped, which keeps the handedness). */
static const uint8_t ph__rs_axes[3][2][2] = { { { 1, 2 }, { 2, 1 } }, { { 2, 0 }, { 0, 2 } }, { { 0, 1 }, { 1, 0 } } };

static inline bool ph__bvh_ray_prepare_sse2(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br)
{
    if (!(ray->tmin <= ray->tmax))
        return false;
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 o = _mm_setr_ps(ray->org.x, ray->org.y, ray->org.z, 0.0f);
    const __m128 d = _mm_setr_ps(ray->dir.x, ray->dir.y, ray->dir.z, 1.0f);
    const __m128 ad = _mm_and_ps(d, abs_mask);
    const __m128 lim = _mm_set1_ps(PH_COORD_LIMIT);
    /* ph__rs_setup's range: every |org| and |dir| component at most the
     * limit (NaN fails), the dominant |dir| component at least its inverse. */
    if (_mm_movemask_ps(_mm_and_ps(_mm_cmple_ps(_mm_and_ps(o, abs_mask), lim), _mm_cmple_ps(ad, lim))) != 0xF)
        return false;
    float adv[4], dv[4];
    _mm_storeu_ps(adv, ad);
    _mm_storeu_ps(dv, d);
    int kz = adv[1] > adv[0] ? 1 : 0;
    kz = adv[2] > adv[kz] ? 2 : kz;
    const float dmax = adv[kz];
    if (!(dmax >= 1.0f / PH_COORD_LIMIT))
        return false;
    const int neg = dv[kz] < 0.0f;
    const int kx = ph__rs_axes[kz][neg][0], ky = ph__rs_axes[kz][neg][1];
    float q[4];
    _mm_storeu_ps(q, _mm_div_ps(_mm_setr_ps(dv[kx], dv[ky], 1.0f, 1.0f), _mm_set1_ps(dv[kz])));
    rs->org[0] = ray->org.x;
    rs->org[1] = ray->org.y;
    rs->org[2] = ray->org.z;
    rs->dir[0] = dv[0];
    rs->dir[1] = dv[1];
    rs->dir[2] = dv[2];
    rs->kx = kx;
    rs->ky = ky;
    rs->kz = kz;
    rs->sx = q[0];
    rs->sy = q[1];
    rs->sz = q[2];
    rs->tmin = ray->tmin;
    rs->tmax = ray->tmax;
    /* ph__bvh_ray_setup, lane by lane in its order of operations. */
    const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), d);
    const __m128 slack = _mm_and_ps(_mm_mul_ps(_mm_set1_ps(PH_BVH_PROJ_SLACK * dmax), _mm_and_ps(inv, abs_mask)),
                                    _mm_cmpneq_ps(d, _mm_setzero_ps()));
    const __m128 one = _mm_set1_ps(1.0f);
    _mm_storeu_ps(br->org, o);
    _mm_storeu_ps(br->inv, inv);
    _mm_storeu_ps(br->slack, slack);
    _mm_storeu_ps(br->inv_near,
                  _mm_mul_ps(inv, _mm_mul_ps(_mm_sub_ps(one, slack), _mm_set1_ps(1.0f - PH_BVH_FOLD_MARGIN))));
    _mm_storeu_ps(br->inv_far,
                  _mm_mul_ps(inv, _mm_mul_ps(_mm_mul_ps(_mm_add_ps(one, slack), _mm_set1_ps(1.0f + PH_BVH_FOLD_MARGIN)),
                                             _mm_set1_ps(PH_SLAB_FAR_SCALE))));
    br->folded = (_mm_movemask_ps(_mm_cmple_ps(slack, _mm_set1_ps(PH_BVH_FOLD_MAX_SLACK))) & 7) == 7;
    const int sgn = _mm_movemask_ps(inv);
    for (int a = 0; a < 3; a++)
        br->near_row[a] = 2 * a + (sgn >> a & 1);
    return true;
}
#endif /* __SSE2__ */

#endif /* PH_ACCEL_BVH_PREPARE_H */
