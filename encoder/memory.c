/* memory.c — the growth of the raycaster's output array (raycast.c,
 * place_bands). The supersegments of a VDI are written once into fresh
 * memory, and the first touch of a 4 KiB page costs a page fault: for the
 * 23 MB of the Shepp-Logan phantom's 947 786 supersegments at 512², 5 500 of
 * them, which made an encode in a fresh process cost 29 % more than a
 * plain raycast against 23 % in a process whose heap was already mapped
 * (bench-gencost; spec/rationale.md, "Generation overhead"). On Linux a
 * block of 4 MiB or more is aligned to 2 MiB and marked for transparent
 * huge pages, which cuts the faults 512-fold; the growth then copies
 * instead of remapping, which the doubling bounds by the final size. This
 * is the one file built with the platform's extensions (encoder/module.mk);
 * elsewhere it is realloc. Blocks are released with free(). */
#include "internal.h"

#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#define HUGE_PAGE ((size_t)2 << 20)

void *vdi__out_grow(void *p, size_t used, size_t size)
{
#if defined(MADV_HUGEPAGE)
    if (size >= 2 * HUGE_PAGE) {
        void *q = NULL;
        size_t rounded = (size + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1);
        if (rounded < size || posix_memalign(&q, HUGE_PAGE, rounded) != 0)
            return NULL;
        /* Advice only: without it the block is still valid memory. */
        (void)madvise(q, rounded, MADV_HUGEPAGE);
        if (used)
            memcpy(q, p, used);
        free(p);
        return q;
    }
#endif
    (void)used;
    return realloc(p, size);
}
