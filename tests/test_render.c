/*
 * test_render.c - properties of images rendered in memory through ph_render:
 * what the shading modes show at known points of the demo scene, independence
 * of the thread count, determinism of the jitter, finite output in every mode,
 * and the argument errors.
 */
#include "test.h"

#include <polyhit/polyhit.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define SIDE 33 /* odd: the centre pixel's centre is the look-at point */

static ph_scene *make_scene(const ph_mesh *meshes, size_t count, ph_fill_rule rule)
{
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.rule = rule;
    ph_scene *s = NULL;
    if (ph_scene_create(&opt, &s, NULL) != PH_OK)
        return NULL;
    for (size_t i = 0; i < count; i++)
        if (ph_scene_add_mesh(s, &meshes[i], NULL, NULL) != PH_OK) {
            ph_scene_destroy(s);
            return NULL;
        }
    if (ph_scene_commit(s, NULL) != PH_OK) {
        ph_scene_destroy(s);
        return NULL;
    }
    return s;
}

/* A camera straight in front of p (the demo's polygons face +z). */
static ph_camera facing(ph_vec3 p, float fov)
{
    ph_camera c;
    c.eye = ph_vec3_make(p.x, p.y, p.z + 4.0f);
    c.look = p;
    c.up = ph_vec3_make(0, 1, 0);
    c.fov_deg = fov;
    return c;
}

static ph_render_options small(ph_camera cam, ph_shade_mode mode, uint32_t w, uint32_t h)
{
    ph_render_options o;
    memset(&o, 0, sizeof o);
    o.width = w;
    o.height = h;
    o.camera = cam;
    o.shade = mode;
    o.thread_count = 1;
    return o;
}

static float *render(const ph_scene *s, const ph_mesh *m, size_t n, const ph_render_options *o,
                     ph_render_stats *stats)
{
    float *rgb = malloc(ph_render_buffer_count(o->width, o->height) * sizeof(float));
    if (!rgb)
        return NULL;
    ph_error err = { 0 };
    if (ph_render(s, m, n, o, rgb, stats, &err) != PH_OK) {
        fprintf(stderr, "ph_render: %s\n", err.message);
        free(rgb);
        return NULL;
    }
    return rgb;
}

static const float *pixel(const float *rgb, uint32_t w, uint32_t x, uint32_t y)
{
    return rgb + 3 * ((size_t)y * w + x);
}

/* The lecture's slide: at the centroid of the red/green/blue triangle the
 * bary mode shows equal thirds, and the file would hold them as they are
 * (the colours are data, encoded so that sRGB decoding is undone). */
static void test_bary_centroid_is_thirds(void)
{
    ph_demo_scene d;
    CHECK(ph_demo_scene_build(&d, NULL, NULL) == PH_OK);
    ph_scene *s = make_scene(d.meshes, PH_DEMO_MESH_COUNT, PH_RULE_EVEN_ODD);
    CHECK(s != NULL);
    ph_render_options o = small(facing(d.rgb_triangle_centroid, 10.0f), PH_SHADE_BARY, SIDE, SIDE);
    float *rgb = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    CHECK(rgb != NULL);
    if (rgb) {
        const float *p = pixel(rgb, SIDE, SIDE / 2, SIDE / 2);
        for (int k = 0; k < 3; k++)
            CHECK_NEAR(ph_linear_to_srgb(p[k]), 1.0 / 3.0, 0.02);
    }
    /* vertexcolor at the same point: the linear mean of red, green and blue. */
    o.shade = PH_SHADE_VERTEXCOLOR;
    float *vc = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    CHECK(vc != NULL);
    if (vc)
        for (int k = 0; k < 3; k++)
            CHECK_NEAR(pixel(vc, SIDE, SIDE / 2, SIDE / 2)[k], 1.0 / 3.0, 0.02);
    free(rgb);
    free(vc);
    ph_scene_destroy(s);
    ph_demo_scene_release(&d);
}

/* The pentagram winds twice around its centre: even-odd leaves the centre
 * out (the background shows when the pentagram is alone, the wall's dim
 * |winding| 1 colour in the full scene), nonzero fills it (|winding| 2). */
static void test_pentagram_rules(void)
{
    ph_demo_scene d;
    CHECK(ph_demo_scene_build(&d, NULL, NULL) == PH_OK);
    ph_render_options o = small(facing(d.pentagram_centre, 8.0f), PH_SHADE_WINDING, SIDE, SIDE);
    float centre[2][2][3]; /* [alone or full][rule][channel] */
    for (int full = 0; full < 2; full++)
        for (int r = 0; r < 2; r++) {
            const ph_mesh *m = full ? d.meshes : &d.meshes[2];
            const size_t n = full ? PH_DEMO_MESH_COUNT : 1;
            ph_scene *s = make_scene(m, n, r ? PH_RULE_NONZERO : PH_RULE_EVEN_ODD);
            CHECK(s != NULL);
            float *rgb = render(s, m, n, &o, NULL);
            CHECK(rgb != NULL);
            if (rgb)
                memcpy(centre[full][r], pixel(rgb, SIDE, SIDE / 2, SIDE / 2), sizeof centre[full][r]);
            free(rgb);
            ph_scene_destroy(s);
        }
    /* Alone, even-odd: exactly the background a miss gets in every mode. */
    ph_render_options ob = o;
    ob.camera = facing(ph_vec3_make(100, 100, -50), 8.0f); /* looks at nothing */
    ph_scene *s = make_scene(&d.meshes[2], 1, PH_RULE_EVEN_ODD);
    float *miss = render(s, &d.meshes[2], 1, &ob, NULL);
    CHECK(miss != NULL);
    if (miss)
        for (int k = 0; k < 3; k++)
            CHECK(centre[0][0][k] == pixel(miss, SIDE, SIDE / 2, SIDE / 2)[k]);
    free(miss);
    ph_scene_destroy(s);
    /* Nonzero: the polygon, bright blue (front face, |winding| 2). */
    CHECK(centre[0][1][2] > 0.5f && centre[0][1][2] > 2.0f * centre[0][1][0]);
    CHECK(centre[1][1][2] > 0.5f);
    /* Full scene, even-odd: the wall behind, front-facing but dimmer. */
    CHECK(centre[1][0][2] > 0.05f && centre[1][0][2] < 0.6f * centre[1][1][2]);
    ph_demo_scene_release(&d);
}

/* 1 and 2 threads (and 3, which splits the tiles unevenly) give the same
 * pixels bit for bit, with jittered samples and shadow rays. */
static void test_threads_identical(void)
{
    ph_demo_scene d;
    CHECK(ph_demo_scene_build(&d, NULL, NULL) == PH_OK);
    ph_scene *s = make_scene(d.meshes, PH_DEMO_MESH_COUNT, PH_RULE_EVEN_ODD);
    ph_render_options o = small(d.camera, PH_SHADE_SHADED, 70, 45);
    o.spp = 3;
    o.has_light = 1;
    o.light = d.light;
    float *a = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    o.thread_count = 2;
    float *b = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    o.thread_count = 3;
    float *c = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    const size_t bytes = ph_render_buffer_count(70, 45) * sizeof(float);
    CHECK(a && b && c);
    if (a && b && c) {
        CHECK(memcmp(a, b, bytes) == 0);
        CHECK(memcmp(a, c, bytes) == 0);
    }
    free(a);
    free(b);
    free(c);
    ph_scene_destroy(s);
    ph_demo_scene_release(&d);
}

/* The jitter is a function of (seed, pixel, sample): the same seed gives the
 * same image, another seed another one (at edges), and more samples smooth
 * edges that one centred sample leaves hard. */
static void test_jitter_deterministic(void)
{
    ph_demo_scene d;
    CHECK(ph_demo_scene_build(&d, NULL, NULL) == PH_OK);
    ph_scene *s = make_scene(d.meshes, PH_DEMO_MESH_COUNT, PH_RULE_EVEN_ODD);
    ph_render_options o = small(d.camera, PH_SHADE_FACE, 40, 25);
    o.spp = 4;
    o.seed = 7;
    float *a = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    float *b = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    o.seed = 8;
    float *c = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    o.spp = 1;
    float *e = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    o.seed = 9; /* one sample is the pixel centre: the seed does not matter */
    float *f = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, NULL);
    const size_t bytes = ph_render_buffer_count(40, 25) * sizeof(float);
    CHECK(a && b && c && e && f);
    if (a && b && c && e && f) {
        CHECK(memcmp(a, b, bytes) == 0);
        CHECK(memcmp(a, c, bytes) != 0);
        CHECK(memcmp(a, e, bytes) != 0);
        CHECK(memcmp(e, f, bytes) == 0);
    }
    free(a);
    free(b);
    free(c);
    free(e);
    free(f);
    ph_scene_destroy(s);
    ph_demo_scene_release(&d);
}

typedef struct progress_log {
    size_t calls, last, total;
    int    monotonic;
} progress_log;

static void on_progress(void *user, size_t done, size_t total)
{
    progress_log *p = user;
    if (done != p->last + 1)
        p->monotonic = 0;
    p->last = done;
    p->total = total;
    p->calls++;
}

/* Every mode writes finite values in [0, 1] everywhere (the post-passes of
 * depth and cost included), and the progress callback counts every tile once. */
static void test_every_mode_finite(void)
{
    ph_demo_scene d;
    CHECK(ph_demo_scene_build(&d, NULL, NULL) == PH_OK);
    ph_scene *s = make_scene(d.meshes, PH_DEMO_MESH_COUNT, PH_RULE_NONZERO);
    for (int m = 0; m < PH_SHADE_COUNT; m++) {
        ph_render_options o = small(d.camera, (ph_shade_mode)m, 50, 30);
        o.spp = 2;
        o.thread_count = 2;
        progress_log log = { 0, 0, 0, 1 };
        o.progress = on_progress;
        o.progress_user = &log;
        ph_render_stats st;
        float *rgb = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, &st);
        CHECK(rgb != NULL);
        if (!rgb)
            continue;
        size_t bad = 0;
        for (size_t i = 0; i < 3u * 50u * 30u; i++)
            bad += !(rgb[i] >= 0.0f && rgb[i] <= 1.0f);
        CHECK_EQ_INT(bad, 0);
        CHECK_EQ_INT(st.primary_rays, 50 * 30 * 2);
        CHECK(st.hits > 0 && st.hits <= st.primary_rays);
        CHECK_EQ_INT(log.calls, 4 * 2); /* 50x30 in 16-pixel tiles */
        CHECK_EQ_INT(log.total, 8);
        CHECK(log.monotonic);
        if (m == PH_SHADE_SHADED)
            CHECK(st.shadow_rays > 0);
        if (m == PH_SHADE_COST)
            CHECK(st.nodes_visited > 0 && st.primitives_tested > 0 && st.cost_scale > 0.0f);
        free(rgb);
        const char *name = ph_shade_mode_name((ph_shade_mode)m);
        ph_shade_mode back = PH_SHADE_COUNT;
        CHECK(ph_shade_mode_from_name(name, &back) && back == (ph_shade_mode)m);
    }
    ph_shade_mode x = PH_SHADE_DEPTH;
    CHECK(!ph_shade_mode_from_name("shiny", &x) && x == PH_SHADE_DEPTH);
    CHECK(!strcmp(ph_shade_mode_name(PH_SHADE_COUNT), "?"));
    ph_scene_destroy(s);
    ph_demo_scene_release(&d);
}

/* The cost legend: with a fixed scale, the bar's left end is black (cost 0)
 * and its right end the white of the scale, in the bottom rows. */
static void test_cost_legend(void)
{
    ph_demo_scene d;
    CHECK(ph_demo_scene_build(&d, NULL, NULL) == PH_OK);
    ph_scene *s = make_scene(d.meshes, PH_DEMO_MESH_COUNT, PH_RULE_EVEN_ODD);
    ph_render_options o = small(d.camera, PH_SHADE_COST, 200, 100);
    o.cost_scale = 1000.0f;
    ph_render_stats st;
    float *rgb = render(s, d.meshes, PH_DEMO_MESH_COUNT, &o, &st);
    CHECK(rgb != NULL);
    CHECK(st.cost_scale == 1000.0f);
    if (rgb) {
        /* band: pad 2, bar 5 (glyph scale 1 at this height) from the bottom 16 rows */
        const uint32_t bar_y = 100 - 16 + 2 + 2;
        const float *left = pixel(rgb, 200, 200 / 10, bar_y);
        const float *right = pixel(rgb, 200, 200 - 200 / 10 - 1, bar_y);
        CHECK(left[0] < 0.01f && left[1] < 0.01f && left[2] < 0.01f);
        CHECK(right[0] > 0.9f && right[1] > 0.9f);
    }
    free(rgb);
    ph_scene_destroy(s);
    ph_demo_scene_release(&d);
}

/* Argument errors name the problem; an uncommitted scene is a state error. */
static void test_errors(void)
{
    ph_demo_scene d;
    CHECK(ph_demo_scene_build(&d, NULL, NULL) == PH_OK);
    ph_scene *s = make_scene(d.meshes, PH_DEMO_MESH_COUNT, PH_RULE_EVEN_ODD);
    float rgb[3 * 16];
    ph_error err = { 0 };
    ph_render_options o = small(d.camera, PH_SHADE_SHADED, 4, 4);
    CHECK(ph_render(NULL, NULL, 0, &o, rgb, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    CHECK(ph_render(s, NULL, 0, NULL, rgb, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    CHECK(ph_render(s, NULL, 3, &o, rgb, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    ph_render_options bad = o;
    memset(&bad.camera, 0, sizeof bad.camera);
    CHECK(ph_render(s, NULL, 0, &bad, rgb, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    bad = o;
    bad.spp = PH_RENDER_MAX_SPP + 1;
    CHECK(ph_render(s, NULL, 0, &bad, rgb, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "samples");
    bad = o;
    bad.shade = PH_SHADE_COUNT;
    CHECK(ph_render(s, NULL, 0, &bad, rgb, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    bad = o;
    bad.thread_count = -1;
    CHECK(ph_render(s, NULL, 0, &bad, rgb, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    bad = o;
    bad.width = PH_IMAGE_MAX_SIDE + 1;
    CHECK(ph_render(s, NULL, 0, &bad, rgb, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    /* A broken mesh is reported with its index. */
    ph_mesh broken = d.meshes[1];
    uint32_t idx[3] = { 0, 1, 99 };
    broken.corner_vertex = idx;
    ph_mesh two[2] = { d.meshes[0], broken };
    CHECK(ph_render(s, two, 2, &o, rgb, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "mesh 1");
    /* Meshes are optional: without them every face is plain grey, no failure. */
    CHECK(ph_render(s, NULL, 0, &o, rgb, NULL, &err) == PH_OK);
    ph_scene *open_scene = NULL;
    CHECK(ph_scene_create(NULL, &open_scene, NULL) == PH_OK);
    CHECK(ph_render(open_scene, NULL, 0, &o, rgb, NULL, &err) == PH_ERROR_STATE);
    ph_scene_destroy(open_scene);
    CHECK(ph_render_buffer_count(0, 0) == 3u * PH_RENDER_DEFAULT_WIDTH * PH_RENDER_DEFAULT_HEIGHT);
    CHECK(ph_demo_scene_build(NULL, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    ph_demo_scene_release(NULL);
    ph_scene_destroy(s);
    ph_demo_scene_release(&d);
}

typedef struct failing {
    long left; /* allocations that still succeed */
} failing;

static void *fail_alloc(void *user, size_t size)
{
    failing *f = user;
    if (f->left-- <= 0)
        return NULL;
    return malloc(size);
}

static void fail_free(void *user, void *p, size_t size)
{
    (void)user;
    (void)size;
    free(p);
}

/* Building the demo scene fails cleanly at every allocation (the sanitizer
 * build checks that nothing leaks), and succeeds once enough are allowed. */
static void test_demo_allocation_failures(void)
{
    int ok_at = -1;
    for (long n = 0; n < 64 && ok_at < 0; n++) {
        failing f = { n };
        ph_allocator a = { fail_alloc, NULL, fail_free, &f };
        ph_demo_scene d;
        ph_error err = { 0 };
        const ph_status st = ph_demo_scene_build(&d, &a, &err);
        if (st == PH_OK) {
            ok_at = (int)n;
            ph_demo_scene_release(&d);
        } else {
            CHECK(st == PH_ERROR_OUT_OF_MEMORY);
            CHECK(d.meshes[0].positions == NULL && d.meshes[3].positions == NULL);
        }
    }
    CHECK(ok_at > 0);
}

int main(void)
{
    RUN(test_bary_centroid_is_thirds);
    RUN(test_pentagram_rules);
    RUN(test_threads_identical);
    RUN(test_jitter_deterministic);
    RUN(test_every_mode_finite);
    RUN(test_cost_legend);
    RUN(test_errors);
    RUN(test_demo_allocation_failures);
    return test_report();
}
