/*
 * accel/bvh_wide_simd.h - the SIMD traversal of the wide BVH, written once
 * and compiled once per instruction set (bvh_wide_avx2.c, bvh_wide_avx512.c,
 * each built for its own target; the layout follows libdeflate's per-ISA
 * implementation headers). The including file defines PH_WIDE_SIMD_NAME.
 *
 * Every floating-point operation here is the one of the scalar reference, in
 * the same order and with the same operands, on one lane: the 8 slab tests of
 * a node are the slab test of bvh.c (max/min keep their second operand on a
 * NaN, as the scalar `a > b ? a : b` does), and the 4-lane triangle test
 * projects each corner exactly as ph__rs_project and evaluates the edge
 * functions exactly as ph__rs_edge. The triangle lanes only filter: a lane
 * whose winding number is inside, or whose crossing edge function rounds to
 * zero or NaN (where the scalar kernel goes to double), is handed to the
 * scalar kernel, which gives the answer. No FMA: these files are compiled
 * without -mfma and with -ffp-contract=off, and the intrinsics are separate
 * multiplies and subtractions.
 */
#ifndef PH_WIDE_SIMD_NAME
#  error "define PH_WIDE_SIMD_NAME before including bvh_wide_simd.h"
#endif

#include "accel/bvh.h"

#include <immintrin.h>
#include <math.h>

typedef struct simd_item {
    uint32_t ref;   /* as in bvh_wide.c */
    float    tnear;
} simd_item;

#define SIMD_LEAF_BIT 0x80000000u

/* Bit k set when child k's box meets [tmin, tmax]; entry distances in tn[]. */
static inline unsigned simd_slab8(const ph_wide_node *wn, const __m256 org[3], const __m256 inv[3],
                                  const __m256 slack[3], const int neg[3], __m256 tmin, __m256 tmax,
                                  float tn_out[PH_WIDE])
{
    const __m256 sign_mask = _mm256_set1_ps(-0.0f), one = _mm256_set1_ps(1.0f);
    __m256 tn = tmin, tf = _mm256_set1_ps(INFINITY);
    for (int a = 0; a < 3; a++) {
        const __m256 lo = _mm256_loadu_ps(wn->lo[a]), hi = _mm256_loadu_ps(wn->hi[a]);
        const __m256 pn = neg[a] ? hi : lo, pf = neg[a] ? lo : hi;
        __m256 t0 = _mm256_mul_ps(_mm256_sub_ps(pn, org[a]), inv[a]);
        __m256 t1 = _mm256_mul_ps(_mm256_sub_ps(pf, org[a]), inv[a]);
        /* As the scalar slab: t * (1 -+ copysign(slack, t)), so the +-inf of an
         * axis the ray is parallel to stays infinite and still culls. */
        t0 = _mm256_mul_ps(t0, _mm256_sub_ps(one, _mm256_or_ps(_mm256_and_ps(t0, sign_mask), slack[a])));
        t1 = _mm256_mul_ps(t1, _mm256_add_ps(one, _mm256_or_ps(_mm256_and_ps(t1, sign_mask), slack[a])));
        tn = _mm256_max_ps(t0, tn);
        tf = _mm256_min_ps(t1, tf);
    }
    tf = _mm256_mul_ps(tf, _mm256_set1_ps(PH_SLAB_FAR_SCALE));
    tf = _mm256_min_ps(tmax, tf);
    _mm256_storeu_ps(tn_out, tn);
    const unsigned m = (unsigned)_mm256_movemask_ps(_mm256_cmp_ps(tn, tf, _CMP_LE_OQ));
    return m & ((1u << wn->n) - 1u);
}

/* One edge a->b of a lane's triangle: its edge function, its winding
 * contribution (as -1 masks, so *w sums to minus the scalar winding number)
 * and whether its sign needs the scalar kernel's exact fallback. */
static inline __m128 simd_edge(__m128 ax, __m128 ay, __m128 bx, __m128 by, __m128i *w, __m128 *unsure)
{
    const __m128 zero = _mm_setzero_ps();
    const __m128 e = _mm_sub_ps(_mm_mul_ps(ax, by), _mm_mul_ps(ay, bx));
    const __m128 up = _mm_and_ps(_mm_cmp_ps(ay, zero, _CMP_LE_OQ), _mm_cmp_ps(by, zero, _CMP_GT_OQ));
    const __m128 down = _mm_and_ps(_mm_cmp_ps(ay, zero, _CMP_NLE_UQ), _mm_cmp_ps(by, zero, _CMP_LE_OQ));
    const __m128 pos = _mm_cmp_ps(e, zero, _CMP_GT_OQ), neg = _mm_cmp_ps(e, zero, _CMP_LT_OQ);
    *w = _mm_add_epi32(*w, _mm_castps_si128(_mm_and_ps(up, pos)));
    *w = _mm_sub_epi32(*w, _mm_castps_si128(_mm_and_ps(down, neg)));
    *unsure = _mm_or_ps(*unsure, _mm_andnot_ps(_mm_or_ps(pos, neg), _mm_or_ps(up, down)));
    return e;
}

/* The lanes of a block. Returns the lanes the scalar kernel must decide (an
 * edge function rounding to zero or NaN, where it switches to double); *hits
 * gets the lanes that hit within [tmin, tmax] on the kernel's float path, with
 * their t, u, v and winding computed by the same operations in the same
 * order as ph__rs_triangle. */
static inline unsigned simd_block(const ph_tri_block *b, const ph_rs_ray *rs, __m128 ox, __m128 oy,
                                  __m128 oz, __m128 sx, __m128 sy, __m128 sz, ph_fill_rule rule,
                                  unsigned *hits, float t[4], float u[4], float v[4], int32_t w_out[4])
{
    __m128 px[3], py[3], pz[3];
    for (int c = 0; c < 3; c++) {
        const __m128 az = _mm_sub_ps(_mm_loadu_ps(b->v[c][rs->kz]), oz);
        const __m128 ax = _mm_sub_ps(_mm_loadu_ps(b->v[c][rs->kx]), ox);
        const __m128 ay = _mm_sub_ps(_mm_loadu_ps(b->v[c][rs->ky]), oy);
        px[c] = _mm_sub_ps(ax, _mm_mul_ps(sx, az));
        py[c] = _mm_sub_ps(ay, _mm_mul_ps(sy, az));
        pz[c] = _mm_mul_ps(sz, az);
    }
    __m128i w = _mm_setzero_si128();
    __m128 unsure = _mm_setzero_ps();
    const __m128 ec = simd_edge(px[0], py[0], px[1], py[1], &w, &unsure);
    const __m128 ea = simd_edge(px[1], py[1], px[2], py[2], &w, &unsure);
    const __m128 eb = simd_edge(px[2], py[2], px[0], py[0], &w, &unsure);
    __m128 inside;
    if (rule == PH_RULE_NONZERO)
        inside = _mm_castsi128_ps(_mm_xor_si128(_mm_cmpeq_epi32(w, _mm_setzero_si128()), _mm_set1_epi32(-1)));
    else
        inside = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(w, _mm_set1_epi32(1)), _mm_set1_epi32(1)));
    inside = _mm_andnot_ps(unsure, inside);
    unsigned m_inside = (unsigned)_mm_movemask_ps(inside);
    const unsigned m_unsure = (unsigned)_mm_movemask_ps(unsure);
    *hits = 0;
    if (!m_inside)
        return m_unsure;
    /* The kernel's float path needs every weight non-zero and a finite,
     * non-zero determinant; other inside lanes go to the scalar kernel. */
    const __m128 zero = _mm_setzero_ps();
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 det = _mm_add_ps(_mm_add_ps(ea, eb), ec);
    const __m128 fast = _mm_and_ps(
        _mm_and_ps(_mm_and_ps(_mm_cmp_ps(ea, zero, _CMP_NEQ_UQ), _mm_cmp_ps(eb, zero, _CMP_NEQ_UQ)),
                   _mm_cmp_ps(ec, zero, _CMP_NEQ_UQ)),
        _mm_and_ps(_mm_cmp_ps(_mm_and_ps(det, abs_mask), _mm_set1_ps(INFINITY), _CMP_LT_OQ),
                   _mm_cmp_ps(det, zero, _CMP_NEQ_UQ)));
    const unsigned m_fast = (unsigned)_mm_movemask_ps(fast);
    const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), det);
    const __m128 tt = _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(ea, pz[0]), _mm_mul_ps(eb, pz[1])),
                                            _mm_mul_ps(ec, pz[2])), inv);
    const __m128 in_range = _mm_and_ps(_mm_cmp_ps(tt, _mm_set1_ps(rs->tmin), _CMP_GE_OQ),
                                       _mm_cmp_ps(tt, _mm_set1_ps(rs->tmax), _CMP_LE_OQ));
    *hits = m_inside & m_fast & (unsigned)_mm_movemask_ps(in_range);
    if (*hits) {
        _mm_storeu_ps(t, tt);
        _mm_storeu_ps(u, _mm_mul_ps(eb, inv));
        _mm_storeu_ps(v, _mm_mul_ps(ec, inv));
        _mm_storeu_si128((__m128i *)(void *)w_out, w);
    }
    return m_unsure | (m_inside & ~m_fast);
}

bool PH_WIDE_SIMD_NAME(const ph_bvh *bvh, const ph_rs_ray *rs0, const ph_bvh_ray *br,
                       ph_fill_rule rule, int any, ph_bvh_hit *hit, ph_trace_stats *stats)
{
    ph_rs_ray rs = *rs0;
    const ph_wide_node *wide = bvh->wide;
    uint64_t visited = 0, boxes = 1, tested = 0;
    bool found = false;
    ph_bvh_hit best;
    simd_item stack[PH_WIDE_STACK_SIZE];
    size_t sp = 0;
    float tn;
    const float cull_tmin = rs.tmin - fabsf(rs.tmin) * PH_BVH_CULL_SLACK;
    float cull_tmax = rs.tmax + fabsf(rs.tmax) * PH_BVH_CULL_SLACK;
    if (!ph__bvh_slab_root(bvh, br, cull_tmin, cull_tmax, &tn))
        goto done;
    __m256 org[3], inv[3], slack[3];
    int neg[3];
    for (int a = 0; a < 3; a++) {
        org[a] = _mm256_set1_ps(br->org[a]);
        inv[a] = _mm256_set1_ps(br->inv[a]);
        slack[a] = _mm256_set1_ps(br->slack[a]);
        neg[a] = signbit(br->inv[a]) != 0;
    }
    const __m128 ox = _mm_set1_ps(rs.org[rs.kx]), oy = _mm_set1_ps(rs.org[rs.ky]),
                 oz = _mm_set1_ps(rs.org[rs.kz]);
    const __m128 sx = _mm_set1_ps(rs.sx), sy = _mm_set1_ps(rs.sy), sz = _mm_set1_ps(rs.sz);
    const __m256 vtmin = _mm256_set1_ps(cull_tmin);
    __m256 vtmax = _mm256_set1_ps(cull_tmax);
    stack[sp].ref = 0;
    stack[sp].tnear = tn;
    sp++;
    while (sp) {
        const simd_item it = stack[--sp];
        if (!(it.tnear <= cull_tmax))
            continue;
        visited++;
        if (it.ref & SIMD_LEAF_BIT) {
            const ph_wide_node *wn = &wide[(it.ref & ~SIMD_LEAF_BIT) >> 3];
            const uint32_t k = it.ref & 7u, first = wn->child[k], count = wn->count[k];
            if (wn->aux[k] == PH_WIDE_NO_BLOCK) {
                for (uint32_t p = first; p < first + count; p++) {
                    ph_bvh_hit h;
                    tested++;
                    if (!ph__bvh_leaf_test(bvh, &rs, p, rule, &h))
                        continue;
                    if (any) {
                        best = h;
                        found = true;
                        goto done;
                    }
                    if (!found || ph__bvh_hit_before(bvh, &h, &best)) {
                        best = h;
                        found = true;
                        rs.tmax = h.t;
                        cull_tmax = h.t + fabsf(h.t) * PH_BVH_CULL_SLACK;
                        vtmax = _mm256_set1_ps(cull_tmax);
                    }
                }
                continue;
            }
            const ph_tri_block *blk = &bvh->blocks[wn->aux[k]];
            for (uint32_t i = 0; i < count; i += PH_WIDE_LANES, blk++) {
                const uint32_t lanes = count - i < PH_WIDE_LANES ? count - i : PH_WIDE_LANES;
                tested += lanes;
                const unsigned valid = (1u << lanes) - 1u;
                unsigned hm;
                float lt[4], lu[4], lv[4];
                int32_t lw[4];
                unsigned m = simd_block(blk, &rs, ox, oy, oz, sx, sy, sz, rule, &hm, lt, lu, lv, lw);
                m = (m | hm) & valid;
                while (m) {
                    const uint32_t l = (uint32_t)__builtin_ctz(m);
                    m &= m - 1;
                    ph_bvh_hit h;
                    if (hm >> l & 1u) {
                        h.t = lt[l];
                        h.u = lu[l];
                        h.v = lv[l];
                        h.winding = lw[l];
                        h.prim = blk->prim[l];
                    } else if (!ph__bvh_leaf_test(bvh, &rs, blk->prim[l], rule, &h)) {
                        continue;
                    }
                    if (any) {
                        best = h;
                        found = true;
                        goto done;
                    }
                    if (!found || ph__bvh_hit_before(bvh, &h, &best)) {
                        best = h;
                        found = true;
                        rs.tmax = h.t;
                        cull_tmax = h.t + fabsf(h.t) * PH_BVH_CULL_SLACK;
                        vtmax = _mm256_set1_ps(cull_tmax);
                    }
                }
            }
            continue;
        }
        const ph_wide_node *wn = &wide[it.ref];
        float tns[PH_WIDE];
        boxes += wn->n;
        unsigned m = simd_slab8(wn, org, inv, slack, neg, vtmin, vtmax, tns);
        if (!m)
            continue;
        if ((m & (m - 1)) == 0 || any) {
            /* One child, or any hit (order does not matter): push as found. */
            while (m) {
                const uint32_t k = (uint32_t)__builtin_ctz(m);
                m &= m - 1;
                stack[sp].ref = wn->count[k] ? (SIMD_LEAF_BIT | it.ref << 3 | k) : wn->child[k];
                stack[sp].tnear = tns[k];
                sp++;
            }
            continue;
        }
        /* Nearest last: insertion sort of the hit children, farthest first. */
        const size_t base = sp;
        while (m) {
            const uint32_t k = (uint32_t)__builtin_ctz(m);
            m &= m - 1;
            const simd_item in = { wn->count[k] ? (SIMD_LEAF_BIT | it.ref << 3 | k) : wn->child[k], tns[k] };
            size_t j = sp++;
            while (j > base && stack[j - 1].tnear < in.tnear) {
                stack[j] = stack[j - 1];
                j--;
            }
            stack[j] = in;
        }
    }
done:
    if (stats) {
        stats->rays++;
        stats->nodes_visited += visited;
        stats->boxes_tested += boxes;
        stats->primitives_tested += tested;
    }
    if (found && hit)
        *hit = best;
    return found;
}
