/* internal.h — private helpers of the format library (vdi__ prefix). */
#ifndef VDI_INTERNAL_H
#define VDI_INTERNAL_H

#include "vdi.h"
#include <stdlib.h>

/* Checked 64-bit arithmetic: return 1 on success, 0 on overflow. */
static inline int vdi__mul_u64(uint64_t a, uint64_t b, uint64_t *out)
{
    if (a != 0 && b > UINT64_MAX / a)
        return 0;
    *out = a * b;
    return 1;
}

static inline int vdi__add_u64(uint64_t a, uint64_t b, uint64_t *out)
{
    if (b > UINT64_MAX - a)
        return 0;
    *out = a + b;
    return 1;
}

void vdi__alloc_resolve(vdi_allocator *out, const vdi_allocator *in);
void *vdi__malloc(const vdi_allocator *a, size_t size);
void *vdi__calloc(const vdi_allocator *a, uint64_t n, uint64_t size);
void vdi__free(const vdi_allocator *a, void *p);
char *vdi__strdup(const vdi_allocator *a, const char *s);

#endif
