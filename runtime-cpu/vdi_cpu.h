/* vdi_cpu.h — the exact reference renderer of VDIs, in double precision.
 *
 * Per output pixel it intersects the view ray exactly with every frustum it
 * crosses (a slab test in the generating camera's clip space, where each
 * frustum is an axis-aligned box), sorts the pieces by depth and composites
 * them front to back with kappa = 1 - (1 - alpha)^(l / mu) (paper Alg. 2,
 * Eq. 6). It needs no list ordering, so it checks the GLES2 runtime
 * independently. Multi-threaded; the same API shape as
 * runtime-gles2/vdi_gles2.h.
 *
 * How to use it
 *   vdi_cpu_create(img, NULL, &r);           img: float form, or the codes
 *   vdi_cpu_set_view(r, view, proj, w, h);   any camera, any size
 *   vdi_cpu_render(r, rgba, &stats);         premultiplied RGBA floats
 *   vdi_cpu_destroy(r);
 *
 * Definitions (binding; cpu.c's top comment has the derivation)
 *   - Rays: pixel-centre rays of the new camera, NDC (-1 + (2x+1)/W,
 *     1 - (2y+1)/H) unprojected through inverse(proj view) at NDC z = -1
 *     and +1; each runs from the near plane to the far plane (a camera
 *     inside the volume sees what lies in front of its near plane). These
 *     are the encoder's rays: at the generating view the image is the
 *     raycast the VDI was made from, to float rounding.
 *   - mu = (back - front) / cos theta, theta between the generating
 *     pixel-centre ray and the generating view axis (1 for orthographic);
 *     l = length of the new ray inside the frustum (world units).
 *   - kappa = -expm1((l / mu) log1p(-alpha)); alpha = 1: kappa = 1 for
 *     l > 0; l = 0: kappa = 0; mu = 0 (front == back, a surface of no
 *     thickness): kappa = alpha where the ray crosses its plane, nothing for
 *     a ray lying in it. Pieces with equal entry: the thin surface first.
 *   - Faces are half-open (a pixel owns its left and top lines, a
 *     supersegment its front plane), so a ray lying exactly in a face plane
 *     is counted once.
 *   - Result: C += T kappa c, T *= 1 - kappa, in double; out (C, 1 - T).
 *
 * Hostile data: supersegments with inverted or non-finite depths, a front
 * at or behind the eye plane of a perspective camera, or alpha <= 0 are
 * skipped; colours and opacities are clamped to [0, 1]; inconsistent
 * offsets give VDI_CPU_ERR_ARG. It never prints, exits or asserts.
 *
 * Cost: a two-level 2D DDA through the generating pixel grid (8 x 8 blocks,
 * then pixels), in t along each ray, after clipping to the data's depth
 * range and to the rectangle of non-empty pixels; only visited lists are
 * tested, by binary search in depth. Output pixels are computed
 * independently, so the image does not depend on the thread count.
 * Memory: 56 bytes per supersegment plus 33 per generating pixel. */
#ifndef VDI_CPU_H
#define VDI_CPU_H

#include "vdi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum vdi_cpu_result {
    VDI_CPU_OK = 0,
    VDI_CPU_ERR_ARG,
    VDI_CPU_ERR_NOMEM,
    VDI_CPU_ERR_THREAD,
    VDI_CPU_RESULT_COUNT
} vdi_cpu_result;
const char *vdi_cpu_result_string(vdi_cpu_result r);

typedef struct vdi_cpu_options {
    int threads;        /* default 0: all online cores (at most 256) */
    int use_quantized;  /* 1: render the codes (qseg) even if seg exists;
                           default 0: the float form when present */
} vdi_cpu_options;

typedef struct vdi_cpu_renderer vdi_cpu_renderer;

typedef struct vdi_cpu_stats {
    uint64_t pieces;          /* ray-frustum intersections composited (the
                                 runtime's "fragments") */
    uint64_t covered_pixels;  /* pixels with at least one piece */
} vdi_cpu_stats;

/* The renderer keeps a pointer to img, which must outlive it. */
vdi_cpu_result vdi_cpu_create(const vdi_image *img, const vdi_cpu_options *opt,
                              vdi_cpu_renderer **out);
/* View and projection of the new camera, and the output size. */
vdi_cpu_result vdi_cpu_set_view(vdi_cpu_renderer *r, const double view[16],
                                const double proj[16], uint32_t width,
                                uint32_t height);
/* Premultiplied RGBA, width*height*4 floats, row 0 at the top. */
vdi_cpu_result vdi_cpu_render(vdi_cpu_renderer *r, float *rgba,
                              vdi_cpu_stats *stats);
void vdi_cpu_destroy(vdi_cpu_renderer *r);

#ifdef __cplusplus
}
#endif
#endif
