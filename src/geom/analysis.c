/*
 * analysis.c - what a polygon looks like and what is wrong with it.
 *   - Normal and area: Newell's normal (Newell 1972; Sutherland, Sproull &
 *     Schumacker 1974), whose length is twice the area.
 *   - Plane: unit Newell normal through the centroid of the vertices, the
 *     definition of ph_plane_from_polygon; planarity error is the largest vertex
 *     distance from it.
 *   - Convexity: a closed polygon is convex iff all its turns have one sign and
 *     its turning number (total exterior angle / 2 pi) is 1; a pentagram turns
 *     one way but twice around.
 *   - Self-intersection: every pair of non-adjacent edges, tested with 2D
 *     orientation signs in the dominant-axis projection (Cormen, Leiserson,
 *     Rivest & Stein, "Introduction to Algorithms", section 33.1).
 *
 * Everything is computed in double from the float input. Differences of floats
 * and products of two such differences are exact in double for coordinates of
 * similar magnitude, so the orientation tests below have exact signs in the
 * cases that matter (vertices on a line, edges touching at a vertex).
 */
#include "geom/internal.h"

#include <math.h>

#define PH_TWO_PI 6.283185307179586476925286766559

/* ------------------------------------------------------------ small helpers */

static bool vec_equal(ph_vec3 a, ph_vec3 b)
{
    return a.x == b.x && a.y == b.y && a.z == b.z;
}

static void sub_d(ph_vec3 a, ph_vec3 b, double out[3])
{
    out[0] = (double)a.x - b.x;
    out[1] = (double)a.y - b.y;
    out[2] = (double)a.z - b.z;
}


/* Index of the next vertex after i (cyclically) whose position differs from
 * v[i]. The caller guarantees that one exists. */
static size_t next_distinct(const ph_vec3 *v, size_t n, size_t i)
{
    size_t j = (i + 1) % n;
    while (vec_equal(v[j], v[i]))
        j = (j + 1) % n;
    return j;
}

/* The first index s with v[s] != v[s-1] (cyclically): the start of a run of
 * equal vertices. Returns n when all vertices are equal. */
static size_t first_run_start(const ph_vec3 *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!vec_equal(v[i], v[(i + n - 1) % n]))
            return i;
    return n;
}

static double bbox_diagonal_d(const ph_vec3 *v, size_t n)
{
    double lo[3] = { v[0].x, v[0].y, v[0].z }, hi[3] = { v[0].x, v[0].y, v[0].z };
    for (size_t i = 1; i < n; i++) {
        const double p[3] = { v[i].x, v[i].y, v[i].z };
        for (int k = 0; k < 3; k++) {
            if (p[k] < lo[k]) lo[k] = p[k];
            if (p[k] > hi[k]) hi[k] = p[k];
        }
    }
    const double d[3] = { hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] };
    return sqrt(ph__dot_d(d, d));
}

/* The plane of ph_plane_from_polygon, from an already computed Newell normal:
 * unit normal and dist = <n, centroid of the vertices>. Also returns the unit
 * normal and dist in double, which the planarity test uses so that it measures
 * the polygon and not the rounding of the plane to float. */
static ph_plane plane_from_newell(const ph_vec3 *v, size_t n, const double normal[3],
                                  double unit[3], double *dist)
{
    const double len = sqrt(ph__dot_d(normal, normal));
    unit[0] = normal[0] / len;
    unit[1] = normal[1] / len;
    unit[2] = normal[2] / len;
    double c[3] = { 0.0, 0.0, 0.0 };
    for (size_t i = 0; i < n; i++) {
        c[0] += v[i].x;
        c[1] += v[i].y;
        c[2] += v[i].z;
    }
    c[0] /= (double)n;
    c[1] /= (double)n;
    c[2] /= (double)n;
    *dist = ph__dot_d(unit, c);
    ph_plane plane;
    plane.n = ph_vec3_make((float)unit[0], (float)unit[1], (float)unit[2]);
    plane.dist = (float)*dist;
    return plane;
}

/* Sign of the 2D orientation of (a, b, c): > 0 counter-clockwise. */
static double orient_2d(const double a[2], const double b[2], const double c[2])
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* c lies within the bounding box of segment ab (used once c is known to be on
 * the line through a and b). */
static bool in_segment_box(const double a[2], const double b[2], const double c[2])
{
    return fmin(a[0], b[0]) <= c[0] && c[0] <= fmax(a[0], b[0]) &&
           fmin(a[1], b[1]) <= c[1] && c[1] <= fmax(a[1], b[1]);
}

/* Closed segments ab and cd share at least one point. */
static bool segments_meet(const double a[2], const double b[2], const double c[2],
                          const double d[2])
{
    const double o1 = orient_2d(a, b, c), o2 = orient_2d(a, b, d);
    const double o3 = orient_2d(c, d, a), o4 = orient_2d(c, d, b);
    if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
        return true;
    return (o1 == 0 && in_segment_box(a, b, c)) || (o2 == 0 && in_segment_box(a, b, d)) ||
           (o3 == 0 && in_segment_box(c, d, a)) || (o4 == 0 && in_segment_box(c, d, b));
}

static void project_2d(ph_vec3 p, int axis, double out[2])
{
    const double c[3] = { p.x, p.y, p.z };
    out[0] = c[(axis + 1) % 3];
    out[1] = c[(axis + 2) % 3];
}

/* Looks for two non-adjacent edges that meet, edges being taken between
 * consecutive distinct vertices so that a repeated vertex is not mistaken for a
 * touching pair. Returns true and the lowest vertex index starting such an edge. */
static bool find_self_intersection(const ph_vec3 *v, size_t n, size_t start, int axis,
                                   size_t *where)
{
    size_t d[PH_SELF_INTERSECTION_MAX_N];
    size_t m = 0;
    size_t i = start;
    do {
        d[m++] = i;
        i = next_distinct(v, n, i);
    } while (i != start && m < PH_SELF_INTERSECTION_MAX_N);
    bool found = false;
    for (size_t k = 0; k + 2 < m; k++) {
        double a[2], b[2];
        project_2d(v[d[k]], axis, a);
        project_2d(v[d[k + 1]], axis, b);
        for (size_t l = k + 2; l < m; l++) {
            if (k == 0 && l == m - 1)
                continue; /* the closing edge is adjacent to the first */
            double c[2], e[2];
            project_2d(v[d[l]], axis, c);
            project_2d(v[d[(l + 1) % m]], axis, e);
            if (segments_meet(a, b, c, e)) {
                const size_t lo = d[k] < d[l] ? d[k] : d[l];
                if (!found || lo < *where)
                    *where = lo;
                found = true;
            }
        }
    }
    return found;
}

static void flag(ph_polygon_info *info, uint32_t defect, size_t vertex)
{
    if (info->defects & defect)
        return;
    info->defects |= defect;
    int k = 0;
    while ((1u << k) != defect)
        k++;
    info->defect_vertex[k] = vertex;
}

/* ---------------------------------------------------------------- analysis */

uint32_t ph_polygon_analyze(const ph_vec3 *v, size_t n, float planarity_tolerance,
                            ph_polygon_info *info)
{
    if (!info)
        return PH_DEFECT_TOO_FEW_VERTICES;
    const ph_polygon_info zero = { 0 };
    *info = zero;
    if (!v || n < 3) {
        flag(info, PH_DEFECT_TOO_FEW_VERTICES, 0);
        for (size_t i = 0; v && i < n; i++)
            if (!ph__vec3_ok(v[i])) {
                flag(info, PH_DEFECT_NONFINITE, i);
                break;
            }
        return info->defects;
    }
    for (size_t i = 0; i < n; i++)
        if (!ph__vec3_ok(v[i])) {
            flag(info, PH_DEFECT_NONFINITE, i);
            info->area = NAN;
            info->diagonal = NAN;
            info->planarity_error = NAN;
            return info->defects;
        }

    const double tol = planarity_tolerance > 0.0f ? (double)planarity_tolerance
                                                  : (double)PH_PLANARITY_TOLERANCE;
    const double diagonal = bbox_diagonal_d(v, n);
    double normal[3];
    ph__newell_normal_d(v, n, normal);
    info->diagonal = (float)diagonal;
    info->area = (float)(0.5 * sqrt(ph__dot_d(normal, normal)));
    if (ph__area_is_negligible(normal, diagonal))
        flag(info, PH_DEFECT_ZERO_AREA, 0);

    for (size_t i = 0; i < n; i++)
        if (vec_equal(v[i], v[(i + 1) % n])) {
            flag(info, PH_DEFECT_REPEATED_VERTEX, i);
            break;
        }

    const bool rejected = (info->defects & PH_DEFECTS_REJECTED) != 0;
    double unit[3] = { 0.0, 0.0, 0.0 }, dist = 0.0;
    if (!rejected)
        info->plane = plane_from_newell(v, n, normal, unit, &dist);
    info->normal = info->plane.n;

    /* Turns at each run of equal vertices, between the neighbouring distinct
     * vertices: collinearity (any normal) and, given a normal, the convexity
     * conditions. */
    const size_t start = first_run_start(v, n);
    bool all_left = !rejected;
    double turning = 0.0;
    size_t collinear_at = n;
    if (start < n) {
        size_t a = (start + n - 1) % n, b = start;
        const double tol2 = (double)PH_COLLINEAR_TOLERANCE * (double)PH_COLLINEAR_TOLERANCE;
        do {
            const size_t c = next_distinct(v, n, b);
            double e1[3], e2[3], x[3];
            sub_d(v[b], v[a], e1);
            sub_d(v[c], v[b], e2);
            ph__cross_d(e1, e2, x);
            const double along = ph__dot_d(e1, e2);
            const bool collinear = ph__dot_d(x, x) <= tol2 * ph__dot_d(e1, e1) * ph__dot_d(e2, e2);
            if (collinear && b < collinear_at)
                collinear_at = b;
            if (!rejected) {
                const double up = ph__dot_d(x, unit);
                if (collinear ? !(along > 0.0) : !(up > 0.0))
                    all_left = false; /* a reversal, or a turn against the normal */
                if (!collinear)
                    turning += atan2(up, along);
            }
            a = b;
            b = c;
        } while (b != start);
    } else {
        all_left = false;
    }
    if (collinear_at < n)
        flag(info, PH_DEFECT_COLLINEAR, collinear_at);

    if (rejected)
        return info->defects;

    double worst = 0.0;
    size_t worst_at = n;
    for (size_t i = 0; i < n; i++) {
        const double p[3] = { v[i].x, v[i].y, v[i].z };
        const double dev = fabs(ph__dot_d(unit, p) - dist);
        if (dev > worst)
            worst = dev;
        if (dev > tol * diagonal && worst_at == n)
            worst_at = i;
    }
    info->planarity_error = (float)worst;
    if (worst_at < n)
        flag(info, PH_DEFECT_NONPLANAR, worst_at);

    size_t crossing_at = 0;
    if (n <= PH_SELF_INTERSECTION_MAX_N && start < n &&
        find_self_intersection(v, n, start, ph_dominant_axis(info->normal), &crossing_at))
        flag(info, PH_DEFECT_SELF_INTERSECTING, crossing_at);

    /* Turning once around: the sum of exterior angles is 2 pi for a convex
     * polygon and 2 pi k for a star that winds k times (a pentagram: 4 pi). */
    info->convex = all_left && fabs(turning - PH_TWO_PI) < 0.5 * PH_TWO_PI &&
                   !(info->defects & PH_DEFECT_SELF_INTERSECTING);
    return info->defects;
}

ph_orientation ph_polygon_orientation(const ph_vec3 *v, size_t n, ph_vec3 view_dir)
{
    if (!v || n < 3 || !ph_vec3_is_finite(view_dir))
        return PH_ORIENTATION_DEGENERATE;
    for (size_t i = 0; i < n; i++)
        if (!ph_vec3_is_finite(v[i]))
            return PH_ORIENTATION_DEGENERATE;
    double normal[3];
    ph__newell_normal_d(v, n, normal);
    if (ph__area_is_negligible(normal, bbox_diagonal_d(v, n)))
        return PH_ORIENTATION_DEGENERATE;
    const double d[3] = { view_dir.x, view_dir.y, view_dir.z };
    const double s = ph__dot_d(normal, d);
    if (s < 0.0)
        return PH_ORIENTATION_CCW;
    if (s > 0.0)
        return PH_ORIENTATION_CW;
    return PH_ORIENTATION_DEGENERATE;
}

float ph_polygon_area(const ph_vec3 *v, size_t n)
{
    if (!v || n < 3)
        return 0.0f;
    for (size_t i = 0; i < n; i++)
        if (!ph_vec3_is_finite(v[i]))
            return NAN;
    double normal[3];
    ph__newell_normal_d(v, n, normal);
    return (float)(0.5 * sqrt(ph__dot_d(normal, normal)));
}

const char *ph_defect_name(uint32_t defect)
{
    switch (defect) {
    case PH_DEFECT_TOO_FEW_VERTICES: return "too few vertices";
    case PH_DEFECT_NONFINITE: return "non-finite coordinate";
    case PH_DEFECT_ZERO_AREA: return "zero area";
    case PH_DEFECT_REPEATED_VERTEX: return "repeated vertex";
    case PH_DEFECT_COLLINEAR: return "collinear vertices";
    case PH_DEFECT_NONPLANAR: return "non-planar";
    case PH_DEFECT_SELF_INTERSECTING: return "self-intersecting";
    default: break;
    }
    return "unknown defect";
}
