/* vdi_cpu.h — the exact reference renderer of VDIs, in double precision.
 *
 * Per output pixel it intersects the view ray exactly with every frustum it
 * crosses (a slab test in the generating camera's clip space, where each
 * frustum is an axis-aligned box), sorts the pieces by depth and composites
 * them front to back with kappa = 1 - (1 - alpha)^(l / mu) (paper Alg. 2).
 * It needs no list ordering, so it checks the GLES2 runtime independently.
 * Multi-threaded; the same API shape as runtime-gles2/vdi_gles2.h. */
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
    int threads;        /* default 0: all online cores */
    int use_quantized;  /* 1: render the codes (qseg) even if seg exists;
                           default 0: the float form when present */
} vdi_cpu_options;

typedef struct vdi_cpu_renderer vdi_cpu_renderer;

typedef struct vdi_cpu_stats {
    uint64_t pieces;          /* ray-frustum intersections composited */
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
