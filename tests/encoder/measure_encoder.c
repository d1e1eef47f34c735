/* measure_encoder.c — the encoder's benchmark numbers (issue 3): not a
 * test, nothing is asserted. Built by `make $(TBIN)/measure_encoder`.
 *
 *   measure_encoder INPUT TF [WxH] [sections]
 *
 * sections (default all): t = timing (plain raycast against encode as the
 * CLI runs them, wall clock, min of 5, all cores and one core: overhead and
 * samples/s per core);
 * g = supersegments and bytes against gamma, with the error at 10 and 45
 * degrees; c = cap strategies at equal K; b = budget strategies at equal
 * budget. Errors: PSNR / SSIM (8-bit over black, as `vdi diff`) of the
 * float VDI drawn by the exact CPU renderer (runtime-cpu) against the
 * raycast ground truth of the same rotated view. */
#include "vdi_cpu.h"
#include "vdi_encoder.h"
#include "vdi_image.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

static vdi_volume *vol;
static vdi_tf tf;
static uint32_t W = 256, H = 256;
static double bmin[3], bmax[3];
static const double views[2] = { 10.0, 45.0 };
static vdi_rgb8 gt[2];

static void camera(double orbit, vdi_header *h)
{
    vdi_orbit o;
    vdi_orbit_defaults(&o);
    o.orbit_deg = orbit;
    memset(h, 0, sizeof *h);
    vdi_camera_orbit(&o, bmin, bmax, W, H, h);
    h->width = W;
    h->height = H;
}

static void to_rgb8(const float *rgba, vdi_rgb8 *out)
{
    static const uint8_t black[3] = { 0, 0, 0 };
    vdi_rgb8_alloc(out, W, H);
    vdi_rgba_to_rgb8(rgba, W, H, black, out);
}

static int cast(const vdi_raycast_options *o, double orbit, vdi_raycast_output *out, double *ms)
{
    vdi_header h;
    vdi_enc_error e;
    double t0;
    camera(orbit, &h);
    t0 = now_ms();
    if (vdi_raycast(vol, &tf, &h, o, out, &e) != VDI_ENC_OK) {
        fprintf(stderr, "raycast: %s\n", e.message);
        return 0;
    }
    if (ms)
        *ms = now_ms() - t0;
    return 1;
}

/* PSNR and SSIM of the VDI drawn at each rotated view. */
static void errors(const vdi_image *img, vdi_metrics m[2])
{
    vdi_cpu_renderer *r;
    float *rgba = (float *)malloc((size_t)W * H * 4 * sizeof *rgba);
    int k;
    vdi_cpu_create(img, NULL, &r);
    for (k = 0; k < 2; k++) {
        double view[16];
        vdi_rgb8 im = { 0, 0, NULL };
        vdi_camera_rotate(img->h.view, img->h.up, img->h.bounds_min, img->h.bounds_max,
                          views[k], view);
        vdi_cpu_set_view(r, view, img->h.proj, W, H);
        vdi_cpu_render(r, rgba, NULL);
        to_rgb8(rgba, &im);
        vdi_metrics_compute(&gt[k], &im, &m[k]);
        vdi_rgb8_free(&im);
    }
    vdi_cpu_destroy(r);
    free(rgba);
}

static void report(const char *label, const vdi_raycast_output *out)
{
    vdi_metrics m[2];
    size_t bytes = 0;
    vdi_write_size(out->vdi, NULL, &bytes, NULL);
    errors(out->vdi, m);
    printf("%-28s segs %9llu  mean %6.2f  bytes %9zu  gamma %.4f  10deg %6.2f dB %.4f  "
           "45deg %6.2f dB %.4f\n",
           label, (unsigned long long)out->vdi->count,
           out->nonempty_lists ? (double)out->vdi->count / out->nonempty_lists : 0.0, bytes,
           out->gamma, m[0].psnr, m[0].ssim, m[1].psnr, m[1].ssim);
    fflush(stdout);
}

static void timing(void)
{
    int threads[2] = { 0, 1 }, t, i, mode;
    for (t = 0; t < 2; t++) {
        double best[2] = { 1e30, 1e30 };
        uint64_t samples = 0, segs = 0;
        for (i = 0; i < 10; i++) {   /* alternating, min of 5 each */
            vdi_raycast_options o;
            vdi_raycast_output out;
            double ms;
            memset(&o, 0, sizeof o);
            o.threads = threads[t];
            mode = i & 1;
            o.want_vdi = mode;
            o.seg.gamma = 0.05;   /* the CLI's default */
            o.no_image = mode;    /* as `vdi encode` without --image */
            if (!cast(&o, 0.0, &out, &ms))
                return;
            if (ms < best[mode])
                best[mode] = ms;
            samples = out.samples;
            if (out.vdi)
                segs = out.vdi->count;
            vdi_raycast_output_free(&out);
        }
        printf("timing %ux%u threads %s: raycast %.1f ms, encode %.1f ms (gamma 0.05, %llu "
               "segs), overhead %.1f%%, %llu samples, %.1f Msamples/s%s\n",
               W, H, threads[t] ? "1" : "all", best[0], best[1], (unsigned long long)segs,
               100.0 * (best[1] / best[0] - 1.0), (unsigned long long)samples,
               samples / best[0] / 1e3, threads[t] ? " per core" : "");
        fflush(stdout);
    }
}

int main(int argc, char **argv)
{
    vdi_enc_error e;
    const char *sections = argc > 4 ? argv[4] : "tgcb";
    vdi_raycast_options o;
    vdi_raycast_output out;
    int k;
    if (argc < 3) {
        fprintf(stderr, "usage: measure_encoder INPUT TF [WxH] [tgcb]\n");
        return 1;
    }
    if (vdi_volume_load(argv[1], NULL, &vol, &e) != VDI_ENC_OK ||
        vdi_tf_resolve(argv[2], &tf, &e) != VDI_ENC_OK) {
        fprintf(stderr, "%s\n", e.message);
        return 2;
    }
    if (argc > 3 && sscanf(argv[3], "%ux%u", &W, &H) != 2) {
        fprintf(stderr, "bad size %s\n", argv[3]);
        return 1;
    }
    vdi_volume_bounds(vol, bmin, bmax);
    printf("== %s, tf %s, %ux%u\n", argv[1], argv[2], W, H);
    if (strchr(sections, 't'))
        timing();
    if (strcspn(sections, "gcb") == strlen(sections))
        return 0;
    memset(&o, 0, sizeof o);
    for (k = 0; k < 2; k++) {
        if (!cast(&o, views[k], &out, NULL))
            return 2;
        to_rgb8(out.rgba, &gt[k]);
        vdi_raycast_output_free(&out);
    }
    o.want_vdi = 1;
    o.no_image = 1;
    if (strchr(sections, 'g')) {
        static const double gammas[] = { 0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5 };
        size_t i;
        for (i = 0; i < sizeof gammas / sizeof gammas[0]; i++) {
            char label[64];
            o.seg.gamma = gammas[i];
            if (!cast(&o, 0.0, &out, NULL))
                return 2;
            snprintf(label, sizeof label, "gamma %.3f", gammas[i]);
            report(label, &out);
            vdi_raycast_output_free(&out);
        }
    }
    if (strchr(sections, 'c')) {
        static const uint32_t ks[] = { 2, 4, 8 };
        static const char *names[] = { "resegment", "merge", "smear" };  /* enum order */
        size_t i;
        int c;
        o.seg.gamma = 0.02;
        for (i = 0; i < 3; i++)
            for (c = 0; c < 3; c++) {
                char label[64];
                o.seg.max_per_list = ks[i];
                o.seg.cap = (vdi_cap_strategy)c;
                if (!cast(&o, 0.0, &out, NULL))
                    return 2;
                snprintf(label, sizeof label, "cap K %u %s", ks[i], names[c]);
                report(label, &out);
                vdi_raycast_output_free(&out);
            }
        o.seg.max_per_list = 0;
        o.seg.cap = VDI_CAP_MERGE;
    }
    if (strchr(sections, 'b')) {
        static const double bs[] = { 2, 4, 8 };
        static const char *names[] = { "global", "per-ray" };  /* enum order */
        size_t i;
        int m;
        for (i = 0; i < 3; i++)
            for (m = 0; m < 2; m++) {
                char label[64];
                o.budget = bs[i];
                o.budget_mode = (vdi_budget_strategy)m;
                if (!cast(&o, 0.0, &out, NULL))
                    return 2;
                snprintf(label, sizeof label, "budget %g %s", bs[i], names[m]);
                report(label, &out);
                vdi_raycast_output_free(&out);
            }
    }
    vdi_rgb8_free(&gt[0]);
    vdi_rgb8_free(&gt[1]);
    vdi_volume_destroy(vol);
    return 0;
}
