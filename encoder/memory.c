/* memory.c — large allocations for the raycaster's output. A VDI of a few
 * million supersegments is written once into fresh memory, and in virtual
 * machines the page faults of first touch cost as much as the segmenter
 * (measured: headsq at 512^2, encode overhead 38% with 4 KiB pages, 14%
 * with memory already mapped). On Linux such blocks are aligned to 2 MiB
 * and marked for transparent huge pages, which cuts the faults 512-fold.
 * This is the one file built with the platform's extensions
 * (encoder/module.mk); elsewhere it is plain malloc. The blocks are
 * released with free(). */
#include "internal.h"

#include <stdlib.h>
#include <sys/mman.h>

#define HUGE_PAGE ((size_t)2 << 20)

void *vdi__big_alloc(size_t size)
{
#if defined(MADV_HUGEPAGE)
    if (size >= 2 * HUGE_PAGE) {
        void *p = NULL;
        size_t rounded = (size + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1);
        if (rounded < size || posix_memalign(&p, HUGE_PAGE, rounded) != 0)
            return NULL;
        /* Advice only: without it the block is still valid memory. */
        (void)madvise(p, rounded, MADV_HUGEPAGE);
        return p;
    }
#endif
    return malloc(size ? size : 1);
}
