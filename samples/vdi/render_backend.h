/* render_backend.h — the seam between `vdi render` (cmd_render.c: flags,
 * cameras, --repeat, timing medians, PNG, JSON) and the backends that draw:
 * cpu (runtime-cpu, render_cpu.c), gles2 and osmesa (runtime-gles2 on an
 * EGL surfaceless or an OSMesa context, render_gl.c). */
#ifndef VDI_RENDER_BACKEND_H
#define VDI_RENDER_BACKEND_H

#include <stddef.h>
#include <stdint.h>

typedef struct render_load_info {
    double load_ms;            /* read/decode, GPU upload, geometry */
    uint64_t gpu_bytes;        /* bytes the backend keeps for drawing (GPU buffers; CPU: 0) */
    uint64_t supersegments;
} render_load_info;

typedef struct render_frame_info {
    double order_ms;           /* list ordering for this view (cpu: 0) */
    double draw_ms;            /* draw, to glFinish (cpu: the whole render) */
    uint64_t fragments;        /* fragments or ray-frustum pieces, 0 if unknown */
    uint64_t covered_pixels;   /* pixels with at least one fragment, 0 if unknown */
} render_frame_info;

typedef struct render_backend {
    const char *name;
    /* Loads the file bytes for drawing at width x height. */
    int (*open)(void **ctx, const unsigned char *data, size_t size,
                uint32_t width, uint32_t height, render_load_info *info,
                char *err, size_t errlen);
    /* Draws one frame of the new camera; writes premultiplied RGBA floats,
     * width*height*4, row 0 at the top. Returns 0 on success. */
    int (*frame)(void *ctx, const double view[16], const double proj[16],
                 float *rgba, render_frame_info *info, char *err, size_t errlen);
    void (*close)(void *ctx);
} render_backend;

extern const render_backend render_backend_cpu;
extern const render_backend render_backend_gles2;
extern const render_backend render_backend_osmesa;

#endif
