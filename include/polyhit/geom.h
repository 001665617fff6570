/*
 * polyhit/geom.h - the lecture layer: one ray, one polygon.
 *
 * Ray tracing a polygon takes three steps (COMP0027 "Polygon Intersection"):
 *   1. Does the ray meet the plane of the polygon?  <n, d> != 0
 *   2. Where?  t = (dist - <n, p0>) / <n, d>, then the interval test tmin <= t <= tmax
 *   3. Is the point inside the polygon?  half-space, crossing, winding number or
 *      barycentric test.
 * and then the barycentric (or generalised barycentric) weights interpolate any
 * per-vertex quantity: colours, normals, texture coordinates.
 *
 * Each step is its own function here so that it can be called, printed and
 * compared. Nothing in this header allocates, prints or keeps state; every
 * function is safe to call from any number of threads at once.
 *
 * Conventions:
 *   - Polygons are arrays of n >= 3 vertices. The front side is the one from
 *     which the vertices appear counter-clockwise; the normal n (Newell's) points
 *     to the front. A ray hits the front when <n, d> < 0.
 *   - A plane is <n, x> = dist.
 *   - The ray interval [tmin, tmax] is closed: t == tmin and t == tmax are hits.
 *   - NaN or infinite input never crashes: it yields a miss (false), NaN, or
 *     PH_ERROR_DEGENERATE where a status is returned, as each function says.
 */
#ifndef POLYHIT_GEOM_H
#define POLYHIT_GEOM_H

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A plane: the points x with <n, x> = dist. n is unit length when it comes from
 * ph_plane_from_polygon. */
typedef struct ph_plane {
    ph_vec3 n;    /* normal, pointing to the front side */
    float   dist; /* signed distance of the plane from the origin along n */
} ph_plane;

/* A polygon with optional per-vertex attributes. Nothing is owned: the arrays
 * belong to the caller and must outlive the calls that use them. */
typedef struct ph_polygon {
    const ph_vec3 *v;        /* n vertices, counter-clockwise seen from the front */
    size_t         n;        /* vertex count, at least 3 */
    const float   *attr;     /* optional: n * attr_dim floats, vertex i at attr + i*attr_dim; NULL if none */
    size_t         attr_dim; /* floats per vertex in attr; 0 if none */
} ph_polygon;

/* The inside tests of step 3, plus the two classic ray-triangle tests that do
 * all three steps at once. */
typedef enum ph_method {
    PH_METHOD_HALF_SPACE = 0, /* convex polygons: inside every edge's half-space */
    PH_METHOD_CROSSING,       /* infinite-ray / even-odd test in 2D */
    PH_METHOD_WINDING,        /* winding number, nonzero rule, no trigonometry */
    PH_METHOD_BARYCENTRIC,    /* triangles: signed-area barycentric coordinates */
    PH_METHOD_MOLLER_TRUMBORE,/* triangles: Moller-Trumbore 1997 (not watertight) */
    PH_METHOD_WATERTIGHT,     /* any polygon: winding number in ray space (Woop et al. 2013) */
    PH_METHOD_COUNT
} ph_method;

/* The fill rule for polygons that wind around a point more than once. */
typedef enum ph_fill_rule {
    PH_RULE_EVEN_ODD = 0, /* inside iff the winding number is odd (what the crossing test gives) */
    PH_RULE_NONZERO       /* inside iff the winding number is not zero */
} ph_fill_rule;

/* Short static names (never NULL, never freed; thread-safe): "half-space",
 * "crossing", ..., "unknown method" for a value out of range; "even-odd",
 * "nonzero" (every value other than PH_RULE_NONZERO names even-odd). */
PH_API const char *ph_method_name(ph_method method);
PH_API const char *ph_fill_rule_name(ph_fill_rule rule);

/* ----------------------------------------------------- vector helpers */

/* Plain float vector arithmetic on values: no errors, no allocation, no
 * rounding other than each float operation's own (compiled with
 * -ffp-contract=off, so no fused multiply-adds); thread-safe. Non-finite
 * inputs propagate as IEEE arithmetic says. */
PH_API ph_vec3 ph_vec3_make(float x, float y, float z);
PH_API ph_vec3 ph_vec3_add(ph_vec3 a, ph_vec3 b);
PH_API ph_vec3 ph_vec3_sub(ph_vec3 a, ph_vec3 b);
PH_API ph_vec3 ph_vec3_scale(ph_vec3 a, float s);
PH_API float   ph_vec3_dot(ph_vec3 a, ph_vec3 b);
PH_API ph_vec3 ph_vec3_cross(ph_vec3 a, ph_vec3 b);
PH_API float   ph_vec3_length(ph_vec3 a);
/* a / |a|; the zero vector (or a non-finite one) is returned unchanged. */
PH_API ph_vec3 ph_vec3_normalize(ph_vec3 a);
/* True when all three coordinates are finite. */
PH_API bool    ph_vec3_is_finite(ph_vec3 a);

/* ------------------------------------------ step 0: the polygon's plane */

/* Newell's normal: sum over edges of (y_i - y_j)(z_i + z_j), ... (Newell 1972;
 * Sutherland, Sproull & Schumacker 1974). Not normalised: its length is twice the
 * polygon's area, so it is robust for non-planar and non-convex polygons and
 * zero only for degenerate ones. Computed in double. */
PH_API ph_vec3 ph_polygon_newell_normal(const ph_vec3 *v, size_t n);

/* The plane of a polygon: unit Newell normal and dist = <n, centroid of the
 * vertices>, computed in double. Returns PH_OK, PH_ERROR_INVALID_ARGUMENT (v or
 * out NULL, n < 3) or PH_ERROR_DEGENERATE (zero area, non-finite coordinates,
 * or a dist beyond float range). On failure *out (if not NULL) is zeroed. */
PH_API ph_status ph_plane_from_polygon(const ph_vec3 *v, size_t n, ph_plane *out);

/* Signed distance of x from the plane: <n, x> - dist (in units of |n|). */
PH_API float ph_plane_signed_distance(const ph_plane *plane, ph_vec3 x);

/* --------------------------------- step 1: does the ray meet the plane? */

/* <n, d>: the denominator of step 2. Zero means the ray is parallel to the plane
 * (or lies in it); negative means it travels against the normal (front side). */
PH_API float ph_plane_ray_dot(const ph_plane *plane, const ph_ray *ray);

/* Step 1 of the lecture: true iff <n, d> != 0 (and is finite). A ray lying in
 * the plane also gives <n, d> == 0 and so never meets it here. */
PH_API bool ph_ray_meets_plane(const ph_plane *plane, const ph_ray *ray);

/* ------------------------------------------- step 2: where? the interval */

/* t = (dist - <n, p0>) / <n, d>: where the ray's line meets the plane. Returns
 * NaN when <n, d> == 0 (step 1 failed) or any input is NaN. */
PH_API float ph_ray_plane_t(const ph_plane *plane, const ph_ray *ray);

/* The interval test: tmin <= t <= tmax (closed at both ends). False for NaN t.
 * With tmin = 0 a hit behind the origin is rejected. */
PH_API bool ph_interval_contains(const ph_ray *ray, float t);

/* The point on the ray: p0 + t d. */
PH_API ph_vec3 ph_ray_at(const ph_ray *ray, float t);

/* Steps 1 and 2 together: true iff the ray meets the plane at a finite t inside
 * its interval (a t that overflows to infinity is not a hit, even for
 * tmax = INFINITY); then *t_out and *p_out (each may be NULL) receive t and the
 * point. */
PH_API bool ph_ray_plane_intersect(const ph_plane *plane, const ph_ray *ray,
                                   float *t_out, ph_vec3 *p_out);

/* ------------------------------------- step 3: is the point inside? (2D) */

/* The axis (0 = x, 1 = y, 2 = z) of the largest |component| of n; ties go to
 * the lower axis. Dropping it projects a polygon to 2D with the least distortion. */
PH_API int ph_dominant_axis(ph_vec3 n);

/* Projects p to 2D by dropping `axis`. The two remaining coordinates are taken
 * in cyclic order (axis+1, axis+2), and swapped when n[axis] < 0, so that a
 * polygon counter-clockwise about n stays counter-clockwise in 2D. */
PH_API ph_vec2 ph_project_drop_axis(ph_vec3 p, ph_vec3 n);

/* The lecture's signed area: D(ABC) = 1/2 det [[Ax Bx Cx] [Ay By Cy] [1 1 1]].
 * Positive when A, B, C are counter-clockwise. Computed in double. */
PH_API float ph_signed_area_2d(ph_vec2 a, ph_vec2 b, ph_vec2 c);

/* Half-space test for convex polygons (corrected form): p is inside iff for every
 * edge i, <cross(n, v[i+1] - v[i]), p - v[i]> >= 0, i.e. p lies in the inner
 * half-space of each edge. Points on the boundary are inside. p should lie in
 * the plane; n is the polygon's normal (any length, pointing to the front).
 * For non-convex polygons the answer is that of the intersection of the edge
 * half-spaces, which is not the polygon. */
PH_API bool ph_inside_half_space(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p);

/* The lecture slide's pseudocode, kept only to show its bug: it compares
 * <v[i], edge> with <p, edge>, dotting with the edge direction instead of with the
 * half-space normal cross(n, edge). That tests which side of the plane through
 * v[i] *perpendicular to the edge* p lies on, so it rejects points that are inside
 * (docs/03-inside.md draws the counter-example). In fact it rejects every point
 * of every polygon: sum_i <p - v[i], edge_i> = 1/2 sum_i |edge_i|^2 > 0, so some
 * edge always says "outside". Do not use it for anything else. */
PH_API bool ph_inside_half_space_lecture(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p);

/* Crossing (infinite ray, even-odd) test: projects the polygon and p to 2D by
 * dropping the dominant axis of `normal`, casts a ray along +x from p and counts
 * edge crossings with a half-open rule on y (a vertex exactly on the ray counts
 * for the edge above it only). Inside iff the count is odd. */
PH_API bool ph_inside_crossing(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p);

/* Winding number of the polygon around p, in the same 2D projection, computed
 * without trigonometry from signed crossings (Hormann & Agathos 2001): +1 for
 * each upward edge passing right of p, -1 for each downward one. Positive when
 * the polygon turns counter-clockwise about `normal`. */
PH_API int ph_winding_number(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p);

/* Nonzero rule: ph_winding_number(...) != 0. */
PH_API bool ph_inside_winding(const ph_vec3 *v, size_t n, ph_vec3 normal, ph_vec3 p);

/* Barycentric test for a triangle by signed areas, as in the lecture:
 * a1 = D(PBC)/D(ABC), a2 = D(APC)/D(ABC), a3 = D(ABP)/D(ABC), in the 2D projection
 * that drops the dominant axis of the triangle's normal. Writes the weights to
 * w[3] (may be NULL) and returns true iff 0 <= a_i <= 1 for all i. A degenerate
 * triangle (D(ABC) == 0) returns false with w set to NaN. */
PH_API bool ph_inside_barycentric(ph_vec3 a, ph_vec3 b, ph_vec3 c, ph_vec3 p, float w[3]);

/* ------------------------------- whole-ray tests (all three steps at once) */

/* Moller & Trumbore 1997, "Fast, minimum storage ray-triangle intersection",
 * in float and without back-face culling. True iff the ray hits the triangle at a
 * t in [tmin, tmax]; then *t, *u, *v (each may be NULL) get t and the barycentric
 * weights of b and c. Not watertight: rays through shared edges can slip
 * between two triangles (tests/test_geom_inside.c shows one). */
PH_API bool ph_intersect_moller_trumbore(const ph_ray *ray, ph_vec3 a, ph_vec3 b, ph_vec3 c,
                                         float *t, float *u, float *v);

/* Result of the watertight ray-space test. */
typedef struct ph_ray_space_hit {
    float t;       /* ray parameter of the hit */
    int   winding; /* winding number of the polygon around the ray: > 0 front, < 0 back */
    float u;       /* triangles: barycentric weight of vertex 1; other polygons: weight of
                      vertex fan+1 in the fan triangle (0, fan+1, fan+2) */
    float v;       /* triangles: barycentric weight of vertex 2; other polygons: of vertex fan+2 */
    uint32_t fan;  /* other polygons: the fan triangle (0, fan+1, fan+2) that holds the hit;
                      triangles: 0 */
} ph_ray_space_hit;

/* Watertight ray-polygon test (Woop, Benthin & Wald, "Watertight Ray/Triangle
 * Intersection", JCGT 2(1), 2013), generalised to any polygon: the ray becomes
 * the +z axis by a permutation and shear, each vertex is projected to 2D, and the
 * polygon's winding number around the origin is counted from the 2D edge
 * functions e = ax*by - ay*bx with a half-open rule on y and a strict sign rule
 * on e (an exact-zero e is re-evaluated in double, whose sign is exact).
 * Because an edge shared by two faces is evaluated from bit-identical projected
 * vertices, a ray through a shared edge or vertex of a consistently oriented
 * mesh is inside exactly one of the faces. `rule` decides what winding numbers
 * count as inside. For a triangle t is Woop et al.'s barycentric interpolation
 * of the ray-space depths; for a larger polygon it is the same interpolation
 * on the first fan triangle (v0, v[fan+1], v[fan+2]) whose own winding number
 * has the polygon's sign (one always exists), so the hit point lies on the
 * polygon's fan triangulation, which is the polygon itself when it is planar.
 * When the point is not in that triangle's bounding box (the weights are
 * exact in sign only, and a sliver's rounding can move t far), t is clamped
 * to where the ray crosses the face's box: no hit lies off its face's box,
 * and a face in an axis plane is met exactly on that plane.
 * Returns true iff inside and tmin <= t <= tmax; then fills *out (may be
 * NULL). */
PH_API bool ph_intersect_watertight(const ph_ray *ray, const ph_vec3 *v, size_t n,
                                    ph_fill_rule rule, ph_ray_space_hit *out);

/* A hit of a ray and a polygon, as the lecture's HitInfo. */
typedef struct ph_polygon_hit {
    float   t;      /* ray parameter */
    ph_vec3 point;  /* p0 + t d */
    ph_vec3 normal; /* unit geometric (Newell) normal of the polygon */
    bool    front;  /* true when the ray hits the front side (<n, d> < 0) */
} ph_polygon_hit;

/* The lecture's intersectPoly(ray, poly, tmin, tmax): plane, interval, then the
 * inside test `method` (PH_METHOD_HALF_SPACE assumes a convex polygon;
 * PH_METHOD_BARYCENTRIC and PH_METHOD_MOLLER_TRUMBORE need n == 3; `rule` is
 * used by PH_METHOD_WATERTIGHT only). Returns true on a hit and fills *hit (may
 * be NULL). False for misses, for degenerate polygons and for an unsuitable
 * method (e.g. barycentric with n != 3). */
PH_API bool ph_intersect_polygon(const ph_ray *ray, const ph_polygon *poly, ph_method method,
                                 ph_fill_rule rule, ph_polygon_hit *hit);

/* ---------------------------------------------------- polygon analysis */

/* Defects, one bit each. The first three make a polygon unusable: polyhit rejects
 * it (PH_DEFECTS_REJECTED). The others are common in real meshes; they are
 * reported and intersection handles them. */
enum {
    PH_DEFECT_TOO_FEW_VERTICES  = 1u << 0, /* fewer than 3 vertices (rejected) */
    PH_DEFECT_NONFINITE         = 1u << 1, /* a NaN, infinite or out-of-range (|x| > PH_COORD_LIMIT) coordinate (rejected) */
    PH_DEFECT_ZERO_AREA         = 1u << 2, /* no plane: area <= PH_ZERO_AREA_TOLERANCE * diagonal^2 (rejected) */
    PH_DEFECT_REPEATED_VERTEX   = 1u << 3, /* two consecutive vertices are equal */
    PH_DEFECT_COLLINEAR         = 1u << 4, /* three consecutive vertices on a line */
    PH_DEFECT_NONPLANAR         = 1u << 5, /* a vertex is farther from the plane than the tolerance */
    PH_DEFECT_SELF_INTERSECTING = 1u << 6  /* two non-adjacent edges cross (checked for n <= PH_SELF_INTERSECTION_MAX_N) */
};
/* The supported range. Vertex coordinates and ray origins must satisfy
 * |x| <= PH_COORD_LIMIT, and the largest component of a ray direction must lie
 * in [1 / PH_COORD_LIMIT, PH_COORD_LIMIT]: then every product in the ray-space
 * projection and the edge functions is finite in float. A face with a
 * coordinate beyond it is rejected (PH_DEFECT_NONFINITE; scenes skip and count
 * it) and such a ray hits nothing, in every query. 2^62 is about 4.6e18. */
#define PH_COORD_LIMIT 0x1p62f
#define PH_DEFECTS_REJECTED (PH_DEFECT_TOO_FEW_VERTICES | PH_DEFECT_NONFINITE | PH_DEFECT_ZERO_AREA)
#define PH_SELF_INTERSECTION_MAX_N 64  /* the O(n^2) edge-pair check runs only up to this degree */
#define PH_PLANARITY_TOLERANCE 1e-4f   /* default: distance from the plane relative to the bounding-box diagonal */
#define PH_COLLINEAR_TOLERANCE 1e-6f   /* |cross(e1, e2)| <= tol * |e1| |e2| counts as collinear */
/* Zero area: the Newell area |N| / 2 (computed in double) is at most this times
 * the squared bounding-box diagonal; an exactly zero Newell normal always is.
 * Far above the rounding of the double Newell sum (about n * 1e-16 diagonal^2)
 * and far below the thinnest sliver that float coordinates of the polygon's
 * size can describe away from the origin (about 1e-7 diagonal^2): what it
 * catches is collinear points and lobes that cancel (a bow-tie). */
#define PH_ZERO_AREA_TOLERANCE 1e-12f /* the one rule of analysis, intersection and scenes alike */

/* The short name of one defect bit ("zero area", ...); "unknown defect" otherwise. */
PH_API const char *ph_defect_name(uint32_t defect);

/* Orientation of a polygon relative to a viewing direction. */
typedef enum ph_orientation {
    PH_ORIENTATION_DEGENERATE = 0, /* zero area, or seen exactly edge-on */
    PH_ORIENTATION_CCW,            /* counter-clockwise as seen looking along view_dir */
    PH_ORIENTATION_CW              /* clockwise as seen looking along view_dir */
} ph_orientation;

/* What ph_polygon_analyze finds. When a rejecting defect is found, normal,
 * plane, planarity_error and convex are zero/false; with a non-finite
 * coordinate area, diagonal and planarity_error are NaN. */
typedef struct ph_polygon_info {
    ph_vec3  normal;           /* unit Newell normal; zero vector if rejected */
    float    area;             /* |Newell normal| / 2 */
    ph_plane plane;            /* the plane of ph_plane_from_polygon; zero if rejected */
    float    planarity_error;  /* max distance of a vertex from the plane (absolute units) */
    float    diagonal;         /* length of the bounding-box diagonal */
    bool     convex;           /* every turn has the same sign about the normal (collinear turns allowed) and the polygon winds once */
    uint32_t defects;          /* PH_DEFECT_* bits */
    size_t   defect_vertex[7]; /* for each defect bit 1u << k set, the first vertex index where it was seen; 0 otherwise */
} ph_polygon_info;

/* Analyses a polygon: normal, area, plane, planarity, convexity and defects.
 * Returns the defect bits (also in info->defects). info must not be NULL (if it
 * is, PH_DEFECT_TOO_FEW_VERTICES is returned); v NULL is treated as n == 0.
 * planarity_tolerance is relative to the bounding-box diagonal; 0, a negative
 * value or NaN mean PH_PLANARITY_TOLERANCE.
 *   - too few vertices (defect_vertex 0), or a non-finite coordinate (the first
 *     such vertex): nothing else is examined.
 *   - zero area (defect_vertex 0): see PH_ZERO_AREA_TOLERANCE. Repeated and
 *     collinear vertices are still reported; planarity, self-intersection and
 *     convexity, which need a plane, are not.
 *   - repeated vertex: v[i] == v[i+1] exactly (also v[n-1] == v[0]); reports i.
 *   - collinear: the turn at a vertex, between its nearest distinct neighbours
 *     (so a repeated vertex is not also collinear), has
 *     |cross(e1, e2)| <= PH_COLLINEAR_TOLERANCE |e1| |e2|; a reversal (spike)
 *     counts too. Reports the vertex.
 *   - non-planar: a vertex farther than tolerance * diagonal from the plane.
 *   - self-intersecting: for n <= PH_SELF_INTERSECTION_MAX_N, two non-adjacent
 *     edges (between distinct vertices) cross or touch in the 2D projection that
 *     drops the dominant axis of the normal; reports the lowest vertex index
 *     that starts such an edge.
 * Convex needs no rejecting defect and no self-intersection. Thread-safe. */
PH_API uint32_t ph_polygon_analyze(const ph_vec3 *v, size_t n, float planarity_tolerance,
                                   ph_polygon_info *info);

/* Orientation seen by an eye looking along view_dir: CCW iff <Newell n, view_dir> < 0,
 * CW iff > 0. PH_ORIENTATION_DEGENERATE when v is NULL, n < 3, a coordinate or
 * view_dir is not finite, the area is zero by the rule of ph_polygon_analyze, or
 * view_dir is exactly edge-on. */
PH_API ph_orientation ph_polygon_orientation(const ph_vec3 *v, size_t n, ph_vec3 view_dir);

/* Area of the polygon, |Newell normal| / 2 (for self-intersecting polygons the
 * magnitude of the signed area, in which oppositely wound lobes cancel). 0 when
 * v is NULL or n < 3; NaN when a coordinate is not finite. */
PH_API float ph_polygon_area(const ph_vec3 *v, size_t n);

/* -------------------------------------------- weights and interpolation */

typedef enum ph_weights_kind {
    PH_WEIGHTS_BARYCENTRIC = 0, /* triangles only */
    PH_WEIGHTS_MEAN_VALUE,      /* any simple polygon, convex or not (Hormann & Floater 2006) */
    PH_WEIGHTS_WACHSPRESS,      /* convex polygons (Wachspress 1975; Meyer et al. 2002) */
    PH_WEIGHTS_FAN              /* the fan triangle (v0, v[i], v[i+1]) that contains p, as a triangulating renderer does */
} ph_weights_kind;

/* Static name of a weights kind ("barycentric", "mean-value", "wachspress",
 * "fan"; "unknown weights" out of range); never NULL, never freed. */
PH_API const char *ph_weights_name(ph_weights_kind kind);

/* Common rules of the weight functions below: w receives n floats (3 for
 * ph_weights_barycentric) and is written on every return except when v or w is
 * NULL (PH_ERROR_INVALID_ARGUMENT); n < 3 gives PH_ERROR_INVALID_ARGUMENT with
 * w[0 .. n) set to NaN; a non-finite p, a non-finite coordinate or a polygon
 * whose Newell normal is exactly zero gives PH_ERROR_DEGENERATE with NaN
 * weights. They allocate nothing and are thread-safe. */

/* Barycentric weights of p in triangle abc (p projected onto the triangle's
 * plane): signed areas of the sub-triangles pbc, apc, abp along the triangle's
 * normal over that of abc, computed in double. w[0] + w[1] + w[2] = 1 and
 * p = w0 a + w1 b + w2 c. Exact at the vertices. Returns PH_ERROR_DEGENERATE
 * (w set to NaN) for a zero-area triangle or non-finite input. */
PH_API ph_status ph_weights_barycentric(ph_vec3 a, ph_vec3 b, ph_vec3 c, ph_vec3 p, float w[3]);

/* Mean value coordinates of p with respect to a simple polygon, convex or not,
 * with the numerically stable formula of Hormann & Floater 2006 ("Mean value
 * coordinates for arbitrary planar polygons", ACM TOG 25(4)). The polygon and p
 * are flattened by orthogonal projection along the unit Newell normal, so the
 * weights do not depend on the polygon's placement in space. Exact (a unit
 * vector) when p equals a vertex and linear along an edge (only the edge's two
 * weights non-zero when p lies exactly on it). w has n entries, sums to 1 and
 * reproduces linear functions: sum w_i v_i is p projected onto the plane of a
 * planar polygon. Positive inside convex polygons. Computed in double without
 * allocation for any n. PH_ERROR_DEGENERATE (w set to NaN) for degenerate
 * polygons and for the points outside a polygon where the weights' sum vanishes
 * and they do not exist. */
PH_API ph_status ph_weights_mean_value(const ph_vec3 *v, size_t n, ph_vec3 p, float *w);

/* Wachspress coordinates for a convex polygon (Meyer, Barr, Lee & Desbrun 2002
 * area form w_i = C_i / (A_i-1 A_i)), flattened like the mean value ones. Exact
 * at vertices and on edges, positive inside, sum to 1, reproduce linear
 * functions; a vertex on a straight run of edges gets weight 0 inside. Computed
 * in double without allocation. PH_ERROR_DEGENERATE (NaN weights) for degenerate
 * polygons and for points on the line of an edge outside the polygon (a pole);
 * for non-convex polygons the weights may be negative or undefined. */
PH_API ph_status ph_weights_wachspress(const ph_vec3 *v, size_t n, ph_vec3 p, float *w);

/* Fan weights: the barycentric weights of p in the first fan triangle
 * (v[0], v[i], v[i+1]), i = 1 .. n-2, that contains it (all three weights >= 0,
 * p projected onto that triangle's plane); all other weights are 0. Zero-area
 * fan triangles are skipped. If no fan triangle contains p, the weights of the
 * one whose most negative weight is largest (the first such). This is what a
 * renderer that triangulates polygons as a fan interpolates.
 * PH_ERROR_DEGENERATE (NaN weights) when every fan triangle has zero area. */
PH_API ph_status ph_weights_fan(const ph_vec3 *v, size_t n, ph_vec3 p, float *w);

/* Dispatches on kind. PH_WEIGHTS_BARYCENTRIC requires n == 3
 * (PH_ERROR_INVALID_ARGUMENT and NaN weights otherwise); an unknown kind gives
 * PH_ERROR_INVALID_ARGUMENT with w untouched. */
PH_API ph_status ph_polygon_weights(ph_weights_kind kind, const ph_vec3 *v, size_t n,
                                    ph_vec3 p, float *w);

/* out[k] = sum_i w[i] * attr[i*dim + k] for k < dim, summed in double:
 * interpolates any per-vertex attribute (colours, texture coordinates, ...).
 * out must not alias attr. Does nothing when out is NULL; out is zeroed when w
 * or attr is NULL. NaN weights give NaN. */
PH_API void ph_interpolate(const float *w, size_t n, const float *attr, size_t dim, float *out);

/* Interpolates per-vertex normals and renormalises the result to unit length.
 * Returns the zero vector if the weighted sum is zero or not finite (e.g. NaN
 * weights) or if w or normals is NULL. */
PH_API ph_vec3 ph_interpolate_normal(const float *w, size_t n, const ph_vec3 *normals);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_GEOM_H */
