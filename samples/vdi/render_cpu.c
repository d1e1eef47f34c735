/* render_cpu.c — the `cpu` backend of `vdi render`: the exact reference
 * renderer of runtime-cpu on the file's quantized codes (what the file
 * holds), validated first so that a broken file is refused with its rule. */
#include "render_backend.h"
#include "cli.h"
#include "vdi_cpu.h"

#include <stdlib.h>
#include <string.h>

typedef struct cpu_ctx {
    vdi_image *img;
    vdi_cpu_renderer *r;
    uint32_t width, height;
} cpu_ctx;

static void cpu_close(void *p)
{
    cpu_ctx *c = p;
    if (!c)
        return;
    vdi_cpu_destroy(c->r);
    vdi_image_destroy(c->img);
    free(c);
}

static void vdi_err_text(const vdi_error *e, vdi_result r, char *err, size_t errlen)
{
    if (e->rule[0])
        snprintf(err, errlen, "%s %s", e->rule, e->message);
    else if (e->message[0])
        snprintf(err, errlen, "%s", e->message);
    else
        snprintf(err, errlen, "%s", vdi_result_string(r));
}

static int cpu_open(void **ctx, const unsigned char *data, size_t size, uint32_t width,
                    uint32_t height, render_load_info *info, char *err, size_t errlen)
{
    cpu_ctx *c = calloc(1, sizeof *c);
    vdi_read_options ro;
    vdi_cpu_options co;
    vdi_error e;
    vdi_result vr;
    vdi_cpu_result cr;
    double t0 = cli_now_ms();

    *ctx = NULL;
    if (!c) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    memset(&ro, 0, sizeof ro);
    memset(&e, 0, sizeof e);
    vr = vdi_read_memory(data, size, &ro, &c->img, &e);
    if (vr == VDI_OK)
        vr = vdi_validate(c->img, &e);
    if (vr != VDI_OK) {
        vdi_err_text(&e, vr, err, errlen);
        cpu_close(c);
        return -1;
    }
    memset(&co, 0, sizeof co);
    co.use_quantized = 1;
    cr = vdi_cpu_create(c->img, &co, &c->r);
    if (cr != VDI_CPU_OK) {
        snprintf(err, errlen, "%s", vdi_cpu_result_string(cr));
        cpu_close(c);
        return -1;
    }
    c->width = width;
    c->height = height;
    info->load_ms = cli_now_ms() - t0;
    info->gpu_bytes = 0;
    info->supersegments = c->img->count;
    *ctx = c;
    return 0;
}

static int cpu_frame(void *p, const double view[16], const double proj[16], float *rgba,
                     render_frame_info *info, char *err, size_t errlen)
{
    cpu_ctx *c = p;
    vdi_cpu_stats st;
    vdi_cpu_result r;
    double t0 = cli_now_ms();
    r = vdi_cpu_set_view(c->r, view, proj, c->width, c->height);
    if (r == VDI_CPU_OK)
        r = vdi_cpu_render(c->r, rgba, &st);
    if (r != VDI_CPU_OK) {
        snprintf(err, errlen, "%s", vdi_cpu_result_string(r));
        return -1;
    }
    info->order_ms = 0.0;   /* the reference renderer needs no list order */
    info->draw_ms = cli_now_ms() - t0;
    info->fragments = st.pieces;
    info->covered_pixels = st.covered_pixels;
    return 0;
}

const render_backend render_backend_cpu = { "cpu", cpu_open, cpu_frame, cpu_close };
