/*
 * halfspace_figure.c - draws the lecture's half-space test (COMP0027 "Polygon
 * Intersection", "Half-Space Test (Convex)") for a convex pentagon, in two
 * panels: left, the corrected test <cross(n, e_i), p - v_i> >= 0; right, the
 * slide's pseudocode, which dots with the edge e_i instead of the half-space
 * normal. Every point of the plane is shaded by how many edges accept it
 * (darker: fewer); where all five do, the point is inside (orange). The
 * corrected test accepts exactly the pentagon; the slide's accepts no point at
 * all (see ph_inside_half_space_lecture in geom.h).
 *
 *   halfspace_figure [OUT.png]   (default halfspace.png)
 */
#include <polyhit/polyhit.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define PANEL 240       /* pixels per panel side */
#define EXTENT 1.6f     /* the panel shows [-EXTENT, EXTENT]^2 of the plane */
#define SIDES 5

int main(int argc, char **argv)
{
    const char *out = argc > 1 ? argv[1] : "halfspace.png";
    ph_vec3 v[SIDES];
    for (int i = 0; i < SIDES; i++) {
        const float a = 1.5707963f + (float)i * 6.2831853f / SIDES;
        v[i] = ph_vec3_make(cosf(a), sinf(a) - 0.1f, 0.0f);
    }
    const ph_vec3 n = ph_polygon_newell_normal(v, SIDES);
    const uint32_t w = 2 * PANEL + 8, h = PANEL;
    float *rgb = calloc((size_t)w * h * 3, sizeof *rgb);
    if (!rgb)
        return 1;
    const float px = 2.0f * EXTENT / PANEL;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            float *c = rgb + 3 * ((size_t)y * w + x);
            const int panel = x < PANEL ? 0 : x >= PANEL + 8 ? 1 : -1;
            if (panel < 0) {
                c[0] = c[1] = c[2] = 1.0f; /* the white gap between the panels */
                continue;
            }
            const uint32_t lx = panel ? x - PANEL - 8 : x;
            const ph_vec3 p = ph_vec3_make(-EXTENT + ((float)lx + 0.5f) * px,
                                           EXTENT - ((float)y + 0.5f) * px, 0.0f);
            int accepted = 0;
            float edge_dist = INFINITY;
            for (int i = 0; i < SIDES; i++) {
                const ph_vec3 e = ph_vec3_sub(v[(i + 1) % SIDES], v[i]);
                const ph_vec3 d = ph_vec3_sub(p, v[i]);
                if (panel == 0)
                    accepted += ph_vec3_dot(ph_vec3_cross(n, e), d) >= 0.0f; /* corrected */
                else
                    accepted += ph_vec3_dot(v[i], e) >= ph_vec3_dot(p, e);   /* the slide */
                /* distance to the edge segment, for the outline */
                float t = ph_vec3_dot(d, e) / ph_vec3_dot(e, e);
                t = t < 0.0f ? 0.0f : t > 1.0f ? 1.0f : t;
                edge_dist = fminf(edge_dist, ph_vec3_length(ph_vec3_sub(d, ph_vec3_scale(e, t))));
            }
            const bool inside = panel == 0 ? ph_inside_half_space(v, SIDES, n, p)
                                           : ph_inside_half_space_lecture(v, SIDES, n, p);
            const float g = 0.04f + 0.5f * (float)accepted / SIDES * (float)accepted / SIDES;
            c[0] = inside ? 0.95f : g;
            c[1] = inside ? 0.45f : g;
            c[2] = inside ? 0.05f : g * 1.1f;
            if (edge_dist < 0.75f * px) { /* the pentagon's outline in white */
                c[0] = c[1] = c[2] = 1.0f;
            }
        }
    ph_error err = { 0 };
    const ph_status st = ph_image_write(out, PH_IMAGE_AUTO, rgb, w, h, 8, &err);
    free(rgb);
    if (st != PH_OK) {
        char buf[600];
        fprintf(stderr, "halfspace_figure: %s\n", ph_error_format(&err, buf, sizeof buf));
        return 1;
    }
    printf("wrote %s\n", out);
    return 0;
}
