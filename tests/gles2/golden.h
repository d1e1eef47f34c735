/* golden.h — the golden images of the GLES2 runtime against the CPU
 * reference renderer, shared by test_gles2_render.c (the backends of
 * `vdi render` on Mesa) and tests/web/golden.c (WebGL in headless
 * Chromium, through a backend of the same interface): 22 poses per VDI
 * (scenes.h), PSNR >= 45 dB over premultiplied RGBA and no NaN with an
 * RGBA16F target, >= 38 dB with RGBA8.
 *
 * VDIs: a synthetic RGBA one (perspective generation, thin and contiguous
 * boxes), a synthetic grey one (orthographic generation, the L+A shader
 * variant), and an encoder phantom (Shepp-Logan, real supersegments).
 * The coarse level (format/level.c, vdi_gles2_set_level) of the synthetic
 * RGBA VDI and the phantom is held to the same bounds against the CPU
 * reference renderer of the coarse VDI (golden_coarse_run).
 * At the generating view the phantom must also match the encoder's raycast
 * within the quantization bound of tests/cpu/test_cpu_encoder.c (8-bit
 * colour and opacity codes) plus the target's rounding (one 8-bit readback
 * rounding, and per layer 1/510 for RGBA8 or 2^-11 relative for RGBA16F).
 *
 * Header-only (static functions); include check.h first. */
#ifndef VDI_TESTS_GLES2_GOLDEN_H
#define VDI_TESTS_GLES2_GOLDEN_H

#include "references.h"
#include "render_backend.h"
#include "scenes.h"
#include "vdi_cpu.h"
#include "vdi_encoder.h"

/* RGBA16F target: the bound. RGBA8 (the fallback) rounds every
 * blend to 1/255, dozens of layers deep: its measured error is reported and
 * held to a looser bound. */
#define MIN_PSNR 45.0
#define MIN_PSNR_RGBA8 38.0

typedef struct config {
    const render_backend *be;
    const char *ignore;     /* VDI_GLES2_IGNORE */
    const char *name;
    int rgba8;
    const char *path;       /* VDI_GLES2_PATH, NULL: the default */
    const char *tile;       /* VDI_GLES2_TILE, NULL: the default */
    int grey;               /* also on the synthetic grey VDI */
    int genview;            /* 1: the generating view against the raycast, RGBA16F bound;
                             * 2: with the RGBA8 bound */
    const char *snap;       /* VDI_GLES2_SNAP (sub-pixel bits to emulate), NULL: none */
} config;

static float *cpu_images(const vdi_image *img, uint32_t w, uint32_t h, int poses)
{
    vdi_cpu_options o;
    vdi_cpu_renderer *r;
    float *out = malloc((size_t)w * h * 4 * sizeof *out * (size_t)poses * SCENE_REFS);
    int i;
    memset(&o, 0, sizeof o);
    o.use_quantized = 1;
    if (!out || vdi_cpu_create(img, &o, &r) != VDI_CPU_OK)
        return NULL;
    for (i = 0; i < poses; i++) {
        double view[16], proj[16];
        scene_pose(&img->h, i, w, h, view, proj);
        if (scene_references(r, view, proj, w, h, out + (size_t)i * w * h * 4 * SCENE_REFS) != 0)
            return NULL;
    }
    vdi_cpu_destroy(r);
    return out;
}

/* PSNR of n pixels of a against refs (references.h: per pixel the nearest
 * of SCENE_REFS references, which settles rays that lie exactly on a
 * frustum's face, edge or corner). */
static double psnr(const float *a, const float *refs, size_t n, double *maxabs, int *nan)
{
    double se = 0.0, m = 0.0;
    size_t i;
    int k;
    *nan = 0;
    for (i = 0; i < n; i++) {
        double px[4], e;
        const float *b;
        for (k = 0; k < 4; k++)
            px[k] = a[4 * i + (size_t)k];
        if (px[0] != px[0] || px[1] != px[1] || px[2] != px[2] || px[3] != px[3]) {
            *nan = 1;
            continue;
        }
        b = scene_ref_nearest(px, refs, n, i, &e);
        for (k = 0; k < 4; k++) {
            double d = 255.0 * (px[k] - b[k]);
            se += d * d;
        }
        m = fmax(m, 255.0 * e);
    }
    *maxabs = m;
    se /= 4.0 * (double)n;
    return se <= 0.0 ? 100.0 : fmin(100.0, 10.0 * log10(255.0 * 255.0 / se));
}

/* The environment the backends of `vdi render` read for a configuration. */
static void use_config(const config *c)
{
    if (c->ignore)
        setenv("VDI_GLES2_IGNORE", c->ignore, 1);
    else
        unsetenv("VDI_GLES2_IGNORE");
    if (c->path)
        setenv("VDI_GLES2_PATH", c->path, 1);
    else
        unsetenv("VDI_GLES2_PATH");
    if (c->tile)
        setenv("VDI_GLES2_TILE", c->tile, 1);
    else
        unsetenv("VDI_GLES2_TILE");
    if (c->snap)
        setenv("VDI_GLES2_SNAP", c->snap, 1);
    else
        unsetenv("VDI_GLES2_SNAP");
}

/* Returns 0 when the backend cannot run here (skip), 1 otherwise. */
static int run_config(const config *c, const char *vdi_name, const unsigned char *bytes,
                      size_t size, const vdi_header *gh, uint32_t w, uint32_t h,
                      const float *ref, int poses)
{
    void *ctx = NULL;
    render_load_info li;
    char err[256] = "";
    float *img = malloc((size_t)w * h * 4 * sizeof *img);
    double worst = 100.0, worst_max = 0.0;
    int i;
    use_config(c);
    memset(&li, 0, sizeof li);
    if (c->be->open(&ctx, bytes, size, w, h, &li, err, sizeof err) != 0) {
        printf("%s: cannot open (%s)\n", c->name, err);
        free(img);
        return 0;
    }
    for (i = 0; i < poses; i++) {
        double view[16], proj[16], p, mx;
        render_frame_info fi;
        const char *pose = scene_pose(gh, i, w, h, view, proj);
        int nan;
        memset(&fi, 0, sizeof fi);
        if (c->be->frame(ctx, view, proj, img, &fi, err, sizeof err) != 0) {
            CHECK(0, "%s %s pose %d: %s", c->name, vdi_name, i, err);
            continue;
        }
        p = psnr(img, ref + (size_t)i * w * h * 4 * SCENE_REFS, (size_t)w * h, &mx, &nan);
        CHECK(p >= (c->rgba8 ? MIN_PSNR_RGBA8 : MIN_PSNR) && !nan,
              "%s %s pose %d (%s): PSNR %.2f dB, max %.1f/255%s",
              c->name, vdi_name, i, pose, p, mx, nan ? ", NaN" : "");
        worst = fmin(worst, p);
        worst_max = fmax(worst_max, mx);
    }
    printf("%-22s %-16s %3d poses: worst PSNR %6.2f dB, worst pixel %5.1f/255, "
           "%llu supersegments, %.1f GPU B each\n", c->name, vdi_name, poses, worst, worst_max,
           (unsigned long long)li.supersegments,
           li.supersegments ? (double)li.gpu_bytes / (double)li.supersegments : 0.0);
    c->be->close(ctx);
    free(img);
    return 1;
}

/* The generating view against the encoder's raycast (see the top). */
static void check_generating_view(const config *c, const vdi_image *vdi, const float *raycast,
                                  const unsigned char *bytes, size_t size, int half)
{
    uint32_t w = vdi->h.width, h = vdi->h.height, p;
    void *ctx = NULL;
    render_load_info li;
    render_frame_info fi;
    char err[256] = "";
    double view[16], proj[16], worst = 0.0;
    float *img = malloc((size_t)w * h * 4 * sizeof *img);
    uint32_t bad = 0;
    use_config(c);
    if (c->be->open(&ctx, bytes, size, w, h, &li, err, sizeof err) != 0) {
        free(img);
        return;
    }
    scene_pose(&vdi->h, 0, w, h, view, proj);
    if (c->be->frame(ctx, view, proj, img, &fi, err, sizeof err) != 0) {
        CHECK(0, "%s: generating view: %s", c->name, err);
        c->be->close(ctx);
        free(img);
        return;
    }
    for (p = 0; p < w * h; p++) {
        /* The code errors da, dc of each supersegment (decoded minus float),
         * as in tests/cpu/test_cpu_encoder.c: the bound follows the codec. */
        double T = 1.0, sda = 0.0, mdc = 0.0, bc = 0.0, ba = 0.0, layer;
        uint64_t i, n = vdi->offsets[p + 1] - vdi->offsets[p];
        int k;
        for (i = vdi->offsets[p]; i < vdi->offsets[p + 1]; i++) {
            const vdi_segment *s = &vdi->seg[i];
            const vdi_qsegment *q = &vdi->qseg[i];
            double da = fabs((double)vdi_alpha_decode(q->a) - s->a);
            double dc = fmax(fabs((double)vdi_colour_decode(q->r) - s->r),
                             fmax(fabs((double)vdi_colour_decode(q->g) - s->g),
                                  fabs((double)vdi_colour_decode(q->b) - s->b)));
            ba += T * da;
            bc += T * (da + s->a * dc);
            sda += da;
            mdc = fmax(mdc, dc);
            T *= 1.0 - s->a;
        }
        layer = (half ? 1.0 / 2048.0 : 1.0 / 510.0) * (double)n + 1.0 / 510.0 + 1e-5;
        ba += sda * sda + layer;
        bc += (sda + mdc) * (sda + mdc) + layer;
        for (k = 0; k < 4; k++) {
            double d = fabs((double)img[4 * p + k] - raycast[4 * p + k]);
            double b = k == 3 ? ba : bc;
            bad += d > b;
            worst = fmax(worst, d / b);
        }
    }
    CHECK(bad == 0, "%s: generating view vs raycast: %u samples beyond the bound", c->name,
          bad);
    printf("%-22s generating view vs raycast: within the quantization bound "
           "(%.0f%% of it at worst)\n", c->name, 100.0 * worst);
    c->be->close(ctx);
    free(img);
}

static vdi_image *phantom(float **raycast)
{
    vdi_volume *vol;
    vdi_tf tf;
    vdi_enc_error err;
    vdi_orbit o;
    vdi_header cam;
    vdi_raycast_options ro;
    vdi_raycast_output out;
    double bmin[3], bmax[3];
    vdi_image *img;
    if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 48, &vol, &err) != VDI_ENC_OK ||
        vdi_tf_preset("phantom", &tf) != VDI_ENC_OK)
        return NULL;
    vdi_volume_bounds(vol, bmin, bmax);
    vdi_orbit_defaults(&o);
    memset(&cam, 0, sizeof cam);
    if (vdi_camera_orbit(&o, bmin, bmax, 64, 64, &cam) != VDI_OK)
        return NULL;
    cam.width = cam.height = 64;
    memset(&ro, 0, sizeof ro);
    ro.want_vdi = 1;
    ro.seg.gamma = 0.02;
    memset(&out, 0, sizeof out);
    if (vdi_raycast(vol, &tf, &cam, &ro, &out, &err) != VDI_ENC_OK)
        return NULL;
    vdi_volume_destroy(vol);
    if (vdi_image_quantize(out.vdi) != VDI_OK)
        return NULL;
    img = out.vdi;
    *raycast = out.rgba;
    return img;
}

/* Every configuration of all[0..n) on the three VDIs (small: the
 * synthetic RGBA one only, 24 x 20, 6 poses). Returns the number of
 * configurations that ran (0: no backend could start), or -1 when a VDI
 * cannot be built. */
static int golden_run(const config *all, size_t n, int small)
{
    int ran = 0, v;
    for (v = 0; v < 3; v++) {
        vdi_image *img = NULL;
        float *raycast = NULL, *ref;
        unsigned char *bytes;
        size_t size = 0, c;
        const char *name = v == 0 ? "synthetic RGBA" : v == 1 ? "synthetic grey" : "phantom";
        uint32_t w, h;
        int poses = small ? 6 : SCENE_POSES;
        if (small && v != 0)
            break;
        img = v == 0 ? scene_synthetic(small ? 24 : 64, small ? 20 : 48, 0, 0)
            : v == 1 ? scene_synthetic(48, 40, 1, 1) : phantom(&raycast);
        if (!img) {
            fprintf(stderr, "cannot build the %s VDI\n", name);
            return -1;
        }
        w = img->h.width;
        h = img->h.height;
        bytes = scene_bytes(img, &size);
        ref = cpu_images(img, w, h, poses);
        if (!bytes || !ref) {
            fprintf(stderr, "cannot write or reference-render the %s VDI\n", name);
            return -1;
        }
        for (c = 0; c < n; c++)
            if (v != 1 || all[c].grey)
                ran += run_config(&all[c], name, bytes, size, &img->h, w, h, ref, poses);
        if (raycast) {
            if (!img->seg && vdi_image_dequantize(img) != VDI_OK)
                return -1;
            for (c = 0; c < n; c++)
                if (all[c].genview)
                    check_generating_view(&all[c], img, raycast, bytes, size,
                                          all[c].genview == 1);
            free(raycast);
        }
        free(ref);
        free(bytes);
        vdi_image_destroy(img);
    }
    return ran;
}

/* The coarse level: every configuration of use[0..n) drawing level 1
 * (VDI_GLES2_LEVEL=1, as `vdi render` reads it: options.coarse_level and
 * vdi_gles2_set_level) of the synthetic RGBA VDI and of the phantom,
 * against the CPU reference renderer of the coarse VDI (vdi_level_build of
 * the same codes) at the poses and bounds above. Returns the number of
 * configurations that ran, -1 when a VDI cannot be built. */
static int golden_coarse_run(const config *use, size_t n)
{
    int ran = 0, v, i;
    setenv("VDI_GLES2_LEVEL", "1", 1);
    for (v = 0; v < 2; v++) {
        float *raycast = NULL, *ref;
        vdi_image *img = v == 0 ? scene_synthetic(64, 48, 0, 0) : phantom(&raycast);
        vdi_image *coarse = NULL;
        vdi_cpu_renderer *cpu = NULL;
        vdi_cpu_options co;
        unsigned char *bytes;
        size_t size = 0, c;
        uint32_t w, h;
        if (!img || vdi_level_build(img, NULL, &coarse) != VDI_OK)
            return -1;
        w = img->h.width;
        h = img->h.height;
        bytes = scene_bytes(img, &size);
        ref = (float *)malloc((size_t)w * h * 4 * SCENE_REFS * SCENE_POSES * sizeof *ref);
        memset(&co, 0, sizeof co);
        co.use_quantized = 1;
        if (!bytes || !ref || vdi_cpu_create(coarse, &co, &cpu) != VDI_CPU_OK)
            return -1;
        for (i = 0; i < SCENE_POSES; i++) {
            double view[16], proj[16];
            scene_pose(&img->h, i, w, h, view, proj);
            if (scene_references(cpu, view, proj, w, h,
                                 ref + (size_t)i * w * h * 4 * SCENE_REFS) != 0)
                return -1;
        }
        printf("coarse level of the %s VDI: %llu -> %llu supersegments\n",
               v == 0 ? "synthetic RGBA" : "phantom", (unsigned long long)img->count,
               (unsigned long long)coarse->count);
        for (c = 0; c < n; c++)
            ran += run_config(&use[c], v == 0 ? "coarse synthetic" : "coarse phantom", bytes,
                              size, &img->h, w, h, ref, SCENE_POSES);
        vdi_cpu_destroy(cpu);
        vdi_image_destroy(coarse);
        vdi_image_destroy(img);
        free(raycast);
        free(ref);
        free(bytes);
    }
    unsetenv("VDI_GLES2_LEVEL");
    return ran;
}

#endif
