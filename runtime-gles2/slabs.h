/* slabs.h — the walk path's depth index (private; pure CPU, unit-tested
 * without GL). The generating image is cut into tiles of span x span
 * lists; each tile's occupied depth range is cut into K equal slabs (K a
 * power of two, per tile), and for each slab and column the index records
 * where in the column's list a ray that enters the column at a depth in
 * the slab starts reading. A ray (shaders/walk.frag) then reads at most
 * VDI__SLAB_MAX_SKIP supersegments that end before it, whatever the
 * list's length, and an empty tile costs nothing.
 *
 * Rules (docs/runtime-gles2.md "The walk"):
 * - A tile with no supersegment is empty (logk = 0) and has no entries.
 * - Otherwise zlo is the smallest front and zlo + zr the largest back of
 *   its supersegments (codes), R = zr + 1, and slab k (0 <= k < K) starts
 *   at s_k = zlo + k R / K (a real number). The shader finds the slab of a
 *   depth code z as floor((z - zlo) K / R), clamped to 0 .. K - 1.
 * - Entry (k, column) = the index in the column's list of the first
 *   supersegment whose back >= s_k - 1 (the list's length when there is
 *   none): the one code of margin keeps a slab found with rounding one too
 *   high correct. Backs ascend within a list (R-0302), so every
 *   supersegment that reaches a depth >= s_k - 1 is at or after the entry.
 * - K is the smallest power of two up to VDI__SLAB_MAX_K for which no
 *   column has more than VDI__SLAB_MAX_SKIP backs within one slab
 *   (a back b is in the slab floor((b - zlo + 1) K / R)). */
#ifndef VDI_GLES2_SLABS_H
#define VDI_GLES2_SLABS_H

#include <stdint.h>
#include "vdi.h"

#define VDI__SLAB_MAX_SKIP 8u
#define VDI__SLAB_MAX_K 64u

typedef struct vdi__slab_tile {
    uint64_t base;     /* its first entry: entries base + (k span + row) span + column */
    uint16_t zlo, zr;  /* occupied codes zlo .. zlo + zr */
    uint8_t logk;      /* log2 K + 1; 0: an empty tile */
} vdi__slab_tile;

typedef struct vdi__slabs {
    uint32_t tiles_x, tiles_y, span;
    vdi__slab_tile *tile;   /* tiles_x * tiles_y, row-major */
    uint32_t *entry;        /* per slab and column: an index in the column's list */
    uint64_t entries;
} vdi__slabs;

/* Builds the index of the lists (offsets over width * height lists in
 * row-major order, qs sorted within each list as R-0302 requires) on tiles
 * of span lists. Returns 0, or -1 when out of memory (s is then empty). */
int vdi__slabs_build(uint32_t width, uint32_t height, uint32_t span,
                     const uint64_t *offsets, const vdi_qsegment *qs, vdi__slabs *s);
void vdi__slabs_free(vdi__slabs *s);

#endif
