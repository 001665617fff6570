/*
 * render.c - the renderer's driver: image tiles over OpenMP threads, one batch
 * of primary rays per tile and sample, supersampling with jitter drawn from a
 * counter-based generator (Salmon, Moraes, Dror & Shaw, "Parallel random
 * numbers: as easy as 1, 2, 3", SC 2011: a hash of the sample's coordinates
 * instead of a sequential stream, so that no result depends on the order in
 * which threads take tiles), and the post-passes of the depth and cost modes
 * with the cost legend's colour bar and digits.
 */
#include "render/internal.h"

#include "polyhit/geom.h"
#include "polyhit/image.h"

#include "core/internal.h"

#include <math.h>
#include <string.h>

#ifdef PH_HAVE_OPENMP
#  include <omp.h>
#endif

#define TILE_PIXELS (PH_RENDER_TILE * PH_RENDER_TILE)
#define DEFAULT_AMBIENT 0.12f     /* ambient fraction of PH_SHADE_SHADED */
#define DEPTH_FAR_GREY 0.06f      /* linear grey of the farthest hit in PH_SHADE_DEPTH */
#define LIGHT_RIGHT 0.6f          /* default light: right of the camera, in view distances */
#define LIGHT_UP 0.9f             /* default light: above the camera, in view distances */
#define WORLD_CHECKS 16.0f        /* PH_SHADE_UV without uvs: checks along the meshes' box diagonal */
#define COST_QUANTILE 0.995       /* automatic cost scale: this fraction of pixels is below it */
#define COST_BINS 4096            /* histogram bins for that quantile */

/* ------------------------------------------------------------------ names */

static const char *const mode_names[PH_SHADE_COUNT] = {
    "shaded", "bary", "normal", "uv", "depth", "face", "winding", "cost", "vertexcolor"
};

const char *ph_shade_mode_name(ph_shade_mode mode)
{
    return (unsigned)mode < PH_SHADE_COUNT ? mode_names[mode] : "?";
}

bool ph_shade_mode_from_name(const char *name, ph_shade_mode *mode)
{
    if (!name || !mode)
        return false;
    for (unsigned i = 0; i < PH_SHADE_COUNT; i++)
        if (!strcmp(name, mode_names[i])) {
            *mode = (ph_shade_mode)i;
            return true;
        }
    return false;
}

size_t ph_render_buffer_count(uint32_t width, uint32_t height)
{
    size_t n;
    if (!width) width = PH_RENDER_DEFAULT_WIDTH;
    if (!height) height = PH_RENDER_DEFAULT_HEIGHT;
    if (!ph__mul_size(width, height, &n) || !ph__mul_size(n, 3, &n))
        return 0;
    return n;
}

/* ---------------------------------------------------------------- jitter */

static uint64_t mix64(uint64_t z)
{
    /* splitmix64's finaliser (Steele, Lea & Flood, OOPSLA 2014). */
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* Two uniform numbers in [0, 1) for sample s of pixel (x, y). */
static void jitter(uint64_t seed, uint32_t x, uint32_t y, uint32_t s, float *jx, float *jy)
{
    const uint64_t key = mix64(seed + 0x9e3779b97f4a7c15ull) ^ ((uint64_t)y << 32 | x);
    const uint64_t h = mix64(mix64(key) + (uint64_t)s * 0xd1b54a32d192ed03ull);
    *jx = (float)(h >> 40) * (1.0f / 16777216.0f);
    *jy = (float)((h >> 16) & 0xffffffu) * (1.0f / 16777216.0f);
}

/* ------------------------------------------------------------- heat map */

ph_vec3 ph__render_heat(float x)
{
    /* Anchors chosen in display (sRGB) space: black, violet, red, orange, pale yellow. */
    static const float anchors[5][3] = {
        { 0.00f, 0.00f, 0.00f }, { 0.35f, 0.05f, 0.55f }, { 0.85f, 0.12f, 0.20f },
        { 1.00f, 0.60f, 0.05f }, { 1.00f, 1.00f, 0.80f }
    };
    if (!(x > 0.0f)) x = 0.0f;
    if (x > 1.0f) x = 1.0f;
    const float f = x * 4.0f;
    int i = (int)f;
    if (i > 3) i = 3;
    const float a = f - (float)i;
    float c[3];
    for (int k = 0; k < 3; k++)
        c[k] = ph__srgb_to_linear(anchors[i][k] * (1.0f - a) + anchors[i + 1][k] * a);
    return ph_vec3_make(c[0], c[1], c[2]);
}

/* 3 x 5 glyphs for the legend: digits and '.', one row a byte, bit 2 leftmost. */
static const uint8_t glyphs[11][5] = {
    { 7, 5, 5, 5, 7 }, { 2, 6, 2, 2, 7 }, { 7, 1, 7, 4, 7 }, { 7, 1, 3, 1, 7 },
    { 5, 5, 7, 1, 1 }, { 7, 4, 7, 1, 7 }, { 7, 4, 7, 5, 7 }, { 7, 1, 1, 2, 2 },
    { 7, 5, 7, 5, 7 }, { 7, 5, 7, 1, 7 }, { 0, 0, 0, 0, 2 }
};

static void put_pixel(float *rgb, uint32_t w, uint32_t h, long x, long y, ph_vec3 c)
{
    if (x < 0 || y < 0 || x >= (long)w || y >= (long)h)
        return;
    float *p = rgb + 3 * ((size_t)y * w + (size_t)x);
    p[0] = c.x; p[1] = c.y; p[2] = c.z;
}

static void fill_rect(float *rgb, uint32_t w, uint32_t h, long x0, long y0, long x1, long y1,
                      ph_vec3 c)
{
    for (long y = y0; y < y1; y++)
        for (long x = x0; x < x1; x++)
            put_pixel(rgb, w, h, x, y, c);
}

/* Writes text (digits and '.') centred on cx with its top at y; glyph pixels
 * are `scale` image pixels wide. */
static void draw_text(float *rgb, uint32_t w, uint32_t h, const char *text, long cx, long y,
                      long scale, ph_vec3 c)
{
    const long n = (long)strlen(text);
    const long adv = 4 * scale;
    long x = cx - (n * adv - scale) / 2;
    for (const char *t = text; *t; t++, x += adv) {
        const int g = *t == '.' ? 10 : (*t >= '0' && *t <= '9' ? *t - '0' : -1);
        if (g < 0)
            continue;
        for (long row = 0; row < 5; row++)
            for (long col = 0; col < 3; col++)
                if (glyphs[g][row] & (4 >> col))
                    fill_rect(rgb, w, h, x + col * scale, y + row * scale, x + (col + 1) * scale,
                              y + (row + 1) * scale, c);
    }
}

/* Appends the decimal digits of v to buf at *len (buf has room for 24). */
static void append_uint(char *buf, size_t *len, unsigned long v)
{
    char rev[24];
    size_t k = 0;
    do {
        rev[k++] = (char)('0' + v % 10);
        v /= 10;
    } while (v > 0 && k < sizeof rev);
    while (k > 0)
        buf[(*len)++] = rev[--k];
}

/* A legend number: integers as such, others with one decimal. buf holds 48. */
static void format_number(float v, char buf[48])
{
    size_t len = 0;
    if (!(v >= 0.0f) || v > 1e9f)
        v = 0.0f;
    const unsigned long tenths = (unsigned long)floorf(v * 10.0f + 0.5f);
    append_uint(buf, &len, tenths / 10);
    if (tenths % 10 != 0 && v < 100.0f) {
        buf[len++] = '.';
        buf[len++] = (char)('0' + tenths % 10);
    }
    buf[len] = '\0';
}

void ph__render_draw_legend(float *rgb, uint32_t w, uint32_t h, float scale)
{
    if (w < 64 || h < 48)
        return;
    const long s = h >= 400 ? 3 : h >= 200 ? 2 : 1;        /* glyph pixel size */
    const long pad = 2 * s, bar_h = 5 * s, text_h = 5 * s;
    const long band = pad + bar_h + pad + text_h + pad;
    const long y0 = (long)h - band;
    const long x0 = (long)w / 10, x1 = (long)w - (long)w / 10;
    fill_rect(rgb, w, h, 0, y0, (long)w, (long)h, ph_vec3_make(0.01f, 0.01f, 0.012f));
    for (long x = x0; x < x1; x++) {
        const ph_vec3 c = ph__render_heat((float)(x - x0) / (float)(x1 - x0 - 1));
        fill_rect(rgb, w, h, x, y0 + pad, x + 1, y0 + pad + bar_h, c);
    }
    const ph_vec3 white = ph_vec3_make(0.9f, 0.9f, 0.9f);
    char buf[48];
    const long ty = y0 + pad + bar_h + pad;
    const float vals[3] = { 0.0f, 0.5f * scale, scale };
    const long xs[3] = { x0, (x0 + x1) / 2, x1 - 1 };
    for (int k = 0; k < 3; k++) {
        format_number(vals[k], buf);
        fill_rect(rgb, w, h, xs[k], y0 + pad + bar_h, xs[k] + s, y0 + pad + bar_h + pad, white);
        draw_text(rgb, w, h, buf, xs[k], ty, s, white);
    }
}

/* The smallest 1, 2 or 5 times a power of ten that is >= x (x > 0). */
static float round_scale(float x)
{
    if (!(x > 0.0f) || !isfinite(x))
        return 1.0f;
    const float p = powf(10.0f, floorf(log10f(x)));
    const float m[4] = { 1.0f, 2.0f, 5.0f, 10.0f };
    for (int i = 0; i < 4; i++)
        if (m[i] * p >= x * (1.0f - 1e-6f))
            return m[i] * p;
    return 10.0f * p;
}

/* ------------------------------------------------------------- the tiles */

typedef struct tile_buf {
    ph_ray           rays[TILE_PIXELS];
    ph_hit           hits[TILE_PIXELS];
    ph__sample_shade shade[TILE_PIXELS];
    ph_ray           shadow[TILE_PIXELS];
    uint8_t          occluded[TILE_PIXELS];
    uint16_t         shadow_of[TILE_PIXELS]; /* pixel of each shadow ray */
    double           accum[3 * TILE_PIXELS];
    uint64_t         shadow_rays, hits_count, nodes, prims;
} tile_buf;

static void render_tile(const ph__render_ctx *ctx, size_t tile, tile_buf *b, float *rgb)
{
    const uint32_t tiles_x = (ctx->width + PH_RENDER_TILE - 1) / PH_RENDER_TILE;
    const uint32_t tx0 = (uint32_t)(tile % tiles_x) * PH_RENDER_TILE;
    const uint32_t ty0 = (uint32_t)(tile / tiles_x) * PH_RENDER_TILE;
    const uint32_t tw = ctx->width - tx0 < PH_RENDER_TILE ? ctx->width - tx0 : PH_RENDER_TILE;
    const uint32_t th = ctx->height - ty0 < PH_RENDER_TILE ? ctx->height - ty0 : PH_RENDER_TILE;
    const size_t n = (size_t)tw * th;
    memset(b->accum, 0, sizeof b->accum);
    for (uint32_t s = 0; s < ctx->spp; s++) {
        for (size_t i = 0; i < n; i++) {
            const uint32_t x = tx0 + (uint32_t)(i % tw), y = ty0 + (uint32_t)(i / tw);
            float jx = 0.5f, jy = 0.5f;
            if (ctx->spp > 1)
                jitter(ctx->seed, x, y, s, &jx, &jy);
            b->rays[i] = ph_camera_ray(&ctx->frame, ctx->width, ctx->height, (float)x + jx,
                                       (float)y + jy);
        }
        if (ctx->shade == PH_SHADE_COST) {
            for (size_t i = 0; i < n; i++) {
                ph_trace_stats st = { 0, 0, 0, 0 };
                ph_scene_intersect_ex(ctx->scene, &b->rays[i], PH_TRACE_CLOSEST, &b->hits[i], &st);
                b->nodes += st.nodes_visited;
                b->prims += st.primitives_tested;
                b->accum[3 * i] += (double)(st.nodes_visited + st.primitives_tested);
                b->hits_count += b->hits[i].t < INFINITY;
            }
            continue;
        }
        ph_scene_intersect_batch(ctx->scene, b->rays, n, b->hits, 1);
        if (ctx->shade == PH_SHADE_DEPTH) {
            for (size_t i = 0; i < n; i++)
                if (b->hits[i].t < INFINITY) {
                    b->accum[3 * i] += b->hits[i].t;
                    b->accum[3 * i + 1] += 1.0;
                    b->hits_count++;
                }
            continue;
        }
        size_t ns = 0;
        for (size_t i = 0; i < n; i++) {
            b->hits_count += b->hits[i].t < INFINITY;
            ph__render_shade(ctx, &b->rays[i], &b->hits[i], &b->shade[i]);
            if (b->shade[i].needs_shadow) {
                b->shadow[ns] = b->shade[i].shadow;
                b->shadow_of[ns++] = (uint16_t)i;
            }
        }
        if (ns) {
            ph_scene_occluded_batch(ctx->scene, b->shadow, ns, b->occluded, 1);
            b->shadow_rays += ns;
        }
        for (size_t k = 0; k < ns; k++)
            if (b->occluded[k])
                b->shade[b->shadow_of[k]].direct = ph_vec3_make(0, 0, 0);
        for (size_t i = 0; i < n; i++) {
            const ph__sample_shade *sh = &b->shade[i];
            b->accum[3 * i] += (double)sh->base.x + (double)sh->direct.x;
            b->accum[3 * i + 1] += (double)sh->base.y + (double)sh->direct.y;
            b->accum[3 * i + 2] += (double)sh->base.z + (double)sh->direct.z;
        }
    }
    /* Depth and cost keep raw sums (divided by the post-pass); colours their mean. */
    const double scale = (ctx->shade == PH_SHADE_DEPTH) ? 1.0 : 1.0 / (double)ctx->spp;
    for (size_t i = 0; i < n; i++) {
        const uint32_t x = tx0 + (uint32_t)(i % tw), y = ty0 + (uint32_t)(i / tw);
        float *p = rgb + 3 * ((size_t)y * ctx->width + x);
        for (int k = 0; k < 3; k++)
            p[k] = (float)(b->accum[3 * i + k] * scale);
    }
}

static void post_depth(float *rgb, size_t pixels, uint32_t spp)
{
    float near = INFINITY, far = -INFINITY;
    for (size_t i = 0; i < pixels; i++)
        if (rgb[3 * i + 1] > 0.0f) {
            const float t = rgb[3 * i] / rgb[3 * i + 1];
            near = fminf(near, t);
            far = fmaxf(far, t);
        }
    const float range = far > near ? far - near : 1.0f;
    for (size_t i = 0; i < pixels; i++) {
        float g = 0.0f;
        if (rgb[3 * i + 1] > 0.0f) {
            const float t = rgb[3 * i] / rgb[3 * i + 1];
            const float cover = rgb[3 * i + 1] / (float)spp;
            g = cover * (1.0f - (1.0f - DEPTH_FAR_GREY) * (t - near) / range);
        }
        rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = g;
    }
}

static float post_cost(float *rgb, uint32_t w, uint32_t h, float scale)
{
    const size_t pixels = (size_t)w * h;
    if (!(scale > 0.0f)) {
        /* A high quantile rather than the maximum: a few pixels grazing many
         * boxes would otherwise leave the rest of the picture dark. */
        float mx = 0.0f;
        for (size_t i = 0; i < pixels; i++)
            mx = fmaxf(mx, rgb[3 * i]);
        float q = mx;
        if (mx > 0.0f) {
            size_t hist[COST_BINS];
            memset(hist, 0, sizeof hist);
            for (size_t i = 0; i < pixels; i++) {
                size_t bin = (size_t)(rgb[3 * i] / mx * (float)COST_BINS);
                hist[bin < COST_BINS ? bin : COST_BINS - 1]++;
            }
            const size_t limit = (size_t)ceil((double)pixels * COST_QUANTILE);
            size_t below = 0;
            for (size_t bin = 0; bin < COST_BINS; bin++) {
                below += hist[bin];
                if (below >= limit) {
                    q = mx * (float)(bin + 1) / (float)COST_BINS;
                    break;
                }
            }
        }
        scale = round_scale(q);
    }
    for (size_t i = 0; i < pixels; i++) {
        const ph_vec3 c = ph__render_heat(rgb[3 * i] / scale);
        rgb[3 * i] = c.x; rgb[3 * i + 1] = c.y; rgb[3 * i + 2] = c.z;
    }
    ph__render_draw_legend(rgb, w, h, scale);
    return scale;
}

/* ---------------------------------------------------------------- driver */

static int resolve_threads(int requested)
{
#ifdef PH_HAVE_OPENMP
    return requested > 0 ? requested : omp_get_max_threads();
#else
    (void)requested;
    return 1;
#endif
}

ph_status ph_render(const ph_scene *scene, const ph_mesh *meshes, size_t mesh_count,
                    const ph_render_options *options, float *rgb, ph_render_stats *stats,
                    ph_error *err)
{
    if (!scene || !options || !rgb)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_render: NULL scene, options or image");
    if (!meshes && mesh_count)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_render: NULL meshes with a mesh count of %zu",
                             mesh_count);
    ph_scene_stats sst;
    ph_status st = ph_scene_get_stats(scene, &sst, err);
    if (st != PH_OK)
        return st;
    ph__render_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    ctx.scene = scene;
    ctx.meshes = meshes;
    ctx.mesh_count = mesh_count;
    ctx.width = options->width ? options->width : PH_RENDER_DEFAULT_WIDTH;
    ctx.height = options->height ? options->height : PH_RENDER_DEFAULT_HEIGHT;
    ctx.spp = options->spp ? options->spp : 1;
    ctx.seed = options->seed;
    ctx.shade = options->shade;
    ctx.ambient = options->ambient > 0.0f ? options->ambient : DEFAULT_AMBIENT;
    if (ctx.width > PH_IMAGE_MAX_SIDE || ctx.height > PH_IMAGE_MAX_SIDE)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "image size %ux%u is larger than %u on a side",
                             (unsigned)ctx.width, (unsigned)ctx.height, (unsigned)PH_IMAGE_MAX_SIDE);
    if (ctx.spp > PH_RENDER_MAX_SPP)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "%u samples a pixel is more than %u",
                             (unsigned)ctx.spp, (unsigned)PH_RENDER_MAX_SPP);
    if (!ph_render_buffer_count(ctx.width, ctx.height))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "image size %ux%u overflows memory sizes",
                             (unsigned)ctx.width, (unsigned)ctx.height);
    if ((unsigned)ctx.shade >= PH_SHADE_COUNT)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "shading mode %d is unknown", (int)ctx.shade);
    if (options->thread_count < 0)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "thread count %d is negative", options->thread_count);
    if (!(ctx.ambient < 1.0f))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ambient %g is not in [0, 1)", (double)ctx.ambient);
    if (!(options->cost_scale >= 0.0f) || !isfinite(options->cost_scale))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "cost scale %g is not a finite number >= 0",
                             (double)options->cost_scale);
    st = ph_camera_prepare(&options->camera, ctx.width, ctx.height, &ctx.frame, err);
    if (st != PH_OK)
        return st;
    for (size_t i = 0; i < mesh_count; i++) {
        st = ph_mesh_validate(&meshes[i], err);
        if (st != PH_OK) {
            if (err) {
                char msg[PH_ERROR_MESSAGE_SIZE];
                memcpy(msg, err->message, sizeof msg);
                msg[sizeof msg - 1] = '\0';
                ph__error_set(err, st, "mesh %zu: %.200s", i, msg);
            }
            return st;
        }
    }
    ctx.world_check = 1.0f;
    {
        ph_vec3 lo = { INFINITY, INFINITY, INFINITY }, hi = { -INFINITY, -INFINITY, -INFINITY };
        for (size_t m = 0; m < mesh_count; m++)
            for (size_t v = 0; v < meshes[m].vertex_count; v++) {
                const float *p = meshes[m].positions + 3 * v;
                if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
                    continue;
                lo = ph_vec3_make(fminf(lo.x, p[0]), fminf(lo.y, p[1]), fminf(lo.z, p[2]));
                hi = ph_vec3_make(fmaxf(hi.x, p[0]), fmaxf(hi.y, p[1]), fmaxf(hi.z, p[2]));
            }
        const float diag = ph_vec3_length(ph_vec3_sub(hi, lo));
        if (diag > 0.0f && isfinite(diag))
            ctx.world_check = round_scale(diag / WORLD_CHECKS);
    }
    if (options->has_light) {
        ctx.light = options->light;
        if (!ph_vec3_is_finite(ctx.light))
            return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "light position is not finite");
    } else {
        const ph_camera *c = &options->camera;
        const float dist = ph_vec3_length(ph_vec3_sub(c->look, c->eye));
        const ph_vec3 up = ph_vec3_scale(ph_vec3_normalize(ctx.frame.down), -1.0f);
        const ph_vec3 right = ph_vec3_normalize(ctx.frame.right);
        ctx.light = ph_vec3_add(c->eye, ph_vec3_add(ph_vec3_scale(right, LIGHT_RIGHT * dist),
                                                    ph_vec3_scale(up, LIGHT_UP * dist)));
    }

    const size_t tiles_x = (ctx.width + PH_RENDER_TILE - 1) / PH_RENDER_TILE;
    const size_t tiles_y = (ctx.height + PH_RENDER_TILE - 1) / PH_RENDER_TILE;
    const size_t tiles = tiles_x * tiles_y;
    int threads = resolve_threads(options->thread_count);
    if ((size_t)threads > tiles)
        threads = (int)tiles;
    tile_buf *bufs = ph__calloc_array(NULL, (size_t)threads, sizeof *bufs);
    if (!bufs)
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory for %d tile buffers", threads);

    size_t done = 0;
#ifdef PH_HAVE_OPENMP
#  pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
#endif
    for (size_t t = 0; t < tiles; t++) {
#ifdef PH_HAVE_OPENMP
        tile_buf *b = &bufs[omp_get_thread_num()];
#else
        tile_buf *b = &bufs[0];
#endif
        render_tile(&ctx, t, b, rgb);
        if (options->progress) {
#ifdef PH_HAVE_OPENMP
#  pragma omp critical(ph_render_progress)
#endif
            {
                done++;
                options->progress(options->progress_user, done, tiles);
            }
        }
    }

    ph_render_stats rs;
    memset(&rs, 0, sizeof rs);
    rs.width = ctx.width;
    rs.height = ctx.height;
    rs.primary_rays = (uint64_t)ctx.width * ctx.height * ctx.spp;
    for (int i = 0; i < threads; i++) {
        rs.shadow_rays += bufs[i].shadow_rays;
        rs.hits += bufs[i].hits_count;
        rs.nodes_visited += bufs[i].nodes;
        rs.primitives_tested += bufs[i].prims;
    }
    ph__free(NULL, bufs, (size_t)threads * sizeof *bufs);
    if (ctx.shade == PH_SHADE_DEPTH)
        post_depth(rgb, (size_t)ctx.width * ctx.height, ctx.spp);
    else if (ctx.shade == PH_SHADE_COST)
        rs.cost_scale = post_cost(rgb, ctx.width, ctx.height, options->cost_scale);
    if (stats)
        *stats = rs;
    return PH_OK;
}
