/* encoding_study.c — the measurement that settles the 8-bit opacity and
 * colour encodings and the 16-bit depth rounding of the format (issue 3 §2;
 * spec §6, §7; the table in spec/rationale.md).
 *
 * For every scene it raycasts one VDI (float form) and renders it with the
 * exact CPU reference renderer at the generating view and orbited by 10, 45
 * and 90 degrees: those images are the reference. Each candidate encoding
 * then replaces the float supersegments by the values its codes decode to,
 * and the same four views are rendered again and compared with the
 * reference (PSNR and SSIM of the 8-bit images over black, as `vdi diff`
 * computes them, and PSNR of the float images, which resolves errors under
 * one output step). Only one factor changes at a time against the baseline
 * (linear opacity, linear colour, nearest depth), so each row isolates one
 * choice. The file size each encoding gives (vdi_write_size on its codes)
 * is reported too, since the writer's layouts and deflate see the codes.
 *
 * The alternatives live here only; the chosen encodings live in
 * format/model.c only. The row "model.c" renders the library's own codes
 * (vdi_image_quantize) the way a reader does, and the program states which
 * candidate the library's codes equal bit for bit.
 *
 * Usage: encoding_study [--size N] [--quick] [--diagnose] [--csv FILE] [--data DIR]
 *   --size N   N x N images (default 512, the CLI's default size)
 *   --quick    the phantom only, at 128 x 128 (a smoke run)
 *   --diagnose also rows that keep the float opacity above 0.99 or below
 *              0.05 (which end of the range the linear code's error is from)
 *   --csv      every (scene, gamma, encoding, view) row as CSV
 *   --data     folder of lidc2.nrrd and headsq.nrrd (default ../shared/data,
 *              relative to the repository root); absent files are skipped
 *              with a line
 * The markdown tables go to stdout. Exit 0, or 1 on a usage or library
 * error. */
#include "vdi.h"
#include "vdi_cpu.h"
#include "vdi_encoder.h"
#include "vdi_image.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NVIEWS 4
static const double view_deg[NVIEWS] = { 0.0, 10.0, 45.0, 90.0 };

/* ---- candidate encodings ----------------------------------------------- */

enum alpha_enc { A_LINEAR, A_SQRT, A_TAULOG };
enum colour_enc { C_LINEAR, C_SRGB };
enum depth_rule { D_NEAREST, D_CONSERVATIVE };

typedef struct variant {
    const char *name;
    enum alpha_enc a;
    enum colour_enc c;
    enum depth_rule d;
    /* Diagnostics (--diagnose), not encodings: opacities above `exact_above`
     * or below `exact_below` keep their float value, to show which end of
     * the opacity range an encoding's error comes from. */
    int diagnostic;
    double exact_above, exact_below;
} variant;

static const variant variants[] = {
    { "baseline: linear a, linear colour, nearest depth", A_LINEAR, C_LINEAR, D_NEAREST,
      0, 2.0, -1.0 },
    { "a: sqrt companded", A_SQRT, C_LINEAR, D_NEAREST, 0, 2.0, -1.0 },
    { "a: log optical depth", A_TAULOG, C_LINEAR, D_NEAREST, 0, 2.0, -1.0 },
    { "colour: sRGB", A_LINEAR, C_SRGB, D_NEAREST, 0, 2.0, -1.0 },
    { "depth: conservative floor/ceil", A_LINEAR, C_LINEAR, D_CONSERVATIVE, 0, 2.0, -1.0 },
    { "diagnostic: linear a, exact above 0.99", A_LINEAR, C_LINEAR, D_NEAREST, 1, 0.99, -1.0 },
    { "diagnostic: linear a, exact below 0.05", A_LINEAR, C_LINEAR, D_NEAREST, 1, 2.0, 0.05 },
};
#define NVARIANTS (sizeof variants / sizeof variants[0])

static uint8_t round_code(double t) /* t in code units, clamped to 0..255 */
{
    if (!(t > 0.0))
        return 0;
    if (t >= 255.0)
        return 255;
    return (uint8_t)floor(t + 0.5);
}

/* Linear: a = code / 255 (the provisional spec 0.9 rule). */
/* Square-root companding: a = (code / 255)^2; codes dense at small a (the
 * first step is 1.5e-5 instead of 3.9e-3), twice as coarse near a = 1. */
/* Log optical depth: code 0 is a = 0, code 255 is a = 1 (opaque), codes
 * 1..254 sit at optical depths spaced geometrically, in base-2 units
 * lambda = -log2(1 - a) = tau / ln 2, from LAMBDA_LO = 2^-12 (a = 1.7e-4)
 * to LAMBDA_HI = 12 (a = 1 - 2^-12): lambda_c = 2^(-12 + (c - 1) s),
 * s = log2(LAMBDA_HI / LAMBDA_LO) / 253. A constant relative error in tau
 * (4.4 % per code), hence a bounded relative error in transmittance
 * whatever the number of supersegments composited (T = exp(-sum tau)), and
 * at any l / mu of the opacity correction (kappa = 1 - 2^(-lambda l / mu)). */
#define LAMBDA_LO_LOG2 (-12.0)
#define LAMBDA_HI 12.0

static double taulog_step(void)
{
    return (log2(LAMBDA_HI) - LAMBDA_LO_LOG2) / 253.0;
}

static double taulog_decode(int c)
{
    double lambda;
    if (c == 0)
        return 0.0;
    if (c == 255)
        return 1.0;
    lambda = exp2(LAMBDA_LO_LOG2 + (double)(c - 1) * taulog_step());
    return -expm1(-lambda * log(2.0));
}

static uint8_t alpha_encode(enum alpha_enc e, double a)
{
    double lambda, t;
    if (!(a > 0.0))
        return 0;
    if (a >= 1.0)
        return 255;
    switch (e) {
    case A_LINEAR:
        return round_code(255.0 * a);
    case A_SQRT:
        return round_code(255.0 * sqrt(a));
    case A_TAULOG:
        /* The ends have no finite log: split at the midpoints in a. */
        if (a < 0.5 * taulog_decode(1))
            return 0;
        if (a > 0.5 * (taulog_decode(254) + 1.0))
            return 255;
        lambda = -log1p(-a) / log(2.0);
        t = 1.0 + (log2(lambda) - LAMBDA_LO_LOG2) / taulog_step();
        return t < 1.0 ? 1 : t > 254.0 ? 254 : (uint8_t)floor(t + 0.5);
    }
    return 0;
}

static double alpha_decode(enum alpha_enc e, uint8_t c)
{
    switch (e) {
    case A_LINEAR:
        return c / 255.0;
    case A_SQRT:
        return (c / 255.0) * (c / 255.0);
    case A_TAULOG:
        return taulog_decode(c);
    }
    return 0.0;
}

/* sRGB transfer curve (IEC 61966-2-1). */
static uint8_t colour_encode(enum colour_enc e, double v)
{
    if (!(v > 0.0))
        return 0;
    if (v >= 1.0)
        return 255;
    if (e == C_SRGB)
        v = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
    return round_code(255.0 * v);
}

static double colour_decode(enum colour_enc e, uint8_t c)
{
    double v = c / 255.0;
    if (e == C_SRGB)
        v = v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
    return v;
}

/* Depth in code units t = 65535 (d - near) / (far - near) (spec §6). */
static double depth_units(const vdi_header *h, double d)
{
    return (d - h->depth_near) / (h->depth_far - h->depth_near) * 65535.0;
}

static uint16_t clamp16(double t)
{
    if (!(t > 0.0))
        return 0;
    if (t >= 65535.0)
        return 65535;
    return (uint16_t)t;
}

/* Both rules for one list. Nearest rounds each depth half up; it is
 * monotonic, so it keeps front <= back, the order of a list and equal
 * depths equal (touching supersegments stay touching). Conservative takes
 * floor(front) and ceil(back), so a box never loses depth; where that would
 * make two neighbours overlap (always when they touch) both shared faces
 * round to nearest instead, since an overlapping list is invalid (R-0302). */
static void depth_list(enum depth_rule rule, const vdi_header *h, const vdi_segment *s,
                       vdi_qsegment *q, uint64_t n)
{
    uint64_t i;
    for (i = 0; i < n; i++) {
        double tf = depth_units(h, s[i].front), tb = depth_units(h, s[i].back);
        if (rule == D_NEAREST) {
            q[i].front = clamp16(floor(tf + 0.5));
            q[i].back = clamp16(floor(tb + 0.5));
        } else {
            q[i].front = clamp16(floor(tf));
            q[i].back = clamp16(ceil(tb));
        }
    }
    if (rule != D_CONSERVATIVE)
        return;
    for (i = 0; i + 1 < n; i++) {
        if (q[i].back > q[i + 1].front) {
            q[i].back = clamp16(floor(depth_units(h, s[i].back) + 0.5));
            q[i + 1].front = clamp16(floor(depth_units(h, s[i + 1].front) + 0.5));
        }
    }
}

/* Codes of one variant into dst->qseg and their decoded values into
 * dst->seg (src holds the float VDI). */
static void apply_variant(const variant *v, const vdi_image *src, vdi_image *dst)
{
    uint64_t p, i, np = (uint64_t)src->h.width * src->h.height;
    for (p = 0; p < np; p++) {
        uint64_t o = src->offsets[p];
        depth_list(v->d, &src->h, src->seg + o, dst->qseg + o, src->offsets[p + 1] - o);
    }
    for (i = 0; i < src->count; i++) {
        const vdi_segment *s = &src->seg[i];
        vdi_qsegment *q = &dst->qseg[i];
        vdi_segment *d = &dst->seg[i];
        q->r = colour_encode(v->c, s->r);
        q->g = colour_encode(v->c, s->g);
        q->b = colour_encode(v->c, s->b);
        q->a = alpha_encode(v->a, s->a);
        d->front = (float)vdi_depth_decode(&src->h, q->front);
        d->back = (float)vdi_depth_decode(&src->h, q->back);
        d->r = (float)colour_decode(v->c, q->r);
        d->g = (float)colour_decode(v->c, q->g);
        d->b = (float)colour_decode(v->c, q->b);
        d->a = (float)alpha_decode(v->a, q->a);
        if (s->a > v->exact_above || s->a < v->exact_below)
            d->a = s->a;
    }
}

/* ---- scenes, rendering and metrics --------------------------------------- */

typedef struct scene {
    const char *name;
    const char *file;   /* under --data, or NULL for a phantom */
    const char *input;  /* the phantom's INPUT */
    const char *tf;
} scene;

static const scene scenes[] = {
    { "shepp-logan 128", NULL, "phantom:shepp-logan:128", "phantom" },
    { "lidc2 ct-bone", "lidc2.nrrd", NULL, "ct-bone" },
    { "lidc2 ct-soft", "lidc2.nrrd", NULL, "ct-soft" },
    { "headsq ct-bone", "headsq.nrrd", NULL, "ct-bone" },
    { "headsq ct-soft", "headsq.nrrd", NULL, "ct-soft" },
};
#define NSCENES (sizeof scenes / sizeof scenes[0])

/* 0.05: the default of `vdi encode`; 0.01: five times finer, so thinner and
 * fainter supersegments (the hard case for 8-bit opacity). */
static const double gammas[] = { 0.05, 0.01 };
#define NGAMMAS (sizeof gammas / sizeof gammas[0])

typedef struct result {
    double psnr8[NVIEWS], ssim[NVIEWS], psnrf[NVIEWS];
    uint64_t bytes;
} result;

static int render_views(const vdi_image *img, int quantized, uint32_t n, float **out)
{
    vdi_cpu_options co;
    vdi_cpu_renderer *r = NULL;
    int k;
    memset(&co, 0, sizeof co);
    co.use_quantized = quantized;
    if (vdi_cpu_create(img, &co, &r) != VDI_CPU_OK)
        return -1;
    for (k = 0; k < NVIEWS; k++) {
        double view[16];
        vdi_camera_rotate(img->h.view, img->h.up, img->h.bounds_min, img->h.bounds_max,
                          view_deg[k], view);
        if (vdi_cpu_set_view(r, view, img->h.proj, n, n) != VDI_CPU_OK ||
            vdi_cpu_render(r, out[k], NULL) != VDI_CPU_OK) {
            vdi_cpu_destroy(r);
            return -1;
        }
    }
    vdi_cpu_destroy(r);
    return 0;
}

/* PSNR of premultiplied float RGB over black, peak 1; capped at 200 dB. */
static double psnr_float(const float *a, const float *b, uint32_t n)
{
    double se = 0.0;
    uint64_t i, m = (uint64_t)n * n;
    for (i = 0; i < m; i++) {
        int c;
        for (c = 0; c < 3; c++) {
            double d = (double)a[4 * i + c] - (double)b[4 * i + c];
            se += d * d;
        }
    }
    se /= (double)(3 * m);
    return se > 1e-20 ? -10.0 * log10(se) : 200.0;
}

static int compare(float *const *ref, float *const *img, uint32_t n, result *res)
{
    vdi_rgb8 a, b;
    int k, rc = 0;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    if (vdi_rgb8_alloc(&a, n, n) != VDI_IMG_OK || vdi_rgb8_alloc(&b, n, n) != VDI_IMG_OK) {
        rc = -1;
        goto done;
    }
    for (k = 0; k < NVIEWS; k++) {
        vdi_metrics m;
        if (vdi_rgba_to_rgb8(ref[k], n, n, NULL, &a) != VDI_IMG_OK ||
            vdi_rgba_to_rgb8(img[k], n, n, NULL, &b) != VDI_IMG_OK ||
            vdi_metrics_compute(&a, &b, &m) != VDI_IMG_OK) {
            rc = -1;
            goto done;
        }
        res->psnr8[k] = m.psnr;
        res->ssim[k] = m.ssim;
        res->psnrf[k] = psnr_float(ref[k], img[k], n);
    }
done:
    vdi_rgb8_free(&a);
    vdi_rgb8_free(&b);
    return rc;
}

static int file_bytes(const vdi_image *img, uint64_t *bytes)
{
    size_t size = 0;
    vdi_error e;
    if (vdi_write_size(img, NULL, &size, &e) != VDI_OK)
        return -1;
    *bytes = size;
    return 0;
}

static int same_codes(const vdi_qsegment *a, const vdi_qsegment *b, uint64_t n)
{
    uint64_t i;
    for (i = 0; i < n; i++)
        if (a[i].front != b[i].front || a[i].back != b[i].back || a[i].r != b[i].r ||
            a[i].g != b[i].g || a[i].b != b[i].b || a[i].a != b[i].a)
            return 0;
    return 1;
}

/* ---- output -------------------------------------------------------------- */

typedef struct row {
    const char *scene;
    double gamma, per_list;
    const char *variant;
    result r;
} row;

static void print_tables(const row *rows, size_t n)
{
    size_t i;
    int k;
    printf("\n### PSNR (dB) / SSIM of the 8-bit image against the float VDI, at the "
           "generating view and orbited by 10, 45, 90 degrees\n\n");
    printf("| scene | gamma | ss/list | encoding | bytes |");
    for (k = 0; k < NVIEWS; k++)
        printf(" %g° |", view_deg[k]);
    printf("\n| --- | ---: | ---: | --- | ---: |");
    for (k = 0; k < NVIEWS; k++)
        printf(" ---: |");
    printf("\n");
    for (i = 0; i < n; i++) {
        printf("| %s | %g | %.2f | %s | %llu |", rows[i].scene, rows[i].gamma, rows[i].per_list,
               rows[i].variant, (unsigned long long)rows[i].r.bytes);
        for (k = 0; k < NVIEWS; k++)
            printf(" %.2f / %.5f |", rows[i].r.psnr8[k], rows[i].r.ssim[k]);
        printf("\n");
    }
    printf("\n### PSNR (dB) of the float image (premultiplied RGB over black, peak 1)\n\n");
    printf("| scene | gamma | encoding |");
    for (k = 0; k < NVIEWS; k++)
        printf(" %g° |", view_deg[k]);
    printf("\n| --- | ---: | --- |");
    for (k = 0; k < NVIEWS; k++)
        printf(" ---: |");
    printf("\n");
    for (i = 0; i < n; i++) {
        printf("| %s | %g | %s |", rows[i].scene, rows[i].gamma, rows[i].variant);
        for (k = 0; k < NVIEWS; k++)
            printf(" %.2f |", rows[i].r.psnrf[k]);
        printf("\n");
    }
}

static void write_csv(FILE *f, const row *rows, size_t n)
{
    size_t i;
    int k;
    fprintf(f, "scene,gamma,supersegments_per_list,encoding,bytes,view_deg,psnr8,ssim8,psnr_float\n");
    for (i = 0; i < n; i++)
        for (k = 0; k < NVIEWS; k++)
            fprintf(f, "%s,%g,%.4f,\"%s\",%llu,%g,%.4f,%.6f,%.4f\n", rows[i].scene,
                    rows[i].gamma, rows[i].per_list, rows[i].variant,
                    (unsigned long long)rows[i].r.bytes, view_deg[k], rows[i].r.psnr8[k],
                    rows[i].r.ssim[k], rows[i].r.psnrf[k]);
}

/* ---- the study ----------------------------------------------------------- */

static int usage(void)
{
    fprintf(stderr, "usage: encoding_study [--size N] [--quick] [--diagnose] [--csv FILE] "
            "[--data DIR]\n");
    return 1;
}

/* One scene at one gamma: appends 1 + NVARIANTS rows. */
static int study(const scene *sc, const vdi_volume *vol, const vdi_tf *tf, double gamma,
                 uint32_t n, int diagnose, float **ref, float **img, row *rows,
                 size_t *nrows)
{
    vdi_header hdr;
    vdi_orbit o;
    vdi_raycast_options ro;
    vdi_raycast_output out;
    vdi_enc_error ee;
    vdi_image *work = NULL, *lib = NULL;
    double bmin[3], bmax[3], per_list;
    const char *lib_is = NULL;
    size_t v;
    int rc = -1;

    vdi_orbit_defaults(&o);
    vdi_volume_bounds(vol, bmin, bmax);
    memset(&hdr, 0, sizeof hdr);
    if (vdi_camera_orbit(&o, bmin, bmax, n, n, &hdr) != VDI_OK)
        return -1;
    hdr.width = hdr.height = n;
    memset(&ro, 0, sizeof ro);
    memset(&out, 0, sizeof out);
    ro.want_vdi = 1;
    ro.no_image = 1;
    ro.seg.gamma = gamma;
    if (vdi_raycast(vol, tf, &hdr, &ro, &out, &ee) != VDI_ENC_OK) {
        fprintf(stderr, "encoding_study: %s: %s\n", sc->name, ee.message);
        return -1;
    }
    per_list = out.nonempty_lists ? (double)out.vdi->count / (double)out.nonempty_lists : 0.0;
    fprintf(stderr, "encoding_study: %s, gamma %g: %llu supersegments (%.2f per list)\n",
            sc->name, gamma, (unsigned long long)out.vdi->count, per_list);
    if (render_views(out.vdi, 0, n, ref) != 0)
        goto done;
    if (vdi_image_clone(out.vdi, &work) != VDI_OK ||
        vdi_image_alloc(work, out.vdi->count, 1, 1) != VDI_OK)
        goto done;
    for (v = 0; v < NVARIANTS; v++) {
        row *rw;
        if (variants[v].diagnostic && !diagnose)
            continue;
        rw = &rows[(*nrows)++];
        rw->scene = sc->name;
        rw->gamma = gamma;
        rw->per_list = per_list;
        rw->variant = variants[v].name;
        apply_variant(&variants[v], out.vdi, work);
        if (file_bytes(work, &rw->r.bytes) != 0 || render_views(work, 0, n, img) != 0 ||
            compare(ref, img, n, &rw->r) != 0)
            goto done;
    }
    /* The library: its codes, rendered from the codes as a reader does. */
    if (vdi_image_clone(out.vdi, &lib) != VDI_OK || vdi_image_quantize(lib) != VDI_OK)
        goto done;
    {
        row *rw = &rows[(*nrows)++];
        rw->scene = sc->name;
        rw->gamma = gamma;
        rw->per_list = per_list;
        rw->variant = "model.c (the library's codes)";
        if (file_bytes(lib, &rw->r.bytes) != 0 || render_views(lib, 1, n, img) != 0 ||
            compare(ref, img, n, &rw->r) != 0)
            goto done;
    }
    for (v = 0; v < NVARIANTS && !lib_is; v++) {
        if (variants[v].diagnostic)
            continue;
        apply_variant(&variants[v], out.vdi, work);
        if (same_codes(work->qseg, lib->qseg, lib->count))
            lib_is = variants[v].name;
    }
    fprintf(stderr, "encoding_study: %s, gamma %g: model.c's codes equal %s\n", sc->name,
            gamma, lib_is ? lib_is : "no candidate");
    rc = 0;
done:
    vdi_image_destroy(work);
    vdi_image_destroy(lib);
    vdi_raycast_output_free(&out);
    return rc;
}

int main(int argc, char **argv)
{
    const char *csv = NULL, *data = "../shared/data";
    uint32_t n = 512;
    int quick = 0, diagnose = 0, i, k, rc = 1;
    size_t s, g, nrows = 0;
    row *rows;
    float *ref[NVIEWS] = { 0 }, *img[NVIEWS] = { 0 };

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0) {
            quick = 1;
        } else if (strcmp(argv[i], "--diagnose") == 0) {
            diagnose = 1;
        } else if (strcmp(argv[i], "--size") == 0 && i + 1 < argc) {
            long v = strtol(argv[++i], NULL, 10);
            if (v < 8 || v > 4096)
                return usage();
            n = (uint32_t)v;
        } else if (strcmp(argv[i], "--csv") == 0 && i + 1 < argc) {
            csv = argv[++i];
        } else if (strcmp(argv[i], "--data") == 0 && i + 1 < argc) {
            data = argv[++i];
        } else {
            return usage();
        }
    }
    if (quick)
        n = 128;
    rows = (row *)calloc(NSCENES * NGAMMAS * (NVARIANTS + 1), sizeof *rows);
    if (!rows)
        return 1;
    for (k = 0; k < NVIEWS; k++) {
        ref[k] = (float *)malloc((size_t)n * n * 4 * sizeof(float));
        img[k] = (float *)malloc((size_t)n * n * 4 * sizeof(float));
        if (!ref[k] || !img[k])
            goto done;
    }
    printf("# Encoding study: %ux%u, CLI default camera (azimuth 30, elevation 20, "
           "distance 2.5, fov 40), step 0.5 voxel\n", n, n);
    for (s = 0; s < NSCENES; s++) {
        const scene *sc = &scenes[s];
        char path[4096];
        vdi_volume *vol = NULL;
        vdi_enc_error ee;
        vdi_tf tf;
        if (quick && sc->file)
            continue;
        if (sc->file) {
            FILE *f;
            snprintf(path, sizeof path, "%s/%s", data, sc->file);
            f = fopen(path, "rb");
            if (!f) {
                printf("\nskipped %s: %s is absent\n", sc->name, path);
                continue;
            }
            fclose(f);
        } else {
            snprintf(path, sizeof path, "%s", sc->input);
        }
        if (vdi_volume_load(path, NULL, &vol, &ee) != VDI_ENC_OK ||
            vdi_tf_preset(sc->tf, &tf) != VDI_ENC_OK) {
            fprintf(stderr, "encoding_study: %s: %s\n", path,
                    vol ? "unknown transfer function" : ee.message);
            vdi_volume_destroy(vol);
            goto done;
        }
        for (g = 0; g < NGAMMAS; g++) {
            if (quick && g > 0)
                break;
            if (study(sc, vol, &tf, gammas[g], n, diagnose, ref, img, rows, &nrows) != 0) {
                fprintf(stderr, "encoding_study: %s: a library call failed\n", sc->name);
                vdi_volume_destroy(vol);
                goto done;
            }
        }
        vdi_volume_destroy(vol);
    }
    print_tables(rows, nrows);
    if (csv) {
        FILE *f = fopen(csv, "w");
        if (!f) {
            fprintf(stderr, "encoding_study: cannot write %s\n", csv);
            goto done;
        }
        write_csv(f, rows, nrows);
        if (fclose(f) != 0)
            goto done;
    }
    rc = 0;
done:
    for (k = 0; k < NVIEWS; k++) {
        free(ref[k]);
        free(img[k]);
    }
    free(rows);
    return rc;
}
