/*
 * test_scene_threads.c - one committed scene queried from many threads at
 * once: every closest hit, occlusion answer and all-hits list equals the one
 * computed single-threaded before the threads started, and so do batch
 * queries issued from several threads at the same time. Scenes built on
 * several threads at once are independent, and so are scenes committed and
 * destroyed over and over on several threads, which share the kept mappings
 * of huge_pages.c.
 *
 * The threads are POSIX threads, not OpenMP, so that the thread sanitizer
 * (`make tsan`) sees every synchronisation: libgomp is not built with TSan
 * and its barriers would be reported as races. The TSan build also turns
 * OpenMP off in the library, so batch queries run on the calling thread there.
 */
#include "scene_meshes.h"

#include <pthread.h>

#define THREADS 8
#define RAYS 3000
#define MAX_ALL 64

typedef struct expected {
    ph_hit   hit;
    bool     is_hit;
    bool     occluded;
    size_t   all_count;
    ph_hit   all[MAX_ALL];
} expected;

typedef struct shared {
    const ph_scene *scene;
    const ph_ray   *rays;
    const expected *want;
    int             mismatches[THREADS];
} shared;

typedef struct worker {
    shared *sh;
    int     id;
} worker;

static bool same_hit(const ph_hit *a, const ph_hit *b)
{
    return memcmp(a, b, sizeof *a) == 0;
}

/* Each thread walks the rays in its own order (stride and start differ), so
 * that threads are at different places of the tree at the same moment. */
static void *query_all(void *arg)
{
    worker *w = arg;
    shared *sh = w->sh;
    ph_hit all[MAX_ALL];
    /* Strides coprime with RAYS (3000 = 2^3 3 5^3) visit every ray once. */
    static const size_t strides[THREADS] = { 1, 7, 11, 13, 17, 19, 23, 29 };
    const size_t stride = strides[w->id];
    int bad = 0;
    for (size_t n = 0, i = (size_t)w->id * 101 % RAYS; n < RAYS; n++, i = (i + stride) % RAYS) {
        const expected *e = &sh->want[i];
        ph_hit h;
        const bool hit = ph_scene_intersect(sh->scene, &sh->rays[i], &h);
        if (hit != e->is_hit || !same_hit(&h, &e->hit))
            bad++;
        if (ph_scene_occluded(sh->scene, &sh->rays[i]) != e->occluded)
            bad++;
        const size_t c = ph_scene_intersect_all(sh->scene, &sh->rays[i], all, MAX_ALL, NULL);
        if (c != e->all_count)
            bad++;
        for (size_t k = 0; k < c && k < MAX_ALL && k < e->all_count; k++)
            if (!same_hit(&all[k], &e->all[k]))
                bad++;
    }
    sh->mismatches[w->id] = bad;
    return NULL;
}

/* Batches from several threads at once, each batch over 2 threads of its own. */
typedef struct batch_arg {
    shared *sh;
    int     id;
    ph_hit *out;
    uint8_t *occ;
} batch_arg;

static void *query_batch(void *arg)
{
    batch_arg *b = arg;
    ph_scene_intersect_batch(b->sh->scene, b->sh->rays, RAYS, b->out, 2);
    ph_scene_occluded_batch(b->sh->scene, b->sh->rays, RAYS, b->occ, 2);
    return NULL;
}

static ph_scene *make_scene(tm_mesh *sphere, tm_mesh *torus)
{
    tm_uv_sphere(sphere, 24, 32, 1.0f);
    tm_torus(torus, 24, 12, 0.8f, 0.3f, 0);
    ph_scene *s = NULL;
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    if (ph_scene_create(&opt, &s, NULL) != PH_OK)
        return NULL;
    const ph_mesh a = tm_view(sphere), b = tm_view(torus);
    if (ph_scene_add_mesh(s, &a, NULL, NULL) != PH_OK || ph_scene_add_mesh(s, &b, NULL, NULL) != PH_OK ||
        ph_scene_commit(s, NULL) != PH_OK) {
        ph_scene_destroy(s);
        return NULL;
    }
    return s;
}

/* Many threads, one scene: every answer equals the single-threaded one. */
static void test_concurrent_queries(void)
{
    tm_mesh sphere, torus;
    ph_scene *scene = make_scene(&sphere, &torus);
    CHECK(scene != NULL);
    if (!scene)
        return;
    ph_ray *rays = malloc(RAYS * sizeof *rays);
    expected *want = calloc(RAYS, sizeof *want);
    unsigned long long seed = 77;
    size_t hits = 0;
    for (size_t i = 0; i < RAYS; i++) {
        rays[i] = tm_random_ray(&seed, 4.0f);
        expected *e = &want[i];
        e->is_hit = ph_scene_intersect(scene, &rays[i], &e->hit);
        e->occluded = ph_scene_occluded(scene, &rays[i]);
        e->all_count = ph_scene_intersect_all(scene, &rays[i], e->all, MAX_ALL, NULL);
        hits += e->is_hit;
    }
    CHECK(hits > RAYS / 4); /* the rays do meet the scene: the comparison is not vacuous */

    shared sh;
    memset(&sh, 0, sizeof sh);
    sh.scene = scene;
    sh.rays = rays;
    sh.want = want;
    pthread_t th[THREADS];
    worker w[THREADS];
    for (int t = 0; t < THREADS; t++) {
        w[t].sh = &sh;
        w[t].id = t;
        CHECK(pthread_create(&th[t], NULL, query_all, &w[t]) == 0);
    }
    for (int t = 0; t < THREADS; t++)
        pthread_join(th[t], NULL);
    for (int t = 0; t < THREADS; t++)
        CHECK_EQ_INT(sh.mismatches[t], 0);

    /* Concurrent batches. */
    batch_arg b[4];
    pthread_t bt[4];
    for (int t = 0; t < 4; t++) {
        b[t].sh = &sh;
        b[t].id = t;
        b[t].out = malloc(RAYS * sizeof(ph_hit));
        b[t].occ = malloc(RAYS);
        CHECK(pthread_create(&bt[t], NULL, query_batch, &b[t]) == 0);
    }
    for (int t = 0; t < 4; t++)
        pthread_join(bt[t], NULL);
    for (int t = 0; t < 4; t++) {
        int bad = 0;
        for (size_t i = 0; i < RAYS; i++) {
            bad += !same_hit(&b[t].out[i], &want[i].hit);
            bad += b[t].occ[i] != (uint8_t)want[i].occluded;
        }
        CHECK_EQ_INT(bad, 0);
        free(b[t].out);
        free(b[t].occ);
    }
    free(rays);
    free(want);
    ph_scene_destroy(scene);
    tm_free(&sphere);
    tm_free(&torus);
}

/* Different scenes built and queried on different threads at the same time
 * are independent (no hidden shared state in create, commit or queries). */
static void *build_and_query(void *arg)
{
    int *ok = arg;
    tm_mesh sphere, torus;
    ph_scene *s = make_scene(&sphere, &torus);
    *ok = s != NULL;
    if (s) {
        const ph_ray r = { { 0, 0, 0 }, 0, { 1, 0, 0 }, INFINITY };
        ph_hit h;
        *ok = ph_scene_intersect(s, &r, &h) && h.mesh_id == 1; /* the torus (0.5..1.1) first */
        ph_scene_destroy(s);
    }
    tm_free(&sphere);
    tm_free(&torus);
    return NULL;
}

static void test_concurrent_builds(void)
{
    pthread_t th[4];
    int ok[4] = { 0, 0, 0, 0 };
    for (int t = 0; t < 4; t++)
        CHECK(pthread_create(&th[t], NULL, build_and_query, &ok[t]) == 0);
    for (int t = 0; t < 4; t++) {
        pthread_join(th[t], NULL);
        CHECK(ok[t]);
    }
}

/* A grid of 2 * 140 * 140 triangles: its records, blocks and binary nodes
 * are arrays of 256 KiB or more, so with the default allocator its commits
 * take mappings, and the destroyed scenes' mappings are kept for the next
 * commit (huge_pages.c), in one cache for all threads. */
#define GRID 140

typedef struct grid_arg {
    const tm_mesh *grid;
    const ph_hit  *want;
    int            bad;
} grid_arg;

static void *grid_rebuilds(void *arg)
{
    grid_arg *g = arg;
    const ph_mesh m = tm_view(g->grid);
    for (int round = 0; round < 4; round++) {
        ph_scene *s = NULL;
        if (ph_scene_create(NULL, &s, NULL) != PH_OK || ph_scene_add_mesh(s, &m, NULL, NULL) != PH_OK ||
            ph_scene_commit(s, NULL) != PH_OK) {
            g->bad++;
            ph_scene_destroy(s);
            continue;
        }
        for (int i = 0; i < 500; i++) {
            const ph_ray r = tm_height_grid_ray(i, GRID);
            ph_hit h;
            const bool hit = ph_scene_intersect(s, &r, &h);
            g->bad += hit != (g->want[i].face_id != PH_INDEX_NONE) || !same_hit(&h, &g->want[i]);
        }
        ph_scene_destroy(s);
    }
    return NULL;
}

/* Scenes committed and destroyed on 4 threads at once, each commit taking
 * the mappings that another thread's scene may just have left: every scene
 * answers as the one built before the threads started. */
static void test_concurrent_rebuilds(void)
{
    tm_mesh grid;
    tm_height_grid(&grid, GRID);
    const ph_mesh m = tm_view(&grid);
    ph_scene *s = NULL;
    CHECK(ph_scene_create(NULL, &s, NULL) == PH_OK);
    CHECK(ph_scene_add_mesh(s, &m, NULL, NULL) == PH_OK);
    CHECK(ph_scene_commit(s, NULL) == PH_OK);
    ph_hit want[500];
    int hits = 0;
    for (int i = 0; i < 500; i++) {
        const ph_ray r = tm_height_grid_ray(i, GRID);
        hits += ph_scene_intersect(s, &r, &want[i]);
    }
    CHECK(hits > 400);
    ph_scene_destroy(s);
    pthread_t th[4];
    grid_arg ga[4];
    for (int t = 0; t < 4; t++) {
        ga[t].grid = &grid;
        ga[t].want = want;
        ga[t].bad = 0;
        CHECK(pthread_create(&th[t], NULL, grid_rebuilds, &ga[t]) == 0);
    }
    for (int t = 0; t < 4; t++) {
        pthread_join(th[t], NULL);
        CHECK_EQ_INT(ga[t].bad, 0);
    }
    ph_release_cached_memory();
    tm_free(&grid);
}

int main(void)
{
    RUN(test_concurrent_queries);
    RUN(test_concurrent_builds);
    RUN(test_concurrent_rebuilds);
    return test_report();
}
