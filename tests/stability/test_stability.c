/* test_stability.c — the stiff and extreme cases suite (issue 8). Every
 * case of tests/stability/README.md runs through the stages it applies to
 * (segmenter, quantizer, raycaster, CPU reference) and is compared with a
 * long-double model; each comparison is one table row printed as markdown
 * (case | stage | error | bound | verdict). A row fails on an error over
 * its bound, a NaN error, or any NaN/Inf in the stage's output. The
 * bounds are derived in the README. The GLES2 stage is
 * tests/stability/test_stability_gl.c. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stab.h"
#include "vdi_cpu.h"
#include "vdi_encoder.h"

static const float RGB[3] = { 0.8f, 0.5f, 0.2f };

static void die(const char *what)
{
    fprintf(stderr, "test_stability: %s\n", what);
    exit(1);
}

/* ---- the segmenter against the long-double composite of its samples ----- */

typedef struct ray_samples {
    uint32_t n;
    double *depth;     /* n + 1 depths: sample k spans depth[k]..depth[k+1] */
    float *rgba;       /* n x 4, non-premultiplied colour and opacity */
} ray_samples;

static ray_samples samples_new(uint32_t n, double d0, double h)
{
    ray_samples s;
    uint32_t k;
    s.n = n;
    s.depth = malloc(((size_t)n + 1) * sizeof *s.depth);
    s.rgba = malloc((size_t)n * 4 * sizeof *s.rgba);
    if (!s.depth || !s.rgba)
        die("out of memory");
    for (k = 0; k <= n; k++)
        s.depth[k] = d0 + (double)k * h;   /* touching: back k == front k+1 */
    return s;
}

static void samples_free(ray_samples *s)
{
    free(s->depth);
    free(s->rgba);
}

/* Front to back in long double: C += T a c, T *= 1 - a (Eq. 1). */
static void composite_samples(const ray_samples *s, ld out[4])
{
    ld T = 1.0L, C[3] = { 0.0L, 0.0L, 0.0L };
    uint32_t k;
    int c;
    for (k = 0; k < s->n; k++) {
        ld a = s->rgba[4 * k + 3];
        for (c = 0; c < 3; c++)
            C[c] += T * a * s->rgba[4 * k + c];
        T *= 1.0L - a;
    }
    for (c = 0; c < 3; c++)
        out[c] = C[c];
    out[3] = 1.0L - T;
}

static void composite_list(const vdi_segment *l, uint32_t n, ld out[4])
{
    ld T = 1.0L, C[3] = { 0.0L, 0.0L, 0.0L };
    uint32_t k;
    for (k = 0; k < n; k++) {
        ld a = l[k].a;
        C[0] += T * a * l[k].r;
        C[1] += T * a * l[k].g;
        C[2] += T * a * l[k].b;
        T *= 1.0L - a;
    }
    out[0] = C[0];
    out[1] = C[1];
    out[2] = C[2];
    out[3] = 1.0L - T;
}

static uint64_t seg_nonfinite(const vdi_segment *l, uint64_t n)
{
    return stab_nonfinite((const float *)l, n * 6);
}

/* Runs the segmenter over s with gamma and returns a copy of the list
 * (caller frees) and its length; emits the row "segmenter" of `name`.
 * Bound: the list's composite equals the samples' composite up to the
 * float rounding of each stored opacity and colour (2 uf per unit of
 * composited opacity) and the double accumulation over n samples
 * (4 n u): README, "segmenter". */
static vdi_segment *run_segmenter(const char *name, const ray_samples *s, double gamma,
                                  uint32_t *count)
{
    vdi_segmenter_options o;
    vdi_segmenter *sg;
    const vdi_segment *l;
    vdi_segment *copy;
    ld m[4], g[4];
    uint32_t k, n;
    double e = 0.0, bound;
    char stage[64];
    int c;
    memset(&o, 0, sizeof o);
    o.gamma = gamma;
    if (vdi_segmenter_create(&o, &sg) != VDI_ENC_OK)
        die("segmenter_create");
    vdi_segmenter_begin(sg);
    for (k = 0; k < s->n; k++)
        if (vdi_segmenter_push(sg, s->depth[k], s->depth[k + 1], s->depth[k + 1] - s->depth[k],
                               s->rgba[4 * k], s->rgba[4 * k + 1], s->rgba[4 * k + 2],
                               s->rgba[4 * k + 3]) != VDI_ENC_OK)
            die("segmenter_push");
    if (vdi_segmenter_end(sg, &l, &n) != VDI_ENC_OK)
        die("segmenter_end");
    copy = malloc(((size_t)n + 1) * sizeof *copy);
    if (!copy)
        die("out of memory");
    if (n)
        memcpy(copy, l, (size_t)n * sizeof *copy);
    vdi_segmenter_destroy(sg);
    composite_samples(s, m);
    composite_list(copy, n, g);
    for (c = 0; c < 4; c++) {
        double d = fabs((double)(g[c] - m[c]));
        if (!(d <= e))
            e = d;
    }
    bound = 2.0 * STAB_UF * (double)m[3] + 4.0 * s->n * STAB_U + 1e-300;
    snprintf(stage, sizeof stage, "segmenter g=%g (%u)", gamma, n);
    stab_row(name, stage, e, bound, seg_nonfinite(copy, n));
    *count = n;
    return copy;
}

/* ---- the quantizer (spec §6, §7) ---------------------------------------- */

/* Quantizes img (float form) and compares the decoded values with the
 * floats (README, B2): depth within half a code step plus the rounding of
 * the formula (spec §6); colour within 1/510 (§7.1, code/255); opacity
 * (§7.2, codes on log2 of the optical depth lambda = -log2(1 - a), spaced
 * by s in log2 lambda) within a relative optical-depth error of
 * 2^(s/2) - 1 for codes 1..254, and within half the end gap (a_1 / 2,
 * (1 - a_254) / 2) at the ends; s is read off the codec's own table. */
static void quantizer_rows(const char *name, vdi_image *img)
{
    const vdi_header *h = &img->h;
    double step = (h->depth_far - h->depth_near) / 65535.0, ed = 0.0, ec = 0.0, ea = 0.0, bd;
    double a1 = vdi_alpha_decode(1), a254 = vdi_alpha_decode(254);
    double s = log2(log1p(-(double)vdi_alpha_decode(2)) / log1p(-a1));
    double rel = exp2(0.5 * s) - 1.0;
    uint64_t i, bad = 0;
    if (vdi_image_quantize(img) != VDI_OK)
        die("quantize");
    for (i = 0; i < img->count; i++) {
        const vdi_segment *sg = &img->seg[i];
        const vdi_qsegment *q = &img->qseg[i];
        double df = vdi_depth_decode(h, q->front), db = vdi_depth_decode(h, q->back);
        double v[3] = { sg->r, sg->g, sg->b }, w[3], a = sg->a, aq = vdi_alpha_decode(q->a), e;
        int c;
        w[0] = vdi_colour_decode(q->r);
        w[1] = vdi_colour_decode(q->g);
        w[2] = vdi_colour_decode(q->b);
        if (!isfinite(df) || !isfinite(db) || !isfinite(aq))
            bad++;
        if (fabs(df - sg->front) / step > ed) ed = fabs(df - sg->front) / step;
        if (fabs(db - sg->back) / step > ed) ed = fabs(db - sg->back) / step;
        for (c = 0; c < 3; c++)
            if (fabs(w[c] - v[c]) > ec)
                ec = fabs(w[c] - v[c]);
        if (a > a1 && a < a254)   /* interior: relative optical depth */
            e = fabs(log1p(-aq) / log1p(-a) - 1.0) / (rel + 1e-9);
        else if (a <= a1)
            e = fabs(aq - a) / (0.5 * a1 * (1.0 + 1e-9));
        else
            e = fabs(aq - a) / (0.5 * (1.0 - a254) * (1.0 + 1e-9));
        if (e > ea)
            ea = e;
        if (q->front > q->back)
            bad++;
    }
    /* In code steps: 1/2 from rounding, 8 u 65535 from (d - near)/range *
     * 65535, 8 u (|near| + |far|) / step from near + code * step. */
    bd = 0.5 + 8.0 * STAB_U * 65535.0 +
         8.0 * STAB_U * (fabs(h->depth_near) + fabs(h->depth_far)) / step;
    stab_row(name, "quantizer depth (steps)", ed, bd, bad);
    stab_row(name, "quantizer colour", ec, 1.0 / 510.0 + STAB_UF, 0);
    stab_row(name, "quantizer alpha (/bound)", ea, 1.0, 0);
}

/* ---- small scenes ------------------------------------------------------- */

static const double ORIGIN[3] = { 0.0, 0.0, 0.0 };
static const double AHEAD[3] = { 0.0, 0.0, -1.0 };
static const double UPY[3] = { 0.0, 1.0, 0.0 };


static void gen_view(const vdi_image *img, const char *name, int quantized, uint32_t threads)
{
    stab_cpu_vs_model(name, img, quantized, img->h.view, img->h.proj, img->h.width,
                      img->h.height, (int)threads);
}

/* ---- Opacity ------------------------------------------------------------ */

static void case_alpha_tiny(void)
{
    const char *name = "alpha 1e-7 x 1e5 samples";
    ray_samples s = samples_new(100000, 1.0, 1e-5);
    vdi_segment *l;
    vdi_image *img;
    uint32_t k, n;
    double v[16], p[16], c[3] = { 0.0, 0.0, -1.5 };
    for (k = 0; k < s.n; k++) {
        memcpy(&s.rgba[4 * k], RGB, sizeof RGB);
        s.rgba[4 * k + 3] = 1e-7f;
    }
    free(run_segmenter(name, &s, 0.0, &n));   /* 65535 max: folded */
    l = run_segmenter(name, &s, 0.01, &n);
    stab_check(name, "segmenter merges all", n == 1, "1 supersegment");
    img = stab_one_pixel(l, n, 0.5, 2.5);
    gen_view(img, name, 0, 1);
    stab_oblique(c, 30.0, 1.0, 8, 8, v, p);
    stab_cpu_vs_model(name, img, 0, v, p, 8, 8, 1);
    quantizer_rows(name, img);
    vdi_image_destroy(img);
    free(l);
    samples_free(&s);
}

static void case_alpha_one(void)
{
    const char *name = "alpha = 1 exactly";
    ray_samples s = samples_new(40, 1.0, 0.025);
    vdi_segment *l, seg;
    vdi_image *img;
    uint32_t k, n;
    double v[16], p[16], c[3] = { 0.0, 0.0, -1.5 };
    ld m[4];
    for (k = 0; k < s.n; k++) {
        memcpy(&s.rgba[4 * k], RGB, sizeof RGB);
        s.rgba[4 * k + 3] = k >= 10 ? 1.0f : 0.5f;
    }
    l = run_segmenter(name, &s, 0.1, &n);
    composite_list(l, n, m);
    stab_check(name, "segmenter", m[3] == 1.0L, "composite opacity == 1");
    img = stab_one_pixel(l, n, 0.5, 2.5);
    gen_view(img, name, 0, 1);
    stab_oblique(c, 45.0, 1.0, 8, 8, v, p);
    stab_cpu_vs_model(name, img, 0, v, p, 8, 8, 1);
    quantizer_rows(name, img);
    vdi_image_destroy(img);
    free(l);
    samples_free(&s);

    name = "alpha = 1 - 1e-7";
    seg.front = 1.0f;
    seg.back = 2.0f;
    seg.r = RGB[0];
    seg.g = RGB[1];
    seg.b = RGB[2];
    seg.a = 1.0f - 1e-7f;
    img = stab_one_pixel(&seg, 1, 0.5, 2.5);
    gen_view(img, name, 0, 1);
    stab_oblique(c, 30.0, 1.0, 16, 16, v, p);   /* l / mu from 0 to 1.15 */
    stab_cpu_vs_model(name, img, 0, v, p, 16, 16, 1);
    stab_oblique(c, 80.0, 1.0, 16, 16, v, p);   /* l / mu up to 5.8 */
    stab_cpu_vs_model(name, img, 0, v, p, 16, 16, 1);
    quantizer_rows(name, img);
    vdi_image_destroy(img);
}

static vdi_volume *const_volume(uint32_t nx, uint32_t ny, uint32_t nz, float value)
{
    uint32_t dim[3];
    vdi_volume *vol = NULL;
    vdi_enc_error err;
    uint64_t i, n = (uint64_t)nx * ny * nz;
    dim[0] = nx;
    dim[1] = ny;
    dim[2] = nz;
    if (vdi_volume_create(dim, NULL, NULL, &vol, &err) != VDI_ENC_OK)
        die(err.message);
    for (i = 0; i < n; i++)
        vol->data[i] = value;
    vdi_volume_update_range(vol);
    return vol;
}

static void const_tf(vdi_tf *tf, float opacity)
{
    memset(tf, 0, sizeof *tf);
    tf->data_units = 1;
    tf->count = 1;
    tf->points[0].value = 1.0;
    tf->points[0].r = RGB[0];
    tf->points[0].g = RGB[1];
    tf->points[0].b = RGB[2];
    tf->points[0].opacity = opacity;
}

static void orbit_cam(const vdi_volume *vol, uint32_t w, uint32_t h, double fov, int ortho,
                      vdi_header *cam)
{
    vdi_orbit o;
    double bmin[3], bmax[3];
    vdi_orbit_defaults(&o);
    o.fov_deg = fov;
    o.ortho = ortho;
    vdi_volume_bounds(vol, bmin, bmax);
    memset(cam, 0, sizeof *cam);
    if (vdi_camera_orbit(&o, bmin, bmax, w, h, cam) != VDI_OK)
        die("camera_orbit");
    cam->width = w;
    cam->height = h;
}

static void raycast(const vdi_volume *vol, const vdi_tf *tf, const vdi_header *cam,
                    double gamma, double step, int threads, int no_skip,
                    vdi_raycast_output *out)
{
    vdi_raycast_options o;
    vdi_enc_error err;
    memset(&o, 0, sizeof o);
    o.want_vdi = 1;
    o.seg.gamma = gamma;
    o.step = step;
    o.threads = threads;
    o.no_skip = no_skip;
    memset(out, 0, sizeof *out);
    if (vdi_raycast(vol, tf, cam, &o, out, &err) != VDI_ENC_OK)
        die(err.message);
}

static double max_diff(const float *a, const float *b, uint64_t n)
{
    uint64_t i;
    double e = 0.0;
    for (i = 0; i < n; i++) {
        double d = fabs((double)a[i] - (double)b[i]);
        if (!(d <= e))
            e = d;
    }
    return e;
}

/* The CPU reference at the generating view against the raycast image of
 * the same pass (Eq. 4): the raycaster composites n_max samples in float
 * (1.5 uf per sample per channel, README "raycaster"), the VDI path in
 * double, both rounded to float. */
static void cpu_vs_raycast(const char *name, const vdi_raycast_output *rc, uint32_t nmax)
{
    const vdi_image *img = rc->vdi;
    uint64_t n = (uint64_t)img->h.width * img->h.height * 4;
    float *out = malloc(n * sizeof *out);
    vdi_cpu_renderer *r;
    vdi_cpu_options o;
    memset(&o, 0, sizeof o);
    o.threads = 1;
    if (!out || vdi_cpu_create(img, &o, &r) != VDI_CPU_OK ||
        vdi_cpu_set_view(r, img->h.view, img->h.proj, img->h.width, img->h.height) !=
            VDI_CPU_OK ||
        vdi_cpu_render(r, out, NULL) != VDI_CPU_OK)
        die("cpu render");
    stab_row(name, "cpu (gen view) vs raycast", max_diff(out, rc->rgba, n),
             1.5 * STAB_UF * nmax + 4.0 * STAB_UF, stab_nonfinite(out, n) +
             stab_nonfinite(rc->rgba, n));
    vdi_cpu_destroy(r);
    free(out);
}

static void case_volumes(void)
{
    vdi_volume *vol = const_volume(8, 8, 8, 1.0f);
    vdi_tf tf;
    vdi_header cam;
    vdi_raycast_output rc;
    uint64_t p, npix;
    double e = 0.0, v[16], pr[16];
    int covered = 0;
    const char *name = "opaque volume";

    const_tf(&tf, 1.0f);
    orbit_cam(vol, 16, 16, 40.0, 0, &cam);
    raycast(vol, &tf, &cam, 0.01, 0.5, 1, 0, &rc);
    npix = 16 * 16;
    for (p = 0; p < npix; p++) {
        const float *q = rc.rgba + 4 * p;
        double d0 = fabs(q[0]) + fabs(q[1]) + fabs(q[2]) + fabs(q[3]);
        double d1 = fabs(q[0] - RGB[0]) + fabs(q[1] - RGB[1]) + fabs(q[2] - RGB[2]) +
                    fabs(q[3] - 1.0);
        double d = d0 < d1 ? d0 : d1;
        if (d1 < d0)
            covered++;
        if (d > e)
            e = d;
    }
    stab_row(name, "raycast vs 0 or (c, 1)", e, 0.0, stab_nonfinite(rc.rgba, npix * 4));
    stab_check(name, "vdi", covered > 0 && rc.vdi->count == (uint64_t)covered,
               "1 supersegment per hit");
    cpu_vs_raycast(name, &rc, 1);
    vdi_camera_rotate(cam.view, cam.up, cam.bounds_min, cam.bounds_max, 60.0, v);
    memcpy(pr, cam.proj, sizeof pr);
    stab_cpu_vs_model(name, rc.vdi, 0, v, pr, 16, 16, 1);
    vdi_raycast_output_free(&rc);

    name = "empty volume";
    const_tf(&tf, 0.0f);
    raycast(vol, &tf, &cam, 0.01, 0.5, 1, 0, &rc);
    stab_check(name, "segmenter", rc.vdi->count == 0, "0 supersegments");
    {
        float zero[16 * 16 * 4];
        memset(zero, 0, sizeof zero);
        stab_row(name, "raycast image vs 0", max_diff(rc.rgba, zero, npix * 4), 0.0, 0);
    }
    {
        size_t size;
        void *buf;
        vdi_image *back = NULL;
        vdi_error err;
        int ok = vdi_write_size(rc.vdi, NULL, &size, &err) == VDI_OK &&
                 (buf = malloc(size)) != NULL;
        if (ok) {
            ok = vdi_write_memory(rc.vdi, NULL, buf, size, &size, &err) == VDI_OK &&
                 vdi_read_memory(buf, size, NULL, &back, &err) == VDI_OK &&
                 vdi_validate(back, &err) == VDI_OK && back->count == 0;
            free(buf);
        }
        stab_check(name, "write/read/validate", ok, "0 supersegments");
        vdi_image_destroy(back);
    }
    vdi_camera_rotate(cam.view, cam.up, cam.bounds_min, cam.bounds_max, 120.0, v);
    stab_cpu_vs_model(name, rc.vdi, 0, v, cam.proj, 16, 16, 1);
    vdi_raycast_output_free(&rc);
    vdi_volume_destroy(vol);
}

/* ---- Supersegment length ------------------------------------------------ */

static const double PERSP_CENTRE[3] = { 0.0, 0.0, -4.0 };

static void persp_header(vdi_header *h, uint32_t n, double fov, double znear, double zfar)
{
    stab_header(h, n, n, 0, ORIGIN, PERSP_CENTRE, fov, 0.0, znear, zfar);
}

static void case_thin(void)
{
    const char *name = "thin: front == back codes";
    vdi_header h;
    vdi_image *img;
    uint64_t i;
    int same = 1;
    double v[16], p[16], eye[3] = { 1.5, 0.8, 1.0 }, step, d0;
    vdi_error err;

    persp_header(&h, 8, 40.0, 0.5, 10.0);
    step = (h.depth_far - h.depth_near) / 65535.0;
    d0 = vdi_depth_decode(&h, 10000);
    img = stab_block(&h, 0, 8, 0, 8, d0 + 0.1 * step, d0 + 0.3 * step, -0.3, RGB);
    if (vdi_image_quantize(img) != VDI_OK)
        die("quantize");
    for (i = 0; i < img->count; i++)
        if (img->qseg[i].front != img->qseg[i].back)
            same = 0;
    stab_check(name, "quantizer", same, "front == back codes");
    stab_check(name, "validator", vdi_validate(img, &err) == VDI_OK, "valid (R-0301 <=)");
    gen_view(img, name, 1, 1);
    stab_camera(eye, PERSP_CENTRE, UPY, 0, 30.0, 0.0, 1.0, 0.1, 20.0, v, p);
    stab_cpu_vs_model(name, img, 1, v, p, 16, 16, 1);
    vdi_image_destroy(img);

    name = "thin: back = front + 1 ulp";
    img = stab_block(&h, 0, 8, 0, 8, 2.0, nextafterf(2.0f, 3.0f), -0.3, RGB);
    gen_view(img, name, 0, 1);
    stab_cpu_vs_model(name, img, 0, v, p, 16, 16, 1);
    vdi_image_destroy(img);
}

static void case_grazing(void)
{
    const char *name;
    vdi_segment seg;
    vdi_image *img;
    double v[16], p[16], c[3] = { 0.0, 0.0, -1.0 - 0.5e-6 };
    static const double th[3] = { 89.9, 89.9999, 89.999999 };
    static const float al[2] = { 1e-7f, 0.5f };
    int i, j;
    char buf[64];
    for (j = 0; j < 2; j++) {
        seg.front = 1.0f;
        seg.back = 1.0f + 1e-6f;   /* mu = 1e-6 of the pixel's width */
        seg.r = RGB[0];
        seg.g = RGB[1];
        seg.b = RGB[2];
        seg.a = al[j];
        img = stab_one_pixel(&seg, 1, 0.5, 2.5);
        for (i = 0; i < 3; i++) {
            snprintf(buf, sizeof buf, "grazing l/mu->inf a=%g th=%.8g", al[j], th[i]);
            name = buf;
            /* one column through the slab's centre line, rows across it */
            stab_oblique(c, th[i], 0.6, 1, 8, v, p);
            stab_cpu_vs_model(name, img, 0, v, p, 1, 8, 1);
        }
        vdi_image_destroy(img);
    }
}

static void case_l_zero(void)
{
    const char *name = "l -> 0 (corner clips)";
    vdi_segment seg = { 1.0f, 2.0f, 0.8f, 0.5f, 0.2f, 0.6f };
    vdi_image *img = stab_one_pixel(&seg, 1, 0.5, 2.5);
    double v[16], p[16], edge[3] = { 0.5, 0.0, -1.0 };
    static const double half[3] = { 1e-3, 1e-9, 1e-14 };
    int i;
    /* 45 degree rays near the edge x = 0.5, d = 1: l from 0 to ~half. */
    for (i = 0; i < 3; i++) {
        stab_oblique(edge, 45.0, half[i], 8, 1, v, p);
        stab_cpu_vs_model(name, img, 0, v, p, 8, 1, 1);
    }
    vdi_image_destroy(img);
}

/* ---- Ray and frustum geometry ------------------------------------------- */

static void case_faces(void)
{
    const char *name = "rays along faces/edges";
    vdi_header h;
    vdi_image *img;
    double v[16], p[16], eye[3], ctr[3];
    /* 4 x 4 ortho pixels of one world unit: lines at x, y = -2 .. 2. */
    stab_header(&h, 4, 4, 1, ORIGIN, AHEAD, 0.0, 2.0, 0.5, 4.0);
    img = stab_block(&h, 0, 4, 0, 4, 1.0, 3.0, -0.4, RGB);
    /* Same axis, pixel centres on the pixel lines and their crossings. */
    eye[0] = 0.5; eye[1] = 0.5; eye[2] = 0.0;
    ctr[0] = 0.5; ctr[1] = 0.5; ctr[2] = -1.0;
    stab_camera(eye, ctr, UPY, 1, 0.0, 2.0, 1.0, 0.5, 4.0, v, p);
    stab_cpu_vs_model(name, img, 0, v, p, 4, 4, 1);
    /* Tilted 30 degrees in y, rays lying in the planes x = -2 .. 2. */
    name = "rays in face planes, tilted";
    ctr[0] = 0.0; ctr[1] = 0.0; ctr[2] = -2.0;
    eye[0] = 0.0; eye[1] = 3.0 * sin(0.5235987755982988); eye[2] = -2.0 + 3.0 * cos(0.5235987755982988);
    stab_camera(eye, ctr, UPY, 1, 0.0, 0.5, 5.0, 0.1, 10.0, v, p);
    stab_cpu_vs_model_edge(name, img, 0, v, p, 5, 1, 1, 1u | 1u << 4);
    /* A perspective ray through the frustum corner (0, 0, d = 1). */
    name = "ray through frustum corner";
    ctr[0] = 0.0; ctr[1] = 0.0; ctr[2] = -1.0;
    eye[0] = 1.3; eye[1] = 0.7; eye[2] = 0.5;
    stab_camera(eye, ctr, UPY, 0, 20.0, 0.0, 1.0, 0.1, 10.0, v, p);
    stab_cpu_vs_model(name, img, 0, v, p, 5, 5, 1);
    vdi_image_destroy(img);
}

static void case_cameras(void)
{
    vdi_header h;
    vdi_image *img;
    double v[16], p[16];
    static const double inside[3] = { 0.1, -0.05, -4.0 }, back_at[3] = { 0.5, 0.3, -1.0 };
    static const double fwd_at[3] = { 0.0, 0.0, -8.0 }, plane[3] = { 2.0, 0.0, 0.0 };
    static const double behind[3] = { 0.2, 0.1, 3.0 }, away[3] = { 0.0, 0.0, 10.0 };
    persp_header(&h, 8, 40.0, 0.5, 10.0);
    img = stab_block(&h, 0, 8, 0, 8, 2.0, 6.0, 0.3, RGB);
    stab_camera(inside, back_at, UPY, 0, 60.0, 0.0, 1.0, 1e-3, 20.0, v, p);
    stab_cpu_vs_model("camera inside a frustum", img, 0, v, p, 16, 16, 1);
    stab_camera(inside, fwd_at, UPY, 0, 60.0, 0.0, 1.0, 1e-3, 20.0, v, p);
    stab_cpu_vs_model("camera inside a frustum", img, 0, v, p, 16, 16, 1);
    stab_camera(plane, PERSP_CENTRE, UPY, 0, 60.0, 0.0, 1.0, 1e-2, 20.0, v, p);
    stab_cpu_vs_model("camera on eye plane (w = 0)", img, 0, v, p, 16, 16, 1);
    stab_camera(ORIGIN, PERSP_CENTRE, UPY, 0, 60.0, 0.0, 1.0, 1e-2, 20.0, v, p);
    stab_cpu_vs_model("camera at the generating eye", img, 0, v, p, 16, 16, 1);
    stab_camera(behind, PERSP_CENTRE, UPY, 0, 60.0, 0.0, 1.0, 1e-2, 20.0, v, p);
    stab_cpu_vs_model("camera behind, looking on", img, 0, v, p, 16, 16, 1);
    stab_camera(behind, away, UPY, 0, 60.0, 0.0, 1.0, 1e-2, 20.0, v, p);
    stab_cpu_vs_model("camera behind, looking away", img, 0, v, p, 16, 16, 1);
    /* Orthographic new views of a perspective VDI: the new eye is a
     * direction (w = 0 in the generating clip space). */
    stab_camera(plane, PERSP_CENTRE, UPY, 1, 0.0, 3.0, 1.0, 0.1, 20.0, v, p);
    stab_cpu_vs_model("ortho view of perspective VDI", img, 0, v, p, 16, 16, 1);
    stab_camera(behind, PERSP_CENTRE, UPY, 1, 0.0, 3.0, 1.0, 0.1, 20.0, v, p);
    stab_cpu_vs_model("ortho view of perspective VDI", img, 0, v, p, 16, 16, 1);
    vdi_image_destroy(img);
}

/* ---- Ranges and resolution ---------------------------------------------- */

static void case_near_far(void)
{
    static const double ratio[4] = { 1e-6, 1e-3, 0.5, 1.0 - 1e-6 };
    char name[64];
    int i;
    for (i = 0; i < 4; i++) {
        vdi_header h;
        vdi_image *img;
        double n = 10.0 * ratio[i], f = 10.0, v[16], p[16];
        double eye[3] = { 1.0, 0.5, 0.5 };
        snprintf(name, sizeof name, "near/far = %g", ratio[i]);
        persp_header(&h, 8, 40.0, n, f);
        img = stab_block(&h, 0, 8, 0, 8, n + 0.2 * (f - n), n + 0.7 * (f - n), -0.5, RGB);
        quantizer_rows(name, img);
        gen_view(img, name, 0, 1);
        gen_view(img, name, 1, 1);
        stab_camera(eye, PERSP_CENTRE, UPY, 0, 40.0, 0.0, 1.0, 0.1 * n, 2.0 * f, v, p);
        stab_cpu_vs_model(name, img, 1, v, p, 8, 8, 1);
        vdi_image_destroy(img);
    }
    {
        /* near/far > 1 (here 1e6) cannot describe a depth range: refused
         * with a named rule. */
        vdi_header h;
        vdi_image *img = NULL;
        vdi_error err;
        vdi_result r;
        persp_header(&h, 2, 40.0, 0.5, 10.0);
        h.depth_near = 10.0;
        h.depth_far = 1e-5;
        memset(&err, 0, sizeof err);
        r = vdi_image_create(&h, NULL, &img);
        if (r == VDI_OK)
            r = vdi_validate(img, &err);
        stab_check("near/far = 1e6", "create/validate", r != VDI_OK, "refused");
        vdi_image_destroy(img);
    }
}

static void case_scale(void)
{
    /* Powers of two: every operation of camera, raycaster and segmenter is
     * then exact under the scaling, so the images must be identical. */
    static const double sp[2] = { 1.0 / 131072.0, 1024.0 };
    static const char *names[2] = { "scene 1e-4 units (2^-17)", "scene 1e4 units (2^10)" };
    vdi_volume *ref = NULL, *vol = NULL;
    vdi_enc_error err;
    vdi_tf tf;
    vdi_header cam;
    vdi_raycast_output r1, r2;
    int i;
    if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 16, &ref, &err) != VDI_ENC_OK ||
        vdi_tf_preset("phantom", &tf) != VDI_ENC_OK)
        die("phantom");
    orbit_cam(ref, 16, 16, 40.0, 0, &cam);
    raycast(ref, &tf, &cam, 0.02, 0.5, 1, 0, &r1);
    for (i = 0; i < 2; i++) {
        if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 16, &vol, &err) != VDI_ENC_OK)
            die("phantom");
        vol->spacing[0] = vol->spacing[1] = vol->spacing[2] = sp[i];
        orbit_cam(vol, 16, 16, 40.0, 0, &cam);
        raycast(vol, &tf, &cam, 0.02, 0.5, 1, 0, &r2);
        stab_row(names[i], "raycast vs scale 1", max_diff(r1.rgba, r2.rgba, 16 * 16 * 4), 0.0,
                 stab_nonfinite(r2.rgba, 16 * 16 * 4));
        stab_check(names[i], "segmenter vs scale 1", r1.vdi->count == r2.vdi->count,
                   "same supersegments");
        cpu_vs_raycast(names[i], &r2, 64);
        {
            double v[16];
            vdi_camera_rotate(cam.view, cam.up, cam.bounds_min, cam.bounds_max, 50.0, v);
            stab_cpu_vs_model(names[i], r2.vdi, 0, v, cam.proj, 8, 8, 1);
        }
        vdi_raycast_output_free(&r2);
        vdi_volume_destroy(vol);
    }
    vdi_raycast_output_free(&r1);
    vdi_volume_destroy(ref);
}

/* 1e5 samples along one ray (a 2 x 2 x 101 constant volume, step 0.001
 * voxel, ortho along z): the float raycaster against 1 - (1 - alpha)^n. */
static void long_ray(int ftz, float opacity, float *img_out, uint64_t *count_out)
{
    vdi_volume *vol = const_volume(2, 2, 101, 1.0f);
    vdi_tf tf;
    vdi_header cam;
    vdi_raycast_output rc;
    double eye[3] = { 0.0, 0.0, 60.0 }, ctr[3] = { 0.0, 0.0, 0.0 };
    char name[64];
    const_tf(&tf, opacity);
    stab_header(&cam, 1, 1, 1, eye, ctr, 0.0, 0.25, 1.0, 120.0);
    vdi_volume_bounds(vol, cam.bounds_min, cam.bounds_max);
    cam.depth_near = 9.0;
    cam.depth_far = 111.0;
    stab_set_ftz(ftz);
    raycast(vol, &tf, &cam, 0.01, 0.001, 1, 0, &rc);
    stab_set_ftz(0);
    snprintf(name, sizeof name, "1e5 samples, a=%g, FTZ %s", opacity, ftz ? "on" : "off");
    {
        double a = -expm1(0.001 * log1p(-(double)opacity));
        ld af = (float)a, A = -expm1l((ld)rc.samples * log1pl(-af)), m[4];
        double e, bound;
        int c;
        m[3] = A;
        for (c = 0; c < 3; c++)
            m[c] = A * RGB[c];
        e = 0.0;
        for (c = 0; c < 4; c++)
            if (fabs(rc.rgba[c] - (double)m[c]) > e)
                e = fabs(rc.rgba[c] - (double)m[c]);
        /* README "raycaster": 1.5 uf per sample, at most 1 / alpha samples
         * weigh in (the error of step k decays as (1 - alpha)^(n - k)). */
        bound = 1.5 * STAB_UF * fmin((double)rc.samples, af > 0 ? 1.0 / (double)af : 1e300) +
                2.0 * STAB_UF;
        stab_row(name, "raycast vs model", e, bound, stab_nonfinite(rc.rgba, 4));
        if (!(ftz && opacity < 1e-30f))   /* flushed: all empty, skipped */
            stab_check(name, "samples", rc.samples >= 99000, "about 1e5 samples");
    }
    if (rc.vdi->count > 0) {
        stab_set_ftz(ftz);
        cpu_vs_raycast(name, &rc, (uint32_t)rc.samples);
        gen_view(rc.vdi, name, 0, 1);
        stab_set_ftz(0);
    }
    memcpy(img_out, rc.rgba, 4 * sizeof *img_out);
    *count_out = rc.vdi->count;
    vdi_raycast_output_free(&rc);
    vdi_volume_destroy(vol);
}

static void case_long_ray(void)
{
    float a[4], b[4];
    uint64_t na, nb;
    long_ray(0, 0.01f, a, &na);
    if (stab_have_ftz()) {
        long_ray(1, 0.01f, b, &nb);
        stab_row("1e5 samples, FTZ on vs off", "raycast", max_diff(a, b, 4), 0.0, 0);
        /* An opacity per sample below FLT_MIN: a denormal that FTZ turns
         * into empty space. The images may differ by n alpha only. */
        long_ray(0, 1e-35f, a, &na);
        long_ray(1, 1e-35f, b, &nb);
        stab_row("denormal alpha, FTZ on vs off", "raycast", max_diff(a, b, 4),
                 1e5 * 1e-35 * 0.001 * 2.0, 0);
    } else {
        printf("| FTZ runs | skipped: not x86-64 SSE3 | | | |\n");
    }
}

static void case_longest_list(void)
{
    const char *name = "longest list (65535)";
    const uint32_t n = 65535;
    vdi_image *img;
    vdi_segment *l = malloc((size_t)(n + 1) * sizeof *l);
    vdi_error err;
    vdi_result r;
    size_t size;
    void *buf = NULL;
    uint32_t k;
    float out0[4], out1[4];
    if (!l)
        die("out of memory");
    /* Contiguous supersegments one depth code thick, alpha 0.02: the
     * transmittance 0.98^k passes through the denormals (k > 35000) and
     * underflows. */
    for (k = 0; k <= n; k++) {
        l[k].front = (float)(1.0 + (double)k / 65535.0);
        l[k].back = (float)(1.0 + (double)(k + 1) / 65535.0);
        l[k].r = (float)(k % 7) / 6.0f;
        l[k].g = 0.5f;
        l[k].b = (float)(k % 3) / 2.0f;
        l[k].a = 0.02f;
    }
    img = stab_one_pixel(l, n, 1.0, 2.0);
    r = vdi_write_size(img, NULL, &size, &err);
    if (r == VDI_OK && (buf = malloc(size)) != NULL)
        r = vdi_write_memory(img, NULL, buf, size, &size, &err);
    stab_check(name, "writer", r == VDI_OK, vdi_result_string(r));
    if (r == VDI_OK) {
        vdi_image *back = NULL;
        vdi_read_options ro;
        memset(&ro, 0, sizeof ro);
        r = vdi_read_memory(buf, size, &ro, &back, &err);
        if (r == VDI_OK)
            r = vdi_validate(back, &err);
        stab_check(name, "reader+validator", r == VDI_OK && back && back->count == n,
                   vdi_result_string(r));
        vdi_image_destroy(back);
        back = NULL;
        ro.limits.max_per_list = n - 1;
        r = vdi_read_memory(buf, size, &ro, &back, &err);
        stab_check(name, "reader, limit 65534", r == VDI_ERR_LIMIT && back == NULL,
                   vdi_result_string(r));
        vdi_image_destroy(back);
    }
    free(buf);
    {
        vdi_cpu_renderer *cr;
        vdi_cpu_options o;
        int ftz;
        memset(&o, 0, sizeof o);
        o.threads = 1;
        for (ftz = 0; ftz <= stab_have_ftz(); ftz++) {
            stab_set_ftz(ftz);
            if (vdi_cpu_create(img, &o, &cr) != VDI_CPU_OK ||
                vdi_cpu_set_view(cr, img->h.view, img->h.proj, 1, 1) != VDI_CPU_OK ||
                vdi_cpu_render(cr, ftz ? out1 : out0, NULL) != VDI_CPU_OK)
                die("cpu");
            vdi_cpu_destroy(cr);
            stab_set_ftz(0);
        }
        gen_view(img, name, 0, 1);
        if (stab_have_ftz())
            stab_row(name, "cpu FTZ on vs off", max_diff(out0, out1, 4), 0.0,
                     stab_nonfinite(out1, 4));
    }
    vdi_image_destroy(img);
    /* One more than the format holds: refused, not truncated. */
    img = stab_one_pixel(l, n + 1, 1.0, 2.0);
    r = vdi_write_size(img, NULL, &size, &err);
    stab_check("list of 65536", "writer", r != VDI_OK, vdi_result_string(r));
    vdi_image_destroy(img);
    free(l);
}

static void case_image_sizes(void)
{
    vdi_volume *vol = NULL;
    vdi_enc_error eerr;
    vdi_tf tf;
    vdi_header cam, h;
    vdi_raycast_output rc;
    vdi_image *img;
    double v[16], p[16];
    if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 16, &vol, &eerr) != VDI_ENC_OK ||
        vdi_tf_preset("phantom", &tf) != VDI_ENC_OK)
        die("phantom");
    orbit_cam(vol, 1, 1, 40.0, 0, &cam);
    raycast(vol, &tf, &cam, 0.02, 0.5, 1, 0, &rc);
    cpu_vs_raycast("image 1x1", &rc, 64);
    vdi_raycast_output_free(&rc);
    vdi_volume_destroy(vol);
    /* 1 x 1 output of an 8 x 8 block. */
    persp_header(&h, 8, 40.0, 0.5, 10.0);
    img = stab_block(&h, 0, 8, 0, 8, 2.0, 6.0, 0.3, RGB);
    {
        double eye[3] = { 0.5, 0.5, 1.0 };
        stab_camera(eye, PERSP_CENTRE, UPY, 0, 30.0, 0.0, 1.0, 0.1, 20.0, v, p);
        stab_cpu_vs_model("image 1x1 (new view)", img, 0, v, p, 1, 1, 1);
    }
    vdi_image_destroy(img);

    /* 4096 x 4096: a dense 64 x 64 patch and a sparse grid; written, read,
     * validated; the patch rendered through a crop camera whose pixel
     * centres are the generating ones. */
    {
        const char *name = "image 4096x4096";
        vdi_header g;
        vdi_image *back = NULL;
        vdi_error err;
        vdi_result r;
        size_t size;
        void *buf = NULL;
        float *out;
        double e = 0.0;
        uint32_t x, y;
        img = stab_big_image(&g);
        r = vdi_write_size(img, NULL, &size, &err);
        if (r == VDI_OK && (buf = malloc(size)) != NULL)
            r = vdi_write_memory(img, NULL, buf, size, &size, &err);
        if (r == VDI_OK)
            r = vdi_read_memory(buf, size, NULL, &back, &err);
        if (r == VDI_OK)
            r = vdi_validate(back, &err);
        stab_check(name, "write/read/validate", r == VDI_OK && back->count == img->count,
                   vdi_result_string(r));
        free(buf);
        vdi_image_destroy(back);
        /* Generating pixel (2016 + i, 2016 + j) is world x in
         * [-32 + i, -31 + i]: an ortho crop of [-32, 32]^2 at 64 x 64. */
        vdi_mat4_ortho(-32.0, 32.0, -32.0, 32.0, 0.5, 4.0, p);
        out = malloc(64 * 64 * 4 * sizeof *out);
        {
            vdi_cpu_renderer *cr;
            vdi_cpu_options o;
            memset(&o, 0, sizeof o);
            o.threads = 1;
            if (!out || vdi_cpu_create(img, &o, &cr) != VDI_CPU_OK ||
                vdi_cpu_set_view(cr, g.view, p, 64, 64) != VDI_CPU_OK ||
                vdi_cpu_render(cr, out, NULL) != VDI_CPU_OK)
                die("cpu 4096");
            vdi_cpu_destroy(cr);
        }
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++) {
                uint64_t q = (uint64_t)(2016 + y) * 4096 + 2016 + x;
                const vdi_segment *s = &img->seg[img->offsets[q]];
                const float *o = out + 4 * (y * 64 + x);
                double want[4];
                int c;
                want[0] = (double)s->a * s->r;
                want[1] = (double)s->a * s->g;
                want[2] = (double)s->a * s->b;
                want[3] = s->a;
                for (c = 0; c < 4; c++)
                    if (!(fabs(o[c] - want[c]) <= e))
                        e = fabs(o[c] - want[c]);
            }
        /* kappa = alpha at l = mu (Eq. 6), l and mu from depths ~1 with
         * relative error 64 u; sensitivity <= tau < 1. */
        stab_row(name, "cpu crop (gen rays)", e, 64.0 * STAB_U * 4.0 + 2.0 * STAB_UF,
                 stab_nonfinite(out, 64 * 64 * 4));
        free(out);
        vdi_image_destroy(img);
    }
}

/* ---- Parameters --------------------------------------------------------- */

static void case_gamma(void)
{
    ray_samples s = samples_new(1000, 1.0, 1e-3);
    uint32_t k, n;
    vdi_segmenter_options o;
    vdi_segmenter *sg = NULL;
    for (k = 0; k < s.n; k++) {
        s.rgba[4 * k] = (float)k / 1000.0f;
        s.rgba[4 * k + 1] = 0.5f;
        s.rgba[4 * k + 2] = 1.0f - (float)k / 1000.0f;
        s.rgba[4 * k + 3] = 0.001f + 0.01f * (float)(k % 10);
    }
    free(run_segmenter("gamma = 0", &s, 0.0, &n));
    stab_check("gamma = 0", "segmenter", n == s.n, "never merges");
    free(run_segmenter("gamma = 1e300", &s, 1e300, &n));
    stab_check("gamma = 1e300", "segmenter", n == 1, "merges all");
    memset(&o, 0, sizeof o);
    o.gamma = INFINITY;
    stab_check("gamma = inf", "segmenter", vdi_segmenter_create(&o, &sg) == VDI_ENC_ERR_ARG,
               "refused");
    o.gamma = NAN;
    stab_check("gamma = NaN", "segmenter", vdi_segmenter_create(&o, &sg) == VDI_ENC_ERR_ARG,
               "refused");
    samples_free(&s);
    {
        vdi_volume *vol = NULL;
        vdi_enc_error err;
        vdi_tf tf;
        vdi_header cam;
        vdi_raycast_output rc;
        if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 16, &vol, &err) != VDI_ENC_OK ||
            vdi_tf_preset("phantom", &tf) != VDI_ENC_OK)
            die("phantom");
        orbit_cam(vol, 16, 16, 40.0, 0, &cam);
        raycast(vol, &tf, &cam, 1e300, 0.5, 1, 0, &rc);
        cpu_vs_raycast("gamma = 1e300", &rc, 64);
        vdi_raycast_output_free(&rc);
        raycast(vol, &tf, &cam, 0.0, 0.5, 1, 0, &rc);
        cpu_vs_raycast("gamma = 0", &rc, 64);
        vdi_raycast_output_free(&rc);
        vdi_volume_destroy(vol);
    }
}

static void case_alternating(void)
{
    ray_samples s = samples_new(1000, 1.0, 1e-3);
    uint32_t k, n;
    vdi_segment *l;
    vdi_image *img;
    double v[16], p[16], c[3] = { 0.0, 0.0, -1.5 };
    for (k = 0; k < s.n; k++) {
        memcpy(&s.rgba[4 * k], RGB, sizeof RGB);
        s.rgba[4 * k + 3] = k % 2 ? 0.0f : 0.3f;
    }
    l = run_segmenter("alternating empty/full", &s, 0.5, &n);
    stab_check("alternating empty/full", "segmenter", n == 500, "empty closes");
    img = stab_one_pixel(l, n, 0.5, 2.5);
    gen_view(img, "alternating empty/full", 0, 1);
    stab_oblique(c, 20.0, 1.0, 8, 8, v, p);
    stab_cpu_vs_model("alternating empty/full", img, 0, v, p, 8, 8, 1);
    vdi_image_destroy(img);
    free(l);
    samples_free(&s);
    {
        /* z-slabs alternating 0 and 1, one voxel each: empty-space
         * skipping must not move or drop a sample. */
        vdi_volume *vol = const_volume(8, 8, 16, 0.0f);
        vdi_tf tf;
        vdi_header cam;
        vdi_raycast_output a, b;
        uint32_t x, y, z;
        for (z = 0; z < 16; z++)
            for (y = 0; y < 8; y++)
                for (x = 0; x < 8; x++)
                    vol->data[(z * 8 + y) * 8 + x] = (float)(z % 2);
        vdi_volume_update_range(vol);
        memset(&tf, 0, sizeof tf);
        tf.data_units = 1;
        tf.count = 2;
        tf.points[0].value = 0.5;
        tf.points[1].value = 1.0;
        tf.points[1].r = 0.9f;
        tf.points[1].g = 0.6f;
        tf.points[1].b = 0.3f;
        tf.points[1].opacity = 0.2f;
        orbit_cam(vol, 16, 16, 40.0, 0, &cam);
        raycast(vol, &tf, &cam, 0.05, 0.5, 1, 0, &a);
        raycast(vol, &tf, &cam, 0.05, 0.5, 1, 1, &b);
        stab_row("alternating slabs", "raycast skip vs no skip",
                 max_diff(a.rgba, b.rgba, 16 * 16 * 4), 0.0, stab_nonfinite(a.rgba, 1024));
        cpu_vs_raycast("alternating slabs", &a, 64);
        vdi_raycast_output_free(&a);
        vdi_raycast_output_free(&b);
        vdi_volume_destroy(vol);
    }
}

static void case_fov(void)
{
    static const double fov[2] = { 1e-4, 179.9 };
    int i;
    char name[64];
    for (i = 0; i < 2; i++) {
        vdi_header h;
        vdi_image *img;
        double v[16], p[16], eye[3] = { 0.5, 0.3, 1.0 };
        /* Near 0 the view is nearly orthographic and the 8 pixels of the
         * block span 1e-4 degree: put the block far enough to be thick. */
        snprintf(name, sizeof name, "fov = %g deg", fov[i]);
        persp_header(&h, 8, fov[i], 0.5, 10.0);
        img = stab_block(&h, 0, 8, 0, 8, 2.0, 6.0, 0.3, RGB);
        gen_view(img, name, 0, 1);
        stab_camera(eye, PERSP_CENTRE, UPY, 0, fov[i], 0.0, 1.0, 0.1, 20.0, v, p);
        stab_cpu_vs_model(name, img, 0, v, p, 8, 8, 1);
        vdi_image_destroy(img);
    }
    {
        vdi_orbit o;
        vdi_header cam;
        double bmin[3] = { -1, -1, -1 }, bmax[3] = { 1, 1, 1 };
        vdi_orbit_defaults(&o);
        o.fov_deg = 0.0;
        stab_check("fov = 0 deg", "camera", vdi_camera_orbit(&o, bmin, bmax, 8, 8, &cam) != VDI_OK,
                   "refused");
        o.fov_deg = 180.0;
        stab_check("fov = 180 deg", "camera",
                   vdi_camera_orbit(&o, bmin, bmax, 8, 8, &cam) != VDI_OK, "refused");
    }
    {
        vdi_volume *vol = NULL;
        vdi_enc_error err;
        vdi_tf tf;
        vdi_header cam;
        vdi_raycast_output rc;
        if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 16, &vol, &err) != VDI_ENC_OK ||
            vdi_tf_preset("phantom", &tf) != VDI_ENC_OK)
            die("phantom");
        for (i = 0; i < 2; i++) {
            snprintf(name, sizeof name, "fov = %g deg (phantom)", i ? 179.0 : 1e-3);
            orbit_cam(vol, 16, 16, i ? 179.0 : 1e-3, 0, &cam);
            raycast(vol, &tf, &cam, 0.02, 0.5, 1, 0, &rc);
            cpu_vs_raycast(name, &rc, 64);
            vdi_raycast_output_free(&rc);
        }
        orbit_cam(vol, 16, 16, 40.0, 1, &cam);
        raycast(vol, &tf, &cam, 0.02, 0.5, 1, 0, &rc);
        cpu_vs_raycast("orthographic (phantom)", &rc, 64);
        {
            double v[16];
            vdi_camera_rotate(cam.view, cam.up, cam.bounds_min, cam.bounds_max, 70.0, v);
            stab_cpu_vs_model("orthographic (phantom)", rc.vdi, 0, v, cam.proj, 8, 8, 1);
        }
        vdi_raycast_output_free(&rc);
        vdi_volume_destroy(vol);
    }
}

int main(void)
{
    printf("| case | stage | error | bound | |\n|---|---|---|---|---|\n");
    case_alpha_tiny();
    case_alpha_one();
    case_volumes();
    case_thin();
    case_grazing();
    case_l_zero();
    case_faces();
    case_cameras();
    case_near_far();
    case_scale();
    case_long_ray();
    case_image_sizes();
    case_longest_list();
    case_gamma();
    case_alternating();
    case_fov();
    stab_half_cases();
    if (stab_failures()) {
        fprintf(stderr, "%d row(s) failed\n", stab_failures());
        return 1;
    }
    return 0;
}
