/* cmd_render.c — `vdi render FILE.vdi -o OUT.png [--backend gles2|osmesa|cpu]
 * [--orbit DEG] [--size WxH] [--repeat N] [--background R,G,B] [--json]`
 * (../shared/CLI.md). The camera is the generating camera stored in the
 * file, rotated by --orbit about the header's up axis through the centre of
 * its bounds (vdi_camera_rotate), its projection re-fitted to --size
 * (vdi_camera_reaspect). The drawing is a backend's (render_backend.h). */
#include "cli.h"
#include "render_backend.h"
#include "vdi_image.h"

#include <stdlib.h>
#include <string.h>

#define MAX_REPEAT 100000

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vdi render FILE.vdi -o OUT.png [--backend gles2|osmesa|cpu]\n"
            "                  [--orbit DEG] [--size WxH] [--repeat N]\n"
            "                  [--background R,G,B] [--json]\n\n"
            "Draws a VDI from its generating camera rotated by --orbit DEG about the\n"
            "file's up axis through the centre of its bounds.\n"
            "  --backend B     gles2 (default: the runtime on a headless EGL context),\n"
            "                  osmesa (the runtime on OSMesa), cpu (the exact reference\n"
            "                  renderer, all cores)\n"
            "  --orbit DEG     rotation relative to the generating camera (default 0)\n"
            "  --size WxH      output size (default: the VDI's); the vertical field of\n"
            "                  view (or view height) is kept\n"
            "  --repeat N      draw N frames, the view moving by 1 degree per frame from\n"
            "                  --orbit; timings are medians; OUT.png is the first frame\n"
            "  --background C  R,G,B in 0..255 under the image (default 0,0,0)\n"
            "  --json          one JSON object: load_ms (file read, decode, upload,\n"
            "                  geometry), order_ms, draw_ms, frame_ms (the whole frame\n"
            "                  call), gpu_bytes, supersegments, fragments (fragments or\n"
            "                  ray-frustum pieces), covered_pixels, width, height,\n"
            "                  frames, backend\n");
}

static int usage_error(const char *fmt, const char *arg)
{
    cli_error(CLI_USAGE, "render", fmt, arg);
    return CLI_USAGE;
}

int cmd_render(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *bname = "gles2", *v;
    const render_backend *be = NULL;
    uint32_t width = 0, height = 0;
    double orbit = 0.0;
    long repeat = 1;
    uint8_t bg[3] = { 0, 0, 0 };
    int json = 0, i, rc = CLI_FAIL;
    unsigned char *data = NULL;
    size_t size;
    vdi_reader *rd = NULL;
    vdi_header h;
    vdi_error e;
    vdi_result vr;
    void *ctx = NULL;
    render_load_info li;
    float *rgba = NULL, *first = NULL;
    double *order = NULL, *draw = NULL, *frame = NULL, t0, load_ms;
    uint64_t fragments = 0, covered = 0;
    char err[512];
    vdi_rgb8 img = { 0, 0, NULL };
    vdi_img_result ir;
    long f;
    cli_progress prog = { -1, "render" };

    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return CLI_OK;
        } else if (strcmp(a, "--json") == 0) {
            json = 1;
        } else if (strcmp(a, "-o") == 0) {
            if (!(out = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(a, "--backend") == 0) {
            if (!(bname = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(a, "--orbit") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_double(v, &orbit))
                return usage_error("--orbit wants degrees, got '%s'", v);
        } else if (strcmp(a, "--size") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_size(v, &width, &height))
                return usage_error("--size wants WxH (1..65536 each), got '%s'", v);
        } else if (strcmp(a, "--repeat") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_int(v, 1, MAX_REPEAT, &repeat))
                return usage_error("--repeat wants 1..100000 frames, got '%s'", v);
        } else if (strcmp(a, "--background") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_rgb(v, bg))
                return usage_error("--background wants R,G,B in 0..255, got '%s'", v);
        } else if (a[0] == '-' && a[1] != '\0') {
            return usage_error("unknown flag '%s'", a);
        } else if (!in) {
            in = a;
        } else {
            return usage_error("too many arguments ('%s')", a);
        }
    }
    if (!in)
        return usage_error("needs a .vdi file%s", "");
    if (!out)
        return usage_error("needs -o OUT.png%s", "");
    if (json && strcmp(out, "-") == 0)
        return usage_error("--json and -o - both want stdout%s", "");
    if (strcmp(bname, "cpu") == 0)
        be = &render_backend_cpu;
    else if (strcmp(bname, "gles2") == 0)
        be = &render_backend_gles2;
    else if (strcmp(bname, "osmesa") == 0)
        be = &render_backend_osmesa;
    else
        return usage_error("--backend wants gles2, osmesa or cpu, got '%s'", bname);

    /* load_ms runs from the file read to a backend ready to draw. */
    t0 = cli_now_ms();
    if (cli_read_file(in, &data, &size) != 0)
        return cli_io_error("render", in);
    memset(&e, 0, sizeof e);
    vr = vdi_reader_open(data, size, NULL, &rd, &e);
    if (vr != VDI_OK) {
        cli_error(CLI_FAIL, "render", "%s: %s%s%s", in, e.rule, e.rule[0] ? " " : "",
                  e.message[0] ? e.message : vdi_result_string(vr));
        goto done;
    }
    h = *vdi_reader_header(rd);
    vdi_reader_close(rd);
    rd = NULL;
    if (!width) {
        width = h.width;
        height = h.height;
    }
    memset(&li, 0, sizeof li);
    err[0] = '\0';
    if (be->open(&ctx, data, size, width, height, &li, err, sizeof err) != 0) {
        cli_error(CLI_FAIL, "render", "%s: %s backend: %s", in, be->name, err);
        ctx = NULL;
        goto done;
    }
    load_ms = cli_now_ms() - t0;
    free(data);
    data = NULL;

    /* width, height <= 65536: the byte count fits 64 bits; it must fit
     * size_t too (32-bit builds). */
    if ((uint64_t)width * height * 4 * sizeof *rgba > (uint64_t)SIZE_MAX) {
        cli_error(CLI_FAIL, "render", "a %ux%u image does not fit in memory", width, height);
        goto done;
    }
    rgba = malloc((size_t)width * height * 4 * sizeof *rgba);
    first = repeat > 1 ? malloc((size_t)width * height * 4 * sizeof *first) : NULL;
    order = malloc((size_t)repeat * sizeof *order);
    draw = malloc((size_t)repeat * sizeof *draw);
    frame = malloc((size_t)repeat * sizeof *frame);
    if (!rgba || (repeat > 1 && !first) || !order || !draw || !frame) {
        cli_error(CLI_FAIL, "render", "out of memory for a %ux%u image", width, height);
        goto done;
    }
    for (f = 0; f < repeat; f++) {
        double view[16], proj[16], ft;
        render_frame_info fi;
        vdi_camera_rotate(h.view, h.up, h.bounds_min, h.bounds_max, orbit + (double)f,
                          view);
        vdi_camera_reaspect(h.proj, h.projection, width, height, proj);
        memset(&fi, 0, sizeof fi);
        ft = cli_now_ms();
        if (be->frame(ctx, view, proj, rgba, &fi, err, sizeof err) != 0) {
            cli_error(CLI_FAIL, "render", "%s: %s backend, frame %ld: %s", in, be->name, f,
                      err);
            goto done;
        }
        frame[f] = cli_now_ms() - ft;
        order[f] = fi.order_ms;
        draw[f] = fi.draw_ms;
        if (f == 0) {
            fragments = fi.fragments;
            covered = fi.covered_pixels;
            if (first)
                memcpy(first, rgba, (size_t)width * height * 4 * sizeof *rgba);
        }
        if (repeat > 1 && cli_stderr_is_tty())
            cli_progress_show(&prog, (double)(f + 1) / (double)repeat);
    }
    cli_progress_end(&prog);

    ir = vdi_rgb8_alloc(&img, width, height);
    if (ir == VDI_IMG_OK)
        ir = vdi_rgba_to_rgb8(first ? first : rgba, width, height, bg, &img);
    if (ir == VDI_IMG_OK) {
        cli_commit_begin();
        ir = cli_png_write(out, &img);
        cli_commit_end();
    }
    if (ir != VDI_IMG_OK) {
        cli_error(CLI_FAIL, "render", "%s: %s", out, cli_img_message(ir));
        goto done;
    }
    {
        double om = cli_median(order, (int)repeat), dm = cli_median(draw, (int)repeat);
        double fm = cli_median(frame, (int)repeat);
        if (json) {
            cli_json j;
            cli_json_begin(&j, stdout);
            cli_json_num(&j, "load_ms", load_ms);
            cli_json_num(&j, "order_ms", om);
            cli_json_num(&j, "draw_ms", dm);
            cli_json_num(&j, "frame_ms", fm);
            cli_json_int(&j, "gpu_bytes", (long long)li.gpu_bytes);
            cli_json_int(&j, "supersegments", (long long)li.supersegments);
            cli_json_int(&j, "fragments", (long long)fragments);
            cli_json_int(&j, "covered_pixels", (long long)covered);
            cli_json_int(&j, "width", (long long)width);
            cli_json_int(&j, "height", (long long)height);
            cli_json_int(&j, "frames", (long long)repeat);
            cli_json_str(&j, "backend", be->name);
            cli_json_end(&j);
        } else {
            fprintf(strcmp(out, "-") == 0 ? stderr : stdout, "%s: %ux%u, %s backend, %llu supersegments, %llu fragments; load "
                   "%.1f ms, frame %.1f ms (order %.1f, draw %.1f)%s\n",
                   out, width, height, be->name, (unsigned long long)li.supersegments,
                   (unsigned long long)fragments, load_ms, fm, om, dm,
                   repeat > 1 ? " (medians)" : "");
        }
    }
    rc = CLI_OK;
done:
    if (ctx)
        be->close(ctx);
    vdi_reader_close(rd);
    free(data);
    free(rgba);
    free(first);
    free(order);
    free(draw);
    free(frame);
    vdi_rgb8_free(&img);
    return rc;
}
