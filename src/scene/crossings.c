/*
 * crossings.c - crossing counts along rays and point-in-solid tests, built on
 * the BVH's all-hits visitor. Both rest on the watertight ray-space test
 * (Woop, Benthin & Wald, JCGT 2013, generalised to polygons in
 * geom/ray_space.h): each surface crossing is reported exactly once, also
 * through shared edges and vertices, so the number of hits is the number of
 * crossings and no re-casting is needed.
 *
 * Containment is the classic ray-crossing test for polyhedra (Jordan curve
 * theorem in 3D; see e.g. Haines, "Point in Polygon Strategies", Graphics Gems
 * IV, 1994, for the 2D form) with the signed variant: the winding number of a
 * closed oriented surface around a point equals the signed sum of crossings
 * of any ray from the point to infinity.
 */
#include "polyhit/scene.h"

#include "accel/bvh.h"
#include "core/internal.h"
#include "scene/scene_internal.h"

#include <math.h>
#include <string.h>

#if defined(PH_HAVE_OPENMP)
#  include <omp.h>
#endif

#define PH_CROSS_BATCH_CHUNK 64          /* rays or points per static-schedule chunk */
#define PH_CROSS_BATCH_MIN_PARALLEL 256  /* smaller batches run on the calling thread */

typedef struct crossing_sum {
    size_t  count;
    int64_t winding;
} crossing_sum;

static bool crossing_visit(void *user, const ph_bvh *bvh, const ph_bvh_hit *hit)
{
    (void)bvh;
    crossing_sum *s = user;
    s->count++;
    s->winding += hit->winding;
    return true;
}

/* Sums the crossings of a prepared ray under `rule`. */
static crossing_sum crossings_of(const ph_scene *scene, const ph_ray *ray, ph_fill_rule rule)
{
    crossing_sum s = { 0, 0 };
    ph_rs_ray rs;
    ph_bvh_ray br;
    if (ph__scene_ray_prepare(scene, ray, &rs, &br))
        ph__bvh_visit(&scene->bvh, &rs, &br, rule, crossing_visit, &s);
    return s;
}

size_t ph_scene_count_crossings(const ph_scene *scene, const ph_ray *ray, int64_t *winding_sum)
{
    crossing_sum s = { 0, 0 };
    if (scene && ray)
        s = crossings_of(scene, ray, scene->rule);
    if (winding_sum)
        *winding_sum = s.winding;
    return s.count;
}

void ph_scene_count_crossings_batch(const ph_scene *scene, const ph_ray *rays, size_t count,
                                    uint32_t *counts, int64_t *winding_sums, int thread_count)
{
    if (!counts || count == 0)
        return;
    if (!rays) {
        memset(counts, 0, count * sizeof *counts);
        if (winding_sums)
            memset(winding_sums, 0, count * sizeof *winding_sums);
        return;
    }
    const int threads = ph__scene_batch_threads(scene, thread_count);
    const ptrdiff_t n = (ptrdiff_t)count;
    (void)threads;
#if defined(PH_HAVE_OPENMP)
#  pragma omp parallel for schedule(static, PH_CROSS_BATCH_CHUNK) num_threads(threads) \
      if(n >= PH_CROSS_BATCH_MIN_PARALLEL && threads > 1) default(none) \
      shared(scene, rays, counts, winding_sums, n)
#endif
    for (ptrdiff_t i = 0; i < n; i++) {
        int64_t w;
        /* A scene holds fewer than 2^31 faces, so a count fits in 32 bits. */
        counts[i] = (uint32_t)ph_scene_count_crossings(scene, &rays[i], &w);
        if (winding_sums)
            winding_sums[i] = w;
    }
}

int64_t ph_scene_winding_number(const ph_scene *scene, ph_vec3 point)
{
    if (!scene || !isfinite(point.x) || !isfinite(point.y) || !isfinite(point.z))
        return 0;
    ph_ray ray;
    ray.org = point;
    ray.tmin = 0.0f; /* closed interval: a face through the point counts (docs/inside.md) */
    ray.dir = (ph_vec3){ PH_INSIDE_DIR_X, PH_INSIDE_DIR_Y, PH_INSIDE_DIR_Z };
    ray.tmax = INFINITY;
    /* Every face of non-zero winding, whatever the scene's rule: a face that
     * winds twice stands for two sheets of surface, and its +-2 keeps both the
     * parity and the winding number right. */
    const crossing_sum s = crossings_of(scene, &ray, PH_RULE_NONZERO);
    /* Hits are > 0 on front faces, which a ray leaving the point enters: an
     * outward mesh around the point is left through back faces (-1), so the
     * point's winding number is minus the sum. */
    return -s.winding;
}

bool ph_scene_contains(const ph_scene *scene, ph_vec3 point, ph_inside_rule rule)
{
    const int64_t w = ph_scene_winding_number(scene, point);
    if (rule == PH_INSIDE_PARITY)
        return (w & 1) != 0;
    if (rule == PH_INSIDE_WINDING)
        return w != 0;
    return false;
}

void ph_scene_contains_batch(const ph_scene *scene, const ph_vec3 *points, size_t count,
                             ph_inside_rule rule, uint8_t *inside, int thread_count)
{
    if (!inside || count == 0)
        return;
    if (!points) {
        memset(inside, 0, count);
        return;
    }
    const int threads = ph__scene_batch_threads(scene, thread_count);
    const ptrdiff_t n = (ptrdiff_t)count;
    (void)threads;
#if defined(PH_HAVE_OPENMP)
#  pragma omp parallel for schedule(static, PH_CROSS_BATCH_CHUNK) num_threads(threads) \
      if(n >= PH_CROSS_BATCH_MIN_PARALLEL && threads > 1) default(none) \
      shared(scene, points, inside, rule, n)
#endif
    for (ptrdiff_t i = 0; i < n; i++)
        inside[i] = ph_scene_contains(scene, points[i], rule) ? 1 : 0;
}
