/*
 * lecture_steps.c - the lecture's three steps (COMP0027 "Polygon Intersection")
 * for one ray and one polygon, written out with polyhit's public API: the
 * plane, the parallel test, t and the interval test, the inside tests, and the
 * weights that interpolate a per-vertex colour.
 *
 * Build it against an installed polyhit, with CMake (examples/CMakeLists.txt):
 *   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/your/prefix
 *   cmake --build build-examples && ./build-examples/lecture_steps
 * or with pkg-config:
 *   cc lecture_steps.c $(pkg-config --cflags --libs polyhit) -o lecture_steps
 */
#include <polyhit/polyhit.h>

#include <math.h>
#include <stdio.h>

int main(void)
{
    /* The lecture's triangle with red, green and blue corners, and a ray
     * straight down through its centroid (1, 1, 0). */
    const ph_vec3 tri[3] = { { 0, 0, 0 }, { 3, 0, 0 }, { 0, 3, 0 } };
    const float rgb[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    const ph_ray ray = { { 1, 1, 1 }, 0.0f, { 0, 0, -1 }, INFINITY };

    ph_plane plane;
    if (ph_plane_from_polygon(tri, 3, &plane) != PH_OK) {
        fprintf(stderr, "lecture_steps: the triangle has no plane\n");
        return 1;
    }
    printf("plane   <n, x> = dist, n = (%g, %g, %g), dist = %g\n", plane.n.x, plane.n.y,
           plane.n.z, plane.dist);

    /* Step 1: does the ray meet the plane? <n, d> != 0 */
    const float nd = ph_plane_ray_dot(&plane, &ray);
    printf("step 1  <n, d> = %g: %s\n", nd, ph_ray_meets_plane(&plane, &ray) ? "meets the plane" : "parallel");
    if (!ph_ray_meets_plane(&plane, &ray))
        return 0;

    /* Step 2: where? t = (dist - <n, p0>) / <n, d>, then tmin <= t <= tmax. */
    const float t = ph_ray_plane_t(&plane, &ray);
    const bool in_interval = ph_interval_contains(&ray, t);
    const ph_vec3 p = ph_ray_at(&ray, t);
    printf("step 2  t = %g, in [%g, %g]: %s, p = (%g, %g, %g)\n", t, ray.tmin, ray.tmax,
           in_interval ? "yes" : "no", p.x, p.y, p.z);
    if (!in_interval)
        return 0;

    /* Step 3: is p inside? Every test the lecture names. */
    float a[3];
    const bool half_space = ph_inside_half_space(tri, 3, plane.n, p);
    const bool crossing = ph_inside_crossing(tri, 3, plane.n, p);
    const int winding = ph_winding_number(tri, 3, plane.n, p);
    const bool barycentric = ph_inside_barycentric(tri[0], tri[1], tri[2], p, a);
    printf("step 3  half-space %s, crossing %s, winding number %d, barycentric %s"
           " (a1 = %g, a2 = %g, a3 = %g)\n",
           half_space ? "inside" : "outside", crossing ? "inside" : "outside", winding,
           barycentric ? "inside" : "outside", a[0], a[1], a[2]);
    ph_ray_space_hit h;
    if (ph_intersect_watertight(&ray, tri, 3, PH_RULE_EVEN_ODD, &h))
        printf("        watertight: hit at t = %g, winding %d (%s face)\n", h.t, h.winding,
               h.winding > 0 ? "front" : "back");

    /* The weights interpolate any per-vertex quantity: here a colour. */
    float w[3], colour[3];
    if (ph_polygon_weights(PH_WEIGHTS_BARYCENTRIC, tri, 3, p, w) != PH_OK)
        return 1;
    ph_interpolate(w, 3, rgb, 3, colour);
    printf("weights (%g, %g, %g) -> colour (%g, %g, %g)\n", w[0], w[1], w[2], colour[0], colour[1],
           colour[2]);
    return 0;
}
