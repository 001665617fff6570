/*
 * huge_pages.c - the large arrays that a ray reads at random (the BVH's
 * nodes, triangle and polygon blocks, records) and the build's large
 * temporaries, allocated so that they can be backed by transparent huge pages
 * (Linux madvise MADV_HUGEPAGE; see the kernel's admin-guide/mm/transhuge
 * document). A ray touches a few cache lines spread over the whole structure,
 * so with 4 KiB pages most node loads of a large scene also miss the TLB;
 * 2 MiB pages cover a scene's structure with a few entries. A build writes
 * hundreds of MB of fresh temporaries on a large mesh: in 4 KiB pages that is
 * one page fault per 4 KiB, whose cost on a virtual machine can exceed the
 * build's own work; in 2 MiB pages, one per 2 MiB.
 *
 * The advice acts only on pages not yet touched, and only on whole 2 MiB
 * ranges. malloc often returns memory that earlier allocations have already
 * faulted in as 4 KiB pages (a mesh's arrays, freed at commit; a previous
 * scene's), so with the default allocator, on Linux, a large array gets a
 * mapping of its own (below), from PH_HUGE_PAGE_MIN_BYTES on starting on a
 * 2 MiB boundary and advised before its first write. With allocator hooks, or
 * elsewhere, the array comes from the allocator and the advice is a hint.
 *
 * Fresh memory costs a fault per page and the kernel's zeroing of it, which
 * on some hosts cost more than the build's work on the page. A scene that is
 * committed, destroyed and committed again (a benchmark, an editor, an
 * animation) took fresh pages or warm ones from glibc depending on whether
 * its heap had kept the freed memory or trimmed it, by thresholds that move
 * with the program's allocations (docs/performance.md, seventeenth pass). So
 * with the default allocator every array of PH_REGION_MAP_MIN bytes or more is
 * a mapping of its own, and a freed mapping of at most PH_REGION_CACHE_ENTRY
 * bytes is kept, up to PH_REGION_CACHE_BYTES in all, for the next array of its
 * size: memory that has been written costs no faults.
 * ph_release_cached_memory() returns the kept mappings to the system.
 */
#define _DEFAULT_SOURCE 1
#include "core/internal.h"

#include <stdatomic.h>
#include <stdint.h>
#include <string.h>
#if defined(__linux__)
#  include <pthread.h>
#  include <sys/mman.h>
#  include <unistd.h>
#endif

/* Below this size a block from the allocator cannot hold an aligned 2 MiB
 * page; a mapping of it or more is advised for huge pages. */
#define PH_HUGE_PAGE_MIN_BYTES ((size_t)4 << 20)
#define PH_HUGE_PAGE_BYTES ((size_t)2 << 20)
/* Arrays of this size or more get a mapping of their own (glibc's own
 * default threshold for mapping a block is 128 KiB). */
#define PH_REGION_MAP_MIN ((size_t)256 << 10)
/* The freed mappings kept for reuse: at most this many bytes in all, in at
 * most PH_REGION_CACHE_SLOTS mappings of at most PH_REGION_CACHE_ENTRY
 * bytes (a large commit's largest arrays would fill the cache and leave its
 * smaller ones fresh pages in 4 KiB; those are the ones whose faults cost most
 * a byte). */
#define PH_REGION_CACHE_BYTES ((size_t)32 << 20)
#define PH_REGION_CACHE_ENTRY ((size_t)8 << 20)
#define PH_REGION_CACHE_SLOTS 16

/* p rounded up to a multiple of `to` (a power of two). */
static uintptr_t align_up(uintptr_t p, size_t to)
{
    return (p + to - 1) & ~(uintptr_t)(to - 1);
}

#if defined(__linux__) && defined(MADV_HUGEPAGE) && defined(MAP_ANONYMOUS)
#  define PH_HAVE_REGION_MAP 1

static size_t page_bytes(void)
{
    const long ps = sysconf(_SC_PAGESIZE);
    return ps > 0 ? (size_t)ps : 4096;
}

/* n rounded up to a multiple of `to` (a power of two) in *out; false when
 * that overflows. */
static bool round_up(size_t n, size_t to, size_t *out)
{
    if (!ph__add_size(n, to - 1, out))
        return false;
    *out &= ~(to - 1);
    return true;
}

/* Asks that the whole pages of bytes at p (a block the allocator gave and
 * nothing has written yet) be backed by huge pages; a hint that never fails. */
static void advise_huge_pages(void *p, size_t bytes)
{
    if (bytes < PH_HUGE_PAGE_MIN_BYTES)
        return;
    const size_t page = page_bytes();
    const uintptr_t lo = align_up((uintptr_t)p, page);
    const uintptr_t hi = ((uintptr_t)p + bytes) & ~(uintptr_t)(page - 1);
    if (hi > lo)
        (void)madvise((void *)lo, hi - lo, MADV_HUGEPAGE); /* a hint: failure changes nothing */
}

/* The kept mappings (see the top of this file), behind a spin lock that is
 * held for a scan of the slots only. */
static struct {
    atomic_flag lock;
    size_t      bytes; /* in all */
    void       *mem[PH_REGION_CACHE_SLOTS];
    size_t      len[PH_REGION_CACHE_SLOTS]; /* 0: a free slot */
} cache = { ATOMIC_FLAG_INIT, 0, { NULL }, { 0 } };

static void cache_lock(void)
{
    while (atomic_flag_test_and_set_explicit(&cache.lock, memory_order_acquire))
        ;
}

static void cache_unlock(void)
{
    atomic_flag_clear_explicit(&cache.lock, memory_order_release);
}

/* A kept mapping of len bytes or at most an eighth more (the smallest), on a
 * 2 MiB boundary when `huge`: taken out of the cache, its size in *bytes.
 * NULL when none fits. The tolerance is small so that an array does not take
 * the mapping that a larger array of the same recommit needs later. */
static void *cache_take(size_t len, bool huge, size_t *bytes)
{
    cache_lock();
    int best = -1;
    for (int i = 0; i < PH_REGION_CACHE_SLOTS; i++) {
        const size_t l = cache.len[i];
        if (l >= len && l - len <= len / 8 && (!huge || ((uintptr_t)cache.mem[i] & (PH_HUGE_PAGE_BYTES - 1)) == 0) &&
            (best < 0 || l < cache.len[best]))
            best = i;
    }
    void *p = NULL;
    if (best >= 0) {
        p = cache.mem[best];
        *bytes = cache.len[best];
        cache.bytes -= cache.len[best];
        cache.len[best] = 0;
        cache.mem[best] = NULL;
    }
    cache_unlock();
    return p;
}

/* A fork while another thread holds the lock would leave the child's lock
 * held for good: fork takes the lock first and both processes release it
 * (registered when the first mapping enters the cache). */
static pthread_once_t cache_fork_once = PTHREAD_ONCE_INIT;

static void cache_at_fork(void)
{
    (void)pthread_atfork(cache_lock, cache_unlock, cache_unlock); /* failure: no handlers, as before */
}

/* Keeps the mapping of `bytes` at p if it fits in the cache; else unmaps it. */
static void cache_put(void *p, size_t bytes)
{
    bool kept = false;
    (void)pthread_once(&cache_fork_once, cache_at_fork);
    cache_lock();
    if (bytes <= PH_REGION_CACHE_ENTRY && bytes <= PH_REGION_CACHE_BYTES - cache.bytes)
        for (int i = 0; i < PH_REGION_CACHE_SLOTS; i++)
            if (!cache.len[i]) {
                cache.mem[i] = p;
                cache.len[i] = bytes;
                cache.bytes += bytes;
                kept = true;
                break;
            }
    cache_unlock();
    if (!kept)
        (void)munmap(p, bytes);
}

/* n bytes (n >= PH_REGION_MAP_MIN) in a mapping of their own, a kept one if
 * one fits; from PH_HUGE_PAGE_MIN_BYTES on it starts on a 2 MiB boundary (a
 * larger mapping is made and its ends returned) and is advised for huge
 * pages. NULL when the system has no such mapping to give (out of memory). */
static void *map_region(size_t n, size_t *bytes)
{
    size_t len, span;
    const bool huge = n >= PH_HUGE_PAGE_MIN_BYTES;
    if (!round_up(n, page_bytes(), &len))
        return NULL;
    void *kept = cache_take(len, huge, bytes);
    if (kept)
        return kept;
    if (!huge) {
        void *m = mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m == MAP_FAILED)
            return NULL;
        *bytes = len;
        return m;
    }
    if (!ph__add_size(len, PH_HUGE_PAGE_BYTES, &span))
        return NULL;
    char *m = mmap(NULL, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED)
        return NULL;
    char *at = (char *)align_up((uintptr_t)m, PH_HUGE_PAGE_BYTES);
    if (at > m)
        (void)munmap(m, (size_t)(at - m));
    if (m + span > at + len)
        (void)munmap(at + len, (size_t)(m + span - (at + len)));
    (void)madvise(at, len, MADV_HUGEPAGE); /* before any write; a hint: failure changes nothing */
    *bytes = len;
    return at;
}
#endif

void *ph__region_alloc(const ph_allocator *a, size_t count, size_t size, size_t align, ph_region *r)
{
    size_t n;
    memset(r, 0, sizeof *r);
    if (!ph__mul_size(count, size, &n))
        return NULL;
#if defined(PH_HAVE_REGION_MAP)
    if ((!a || !a->alloc_fn) && n >= PH_REGION_MAP_MIN &&
        (n >= PH_HUGE_PAGE_MIN_BYTES || align <= page_bytes())) {
        /* No fallback to malloc: out of mappings, it would be out of memory too. */
        size_t bytes;
        void *p = map_region(n, &bytes);
        if (!p)
            return NULL;
        r->mem = p; /* on a page boundary, so on any smaller power-of-two boundary too */
        r->bytes = bytes;
        r->mapped = true;
        return p;
    }
#endif
    if (!ph__add_size(n, align, &n))
        return NULL;
    r->mem = ph__alloc(a, n);
    if (!r->mem)
        return NULL;
#if defined(PH_HAVE_REGION_MAP)
    advise_huge_pages(r->mem, n);
#endif
    r->bytes = n;
    return (void *)align_up((uintptr_t)r->mem, align);
}

void ph__region_free(const ph_allocator *a, ph_region *r)
{
    if (r->mem) {
#if defined(PH_HAVE_REGION_MAP)
        if (r->mapped)
            cache_put(r->mem, r->bytes);
        else
#endif
            ph__free(a, r->mem, r->bytes);
    }
    memset(r, 0, sizeof *r);
}

size_t ph__region_cache_bytes(void)
{
#if defined(PH_HAVE_REGION_MAP)
    cache_lock();
    const size_t n = cache.bytes;
    cache_unlock();
    return n;
#else
    return 0;
#endif
}

void ph_release_cached_memory(void)
{
#if defined(PH_HAVE_REGION_MAP)
    void *mem[PH_REGION_CACHE_SLOTS];
    size_t len[PH_REGION_CACHE_SLOTS];
    cache_lock();
    for (int i = 0; i < PH_REGION_CACHE_SLOTS; i++) {
        mem[i] = cache.mem[i];
        len[i] = cache.len[i];
        cache.mem[i] = NULL;
        cache.len[i] = 0;
    }
    cache.bytes = 0;
    cache_unlock();
    for (int i = 0; i < PH_REGION_CACHE_SLOTS; i++)
        if (len[i])
            (void)munmap(mem[i], len[i]);
#endif
}
