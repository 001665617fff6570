/*
 * raygen.c - reproducible ray sets. Every ray's random numbers come from a
 * counter-based generator (splitmix64 of seed and ray index; Steele, Lea &
 * Flood, OOPSLA 2014), so rays do not depend on order or threads. Uniform
 * points on a sphere by Marsaglia's normal-free method of z uniform in [-1, 1]
 * (Archimedes' hat-box theorem); cosine-weighted hemisphere directions by
 * Malley's method (Pharr, Jakob & Humphreys, "Physically Based Rendering",
 * 4th ed., 13.6.3).
 */
#include "polyhit/raygen.h"
#include "polyhit/camera.h"
#include "polyhit/geom.h"

#include "core/internal.h"

#include <math.h>
#include <string.h>

#define PH_TWO_PI 6.28318530717958647692
#define PH_DIFFUSE_TRIES 64        /* rounds of primary rays before giving up on a missing scene */
#define PH_DIFFUSE_EPSILON 1e-5f   /* tmin of a bounce, relative to the box diagonal */
#define PH_RANDOM_SPHERE_SCALE 1.5f /* radius of the origin sphere / bounding-sphere radius */
#define PH_PRIMARY_FOV_DEG 40.0f   /* vertical field of view of the primary-ray camera */
#define PH_PRIMARY_OVERFILL 3.0f   /* the box's projected half-extent / the image's: a close view */

typedef struct rng {
    uint64_t state;
} rng;

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static rng rng_for(uint64_t seed, uint64_t stream, uint64_t index)
{
    uint64_t s = seed ^ (stream * 0xd1b54a32d192ed03ULL);
    rng r;
    s += index * 0x9e3779b97f4a7c15ULL;
    r.state = splitmix(&s);
    return r;
}

/* Uniform in [0, 1). */
static double uniform(rng *r)
{
    return (double)(splitmix(&r->state) >> 11) * (1.0 / 9007199254740992.0);
}

static ph_vec3 sphere_point(rng *r)
{
    const double z = 2.0 * uniform(r) - 1.0, phi = PH_TWO_PI * uniform(r);
    const double s = sqrt(1.0 - z * z);
    return ph_vec3_make((float)(s * cos(phi)), (float)(s * sin(phi)), (float)z);
}

const char *ph_ray_kind_name(ph_ray_kind kind)
{
    switch (kind) {
    case PH_RAYS_PRIMARY: return "primary";
    case PH_RAYS_RANDOM: return "random";
    case PH_RAYS_DIFFUSE: return "diffuse";
    }
    return "unknown";
}

static bool box_ok(ph_aabb b)
{
    return ph_vec3_is_finite(b.lo) && ph_vec3_is_finite(b.hi) && b.lo.x <= b.hi.x &&
           b.lo.y <= b.hi.y && b.lo.z <= b.hi.z;
}

/* A close view of the box: the three-quarter view direction of
 * ph_camera_frame_box, but the distance fitted to the box's corners as the
 * camera sees them (not to its bounding sphere, which leaves most of the image
 * empty), so that the box's projection overfills the image by
 * PH_PRIMARY_OVERFILL and most rays meet the mesh, as a renderer's close-up
 * does. The eye stays in front of every corner. */
static ph_camera close_camera(ph_aabb bounds)
{
    ph_camera cam = ph_camera_frame_box(bounds, ph_vec3_make(0, 0, 0), PH_PRIMARY_FOV_DEG, 1.0f);
    const ph_vec3 c = cam.look;
    const ph_vec3 f = ph_vec3_normalize(ph_vec3_sub(cam.look, cam.eye));
    const ph_vec3 r = ph_vec3_normalize(ph_vec3_cross(f, cam.up));
    const ph_vec3 u = ph_vec3_cross(r, f);
    const double tan_half = tan(PH_PRIMARY_FOV_DEG * 3.14159265358979323846 / 360.0) * PH_PRIMARY_OVERFILL;
    double dist = 0.0, front = 0.0;
    for (int k = 0; k < 8; k++) {
        const ph_vec3 p = ph_vec3_make(k & 1 ? bounds.hi.x : bounds.lo.x, k & 2 ? bounds.hi.y : bounds.lo.y,
                                       k & 4 ? bounds.hi.z : bounds.lo.z);
        const ph_vec3 q = ph_vec3_sub(p, c);
        const double x = fabs((double)ph_vec3_dot(q, r)), y = fabs((double)ph_vec3_dot(q, u));
        const double z = ph_vec3_dot(q, f);
        dist = fmax(dist, fmax(x, y) / tan_half - z);
        front = fmax(front, -z);
    }
    dist = fmax(dist, 1.01 * front);
    if (dist > 0.0 && isfinite(dist))
        cam.eye = ph_vec3_sub(c, ph_vec3_scale(f, (float)dist));
    return cam;
}

/* Primary rays number `first` .. `first + count` of an endless sequence of
 * square images (side x side pixels), each image jittered afresh. */
static ph_status primary_rays(ph_aabb bounds, size_t first, size_t count, size_t side, uint64_t seed,
                              ph_ray *rays, ph_error *err)
{
    const ph_camera cam = close_camera(bounds);
    ph_camera_frame frame;
    const uint32_t s = (uint32_t)side;
    ph_status st = ph_camera_prepare(&cam, s, s, &frame, err);
    if (st != PH_OK)
        return st;
    for (size_t i = 0; i < count; i++) {
        const size_t k = first + i, pixel = k % (side * side);
        rng r = rng_for(seed, 1, k);
        const float px = (float)(pixel % side) + (float)uniform(&r);
        const float py = (float)(pixel / side) + (float)uniform(&r);
        rays[i] = ph_camera_ray(&frame, s, s, px, py);
    }
    return PH_OK;
}

ph_status ph_rays_generate(ph_ray_kind kind, const ph_scene *scene, ph_aabb bounds, size_t count,
                           uint64_t seed, ph_ray *rays, int thread_count, ph_error *err)
{
    if (count == 0)
        return PH_OK;
    if (!rays)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_rays_generate: NULL rays");
    if (!box_ok(bounds))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "the bounding box is empty or not finite");
    size_t side = (size_t)ceil(sqrt((double)count));
    if (side > 65536)
        side = 65536;
    const ph_vec3 c = ph_vec3_scale(ph_vec3_add(bounds.lo, bounds.hi), 0.5f);
    const ph_vec3 ext = ph_vec3_sub(bounds.hi, bounds.lo);
    float radius = 0.5f * ph_vec3_length(ext);
    if (!(radius > 0.0f))
        radius = 1.0f;
    switch (kind) {
    case PH_RAYS_PRIMARY:
        return primary_rays(bounds, 0, count, side, seed, rays, err);
    case PH_RAYS_RANDOM:
        for (size_t i = 0; i < count; i++) {
            rng r = rng_for(seed, 2, i);
            const ph_vec3 o = ph_vec3_add(c, ph_vec3_scale(sphere_point(&r), PH_RANDOM_SPHERE_SCALE * radius));
            const ph_vec3 t = ph_vec3_make(bounds.lo.x + ext.x * (float)uniform(&r),
                                           bounds.lo.y + ext.y * (float)uniform(&r),
                                           bounds.lo.z + ext.z * (float)uniform(&r));
            ph_ray ray = { o, 0.0f, ph_vec3_normalize(ph_vec3_sub(t, o)), INFINITY };
            rays[i] = ray;
        }
        return PH_OK;
    case PH_RAYS_DIFFUSE:
        break;
    default:
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "unknown ray kind %d", (int)kind);
    }
    if (!scene)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "diffuse rays need a committed scene");
    /* Trace primary rays in chunks into the output array's tail, turning each hit
     * into a bounce at the front; repeat with fresh pixels until count bounces. */
    enum { CHUNK = 1024 }; /* rays a round; the two arrays below take 68 KiB of stack */
    ph_ray prim[CHUNK];
    ph_hit hits[CHUNK];
    const float eps = PH_DIFFUSE_EPSILON * 2.0f * radius;
    size_t made = 0, next = 0;
    const size_t limit = count * PH_DIFFUSE_TRIES;
    while (made < count) {
        if (next >= limit)
            return ph__error_set(err, PH_ERROR_DEGENERATE,
                                 "only %zu of %zu primary rays hit the scene: too few for diffuse rays",
                                 made, next);
        const size_t n = CHUNK;
        ph_status st = primary_rays(bounds, next, n, side, seed, prim, err);
        if (st != PH_OK)
            return st;
        ph_scene_intersect_batch(scene, prim, n, hits, thread_count);
        for (size_t i = 0; i < n && made < count; i++) {
            if (hits[i].face_id == PH_INDEX_NONE)
                continue;
            rng r = rng_for(seed, 3, next + i);
            /* The normal on the side the primary ray came from. */
            ph_vec3 nrm = hits[i].ng;
            if (ph_vec3_dot(nrm, prim[i].dir) > 0.0f)
                nrm = ph_vec3_scale(nrm, -1.0f);
            /* Malley: a uniform point on the unit disk lifted to the hemisphere. */
            const double rad = sqrt(uniform(&r)), phi = PH_TWO_PI * uniform(&r);
            const double x = rad * cos(phi), y = rad * sin(phi), z = sqrt(fmax(0.0, 1.0 - x * x - y * y));
            const ph_vec3 helper = fabsf(nrm.x) > 0.5f ? ph_vec3_make(0, 1, 0) : ph_vec3_make(1, 0, 0);
            const ph_vec3 tx = ph_vec3_normalize(ph_vec3_cross(helper, nrm));
            const ph_vec3 ty = ph_vec3_cross(nrm, tx);
            const ph_vec3 d = ph_vec3_add(ph_vec3_add(ph_vec3_scale(tx, (float)x), ph_vec3_scale(ty, (float)y)),
                                          ph_vec3_scale(nrm, (float)z));
            ph_ray ray = { ph_ray_at(&prim[i], hits[i].t), eps, ph_vec3_normalize(d), INFINITY };
            rays[made++] = ray;
        }
        next += n;
    }
    return PH_OK;
}
