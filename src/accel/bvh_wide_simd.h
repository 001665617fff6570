/*
 * accel/bvh_wide_simd.h - the SIMD traversal of the wide BVH, written once
 * and compiled once per instruction set (bvh_wide_avx2.c, bvh_wide_avx512.c,
 * each built for its own target; the layout follows libdeflate's per-ISA
 * implementation headers). The including file defines PH_WIDE_SIMD_NAME (the
 * single-ray kernel), PH_WIDE_SIMD_QUERY1 (a whole single-ray query: ray
 * preparation, kernel and hit in one function), PH_WIDE_SIMD_QUERY1_QUADS
 * (the same with the quad leaf inlined instead of the triangle leaf, for
 * scenes mostly of quads), PH_WIDE_SIMD_NAME8 (the 8-ray kernel: packets
 * of coherent rays and of rays from neighbouring origins, see "packets", the
 * others interleaved, see "interleaved rays"), PH_WIDE_SIMD_PREPARE8 (its
 * ray preparation, for the tests) and PH_WIDE_SIMD_PREPARE1 (the single-ray
 * query's, likewise).
 *
 * Boxes: the 8 children of a node are tested at once with the folded slab
 * test of ph__bvh_ray_setup: per axis, the entry plane's row is picked once
 * per ray from the direction's sign, and each distance is one subtraction and
 * one multiply by a factor that holds the conservative widening (Ize 2013's
 * far-side bound and the leaf's projection slack), so a box test costs 6
 * sub, 6 mul, 6 max/min and a compare for 8 boxes (slab_t). Rays for which the fold
 * is not conservative (tmin < 0, or a direction within 2^-21 of an axis
 * plane but not in it) take the scalar kernel. Box tests decide only which
 * leaves are visited, never an answer: closest hit is the exact minimum over
 * the faces whose boxes are conservatively met, whatever the order.
 *
 * Order: a single ray takes a node's hit children in the order the node
 * keeps for the ray's octant (ph_wide_node.order: by the boxes' centres
 * along the octant's diagonal), the first at once, the others from a stack
 * of (node, entry distance), popped in that order; popped entries farther
 * than the current best hit are skipped. That order costs a table lookup and
 * five permutes where sorting the entry distances costs a network, and
 * enters 1-3% more nodes (docs/performance.md, eleventh pass). A node with
 * one hit child takes the same path as one with several, without a branch
 * between them (twelfth pass). Occlusion
 * queries (any hit, no hit record) take the children in their lanes' order
 * instead (a node's inner children first, then its leaves) and keep only
 * references: no hit can narrow their interval, and the orders cost more
 * than they saved. Packets sort their children by the
 * packet's entry bounds with a bitonic network on (distance, lane) keys,
 * without a branch on the distances.
 *
 * Triangles: the lanes of a leaf's one or two blocks (4 triangles each, all
 * in one 256-bit register) are projected exactly as ph__rs_project
 * and their edge functions evaluated exactly as ph__rs_edge. A lane whose
 * three edge functions are non-zero has exact signs (rounding is monotonic):
 * all of one sign means the origin is strictly inside, where the crossing
 * rule of ph__rs_triangle counts a winding number of exactly +-1, and mixed
 * signs mean strictly outside (winding 0), for degenerate projections too,
 * whose three exact weights sum to zero. Such a lane is decided here, with t,
 * u, v computed by the operations of ph__rs_triangle in its order; a lane
 * with an edge function of zero or NaN, a determinant that is zero or not
 * finite, or a point outside its triangle's box (whose t the scalar kernel
 * clamps), goes to the scalar kernel. So every answer is the scalar kernel's,
 * bit for bit. No FMA: these files are compiled without -mfma and with
 * -ffp-contract=off, and the intrinsics are separate multiplies and
 * subtractions.
 *
 * Polygons: a leaf of up to 8 faces of one degree d, 4 <= d <= 8, tests all
 * of them in one register: a face's winding number is the sum of its fan
 * triangles', each decided by the signs of its edge functions as above (a
 * lane with an edge function of zero or NaN goes to the scalar kernel), and
 * a lane inside gets its t and weights from the first fan triangle wound
 * like the face, in the same pass, from that triangle's edge functions and
 * corners picked by blends, as the triangle lanes get theirs. That leaf
 * code is out of line, so that the triangle path keeps its registers, except
 * in the quads form of the single-ray query (PH_WIDE_SIMD_QUERY1_QUADS),
 * where the quad leaf is inlined and the triangle leaf is the call.
 *
 * The whole single-ray query prepares its ray itself (ph__bvh_prep, keeping
 * the slab operands in registers; the ph_bvh_ray is written only for a ray
 * that the scalar kernel takes) and fills the hit itself (simd_hit_fill),
 * with a blocked face's normal computed in one register of doubles, bit for
 * bit as ph__bvh_hit_fill computes it.
 */
#if !defined(PH_WIDE_SIMD_NAME) || !defined(PH_WIDE_SIMD_QUERY1) || !defined(PH_WIDE_SIMD_QUERY1_QUADS) || \
    !defined(PH_WIDE_SIMD_NAME8) || !defined(PH_WIDE_SIMD_PREPARE8) || !defined(PH_WIDE_SIMD_PREPARE1)
#  error "define PH_WIDE_SIMD_NAME, _QUERY1, _QUERY1_QUADS, _NAME8, _PREPARE8 and _PREPARE1 before including bvh_wide_simd.h"
#endif

#include "accel/bvh.h"
#include "accel/bvh_prepare.h"
#include "core/internal.h"

#include <immintrin.h>
#include <math.h>
#include <string.h>

#if defined(__GNUC__)
#  define SIMD_INLINE static inline __attribute__((always_inline))
#else
#  define SIMD_INLINE static inline
#endif

/* A ray's leaf-test operands, broadcast once per ray: its origin on the
 * ray-space axes (kx, ky, kz), its shear and tmin (tmax, which narrows, is
 * taken from the ray at each leaf). */
typedef struct leaf_ray {
    __m256 ox, oy, oz, sx, sy, sz, tmin;
} leaf_ray;

SIMD_INLINE void leaf_ray_init(const ph_rs_ray *rs, leaf_ray *lr)
{
    lr->ox = _mm256_set1_ps(rs->org[rs->kx]);
    lr->oy = _mm256_set1_ps(rs->org[rs->ky]);
    lr->oz = _mm256_set1_ps(rs->org[rs->kz]);
    lr->sx = _mm256_set1_ps(rs->sx);
    lr->sy = _mm256_set1_ps(rs->sy);
    lr->sz = _mm256_set1_ps(rs->sz);
    lr->tmin = _mm256_set1_ps(rs->tmin);
}

/* A row of 4 lanes of a leaf's first block and, when there is a second
 * block (r1 not NULL), its row in lanes 4-7; else those lanes are zero (and
 * the callers ignore them). */
SIMD_INLINE __m256 load_rows(const float *r0, const float *r1)
{
    const __m256 lo = _mm256_zextps128_ps256(_mm_loadu_ps(r0));
    return r1 ? _mm256_insertf128_ps(lo, _mm_loadu_ps(r1), 1) : lo;
}

/* Row (corner c, axis k) of a leaf's one or two triangle blocks. */
SIMD_INLINE __m256 loadt(const ph_tri_block *b0, const ph_tri_block *b1, int c, int k)
{
    return load_rows(b0->v[c][k], b1 ? b1->v[c][k] : NULL);
}

/* The hits of 8 triangles (the lanes m_in, each inside its triangle) with
 * edge functions ea, eb, ec (ph__rs_tri_winding's e[0..2]) and corner
 * offsets off[i][c], corner c minus the origin on axis kx, ky, kz for i = 0,
 * 1, 2: t, u and v by the float path of ph__rs_tri_tuv, kept where that path
 * holds (a finite, non-zero determinant) and the point lies in the
 * triangle's box (ph__rs_tri_t's test: ph__rs_within, from the corners'
 * offsets as there). *slow gets the other lanes of m_in, which the scalar
 * functions decide (taking the double path, or clamping t), whether or not t
 * is in the interval now. Returns the lanes that hit within [rs->tmin,
 * rs->tmax], with t[], u[], v[] written when there is one. */
SIMD_INLINE unsigned tri8_hits(const ph_rs_ray *rs, const leaf_ray *lr, unsigned m_in, __m256 ea, __m256 eb,
                               __m256 ec, const __m256 off[3][3], unsigned *slow, float t[8], float u[8], float v[8])
{
    const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)), sz = lr->sz;
    const __m256 det = _mm256_add_ps(_mm256_add_ps(ea, eb), ec);
    __m256 ok = _mm256_and_ps(_mm256_cmp_ps(_mm256_and_ps(det, abs_mask), _mm256_set1_ps(INFINITY), _CMP_LT_OQ),
                              _mm256_cmp_ps(det, _mm256_setzero_ps(), _CMP_NEQ_UQ));
    const __m256 inv = _mm256_div_ps(_mm256_set1_ps(1.0f), det);
    const __m256 tt = _mm256_mul_ps(
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ea, _mm256_mul_ps(sz, off[2][0])),
                                    _mm256_mul_ps(eb, _mm256_mul_ps(sz, off[2][1]))),
                      _mm256_mul_ps(ec, _mm256_mul_ps(sz, off[2][2]))),
        inv);
    const int axes[3] = { rs->kx, rs->ky, rs->kz };
    for (int i = 0; i < 3; i++) {
        const __m256 lo = _mm256_min_ps(_mm256_min_ps(off[i][0], off[i][1]), off[i][2]);
        const __m256 hi = _mm256_max_ps(_mm256_max_ps(off[i][0], off[i][1]), off[i][2]);
        const __m256 p = _mm256_mul_ps(tt, _mm256_set1_ps(rs->dir[axes[i]]));
        ok = _mm256_and_ps(ok, _mm256_and_ps(_mm256_cmp_ps(lo, p, _CMP_LE_OQ), _mm256_cmp_ps(p, hi, _CMP_LE_OQ)));
    }
    const unsigned m_ok = (unsigned)_mm256_movemask_ps(ok);
    *slow = m_in & ~m_ok;
    const __m256 in_range =
        _mm256_and_ps(_mm256_cmp_ps(tt, lr->tmin, _CMP_GE_OQ), _mm256_cmp_ps(tt, _mm256_set1_ps(rs->tmax), _CMP_LE_OQ));
    const unsigned hits = m_in & m_ok & (unsigned)_mm256_movemask_ps(in_range);
    if (hits) {
        _mm256_storeu_ps(t, tt);
        _mm256_storeu_ps(u, _mm256_mul_ps(eb, inv));
        _mm256_storeu_ps(v, _mm256_mul_ps(ec, inv));
    }
    return hits;
}

/* The lanes `valid` of a leaf's one or two triangle blocks for ray rs (lr:
 * its operands broadcast): returns the lanes that hit within [rs->tmin,
 * rs->tmax] on the kernel's float path (t, u, v in t[], u[], v[]; *pos_out:
 * the lanes whose edge functions are all positive), and in *unsure the
 * lanes that the scalar kernel must decide. */
SIMD_INLINE unsigned simd_blocks(const ph_tri_block *b0, const ph_tri_block *b1, unsigned valid,
                                 const ph_rs_ray *rs, const leaf_ray *lr, unsigned *unsure, unsigned *pos_out,
                                 float t[8], float u[8], float v[8])
{
    const int kx = rs->kx, ky = rs->ky, kz = rs->kz;
    const __m256 ox = lr->ox, oy = lr->oy, oz = lr->oz, sx = lr->sx, sy = lr->sy;
    __m256 px[3], py[3], ax[3], ay[3], az[3];
    for (int c = 0; c < 3; c++) {
        az[c] = _mm256_sub_ps(loadt(b0, b1, c, kz), oz);
        ax[c] = _mm256_sub_ps(loadt(b0, b1, c, kx), ox);
        ay[c] = _mm256_sub_ps(loadt(b0, b1, c, ky), oy);
        px[c] = _mm256_sub_ps(ax[c], _mm256_mul_ps(sx, az[c]));
        py[c] = _mm256_sub_ps(ay[c], _mm256_mul_ps(sy, az[c]));
    }
    const __m256 zero = _mm256_setzero_ps();
    const __m256 ea = _mm256_sub_ps(_mm256_mul_ps(px[1], py[2]), _mm256_mul_ps(py[1], px[2]));
    const __m256 eb = _mm256_sub_ps(_mm256_mul_ps(px[2], py[0]), _mm256_mul_ps(py[2], px[0]));
    const __m256 ec = _mm256_sub_ps(_mm256_mul_ps(px[0], py[1]), _mm256_mul_ps(py[0], px[1]));
    /* A lane whose edge functions are all non-zero and not NaN is inside
     * when their sign bits agree: all clear (all > 0) or all set (all < 0). */
    const __m256 zer = _mm256_or_ps(
        _mm256_or_ps(_mm256_cmp_ps(ea, zero, _CMP_EQ_UQ), _mm256_cmp_ps(eb, zero, _CMP_EQ_UQ)),
        _mm256_cmp_ps(ec, zero, _CMP_EQ_UQ));
    const unsigned m_zer = (unsigned)_mm256_movemask_ps(zer);
    const unsigned m_pos = ~(unsigned)_mm256_movemask_ps(_mm256_or_ps(_mm256_or_ps(ea, eb), ec)) & ~m_zer;
    const unsigned m_neg = (unsigned)_mm256_movemask_ps(_mm256_and_ps(_mm256_and_ps(ea, eb), ec)) & ~m_zer;
    const unsigned m_in = (m_pos | m_neg) & valid;
    *unsure = m_zer & valid;
    if (!m_in)
        return 0;
    const __m256 off[3][3] = { { ax[0], ax[1], ax[2] }, { ay[0], ay[1], ay[2] }, { az[0], az[1], az[2] } };
    unsigned slow;
    const unsigned hits = tri8_hits(rs, lr, m_in, ea, eb, ec, off, &slow, t, u, v);
    *unsure |= slow;
    if (hits)
        *pos_out = m_pos;
    return hits;
}

/* Sorts 8 unsigned keys into descending order: Batcher's bitonic network
 * (Batcher, "Sorting networks and their applications", AFIPS 1968), six
 * layers of compare-exchange between lanes i and i ^ j; the blend mask of a
 * layer names the lanes that keep the larger key. */
#define SORT_CX(v, p, imm) _mm256_blend_epi32(_mm256_min_epu32(v, p), _mm256_max_epu32(v, p), imm)
SIMD_INLINE __m256i sort8_desc(__m256i v)
{
    v = SORT_CX(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)), 0x99);
    v = SORT_CX(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)), 0xC3);
    v = SORT_CX(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)), 0xA5);
    v = SORT_CX(v, _mm256_permute2x128_si256(v, v, 1), 0x0F);
    v = SORT_CX(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)), 0x33);
    v = SORT_CX(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)), 0x55);
    return v;
}
#undef SORT_CX

/* Row (corner c, axis k) of a leaf's one or two polygon blocks. */
SIMD_INLINE __m256 loadp(const uint32_t *b0, const uint32_t *b1, uint32_t c, int k)
{
    return load_rows(ph__poly_row(b0, c, (uint32_t)k), b1 ? ph__poly_row(b1, c, (uint32_t)k) : NULL);
}

/* Corner c of the 8 lanes projected to ray space (x, y), as ph__rs_project,
 * with its offsets from the origin on axes kx, ky, kz in a[0..2] (which the
 * inside lanes' hits take again, ph__rs_within's). */
SIMD_INLINE void poly_project(const uint32_t *b0, const uint32_t *b1, uint32_t c, int kx, int ky, int kz,
                              __m256 ox, __m256 oy, __m256 oz, __m256 sx, __m256 sy, __m256 *x, __m256 *y,
                              __m256 a[3])
{
    a[2] = _mm256_sub_ps(loadp(b0, b1, c, kz), oz);
    a[0] = _mm256_sub_ps(loadp(b0, b1, c, kx), ox);
    a[1] = _mm256_sub_ps(loadp(b0, b1, c, ky), oy);
    *x = _mm256_sub_ps(a[0], _mm256_mul_ps(sx, a[2]));
    *y = _mm256_sub_ps(a[1], _mm256_mul_ps(sy, a[2]));
}

/* e(a, b) = ax*by - ay*bx on 8 lanes, as ph__rs_edge. */
SIMD_INLINE __m256 edge8(__m256 ax, __m256 ay, __m256 bx, __m256 by)
{
    return _mm256_sub_ps(_mm256_mul_ps(ax, by), _mm256_mul_ps(ay, bx));
}

/* Fan triangle (0, k, k+1) of the 8 lanes, with edge functions f_k = e(0, k),
 * b_k = e(k, k+1) and -f_{k+1}, none of them zero or NaN: its sign bit is set
 * where the triangle holds the origin, that is where sign(f_k) = sign(b_k) !=
 * sign(f_{k+1}) (all three of one sign). */
SIMD_INLINE __m256 fan_holds(__m256 fk, __m256 bk, __m256 fk1)
{
    return _mm256_andnot_ps(_mm256_xor_ps(fk, bk), _mm256_xor_ps(fk, fk1));
}

/* The winding numbers of the 8 lanes about the ray from their d - 2 fan
 * triangles (simd_polys): triangle k holds the origin where in[k]'s sign bit
 * is set, and it is wound -1 where f_k's sign bit is set (all three of its
 * edge functions negative), else +1. */
SIMD_INLINE __m256i fan_winding(const __m256 *in, const __m256 *f, uint32_t d)
{
    const __m256i one = _mm256_set1_epi32(1);
    __m256i wn = _mm256_setzero_si256();
    for (uint32_t k = 1; k + 1 < d; k++) {
        const __m256i held = _mm256_srai_epi32(_mm256_castps_si256(in[k]), 31);
        const __m256i sign = _mm256_or_si256(_mm256_srai_epi32(_mm256_castps_si256(f[k]), 31), one);
        wn = _mm256_add_epi32(wn, _mm256_and_si256(held, sign));
    }
    return wn;
}

/* The lanes of up to two polygon blocks of degree d, 5 <= d <= 8, whose
 * faces the ray passes through, with their winding numbers about it as the
 * crossing rule of ph__rs_polygon counts them, from the face's fan triangles
 * (0, k, k+1), 1 <= k <= d - 2. Each corner is projected as ph__rs_project
 * projects it, and every edge function is the float of ph__rs_edge: the
 * d - 1 functions f_k = e(0, k), of the first edge and the diagonals and
 * (negated, exactly, as e(b, a) = -e(a, b) in floats) the last edge, and the
 * d - 2 functions b_k = e(k, k+1) of the other edges. Triangle k's edge
 * functions are f_k, b_k and -f_{k+1}. When all of them are non-zero (and not
 * NaN) their signs are exact (rounding is monotonic), the origin lies on no
 * edge and no diagonal, and each triangle's winding is +1 (all three
 * positive), -1 (all negative) or 0 (mixed signs), for degenerate projections
 * too (see simd_blocks). The face's boundary is the sum of its fan triangles'
 * boundaries (each diagonal is run once each way), so its winding number,
 * which the crossing rule counts exactly for a point off the boundary, is the
 * sum of theirs, for convex, concave and self-intersecting projections alike.
 * A lane with a zero or NaN edge function goes to the scalar kernel
 * (*unsure), which decides it exactly.
 *
 * An inside lane's hit lies on its first fan triangle wound like the face
 * (one is: the windings are each -1, 0 or +1, and the face's is their sum);
 * fan[] gets its index k - 1. Its edge functions and its corners' offsets
 * are picked by blends, and tri8_hits computes its hit as simd_quads does.
 * Quads take simd_quads instead. Returns, as simd_quads, the inside lanes
 * (of `valid`) that hit within [rs->tmin, rs->tmax], with t, u, v and the
 * windings (w[]); *slow: the inside lanes that tri8_hits leaves to the
 * scalar functions, which compute t on triangle fan[]. w[] and fan[] are
 * written when a lane is inside, t[], u[], v[] when one hits. The blends
 * replace the scalar functions' t for the lane or two that are inside: about
 * as many instructions, in less time (the scalar path waits on each of its
 * steps; docs/performance.md, sixteenth pass). */
SIMD_INLINE unsigned simd_polys(const uint32_t *b0, const uint32_t *b1, const uint32_t d, unsigned valid,
                                const ph_rs_ray *rs, const leaf_ray *lr, ph_fill_rule rule, unsigned *unsure,
                                unsigned *slow, int w[8], int fan[8], float t[8], float u[8], float v[8])
{
    const int kx = rs->kx, ky = rs->ky, kz = rs->kz;
    const __m256 ox = lr->ox, oy = lr->oy, oz = lr->oz, sx = lr->sx, sy = lr->sy;
    const __m256 zero = _mm256_setzero_ps();
    __m256 f[PH_POLY_MAX_DEGREE], e[PH_POLY_MAX_DEGREE], in[PH_POLY_MAX_DEGREE];
    __m256 x0, y0, xk, yk, a[PH_POLY_MAX_DEGREE][3];
    poly_project(b0, b1, 0, kx, ky, kz, ox, oy, oz, sx, sy, &x0, &y0, a[0]);
    poly_project(b0, b1, 1, kx, ky, kz, ox, oy, oz, sx, sy, &xk, &yk, a[1]);
    f[1] = edge8(x0, y0, xk, yk);
    __m256 zer = _mm256_cmp_ps(f[1], zero, _CMP_EQ_UQ), odd = zero;
    for (uint32_t k = 1; k + 1 < d; k++) {
        __m256 xn, yn;
        poly_project(b0, b1, k + 1, kx, ky, kz, ox, oy, oz, sx, sy, &xn, &yn, a[k + 1]);
        e[k] = edge8(xk, yk, xn, yn); /* b_k */
        f[k + 1] = edge8(x0, y0, xn, yn);
        zer = _mm256_or_ps(zer, _mm256_or_ps(_mm256_cmp_ps(e[k], zero, _CMP_EQ_UQ),
                                             _mm256_cmp_ps(f[k + 1], zero, _CMP_EQ_UQ)));
        in[k] = fan_holds(f[k], e[k], f[k + 1]);
        odd = _mm256_xor_ps(odd, in[k]);
        xk = xn;
        yk = yn;
    }
    /* Even-odd: a lane is inside when an odd number of its triangles hold
     * the origin (each one's winding is odd), so the winding sum waits until
     * a lane is. Nonzero needs the sum. */
    __m256i wn = _mm256_setzero_si256();
    unsigned m_in;
    if (rule == PH_RULE_NONZERO) {
        wn = fan_winding(in, f, d);
        m_in = ~(unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(wn, _mm256_setzero_si256())));
    } else {
        m_in = (unsigned)_mm256_movemask_ps(odd);
    }
    const unsigned m_zer = (unsigned)_mm256_movemask_ps(zer) & valid;
    m_in &= valid & ~m_zer;
    *unsure = m_zer;
    *slow = 0;
    if (!m_in)
        return 0;
    if (rule != PH_RULE_NONZERO)
        wn = fan_winding(in, f, d);
    _mm256_storeu_si256((__m256i *)(void *)w, wn);
    /* Each lane's first triangle wound like the face, with its edge
     * functions (b_k, -f_{k+1}, f_k, as simd_quads') and its corners'
     * offsets from the origin on each axis: the last one's, replaced by each
     * earlier one's that holds the origin with the face's sign (f_k's sign
     * bit that of the face's winding), from the last but one down to the
     * first. */
    const __m256 face_neg = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_setzero_si256(), wn));
    __m256i fk = _mm256_set1_epi32((int)d - 3);
    __m256 ea = e[d - 2], ebn = f[d - 1], ec = f[d - 2];
    __m256 off[3][3], next[3];
    for (int i = 0; i < 3; i++) {
        off[i][0] = a[0][i];
        off[i][1] = a[d - 2][i];
        off[i][2] = a[d - 1][i];
        next[i] = off[i][1];
    }
    for (uint32_t k = d - 3; k >= 1; k--) {
        const __m256 like = _mm256_andnot_ps(_mm256_xor_ps(f[k], face_neg), in[k]);
        fk = _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(fk),
                                                  _mm256_castsi256_ps(_mm256_set1_epi32((int)k - 1)), like));
        ea = _mm256_blendv_ps(ea, e[k], like);
        ebn = _mm256_blendv_ps(ebn, f[k + 1], like);
        ec = _mm256_blendv_ps(ec, f[k], like);
        for (int i = 0; i < 3; i++) {
            const __m256 ck = a[k][i];
            off[i][1] = _mm256_blendv_ps(off[i][1], ck, like);
            off[i][2] = _mm256_blendv_ps(off[i][2], next[i], like);
            next[i] = ck;
        }
    }
    _mm256_storeu_si256((__m256i *)(void *)fan, fk);
    const __m256 eb = _mm256_xor_ps(ebn, _mm256_set1_ps(-0.0f)); /* -f_{k+1}: exact */
    return tri8_hits(rs, lr, m_in, ea, eb, ec, off, slow, t, u, v);
}

/* simd_polys for quads (d = 4). The edge functions are the same five
 * floats: f_1 = e(0, 1), b_1 = e(1, 2), f_2 = e(0, 2), b_2 = e(2, 3),
 * f_3 = e(0, 3), and with none of them zero or NaN their signs are exact.
 * Triangle (0, 1, 2) contains the origin when f_1, b_1 and -f_2 have one
 * sign, triangle (0, 2, 3) when f_2, b_2 and -f_3 do, and the two cannot
 * both contain it with one winding (that needs f_2 > 0 and f_2 < 0), so a
 * quad's winding number is -1, 0 or +1: it is inside, under either fill
 * rule, when exactly one of its triangles contains the origin, and that
 * triangle is the one wound like the face. With sign bits, triangle
 * (0, 1, 2) contains it when sign(f_1) = sign(b_1) != sign(f_2) (fan_holds:
 * two xors and an andnot, as in simd_polys), and the quad needs no winding
 * sum under either rule (simd_polys does under the nonzero rule). That
 * triangle's edge functions in ph__rs_fan_tri's order (e(b, c), e(c, a),
 * e(a, b)) are b_k, -f_{k+1} and f_k, and tri8_hits computes its hit as
 * simd_blocks does a triangle's. Returns the inside lanes (of `valid`) that
 * hit within [rs->tmin, rs->tmax], with t, u, v and the windings (w[]) in
 * the arrays; *slow: the inside lanes that tri8_hits leaves
 * to the scalar functions, which compute t on triangle fan[]. w[] and fan[]
 * are written when a lane is inside, t[], u[], v[] when one hits. The
 * projections and edge functions are simd_polys' written out for d = 4: one
 * helper for both made camera rays on quads 4% slower (the compiler scheduled
 * the rolling projections worse), or, with all corners projected first,
 * hexagons 5% slower (docs/performance.md, fifteenth pass). */
SIMD_INLINE unsigned simd_quads(const uint32_t *b0, const uint32_t *b1, unsigned valid, const ph_rs_ray *rs,
                                const leaf_ray *lr, unsigned *unsure, unsigned *slow, int w[8], int fan[8],
                                float t[8], float u[8], float v[8])
{
    const int kx = rs->kx, ky = rs->ky, kz = rs->kz;
    const __m256 ox = lr->ox, oy = lr->oy, oz = lr->oz, sx = lr->sx, sy = lr->sy;
    const __m256 zero = _mm256_setzero_ps();
    __m256 x[4], y[4], a[4][3];
    for (uint32_t c = 0; c < 4; c++)
        poly_project(b0, b1, c, kx, ky, kz, ox, oy, oz, sx, sy, &x[c], &y[c], a[c]);
    const __m256 f1 = edge8(x[0], y[0], x[1], y[1]), e1 = edge8(x[1], y[1], x[2], y[2]);
    const __m256 f2 = edge8(x[0], y[0], x[2], y[2]), e2 = edge8(x[2], y[2], x[3], y[3]);
    const __m256 f3 = edge8(x[0], y[0], x[3], y[3]);
    const __m256 zer = _mm256_or_ps(
        _mm256_or_ps(_mm256_or_ps(_mm256_cmp_ps(f1, zero, _CMP_EQ_UQ), _mm256_cmp_ps(e1, zero, _CMP_EQ_UQ)),
                     _mm256_or_ps(_mm256_cmp_ps(f2, zero, _CMP_EQ_UQ), _mm256_cmp_ps(e2, zero, _CMP_EQ_UQ))),
        _mm256_cmp_ps(f3, zero, _CMP_EQ_UQ));
    const __m256 in1 = fan_holds(f1, e1, f2), in2 = fan_holds(f2, e2, f3);
    const unsigned m_zer = (unsigned)_mm256_movemask_ps(zer) & valid;
    const unsigned m_in = (unsigned)_mm256_movemask_ps(_mm256_xor_ps(in1, in2)) & valid & ~m_zer;
    *unsure = m_zer;
    *slow = 0;
    if (!m_in)
        return 0;
    /* The triangle's winding: -1 when its edge functions are negative (the
     * sign bit of f_1 or f_2), else +1; its index 0 or 1. */
    const __m256 neg = _mm256_blendv_ps(f2, f1, in1);
    const __m256i ones = _mm256_set1_epi32(1);
    const __m256i neg_m = _mm256_srai_epi32(_mm256_castps_si256(neg), 31);
    const __m256i in1_m = _mm256_srai_epi32(_mm256_castps_si256(in1), 31);
    _mm256_storeu_si256((__m256i *)(void *)w, _mm256_or_si256(neg_m, ones));
    _mm256_storeu_si256((__m256i *)(void *)fan, _mm256_andnot_si256(in1_m, ones));
    /* The triangle's corners' offsets from the origin on each axis
     * (ph__rs_within's, the projections') and its edge functions, picked by
     * in1's sign bits. */
    __m256 off[3][3];
    for (int i = 0; i < 3; i++) {
        off[i][0] = a[0][i];
        off[i][1] = _mm256_blendv_ps(a[2][i], a[1][i], in1);
        off[i][2] = _mm256_blendv_ps(a[3][i], a[2][i], in1);
    }
    const __m256 ea = _mm256_blendv_ps(e2, e1, in1);
    const __m256 eb = _mm256_xor_ps(_mm256_blendv_ps(f3, f2, in1), _mm256_set1_ps(-0.0f)); /* -f_{k+1}: exact */
    const __m256 ec = _mm256_blendv_ps(f2, f1, in1);
    return tri8_hits(rs, lr, m_in, ea, eb, ec, off, slow, t, u, v);
}

/* Row of a node at byte offset off. */
SIMD_INLINE __m256 row_at(const ph_wide_node *wn, size_t off)
{
    return _mm256_load_ps((const float *)(const void *)((const char *)wn->b + off));
}

/* The 8 children's distances to the planes of the row at byte offset off,
 * (plane - org) * f, computed as (org - plane) * -f (nf = -f): the same
 * floats (IEEE subtraction and multiplication round symmetrically, so both
 * give fl(fl(plane - org) * f), up to the sign of a zero, which no
 * comparison below sees), with the row as the subtraction's memory operand
 * instead of a load of its own. */
SIMD_INLINE __m256 slab_t(const ph_wide_node *wn, size_t off, __m256 org, __m256 nf)
{
    return _mm256_mul_ps(_mm256_sub_ps(org, row_at(wn, off)), nf);
}

/* What a leaf did for one ray: nothing, found a closest hit nearer than the
 * best so far (or the first; it replaced *best and narrowed rs->tmax), or
 * ended the search (any hit: *best holds it). */
enum { LEAF_NONE = 0, LEAF_CLOSER = 1, LEAF_DONE = 2 };

/* Candidate h against the best so far, as above. */
SIMD_INLINE int take_hit(const ph_bvh *bvh, const ph_bvh_hit *h, ph_rs_ray *rs, int any, ph_bvh_hit *best,
                         bool *found)
{
    if (any) {
        *best = *h;
        *found = true;
        return LEAF_DONE;
    }
    if (!*found || ph__bvh_hit_before(bvh, h, best)) {
        *best = *h;
        *found = true;
        rs->tmax = h->t;
        return LEAF_CLOSER;
    }
    return LEAF_NONE;
}

/* The t and weights of lane bl of polygon block blk (degree d) on its fan
 * triangle (0, f+1, f+2), as ph__rs_polygon computes them (the whole face's
 * corners only when the box clamp needs them): false when that triangle's
 * projection has no area or t falls outside [rs->tmin, rs->tmax]. */
SIMD_INLINE bool poly_fan_t(const ph_rs_ray *rs, const uint32_t *blk, uint32_t d, uint32_t bl, uint32_t f,
                            float *t, float *fu, float *fv)
{
    float q[3][3];
    const uint32_t c[3] = { 0, f + 1, f + 2 };
    for (int i = 0; i < 3; i++)
        for (uint32_t a = 0; a < 3; a++)
            q[i][a] = ph__poly_row(blk, c[i], a)[bl];
    const int r = ph__rs_fan_tri(rs, q[0], q[1], q[2], t, fu, fv);
    if (r == PH__RS_TRI_NONE)
        return false;
    if (r == PH__RS_TRI_CLAMP) {
        float v[3 * PH_POLY_MAX_DEGREE];
        ph__poly_corners(blk, d, bl, v);
        *t = ph__rs_box_clamp(rs, v, NULL, d, *t);
    }
    return *t >= rs->tmin && *t <= rs->tmax;
}

/* The candidate of lane bl of polygon block blk (degree d, at `unit`): its
 * t, weights, fan triangle f and winding number w. */
SIMD_INLINE void poly_hit(ph_bvh_hit *h, const uint32_t *blk, uint32_t d, uint32_t unit, uint32_t bl, float t,
                          float fu, float fv, uint32_t f, int w)
{
    h->t = t;
    h->winding = PH__RS_FRONT_SIGN * w;
    h->u = fu;
    h->v = fv;
    h->fan = f;
    h->mesh_id = ph__poly_mesh_id(blk, d, bl);
    h->face_id = ph__poly_face_id(blk, d, bl);
    h->ref = PH_BVH_HIT_LANE | PH_BVH_HIT_POLY | unit << 2 | bl;
}

/* simd_poly_leaf for the leaf's degree d, 4 <= d <= 8 (its blocks at b0):
 * the lanes that simd_quads or simd_polys decides take its t and weights,
 * the lanes it leaves slow the scalar functions' on the same fan triangle,
 * the lanes it is unsure of the scalar kernel. */
SIMD_INLINE int poly_leaf(const ph_bvh *bvh, const uint32_t *b0, const uint32_t d, uint32_t index, uint32_t n,
                          ph_rs_ray *rs, const leaf_ray *lr, ph_fill_rule rule, int any, int occlusion,
                          ph_bvh_hit *best, bool *found)
{
    const uint32_t units = ph__poly_block_units(d);
    const uint32_t *b1 = n > PH_WIDE_LANES ? b0 + (size_t)units * PH_POLY_UNIT_WORDS : NULL;
    unsigned unsure, slow;
    int wl[8], fan[8];
    float lt[8], lu[8], lv[8];
    const unsigned valid = (1u << n) - 1u;
    const unsigned hm = d == 4 ? simd_quads(b0, b1, valid, rs, lr, &unsure, &slow, wl, fan, lt, lu, lv)
                               : simd_polys(b0, b1, d, valid, rs, lr, rule, &unsure, &slow, wl, fan, lt, lu, lv);
    if (occlusion && hm) {
        *found = true;
        return LEAF_DONE;
    }
    unsigned m = hm | slow | unsure;
    int result = LEAF_NONE;
    while (m) {
        const uint32_t l = (uint32_t)__builtin_ctz(m);
        m &= m - 1;
        const uint32_t k = l / PH_WIDE_LANES, bl = l % PH_WIDE_LANES, unit = index + k * units;
        const uint32_t *blk = k ? b1 : b0;
        ph_bvh_hit h;
        if (hm >> l & 1u) {
            poly_hit(&h, blk, d, unit, bl, lt[l], lu[l], lv[l], (uint32_t)fan[l], wl[l]);
        } else if (slow >> l & 1u) {
            float t, fu, fv;
            if (!poly_fan_t(rs, blk, d, bl, (uint32_t)fan[l], &t, &fu, &fv))
                continue;
            if (occlusion) {
                *found = true;
                return LEAF_DONE;
            }
            poly_hit(&h, blk, d, unit, bl, t, fu, fv, (uint32_t)fan[l], wl[l]);
        } else if (!ph__bvh_poly_lane_test(bvh, unit, bl, rs, rule, &h)) {
            continue;
        }
        const int r = take_hit(bvh, &h, rs, any, best, found);
        if (r == LEAF_DONE)
            return r;
        result |= r;
    }
    return result;
}

/* A leaf of polygon blocks at unit `index` with n faces, for simd_leaf
 * (`occlusion` as there); out of line, so that the triangle path keeps its
 * registers. The out-of-line leaves broadcast the ray's operands themselves:
 * a leaf_ray whose address a call takes would be stored once more by every
 * ray. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static int simd_poly_leaf(const ph_bvh *bvh, uint32_t index, uint32_t n, ph_rs_ray *rs, ph_fill_rule rule, int any,
                          int occlusion, ph_bvh_hit *best, bool *found)
{
    leaf_ray lr;
    leaf_ray_init(rs, &lr);
    const uint32_t *b0 = ph__poly_block(bvh, index);
    /* Each degree with its loops unrolled (blocks hold degrees 4 to 8). */
    _Static_assert(PH_POLY_MAX_DEGREE == 8, "one case per polygon block degree");
    switch (b0[0]) {
    case 4:
        return poly_leaf(bvh, b0, 4, index, n, rs, &lr, rule, any, occlusion, best, found);
    case 5:
        return poly_leaf(bvh, b0, 5, index, n, rs, &lr, rule, any, occlusion, best, found);
    case 6:
        return poly_leaf(bvh, b0, 6, index, n, rs, &lr, rule, any, occlusion, best, found);
    case 7:
        return poly_leaf(bvh, b0, 7, index, n, rs, &lr, rule, any, occlusion, best, found);
    default:
        return poly_leaf(bvh, b0, 8, index, n, rs, &lr, rule, any, occlusion, best, found);
    }
}

static int simd_tri_leaf(const ph_bvh *bvh, uint32_t cur, ph_rs_ray *rs, ph_fill_rule rule, int any, int occlusion,
                         ph_bvh_hit *best, bool *found);

/* The leaf `cur` (a child reference) for one ray, within [rs->tmin,
 * rs->tmax]. `occlusion` (an any-hit query that wants no hit record) stops
 * at the first lane that the SIMD test decides, without reading its ids,
 * which may sit on another cache line; *best is then not written. The leaf
 * code inlined into the traversal is the one of its scene's common faces
 * (`quads`, a constant: quads, else triangles); the others are calls, which
 * cost less than the registers that inlining them takes from the traversal. */
SIMD_INLINE int simd_leaf(const ph_bvh *bvh, uint32_t cur, ph_rs_ray *rs, const leaf_ray *lr, ph_fill_rule rule,
                          int any, int occlusion, ph_bvh_hit *best, bool *found, const int quads)
{
    const uint32_t n = ph__wide_ref_count(cur), index = cur & PH_WIDE_INDEX_MASK;
    int result = LEAF_NONE;
    if (!(cur & PH_WIDE_BLOCKS)) {
        for (uint32_t p = index; p < index + n; p++) {
            ph_bvh_hit h;
            if (!ph__bvh_leaf_test(bvh, rs, p, rule, &h))
                continue;
            const int r = take_hit(bvh, &h, rs, any, best, found);
            if (r == LEAF_DONE)
                return r;
            result |= r;
        }
        return result;
    }
    if (cur & PH_WIDE_POLYS) {
        if (quads) {
            const uint32_t *b0 = ph__poly_block(bvh, index);
            if (b0[0] == 4)
                return poly_leaf(bvh, b0, 4, index, n, rs, lr, rule, any, occlusion, best, found);
        }
        return simd_poly_leaf(bvh, index, n, rs, rule, any, occlusion, best, found);
    }
    if (quads)
        return simd_tri_leaf(bvh, cur, rs, rule, any, occlusion, best, found);
    const ph_tri_block *blk = &bvh->blocks[index];
    unsigned unsure, pos = 0;
    float lt[8], lu[8], lv[8];
    /* Lanes l < 4 are the first block's, l >= 4 the second's. */
    const unsigned valid = (1u << n) - 1u;
    const unsigned hm = simd_blocks(blk, n > PH_WIDE_LANES ? blk + 1 : NULL, valid, rs, lr, &unsure, &pos, lt, lu, lv);
    if (occlusion && hm) {
        *found = true;
        return LEAF_DONE;
    }
    unsigned m = hm | unsure;
    while (m) {
        const uint32_t l = (uint32_t)__builtin_ctz(m);
        m &= m - 1;
        const uint32_t bi = index + l / PH_WIDE_LANES, bl = l % PH_WIDE_LANES;
        ph_bvh_hit h;
        if (hm >> l & 1u) {
            h.t = lt[l];
            h.u = lu[l];
            h.v = lv[l];
            h.fan = 0;
            h.winding = pos >> l & 1u ? PH__RS_FRONT_SIGN : -PH__RS_FRONT_SIGN;
            h.mesh_id = bvh->blocks[bi].mesh_id[bl];
            h.face_id = bvh->blocks[bi].face_id[bl];
            h.ref = PH_BVH_HIT_LANE | bi << 2 | bl;
        } else if (!ph__bvh_lane_test(bvh, bi, bl, rs, rule, &h)) {
            continue;
        }
        const int r = take_hit(bvh, &h, rs, any, best, found);
        if (r == LEAF_DONE)
            return r;
        result |= r;
    }
    return result;
}

/* The triangle leaf out of line, for the kernels that inline the quad leaf
 * instead: simd_leaf's own triangle code. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static int simd_tri_leaf(const ph_bvh *bvh, uint32_t cur, ph_rs_ray *rs, ph_fill_rule rule, int any, int occlusion,
                         ph_bvh_hit *best, bool *found)
{
    leaf_ray lr;
    leaf_ray_init(rs, &lr);
    return simd_leaf(bvh, cur, rs, &lr, rule, any, occlusion, best, found, 0);
}

/* The keys that order a packet's node's hit children (mask `hitv`, entry
 * distances tn >= 0), and the lane of the nearest. A hit lane's key is its entry
 * distance's bits (ordered as integers, being >= 0) with the lane in the low
 * three bits, a miss's 0, so that sort8_desc puts the hits first, farthest
 * first; the nearest comes from a shorter minimum of the keys, misses as the
 * largest, so that the next node's load does not wait for the network. */
SIMD_INLINE __m256i child_keys(__m256 tn, __m256 hitv, uint32_t *nearest)
{
    const __m256i key = _mm256_and_si256(
        _mm256_or_si256(_mm256_and_si256(_mm256_castps_si256(tn), _mm256_set1_epi32(0x7FFFFFF8)),
                        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)),
        _mm256_castps_si256(hitv));
    __m256i kmin = _mm256_or_si256(key, _mm256_xor_si256(_mm256_castps_si256(hitv), _mm256_set1_epi32(-1)));
    kmin = _mm256_min_epu32(kmin, _mm256_shuffle_epi32(kmin, _MM_SHUFFLE(2, 3, 0, 1)));
    kmin = _mm256_min_epu32(kmin, _mm256_shuffle_epi32(kmin, _MM_SHUFFLE(1, 0, 3, 2)));
    kmin = _mm256_min_epu32(kmin, _mm256_permute2x128_si256(kmin, kmin, 1));
    *nearest = (uint32_t)_mm256_cvtsi256_si32(kmin) & 7u;
    return key;
}

/* For an 8-bit mask m, the positions of its set bits but the lowest,
 * highest first, 4 bits each (entry i in bits 4i..4i+3; 0 past the last):
 * the single-ray kernel takes a node's first hit child (the lowest bit of m)
 * at once and pushes the others in this order, so that they are popped
 * lowest position first. */
static const uint32_t rest_desc[256] = {
    0x0000000, 0x0000000, 0x0000000, 0x0000001, 0x0000000, 0x0000002, 0x0000002, 0x0000012,
    0x0000000, 0x0000003, 0x0000003, 0x0000013, 0x0000003, 0x0000023, 0x0000023, 0x0000123,
    0x0000000, 0x0000004, 0x0000004, 0x0000014, 0x0000004, 0x0000024, 0x0000024, 0x0000124,
    0x0000004, 0x0000034, 0x0000034, 0x0000134, 0x0000034, 0x0000234, 0x0000234, 0x0001234,
    0x0000000, 0x0000005, 0x0000005, 0x0000015, 0x0000005, 0x0000025, 0x0000025, 0x0000125,
    0x0000005, 0x0000035, 0x0000035, 0x0000135, 0x0000035, 0x0000235, 0x0000235, 0x0001235,
    0x0000005, 0x0000045, 0x0000045, 0x0000145, 0x0000045, 0x0000245, 0x0000245, 0x0001245,
    0x0000045, 0x0000345, 0x0000345, 0x0001345, 0x0000345, 0x0002345, 0x0002345, 0x0012345,
    0x0000000, 0x0000006, 0x0000006, 0x0000016, 0x0000006, 0x0000026, 0x0000026, 0x0000126,
    0x0000006, 0x0000036, 0x0000036, 0x0000136, 0x0000036, 0x0000236, 0x0000236, 0x0001236,
    0x0000006, 0x0000046, 0x0000046, 0x0000146, 0x0000046, 0x0000246, 0x0000246, 0x0001246,
    0x0000046, 0x0000346, 0x0000346, 0x0001346, 0x0000346, 0x0002346, 0x0002346, 0x0012346,
    0x0000006, 0x0000056, 0x0000056, 0x0000156, 0x0000056, 0x0000256, 0x0000256, 0x0001256,
    0x0000056, 0x0000356, 0x0000356, 0x0001356, 0x0000356, 0x0002356, 0x0002356, 0x0012356,
    0x0000056, 0x0000456, 0x0000456, 0x0001456, 0x0000456, 0x0002456, 0x0002456, 0x0012456,
    0x0000456, 0x0003456, 0x0003456, 0x0013456, 0x0003456, 0x0023456, 0x0023456, 0x0123456,
    0x0000000, 0x0000007, 0x0000007, 0x0000017, 0x0000007, 0x0000027, 0x0000027, 0x0000127,
    0x0000007, 0x0000037, 0x0000037, 0x0000137, 0x0000037, 0x0000237, 0x0000237, 0x0001237,
    0x0000007, 0x0000047, 0x0000047, 0x0000147, 0x0000047, 0x0000247, 0x0000247, 0x0001247,
    0x0000047, 0x0000347, 0x0000347, 0x0001347, 0x0000347, 0x0002347, 0x0002347, 0x0012347,
    0x0000007, 0x0000057, 0x0000057, 0x0000157, 0x0000057, 0x0000257, 0x0000257, 0x0001257,
    0x0000057, 0x0000357, 0x0000357, 0x0001357, 0x0000357, 0x0002357, 0x0002357, 0x0012357,
    0x0000057, 0x0000457, 0x0000457, 0x0001457, 0x0000457, 0x0002457, 0x0002457, 0x0012457,
    0x0000457, 0x0003457, 0x0003457, 0x0013457, 0x0003457, 0x0023457, 0x0023457, 0x0123457,
    0x0000007, 0x0000067, 0x0000067, 0x0000167, 0x0000067, 0x0000267, 0x0000267, 0x0001267,
    0x0000067, 0x0000367, 0x0000367, 0x0001367, 0x0000367, 0x0002367, 0x0002367, 0x0012367,
    0x0000067, 0x0000467, 0x0000467, 0x0001467, 0x0000467, 0x0002467, 0x0002467, 0x0012467,
    0x0000467, 0x0003467, 0x0003467, 0x0013467, 0x0003467, 0x0023467, 0x0023467, 0x0123467,
    0x0000067, 0x0000567, 0x0000567, 0x0001567, 0x0000567, 0x0002567, 0x0002567, 0x0012567,
    0x0000567, 0x0003567, 0x0003567, 0x0013567, 0x0003567, 0x0023567, 0x0023567, 0x0123567,
    0x0000567, 0x0004567, 0x0004567, 0x0014567, 0x0004567, 0x0024567, 0x0024567, 0x0124567,
    0x0004567, 0x0034567, 0x0034567, 0x0134567, 0x0034567, 0x0234567, 0x0234567, 0x1234567
};

/* rest_desc[m] as a permutation: its positions in the low 3 bits of lanes
 * 0, 1, ..., with the higher entries above them, which the permutes ignore
 * (VPERMD and VPERMPS read only bits 2:0 of each index). */
SIMD_INLINE __m256i rest_desc_of(unsigned m)
{
    return _mm256_srlv_epi32(_mm256_set1_epi32((int)rest_desc[m]), _mm256_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28));
}

/* A ray's slab-test operands for the single-ray kernel: its origin and its
 * folded factors, negated for slab_t (lanes 0-2), the byte offsets of its
 * entry rows in a node (exit rows are ^ 32) and of its octant's order. */
typedef struct trav_ray {
    __m128 org, ninv_near, ninv_far;
    size_t rn[3], oct3;
} trav_ray;

/* trav_ray from the ray's signs (ph_bvh_ray.near_row: bit a of sgn set when
 * axis a is negative) and its vectors. */
SIMD_INLINE void trav_of(__m128 org, __m128 inv_near, __m128 inv_far, uint32_t sgn, trav_ray *tr)
{
    const __m128 neg = _mm_set1_ps(-0.0f);
    tr->org = org;
    tr->ninv_near = _mm_xor_ps(inv_near, neg);
    tr->ninv_far = _mm_xor_ps(inv_far, neg);
    for (uint32_t a = 0; a < 3; a++)
        tr->rn[a] = (size_t)(2 * a + (sgn >> a & 1u)) * sizeof(float[PH_WIDE]);
    tr->oct3 = 3 * (size_t)sgn;
}

/* Lane a of v in all 8 lanes. */
SIMD_INLINE __m256 lane8(__m128 v, int a)
{
    return a == 0 ? _mm256_broadcastss_ps(v)
                  : _mm256_permutevar8x32_ps(_mm256_castps128_ps256(v), _mm256_set1_epi32(a));
}

/* The lower end of a ray's interval for the box tests: tmin widened by
 * PH_BVH_CULL_SLACK (the upper end likewise, when it narrows). */
SIMD_INLINE float cull_lo(float tmin)
{
    return tmin - fabsf(tmin) * PH_BVH_CULL_SLACK;
}

SIMD_INLINE float cull_hi(float tmax)
{
    return tmax + fabsf(tmax) * PH_BVH_CULL_SLACK;
}

/* Whether the SIMD kernel takes a prepared ray: its folded test holds and
 * its interval starts at or after the origin; the others take the scalar
 * kernel. */
SIMD_INLINE bool simd_takes(const ph_rs_ray *rs, bool folded)
{
    return cull_lo(rs->tmin) >= 0.0f && folded;
}

/* A ray's box-test operands, broadcast (trav_ray's lanes in all 8 lanes). */
typedef struct node_ray {
    __m256 org[3], invn[3], invf[3];
    size_t rn[3], oct3;
} node_ray;

SIMD_INLINE void node_ray_of(const trav_ray *tr, node_ray *nr)
{
    for (int a = 0; a < 3; a++) {
        nr->org[a] = lane8(tr->org, a);
        nr->invn[a] = lane8(tr->ninv_near, a);
        nr->invf[a] = lane8(tr->ninv_far, a);
        nr->rn[a] = tr->rn[a];
    }
    nr->oct3 = tr->oct3;
}

/* The box test of node wn's children for one ray, within [vtmin, vtmax]:
 * the lanes of the children it meets, their entry distances in *tn_out. */
SIMD_INLINE __m256 node_boxes(const ph_wide_node *wn, const node_ray *nr, __m256 vtmin, __m256 vtmax, __m256 *tn_out)
{
    const size_t far = sizeof(float[PH_WIDE]); /* exit rows: entry rows ^ far */
    const __m256 tx0 = slab_t(wn, nr->rn[0], nr->org[0], nr->invn[0]);
    const __m256 ty0 = slab_t(wn, nr->rn[1], nr->org[1], nr->invn[1]);
    const __m256 tz0 = slab_t(wn, nr->rn[2], nr->org[2], nr->invn[2]);
    const __m256 tx1 = slab_t(wn, nr->rn[0] ^ far, nr->org[0], nr->invf[0]);
    const __m256 ty1 = slab_t(wn, nr->rn[1] ^ far, nr->org[1], nr->invf[1]);
    const __m256 tz1 = slab_t(wn, nr->rn[2] ^ far, nr->org[2], nr->invf[2]);
    /* max/min return their second operand on NaN (0 * inf on a slab
     * boundary of a ray parallel to it). Taken in pairs, two levels deep
     * where a chain is three (each level is on the path from a node's loads
     * to the next node's address; docs/performance.md, fourteenth pass): a
     * NaN in x is ignored, one in y drops x as well, one in z is ignored, and
     * the bound never drops. A NaN can only widen the interval of a box, so
     * the test stays conservative. */
    const __m256 tn = _mm256_max_ps(_mm256_max_ps(tx0, ty0), _mm256_max_ps(tz0, vtmin));
    const __m256 tf = _mm256_min_ps(_mm256_min_ps(tx1, ty1), _mm256_min_ps(tz1, vtmax));
    *tn_out = tn;
    return _mm256_cmp_ps(tn, tf, _CMP_LE_OQ);
}

/* Inner node wn for one ray (the box test's interval [vtmin, vtmax]): false
 * when it hits none of the children; else the first child to enter into
 * *cur and the others pushed on the stack (sref[], and with their entry
 * distances in st[] unless occl, an occlusion query), *sp entries. */
SIMD_INLINE bool node_visit(const ph_wide_node *wn, const node_ray *nr, __m256 vtmin, __m256 vtmax, const int occl,
                            uint32_t *sref, float *st, size_t *sp, uint32_t *cur)
{
    __m256 tn;
    const __m256 hitv = node_boxes(wn, nr, vtmin, vtmax, &tn);
    const unsigned m = (unsigned)_mm256_movemask_ps(hitv);
    if (!m)
        return false;
    if (occl) {
        /* The lowest lane at once, the others popped in their lanes' order
         * (one or several alike, as below). An inner child's reference is
         * computed from ref[0], which loads with the node, so the next
         * node's address waits for one shift and add after the mask's lowest
         * bit instead of a load (docs/performance.md, eighteenth pass). */
        _mm256_storeu_si256((__m256i *)(void *)&sref[*sp],
                            _mm256_permutevar8x32_epi32(_mm256_load_si256((const __m256i *)(const void *)wn->ref),
                                                        rest_desc_of(m)));
        *sp += (size_t)__builtin_popcount(m) - 1u;
        const uint32_t c = (uint32_t)__builtin_ctz(m);
        *cur = c < wn->inner ? ph__wide_inner_ref(wn, c) : wn->ref[c];
        return true;
    }
    /* Taken in the node's order for the ray's octant (ph_wide_node.order):
     * the first at once, the others pushed with their exact entry distances
     * so that they are popped in that order. `rank` holds the slots by rank
     * (in bits 2:0, as rest_desc_of), mr the hit ranks, refs_r and tn_r the
     * references and entry distances in rank order. One child hit takes the
     * same path: a branch to a shorter one is mispredicted too often on
     * incoherent rays (docs/performance.md, twelfth pass). */
    uint32_t ow;
    memcpy(&ow, wn->order + nr->oct3, sizeof ow); /* little-endian (x86); bits 24-31 are ignored */
    const __m256i rank = _mm256_srlv_epi32(_mm256_set1_epi32((int)ow), _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21));
    const unsigned mr = (unsigned)_mm256_movemask_ps(_mm256_permutevar8x32_ps(hitv, rank));
    const __m256i refs_r =
        _mm256_permutevar8x32_epi32(_mm256_load_si256((const __m256i *)(const void *)wn->ref), rank);
    const __m256 tn_r = _mm256_permutevar8x32_ps(tn, rank);
    const __m256i rest = rest_desc_of(mr);
    _mm256_storeu_ps(&st[*sp], _mm256_permutevar8x32_ps(tn_r, rest));
    _mm256_storeu_si256((__m256i *)(void *)&sref[*sp], _mm256_permutevar8x32_epi32(refs_r, rest));
    *sp += (size_t)__builtin_popcount(m) - 1u;
    uint32_t by_rank[PH_WIDE];
    _mm256_storeu_si256((__m256i *)(void *)by_rank, refs_r);
    *cur = by_rank[(uint32_t)__builtin_ctz(mr)];
    return true;
}

/* The single-ray kernel; `any` and `count` are constants at each call site,
 * and so is whether hit is NULL when any is set (an occlusion query: the
 * children are taken in their lanes' order, Embree's any-hit order, since no
 * later hit can narrow the interval, and the stack holds references only).
 * It narrows rs->tmax as it finds hits: callers that keep their ray pass a
 * copy. The caller has checked that the folded test holds for the ray
 * (simd_trace_at). */
SIMD_INLINE bool simd_trace_core(const ph_bvh *bvh, ph_rs_ray *rs, const trav_ray *tr,
                                 ph_fill_rule rule, const int any, ph_bvh_hit *hit, ph_trace_stats *stats,
                                 const int count, uint32_t start, const int quads)
{
    const int occl = any && !hit;
    const float cull_tmin = cull_lo(rs->tmin);
    float cull_tmax = cull_hi(rs->tmax);
    const ph_wide_node *wide = bvh->wide;
    uint64_t visited = 0, boxes = 1, tested = 0;
    bool found = false;
    ph_bvh_hit best;
    best.t = 0.0f;
    best.ref = 0;
    /* No separate test of the root's box: the root node's 8-box test culls
     * a missing ray as quickly. */
    {
        node_ray nr;
        node_ray_of(tr, &nr);
        leaf_ray lr;
        leaf_ray_init(rs, &lr);
        const __m256 vtmin = _mm256_set1_ps(cull_tmin);
        __m256 vtmax = _mm256_set1_ps(cull_tmax);
        /* PH_WIDE more than the bound: a node's children are written before
         * the top one is taken. */
        uint32_t sref[PH_WIDE_STACK_SIZE + PH_WIDE];
        float st[PH_WIDE_STACK_SIZE + PH_WIDE];
        size_t sp = 0;
        uint32_t cur = start;
        for (;;) {
            if (!(cur & PH_WIDE_LEAF)) {
                const ph_wide_node *wn = ph__wide_node_at(wide, cur);
                if (count) {
                    visited++;
                    boxes += wn->n;
                }
                if (node_visit(wn, &nr, vtmin, vtmax, occl, sref, st, &sp, &cur))
                    continue;
                goto pop;
            }
            if (count) {
                visited++;
                tested += ph__wide_ref_count(cur);
            }
            {
                const int r = simd_leaf(bvh, cur, rs, &lr, rule, any, occl, &best, &found, quads);
                if (r == LEAF_DONE)
                    goto done;
                if (r == LEAF_CLOSER) {
                    cull_tmax = cull_hi(rs->tmax);
                    vtmax = _mm256_set1_ps(cull_tmax);
                }
            }
        pop:
            if (occl) {
                if (sp == 0)
                    goto done;
                cur = sref[--sp];
                continue;
            }
            for (;;) {
                if (sp == 0)
                    goto done;
                sp--;
                if (st[sp] <= cull_tmax) {
                    cur = sref[sp];
                    break;
                }
            }
        }
    }
done:
    ph__bvh_stats_add(stats, visited, boxes, tested);
    if (found && hit)
        *hit = best;
    return found;
}

/* simd_trace_core for a prepared ray (rs, br), or the scalar kernel where the
 * folded test does not hold (tmin < 0, or a direction too close to an axis
 * plane). */
SIMD_INLINE bool simd_trace_at(const ph_bvh *bvh, ph_rs_ray *rs, const ph_bvh_ray *br,
                               ph_fill_rule rule, const int any, ph_bvh_hit *hit, ph_trace_stats *stats,
                               const int count, uint32_t start, const int quads)
{
    if (!simd_takes(rs, br->folded))
        return ph__wide_trace_scalar(bvh, rs, br, rule, any, hit, stats);
    trav_ray tr;
    trav_of(_mm_loadu_ps(br->org), _mm_loadu_ps(br->inv_near), _mm_loadu_ps(br->inv_far),
            ph__wide_octant(br->near_row), &tr);
    return simd_trace_core(bvh, rs, &tr, rule, any, hit, stats, count, start, quads);
}

/* The single-ray kernel from the root; simd_trace_at starts at a node of the
 * tree (the subtree of `start` only), as packets hand a lone ray over. */
SIMD_INLINE bool simd_trace(const ph_bvh *bvh, ph_rs_ray *rs, const ph_bvh_ray *br, ph_fill_rule rule,
                            const int any, ph_bvh_hit *hit, ph_trace_stats *stats, const int count,
                            const int quads)
{
    return simd_trace_at(bvh, rs, br, rule, any, hit, stats, count, 0, quads);
}

bool PH_WIDE_SIMD_NAME(const ph_bvh *bvh, const ph_rs_ray *rs0, const ph_bvh_ray *br,
                       ph_fill_rule rule, int any, ph_bvh_hit *hit, ph_trace_stats *stats)
{
    ph_rs_ray r = *rs0, *rs = &r;
    if (any && !hit)
        return stats ? simd_trace(bvh, rs, br, rule, 1, NULL, stats, 1, 0)
                     : simd_trace(bvh, rs, br, rule, 1, NULL, NULL, 0, 0);
    if (stats)
        return any ? simd_trace(bvh, rs, br, rule, 1, hit, stats, 1, 0) : simd_trace(bvh, rs, br, rule, 0, hit, stats, 1, 0);
    return any ? simd_trace(bvh, rs, br, rule, 1, hit, NULL, 0, 0) : simd_trace(bvh, rs, br, rule, 0, hit, NULL, 0, 0);
}

/* ---------------------------------------------------------------- interleaved rays
 *
 * Incoherent rays of a group of 8 (random directions, diffuse bounces) that
 * cannot share a packet are traced together but each on its own: one step of
 * a ray (a node's box test, or a leaf's test and the pops after it, up to the
 * next reference it enters), then a step of the next ray, round robin. A
 * lone ray waits at every level for its next node: for the box test's chain
 * on small scenes, for a cache miss on large ones. The steps of different
 * rays do not depend on each other, so the core overlaps one ray's wait with
 * the next rays' steps. This is the interleaving of independent pointer
 * chases of Kocberber, Falsafi & Grot, "Asynchronous Memory Access Chaining"
 * (PVLDB 9(4), 2015), without its prefetches: a prefetch of each ray's next
 * node or leaf made the largest scene's random rays 9-17% faster still, and
 * the other kinds and smaller scenes up to 17% slower (docs/performance.md,
 * nineteenth pass). Each ray takes exactly the steps of simd_trace_core
 * (node_visit's order of children, the same stack, the same leaves), so its
 * answer is the single-ray kernel's bit for bit. */

/* One ray's traversal state between its steps. */
typedef struct ilv_ray {
    node_ray nr;
    leaf_ray lr;
    ph_rs_ray rs;
    ph_bvh_hit best;
    size_t sp;
    float cull_tmin, cull_tmax;
    uint32_t cur, lane;
    bool found;
    uint32_t sref[PH_WIDE_STACK_SIZE + PH_WIDE];
    float st[PH_WIDE_STACK_SIZE + PH_WIDE];
} ilv_ray;

SIMD_INLINE void ilv_init(ilv_ray *s, const ph_rs_ray *rs, const trav_ray *tr, uint32_t lane)
{
    node_ray_of(tr, &s->nr);
    s->rs = *rs;
    leaf_ray_init(rs, &s->lr);
    s->cull_tmin = cull_lo(rs->tmin);
    s->cull_tmax = cull_hi(rs->tmax);
    s->sp = 0;
    s->cur = 0;
    s->lane = lane;
    s->found = false;
    s->best.t = 0.0f;
    s->best.ref = 0;
}

/* One step of ray s as simd_trace_core's loop takes it (`any` set: an
 * occlusion query): a node, or a leaf and the pops after it, up to the next
 * reference to enter; false when the ray is done. */
SIMD_INLINE bool ilv_step(const ph_bvh *bvh, ilv_ray *s, ph_fill_rule rule, const int any)
{
    const uint32_t cur = s->cur;
    if (!(cur & PH_WIDE_LEAF)) {
        if (node_visit(ph__wide_node_at(bvh->wide, cur), &s->nr, _mm256_set1_ps(s->cull_tmin),
                       _mm256_set1_ps(s->cull_tmax), any, s->sref, s->st, &s->sp, &s->cur))
            return true;
    } else {
        const int r = simd_leaf(bvh, cur, &s->rs, &s->lr, rule, any, any, &s->best, &s->found, 0);
        if (r == LEAF_DONE)
            return false;
        if (r == LEAF_CLOSER)
            s->cull_tmax = cull_hi(s->rs.tmax);
    }
    for (;;) {
        if (s->sp == 0)
            return false;
        s->sp--;
        if (any || s->st[s->sp] <= s->cull_tmax) {
            s->cur = s->sref[s->sp];
            return true;
        }
    }
}

/* The rays `lanes` of rs[] and tr[] (each taken by the SIMD kernel:
 * simd_takes), each in a slot of its own (slot[], PH_WIDE of them); returns
 * those that hit, their closest hits in out[] (any == 0) or none (any == 1:
 * occlusion). */
SIMD_INLINE unsigned simd_trace_ilv(const ph_bvh *bvh, const ph_rs_ray *rs, const trav_ray *tr, unsigned lanes,
                                    ph_fill_rule rule, const int any, ph_bvh_hit *out, ilv_ray *slot)
{
    unsigned live = 0, found = 0, k = 0;
    for (unsigned m = lanes; m; m &= m - 1, k++) {
        ilv_init(&slot[k], &rs[__builtin_ctz(m)], &tr[__builtin_ctz(m)], (uint32_t)__builtin_ctz(m));
        live |= 1u << k;
    }
    /* Rounds over the live slots in their order: `round` holds those not
     * yet stepped in this round. */
    unsigned round = live;
    for (;;) {
        const unsigned at = (unsigned)__builtin_ctz(round);
        round &= round - 1;
        ilv_ray *s = &slot[at];
        if (!ilv_step(bvh, s, rule, any)) {
            if (s->found) {
                found |= 1u << s->lane;
                if (!any)
                    out[s->lane] = s->best;
            }
            live &= ~(1u << at);
            if (!live)
                return found;
        }
        if (!round)
            round = live;
    }
}

/* ---------------------------------------------------------------- the hit
 *
 * A blocked face's unit normal, recomputed at each hit from its corners as
 * the commit computed it (ph__newell_normal_tri_d, ph__newell_normal_quad_d
 * or ph__newell_normal_indexed_d: the fan's cross products summed from +0.0,
 * then ph__bvh_unit_normal), with the three axes in one register of doubles:
 * the same IEEE operations in the same order, so the same bits as
 * ph__bvh_hit_fill. */

/* Corner c of a block's lane (x, y, z, 0) in double: row points at the
 * lane's word of corner 0's x row; both kinds of block keep corner c's axis
 * a at 12 c + 4 a words from there. */
SIMD_INLINE __m256d corner_d(const float *row, uint32_t c)
{
    return _mm256_cvtps_pd(_mm_setr_ps(row[12 * c], row[12 * c + 4], row[12 * c + 8], 0.0f));
}

/* a x b, each axis as (a_y b_z - a_z b_y, a_z b_x - a_x b_z, a_x b_y - a_y b_x). */
SIMD_INLINE __m256d cross_d(__m256d a, __m256d b)
{
    const __m256d a_yzx = _mm256_permute4x64_pd(a, _MM_SHUFFLE(3, 0, 2, 1));
    const __m256d a_zxy = _mm256_permute4x64_pd(a, _MM_SHUFFLE(3, 1, 0, 2));
    const __m256d b_yzx = _mm256_permute4x64_pd(b, _MM_SHUFFLE(3, 0, 2, 1));
    const __m256d b_zxy = _mm256_permute4x64_pd(b, _MM_SHUFFLE(3, 1, 0, 2));
    return _mm256_sub_pd(_mm256_mul_pd(a_yzx, b_zxy), _mm256_mul_pd(a_zxy, b_yzx));
}

/* The Newell normal of a block's lane of degree d: the fan's cross products
 * summed from +0.0. */
SIMD_INLINE __m256d newell_d(const float *row, uint32_t d)
{
    const __m256d p0 = corner_d(row, 0);
    __m256d a = _mm256_sub_pd(corner_d(row, 1), p0), nd = _mm256_setzero_pd();
    for (uint32_t c = 2; c < d; c++) {
        const __m256d b = _mm256_sub_pd(corner_d(row, c), p0);
        nd = _mm256_add_pd(nd, cross_d(a, b));
        a = b;
    }
    return nd;
}

/* ph__bvh_hit_fill, bit for bit, with a blocked face's normal computed as
 * above (the faces outside blocks through ph__bvh_hit_fill itself). */
SIMD_INLINE void simd_hit_fill(const ph_bvh *bvh, const ph_bvh_hit *bh, ph_hit *out)
{
    const uint32_t ref = bh->ref, l = ref & 3u;
    const float *row;
    uint32_t d;
    if ((ref & (PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) == (PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) {
        const uint32_t *blk = ph__poly_block(bvh, (ref & ~(PH_BVH_HIT_LANE | PH_BVH_HIT_POLY)) >> 2);
        d = blk[0];
        row = ph__poly_row(blk, 0, 0) + l;
    } else if (ref & PH_BVH_HIT_LANE) {
        d = 3;
        row = &bvh->blocks[(ref & ~PH_BVH_HIT_LANE) >> 2].v[0][0][l];
    } else {
        ph__bvh_hit_fill(bvh, bh, out);
        return;
    }
    /* Triangles and quads with their degree a constant (the loop unrolled). */
    const __m256d nd = d == 3 ? newell_d(row, 3) : d == 4 ? newell_d(row, 4) : newell_d(row, d);
    /* Its unit vector: sqrt((x x + y y) + z z), each axis divided by it and
     * rounded to float. */
    const __m256d sq = _mm256_mul_pd(nd, nd);
    const __m128d xy = _mm256_castpd256_pd128(sq);
    const __m128d sum = _mm_add_sd(_mm_add_sd(xy, _mm_unpackhi_pd(xy, xy)), _mm256_extractf128_pd(sq, 1));
    const __m128d len = _mm_sqrt_sd(sum, sum);
    float ng[4];
    _mm_storeu_ps(ng, _mm256_cvtpd_ps(_mm256_div_pd(nd, _mm256_broadcastsd_pd(len))));
    ph__bvh_hit_fill_fields(bh, out);
    out->ng.x = ng[0];
    out->ng.y = ng[1];
    out->ng.z = ng[2];
}

/* ph__bvh_ray_prepare as the single-ray query runs it, for the tests. */
bool PH_WIDE_SIMD_PREPARE1(const ph_ray *ray, ph_rs_ray *rs, ph_bvh_ray *br)
{
    return ph__bvh_ray_prepare_vec(ray, rs, br);
}

/* A whole query of one ray, with nothing between the preparation, the
 * traversal and the hit's fill that a call would cost: the same answer as
 * ph__bvh_ray_prepare, ph__bvh_trace and ph__bvh_hit_fill in turn. Returns
 * whether the ray hits; *hit (may be NULL) is written only then. `quads` as
 * simd_leaf takes it. */
SIMD_INLINE bool simd_query1(const ph_bvh *bvh, const ph_ray *ray, ph_fill_rule rule, int any, ph_hit *hit,
                             const int quads)
{
    ph_rs_ray rs;
    ph_bvh_prep p;
    if (!ph__bvh_prep(ray, &rs, &p))
        return false;
    ph_bvh_hit bh;
    bool found;
    if (PH_UNLIKELY(!simd_takes(&rs, p.folded))) {
        ph_bvh_ray br;
        ph__bvh_prep_br(&p, &br);
        found = ph__wide_trace_scalar(bvh, &rs, &br, rule, any, any && !hit ? NULL : &bh, NULL);
    } else {
        trav_ray tr;
        trav_of(p.org, p.inv_near, p.inv_far, p.sgn, &tr);
        found = !any ? simd_trace_core(bvh, &rs, &tr, rule, 0, &bh, NULL, 0, 0, quads)
                : hit ? simd_trace_core(bvh, &rs, &tr, rule, 1, &bh, NULL, 0, 0, quads)
                      : simd_trace_core(bvh, &rs, &tr, rule, 1, NULL, NULL, 0, 0, quads);
    }
    if (found && hit)
        simd_hit_fill(bvh, &bh, hit);
    return found;
}

bool PH_WIDE_SIMD_QUERY1(const ph_bvh *bvh, const ph_ray *ray, ph_fill_rule rule, int any, ph_hit *hit)
{
    return simd_query1(bvh, ray, rule, any, hit, 0);
}

bool PH_WIDE_SIMD_QUERY1_QUADS(const ph_bvh *bvh, const ph_ray *ray, ph_fill_rule rule, int any, ph_hit *hit)
{
    return simd_query1(bvh, ray, rule, any, hit, 1);
}

/* ---------------------------------------------------------------- packets
 *
 * Up to 8 coherent rays (a camera's neighbouring pixels) traced together:
 * each node is fetched once per packet and its 8 children are tested against
 * the whole packet at once by interval arithmetic over the packet's rays
 * (Wald, Boulos & Shirley, "Ray tracing deformable scenes using dynamic
 * bounding volume hierarchies", ACM TOG 26(1), 2007: the packet's origins and
 * reciprocal directions as intervals bound every ray's slab distances), so an
 * inner node costs about what it costs one ray. A leaf child that the packet
 * meets is tested against each ray of the packet on its own (the single-ray
 * slab test, 8 rays in one register), and each ray that meets it runs the
 * single-ray leaf test. The bounds are conservative for every ray of the
 * packet (see packet_trace), so each ray tests every leaf that its own
 * traversal would, and its closest hit, the exact minimum over them, is the
 * single-ray kernel's bit for bit; any hit finds a hit exactly when the
 * single-ray query does.
 *
 * Rays from neighbouring origins whose directions are apart (diffuse
 * bounces off neighbouring pixels' hits) make a packet too, but each of its
 * rays tests a node's children on its own, with the single-ray kernel's box
 * test: the packet shares the node's loads, its order and its stack among
 * the rays that enter the node, which are all of them near their common
 * origin, and a subtree that one ray enters alone goes to the single-ray
 * kernel, as above. That is the packet half of the hybrid traversal of
 * Benthin, Wald, Woop, Ernst & Mark ("Combining single and packet-ray
 * tracing for arbitrary ray distributions on the Intel MIC architecture",
 * IEEE TVCG 18(9), 2012). */
#define PACKET_MAX_SPREAD 0x1p-4f     /* largest |unit direction - the leader's| per axis */
#define PACKET_MAX_ORG_SPREAD 0x1p-6f /* largest |origin - the leader's| per axis, relative to
                                         the scene box's largest extent */
#define PACKET_SPREAD_MIN 3           /* fewest rays of a packet whose directions are apart */
#define PACKET_SPREAD_MAX_BYTES ((size_t)64 << 20) /* largest scene (nodes and blocks) for them */

/* Up to 8 rays prepared at once, rays as lanes: what ph__bvh_ray_prepare
 * gives each ray (its ph_rs_ray and ph_bvh_ray fields), computed by the same
 * operations lane by lane, so bit for bit the same. */
typedef struct rays8 {
    __m256  org[3], dir[3], tmin, tmax;  /* the rays as given */
    __m256  sx, sy, sz;                  /* ph_rs_ray's shear */
    __m256i kx, ky, kz;                  /* ph_rs_ray's axes */
    __m256  inv[3], slack[3], inv_near[3], inv_far[3];
    unsigned valid;                      /* the lanes that ph__bvh_ray_prepare accepts */
    unsigned folded;                     /* ... whose ph_bvh_ray.folded is true */
} rays8;

SIMD_INLINE void prepare8(const ph_ray *rays, unsigned n, rays8 *r)
{
    /* A ph_ray is 8 floats (org, tmin, dir, tmax): one register a ray, then
     * an 8 x 8 transpose. Lanes past n repeat ray 0 and are not valid. */
    __m256 q[8];
    for (unsigned i = 0; i < 8; i++)
        q[i] = _mm256_loadu_ps((const float *)(const void *)&rays[i < n ? i : 0]);
    __m256 t[8], u[8];
    for (int i = 0; i < 8; i += 2) {
        t[i] = _mm256_unpacklo_ps(q[i], q[i + 1]);
        t[i + 1] = _mm256_unpackhi_ps(q[i], q[i + 1]);
    }
    for (int i = 0; i < 8; i += 4) {
        u[i] = _mm256_shuffle_ps(t[i], t[i + 2], 0x44);
        u[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], 0xEE);
        u[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0x44);
        u[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0xEE);
    }
    __m256 f[8];
    for (int k = 0; k < 4; k++) {
        f[k] = _mm256_permute2f128_ps(u[k], u[k + 4], 0x20);
        f[k + 4] = _mm256_permute2f128_ps(u[k], u[k + 4], 0x31);
    }
    const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    const __m256 lim = _mm256_set1_ps(PH_COORD_LIMIT), one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
    __m256 ok = _mm256_cmp_ps(f[3], f[7], _CMP_LE_OQ); /* tmin <= tmax, also a NaN bound */
    __m256 ad[3];
    for (int a = 0; a < 3; a++) {
        r->org[a] = f[a];
        r->dir[a] = f[4 + a];
        ad[a] = _mm256_and_ps(f[4 + a], abs_mask);
        ok = _mm256_and_ps(ok, _mm256_and_ps(_mm256_cmp_ps(_mm256_and_ps(f[a], abs_mask), lim, _CMP_LE_OQ),
                                             _mm256_cmp_ps(ad[a], lim, _CMP_LE_OQ)));
    }
    r->tmin = f[3];
    r->tmax = f[7];
    /* The dominant axis as ph__bvh_ray_prepare picks it: y over x when
     * larger, then z over that when larger. */
    const __m256 z1 = _mm256_cmp_ps(ad[1], ad[0], _CMP_GT_OQ);
    const __m256 m01 = _mm256_blendv_ps(ad[0], ad[1], z1);
    const __m256 z2 = _mm256_cmp_ps(ad[2], m01, _CMP_GT_OQ);
    const __m256 dmax = _mm256_blendv_ps(m01, ad[2], z2);
    ok = _mm256_and_ps(ok, _mm256_cmp_ps(dmax, _mm256_set1_ps(1.0f / PH_COORD_LIMIT), _CMP_GE_OQ));
    r->valid = (unsigned)_mm256_movemask_ps(ok) & ((1u << n) - 1u);
    /* kz 0: (kx, ky) = (1, 2), kz 1: (2, 0), kz 2: (0, 1), swapped when
     * dir[kz] < 0 (ph__rs_setup). */
    const __m256 dz = _mm256_blendv_ps(_mm256_blendv_ps(r->dir[0], r->dir[1], z1), r->dir[2], z2);
    const __m256 da = _mm256_blendv_ps(_mm256_blendv_ps(r->dir[1], r->dir[2], z1), r->dir[0], z2);
    const __m256 db = _mm256_blendv_ps(_mm256_blendv_ps(r->dir[2], r->dir[0], z1), r->dir[1], z2);
    const __m256 neg = _mm256_cmp_ps(dz, zero, _CMP_LT_OQ);
    const __m256i kz = _mm256_castps_si256(_mm256_blendv_ps(
        _mm256_and_ps(z1, _mm256_castsi256_ps(_mm256_set1_epi32(1))), _mm256_castsi256_ps(_mm256_set1_epi32(2)), z2));
    const __m256i ka = _mm256_castps_si256(_mm256_blendv_ps(
        _mm256_blendv_ps(_mm256_castsi256_ps(_mm256_set1_epi32(1)), _mm256_castsi256_ps(_mm256_set1_epi32(2)), z1),
        _mm256_setzero_ps(), z2));
    const __m256i kb = _mm256_castps_si256(_mm256_blendv_ps(
        _mm256_blendv_ps(_mm256_castsi256_ps(_mm256_set1_epi32(2)), _mm256_setzero_ps(), z1),
        _mm256_castsi256_ps(_mm256_set1_epi32(1)), z2));
    r->kz = kz;
    r->kx = _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(ka), _mm256_castsi256_ps(kb), neg));
    r->ky = _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(kb), _mm256_castsi256_ps(ka), neg));
    r->sx = _mm256_div_ps(_mm256_blendv_ps(da, db, neg), dz);
    r->sy = _mm256_div_ps(_mm256_blendv_ps(db, da, neg), dz);
    r->sz = _mm256_div_ps(one, dz);
    /* ph__bvh_ray_setup's slab operands. */
    const __m256 sd = _mm256_mul_ps(_mm256_set1_ps(PH_BVH_PROJ_SLACK), dmax);
    __m256 fold = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    for (int a = 0; a < 3; a++) {
        const __m256 inv = _mm256_div_ps(one, r->dir[a]);
        const __m256 s = _mm256_and_ps(_mm256_mul_ps(sd, _mm256_and_ps(inv, abs_mask)),
                                       _mm256_cmp_ps(r->dir[a], zero, _CMP_NEQ_UQ));
        r->inv[a] = inv;
        r->slack[a] = s;
        r->inv_near[a] = _mm256_mul_ps(inv, _mm256_mul_ps(_mm256_sub_ps(one, s), _mm256_set1_ps(1.0f - PH_BVH_FOLD_MARGIN)));
        r->inv_far[a] = _mm256_mul_ps(inv, _mm256_mul_ps(_mm256_mul_ps(_mm256_add_ps(one, s),
                                                                       _mm256_set1_ps(1.0f + PH_BVH_FOLD_MARGIN)),
                                                         _mm256_set1_ps(PH_SLAB_FAR_SCALE)));
        fold = _mm256_and_ps(fold, _mm256_cmp_ps(s, _mm256_set1_ps(PH_BVH_FOLD_MAX_SLACK), _CMP_LE_OQ));
    }
    r->folded = (unsigned)_mm256_movemask_ps(fold);
}

/* The fields of a rays8 stored by field, lanes as columns, for taking a
 * single ray's ph_rs_ray and ph_bvh_ray out of them: s holds org, dir, sx,
 * sy, sz, tmin, tmax; k kx, ky, kz; v inv, slack, inv_near, inv_far. */
typedef struct rays8_lanes {
    float    s[11][8], v[12][8];
    int32_t  k[3][8];
    unsigned folded;
} rays8_lanes;

SIMD_INLINE void rays8_store(const rays8 *r, rays8_lanes *l)
{
    for (int a = 0; a < 3; a++) {
        _mm256_storeu_ps(l->s[a], r->org[a]);
        _mm256_storeu_ps(l->s[3 + a], r->dir[a]);
        _mm256_storeu_ps(l->v[a], r->inv[a]);
        _mm256_storeu_ps(l->v[3 + a], r->slack[a]);
        _mm256_storeu_ps(l->v[6 + a], r->inv_near[a]);
        _mm256_storeu_ps(l->v[9 + a], r->inv_far[a]);
    }
    _mm256_storeu_ps(l->s[6], r->sx);
    _mm256_storeu_ps(l->s[7], r->sy);
    _mm256_storeu_ps(l->s[8], r->sz);
    _mm256_storeu_ps(l->s[9], r->tmin);
    _mm256_storeu_ps(l->s[10], r->tmax);
    _mm256_storeu_si256((__m256i *)(void *)l->k[0], r->kx);
    _mm256_storeu_si256((__m256i *)(void *)l->k[1], r->ky);
    _mm256_storeu_si256((__m256i *)(void *)l->k[2], r->kz);
    l->folded = r->folded;
}

/* Lane i as ph__rs_setup's ray. */
SIMD_INLINE void rays8_rs(const rays8_lanes *l, uint32_t i, ph_rs_ray *rs)
{
    for (int a = 0; a < 3; a++) {
        rs->org[a] = l->s[a][i];
        rs->dir[a] = l->s[3 + a][i];
    }
    rs->kx = l->k[0][i];
    rs->ky = l->k[1][i];
    rs->kz = l->k[2][i];
    rs->sx = l->s[6][i];
    rs->sy = l->s[7][i];
    rs->sz = l->s[8][i];
    rs->tmin = l->s[9][i];
    rs->tmax = l->s[10][i];
}

/* Lane i as ph__bvh_ray_setup's ray (padding zeroed). */
SIMD_INLINE void rays8_br(const rays8_lanes *l, uint32_t i, ph_bvh_ray *br)
{
    memset(br, 0, sizeof *br);
    for (int a = 0; a < 3; a++) {
        br->org[a] = l->s[a][i];
        br->inv[a] = l->v[a][i];
        br->slack[a] = l->v[3 + a][i];
        br->inv_near[a] = l->v[6 + a][i];
        br->inv_far[a] = l->v[9 + a][i];
        br->near_row[a] = 2 * a + (signbit(l->v[a][i]) ? 1 : 0);
    }
    br->folded = l->folded >> i & 1u;
}

/* Lane i as trav_of's operands: the same floats as rays8_br's ray gives
 * them (the octant from the signs of inv, as ph__wide_octant reads them from
 * near_row), without that ray's other fields. */
SIMD_INLINE void rays8_trav(const rays8_lanes *l, uint32_t i, trav_ray *tr)
{
    const uint32_t sgn = (signbit(l->v[0][i]) ? 1u : 0u) | (signbit(l->v[1][i]) ? 2u : 0u) |
                         (signbit(l->v[2][i]) ? 4u : 0u);
    trav_of(_mm_setr_ps(l->s[0][i], l->s[1][i], l->s[2][i], 0.0f),
            _mm_setr_ps(l->v[6][i], l->v[7][i], l->v[8][i], 0.0f),
            _mm_setr_ps(l->v[9][i], l->v[10][i], l->v[11][i], 0.0f), sgn, tr);
}

/* The lanes of a packet's rays (a per-ray register: rays as lanes) that meet
 * child c of node wn: the single-ray kernel's slab test, lane by lane. */
SIMD_INLINE unsigned packet_box(const ph_wide_node *wn, uint32_t c, const size_t rn[3], const __m256 po[3],
                                const __m256 pn[3], const __m256 pf[3], __m256 ptmin, __m256 ptmax)
{
    __m256 tn = ptmin, tf = ptmax;
    for (int a = 2; a >= 0; a--) {
        const float *near = (const float *)(const void *)((const char *)wn->b + rn[a]);
        const float *far = (const float *)(const void *)((const char *)wn->b + (rn[a] ^ sizeof(float[PH_WIDE])));
        tn = _mm256_max_ps(_mm256_mul_ps(_mm256_sub_ps(_mm256_broadcast_ss(near + c), po[a]), pn[a]), tn);
        tf = _mm256_min_ps(_mm256_mul_ps(_mm256_sub_ps(_mm256_broadcast_ss(far + c), po[a]), pf[a]), tf);
    }
    return (unsigned)_mm256_movemask_ps(_mm256_cmp_ps(tn, tf, _CMP_LE_OQ));
}

/* The 8 lanes' minimum (maximum) in every lane. */
SIMD_INLINE __m256 hmin8(__m256 v)
{
    v = _mm256_min_ps(v, _mm256_permute2f128_ps(v, v, 1));
    v = _mm256_min_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
    return _mm256_min_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
}

SIMD_INLINE __m256 hmax8(__m256 v)
{
    v = _mm256_max_ps(v, _mm256_permute2f128_ps(v, v, 1));
    v = _mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
    return _mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
}

/* All lanes of a lane mask m (bit i: lane i) as a register mask. */
SIMD_INLINE __m256 lanes_of(unsigned m)
{
    const __m256i bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    return _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32((int)m), bit), bit));
}

/* The slab-test operands of up to 8 rays, one register per quantity, rays
 * as lanes; lanes outside the packet hold its leader's values, so that they
 * widen no bound. ctmin and ctmax are the culling interval of each ray (the
 * single-ray kernel's cull_tmin and cull_tmax). */
typedef struct packet_rays {
    __m256 org[3], inv_near[3], inv_far[3], ctmin, ctmax;
} packet_rays;

/* Traces the rays `act` (at least two; all with the folded test, tmin's
 * culling bound >= 0 and finite reciprocals) as one packet: closest hit (any
 * == 0; their hits in best[]) or occlusion (any == 1, as in simd_leaf;
 * best[] is scratch). Returns the rays that hit. Without `spread` the rays
 * share their entry rows, and a node's children are tested against the
 * packet's intervals; with it (neighbouring origins, directions of any
 * octant: diffuse bounces) each ray tests them on its own, with the
 * single-ray kernel's box test, and a child takes the rays that meet it
 * and the least of their entry distances as its bound. */
SIMD_INLINE unsigned packet_trace(const ph_bvh *bvh, const ph_rs_ray *rs0, const packet_rays *pr,
                                  const rays8_lanes *lanes, unsigned act, ph_fill_rule rule, const int any,
                                  const int spread, ph_bvh_hit best[8])
{
    const ph_wide_node *wide = bvh->wide;
    ph_rs_ray rs[8];
    leaf_ray lr[8];
    bool fnd[8] = { false, false, false, false, false, false, false, false };
    for (unsigned m = act; m; m &= m - 1) {
        const uint32_t i = (uint32_t)__builtin_ctz(m);
        rs[i] = rs0[i];
        leaf_ray_init(&rs[i], &lr[i]);
    }
    /* The packet's intervals. A ray's entry distance to a plane b is
     * fl(fl(b - org) * inv_near), which rounding keeps monotonic in org (not
     * increasing) and in inv_near for a fixed sign of b - org. All rays of
     * the packet share the signs of inv_near (their entry rows), so with
     * inv_near > 0 it is smallest at the largest org, and there at one of the
     * ends of the inv_near interval: min(fl(x * lo), fl(x * hi)) with x =
     * fl(b - max org) bounds every ray's entry distance from below; with
     * inv_near < 0 the smallest org takes that place. Exit distances are
     * bounded from above alike. The packet's entry bound is the largest of
     * the three axes' bounds and of the smallest culling tmin, its exit bound
     * the smallest of the axes' and of the largest culling tmax: if any ray
     * meets a box, so does the packet. */
    __m256 on[3], of[3], nlo[3], nhi[3], flo[3], fhi[3];
    size_t rn[3];
    const uint32_t lead = (uint32_t)__builtin_ctz(act);
    /* With spread, each ray's own box-test operands and interval. */
    node_ray nrs[8];
    float ctmin[8];
    if (spread) {
        _mm256_storeu_ps(ctmin, pr->ctmin);
        for (unsigned m = act; m; m &= m - 1) {
            trav_ray tr;
            rays8_trav(lanes, (uint32_t)__builtin_ctz(m), &tr);
            node_ray_of(&tr, &nrs[__builtin_ctz(m)]);
        }
    }
    for (int a = 0; a < 3 && !spread; a++) {
        const bool neg = signbit(lanes->v[a][lead]); /* the packet's sign of inv on this axis */
        const __m256 olo = hmin8(pr->org[a]), ohi = hmax8(pr->org[a]);
        on[a] = neg ? olo : ohi;
        of[a] = neg ? ohi : olo;
        /* Negated for slab_t: the ends of the intervals, in either order. */
        const __m256 sign = _mm256_set1_ps(-0.0f);
        nlo[a] = _mm256_xor_ps(hmin8(pr->inv_near[a]), sign);
        nhi[a] = _mm256_xor_ps(hmax8(pr->inv_near[a]), sign);
        flo[a] = _mm256_xor_ps(hmin8(pr->inv_far[a]), sign);
        fhi[a] = _mm256_xor_ps(hmax8(pr->inv_far[a]), sign);
        rn[a] = (size_t)(2 * a + (int)neg) * sizeof(float[PH_WIDE]);
    }
    const __m256 vtmin = hmin8(pr->ctmin), act_lanes = lanes_of(act);
    __m256 vtmax = hmax8(pr->ctmax);
    float ctmax[8];
    _mm256_storeu_ps(ctmax, pr->ctmax);
    uint32_t sref[PH_WIDE_STACK_SIZE + PH_WIDE], smask[PH_WIDE_STACK_SIZE + PH_WIDE];
    float st[PH_WIDE_STACK_SIZE + PH_WIDE];
    size_t sp = 0;
    uint32_t cur = 0;
    unsigned cm = act, done = 0;
    for (;;) {
        if (!(cur & PH_WIDE_LEAF) && (cm & (cm - 1)) == 0) {
            /* One ray left in this subtree: the single-ray kernel takes it
             * over (the same leaves, and its own order and culling). */
            const uint32_t i = (uint32_t)__builtin_ctz(cm);
            ph_bvh_ray br;
            rays8_br(lanes, i, &br);
            ph_bvh_hit h;
            ph_rs_ray ray = rs[i];
            if (any) {
                if (simd_trace_at(bvh, &ray, &br, rule, 1, NULL, NULL, 0, cur, 0)) {
                    fnd[i] = true;
                    done |= 1u << i;
                    if (done == act)
                        break;
                }
            } else if (simd_trace_at(bvh, &ray, &br, rule, 0, &h, NULL, 0, cur, 0) &&
                       take_hit(bvh, &h, &rs[i], 0, &best[i], &fnd[i]) == LEAF_CLOSER) {
                ctmax[i] = cull_hi(rs[i].tmax);
                vtmax = hmax8(_mm256_blendv_ps(_mm256_set1_ps(-INFINITY), _mm256_loadu_ps(ctmax), act_lanes));
            }
            goto pop;
        }
        if (!(cur & PH_WIDE_LEAF)) {
            const ph_wide_node *wn = ph__wide_node_at(wide, cur);
            const __m256i refs = _mm256_load_si256((const __m256i *)(const void *)wn->ref);
            uint32_t cmask[8];
            __m256 tn;
            unsigned m;
            if (spread) {
                /* Each ray's box test: the rays of each child as bits of
                 * its lane, the least entry distance in its lane of tn. */
                const __m256 inf = _mm256_set1_ps(INFINITY);
                __m256i rays = _mm256_setzero_si256();
                tn = inf;
                for (unsigned rm = cm & ~done; rm; rm &= rm - 1) {
                    const uint32_t i = (uint32_t)__builtin_ctz(rm);
                    __m256 t;
                    const __m256 hv =
                        node_boxes(wn, &nrs[i], _mm256_set1_ps(ctmin[i]), _mm256_set1_ps(ctmax[i]), &t);
                    const __m256i bit = _mm256_set1_epi32(1 << i);
                    rays = _mm256_or_si256(rays, _mm256_and_si256(_mm256_castps_si256(hv), bit));
                    tn = _mm256_min_ps(tn, _mm256_blendv_ps(inf, t, hv));
                }
                _mm256_storeu_si256((__m256i *)(void *)cmask, rays);
                const __m256i none = _mm256_cmpeq_epi32(rays, _mm256_setzero_si256());
                m = ~(unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(none)) & 0xFFu;
            } else {
                __m256 tf = vtmax;
                tn = vtmin;
                for (int a = 2; a >= 0; a--) {
                    /* Both products of x = plane - org as slab_t makes them. */
                    tn = _mm256_max_ps(
                        _mm256_min_ps(slab_t(wn, rn[a], on[a], nlo[a]), slab_t(wn, rn[a], on[a], nhi[a])), tn);
                    tf = _mm256_min_ps(_mm256_max_ps(slab_t(wn, rn[a] ^ sizeof(float[PH_WIDE]), of[a], flo[a]),
                                                     slab_t(wn, rn[a] ^ sizeof(float[PH_WIDE]), of[a], fhi[a])),
                                       tf);
                }
                m = (unsigned)_mm256_movemask_ps(_mm256_cmp_ps(tn, tf, _CMP_LE_OQ));
                if (!m)
                    goto pop;
                /* The packet's rays for each child: its own for inner
                 * children, those that meet the box for leaves. */
                _mm256_storeu_si256((__m256i *)(void *)cmask, _mm256_set1_epi32((int)cm));
                const __m256 rtmax = _mm256_loadu_ps(ctmax);
                for (unsigned lm = m & (unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(refs)); lm; lm &= lm - 1) {
                    const uint32_t c = (uint32_t)__builtin_ctz(lm);
                    cmask[c] = cm & packet_box(wn, c, rn, pr->org, pr->inv_near, pr->inv_far, pr->ctmin, rtmax);
                    if (!cmask[c])
                        m &= ~(1u << c);
                }
            }
            if (!m)
                goto pop;
            if ((m & (m - 1)) == 0) {
                const uint32_t c = (uint32_t)__builtin_ctz(m);
                cur = wn->ref[c];
                cm = cmask[c];
                continue;
            }
            /* Sorted by the packet's entry bounds, nearest first (its rays
             * need not share an octant); occlusion too (the lane order of
             * single-ray occlusion took 7% more instructions a packet ray,
             * measured), but for the spread packets' occlusion, which takes
             * them in their lanes' order as the single ray does (3-4% faster
             * on diffuse rays, docs/performance.md, twentieth pass). The
             * lanes in bits 2:0 of idx. */
            uint32_t nearest = (uint32_t)__builtin_ctz(m);
            const __m256i idx =
                spread && any ? rest_desc_of(m) : sort8_desc(child_keys(tn, lanes_of(m), &nearest));
            _mm256_storeu_ps(&st[sp], _mm256_permutevar8x32_ps(tn, idx));
            _mm256_storeu_si256((__m256i *)(void *)&sref[sp], _mm256_permutevar8x32_epi32(refs, idx));
            _mm256_storeu_si256((__m256i *)(void *)&smask[sp],
                                _mm256_permutevar8x32_epi32(_mm256_loadu_si256((const __m256i *)(const void *)cmask), idx));
            sp += (size_t)__builtin_popcount(m) - 1u;
            cur = wn->ref[nearest];
            cm = cmask[nearest];
            continue;
        }
        {
            bool closer = false;
            for (unsigned rm = cm & ~done; rm; rm &= rm - 1) {
                const uint32_t i = (uint32_t)__builtin_ctz(rm);
                const int r = simd_leaf(bvh, cur, &rs[i], &lr[i], rule, any, any, &best[i], &fnd[i], 0);
                if (r == LEAF_DONE) {
                    done |= 1u << i;
                } else if (r == LEAF_CLOSER) {
                    ctmax[i] = cull_hi(rs[i].tmax);
                        closer = true;
                }
            }
            if (any && done == act)
                break;
            if (closer) /* the packet's culling bound: the largest of its rays' */
                vtmax = hmax8(_mm256_blendv_ps(_mm256_set1_ps(-INFINITY), _mm256_loadu_ps(ctmax), act_lanes));
        }
    pop:
        for (;;) {
            if (sp == 0)
                goto end;
            sp--;
            /* The rays whose own bound the entry bound does not exceed. */
            const unsigned m = smask[sp] & ~done &
                               (unsigned)_mm256_movemask_ps(_mm256_cmp_ps(_mm256_set1_ps(st[sp]), _mm256_loadu_ps(ctmax), _CMP_LE_OQ));
            if (m) {
                cur = sref[sp];
                cm = m;
                break;
            }
        }
    }
end:;
    unsigned found = 0;
    for (uint32_t i = 0; i < 8; i++)
        found |= (unsigned)fnd[i] << i;
    return found;
}

/* The 8-ray entry: the rays that can share a packet with the first of them
 * that can join one (see packet_trace) go together, the others each on its
 * own, interleaved (simd_trace_ilv) where the SIMD kernel takes them. A
 * packet's interval bounds are as loose as its rays are spread, so a ray
 * joins one only within PACKET_MAX_SPREAD of the leader's unit direction and
 * PACKET_MAX_ORG_SPREAD of its origin (a camera's rays, or shadow rays from
 * neighbouring points towards a light); failing that, the rays within the
 * origin spread alone make a spread packet, whose rays test the boxes each
 * on its own (diffuse bounces; see "packets"). Closest hits (any == 0) into
 * hits[], or occlusion (any == 1, hits NULL); rs[] receives the preparation
 * of each ray that hits. slot[]: PH_WIDE slots for simd_trace_ilv. */
SIMD_INLINE unsigned simd_trace8(const ph_bvh *bvh, const ph_ray *rays, unsigned n, ph_fill_rule rule,
                                 const int any, ph_bvh_hit *hits, ph_rs_ray *rs, ilv_ray *slot)
{
    ph_bvh_hit tmp[8];
    ph_bvh_hit *out = any ? tmp : hits;
    rays8 r;
    prepare8(rays, n, &r);
    const __m256 inf = _mm256_set1_ps(INFINITY);
    const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    packet_rays pr;
    __m256 fine = lanes_of(r.valid & r.folded);
    for (int a = 0; a < 3; a++) {
        pr.org[a] = r.org[a];
        pr.inv_near[a] = r.inv_near[a];
        pr.inv_far[a] = r.inv_far[a];
        fine = _mm256_and_ps(fine, _mm256_and_ps(_mm256_cmp_ps(_mm256_and_ps(r.inv_near[a], abs_mask), inf, _CMP_LT_OQ),
                                                 _mm256_cmp_ps(_mm256_and_ps(r.inv_far[a], abs_mask), inf, _CMP_LT_OQ)));
    }
    const __m256 slack = _mm256_set1_ps(PH_BVH_CULL_SLACK);
    pr.ctmin = _mm256_sub_ps(r.tmin, _mm256_mul_ps(_mm256_and_ps(r.tmin, abs_mask), slack));
    pr.ctmax = _mm256_add_ps(r.tmax, _mm256_mul_ps(_mm256_and_ps(r.tmax, abs_mask), slack));
    fine = _mm256_and_ps(fine, _mm256_cmp_ps(pr.ctmin, _mm256_setzero_ps(), _CMP_GE_OQ));
    const unsigned fit = (unsigned)_mm256_movemask_ps(fine);
    unsigned mem = 0, near = 0, found = 0;
    if (fit & (fit - 1)) {
        const __m256i lead = _mm256_set1_epi32(__builtin_ctz(fit));
        /* The same entry rows (signs of inv_near) as the leader, a unit
         * direction and an origin within the spreads of its. */
        const float ext = fmaxf(fmaxf(bvh->root_hi[0] - bvh->root_lo[0], bvh->root_hi[1] - bvh->root_lo[1]),
                                bvh->root_hi[2] - bvh->root_lo[2]);
        const __m256 ospread = _mm256_set1_ps(PACKET_MAX_ORG_SPREAD * ext);
        __m256 d2 = _mm256_setzero_ps();
        for (int a = 0; a < 3; a++)
            d2 = _mm256_add_ps(d2, _mm256_mul_ps(r.dir[a], r.dir[a]));
        const __m256 rlen = _mm256_div_ps(_mm256_set1_ps(1.0f), _mm256_sqrt_ps(d2));
        const __m256 spread = _mm256_set1_ps(PACKET_MAX_SPREAD);
        __m256 join = _mm256_castsi256_ps(_mm256_set1_epi32(-1)), close = join;
        for (int a = 0; a < 3; a++) {
            const __m256 u = _mm256_mul_ps(r.dir[a], rlen);
            const __m256 du = _mm256_and_ps(_mm256_sub_ps(u, _mm256_permutevar8x32_ps(u, lead)), abs_mask);
            const __m256 sgn = _mm256_xor_ps(r.inv_near[a], _mm256_permutevar8x32_ps(r.inv_near[a], lead));
            join = _mm256_and_ps(join, _mm256_andnot_ps(sgn, _mm256_cmp_ps(du, spread, _CMP_LE_OQ)));
            const __m256 dorg = _mm256_and_ps(_mm256_sub_ps(r.org[a], _mm256_permutevar8x32_ps(r.org[a], lead)), abs_mask);
            close = _mm256_and_ps(close, _mm256_cmp_ps(dorg, ospread, _CMP_LE_OQ));
        }
        /* andnot of the sign bits: movemask reads the top bit only. */
        near = fit & (unsigned)_mm256_movemask_ps(close);
        mem = near & (unsigned)_mm256_movemask_ps(join);
    }
    rays8_lanes lanes;
    rays8_store(&r, &lanes);
    if (mem & (mem - 1)) {
        /* Lanes outside the packet take the leader's values. */
        const uint32_t li = (uint32_t)__builtin_ctz(mem);
        const __m256 in = lanes_of(mem);
        const __m256i lead = _mm256_set1_epi32((int)li);
        for (int a = 0; a < 3; a++) {
            pr.org[a] = _mm256_blendv_ps(_mm256_permutevar8x32_ps(pr.org[a], lead), pr.org[a], in);
            pr.inv_near[a] = _mm256_blendv_ps(_mm256_permutevar8x32_ps(pr.inv_near[a], lead), pr.inv_near[a], in);
            pr.inv_far[a] = _mm256_blendv_ps(_mm256_permutevar8x32_ps(pr.inv_far[a], lead), pr.inv_far[a], in);
        }
        pr.ctmin = _mm256_blendv_ps(_mm256_permutevar8x32_ps(pr.ctmin, lead), pr.ctmin, in);
        pr.ctmax = _mm256_blendv_ps(_mm256_permutevar8x32_ps(pr.ctmax, lead), pr.ctmax, in);
        for (unsigned m = mem; m; m &= m - 1)
            rays8_rs(&lanes, (uint32_t)__builtin_ctz(m), &rs[__builtin_ctz(m)]);
        found = packet_trace(bvh, rs, &pr, &lanes, mem, rule, any, 0, out);
    } else if (__builtin_popcount(near) >= PACKET_SPREAD_MIN && bvh->trace_bytes <= PACKET_SPREAD_MAX_BYTES) {
        /* Neighbouring origins, directions apart (diffuse bounces): a packet
         * whose rays test the boxes each on its own, on scenes whose nodes
         * and blocks are at most PACKET_SPREAD_MAX_BYTES. The packet shares
         * each node's loads and its stack among the rays that enter it, the
         * interleaved rays overlap their waits for memory: on the
         * benchmark's machine (32 MiB of last-level cache) the packet was
         * 8-16% faster than interleaving on scenes of 3-5 MB, as fast or
         * faster on one of 45 MB, and 5-9% slower on one of 180 MB
         * (docs/performance.md, twentieth pass). */
        mem = near;
        for (unsigned m = mem; m; m &= m - 1)
            rays8_rs(&lanes, (uint32_t)__builtin_ctz(m), &rs[__builtin_ctz(m)]);
        found = packet_trace(bvh, rs, &pr, &lanes, mem, rule, any, 1, out);
    } else {
        mem = 0;
    }
    /* The others each on its own: interleaved where the SIMD kernel takes
     * them, else through the scalar kernel. */
    trav_ray tr[8];
    unsigned ilv = 0;
    for (unsigned m = r.valid & ~mem; m; m &= m - 1) {
        const uint32_t i = (uint32_t)__builtin_ctz(m);
        rays8_rs(&lanes, i, &rs[i]);
        if (simd_takes(&rs[i], lanes.folded >> i & 1u)) {
            rays8_trav(&lanes, i, &tr[i]);
            ilv |= 1u << i;
            continue;
        }
        ph_bvh_ray br;
        rays8_br(&lanes, i, &br);
        ph_rs_ray ray = rs[i];
        if (ph__wide_trace_scalar(bvh, &ray, &br, rule, any, any ? NULL : &out[i], NULL))
            found |= 1u << i;
    }
    if (ilv & (ilv - 1)) {
        found |= simd_trace_ilv(bvh, rs, tr, ilv, rule, any, out, slot);
    } else if (ilv) {
        const uint32_t i = (uint32_t)__builtin_ctz(ilv);
        ph_rs_ray ray = rs[i];
        if (any ? simd_trace_core(bvh, &ray, &tr[i], rule, 1, NULL, NULL, 0, 0, 0)
                : simd_trace_core(bvh, &ray, &tr[i], rule, 0, &out[i], NULL, 0, 0, 0))
            found |= 1u << i;
    }
    return found;
}

unsigned PH_WIDE_SIMD_NAME8(const ph_bvh *bvh, const ph_ray *rays, unsigned n, ph_fill_rule rule, int any,
                            ph_bvh_hit *hits, ph_rs_ray *rs)
{
    /* The interleaved rays' slots, one array for both forms: 70 KiB of the
     * caller's stack (their traversal stacks), about 97 KiB with the
     * packet's and the single ray's (include/polyhit/scene.h). */
    ilv_ray slot[PH_WIDE];
    return any ? simd_trace8(bvh, rays, n, rule, 1, NULL, rs, slot) : simd_trace8(bvh, rays, n, rule, 0, hits, rs, slot);
}

/* ph__bvh_ray_prepare on up to 8 rays at once, by the kernels' own
 * preparation: returns the lanes it accepts, and fills rs[] and br[] for
 * them. For the tests. */
unsigned PH_WIDE_SIMD_PREPARE8(const ph_ray *rays, unsigned n, ph_rs_ray *rs, ph_bvh_ray *br)
{
    rays8 r;
    prepare8(rays, n, &r);
    rays8_lanes lanes;
    rays8_store(&r, &lanes);
    for (unsigned m = r.valid; m; m &= m - 1) {
        rays8_rs(&lanes, (uint32_t)__builtin_ctz(m), &rs[__builtin_ctz(m)]);
        rays8_br(&lanes, (uint32_t)__builtin_ctz(m), &br[__builtin_ctz(m)]);
    }
    return r.valid;
}
