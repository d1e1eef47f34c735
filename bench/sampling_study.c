/* sampling_study.c — error against time of the raycaster's sampling (issue
 * 19 items 1, 6 and 8; the table "Sampling" in spec/rationale.md).
 *
 * For every scene it raycasts the reference, the default sampling at step
 * 1/16 (the TF evaluated exactly, preint.h), then each method at each step, and
 * reports the raycast's time (the median of --runs runs, ms as `vdi raycast
 * --json` measures it) and its error against the reference: PSNR and SSIM
 * of the 8-bit images over black, as `vdi diff` computes them. Methods:
 *   point    the midpoint rule at every step: the exact TF at the step's
 *            middle, opacity corrected per step (Eq. 2)
 *   rule     the default (raycast.c, trace): the midpoint rule from the TF's
 *            table where a step's neighbours lie in its piece or the next,
 *            else the TF pre-integrated over the step's two halves
 * The row "point 1/16" shows how far the two methods' limits differ. The
 * comparison with the 4,096-entry table raycaster of 5eefed8 needs its
 * binary: spec/rationale.md, "Sampling", gives the command.
 *
 * Usage: sampling_study [--quick] [--runs N] [--csv FILE] [--data DIR]
 *   --quick  the phantom only, at 128 x 128, one run (a smoke run)
 *   --runs   timed runs per row (default 3; the median is reported)
 *   --csv    every row as CSV
 *   --data   folder of lidc2.nrrd (default ../shared/data); absent: skipped
 * The markdown table goes to stdout. Exit 0, or 1 on a library error. */
#include "vdi.h"
#include "vdi_encoder.h"
#include "vdi_image.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct scene {
    const char *name, *input, *tf;
    uint32_t size;
} scene;

typedef struct row {
    const char *scene, *method;
    double step, ms, psnr, ssim;
    uint64_t samples;
} row;

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Raycasts runs times; *ms the median, *out the last image. */
static int cast(const vdi_volume *vol, const vdi_tf *tf, const vdi_header *cam, double step,
                vdi_sampling method, int runs, vdi_raycast_output *out, double *ms)
{
    double t[16];
    int i;
    for (i = 0; i < runs; i++) {
        vdi_raycast_options o;
        vdi_enc_error err;
        double t0;
        memset(&o, 0, sizeof o);
        o.step = step;
        o.sampling = method;
        if (i > 0)
            vdi_raycast_output_free(out);
        t0 = now_ms();
        if (vdi_raycast(vol, tf, cam, &o, out, &err) != VDI_ENC_OK) {
            fprintf(stderr, "sampling_study: %s\n", err.message);
            return 0;
        }
        t[i] = now_ms() - t0;
    }
    qsort(t, (size_t)runs, sizeof t[0], cmp_double);
    *ms = t[runs / 2];
    return 1;
}

static int compare(const float *ref, const float *img, uint32_t n, double *psnr, double *ssim)
{
    vdi_rgb8 a, b;
    vdi_metrics m;
    int ok;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    ok = vdi_rgb8_alloc(&a, n, n) == VDI_IMG_OK && vdi_rgb8_alloc(&b, n, n) == VDI_IMG_OK &&
         vdi_rgba_to_rgb8(ref, n, n, NULL, &a) == VDI_IMG_OK &&
         vdi_rgba_to_rgb8(img, n, n, NULL, &b) == VDI_IMG_OK &&
         vdi_metrics_compute(&a, &b, &m) == VDI_IMG_OK;
    if (ok) {
        *psnr = m.psnr;
        *ssim = m.ssim;
    }
    vdi_rgb8_free(&a);
    vdi_rgb8_free(&b);
    return ok;
}

int main(int argc, char **argv)
{
    static const double steps[] = { 1.0, 0.5, 0.25, 0.125 };
    const char *csv = NULL, *data = "../shared/data";
    char lidc[1024];
    int quick = 0, runs = 3, i, nrows = 0, s;
    row rows[64];
    scene scenes[3];
    int nscenes = 0;
    FILE *f;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0)
            quick = 1;
        else if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
            runs = atoi(argv[++i]);
        else if (strcmp(argv[i], "--csv") == 0 && i + 1 < argc)
            csv = argv[++i];
        else if (strcmp(argv[i], "--data") == 0 && i + 1 < argc)
            data = argv[++i];
        else {
            fprintf(stderr, "usage: sampling_study [--quick] [--runs N] [--csv FILE] "
                            "[--data DIR]\n");
            return 1;
        }
    }
    if (runs < 1 || runs > 15)
        runs = 3;
    if (quick)
        runs = 1;
    scenes[nscenes].name = "shepp-logan 128";
    scenes[nscenes].input = "phantom:shepp-logan:128";
    scenes[nscenes].tf = "phantom";
    scenes[nscenes++].size = quick ? 128 : 256;
    if (!quick) {
        scenes[nscenes].name = "marschner-lobb 64";
        scenes[nscenes].input = "phantom:marschner-lobb:64";
        scenes[nscenes].tf = "ml";
        scenes[nscenes++].size = 256;
        snprintf(lidc, sizeof lidc, "%s/lidc2.nrrd", data);
        if ((f = fopen(lidc, "rb")) != NULL) {
            fclose(f);
            scenes[nscenes].name = "lidc2";
            scenes[nscenes].input = lidc;
            scenes[nscenes].tf = "ct-bone";
            scenes[nscenes++].size = 512;
        } else {
            printf("(%s absent: lidc2 skipped)\n\n", lidc);
        }
    }
    for (s = 0; s < nscenes; s++) {
        const scene *sc = &scenes[s];
        vdi_volume *vol = NULL;
        vdi_tf tf;
        vdi_enc_error err;
        vdi_orbit orb;
        vdi_header cam;
        double bmin[3], bmax[3], ms;
        vdi_raycast_output ref, out;
        size_t k;
        int m;
        if (vdi_volume_load(sc->input, NULL, &vol, &err) != VDI_ENC_OK ||
            vdi_tf_resolve(sc->tf, &tf, &err) != VDI_ENC_OK) {
            fprintf(stderr, "sampling_study: %s\n", err.message);
            return 1;
        }
        vdi_volume_bounds(vol, bmin, bmax);
        vdi_orbit_defaults(&orb);
        memset(&cam, 0, sizeof cam);
        vdi_camera_orbit(&orb, bmin, bmax, sc->size, sc->size, &cam);
        cam.width = cam.height = sc->size;
        memset(&ref, 0, sizeof ref);
        memset(&out, 0, sizeof out);
        if (!cast(vol, &tf, &cam, 0.0625, VDI_SAMPLING_PREINTEGRATED, 1, &ref, &ms))
            return 1;
        for (m = 0; m < 2; m++)
            for (k = 0; k <= sizeof steps / sizeof steps[0]; k++) {
                row *r = &rows[nrows];
                double st = k < sizeof steps / sizeof steps[0] ? steps[k] : 0.0625;
                if (m == 1 && st == 0.0625)
                    continue;   /* the reference itself */
                r->scene = sc->name;
                r->method = m == 0 ? "point" : "rule";
                r->step = st;
                if (!cast(vol, &tf, &cam, st, m == 0 ? VDI_SAMPLING_POINT
                                                     : VDI_SAMPLING_PREINTEGRATED,
                          runs, &out, &r->ms) ||
                    !compare(ref.rgba, out.rgba, sc->size, &r->psnr, &r->ssim))
                    return 1;
                r->samples = out.samples;
                vdi_raycast_output_free(&out);
                nrows++;
            }
        vdi_raycast_output_free(&ref);
        vdi_volume_destroy(vol);
    }
    printf("Error against the default sampling at step 1/16 of the same view "
           "(default camera), and the raycast's time (median of %d; all cores).\n\n", runs);
    printf("| scene | method | step | samples | ms | PSNR dB | SSIM |\n");
    printf("| --- | --- | ---: | ---: | ---: | ---: | ---: |\n");
    for (i = 0; i < nrows; i++)
        printf("| %s | %s | %g | %llu | %.1f | %.2f | %.5f |\n", rows[i].scene, rows[i].method,
               rows[i].step, (unsigned long long)rows[i].samples, rows[i].ms, rows[i].psnr,
               rows[i].ssim);
    if (csv) {
        f = fopen(csv, "w");
        if (!f) {
            fprintf(stderr, "sampling_study: cannot write %s\n", csv);
            return 1;
        }
        fprintf(f, "scene,method,step,samples,ms,psnr8,ssim8\n");
        for (i = 0; i < nrows; i++)
            fprintf(f, "%s,%s,%g,%llu,%.3f,%.4f,%.6f\n", rows[i].scene, rows[i].method,
                    rows[i].step, (unsigned long long)rows[i].samples, rows[i].ms,
                    rows[i].psnr, rows[i].ssim);
        fclose(f);
    }
    return 0;
}
