/*
 * inside.c - step 3 of the lecture (COMP0027 "Polygon Intersection",
 * "Is This Point Inside the Polygon?"): the half-space test for convex
 * polygons (corrected, and the slide's pseudocode with its bug), the infinite
 * ray (crossing, even-odd) test and the winding number (nonzero rule) in 2D
 * after dropping the dominant axis of the normal, and the barycentric test by
 * the lecture's signed areas D(ABC) = 1/2 det [[Ax Bx Cx] [Ay By Cy] [1 1 1]].
 *
 * The winding number follows Hormann & Agathos, "The point in polygon problem
 * for arbitrary polygons", Computational Geometry 20(3), 2001: no angles, only
 * signed crossings of the ray from p along +x, each decided by the sign of a
 * 2D determinant. The crossing test counts the same crossings without their
 * signs, so it is always the parity of the winding number.
 *
 * Boundary behaviour, which the tests pin down:
 *   - crossing and winding use a half-open rule on y and a strict sign rule on
 *     the determinant, both evaluated from the edge's endpoints in a fixed
 *     order (lower endpoint first), so the two faces sharing an edge, which
 *     traverse it in opposite directions, compute bit-identical values. A point
 *     exactly on a shared edge, or on a vertex shared by a fan, is therefore
 *     inside exactly one of the faces (when the faces project to the same 2D
 *     plane, as faces with the same normal do).
 *   - half-space and barycentric are closed (>= 0): a point exactly on an edge
 *     is inside every face that has the edge.
 */
#include "geom/internal.h"

#include <math.h>

/* Coordinate k (0, 1, 2) of v. */
static float ph__vec3_at(ph_vec3 v, int k)
{
    return k == 0 ? v.x : (k == 1 ? v.y : v.z);
}

int ph_dominant_axis(ph_vec3 n)
{
    const float a[3] = { fabsf(n.x), fabsf(n.y), fabsf(n.z) };
    int axis = 0;
    if (a[1] > a[axis]) axis = 1;
    if (a[2] > a[axis]) axis = 2;
    return axis;
}

/* The lecture turns step 3 into a 2D problem. Dropping the axis along which n
 * is largest keeps the projected area as large as possible (at least
 * |n| / sqrt(3)); the cyclic order (axis+1, axis+2) makes (e1, e2, n) a
 * right-handed frame when n[axis] > 0, and the swap keeps it so when
 * n[axis] < 0. */
ph_vec2 ph_project_drop_axis(ph_vec3 p, ph_vec3 n)
{
    const int axis = ph_dominant_axis(n);
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    if (ph__vec3_at(n, axis) < 0.0f) {
        const int tmp = i;
        i = j;
        j = tmp;
    }
    ph_vec2 r = { ph__vec3_at(p, i), ph__vec3_at(p, j) };
    return r;
}

/* Twice the lecture's signed area, det [[Ax Bx Cx] [Ay By Cy] [1 1 1]], after
 * subtracting column A from the other two (which leaves the determinant
 * unchanged): (Bx-Ax)(Cy-Ay) - (By-Ay)(Cx-Ax). In double the differences of
 * floats (of comparable magnitude) and their products are exact, so the one
 * final rounding cannot change the sign. */
static double ph__det2_d(ph_vec2 a, ph_vec2 b, ph_vec2 c)
{
    const double bx = (double)b.x - a.x, by = (double)b.y - a.y;
    const double cx = (double)c.x - a.x, cy = (double)c.y - a.y;
    return bx * cy - by * cx;
}

/* Lecture, "Signed area": D(ABC) = 1/2 det [[Ax Bx Cx] [Ay By Cy] [1 1 1]]. */
float ph_signed_area_2d(ph_vec2 a, ph_vec2 b, ph_vec2 c)
{
    return (float)(0.5 * ph__det2_d(a, b, c));
}

/* Lecture, "Half-Space Test (Convex)", corrected: the inner half-space of edge
 * v[i] -> v[i+1] of a polygon counter-clockwise about n is bounded by the line
 * through v[i] with normal h = cross(n, v[i+1] - v[i]), which points inwards;
 * p is inside iff <h, p - v[i]> >= 0 for every edge. In double, so that a
 * point exactly on an axis-aligned or diagonal edge gives exactly zero. */
bool ph_inside_half_space(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p)
{
    if (!v || n < 3)
        return false;
    const double nx = normal.x, ny = normal.y, nz = normal.z;
    for (size_t i = 0; i < n; i++) {
        const ph_vec3 a = v[i], b = v[i + 1 == n ? 0 : i + 1];
        const double ex = (double)b.x - a.x, ey = (double)b.y - a.y, ez = (double)b.z - a.z;
        const double hx = ny * ez - nz * ey, hy = nz * ex - nx * ez, hz = nx * ey - ny * ex;
        const double s = hx * ((double)p.x - a.x) + hy * ((double)p.y - a.y) +
                         hz * ((double)p.z - a.z);
        if (!(s >= 0.0)) /* also rejects NaN */
            return false;
    }
    return true;
}

/* The slide "Polygon Intersection, pseudocode", transcribed faithfully to
 * demonstrate its bug; never use it to decide anything.
 *
 *     vec3 halfSpaceNormal = cross(normal, edge);   // computed, never used
 *     float d  = dot(poly.positions[i], edge);
 *     float d2 = dot(hitInfo, edge);
 *     if (d < d2) return emptyHitInfo();
 *
 * It keeps p only if <p - v[i], e_i> <= 0 for every edge e_i = v[i+1] - v[i].
 * But for any closed polygon and any p,
 *     sum_i <p - v[i], e_i> = <p, sum_i e_i> - sum_i <v[i], v[i+1] - v[i]>
 *                           = 0 + 1/2 sum_i |e_i|^2 > 0,
 * so some term is positive and every point is rejected, inside or not. With
 * halfSpaceNormal in place of edge (and >= 0 for inside) it is the corrected
 * test above. */
bool ph_inside_half_space_lecture(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p)
{
    if (!v || n < 3)
        return false;
    for (size_t i = 0; i < n; i++) {
        const ph_vec3 edge = ph_vec3_sub(v[i + 1 == n ? 0 : i + 1], v[i]);
        const ph_vec3 half_space_normal = ph_vec3_cross(normal, edge);
        (void)half_space_normal; /* the slide computes it and then dots with edge */
        const float d = ph_vec3_dot(v[i], edge);
        const float d2 = ph_vec3_dot(p, edge);
        if (d < d2)
            return false;
        /* Not on the slide: NaN compares false above, and would pass. */
        if (isnan(d) || isnan(d2))
            return false;
    }
    return true;
}

/* Signed crossings of the ray from p along +x with the projected polygon
 * (Hormann & Agathos 2001, Algorithm 3 without its boundary cases):
 *   - an edge takes part iff min(ay, by) <= py < max(ay, by), the half-open
 *     rule that gives a vertex on the ray to the edges above it;
 *   - it crosses the ray right of p iff p is strictly left of the edge taken
 *     upwards, s = det(lo, hi, p) > 0, where lo is the endpoint with the
 *     smaller y (the first one when the rule admits it);
 *   - the crossing counts +1 for an upward edge and -1 for a downward one.
 * Evaluating s from (lo, hi) rather than (a, b) makes the reversed edge of a
 * neighbouring face produce the same bits. *crossings receives the unsigned
 * count; the return value is the winding number. */
static int ph__signed_crossings(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p,
                                int *crossings)
{
    int winding = 0, count = 0;
    if (v && n >= 3) {
        const ph_vec2 q = ph_project_drop_axis(p, normal);
        ph_vec2 a = ph_project_drop_axis(v[n - 1], normal);
        for (size_t i = 0; i < n; i++) {
            const ph_vec2 b = ph_project_drop_axis(v[i], normal);
            const bool up = a.y <= q.y && q.y < b.y;
            const bool down = b.y <= q.y && q.y < a.y;
            if (up || down) {
                const double s = up ? ph__det2_d(a, b, q) : ph__det2_d(b, a, q);
                if (s > 0.0) {
                    count++;
                    winding += up ? 1 : -1;
                }
            }
            a = b;
        }
    }
    if (crossings)
        *crossings = count;
    return winding;
}

/* Lecture, "Infinite ray test (done in 2D)": odd number of crossings. */
bool ph_inside_crossing(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p)
{
    int count = 0;
    (void)ph__signed_crossings(v, n, normal, p, &count);
    return (count & 1) != 0;
}

/* Lecture, "Winding number": how often the polygon turns around p, without
 * trigonometry (Hormann & Agathos 2001). */
int ph_winding_number(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p)
{
    return ph__signed_crossings(v, n, normal, p, NULL);
}

bool ph_inside_winding(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p)
{
    return ph_winding_number(v, n, normal, p) != 0;
}

/* Lecture, "Barycenters, Computation": a1 = D(PBC)/D(ABC), a2 = D(APC)/D(ABC),
 * a3 = D(ABP)/D(ABC), inside iff 0 <= a_i <= 1 for all i. The areas are taken
 * in the dominant-axis projection of the triangle's Newell normal (the factor
 * 1/2 cancels in the ratios) and divided in double. */
bool ph_inside_barycentric(ph_vec3 a, ph_vec3 b, ph_vec3 c, ph_vec3 p, float w[3])
{
    const ph_vec3 tri[3] = { a, b, c };
    double nn[3];
    ph__newell_normal_d(tri, 3, nn);
    /* Scaled before rounding to float so that a tiny but valid triangle does
     * not lose its normal to underflow. */
    const double len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    double w0 = NAN, w1 = NAN, w2 = NAN;
    if (len > 0.0 && isfinite(len)) {
        const ph_vec3 normal = ph_vec3_make((float)(nn[0] / len), (float)(nn[1] / len),
                                            (float)(nn[2] / len));
        const ph_vec2 A = ph_project_drop_axis(a, normal), B = ph_project_drop_axis(b, normal);
        const ph_vec2 C = ph_project_drop_axis(c, normal), P = ph_project_drop_axis(p, normal);
        const double abc = ph__det2_d(A, B, C);
        if (abc != 0.0 && isfinite(abc)) {
            w0 = ph__det2_d(P, B, C) / abc;
            w1 = ph__det2_d(A, P, C) / abc;
            w2 = ph__det2_d(A, B, P) / abc;
        }
    }
    if (w) {
        w[0] = (float)w0;
        w[1] = (float)w1;
        w[2] = (float)w2;
    }
    return w0 >= 0.0 && w0 <= 1.0 && w1 >= 0.0 && w1 <= 1.0 && w2 >= 0.0 && w2 <= 1.0;
}
