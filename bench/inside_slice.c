/*
 * inside_slice.c - the gallery picture of docs/inside.md: a slice through a
 * closed mesh with the points inside coloured, the containment itself done by
 * `polyhit inside`.
 *
 *   inside_slice points MESH SLICE.pts [W]
 *       writes a W x H grid of points (W default 512, H from the aspect) on
 *       the plane z = middle of the mesh's box, covering its x, y extent plus
 *       a margin, row by row from the top
 *   inside_slice picture MESH INSIDE PICTURE.png [W]
 *       turns the bytes `polyhit inside MESH SLICE.pts -o INSIDE` wrote into a
 *       picture: inside warm, outside dark, with a faint grid every 32 pixels
 *
 * The grid is a pure function of the mesh's box and W, so both steps agree.
 */
#include <polyhit/polyhit.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SLICE_MARGIN 0.06    /* margin around the mesh, relative to the larger extent */
#define SLICE_GRID_STEP 32   /* pixels between grid lines */

typedef struct slice {
    uint32_t w, h;
    double x0, y1, step, z;
} slice;

static bool slice_of(const ph_mesh *m, uint32_t w, slice *s)
{
    double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (size_t v = 0; v < m->vertex_count; v++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], m->positions[3 * v + a]);
            hi[a] = fmax(hi[a], m->positions[3 * v + a]);
        }
    if (!(hi[0] > lo[0]) || !(hi[1] > lo[1]) || w < 8 || w > 8192)
        return false;
    const double margin = SLICE_MARGIN * fmax(hi[0] - lo[0], hi[1] - lo[1]);
    s->w = w;
    s->step = (hi[0] - lo[0] + 2 * margin) / w;
    s->h = (uint32_t)ceil((hi[1] - lo[1] + 2 * margin) / s->step);
    s->x0 = lo[0] - margin;
    s->y1 = hi[1] + margin;
    s->z = 0.5 * (lo[2] + hi[2]);
    return true;
}

int main(int argc, char **argv)
{
    const bool points = argc >= 4 && !strcmp(argv[1], "points");
    const bool picture = argc >= 5 && !strcmp(argv[1], "picture");
    if (!points && !picture) {
        fprintf(stderr, "usage: inside_slice points MESH SLICE.pts [W]\n"
                        "       inside_slice picture MESH INSIDE PICTURE.png [W]\n");
        return 2;
    }
    const int warg = points ? 4 : 5;
    const uint32_t w = argc > warg ? (uint32_t)strtoul(argv[warg], NULL, 10) : 512u;
    ph_error err = { 0 };
    char msg[600];
    ph_mesh mesh;
    if (ph_mesh_load_file(argv[2], NULL, &mesh, &err) != PH_OK) {
        fprintf(stderr, "inside_slice: %s\n", ph_error_format(&err, msg, sizeof msg));
        return 1;
    }
    slice s;
    const bool ok = slice_of(&mesh, w, &s);
    ph_mesh_destroy(&mesh);
    if (!ok) {
        fprintf(stderr, "inside_slice: empty mesh box or width %u out of [8, 8192]\n", w);
        return 1;
    }
    const size_t n = (size_t)s.w * s.h;
    int rc = 0;
    if (points) {
        ph_vec3 *p = malloc(n * sizeof *p);
        for (uint32_t r = 0; r < s.h; r++)
            for (uint32_t c = 0; c < s.w; c++)
                p[(size_t)r * s.w + c] = (ph_vec3){ (float)(s.x0 + (c + 0.5) * s.step),
                                                    (float)(s.y1 - (r + 0.5) * s.step), (float)s.z };
        if (ph_points_write_file(argv[3], p, n, &err) != PH_OK) {
            fprintf(stderr, "inside_slice: %s\n", ph_error_format(&err, msg, sizeof msg));
            rc = 1;
        } else {
            printf("%u x %u points on z = %.6g\n", s.w, s.h, s.z);
        }
        free(p);
        return rc;
    }
    FILE *f = fopen(argv[3], "rb");
    uint8_t *in = malloc(n + 1);
    const size_t got = f ? fread(in, 1, n + 1, f) : 0;
    if (f)
        fclose(f);
    if (got != n) {
        fprintf(stderr, "inside_slice: %s holds %zu bytes, the slice has %zu points\n", argv[3], got, n);
        free(in);
        return 1;
    }
    float *rgb = malloc(n * 3 * sizeof *rgb);
    for (uint32_t r = 0; r < s.h; r++)
        for (uint32_t c = 0; c < s.w; c++) {
            const size_t i = (size_t)r * s.w + c;
            const bool grid = r % SLICE_GRID_STEP == 0 || c % SLICE_GRID_STEP == 0;
            static const float warm[3] = { 0.90f, 0.35f, 0.08f }, dark[3] = { 0.015f, 0.02f, 0.03f };
            for (int k = 0; k < 3; k++)
                rgb[3 * i + k] = (in[i] ? warm[k] : dark[k]) * (grid ? 0.7f : 1.0f) +
                                 (grid && !in[i] ? 0.02f : 0.0f);
        }
    if (ph_image_write(argv[4], PH_IMAGE_AUTO, rgb, s.w, s.h, 8, &err) != PH_OK) {
        fprintf(stderr, "inside_slice: %s\n", ph_error_format(&err, msg, sizeof msg));
        rc = 1;
    }
    free(rgb);
    free(in);
    return rc;
}
