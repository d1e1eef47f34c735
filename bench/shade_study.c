/* shade_study.c — what baking gradient shading into a VDI costs (issue 19
 * §2 and §8; `make bench-shade`).
 *
 * For every scene and shading model (none, Lambert, Blinn-Phong) it encodes
 * one VDI at the CLI's default camera and renders it (quantized, as a
 * reader does, with the exact CPU reference renderer) orbited by 0, 5, 10,
 * 45 and 90 degrees. Each view is compared with two ground truths, both
 * shaded raycasts of that view:
 *   (a) the light follows the camera: `vdi raycast --shade --orbit D`;
 *   (b) the light stays where the generating camera had it:
 *       `vdi raycast --shade --orbit D --light generating`
 *       (vdi_shade_options.fixed_light with the generating headlight).
 * (b) is the error of the VDI approximation alone with shading on; the
 * light's error, which no VDI can remove (its light is baked in), is (a)
 * against (b), reported as the raycasts' own distance. Without shading (a)
 * and (b) are the same raycast. Errors are PSNR and SSIM of the 8-bit
 * images over black, as `vdi diff` computes them.
 *
 * Time: the encode (raycast and segmentation, `vdi encode`'s ms) of each
 * model, median of the repeats, the models interleaved within each repeat so
 * that contention hits them alike; supersegments per non-empty list and the
 * file's bytes, since shading changes colours and Eq. 5 merges fewer of them.
 *
 * Usage: shade_study [--out DIR] [--size N] [--repeat R] [--quick] [--data DIR]
 *   --out DIR   writes DIR/shade.md and DIR/shade.csv (default bench/results)
 *   --size N    N x N images (default 256)
 *   --repeat R  timed encodes per model (default 5)
 *   --quick     the phantom only, 96 x 96, 1 repeat (a smoke run)
 *   --data DIR  lidc2.nrrd and headsq.nrrd (default ../shared/data); absent
 *               files are skipped with a line
 * Exit 0, or 1 on a usage or library error. */
#include "vdi.h"
#include "vdi_cpu.h"
#include "vdi_encoder.h"
#include "vdi_image.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NVIEWS 5
static const double view_deg[NVIEWS] = { 0.0, 5.0, 10.0, 45.0, 90.0 };

typedef struct scene {
    const char *name;
    const char *file;   /* under --data, or NULL for a phantom */
    const char *input;
    const char *tf;
} scene;

static const scene scenes[] = {
    { "shepp-logan 128", NULL, "phantom:shepp-logan:128", "phantom" },
    { "headsq ct-bone", "headsq.nrrd", NULL, "ct-bone" },
    { "lidc2 ct-bone", "lidc2.nrrd", NULL, "ct-bone" },
};
#define NSCENES (sizeof scenes / sizeof scenes[0])

static const vdi_shade_model models[] = { VDI_SHADE_NONE, VDI_SHADE_LAMBERT,
                                          VDI_SHADE_BLINN_PHONG };
static const char *const model_names[] = { "none", "lambert", "blinn-phong" };
#define NMODELS 3

typedef struct row {
    const char *scene, *model;
    double deg;
    double psnr_a, ssim_a, psnr_b, ssim_b, psnr_light, ssim_light;
    double encode_ms, per_list;
    uint64_t supersegments, bytes;
} row;

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void loadavg(char *buf, size_t cap)
{
    FILE *f = fopen("/proc/loadavg", "r");
    buf[0] = '\0';
    if (f) {
        if (fgets(buf, (int)cap, f))
            buf[strcspn(buf, "\n")] = '\0';
        fclose(f);
    }
    if (!buf[0])
        snprintf(buf, cap, "unknown");
}

static int metrics(const float *a, const float *b, uint32_t n, double *psnr, double *ssim)
{
    vdi_rgb8 x = { 0, 0, NULL }, y = { 0, 0, NULL };
    vdi_metrics m;
    int ok = vdi_rgb8_alloc(&x, n, n) == VDI_IMG_OK && vdi_rgb8_alloc(&y, n, n) == VDI_IMG_OK &&
             vdi_rgba_to_rgb8(a, n, n, NULL, &x) == VDI_IMG_OK &&
             vdi_rgba_to_rgb8(b, n, n, NULL, &y) == VDI_IMG_OK &&
             vdi_metrics_compute(&x, &y, &m) == VDI_IMG_OK;
    vdi_rgb8_free(&x);
    vdi_rgb8_free(&y);
    if (!ok)
        return -1;
    *psnr = m.psnr;
    *ssim = m.ssim;
    return 0;
}

/* One shaded raycast of cam (image only). */
static float *raycast(const vdi_volume *vol, const vdi_tf *tf, const vdi_header *cam,
                      const vdi_shade_options *sh)
{
    vdi_raycast_options ro;
    vdi_raycast_output out;
    vdi_enc_error ee;
    float *img;
    memset(&ro, 0, sizeof ro);
    ro.shade = *sh;
    if (vdi_raycast(vol, tf, cam, &ro, &out, &ee) != VDI_ENC_OK) {
        fprintf(stderr, "shade_study: raycast: %s\n", ee.message);
        return NULL;
    }
    img = out.rgba;
    out.rgba = NULL;
    vdi_raycast_output_free(&out);
    return img;
}

static int study(const scene *sc, const vdi_volume *vol, const vdi_tf *tf, uint32_t n,
                 int repeat, row *rows, size_t *nrows)
{
    vdi_header gen, cams[NVIEWS];
    vdi_orbit o;
    vdi_image *vdi[NMODELS] = { NULL };
    double bmin[3], bmax[3], ms[NMODELS][16], per_list[NMODELS];
    float *img = (float *)malloc((size_t)n * n * 4 * sizeof *img);
    int m, k, r, rc = -1;

    vdi_volume_bounds(vol, bmin, bmax);
    vdi_orbit_defaults(&o);
    for (k = 0; k < NVIEWS; k++) {
        o.orbit_deg = view_deg[k];
        memset(&cams[k], 0, sizeof cams[k]);
        if (vdi_camera_orbit(&o, bmin, bmax, n, n, &cams[k]) != VDI_OK)
            goto done;
        cams[k].width = cams[k].height = n;
    }
    gen = cams[0];
    if (!img)
        goto done;
    /* The encodes, models interleaved per repeat; the last one is kept. */
    for (r = 0; r < repeat; r++)
        for (m = 0; m < NMODELS; m++) {
            vdi_raycast_options ro;
            vdi_raycast_output out;
            vdi_enc_error ee;
            double t0;
            memset(&ro, 0, sizeof ro);
            ro.want_vdi = 1;
            ro.no_image = 1;
            ro.seg.gamma = 0.05;   /* `vdi encode`'s default */
            ro.shade.model = models[m];
            t0 = now_ms();
            if (vdi_raycast(vol, tf, &gen, &ro, &out, &ee) != VDI_ENC_OK) {
                fprintf(stderr, "shade_study: %s: %s\n", sc->name, ee.message);
                goto done;
            }
            ms[m][r] = now_ms() - t0;
            per_list[m] = out.nonempty_lists ? (double)out.vdi->count / out.nonempty_lists : 0.0;
            vdi_image_destroy(vdi[m]);
            vdi[m] = out.vdi;
            out.vdi = NULL;
            vdi_raycast_output_free(&out);
        }
    for (m = 0; m < NMODELS; m++) {
        vdi_cpu_options co;
        vdi_cpu_renderer *cr = NULL;
        vdi_shade_options follow, fixed;
        size_t bytes = 0;
        uint64_t count, dropped;
        vdi_error fe;
        /* As `vdi encode` writes it: transparent codes dropped (vdi.h). */
        if (vdi_image_drop_transparent(vdi[m], &dropped) != VDI_OK ||
            vdi_image_quantize(vdi[m]) != VDI_OK ||
            vdi_write_size(vdi[m], NULL, &bytes, &fe) != VDI_OK)
            goto done;
        count = vdi[m]->count;
        memset(&co, 0, sizeof co);
        co.use_quantized = 1;
        if (vdi_cpu_create(vdi[m], &co, &cr) != VDI_CPU_OK)
            goto done;
        memset(&follow, 0, sizeof follow);
        follow.model = models[m];
        fixed = follow;
        fixed.fixed_light = 1;
        vdi_shade_headlight(&gen, fixed.light);
        qsort(ms[m], (size_t)repeat, sizeof ms[m][0], cmp_double);
        for (k = 0; k < NVIEWS; k++) {
            row *w = &rows[(*nrows)++];
            float *ga = NULL, *gb = NULL;
            double view[16];
            int bad;
            w->scene = sc->name;
            w->model = model_names[m];
            w->deg = view_deg[k];
            w->encode_ms = ms[m][repeat / 2];
            w->per_list = per_list[m];
            w->supersegments = count;
            w->bytes = bytes;
            /* The VDI's view: the stored camera turned as `vdi render --orbit`. */
            vdi_camera_rotate(vdi[m]->h.view, vdi[m]->h.up, vdi[m]->h.bounds_min,
                              vdi[m]->h.bounds_max, view_deg[k], view);
            bad = vdi_cpu_set_view(cr, view, vdi[m]->h.proj, n, n) != VDI_CPU_OK ||
                  vdi_cpu_render(cr, img, NULL) != VDI_CPU_OK;
            if (!bad) {
                ga = raycast(vol, tf, &cams[k], &follow);
                gb = m == 0 ? ga : raycast(vol, tf, &cams[k], &fixed);
                bad = !ga || !gb || metrics(img, ga, n, &w->psnr_a, &w->ssim_a) != 0 ||
                      metrics(img, gb, n, &w->psnr_b, &w->ssim_b) != 0 ||
                      metrics(ga, gb, n, &w->psnr_light, &w->ssim_light) != 0;
            }
            if (gb != ga)
                free(gb);
            free(ga);
            if (bad) {
                vdi_cpu_destroy(cr);
                goto done;
            }
            fprintf(stderr, "shade_study: %s, %s, %g deg: (a) %.2f dB, (b) %.2f dB\n",
                    sc->name, w->model, w->deg, w->psnr_a, w->psnr_b);
        }
        vdi_cpu_destroy(cr);
    }
    rc = 0;
done:
    for (m = 0; m < NMODELS; m++)
        vdi_image_destroy(vdi[m]);
    free(img);
    return rc;
}

static void write_md(FILE *f, const row *rows, size_t nrows, uint32_t n, int repeat,
                     const char *load0, const char *load1)
{
    size_t i;
    fprintf(f, "# Shading baked into a VDI: its error at other views, and its cost\n\n"
               "`make bench-shade` (bench/shade_study.c): %ux%u, the CLI's default camera "
               "(azimuth 30, elevation 20, distance 2.5, fov 40), step 0.5 voxel, gamma 0.05; "
               "VDIs rendered quantized by the CPU reference renderer at `--orbit D`. "
               "Data: ../shared/data (headsq, lidc2) and the Shepp-Logan phantom. "
               "Load average before: %s; after: %s.\n\n", n, n, load0, load1);
    fprintf(f, "- (a): against `vdi raycast --shade --orbit D`, the light following the "
               "camera (what a viewer would like to see).\n"
               "- (b): against `vdi raycast --shade --orbit D --light generating`, the light "
               "where the generating camera had it (what a VDI can show): the VDI's own "
               "error.\n"
               "- light: (a)'s raycast against (b)'s, the error of the light the VDI cannot "
               "move, whatever the VDI.\n"
               "- encode ms: raycast and supersegments (`vdi encode`'s ms), median of %d, "
               "the models interleaved; per list: supersegments per non-empty list.\n\n",
            repeat);
    fprintf(f, "| scene | shading | D (deg) | (a) PSNR dB | (a) SSIM | (b) PSNR dB | (b) SSIM "
               "| light PSNR dB | light SSIM | encode ms | per list | bytes |\n"
               "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for (i = 0; i < nrows; i++) {
        const row *w = &rows[i];
        fprintf(f, "| %s | %s | %g | %.2f | %.4f | %.2f | %.4f | %.2f | %.4f | %.1f | %.2f | "
                   "%llu |\n", w->scene, w->model, w->deg, w->psnr_a, w->ssim_a, w->psnr_b,
                w->ssim_b, w->psnr_light, w->ssim_light, w->encode_ms, w->per_list,
                (unsigned long long)w->bytes);
    }
}

static void write_csv(FILE *f, const row *rows, size_t nrows, const char *load)
{
    size_t i;
    fprintf(f, "scene,shading,deg,psnr_follow,ssim_follow,psnr_fixed,ssim_fixed,psnr_light,"
               "ssim_light,encode_ms,per_list,supersegments,bytes,loadavg\n");
    for (i = 0; i < nrows; i++) {
        const row *w = &rows[i];
        fprintf(f, "%s,%s,%g,%.4f,%.5f,%.4f,%.5f,%.4f,%.5f,%.2f,%.3f,%llu,%llu,%s\n", w->scene,
                w->model, w->deg, w->psnr_a, w->ssim_a, w->psnr_b, w->ssim_b, w->psnr_light,
                w->ssim_light, w->encode_ms, w->per_list, (unsigned long long)w->supersegments,
                (unsigned long long)w->bytes, load);
    }
}

static int usage(void)
{
    fprintf(stderr, "usage: shade_study [--out DIR] [--size N] [--repeat R] [--quick] "
                    "[--data DIR]\n");
    return 1;
}

int main(int argc, char **argv)
{
    const char *outdir = "bench/results", *data = "../shared/data";
    uint32_t n = 256;
    int quick = 0, repeat = 5, i, rc = 1;
    size_t s, nrows = 0;
    row rows[NSCENES * NMODELS * NVIEWS];
    char load0[128], load1[128], path[4096];
    FILE *f;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0) {
            quick = 1;
        } else if (strcmp(argv[i], "--size") == 0 && i + 1 < argc) {
            long v = strtol(argv[++i], NULL, 10);
            if (v < 8 || v > 4096)
                return usage();
            n = (uint32_t)v;
        } else if (strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
            long v = strtol(argv[++i], NULL, 10);
            if (v < 1 || v > 16)
                return usage();
            repeat = (int)v;
        } else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
            outdir = argv[++i];
        } else if (strcmp(argv[i], "--data") == 0 && i + 1 < argc) {
            data = argv[++i];
        } else {
            return usage();
        }
    }
    if (quick) {
        n = 96;
        repeat = 1;
    }
    loadavg(load0, sizeof load0);
    for (s = 0; s < NSCENES; s++) {
        const scene *sc = &scenes[s];
        vdi_volume *vol = NULL;
        vdi_enc_error ee;
        vdi_tf tf;
        if (quick && sc->file)
            continue;
        if (sc->file) {
            snprintf(path, sizeof path, "%s/%s", data, sc->file);
            if (!(f = fopen(path, "rb"))) {
                fprintf(stderr, "shade_study: %s absent: %s skipped\n", path, sc->name);
                continue;
            }
            fclose(f);
        }
        if (vdi_volume_load(sc->file ? path : sc->input, NULL, &vol, &ee) != VDI_ENC_OK ||
            vdi_tf_preset(sc->tf, &tf) != VDI_ENC_OK) {
            fprintf(stderr, "shade_study: %s: %s\n", sc->name, ee.message);
            vdi_volume_destroy(vol);
            return 1;
        }
        i = study(sc, vol, &tf, n, repeat, rows, &nrows);
        vdi_volume_destroy(vol);
        if (i != 0)
            return 1;
    }
    loadavg(load1, sizeof load1);
    snprintf(path, sizeof path, "%s/shade.md", outdir);
    if (!(f = fopen(path, "w"))) {
        perror(path);
        return 1;
    }
    write_md(f, rows, nrows, n, repeat, load0, load1);
    rc = fclose(f) != 0;
    snprintf(path, sizeof path, "%s/shade.csv", outdir);
    if (!(f = fopen(path, "w"))) {
        perror(path);
        return 1;
    }
    write_csv(f, rows, nrows, load1);
    rc |= fclose(f) != 0;
    return rc;
}
