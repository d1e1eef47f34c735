/* test_cpu_encoder.c — the reference renderer against the raycast the
 * supersegments were made from (encoder API, a 64^2 phantom view):
 *   - float VDI at the generating view == the raycast image, to float
 *     rounding (the encoder composites its samples in float);
 *   - quantized VDI at the generating view: within the first-order bound of
 *     the 8-bit colour and opacity codes derived below, per pixel;
 *   - both for two values of gamma, perspective and orthographic.
 *
 * The quantization bound. At the generating view each new ray is its
 * pixel's generating ray, so l = mu exactly even for quantized depths
 * (front and back enter l and mu alike): depth codes cost nothing there and
 * kappa = alpha. With C = sum_i T_i a_i c_i, T_i = prod_{j<i} (1 - a_j):
 * dC/dc_i = T_i a_i and dC/da_i = T_i (c_i - R_i), R_i in [0, 1] the
 * composite behind i, so |dC/da_i| <= T_i. Codes round to nearest (spec §7):
 * |da_i|, |dc_i| <= 1/510. First order:
 *     |dC| <= (1/510) (sum_i T_i + sum_i T_i a_i) = (1/510) (sum_i T_i + A),
 * and |dA| <= (1/510) sum_i T_i. The test allows that plus the second-order
 * term (n/510)^2 and float rounding. */
#include "vdi_cpu.h"
#include "vdi_encoder.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures;
#define CHECK(cond, ...)                                                        \
    do {                                                                        \
        if (!(cond)) {                                                          \
            failures++;                                                         \
            fprintf(stderr, "%s:%d: ", __FILE__, __LINE__);                     \
            fprintf(stderr, __VA_ARGS__);                                       \
            fprintf(stderr, "\n");                                              \
        }                                                                       \
    } while (0)

static float *render(const vdi_image *img, const vdi_header *cam, int quant)
{
    vdi_cpu_options opt;
    vdi_cpu_renderer *r;
    float *out = malloc((size_t)cam->width * cam->height * 4 * sizeof *out);
    memset(&opt, 0, sizeof opt);
    opt.use_quantized = quant;
    if (!out || vdi_cpu_create(img, &opt, &r) != VDI_CPU_OK ||
        vdi_cpu_set_view(r, cam->view, cam->proj, cam->width, cam->height) != VDI_CPU_OK ||
        vdi_cpu_render(r, out, NULL) != VDI_CPU_OK) {
        fprintf(stderr, "render failed\n");
        exit(1);
    }
    vdi_cpu_destroy(r);
    return out;
}

static void run(const vdi_volume *vol, const vdi_tf *tf, int ortho, double gamma)
{
    vdi_orbit o;
    vdi_header cam;
    vdi_raycast_options ro;
    vdi_raycast_output out;
    vdi_enc_error err;
    double bmin[3], bmax[3], worst_f = 0.0, worst_q = 0.0, worst_ratio = 0.0;
    float *f, *q;
    uint32_t p, n, bad = 0;
    vdi_enc_result r;

    vdi_volume_bounds(vol, bmin, bmax);
    vdi_orbit_defaults(&o);
    o.ortho = ortho;
    memset(&cam, 0, sizeof cam);
    cam.width = cam.height = 64;
    if (vdi_camera_orbit(&o, bmin, bmax, 64, 64, &cam) != VDI_OK)
        exit(1);
    memset(&ro, 0, sizeof ro);
    ro.want_vdi = 1;
    ro.seg.gamma = gamma;
    memset(&out, 0, sizeof out);
    r = vdi_raycast(vol, tf, &cam, &ro, &out, &err);
    if (r != VDI_ENC_OK) {
        fprintf(stderr, "raycast: %s\n", err.message);
        exit(1);
    }
    n = 64 * 64;
    f = render(out.vdi, &out.vdi->h, 0);
    for (p = 0; p < 4 * n; p++)
        worst_f = fmax(worst_f, fabs((double)f[p] - out.rgba[p]));
    CHECK(worst_f < 1e-5, "float VDI vs raycast: %g", worst_f);

    if (vdi_image_quantize(out.vdi) != VDI_OK)
        exit(1);
    q = render(out.vdi, &out.vdi->h, 1);
    for (p = 0; p < n; p++) {
        double T = 1.0, sumT = 0.0, A, bound_c, bound_a, m = 0.0;
        uint64_t i, cnt = out.vdi->offsets[p + 1] - out.vdi->offsets[p];
        int c;
        for (i = out.vdi->offsets[p]; i < out.vdi->offsets[p + 1]; i++) {
            sumT += T;
            T *= 1.0 - out.vdi->seg[i].a;
        }
        A = 1.0 - T;
        bound_a = sumT / 510.0 + (cnt / 510.0) * (cnt / 510.0) + 1e-5;
        bound_c = (sumT + A) / 510.0 + (cnt / 510.0) * (cnt / 510.0) + 1e-5;
        for (c = 0; c < 3; c++) {
            double d = fabs((double)q[4 * p + c] - f[4 * p + c]);
            m = fmax(m, d);
            if (d > bound_c)
                bad++;
            if (bound_c > 0)
                worst_ratio = fmax(worst_ratio, d / bound_c);
        }
        {
            double d = fabs((double)q[4 * p + 3] - f[4 * p + 3]);
            m = fmax(m, d);
            if (d > bound_a)
                bad++;
            worst_ratio = fmax(worst_ratio, d / bound_a);
        }
        worst_q = fmax(worst_q, m);
    }
    CHECK(bad == 0, "quantized VDI: %u samples beyond the bound", bad);
    printf("%s gamma %.3g: %llu supersegments; float VDI vs raycast max %.3g; "
           "quantized max %.3g (%.0f%% of its bound at worst)\n",
           ortho ? "ortho" : "persp", gamma, (unsigned long long)out.vdi->count, worst_f,
           worst_q, 100.0 * worst_ratio);
    free(f);
    free(q);
    vdi_raycast_output_free(&out);
}

int main(void)
{
    vdi_volume *vol;
    vdi_tf tf;
    vdi_enc_error err;
    if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 48, &vol, &err) != VDI_ENC_OK ||
        vdi_tf_preset("phantom", &tf) != VDI_ENC_OK) {
        fprintf(stderr, "phantom: %s\n", err.message);
        return 1;
    }
    run(vol, &tf, 0, 0.02);
    run(vol, &tf, 0, 0.15);
    run(vol, &tf, 1, 0.05);
    vdi_volume_destroy(vol);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("cpu vs encoder: all checks passed\n");
    return 0;
}
