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
 * scene's), so with the default allocator, on Linux, an array of
 * PH_HUGE_PAGE_MIN_BYTES or more gets a mapping of its own, starting on a
 * 2 MiB boundary and advised before its first write. With allocator hooks, or
 * elsewhere, the array comes from the allocator and the advice is a hint.
 */
#define _DEFAULT_SOURCE 1
#include "core/internal.h"

#include <stdint.h>
#include <string.h>
#if defined(__linux__)
#  include <sys/mman.h>
#  include <unistd.h>
#endif

/* Below this size a block from the allocator cannot hold an aligned 2 MiB
 * page; an array of it or more gets a mapping of its own. */
#define PH_HUGE_PAGE_MIN_BYTES ((size_t)4 << 20)
#define PH_HUGE_PAGE_BYTES ((size_t)2 << 20)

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

/* n bytes (n >= PH_HUGE_PAGE_MIN_BYTES) in a mapping of their own that starts
 * on a 2 MiB boundary: a larger mapping is made and its ends returned. NULL
 * when the system has no such mapping to give (out of memory). */
static void *map_region(size_t n, size_t *bytes)
{
    size_t len, span;
    if (!round_up(n, page_bytes(), &len) || !ph__add_size(len, PH_HUGE_PAGE_BYTES, &span))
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
    if ((!a || !a->alloc_fn) && n >= PH_HUGE_PAGE_MIN_BYTES) {
        /* No fallback to malloc: it would map arrays this large too. */
        size_t bytes;
        void *p = map_region(n, &bytes);
        if (!p)
            return NULL;
        r->mem = p; /* 2 MiB-aligned, so on any smaller power-of-two boundary too */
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

void *ph__region_shrink(const ph_allocator *a, ph_region *r, void *aligned, size_t used, size_t align)
{
    const size_t off = (size_t)((char *)aligned - (char *)r->mem);
#if defined(PH_HAVE_REGION_MAP)
    if (r->mapped) {
        /* In place: the pages past the used ones go back to the system. */
        size_t keep;
        if (round_up(off + used, page_bytes(), &keep) && keep > 0 && keep < r->bytes &&
            munmap((char *)r->mem + keep, r->bytes - keep) == 0)
            r->bytes = keep;
        return aligned;
    }
#endif
    size_t n;
    if (!ph__add_size(used, align, &n) || n >= r->bytes)
        return aligned;
    char *p = ph__realloc(a, r->mem, r->bytes, n);
    if (!p)
        return aligned; /* the block stays as it is: shrinking only gives memory back */
    const uintptr_t at = align_up((uintptr_t)p, align);
    const size_t noff = (size_t)(at - (uintptr_t)p);
    if (noff != off) /* off, noff < align: both copies lie in the n bytes */
        memmove(p + noff, p + off, used);
    r->mem = p;
    r->bytes = n;
    return (void *)at;
}

void ph__region_free(const ph_allocator *a, ph_region *r)
{
    if (r->mem) {
#if defined(PH_HAVE_REGION_MAP)
        if (r->mapped)
            (void)munmap(r->mem, r->bytes);
        else
#endif
            ph__free(a, r->mem, r->bytes);
    }
    memset(r, 0, sizeof *r);
}
