/*
 * accel/bvh_prepare.h - ph__bvh_ray_prepare's vector body, inline, so that the
 * kernels' single-ray query (bvh_wide_simd.h) prepares a ray without a call
 * and keeps its slab operands in registers (ph__bvh_prep), writing the
 * ph_bvh_ray only for the rays that the scalar kernel takes
 * (ph__bvh_prep_br); bvh.c's ph__bvh_ray_prepare is the two in turn, built
 * for SSE2, and the kernels build them for AVX2 and AVX-512, which pick the
 * shear's numerators with one permute. Internal.
 */
#ifndef PH_ACCEL_BVH_PREPARE_H
#define PH_ACCEL_BVH_PREPARE_H

#include "accel/bvh.h"

#if defined(__SSE2__)
#  include <stddef.h>
#  if defined(__AVX__)
#    include <immintrin.h>
#  else
#    include <emmintrin.h>
#  endif

/* A prepared ray's slab operands as vectors: ph_bvh_ray's fields in lanes
 * 0-2, its octant (bit a set when inv[a] < 0, -inf included: near_row[a] is
 * 2a + that bit) and whether its folded test holds. */
typedef struct ph_bvh_prep {
    __m128   org, inv, slack, inv_near, inv_far;
    uint32_t sgn;
    bool     folded;
} ph_bvh_prep;

/* For each dominant axis kz and sign of dir[kz] (negative: kx and ky
 * swapped, which keeps the handedness; ph__rs_setup's rule): (kx, ky, kz) as
 * ph_rs_ray stores them, and the lanes of (dir, 1) that make the shear's
 * numerators (dir[kx], dir[ky], 1, 1). */
static const int32_t ph__prep_axes[3][2][4] = { { { 1, 2, 0, 0 }, { 2, 1, 0, 0 } },
                                                { { 2, 0, 1, 0 }, { 0, 2, 1, 0 } },
                                                { { 0, 1, 2, 0 }, { 1, 0, 2, 0 } } };
#  if defined(__AVX__)
static const int32_t ph__prep_num[3][2][4] = { { { 1, 2, 3, 3 }, { 2, 1, 3, 3 } },
                                               { { 2, 0, 3, 3 }, { 0, 2, 3, 3 } },
                                               { { 0, 1, 3, 3 }, { 1, 0, 3, 3 } } };
#  endif
_Static_assert(offsetof(ph_ray, tmin) == 12 && offsetof(ph_ray, dir) == 16 && offsetof(ph_ray, tmax) == 28,
               "a ray's origin and its direction are each followed by a bound");
_Static_assert(offsetof(ph_rs_ray, dir) == 12 && offsetof(ph_rs_ray, kx) == 24 && offsetof(ph_rs_ray, sx) == 36 &&
                   offsetof(ph_rs_ray, tmin) == 48 && sizeof(ph_rs_ray) == 56,
               "ph__bvh_prep writes a ph_rs_ray with overlapping 16-byte stores");

/* Prepares a ray: false for a ray that can hit nothing (a NaN bound, tmin >
 * tmax, or what ph__rs_setup refuses), else *rs as ph__rs_setup fills it and
 * *p with ph__bvh_ray_setup's floats, bit for bit (the same IEEE operations
 * on the same operands). *rs is unspecified on false. */
static inline bool ph__bvh_prep(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_prep *p)
{
    const float tmin = ray->tmin, tmax = ray->tmax;
    if (!(tmin <= tmax))
        return false;
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff)), one = _mm_set1_ps(1.0f);
    const __m128 xyz = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
    const __m128 ot = _mm_loadu_ps(&ray->org.x); /* (org, tmin) */
    const __m128 dt = _mm_loadu_ps(&ray->dir.x); /* (dir, tmax) */
    const __m128 o = _mm_and_ps(ot, xyz);        /* (org, 0) */
    const __m128 d = _mm_or_ps(_mm_and_ps(dt, xyz), _mm_andnot_ps(xyz, one)); /* (dir, 1) */
    const __m128 ad = _mm_and_ps(d, abs_mask), lim = _mm_set1_ps(PH_COORD_LIMIT);
    /* ph__rs_setup's range: every |org| and |dir| component at most the
     * limit (NaN fails), the dominant |dir| component at least its inverse. */
    if (_mm_movemask_ps(_mm_and_ps(_mm_cmple_ps(_mm_and_ps(o, abs_mask), lim), _mm_cmple_ps(ad, lim))) != 0xF)
        return false;
    /* The first largest |dir| component (ph__rs_setup's kz) and its value,
     * without a branch on the ray's direction. */
    const __m128 a1 = _mm_shuffle_ps(ad, ad, _MM_SHUFFLE(1, 1, 1, 1)), a2 = _mm_movehl_ps(ad, ad);
    const __m128 m01 = _mm_max_ss(a1, ad);
    const int c1 = _mm_comigt_ss(a1, ad), c2 = _mm_comigt_ss(a2, m01);
    const int kz = (c1 & ~c2) | c2 << 1; /* c2 ? 2 : c1 */
    const float dmax = _mm_cvtss_f32(_mm_max_ss(a2, m01));
    if (!(dmax >= 1.0f / PH_COORD_LIMIT))
        return false;
    const int neg = _mm_movemask_ps(d) >> kz & 1; /* dir[kz] < 0 (it is not zero) */
    const __m128i axes = _mm_loadu_si128((const __m128i *)(const void *)ph__prep_axes[kz][neg]);
#  if defined(__AVX__)
    const __m128 num = _mm_permutevar_ps(d, _mm_loadu_si128((const __m128i *)(const void *)ph__prep_num[kz][neg]));
    const __m128 den = _mm_permutevar_ps(d, _mm_set1_epi32(kz));
#  else
    float dv[4];
    _mm_storeu_ps(dv, d);
    const __m128 num = _mm_setr_ps(dv[ph__prep_axes[kz][neg][0]], dv[ph__prep_axes[kz][neg][1]], 1.0f, 1.0f);
    const __m128 den = _mm_set1_ps(dv[kz]);
#  endif
    /* Each store's last lane is overwritten by the next store. */
    _mm_storeu_ps(rs->org, ot);
    _mm_storeu_ps(rs->dir, dt);
    _mm_storeu_si128((__m128i *)(void *)&rs->kx, axes);
    _mm_storeu_ps(&rs->sx, _mm_div_ps(num, den)); /* (dir[kx], dir[ky], 1) / dir[kz] */
    rs->tmin = tmin;
    rs->tmax = tmax;
    /* ph__bvh_ray_setup, lane by lane in its order of operations. */
    const __m128 inv = _mm_div_ps(one, d);
    const __m128 slack = _mm_and_ps(_mm_mul_ps(_mm_set1_ps(PH_BVH_PROJ_SLACK * dmax), _mm_and_ps(inv, abs_mask)),
                                    _mm_cmpneq_ps(d, _mm_setzero_ps()));
    p->org = o;
    p->inv = inv;
    p->slack = slack;
    p->inv_near = _mm_mul_ps(inv, _mm_mul_ps(_mm_sub_ps(one, slack), _mm_set1_ps(1.0f - PH_BVH_FOLD_MARGIN)));
    p->inv_far = _mm_mul_ps(inv, _mm_mul_ps(_mm_mul_ps(_mm_add_ps(one, slack), _mm_set1_ps(1.0f + PH_BVH_FOLD_MARGIN)),
                                            _mm_set1_ps(PH_SLAB_FAR_SCALE)));
    p->folded = (_mm_movemask_ps(_mm_cmple_ps(slack, _mm_set1_ps(PH_BVH_FOLD_MAX_SLACK))) & 7) == 7;
    p->sgn = (uint32_t)_mm_movemask_ps(inv) & 7u;
    return true;
}

/* The ph_bvh_ray of a prepared ray. */
static inline void ph__bvh_prep_br(const ph_bvh_prep *p, ph_bvh_ray *br)
{
    _mm_storeu_ps(br->org, p->org);
    _mm_storeu_ps(br->inv, p->inv);
    _mm_storeu_ps(br->slack, p->slack);
    _mm_storeu_ps(br->inv_near, p->inv_near);
    _mm_storeu_ps(br->inv_far, p->inv_far);
    for (uint32_t a = 0; a < 3; a++)
        br->near_row[a] = (int)(2 * a + (p->sgn >> a & 1u));
    br->folded = p->folded;
}

static inline bool ph__bvh_ray_prepare_vec(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br)
{
    ph_bvh_prep p;
    if (!ph__bvh_prep(ray, rs, &p))
        return false;
    ph__bvh_prep_br(&p, br);
    return true;
}
#endif /* __SSE2__ */

#endif /* PH_ACCEL_BVH_PREPARE_H */
