/* readme_example.c - the ten-line example of README.md, kept compiling by tests/install_test.sh. */
#include <polyhit/polyhit.h>
#include <math.h>
#include <stdio.h>

int main(void)
{
    const ph_vec3 square[4] = { {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0} };
    const ph_ray ray = { {0.2f, 0.3f, 1}, 0.0f, {0, 0, -1}, INFINITY };
    ph_plane plane;
    ph_plane_from_polygon(square, 4, &plane);                 /* <n, x> = dist */
    float t = ph_ray_plane_t(&plane, &ray);                    /* step 1 and 2 */
    ph_vec3 p = ph_ray_at(&ray, t);
    bool hit = ph_ray_meets_plane(&plane, &ray) && ph_interval_contains(&ray, t)
               && ph_inside_winding(square, 4, plane.n, p);    /* step 3 */
    float w[4];
    ph_weights_mean_value(square, 4, p, w);                    /* weights */
    printf("hit %d at t = %g, weights %g %g %g %g\n", hit, t, w[0], w[1], w[2], w[3]);
    return 0;
}
