/*
 * bvh_split.c - split references for PH_BUILD_QUALITY_HIGH: a face whose box
 * is large is entered into the build several times, each reference with the
 * box of the part of the face in one half (quarter, eighth) of its box, so
 * that the tree can separate a large or long diagonal face from its
 * neighbours instead of enclosing all of them in its box. This is the early
 * split clipping of Ernst & Greiner, "Early Split Clipping for Bounding Volume
 * Hierarchies" (IEEE Symposium on Interactive Ray Tracing, 2007), with the
 * clipping of Sutherland & Hodgman, "Reentrant Polygon Clipping" (CACM 17(1),
 * 1974); the reference boxes are then built over as any primitives are.
 *
 * Faces of more than PH_BVH_SPLIT_MAX_DEGREE corners and slivers (see
 * shape_of) are not split. A face's pieces split its box at the midpoint
 * of the longest axis of the part's box, down to PH_BVH_SPLIT_DEPTH levels,
 * while the part's box has more
 * half area than a threshold: the smallest of mean * 2^k (mean: of all faces'
 * boxes, k >= PH_BVH_SPLIT_MIN_SHIFT) whose extra references stay within
 * PH_BVH_SPLIT_BUDGET of the face count. Each part's box is conservative: the
 * face's fan triangles (the surface its hits lie on) are clipped in double
 * against the region widened by a margin far above the clipping's rounding,
 * the box of what is left widened by that margin, rounded outwards to float
 * and cut to the region, and then widened by the face's shape for the leaf
 * test's own rounding (widen_pieces). A region the face misses
 * even so gets no reference. So every point of a face lies in the box of at
 * least one of its references; the queries that list every hit report a face
 * once, from the first of its references whose box the ray enters (bvh_wide.c,
 * ph__bvh_visit), while closest and any hit need no such rule: every
 * reference of a face gives the same answer.
 */
#include "accel/bvh.h"

#include "core/internal.h"

#include <math.h>
#include <string.h>
#include <stdlib.h>
#include <stdio.h>

#if defined(PH_HAVE_OPENMP)
#  define PH_OMP(x) _Pragma(#x)
#else
#  define PH_OMP(x)
#endif

#define PH_BVH_SPLIT_DEPTH 3         /* a face becomes at most 2^3 references */
#define PH_BVH_SPLIT_BUDGET 0.5      /* extra references, relative to the faces */
#define PH_BVH_SPLIT_MIN_SHIFT (-2)  /* parts are split above mean * 2^k of half area, the least */
#define PH_BVH_SPLIT_MAX_SHIFT 40    /* such k within the budget (mean: of the faces' boxes) */
#define PH_BVH_SPLIT_MAX_DEGREE 32   /* larger faces are not split */
#define PH_BVH_SPLIT_MARGIN 0x1p-40  /* clipping margin, relative to the face's largest |coordinate| */
#define PH_BVH_SPLIT_MIN_SHAPE 0x1p-8 /* slivers are not split (shape_of) */
#define PH_BVH_SPLIT_PIECES (1u << PH_BVH_SPLIT_DEPTH)

typedef struct split_box {
    float lo[3], hi[3];
} split_box;

/* Which parts of faces are split: those whose box has more than amin of
 * half area. */
typedef struct split_rule {
    double amin;
} split_rule;

static double half_area(const split_box *b)
{
    const double dx = (double)b->hi[0] - b->lo[0], dy = (double)b->hi[1] - b->lo[1], dz = (double)b->hi[2] - b->lo[2];
    return dx * dy + dy * dz + dz * dx;
}

static void face_box(const ph_bvh_source *s, split_box *b)
{
    for (int k = 0; k < 3; k++) {
        b->lo[k] = INFINITY;
        b->hi[k] = -INFINITY;
    }
    for (uint32_t j = 0; j < s->degree; j++) {
        const float *p = s->pos + 3 * (size_t)s->idx[j];
        for (int k = 0; k < 3; k++) {
            b->lo[k] = p[k] < b->lo[k] ? p[k] : b->lo[k];
            b->hi[k] = p[k] > b->hi[k] ? p[k] : b->hi[k];
        }
    }
}

/* Triangle tri (3 corners, double) clipped to region r widened by eps:
 * the box of what is left grown into lo/hi (double); false when nothing is
 * left. Every corner of the result lies within rounding of the triangle,
 * whose plane the clipping keeps (a triangle is planar). */
static bool clip_triangle(const double tri[3][3], const split_box *r, double eps, double lo[3], double hi[3])
{
    double poly[2][9][3]; /* a triangle clipped by 6 planes has at most 9 corners */
    memcpy(poly[0], tri, 3 * sizeof poly[0][0]);
    uint32_t n = 3;
    int cur = 0;
    for (int k = 0; k < 3; k++)
        for (int side = 0; side < 2; side++) {
            /* Keep x[k] >= lo - eps (side 0) or x[k] <= hi + eps (side 1). */
            const double plane = side ? (double)r->hi[k] + eps : (double)r->lo[k] - eps;
            const double (*in)[3] = (const double (*)[3])poly[cur];
            double (*o)[3] = poly[1 - cur];
            uint32_t m = 0;
            for (uint32_t j = 0; j < n; j++) {
                const double *a = in[j], *b = in[(j + 1) % n];
                const double da = side ? plane - a[k] : a[k] - plane, db = side ? plane - b[k] : b[k] - plane;
                if (da >= 0.0)
                    memcpy(o[m++], a, sizeof o[0]);
                if ((da >= 0.0) != (db >= 0.0)) {
                    /* The edge crosses the plane: its point there. */
                    const double f = da / (da - db);
                    for (int c = 0; c < 3; c++)
                        o[m][c] = a[c] + f * (b[c] - a[c]);
                    o[m][k] = plane;
                    m++;
                }
            }
            if (m == 0)
                return false;
            n = m;
            cur = 1 - cur;
        }
    for (uint32_t j = 0; j < n; j++)
        for (int k = 0; k < 3; k++) {
            lo[k] = poly[cur][j][k] < lo[k] ? poly[cur][j][k] : lo[k];
            hi[k] = poly[cur][j][k] > hi[k] ? poly[cur][j][k] : hi[k];
        }
    return true;
}

/* The conservative box of the part of face s in region r, into *out; false
 * when the face misses the region (widened by the margin). The surface that
 * the queries hit is the face's fan triangulation (a polygon's hit lies on
 * one of its fan triangles (0, k+1, k+2), geom/ray_space.h), so the fan
 * triangles are clipped, not the outline: a non-planar face's fan reaches
 * where its outline does not. */
static bool clip_face(const ph_bvh_source *s, const split_box *r, split_box *out)
{
    double v[PH_BVH_SPLIT_MAX_DEGREE][3];
    double scale = 0.0;
    for (uint32_t j = 0; j < s->degree; j++) {
        const float *p = s->pos + 3 * (size_t)s->idx[j];
        for (int k = 0; k < 3; k++) {
            v[j][k] = p[k];
            scale = fabs((double)p[k]) > scale ? fabs((double)p[k]) : scale;
        }
    }
    const double eps = scale * PH_BVH_SPLIT_MARGIN + 0x1p-126;
    double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    bool any = false;
    for (uint32_t k = 0; k + 2 < s->degree; k++) {
        const double tri[3][3] = { { v[0][0], v[0][1], v[0][2] },
                                   { v[k + 1][0], v[k + 1][1], v[k + 1][2] },
                                   { v[k + 2][0], v[k + 2][1], v[k + 2][2] } };
        any = clip_triangle(tri, r, eps, lo, hi) || any;
    }
    if (!any)
        return false;
    for (int k = 0; k < 3; k++) {
        /* Widened, then rounded outwards (a conversion rounds to nearest). */
        float fl = (float)(lo[k] - eps), fh = (float)(hi[k] + eps);
        if ((double)fl > lo[k] - eps)
            fl = nextafterf(fl, -INFINITY);
        if ((double)fh < hi[k] + eps)
            fh = nextafterf(fh, INFINITY);
        out->lo[k] = fl > r->lo[k] ? fl : r->lo[k];
        out->hi[k] = fh < r->hi[k] ? fh : r->hi[k];
        if (!(out->lo[k] <= out->hi[k]))
            return false;
    }
    return true;
}

/* Whether a part of a face (box b) is split. */
static bool worth_splitting(const split_box *b, const split_rule *rule)
{
    return half_area(b) > rule->amin;
}

/* The pieces of face s (box b of its part in region r, at depth `depth`)
 * into out[*n ..] when out is not NULL; counts them into *n. */
static void pieces_of(const ph_bvh_source *s, const split_box *r, const split_box *b, uint32_t depth,
                      const split_rule *rule, split_box *out, uint32_t *n)
{
    int a = 0;
    for (int k = 1; k < 3; k++)
        if ((double)b->hi[k] - b->lo[k] > (double)b->hi[a] - b->lo[a])
            a = k;
    const float mid = b->lo[a] + 0.5f * (b->hi[a] - b->lo[a]);
    if (depth == PH_BVH_SPLIT_DEPTH || !worth_splitting(b, rule) || !(mid > b->lo[a] && mid < b->hi[a])) {
        if (out)
            out[*n] = *b;
        (*n)++;
        return;
    }
    for (int side = 0; side < 2; side++) {
        split_box sr = *r, sb;
        if (side)
            sr.lo[a] = mid;
        else
            sr.hi[a] = mid;
        if (clip_face(s, &sr, &sb))
            pieces_of(s, &sr, &sb, depth + 1, rule, out, n);
    }
}

/* The worst shape of face s's fan triangles: twice the area over the longest
 * edge squared (0 for a degenerate one). The leaf test may accept a ray that
 * misses a face by a few ulps of the coordinates, which the boxes' padding
 * covers; off a sliver (a triangle thin against its length) the accepted
 * point, and its t, can be far more off than that, by rounding in the
 * sliver's edge functions. A face's own box has held such a point where the
 * box of one of its parts would not (a fuzzed sliver 10^9 long, whose point
 * was 16,000 off the part), so slivers are not split, and the parts of the
 * others are widened by their shape (widen_pieces). */
static double shape_of(const ph_bvh_source *s)
{
    double worst = INFINITY;
    const float *p0 = s->pos + 3 * (size_t)s->idx[0];
    for (uint32_t k = 0; k + 2 < s->degree; k++) {
        const float *p1 = s->pos + 3 * (size_t)s->idx[k + 1], *p2 = s->pos + 3 * (size_t)s->idx[k + 2];
        double e[3][3];
        for (int a = 0; a < 3; a++) {
            e[0][a] = (double)p1[a] - p0[a];
            e[1][a] = (double)p2[a] - p1[a];
            e[2][a] = (double)p0[a] - p2[a];
        }
        const double cx = e[0][1] * e[2][2] - e[0][2] * e[2][1], cy = e[0][2] * e[2][0] - e[0][0] * e[2][2],
                     cz = e[0][0] * e[2][1] - e[0][1] * e[2][0];
        double longest = 0.0;
        for (int i = 0; i < 3; i++) {
            const double l = e[i][0] * e[i][0] + e[i][1] * e[i][1] + e[i][2] * e[i][2];
            longest = l > longest ? l : longest;
        }
        const double r = sqrt(cx * cx + cy * cy + cz * cz) / longest;
        worst = r < worst ? r : worst; /* a NaN (a zero edge) is no better than 0 */
        if (!(r >= 0.0))
            worst = 0.0;
    }
    return worst;
}

/* Face s's shape (shape_of) when it may be split at all, else 0: it may when
 * its degree is small enough and no fan triangle is a sliver (shape at least
 * PH_BVH_SPLIT_MIN_SHAPE). */
static double split_shape(const ph_bvh_source *s)
{
    if (s->degree > PH_BVH_SPLIT_MAX_DEGREE)
        return 0.0;
    const double shape = shape_of(s);
    return shape >= PH_BVH_SPLIT_MIN_SHAPE ? shape : 0.0;
}

/* x - w rounded down (sign -1) or x + w rounded up (sign +1), to float. */
static float widened(double x, double w, int sign)
{
    const double y = x + sign * w;
    float f = (float)y;
    if (sign < 0 && (double)f > y)
        f = nextafterf(f, -INFINITY);
    if (sign > 0 && (double)f < y)
        f = nextafterf(f, INFINITY);
    return f;
}

/* Widens the pieces b[0..n) of face s (box fb, shape `shape`) by 2^-20 of
 * its largest |coordinate| over its fan triangles' worst shape: the leaf test's error off
 * a thin face grows with its thinness, the boxes' own padding (a few ulps of
 * the coordinates) covers a well-shaped one. No piece grows past the face's
 * own box padded by 2^-20 of that coordinate, so the tree over the pieces
 * reaches no point that the tree over the faces does not. */
static void widen_pieces(const ph_bvh_source *s, double shape, const split_box *fb, split_box *b, uint32_t n)
{
    double scale = 0.0;
    for (uint32_t j = 0; j < s->degree; j++)
        for (int k = 0; k < 3; k++) {
            const double c = fabs((double)s->pos[3 * (size_t)s->idx[j] + k]);
            scale = c > scale ? c : scale;
        }
    const double pad = scale * PH_BVH_BOX_PAD_REL, w = pad / shape;
    for (int k = 0; k < 3; k++) {
        const float cap_lo = widened(fb->lo[k], pad, -1), cap_hi = widened(fb->hi[k], pad, 1);
        for (uint32_t i = 0; i < n; i++) {
            const float lo = widened(b[i].lo[k], w, -1), hi = widened(b[i].hi[k], w, 1);
            b[i].lo[k] = lo > cap_lo ? lo : cap_lo;
            b[i].hi[k] = hi < cap_hi ? hi : cap_hi;
        }
    }
}

/* The references of face s under `rule`: 1 when it is not split. */
static uint32_t face_pieces(const ph_bvh_source *s, const split_rule *rule, split_box *out)
{
    split_box b;
    face_box(s, &b);
    uint32_t n = 0;
    const double shape = half_area(&b) > rule->amin ? split_shape(s) : 0.0;
    if (shape > 0.0)
        pieces_of(s, &b, &b, 0, rule, out, &n);
    if (n <= 1) { /* not split, or one part left: the face's own box */
        if (out)
            out[0] = b;
        n = 1;
    } else if (out) {
        widen_pieces(s, shape, &b, out, n);
    }
    return n;
}

/* At least as many extra references as `rule` makes (the parts' boxes
 * halved without clipping, which only shrinks them), found quickly. */
static size_t extra_bound(const ph_bvh_source *src, size_t n, const split_rule *rule)
{
    size_t extra = 0;
    for (size_t i = 0; i < n; i++) {
        split_box b;
        face_box(&src[i], &b);
        if (!(half_area(&b) > rule->amin) || !(split_shape(&src[i]) > 0.0))
            continue;
        uint32_t depth = 0;
        while (depth < PH_BVH_SPLIT_DEPTH && worth_splitting(&b, rule)) {
            int a = 0;
            for (int k = 1; k < 3; k++)
                if ((double)b.hi[k] - b.lo[k] > (double)b.hi[a] - b.lo[a])
                    a = k;
            b.hi[a] = b.lo[a] + 0.5f * (b.hi[a] - b.lo[a]);
            depth++;
        }
        extra += ((size_t)1 << depth) - 1;
    }
    return extra;
}

void ph__bvh_refs_free(ph_bvh_refs *r, const ph_allocator *a)
{
    ph__region_free(a, &r->src_region);
    ph__region_free(a, &r->box_region);
    ph__region_free(a, &r->face_first_region);
    memset(r, 0, sizeof *r);
}

ph_status ph__bvh_split_refs(const ph_bvh_source *src, size_t n, int threads, const ph_allocator *a,
                             ph_bvh_refs *out, ph_error *err)
{
    memset(out, 0, sizeof *out);
    if (n == 0)
        return PH_OK;
    double sum = 0.0;
    for (size_t i = 0; i < n; i++) {
        split_box b;
        face_box(&src[i], &b);
        sum += half_area(&b);
    }
    const double mean = sum / (double)n;
    if (!(mean > 0.0) || !isfinite(mean))
        return PH_OK;
    /* The smallest threshold mean * 2^k within the budget. */
    const size_t budget = (size_t)(PH_BVH_SPLIT_BUDGET * (double)n);
    split_rule rule = { INFINITY };
    for (int k = PH_BVH_SPLIT_MIN_SHIFT; k <= PH_BVH_SPLIT_MAX_SHIFT; k++) {
        const split_rule rk = { ldexp(mean, k) };
        if (extra_bound(src, n, &rk) <= budget) {
            rule = rk;
            break;
        }
    }
    if (!isfinite(rule.amin))
        return PH_OK;
    /* Regions, as the build's other temporaries (bvh.c). */
    ph_region first_r;
    uint32_t *first = ph__region_alloc(a, n, sizeof *first, PH_WIDE_ALIGN, &first_r);
    if (!first)
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory splitting %zu faces", n);
    /* Each face's references, counted (in parallel), then each face's first
     * by a prefix sum in the faces' order. */
    const ptrdiff_t np = (ptrdiff_t)n;
    (void)threads;
    PH_OMP(omp parallel for schedule(dynamic, 4096) num_threads(threads) if(threads > 1 && n >= 65536) \
           default(none) shared(src, np, rule, first))
    for (ptrdiff_t i = 0; i < np; i++)
        first[i] = face_pieces(&src[i], &rule, NULL);
    size_t extra = 0;
    for (size_t i = 0; i < n; i++)
        extra += first[i] - 1;
    if (extra == 0 || n + extra > UINT32_MAX / 2) {
        ph__region_free(a, &first_r);
        return PH_OK; /* nothing split, or beyond the build's limits: the faces alone */
    }
    const size_t count = n + extra;
    out->src = ph__region_alloc(a, count, sizeof *out->src, PH_WIDE_ALIGN, &out->src_region);
    out->box = ph__region_alloc(a, count, sizeof *out->box, PH_WIDE_ALIGN, &out->box_region);
    out->face_first = ph__region_alloc(a, count, sizeof *out->face_first, PH_WIDE_ALIGN, &out->face_first_region);
    out->count = count;
    if (!out->src || !out->box || !out->face_first) {
        ph__region_free(a, &first_r);
        ph__bvh_refs_free(out, a);
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory splitting %zu faces into %zu references",
                             n, count);
    }
    uint32_t acc = 0;
    for (size_t i = 0; i < n; i++) {
        const uint32_t c = first[i];
        first[i] = acc;
        acc += c;
    }
    PH_OMP(omp parallel for schedule(dynamic, 4096) num_threads(threads) if(threads > 1 && n >= 65536) \
           default(none) shared(src, np, rule, first, out))
    for (ptrdiff_t i = 0; i < np; i++) {
        split_box b[PH_BVH_SPLIT_PIECES];
        const uint32_t c = face_pieces(&src[i], &rule, b), f = first[i];
        for (uint32_t j = 0; j < c; j++) {
            out->src[f + j] = src[i];
            memcpy(out->box[f + j], b[j].lo, sizeof b[j].lo);
            memcpy(out->box[f + j] + 3, b[j].hi, sizeof b[j].hi);
            out->face_first[f + j] = c > 1 ? f : UINT32_MAX;
        }
    }
    ph__region_free(a, &first_r);
    return PH_OK;
}
