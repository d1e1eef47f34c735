/* render_gl.c — PLACEHOLDER until the GLES2 helper lands the gles2 and
 * osmesa backends of `vdi render` (must not ship). */
#include "render_backend.h"

#include <stdio.h>

static int gl_open(void **ctx, const unsigned char *data, size_t size, uint32_t width,
                   uint32_t height, render_load_info *info, char *err, size_t errlen)
{
    (void)data; (void)size; (void)width; (void)height; (void)info;
    *ctx = NULL;
    snprintf(err, errlen, "backend not built yet");
    return -1;
}

static int gl_frame(void *ctx, const double view[16], const double proj[16], float *rgba,
                    render_frame_info *info, char *err, size_t errlen)
{
    (void)ctx; (void)view; (void)proj; (void)rgba; (void)info;
    snprintf(err, errlen, "backend not built yet");
    return -1;
}

static void gl_close(void *ctx) { (void)ctx; }

const render_backend render_backend_gles2 = { "gles2", gl_open, gl_frame, gl_close };
const render_backend render_backend_osmesa = { "osmesa", gl_open, gl_frame, gl_close };
