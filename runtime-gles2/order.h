/* order.h — per-view back-to-front order of the boxes (private; pure CPU,
 * unit-tested without GL). */
#ifndef VDI_GLES2_ORDER_H
#define VDI_GLES2_ORDER_H

#include <stdint.h>
#include "vdi.h"

/* Corners of a box: i = cx + 2 cy + 4 cz (cx: right pixel edge, cy: lower
 * pixel edge, cz: back face). Face f of the 6 (x0, x1, y-lower, y-upper,
 * front, back: the order of the constraints g_f >= 0 of shaders/box.vert)
 * is the quad vdi__box_faces[f], drawn as 2 triangles (GL_TRIANGLES). Only
 * the faces a view sees from behind are emitted (no face culling needed):
 * face f is a back face exactly when the eye K satisfies g_f(K) > 0. */
extern const uint8_t vdi__box_faces[6][4];
#define VDI__INDICES_PER_FACE 6u
#define VDI__INDICES_PER_HEXAGON 12u
#define VDI__MAX_INDICES_PER_BOX 36u
/* What the index arrays are first sized for: 3 back faces, the case of an
 * eye outside the box's three slabs (drawn as the 12 indices of their
 * silhouette hexagon; more only for boxes whose slabs hold the eye, which
 * grows the arrays once). */
#define VDI__TYPICAL_INDICES_PER_BOX 12u
#define VDI__VERTICES_PER_BOX 8u

/* A box showing one face of each pair (mask of back faces as above) is
 * drawn as the 4 triangles of its silhouette hexagon: writes their 12
 * corner numbers and returns 12; returns 0 for any other mask (those boxes
 * are drawn as their back faces, 2 triangles each). */
unsigned vdi__box_silhouette(unsigned mask, uint8_t out[VDI__INDICES_PER_HEXAGON]);

/* What the order of one view depends on. */
typedef struct vdi__order_key {
    int32_t r0, c0;   /* the eye's cell; rows/columns beyond the grid allowed */
    int reverse;      /* 1: the eye is behind the generating eye plane */
    int32_t t;        /* depth threshold code: boxes with back <= t are before the eye */
    double k[4];      /* the eye (below), for the back-face tests */
    double ce;        /* the eye's depth in code units (h = 1) */
    int gen_ortho;
} vdi__order_key;

/* The boxes live on the generating camera's pixel grid, one column of
 * boxes (a list's supersegments) per pixel. */

/* The eye as a homogeneous point of the generating camera's box-column
 * space Q = (x_c, y_c, d, h) (see shaders/box.vert): h = 1 for a
 * perspective new camera (its eye point), h = 0 for an orthographic one
 * (the direction towards the viewer). */
void vdi__order_plan(const double k[4], int gen_ortho, uint32_t width,
                     uint32_t height, double depth_near, double depth_step,
                     vdi__order_key *key);

/* Visit order of one axis of n cells for the eye's cell c0: cells on each
 * side of c0 from the farthest to the nearest, then c0 (reverse: the exact
 * opposite sequence). seq has n entries. */
void vdi__order_axis(int32_t n, int32_t c0, int reverse, uint32_t *seq);

/* One draw of the 16-bit path: indices [first, first + count) of the
 * stream address the vertices of block `block` (block_boxes boxes each). */
typedef struct vdi__run {
    uint32_t block;
    uint64_t first, count;
} vdi__run;

/* Upper bound of runs the 16-bit path may need. */
uint64_t vdi__order_max_runs(uint64_t boxes, uint64_t lists, uint32_t block_boxes);

/* Writes the index stream of every box in back-to-front order: lists
 * (offsets[] over the pixels in row-major order) by rows[] then cols[]
 * (vdi__order_axis over the pixels), within a list by the depth threshold
 * of key; per box the triangles of its back faces. idx16 or idx32
 * (exactly one non-NULL) holds cap indices. For idx16, runs[] (vdi__order_max_runs entries)
 * receives the draws and *nruns their count. Returns the number of indices
 * the stream needs: when that exceeds cap, only a prefix was written and
 * the caller grows its arrays and writes again. */
uint64_t vdi__order_write(uint32_t width, uint32_t height,
                          const uint64_t *offsets, const vdi_qsegment *qs,
                          const uint32_t *rows, const uint32_t *cols,
                          const vdi__order_key *key, uint16_t *idx16,
                          uint32_t *idx32, uint64_t cap, uint32_t block_boxes,
                          vdi__run *runs, uint64_t *nruns);

#endif
