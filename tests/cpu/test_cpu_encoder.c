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
 * composite behind i, so |dC/da_i| <= T_i. With da_i, dc_i the actual
 * errors of the codes (decoded minus float; linear 8-bit codes of spec §7
 * give at most 1/510, but the bound does not assume the codec), to first
 * order
 *     |dC| <= sum_i T_i (|da_i| + a_i max|dc_i|),   |dA| <= sum_i T_i |da_i|,
 * T_i and a_i of the float list. The test allows that plus the second-order
 * term (sum_i |da_i| + max |dc|)^2 and float rounding. */
#include "vdi_cpu.h"
#include "vdi_encoder.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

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
        double T = 1.0, bc = 0.0, ba = 0.0, sda = 0.0, mdc = 0.0, bound_c, bound_a, m = 0.0;
        uint64_t i;
        int c;
        for (i = out.vdi->offsets[p]; i < out.vdi->offsets[p + 1]; i++) {
            const vdi_segment *s = &out.vdi->seg[i];
            const vdi_qsegment *qs = &out.vdi->qseg[i];
            double da = fabs((double)vdi_alpha_decode(qs->a) - s->a);
            double dc = fabs((double)vdi_colour_decode(qs->r) - s->r);
            dc = fmax(dc, fabs((double)vdi_colour_decode(qs->g) - s->g));
            dc = fmax(dc, fabs((double)vdi_colour_decode(qs->b) - s->b));
            ba += T * da;
            bc += T * (da + s->a * dc);
            sda += da;
            mdc = fmax(mdc, dc);
            T *= 1.0 - s->a;
        }
        bound_a = ba + sda * sda + 1e-5;
        bound_c = bc + (sda + mdc) * (sda + mdc) + 1e-5;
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
