/*
 * huge_pages.c - a hint that large, randomly read arrays (the BVH's nodes and
 * triangle blocks) be backed by transparent huge pages (Linux madvise
 * MADV_HUGEPAGE; see the kernel's admin-guide/mm/transhuge document). A ray
 * touches a few cache lines spread over the whole structure, so with 4 KiB
 * pages most node loads of a large scene also miss the TLB; 2 MiB pages cover
 * a scene's structure with a few entries. Only a hint: where it is not
 * supported, or the system's setting is "never", nothing changes.
 */
#define _DEFAULT_SOURCE 1
#include "core/internal.h"

#include <stdint.h>
#if defined(__linux__)
#  include <sys/mman.h>
#  include <unistd.h>
#endif

/* Below this size a region cannot hold an aligned 2 MiB page. */
#define PH_HUGE_PAGE_MIN_BYTES ((size_t)4 << 20)

void ph__advise_huge_pages(void *p, size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (!p || bytes < PH_HUGE_PAGE_MIN_BYTES)
        return;
    const long ps = sysconf(_SC_PAGESIZE);
    if (ps <= 0)
        return;
    const uintptr_t page = (uintptr_t)ps;
    const uintptr_t lo = ((uintptr_t)p + page - 1) & ~(page - 1);
    const uintptr_t hi = ((uintptr_t)p + bytes) & ~(page - 1);
    if (hi > lo)
        (void)madvise((void *)lo, hi - lo, MADV_HUGEPAGE); /* a hint: failure changes nothing */
#else
    (void)p;
    (void)bytes;
#endif
}
