/* bricks.h — the walk path's boxes (private; pure CPU, unit-tested without
 * GL): each tile of span x span lists is cut along the generating depth
 * into bricks, and each brick records, for each of its columns, which
 * supersegments of the column's list reach into it. A fragment of a brick
 * then reads exactly those (no search in the list), and depth ranges where
 * no list of the tile has a supersegment get no brick and cost nothing.
 *
 * Rules (docs/runtime-gles2.md "The walk"):
 * - A tile's bricks are disjoint depth ranges [front, back] of codes, in
 *   ascending order; together they hold every supersegment of the tile,
 *   from one code before its nearest front to one code after its farthest
 *   back (clamped to 0 .. 65535), so that a thin supersegment on the
 *   tile's outer planes lies inside a brick, not on its face.
 * - Two bricks meet only at a code where no supersegment of the tile is
 *   thin: a thin supersegment is strictly inside the one brick that has it.
 *   A thick one that crosses the meeting plane is cut there, which is exact
 *   (the two pieces' opacity corrections compose to the whole one's: paper
 *   Eq. 6 is multiplicative in l).
 * - A brick is halved (at a code that is not thin) while one of its
 *   columns has more than VDI__BRICK_MAX_COUNT supersegments reaching into
 *   it, and halves with none are dropped: the bricks follow the occupied
 *   depth ranges of the tile.
 * - A brick covers the rectangle of the tile's columns that have entries
 *   (rect: its first and last column and row in the tile), not the whole
 *   tile: a ray through its empty columns gets no fragment.
 * - Column entry: first = the index in its list of the first supersegment
 *   whose back >= the brick's front, count = how many from there have
 *   front <= the brick's back (closed: one that only touches a face is
 *   counted and composites a zero length). A count above 254 is stored as
 *   255: read on to the list's end (a column that no halving can thin,
 *   e.g. many thin supersegments at one code). */
#ifndef VDI_GLES2_BRICKS_H
#define VDI_GLES2_BRICKS_H

#include <stdint.h>
#include "vdi.h"

/* Supersegments per column and brick above which a brick is halved. */
#define VDI__BRICK_MAX_COUNT 12u
/* The count that means "read on to the list's end". */
#define VDI__BRICK_OPEN 255u

typedef struct vdi__bricks {
    uint64_t *offsets;     /* tiles + 1: tile t has bricks [offsets[t], offsets[t + 1]) */
    vdi_qsegment *box;     /* per brick: front, back codes (colour fields 0) */
    uint32_t *cols;        /* per brick span * span, row-major: first << 8 | count */
    uint8_t *rect;         /* per brick: first column, first row, last column, last
                            * row with entries (in the tile, inclusive) */
    uint64_t count;        /* bricks */
    uint32_t max_count;    /* the largest column count stored (VDI__BRICK_OPEN: some
                            * column reads on to its list's end) */
} vdi__bricks;

/* Builds the bricks of the lists (offsets over width * height lists in
 * row-major order, qs sorted within each list as R-0302 requires) on the
 * grid of vdi__grid_cells tiles of span. Returns 0, or -1 when out of
 * memory (b is then empty). */
int vdi__bricks_build(uint32_t width, uint32_t height, uint32_t span,
                      const uint64_t *offsets, const vdi_qsegment *qs, vdi__bricks *b);
void vdi__bricks_free(vdi__bricks *b);

#endif
