/* order.c — the O(L) back-to-front order of a VDI's boxes for a new view,
 * with no comparison sort.
 *
 * Why it is valid. In the generating camera's box-column space every list
 * is a column of boxes over one pixel cell. Take the new eye as the
 * homogeneous point K = (X, Y, D, h) of that space (h = 0: orthographic new
 * camera, K is the direction towards the viewer) and w its projective
 * weight (D for a perspective generating camera, h for an orthographic
 * one). A view ray is the segment from K to a box point B (w_B > 0); its
 * image in the generating pixel plane is a straight line through the
 * eye's projection (X/w, Y/w). Writing x(t) for the NDC x of K + t(B - K):
 *   x(t) - X/w = t (dX w - X dw) / (w(t) w),   x'(t) = (dX w - X dw) / w(t)^2,
 * so for w > 0 the ray moves monotonically away from the eye's column in x
 * (and likewise in y); for w < 0 it moves monotonically towards it; for
 * w = 0 it moves in the fixed direction -sign(X) (the limit of w -> 0+,
 * an eye cell at infinity). Hence along any ray |col - c0| and |row - r0|
 * never decrease (w > 0): drawing rows from the farthest to the nearest on
 * each side of r0 (the two sides never share a ray), then r0, and likewise
 * the columns within each row, draws every box a ray meets later before
 * every box it meets earlier. For w < 0 the same sequence reversed.
 * Within a column the depth d along a ray is monotone too: boxes entirely
 * before the eye's depth are met from the far end (draw them near to
 * far), boxes beyond it from the near end (draw far to near), and a box
 * containing the eye's depth is met first by both kinds of ray (draw it
 * last). Columns are convex, so a ray meets each column in one interval and
 * the two levels of the order compose. */
#include "order.h"

#include <math.h>

const uint8_t vdi__box_faces[6][4] = {
    { 0, 2, 6, 4 },   /* x >= x0: the left face, cx = 0 */
    { 1, 3, 7, 5 },   /* x <= x1: cx = 1 */
    { 2, 3, 7, 6 },   /* y >= y0: the lower pixel edge, cy = 1 */
    { 0, 1, 5, 4 },   /* y <= y1: the upper pixel edge, cy = 0 */
    { 0, 1, 3, 2 },   /* d >= front: cz = 0 */
    { 4, 5, 7, 6 }    /* d <= back: cz = 1 */
};

/* floor(v) as a cell index clamped to [-1, n]: beyond the grid on either
 * side every cell is on one side of the eye. */
static int32_t cell_of(double v, uint32_t n)
{
    if (!(v >= 0.0))          /* also NaN: any side is valid for it */
        return -1;
    if (v >= (double)n)
        return (int32_t)n;
    return (int32_t)floor(v);
}

void vdi__order_plan(const double k[4], int gen_ortho, uint32_t width,
                     uint32_t height, double depth_near, double depth_step,
                     vdi__order_key *key)
{
    double w = gen_ortho ? k[3] : k[2];
    double ex, ey;
    uint32_t nc = width, nr = height;
    if (w == 0.0) {
        /* Direction in the pixel plane: the eye's cell is at infinity in
         * the direction of (X, Y) (pixel rows grow downwards). */
        key->reverse = 0;
        key->c0 = k[0] > 0.0 ? (int32_t)nc : -1;
        key->r0 = k[1] > 0.0 ? -1 : (int32_t)nr;
    } else {
        ex = (k[0] / w + 1.0) * 0.5 * (double)width;
        ey = (1.0 - k[1] / w) * 0.5 * (double)height;
        key->reverse = w < 0.0;
        key->c0 = cell_of(ex, nc);
        key->r0 = cell_of(ey, nr);
    }
    /* Depth: a box is before the eye when back < d_E (the eye's planar
     * depth, code units); for a direction eye all boxes are on one side. */
    if (k[3] > 0.0) {
        double c = (k[2] / k[3] - depth_near) / depth_step;
        if (!(c >= 0.0))
            key->t = -1;
        else if (c >= 65535.0)
            key->t = 65535;
        else
            key->t = (int32_t)floor(c);
    } else {
        key->t = k[2] > 0.0 ? 65535 : -1;
    }
    key->ce = k[3] > 0.0 ? (k[2] / k[3] - depth_near) / depth_step : 0.0;
    key->k[0] = k[0];
    key->k[1] = k[1];
    key->k[2] = k[2];
    key->k[3] = k[3];
    key->gen_ortho = gen_ortho;
}

void vdi__order_axis(int32_t n, int32_t c0, int reverse, uint32_t *seq)
{
    int32_t i, m = 0;
    int32_t lo = c0 < 0 ? 0 : (c0 > n ? n : c0);   /* cells [0, lo) before c0 */
    for (i = 0; i < lo; i++)
        seq[m++] = (uint32_t)i;
    for (i = n - 1; i > c0 && i >= 0; i--)
        seq[m++] = (uint32_t)i;
    if (c0 >= 0 && c0 < n)
        seq[m++] = (uint32_t)c0;
    if (reverse) {
        for (i = 0; i < m / 2; i++) {
            uint32_t t = seq[i];
            seq[i] = seq[m - 1 - i];
            seq[m - 1 - i] = t;
        }
    }
}

uint64_t vdi__order_max_runs(uint64_t boxes, uint64_t lists, uint32_t block_boxes)
{
    /* Runs break only where the next box lies in another block: inside a
     * list the near-to-far part, the far-to-near part and the straddling
     * box each cross a block boundary at most boxes/block_boxes + 1 times;
     * and once between lists. */
    return 2u * (boxes / block_boxes) + 4u * lists + 4u;
}

typedef struct writer {
    uint16_t *idx16;
    uint32_t *idx32;
    uint64_t n;                /* indices the stream needs so far */
    uint64_t cap;              /* indices the array holds */
    uint32_t block_boxes;
    vdi__run *runs;
    uint64_t nruns;
} writer;

/* The silhouette of a box that shows exactly one face of each pair
 * (mask: one bit of each of 0-1, 2-3, 4-5; the usual case, the eye outside
 * all three slabs): its three back faces meet at the corner a and tile the
 * convex hexagon of the six corners other than a and its opposite 7 - a,
 * in the cycle a^1, a^3, a^2, a^6, a^4, a^5 (each step one box edge). It is
 * drawn as 4 triangles instead of the faces' 6: one half of each back face
 * (a^1 a^3 a^2, a^2 a^6 a^4, a^4 a^5 a^1) and the triangle a^1 a^2 a^4 that
 * cuts the corner a off. That one is never seen edge-on (the eye is beyond
 * it, away from a, by at least twice a's distance to it in box units), so
 * no triangle is a sliver that a side face was not. Fragments of it lie
 * inside the box, not on its exit face: box.frag takes the ray's whole
 * piece in the box, both sides of P. Writes the 12 corner numbers; returns
 * 0 when mask is not of that kind. */
unsigned vdi__box_silhouette(unsigned mask, uint8_t out[VDI__INDICES_PER_HEXAGON])
{
    static const uint8_t tri[12] = { 1, 3, 2, 2, 6, 4, 4, 5, 1, 1, 2, 4 };
    unsigned a, i;
    if (((mask & 3u) != 1u && (mask & 3u) != 2u) ||
        (((mask >> 2) & 3u) != 1u && ((mask >> 2) & 3u) != 2u) ||
        (((mask >> 4) & 3u) != 1u && ((mask >> 4) & 3u) != 2u))
        return 0;
    /* the corner on all three back faces (vdi__box_faces: bit 0 is cx = 0,
     * bit 2 cy = 1, bit 4 cz = 0) */
    a = ((mask & 1u) ? 0u : 1u) | ((mask & 4u) ? 2u : 0u) | ((mask & 16u) ? 0u : 4u);
    for (i = 0; i < VDI__INDICES_PER_HEXAGON; i++)
        out[i] = (uint8_t)(a ^ tri[i]);
    return VDI__INDICES_PER_HEXAGON;
}

/* The corner numbers of the triangles drawn for a box whose back faces are
 * mask: its silhouette hexagon when it shows one face of each pair, else
 * the back faces themselves. Returns how many (a multiple of 3). */
static unsigned box_corners(unsigned mask, uint8_t out[VDI__MAX_INDICES_PER_BOX])
{
    unsigned f, n = vdi__box_silhouette(mask, out);
    if (n)
        return n;
    for (f = 0; f < 6; f++) {
        const uint8_t *q = vdi__box_faces[f];
        if (!((mask >> f) & 1u))
            continue;
        out[n] = q[0]; out[n + 1] = q[1]; out[n + 2] = q[2];
        out[n + 3] = q[0]; out[n + 4] = q[2]; out[n + 5] = q[3];
        n += VDI__INDICES_PER_FACE;
    }
    return n;
}

/* The triangles of one box whose back faces are mask. */
static void emit(writer *w, uint64_t box, unsigned mask)
{
    uint8_t c[VDI__MAX_INDICES_PER_BOX];
    unsigned i, cnt = box_corners(mask, c);
    if (!cnt)
        return;
    if (w->n + cnt > w->cap) {
        w->n += cnt;   /* counted, not written */
        return;
    }
    if (w->idx32) {
        uint32_t base = (uint32_t)(box * VDI__VERTICES_PER_BOX);
        uint32_t *o = w->idx32 + w->n;
        for (i = 0; i < cnt; i++)
            o[i] = base + c[i];
    } else {
        uint32_t block = (uint32_t)(box / w->block_boxes);
        uint16_t base = (uint16_t)((box - (uint64_t)block * w->block_boxes) * VDI__VERTICES_PER_BOX);
        uint16_t *o = w->idx16 + w->n;
        if (w->nruns == 0 || w->runs[w->nruns - 1].block != block) {
            vdi__run *r = &w->runs[w->nruns++];
            r->block = block;
            r->first = w->n;
            r->count = 0;
        }
        for (i = 0; i < cnt; i++)
            o[i] = (uint16_t)(base + c[i]);
        w->runs[w->nruns - 1].count += cnt;
    }
    w->n += cnt;
}

/* The depth faces of a box that are back faces: front (bit 4) when the eye
 * is deeper than the front plane, back (bit 5) when it is shallower than
 * the back plane. A direction eye has one answer for all boxes (front_back
 * is that mask: g = d of K for the front face, -d for the back one). */
static unsigned depth_faces(const vdi_qsegment *q, double ce, unsigned front_back)
{
    if (front_back == 64u)
        return ((double)q->front < ce ? 16u : 0u) | ((double)q->back > ce ? 32u : 0u);
    return front_back;
}

/* The lateral back faces (bits 0-3) of the pixel rectangle [px0, px1) x
 * [py0, py1) for the eye k of weight wk. */
static unsigned lateral_faces(const double *k, double wk, uint32_t width, uint32_t height,
                              uint32_t px0, uint32_t px1, uint32_t py0, uint32_t py1)
{
    double x0 = -1.0 + 2.0 * (double)px0 / width, x1 = -1.0 + 2.0 * (double)px1 / width;
    double y1 = 1.0 - 2.0 * (double)py0 / height, y0 = 1.0 - 2.0 * (double)py1 / height;
    return (k[0] - x0 * wk > 0.0 ? 1u : 0u) | (x1 * wk - k[0] > 0.0 ? 2u : 0u) |
           (k[1] - y0 * wk > 0.0 ? 4u : 0u) | (y1 * wk - k[1] > 0.0 ? 8u : 0u);
}

uint64_t vdi__order_write(uint32_t width, uint32_t height,
                          const uint64_t *offsets, const vdi_qsegment *qs,
                          const uint32_t *rows, const uint32_t *cols,
                          const vdi__order_key *key, uint16_t *idx16,
                          uint32_t *idx32, uint64_t cap, uint32_t block_boxes,
                          vdi__run *runs, uint64_t *nruns)
{
    writer w;
    uint32_t ri, ci;
    int32_t t = key->t;
    /* Back faces: g_f(K) > 0 (shaders/box.vert's constraints at the eye;
     * w = the eye's projective weight). Lateral ones per column and row,
     * depth ones per box from its codes against the eye's depth. */
    const double *k = key->k;
    double wk = key->gen_ortho ? k[3] : k[2];
    /* depth_faces: 64 = decide per box; else the mask for every box */
    unsigned front_back = k[3] > 0.0 ? 64u : (k[2] > 0.0 ? 16u : (k[2] < 0.0 ? 32u : 0u));
    w.idx16 = idx16;
    w.idx32 = idx32;
    w.cap = cap;
    w.n = 0;
    w.block_boxes = block_boxes ? block_boxes : 1;
    w.runs = runs;
    w.nruns = 0;
    for (ri = 0; ri < height; ri++) {
        uint32_t row = rows[ri];
        uint64_t rowbase = (uint64_t)row * width;
        for (ci = 0; ci < width; ci++) {
            uint32_t col = cols[ci];
            uint64_t p = rowbase + col;
            uint64_t b = offsets[p], e = offsets[p + 1];
            uint64_t i, j;
            unsigned lat;
            if (b == e)
                continue;
            lat = lateral_faces(k, wk, width, height, col, col + 1u, row, row + 1u);
            /* The depth order within a column does not depend on the
             * side of the generating eye plane the eye is on. */
            for (i = b; i < e && (int32_t)qs[i].back <= t; i++)
                emit(&w, i, lat | depth_faces(&qs[i], key->ce, front_back));
            for (j = e; j > i && (int32_t)qs[j - 1].front > t; j--)
                emit(&w, j - 1, lat | depth_faces(&qs[j - 1], key->ce, front_back));
            for (; i < j; i++)
                emit(&w, i, lat | depth_faces(&qs[i], key->ce, front_back));
        }
    }
    if (nruns)
        *nruns = w.nruns;
    return w.n;
}
