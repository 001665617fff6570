/*
 * test_core_region.c - the large arrays of huge_pages.c: with the default
 * allocator on Linux an array of 4 MiB or more is a mapping of its own on a
 * 2 MiB boundary, every byte of it writable, shrunk in place with its data
 * kept; one of 256 KiB or more is a mapping too; a freed mapping is kept and
 * given to the next array of its size, up to 32 MiB in all, until
 * ph_release_cached_memory, in a forked child too; smaller arrays, and every
 * array under allocator hooks, come from the allocator on the requested
 * boundary and go back to it; overflowing sizes are refused. A scene whose
 * blocks take such a mapping traces as a scene built through hooks does, and
 * so does a scene committed again into the kept mappings of a destroyed one.
 */
#include "test.h"

#include <polyhit/polyhit.h>

#include <stdint.h>
#if defined(__linux__)
#  include <sys/wait.h>
#  include <unistd.h>
#endif

#include "core/internal.h"
#include "scene/scene_internal.h"
#include "scene_meshes.h"

#define MIB ((size_t)1 << 20)

typedef struct counting {
    int    allocs, frees;
    size_t live; /* bytes allocated and not yet freed */
} counting;

static void *count_alloc(void *user, size_t size)
{
    counting *c = user;
    c->allocs++;
    c->live += size;
    return malloc(size);
}

static void count_free(void *user, void *ptr, size_t size)
{
    counting *c = user;
    if (!ptr)
        return;
    c->frees++;
    c->live -= size;
    free(ptr);
}

/* Hooks that count into *c (no realloc_fn: polyhit then allocates, copies
 * and frees). */
static ph_allocator counting_hooks(counting *c)
{
    ph_allocator a;
    memset(&a, 0, sizeof a);
    a.alloc_fn = count_alloc;
    a.free_fn = count_free;
    a.user = c;
    return a;
}

/* Writes every byte of [0, n): a region's bytes must all be writable, and
 * one that is not faults and fails the test. */
static void write_all(unsigned char *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        p[i] = (unsigned char)(i * 131u >> 3);
}

#if defined(__linux__)
/* Whether the mapping holding p carries the huge-page advice ("hg" among the
 * VmFlags of /proc/self/smaps); -1 when that cannot be read, or the kernel
 * has no transparent huge pages (the advice is then refused, as a hint may
 * be). */
static int advised_huge(const void *p)
{
    FILE *thp = fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r");
    if (!thp)
        return -1;
    fclose(thp);
    FILE *f = fopen("/proc/self/smaps", "r");
    if (!f)
        return -1;
    char line[512];
    int in = 0, found = -1;
    while (fgets(line, sizeof line, f)) {
        unsigned long lo, hi;
        char dash;
        if (sscanf(line, "%lx%c%lx", &lo, &dash, &hi) == 3 && dash == '-') {
            in = (uintptr_t)p >= lo && (uintptr_t)p < hi;
            continue;
        }
        if (in && strncmp(line, "VmFlags:", 8) == 0) {
            found = strstr(line, " hg") != NULL;
            break;
        }
    }
    fclose(f);
    return found;
}
#endif

/* The default allocator: a large array's own mapping, 2 MiB-aligned, every
 * byte writable. */
static void test_large_default(void)
{
    ph_region r;
    const size_t n = 6 * MIB + 123;
    unsigned char *p = ph__region_alloc(NULL, n, 1, 64, &r);
    CHECK(p != NULL);
    if (!p)
        return;
    CHECK(r.mem != NULL);
    CHECK(r.bytes >= n);
    write_all(p, n);
#if defined(__linux__)
    CHECK(r.mapped);
    CHECK((uintptr_t)p % (2 * MIB) == 0);
    CHECK(r.bytes < n + 2 * MIB); /* the alignment's slack is given back */
    CHECK(advised_huge(p) != 0);  /* advised (-1: not to be seen here) */
#endif
    ph__region_free(NULL, &r);
    CHECK(r.mem == NULL && r.bytes == 0 && !r.mapped);
    ph__region_free(NULL, &r); /* none: nothing */
}

/* Small arrays, and any array under hooks, come from the allocator, aligned
 * as asked, and go back to it with the size it gave. */
static void test_allocator_paths(void)
{
    ph_region r;
    unsigned char *p = ph__region_alloc(NULL, 1000, 3, 64, &r);
    CHECK(p != NULL && !r.mapped && (uintptr_t)p % 64 == 0);
    if (p)
        write_all(p, 3000);
    ph__region_free(NULL, &r);

    counting c = { 0, 0, 0 };
    const ph_allocator a = counting_hooks(&c);
    const size_t n = 5 * MIB;
    p = ph__region_alloc(&a, n / 4, 4, 64, &r);
    CHECK(p != NULL && !r.mapped && (uintptr_t)p % 64 == 0);
    CHECK_EQ_INT(c.allocs, 1);
    if (p)
        write_all(p, n);
    ph__region_free(&a, &r);
    CHECK_EQ_INT(c.frees, 1);
    CHECK_EQ_INT(c.live, 0);
}

/* Freed mappings are kept and reused for arrays of their size (up to an
 * eighth smaller), never beyond 32 MiB in all; release empties the cache. */
static void test_cache(void)
{
#if defined(__linux__)
    ph_release_cached_memory();
    CHECK(ph__region_cache_bytes() == 0);
    ph_region r, s;
    unsigned char *p = ph__region_alloc(NULL, MIB, 1, 64, &r);
    CHECK(p != NULL && r.mapped);
    if (!p)
        return;
    write_all(p, MIB);
    void *const first = r.mem;
    ph__region_free(NULL, &r);
    CHECK(ph__region_cache_bytes() == MIB);
    /* A much smaller array does not take it; one of about its size does. */
    p = ph__region_alloc(NULL, MIB / 2, 1, 64, &s);
    CHECK(p != NULL && s.mem != first);
    CHECK(ph__region_cache_bytes() == MIB);
    p = ph__region_alloc(NULL, MIB - 4096, 1, 64, &r);
    CHECK(p != NULL && r.mem == first && r.bytes == MIB);
    CHECK(ph__region_cache_bytes() == 0);
    if (p)
        write_all(p, MIB - 4096);
    ph__region_free(NULL, &r);
    ph__region_free(NULL, &s);
    CHECK(ph__region_cache_bytes() == MIB + MIB / 2);
    /* 40 mappings of 1 MiB freed: at most 32 MiB of them kept, in 16 slots. */
    ph_release_cached_memory();
    ph_region many[40];
    for (int i = 0; i < 40; i++)
        CHECK(ph__region_alloc(NULL, MIB, 1, 64, &many[i]) != NULL);
    for (int i = 0; i < 40; i++)
        ph__region_free(NULL, &many[i]);
    CHECK(ph__region_cache_bytes() == 16 * MIB);
    ph_release_cached_memory();
    CHECK(ph__region_cache_bytes() == 0);
    p = ph__region_alloc(NULL, 5 * MIB, 1, 64, &r); /* a huge-page mapping, kept too */
    CHECK(p != NULL && (uintptr_t)p % (2 * MIB) == 0);
    ph__region_free(NULL, &r);
    CHECK(ph__region_cache_bytes() >= 5 * MIB);
    p = ph__region_alloc(NULL, 5 * MIB, 1, 64, &r);
    CHECK(p != NULL && (uintptr_t)p % (2 * MIB) == 0 && ph__region_cache_bytes() == 0);
    ph__region_free(NULL, &r);
#endif
    ph_release_cached_memory();
    CHECK(ph__region_cache_bytes() == 0);
}

/* A child forked while the cache holds a mapping takes it and frees it as
 * the parent would (fork's handlers leave the cache's lock free in both). */
static void test_fork(void)
{
#if defined(__linux__)
    ph_region r;
    CHECK(ph__region_alloc(NULL, MIB, 1, 64, &r) != NULL);
    ph__region_free(NULL, &r);
    CHECK(ph__region_cache_bytes() >= MIB);
    const pid_t pid = fork();
    if (pid == 0) {
        ph_region q;
        unsigned char *p = ph__region_alloc(NULL, MIB, 1, 64, &q);
        const int ok = p != NULL;
        if (p)
            write_all(p, MIB);
        ph__region_free(NULL, &q);
        _exit(ok && ph__region_cache_bytes() >= MIB ? 0 : 1);
    }
    int status = 0;
    CHECK(pid > 0 && waitpid(pid, &status, 0) == pid);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    ph_release_cached_memory();
#endif
}

/* count * size overflowing, or too large to add the alignment to: NULL and
 * an empty region, nothing allocated. */
static void test_overflow(void)
{
    ph_region r;
    CHECK(ph__region_alloc(NULL, SIZE_MAX / 2, 3, 64, &r) == NULL);
    CHECK(r.mem == NULL && r.bytes == 0);
    /* Sizes that fit in a size_t but not once rounded up to pages, or to
     * the 2 MiB boundary: refused, not wrapped around to a small mapping. */
    const size_t near_max[3] = { SIZE_MAX - 10, SIZE_MAX - ((size_t)1 << 20), SIZE_MAX / 2 + 1 };
    for (int i = 0; i < 3; i++) {
        void *p = ph__region_alloc(NULL, near_max[i], 1, 64, &r);
        CHECK(p == NULL && r.mem == NULL && r.bytes == 0);
        ph__region_free(NULL, &r);
    }
    counting c = { 0, 0, 0 };
    const ph_allocator a = counting_hooks(&c);
    CHECK(ph__region_alloc(&a, SIZE_MAX - 10, 1, 64, &r) == NULL);
    CHECK(r.mem == NULL);
    CHECK_EQ_INT(c.allocs, 0);
    ph__region_free(&a, &r);
    CHECK_EQ_INT(c.frees, 0);
}

/* Of 20,000 rays onto tm_height_grid(g), how many get the same answer, field
 * by field, from scenes a and b; *hits: how many hit a. */
static size_t same_hits(const ph_scene *a, const ph_scene *b, int g, size_t *hits)
{
    size_t same = 0;
    *hits = 0;
    for (int i = 0; i < 20000; i++) {
        const ph_ray ray = tm_height_grid_ray(i, g);
        ph_hit h[2];
        const bool hit0 = ph_scene_intersect(a, &ray, &h[0]), hit1 = ph_scene_intersect(b, &ray, &h[1]);
        *hits += hit0;
        same += hit0 == hit1 && memcmp(&h[0], &h[1], sizeof h[0]) == 0;
    }
    return same;
}

/* A grid of 2 * 300 * 300 triangles (180,000): its blocks take about 7.9 MB
 * and its commit's sources, records and binary nodes 5.8-11.5 MB each, so
 * the default allocator maps them all. Hits of a scene built that way equal,
 * field by field, those of the same scene built through hooks. */
static void test_scene_on_mapped_blocks(void)
{
    enum { G = 300 };
    tm_mesh grid;
    tm_height_grid(&grid, G);
    const ph_mesh m = tm_view(&grid);
    counting c = { 0, 0, 0 };
    ph_scene *sc[2] = { NULL, NULL };
    for (int k = 0; k < 2; k++) {
        ph_scene_options opt;
        memset(&opt, 0, sizeof opt);
        if (k)
            opt.allocator = counting_hooks(&c);
        CHECK(ph_scene_create(&opt, &sc[k], NULL) == PH_OK);
        CHECK(ph_scene_add_mesh(sc[k], &m, NULL, NULL) == PH_OK);
        CHECK(ph_scene_commit(sc[k], NULL) == PH_OK);
    }
    CHECK(sc[0]->bvh.blocks_region.bytes >= 4 * MIB);
#if defined(__linux__)
    CHECK(sc[0]->bvh.blocks_region.mapped);
    CHECK((uintptr_t)sc[0]->bvh.blocks % (2 * MIB) == 0);
#endif
    CHECK(!sc[1]->bvh.blocks_region.mapped);
    for (int k = 0; k < 2; k++) /* the nodes, shrunk to the count made, still on cache lines */
        CHECK((uintptr_t)sc[k]->bvh.wide % 64 == 0 && (uintptr_t)sc[k]->bvh.blocks % 64 == 0 &&
              sc[k]->bvh.wide_region.bytes < sc[k]->bvh.wide_count * sizeof(ph_wide_node) + 4096 + 64);
    size_t hits = 0;
    CHECK_EQ_INT(same_hits(sc[0], sc[1], G, &hits), 20000);
    CHECK(hits > 15000);
    /* The same scene committed again, into the mappings the first one kept
     * (dirty memory), and once more after the cache is emptied: the same
     * hits, field by field, as the scene built through hooks. */
    for (int k = 0; k < 2; k++) {
        ph_scene_destroy(sc[0]);
        sc[0] = NULL;
        if (k)
            ph_release_cached_memory();
        CHECK(k || ph__region_cache_bytes() > 0);
        CHECK(ph_scene_create(NULL, &sc[0], NULL) == PH_OK);
        CHECK(ph_scene_add_mesh(sc[0], &m, NULL, NULL) == PH_OK);
        CHECK(ph_scene_commit(sc[0], NULL) == PH_OK);
        CHECK_EQ_INT(same_hits(sc[0], sc[1], G, &hits), 20000);
    }
    ph_scene_destroy(sc[0]);
    ph_scene_destroy(sc[1]);
    CHECK_EQ_INT(c.live, 0);
    tm_free(&grid);
}

int main(void)
{
    RUN(test_large_default);
    RUN(test_allocator_paths);
    RUN(test_cache);
    RUN(test_fork);
    RUN(test_overflow);
    RUN(test_scene_on_mapped_blocks);
    return test_report();
}
