/*
 * shade.c - the renderer's shading modes. Attributes are interpolated with the
 * weights the hit reports (barycentric for triangles, the fan triangle's for
 * n-gons; DESIGN.md, "weights"), normals renormalised (Phong 1975). Lighting
 * is Lambert's cosine law with one point light and a hard shadow from an
 * any-hit ray (Whitted 1980), offset from the surface along the geometric
 * normal by a distance relative to the coordinates' magnitude (Pharr, Jakob &
 * Humphreys, "Physically Based Rendering", 3rd ed., 3.9.5, for why an offset
 * is needed; the constant here is coarser).
 */
#include "render/internal.h"

#include "polyhit/geom.h"

#include <math.h>
#include <string.h>

#define SHADOW_OFFSET_REL 2e-4f   /* shadow ray origin offset, relative to 1 + max |coordinate| */
#define UV_CHECKS 8.0f            /* checks along u and v in PH_SHADE_UV */
#define DEFAULT_ALBEDO 0.8f       /* faces without any colour */
#define VERTEXCOLOR_NONE 0.5f     /* PH_SHADE_VERTEXCOLOR on meshes without vertex colours */
#define SHAPE_SHADING 0.35f       /* how much |cos| darkens flat-colour modes, so shapes read */

ph_vec3 ph__render_background(void)
{
    return ph_vec3_make(0.035f, 0.04f, 0.055f);
}

float ph__srgb_to_linear(float s)
{
    if (!(s > 0.0f)) return 0.0f;
    if (s >= 1.0f) return 1.0f;
    return s <= 0.04045f ? s / 12.92f : powf((s + 0.055f) / 1.055f, 2.4f);
}

static ph_vec3 data_colour(float r, float g, float b)
{
    return ph_vec3_make(ph__srgb_to_linear(r), ph__srgb_to_linear(g), ph__srgb_to_linear(b));
}

/* The hit as the shading code sees it: three corners with their weights. */
typedef struct surface {
    const ph_mesh *m;      /* NULL when the hit's mesh is unknown */
    uint32_t face;
    uint32_t corner[3];    /* corner indices (into corner_vertex) of the weight triangle */
    float    w[3];         /* weights of those corners, summing to 1 */
    bool     corners_ok;   /* corner[] valid */
    ph_vec3  p;            /* hit point */
    ph_vec3  ng;           /* geometric normal towards the front side */
    ph_vec3  n;            /* shading normal (interpolated, else ng), front side */
    bool     back;         /* the ray sees the back side */
} surface;

static void surface_make(const ph__render_ctx *ctx, const ph_ray *ray, const ph_hit *hit,
                         surface *s)
{
    memset(s, 0, sizeof *s);
    s->p = ph_ray_at(ray, hit->t);
    s->ng = hit->ng;
    s->n = hit->ng;
    s->back = ph_vec3_dot(hit->ng, ray->dir) > 0.0f;
    s->w[0] = 1.0f - hit->u - hit->v;
    s->w[1] = hit->u;
    s->w[2] = hit->v;
    s->face = hit->face_id;
    if (hit->mesh_id >= ctx->mesh_count)
        return;
    const ph_mesh *m = &ctx->meshes[hit->mesh_id];
    if (hit->face_id >= m->face_count)
        return;
    s->m = m;
    const uint32_t c0 = m->face_offsets[hit->face_id];
    const uint32_t deg = m->face_offsets[hit->face_id + 1] - c0;
    const uint32_t fan = deg == 3 ? 0u : hit->fan;
    if ((uint64_t)fan + 2 >= deg)
        return;
    s->corner[0] = c0;
    s->corner[1] = c0 + fan + 1;
    s->corner[2] = c0 + fan + 2;
    s->corners_ok = true;
    if (m->normals) {
        ph_vec3 nv[3];
        bool ok = true;
        for (int k = 0; k < 3 && ok; k++) {
            const uint32_t c = s->corner[k];
            const uint32_t i = m->corner_normal ? m->corner_normal[c] : m->corner_vertex[c];
            ok = i != PH_INDEX_NONE && i < m->normal_count;
            if (ok)
                nv[k] = ph_vec3_make(m->normals[3 * (size_t)i], m->normals[3 * (size_t)i + 1],
                                     m->normals[3 * (size_t)i + 2]);
        }
        if (ok) {
            const ph_vec3 n = ph_interpolate_normal(s->w, 3, nv);
            if (ph_vec3_dot(n, n) > 0.0f)
                s->n = n;
        }
    }
}

/* Interpolated texture coordinates; false when the face has none. */
static bool surface_uv(const surface *s, float uv[2])
{
    const ph_mesh *m = s->m;
    if (!m || !s->corners_ok || !m->uvs)
        return false;
    float a[6];
    for (int k = 0; k < 3; k++) {
        const uint32_t c = s->corner[k];
        const uint32_t i = m->corner_uv ? m->corner_uv[c] : m->corner_vertex[c];
        if (i == PH_INDEX_NONE || i >= m->uv_count)
            return false;
        a[2 * k] = m->uvs[2 * (size_t)i];
        a[2 * k + 1] = m->uvs[2 * (size_t)i + 1];
    }
    ph_interpolate(s->w, 3, a, 2, uv);
    return isfinite(uv[0]) && isfinite(uv[1]);
}

static bool surface_vertex_colour(const surface *s, ph_vec3 *out)
{
    const ph_mesh *m = s->m;
    if (!m || !s->corners_ok || !m->vertex_colors)
        return false;
    float a[9], c[3];
    for (int k = 0; k < 3; k++) {
        const size_t i = m->corner_vertex[s->corner[k]];
        memcpy(a + 3 * k, m->vertex_colors + 3 * i, 3 * sizeof(float));
    }
    ph_interpolate(s->w, 3, a, 3, c);
    *out = ph_vec3_make(c[0], c[1], c[2]);
    return true;
}

static ph_vec3 surface_albedo(const surface *s)
{
    ph_vec3 c;
    if (surface_vertex_colour(s, &c))
        return c;
    const ph_mesh *m = s->m;
    if (m && m->face_colors) {
        const float *f = m->face_colors + 3 * (size_t)s->face;
        return ph_vec3_make(f[0], f[1], f[2]);
    }
    if (m && m->face_material && m->materials) {
        const uint32_t k = m->face_material[s->face];
        if (k != PH_INDEX_NONE && k < m->material_count)
            return ph_vec3_make(m->materials[k].kd[0], m->materials[k].kd[1], m->materials[k].kd[2]);
    }
    return ph_vec3_make(DEFAULT_ALBEDO, DEFAULT_ALBEDO, DEFAULT_ALBEDO);
}

/* |cos| between the view ray and the shading normal, mapped so flat colours
 * keep most of their brightness but curved shapes still read. */
static float shape_factor(const surface *s, const ph_ray *ray)
{
    const float c = fabsf(ph_vec3_dot(s->n, ph_vec3_normalize(ray->dir)));
    return (1.0f - SHAPE_SHADING) + SHAPE_SHADING * c;
}

static uint32_t hash32(uint32_t x)
{
    /* An integer finaliser (murmur3's fmix32, Appleby 2011). */
    x ^= x >> 16;
    x *= 0x85ebca6bu;
    x ^= x >> 13;
    x *= 0xc2b2ae35u;
    x ^= x >> 16;
    return x;
}

static void shade_lit(const ph__render_ctx *ctx, const surface *s,
                      ph__sample_shade *out)
{
    const ph_vec3 albedo = surface_albedo(s);
    /* Two-sided: a surface seen from behind is lit as if its normals faced the viewer. */
    const ph_vec3 ng = s->back ? ph_vec3_scale(s->ng, -1.0f) : s->ng;
    ph_vec3 n = s->back ? ph_vec3_scale(s->n, -1.0f) : s->n;
    out->base = ph_vec3_scale(albedo, ctx->ambient);
    const ph_vec3 to_light = ph_vec3_sub(ctx->light, s->p);
    const float dist = ph_vec3_length(to_light);
    if (!(dist > 0.0f) || !isfinite(dist))
        return;
    const ph_vec3 l = ph_vec3_scale(to_light, 1.0f / dist);
    /* A light below the geometric surface cannot reach it, whatever the
     * interpolated normal says. */
    if (ph_vec3_dot(ng, l) <= 0.0f)
        return;
    const float cosl = ph_vec3_dot(n, l);
    if (!(cosl > 0.0f))
        return;
    out->direct = ph_vec3_scale(albedo, (1.0f - ctx->ambient) * cosl);
    const float mag = fmaxf(fabsf(s->p.x), fmaxf(fabsf(s->p.y), fabsf(s->p.z)));
    const float eps = SHADOW_OFFSET_REL * (1.0f + mag);
    const ph_vec3 org = ph_vec3_add(s->p, ph_vec3_scale(ng, eps));
    out->shadow.org = org;
    out->shadow.dir = ph_vec3_sub(ctx->light, org);
    out->shadow.tmin = 0.0f;
    out->shadow.tmax = 1.0f - 1e-4f; /* stop just short of the light */
    out->needs_shadow = true;
}

static ph_vec3 shade_uv(const ph__render_ctx *ctx, const surface *s, const ph_ray *ray)
{
    float uv[2];
    const float k = shape_factor(s, ray);
    if (surface_uv(s, uv)) {
        const long a = (long)floorf(uv[0] * UV_CHECKS), b = (long)floorf(uv[1] * UV_CHECKS);
        const ph_vec3 c = ((a + b) & 1) ? ph_vec3_make(0.95f, 0.42f, 0.08f) : ph_vec3_make(0.9f, 0.9f, 0.88f);
        return ph_vec3_scale(c, k);
    }
    /* No uvs: world-space checks in the coordinate plane the face is most parallel to. */
    const int axis = ph_dominant_axis(s->ng);
    const float x = axis == 0 ? s->p.y : s->p.x;
    const float y = axis == 2 ? s->p.y : s->p.z;
    const long a = (long)floorf(x / ctx->world_check), b = (long)floorf(y / ctx->world_check);
    const float g = ((a + b) & 1) ? 0.25f : 0.6f;
    return ph_vec3_scale(ph_vec3_make(g, g, g), k);
}

static uint32_t face_hash(const ph_hit *hit)
{
    return hash32(hash32(hit->mesh_id * 0x9e3779b9u + 0x7f4a7c15u) ^ hit->face_id);
}

static ph_vec3 shade_face(const ph_hit *hit, const surface *s, const ph_ray *ray)
{
    const uint32_t h = face_hash(hit);
    /* Keep every channel away from black so neighbouring ids stay distinguishable. */
    const float r = 0.15f + 0.8f * (float)(h & 0xffu) / 255.0f;
    const float g = 0.15f + 0.8f * (float)((h >> 8) & 0xffu) / 255.0f;
    const float b = 0.15f + 0.8f * (float)((h >> 16) & 0xffu) / 255.0f;
    return ph_vec3_scale(ph_vec3_make(r * r, g * g, b * b), shape_factor(s, ray));
}

static ph_vec3 shade_winding(const ph__render_ctx *ctx, const ph_hit *hit, const surface *s)
{
    const int w = hit->winding;
    const int aw = w < 0 ? -w : w;
    const ph_vec3 front = ph_vec3_make(0.05f, 0.22f, 0.85f);
    const ph_vec3 back = ph_vec3_make(0.90f, 0.30f, 0.03f);
    /* |w| = 1 at about half brightness, 2 and more at full, so "inside twice" shows. */
    const float level = aw >= 2 ? 1.0f : 0.4f;
    /* A little brightness from the face id, so that neighbouring faces of the
     * same winding (a polygon in front of a wall) stay apart. */
    const float vary = 0.7f + 0.3f * (float)(face_hash(hit) & 0xffu) / 255.0f;
    /* Unshadowed two-sided Lambert from the light, so shapes and outlines read. */
    const ph_vec3 l = ph_vec3_normalize(ph_vec3_sub(ctx->light, s->p));
    const float lit = 0.45f + 0.55f * fabsf(ph_vec3_dot(s->n, l));
    ph_vec3 c = ph_vec3_scale(w >= 0 ? front : back, level * vary * lit);
    if (aw >= 3) /* three or more windings: whiten a little more per winding */
        c = ph_vec3_add(ph_vec3_scale(c, 0.7f), ph_vec3_make(0.3f, 0.3f, 0.3f));
    return c;
}

void ph__render_shade(const ph__render_ctx *ctx, const ph_ray *ray, const ph_hit *hit,
                      ph__sample_shade *out)
{
    memset(out, 0, sizeof *out);
    if (!(hit->t < INFINITY)) {
        out->base = ph__render_background();
        return;
    }
    surface s;
    surface_make(ctx, ray, hit, &s);
    switch (ctx->shade) {
    case PH_SHADE_SHADED:
        shade_lit(ctx, &s, out);
        return;
    case PH_SHADE_BARY:
        out->base = data_colour(s.w[0], s.w[1], s.w[2]);
        return;
    case PH_SHADE_NORMAL:
        out->base = data_colour(0.5f * (s.n.x + 1.0f), 0.5f * (s.n.y + 1.0f), 0.5f * (s.n.z + 1.0f));
        return;
    case PH_SHADE_UV:
        out->base = shade_uv(ctx, &s, ray);
        return;
    case PH_SHADE_FACE:
        out->base = shade_face(hit, &s, ray);
        return;
    case PH_SHADE_WINDING:
        out->base = shade_winding(ctx, hit, &s);
        return;
    case PH_SHADE_VERTEXCOLOR: {
        ph_vec3 c;
        out->base = surface_vertex_colour(&s, &c)
                        ? c
                        : ph_vec3_make(VERTEXCOLOR_NONE, VERTEXCOLOR_NONE, VERTEXCOLOR_NONE);
        return;
    }
    case PH_SHADE_DEPTH:
    case PH_SHADE_COST:
    case PH_SHADE_COUNT:
        break;
    }
}
