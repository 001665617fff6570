/*
 * cmd_render.c - `polyhit render [MESH] -o out.png`: pictures of what the
 * intersections compute (include/polyhit/render.h), with the built-in demo
 * scene when no mesh is given.
 */
#define _POSIX_C_SOURCE 200809L

#include "cli.h"
#include "commands.h"

#include <polyhit/render.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define RENDER_MAX_SIDE 16384u /* largest width or height the CLI accepts */
#define PROGRESS_WIDTH 40      /* characters of the progress bar */
#define DEFAULT_SPP 4          /* samples a pixel unless --spp says otherwise */

static const char *const render_help =
    "usage: polyhit render [MESH] [-o OUT] [--size WxH] [--shade MODE]\n"
    "                      [--camera \"ex ey ez  lx ly lz  ux uy uz  fov\"] [--spp N]\n"
    "                      [--threads N] [--rule evenodd|nonzero] [--bits 8|16]\n"
    "                      [--quality fast|default|high]\n"
    "                      [--light \"x y z\"] [--cost-scale C] [--seed S]\n"
    "\n"
    "Ray-casts MESH (OBJ, OFF, PLY, STL), or with no MESH the built-in scene: a room\n"
    "of quads, the lecture's triangle with red, green and blue vertices, a convex\n"
    "pentagon, a non-convex arrow and a self-intersecting pentagram, and a smooth\n"
    "torus of quads. One ray a sample; each pixel is the mean of its samples.\n"
    "\n"
    "  -o OUT        output image (default polyhit-render.png); the type follows the\n"
    "                extension: .png (8-bit sRGB, or 16-bit linear with --bits 16),\n"
    "                .ppm (8-bit sRGB), .pfm (32-bit linear floats)\n"
    "  --size WxH    image size in pixels (default 800x500)\n"
    "  --camera C    eye point, look-at point, up direction and vertical field of view\n"
    "                in degrees: 10 numbers. Default: the demo scene's own camera, or\n"
    "                a three-quarter view that frames MESH\n"
    "  --spp N       samples a pixel (default 4, jittered over the pixel, the same for\n"
    "                every run and thread count; 1 is the pixel centre)\n"
    "  --threads N   worker threads (default: all cores); the image does not depend on N\n"
    "  --rule R      fill rule for faces that wind around a point more than once:\n"
    "                evenodd (default, what the crossing test gives) or nonzero\n"
    "  --quality Q   BVH build: fast, default, or high (for static scenes: also tries\n"
    "                splitting large faces into several references); only the cost\n"
    "                mode's image depends on Q\n"
    "  --light P     position of the point light (default: the demo scene's light, or\n"
    "                above and right of the camera)\n"
    "  --cost-scale C  cost mode: the work drawn white (default: the 99.5th percentile\n"
    "                of the image, rounded up to 1, 2 or 5 times a power of ten)\n"
    "  --seed S      varies the jitter of --spp\n"
    "\n"
    "Shading modes (--shade):\n"
    "  shaded       (default) Lambert shading from one point light with hard shadows\n"
    "               (any-hit rays towards the light), interpolated normals where the\n"
    "               mesh has them, vertex colours, else face colours, else materials\n"
    "  bary         the hit's weights (1-u-v, u, v) as red, green, blue: barycentric\n"
    "               coordinates on triangles; on n-gons the weights of corners 0,\n"
    "               fan+1, fan+2 of the fan triangle holding the hit (the fan shows)\n"
    "  normal       the interpolated unit normal n as colour (n + 1) / 2\n"
    "  uv           an orange/white checkerboard of the texture coordinates; faces\n"
    "               without them get grey world-space squares (1/16 of the scene)\n"
    "  depth        distance along the ray: white nearest, dark farthest, black misses\n"
    "  face         one colour per face, from a hash of (mesh, face)\n"
    "  winding      the winding number of the face around the ray: blue front, orange\n"
    "               back; dim for |winding| 1, bright for 2 and more. With --rule\n"
    "               evenodd a point wound twice is outside (the pentagram's centre\n"
    "               shows what is behind it); with nonzero it is inside\n"
    "  cost         BVH nodes visited + primitives tested by each pixel's ray, as a\n"
    "               heat map (black 0, violet, red, orange, white = scale), with a\n"
    "               legend bar and its numbers at the bottom\n"
    "  vertexcolor  per-vertex colours interpolated with the hit's weights, unlit;\n"
    "               meshes without vertex colours are grey\n"
    "\n"
    "On a terminal a progress bar is drawn on stderr; the last line gives the render\n"
    "time and the rays a second. Exit status: 0 written, 1 failed, 2 bad arguments.\n";

typedef struct progress_state {
    bool   tty;
    int    last; /* last drawn width, -1 before the first */
} progress_state;

static void progress_cb(void *user, size_t done, size_t total)
{
    progress_state *p = user;
    if (!p->tty || !total)
        return;
    const int filled = (int)((double)done / (double)total * PROGRESS_WIDTH);
    if (filled == p->last && done != total)
        return;
    p->last = filled;
    char bar[PROGRESS_WIDTH + 1];
    for (int i = 0; i < PROGRESS_WIDTH; i++)
        bar[i] = i < filled ? '#' : '.';
    bar[PROGRESS_WIDTH] = '\0';
    fprintf(stderr, "\rrender [%s] %3d%%", bar, (int)(100.0 * (double)done / (double)total));
    if (done == total)
        fputs("\r\033[K", stderr);
    fflush(stderr);
}

static bool parse_size(const char *s, uint32_t *w, uint32_t *h)
{
    const char *x = strchr(s, 'x');
    if (!x)
        x = strchr(s, 'X');
    if (!x || x == s || !x[1]) {
        cli_error("render", "--size: '%s' is not WIDTHxHEIGHT, e.g. 800x500", s);
        return false;
    }
    char wbuf[32];
    const size_t n = (size_t)(x - s);
    if (n >= sizeof wbuf) {
        cli_error("render", "--size: '%s' is not WIDTHxHEIGHT, e.g. 800x500", s);
        return false;
    }
    memcpy(wbuf, s, n);
    wbuf[n] = '\0';
    uint64_t a, b;
    if (!cli_parse_u64("render", "--size width", wbuf, 1, RENDER_MAX_SIDE, &a) ||
        !cli_parse_u64("render", "--size height", x + 1, 1, RENDER_MAX_SIDE, &b))
        return false;
    *w = (uint32_t)a;
    *h = (uint32_t)b;
    return true;
}

static bool parse_camera(const char *s, ph_camera *cam)
{
    float v[10];
    if (!cli_parse_floats("render", "--camera", s, v, 10))
        return false;
    cam->eye = ph_vec3_make(v[0], v[1], v[2]);
    cam->look = ph_vec3_make(v[3], v[4], v[5]);
    cam->up = ph_vec3_make(v[6], v[7], v[8]);
    cam->fov_deg = v[9];
    /* Check now, so a bad camera is a usage error before any loading. */
    ph_camera_frame frame;
    ph_error err = { 0 };
    if (ph_camera_prepare(cam, 16, 16, &frame, &err) != PH_OK) {
        cli_error("render", "--camera: %s", err.message);
        return false;
    }
    return true;
}

int ph_cmd_render(int argc, char **argv)
{
    const char *mesh_path = NULL, *out_path = "polyhit-render.png", *val;
    bool bad = false, have_camera = false, have_light = false;
    ph_render_options opt;
    memset(&opt, 0, sizeof opt);
    opt.width = PH_RENDER_DEFAULT_WIDTH;
    opt.height = PH_RENDER_DEFAULT_HEIGHT;
    opt.spp = DEFAULT_SPP;
    ph_fill_rule rule = PH_RULE_EVEN_ODD;
    ph_build_quality quality = PH_BUILD_QUALITY_DEFAULT;
    int bits = 8;
    for (int i = 1; i < argc && !bad; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(render_help, stdout);
            return 0;
        } else if (cli_opt(argc, argv, &i, "-o", &val, &bad, "render") ||
                   cli_opt(argc, argv, &i, "--output", &val, &bad, "render")) {
            out_path = val;
        } else if (cli_opt(argc, argv, &i, "--size", &val, &bad, "render")) {
            bad = bad || !parse_size(val, &opt.width, &opt.height);
        } else if (cli_opt(argc, argv, &i, "--shade", &val, &bad, "render")) {
            if (!bad && !ph_shade_mode_from_name(val, &opt.shade)) {
                cli_error("render", "--shade: unknown mode '%s' (shaded, bary, normal, uv, depth, "
                          "face, winding, cost, vertexcolor)", val);
                bad = true;
            }
        } else if (cli_opt(argc, argv, &i, "--camera", &val, &bad, "render")) {
            bad = bad || !parse_camera(val, &opt.camera);
            have_camera = true;
        } else if (cli_opt(argc, argv, &i, "--light", &val, &bad, "render")) {
            float p[3] = { 0.0f, 0.0f, 0.0f }; /* read below even when parsing failed */
            bad = bad || !cli_parse_floats("render", "--light", val, p, 3);
            opt.light = ph_vec3_make(p[0], p[1], p[2]);
            have_light = true;
        } else if (cli_opt(argc, argv, &i, "--spp", &val, &bad, "render")) {
            int spp = 1;
            bad = bad || !cli_parse_int("render", "--spp", val, 1, (int)PH_RENDER_MAX_SPP, &spp);
            opt.spp = (uint32_t)spp;
        } else if (cli_opt(argc, argv, &i, "--threads", &val, &bad, "render")) {
            bad = bad || !cli_parse_int("render", "--threads", val, 1, 4096, &opt.thread_count);
        } else if (cli_opt(argc, argv, &i, "--quality", &val, &bad, "render")) {
            bad = bad || !cli_parse_quality("render", val, &quality);
        } else if (cli_opt(argc, argv, &i, "--rule", &val, &bad, "render")) {
            bad = bad || !cli_parse_rule("render", val, &rule);
        } else if (cli_opt(argc, argv, &i, "--bits", &val, &bad, "render")) {
            if (!bad && (!cli_parse_int("render", "--bits", val, 8, 16, &bits) || (bits != 8 && bits != 16))) {
                if (bits != 8 && bits != 16)
                    cli_error("render", "--bits: '%s' is not 8 or 16", val);
                bad = true;
            }
        } else if (cli_opt(argc, argv, &i, "--cost-scale", &val, &bad, "render")) {
            bad = bad || !cli_parse_float("render", "--cost-scale", val, &opt.cost_scale);
            if (!bad && !(opt.cost_scale > 0.0f)) {
                cli_error("render", "--cost-scale: '%s' is not a positive number", val);
                bad = true;
            }
        } else if (cli_opt(argc, argv, &i, "--seed", &val, &bad, "render")) {
            bad = bad || !cli_parse_u64("render", "--seed", val, 0, UINT64_MAX, &opt.seed);
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("render", "unknown option '%s' (see polyhit render --help)", argv[i]);
            return 2;
        } else if (!mesh_path) {
            mesh_path = argv[i];
        } else {
            cli_error("render", "unexpected argument '%s'", argv[i]);
            return 2;
        }
    }
    if (bad)
        return 2;
    const ph_image_format format = ph_image_format_for_name(out_path);
    if (format == PH_IMAGE_AUTO) {
        cli_error("render", "-o: '%s' does not end in .png, .ppm or .pfm", out_path);
        return 2;
    }
    if (bits == 16 && format != PH_IMAGE_PNG) {
        cli_error("render", "--bits 16 needs a .png output ('%s' is not)", out_path);
        return 2;
    }

    /* The meshes: the demo scene's four, or the one file. */
    ph_demo_scene demo;
    ph_mesh file_mesh;
    memset(&demo, 0, sizeof demo);
    memset(&file_mesh, 0, sizeof file_mesh);
    const ph_mesh *meshes;
    size_t mesh_count;
    ph_error err = { 0 };
    if (mesh_path) {
        if (!cli_load_mesh("render", mesh_path, &file_mesh))
            return 1;
        meshes = &file_mesh;
        mesh_count = 1;
        if (!have_camera)
            opt.camera = ph_camera_frame_box(cli_mesh_bounds(&file_mesh), ph_vec3_make(0, 0, 0), 40.0f,
                                             (float)opt.width / (float)opt.height);
    } else {
        if (ph_demo_scene_build(&demo, NULL, &err) != PH_OK) {
            cli_error_record("render", &err);
            return 1;
        }
        meshes = demo.meshes;
        mesh_count = PH_DEMO_MESH_COUNT;
        if (!have_camera)
            opt.camera = demo.camera;
        if (!have_light) {
            opt.light = demo.light;
            have_light = true;
        }
    }
    opt.has_light = have_light;

    int rc = 1;
    ph_scene *scene = NULL;
    float *rgb = NULL;
    ph_scene_options sopt;
    memset(&sopt, 0, sizeof sopt);
    sopt.rule = rule;
    sopt.quality = quality;
    sopt.thread_count = opt.thread_count;
    if (ph_scene_create(&sopt, &scene, &err) != PH_OK)
        goto fail;
    for (size_t m = 0; m < mesh_count; m++)
        if (ph_scene_add_mesh_shared(scene, &meshes[m], NULL, &err) != PH_OK) /* they outlive the commit */
            goto fail;
    const double t0 = cli_now_ms();
    if (ph_scene_commit(scene, &err) != PH_OK)
        goto fail;
    const double build_ms = cli_now_ms() - t0;
    const size_t floats = ph_render_buffer_count(opt.width, opt.height);
    rgb = floats ? malloc(floats * sizeof *rgb) : NULL;
    if (!rgb) {
        cli_error("render", "out of memory for a %ux%u image", (unsigned)opt.width, (unsigned)opt.height);
        goto done;
    }
    progress_state prog = { isatty(STDERR_FILENO) != 0, -1 };
    opt.progress = progress_cb;
    opt.progress_user = &prog;
    ph_render_stats stats;
    const double t1 = cli_now_ms();
    if (ph_render(scene, meshes, mesh_count, &opt, rgb, &stats, &err) != PH_OK)
        goto fail;
    const double render_ms = cli_now_ms() - t1;
    if (ph_image_write(out_path, format, rgb, opt.width, opt.height, bits, &err) != PH_OK)
        goto fail;
    const double rays = (double)(stats.primary_rays + stats.shadow_rays);
    char extra[96] = "";
    if (opt.shade == PH_SHADE_COST)
        snprintf(extra, sizeof extra, ", cost scale %g (nodes + primitives a ray)", (double)stats.cost_scale);
    fprintf(stderr, "polyhit render: %s %ux%u, %s, %u spp: %.0f ms (scene build %.0f ms), "
            "%.2f Mrays/s (%llu primary + %llu shadow rays)%s\n",
            out_path, (unsigned)opt.width, (unsigned)opt.height, ph_shade_mode_name(opt.shade),
            (unsigned)(opt.spp ? opt.spp : 1), render_ms, build_ms,
            render_ms > 0.0 ? rays / (render_ms * 1e3) : 0.0,
            (unsigned long long)stats.primary_rays, (unsigned long long)stats.shadow_rays, extra);
    rc = 0;
    goto done;
fail:
    cli_error_record("render", &err);
done:
    free(rgb);
    ph_scene_destroy(scene);
    ph_mesh_destroy(&file_mesh);
    ph_demo_scene_release(&demo);
    return rc;
}
