/* test_level.c — the coarse level (format/level.c) against the double-
 * precision CPU reference renderer and against hand-computed blocks:
 *   1. the coarse camera: fine pixel edge 2X is coarse edge X (even and odd
 *      sizes), so a coarse frustum is the union of four fine ones;
 *   2. the coarse level drawn by the CPU reference at its camera equals the
 *      2 x 2 box filter of the fine level drawn at the fine camera, up to
 *      the codes' rounding (gamma 0; odd sizes; random lists with gaps,
 *      alpha = 1, alpha = 1e-6, thin surfaces), and stays close at 5 and 10
 *      degrees and after the Eq. 5 re-merge;
 *   3. single blocks by hand: the opacity of each merged range (Eq. 6 on a
 *      part of a supersegment, transmittance-weighted mean), alpha = 1,
 *      alpha -> 0, empty blocks, lists of different lengths, thin surfaces,
 *      the Eq. 5 re-merge of a uniform medium cut at different depths;
 *   4. no NaN, valid output, argument errors. */
#include "vdi.h"
#include "vdi_cpu.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

static const double BMIN[3] = { -1.0, -0.8, -0.6 }, BMAX[3] = { 1.0, 0.8, 0.6 };

static uint32_t rng_state = 2463534242u;
static double rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return (rng_state >> 8) / 16777216.0;
}

static void camera(double az, uint32_t w, uint32_t h, vdi_header *cam)
{
    vdi_orbit o;
    vdi_orbit_defaults(&o);
    o.azimuth_deg = az;
    memset(cam, 0, sizeof *cam);
    cam->width = w;
    cam->height = h;
    if (vdi_camera_orbit(&o, BMIN, BMAX, w, h, cam) != VDI_OK) {
        fprintf(stderr, "camera failed\n");
        exit(1);
    }
}

static float *render(const vdi_image *img, const double view[16], const double proj[16],
                     uint32_t w, uint32_t h)
{
    vdi_cpu_options opt;
    vdi_cpu_renderer *r;
    float *out = malloc((size_t)w * h * 4 * sizeof *out);
    memset(&opt, 0, sizeof opt);
    opt.use_quantized = 1;
    if (!out || vdi_cpu_create(img, &opt, &r) != VDI_CPU_OK ||
        vdi_cpu_set_view(r, view, proj, w, h) != VDI_CPU_OK ||
        vdi_cpu_render(r, out, NULL) != VDI_CPU_OK) {
        fprintf(stderr, "render failed\n");
        exit(1);
    }
    vdi_cpu_destroy(r);
    return out;
}

/* 2 x 2 box filter; pixels outside the fine image count as empty. */
static float *box(const float *in, uint32_t w, uint32_t h)
{
    uint32_t cw = (w + 1) / 2, ch = (h + 1) / 2, x, y, c, k;
    float *out = calloc((size_t)cw * ch * 4, sizeof *out);
    for (y = 0; y < ch; y++)
        for (x = 0; x < cw; x++)
            for (k = 0; k < 4; k++) {
                double s = 0.0;
                for (c = 0; c < 4; c++) {
                    uint32_t fx = 2 * x + (c & 1u), fy = 2 * y + (c >> 1);
                    if (fx < w && fy < h)
                        s += in[((size_t)fy * w + fx) * 4 + k];
                }
                out[((size_t)y * cw + x) * 4 + k] = (float)(0.25 * s);
            }
    return out;
}

static void errors(const float *a, const float *b, size_t n, double *mx, double *rmse)
{
    size_t i;
    double s = 0.0;
    *mx = 0.0;
    for (i = 0; i < n; i++) {
        double d = fabs((double)a[i] - (double)b[i]);
        if (!(d <= *mx))
            *mx = d;   /* NaN propagates as a failure */
        s += d * d;
    }
    *rmse = sqrt(s / (double)n);
}

/* Random lists (as tests/cpu/test_cpu.c): gaps, contiguous runs, thin
 * surfaces, alphas from 1e-6 to 1; neighbours share nothing. */
static vdi_image *random_vdi(const vdi_header *cam)
{
    vdi_image *img;
    uint64_t p, n = (uint64_t)cam->width * cam->height, k = 0;
    vdi_segment *tmp = malloc(n * 8 * sizeof *tmp);
    uint64_t *off = malloc((n + 1) * sizeof *off);
    double span = cam->depth_far - cam->depth_near;
    for (p = 0; p < n; p++) {
        int m = (int)(rnd() * 7.0), j;
        double d = cam->depth_near + (0.3 + rnd() * 0.2) * span;
        off[p] = k;
        if (rnd() < 0.15)
            m = 0;
        for (j = 0; j < m && d < cam->depth_far; j++) {
            vdi_segment s;
            double len = rnd() < 0.1 ? 0.0 : rnd() * 0.05 * span;
            double u = rnd();
            s.front = (float)d;
            s.back = (float)(d + len > cam->depth_far ? cam->depth_far : d + len);
            s.r = (float)rnd();
            s.g = (float)rnd();
            s.b = (float)rnd();
            s.a = (float)(u < 0.1 ? 1.0 : u < 0.2 ? 1e-6 : rnd() * 0.9);
            tmp[k++] = s;
            d = s.back;
            if (rnd() < 0.5 || len == 0.0)
                d += (0.01 + rnd()) * 0.03 * span;
        }
    }
    off[n] = k;
    if (vdi_image_create(cam, NULL, &img) != VDI_OK || vdi_image_alloc(img, k, 1, 0) != VDI_OK) {
        fprintf(stderr, "image failed\n");
        exit(1);
    }
    memcpy(img->offsets, off, (n + 1) * sizeof *off);
    memcpy(img->seg, tmp, k * sizeof *tmp);
    free(tmp);
    free(off);
    if (vdi_image_quantize(img) != VDI_OK || vdi_image_drop_transparent(img, NULL) != VDI_OK)
        exit(1);
    return img;
}

/* A smooth medium: every pixel sees the same two-layer slab, its depths
 * moving slowly across the image (neighbours alike, as in a raycast). */
static vdi_image *smooth_vdi(const vdi_header *cam)
{
    vdi_image *img;
    uint32_t x, y;
    uint64_t k = 0;
    double span = cam->depth_far - cam->depth_near;
    if (vdi_image_create(cam, NULL, &img) != VDI_OK ||
        vdi_image_alloc(img, (uint64_t)cam->width * cam->height * 2, 1, 0) != VDI_OK)
        exit(1);
    for (y = 0; y < cam->height; y++)
        for (x = 0; x < cam->width; x++) {
            double u = (double)x / cam->width, v = (double)y / cam->height;
            double f = cam->depth_near + (0.4 + 0.1 * u) * span, m = f + (0.05 + 0.05 * v) * span;
            vdi_segment a = { (float)f, (float)m, (float)(0.8 * u + 0.1), 0.5f, 0.3f,
                              (float)(0.2 + 0.5 * v) };
            vdi_segment b = { (float)m, (float)(m + 0.1 * span), 0.2f, (float)(0.9 * v), 0.7f,
                              (float)(0.6 - 0.3 * u) };
            img->offsets[(uint64_t)y * cam->width + x] = k;
            img->seg[k++] = a;
            img->seg[k++] = b;
        }
    img->offsets[(uint64_t)cam->width * cam->height] = k;
    if (vdi_image_quantize(img) != VDI_OK)
        exit(1);
    return img;
}

/* gamma 0 here: no merging (VDI_LEVEL_NO_MERGE) */
static vdi_image *level(const vdi_image *fine, double gamma)
{
    vdi_level_options o;
    vdi_image *c = NULL;
    memset(&o, 0, sizeof o);
    o.gamma = gamma == 0.0 ? VDI_LEVEL_NO_MERGE : gamma;
    CHECK(vdi_level_build(fine, &o, &c) == VDI_OK, "build");
    if (!c)
        exit(1);
    CHECK(vdi_validate(c, NULL) == VDI_OK, "coarse level breaks a rule");
    return c;
}

/* 1. Fine edge 2X (NDC -1 + 4X/W) is coarse edge X (-1 + 2X/W'). */
static void test_camera(uint32_t w, uint32_t h)
{
    vdi_header f, c;
    double pv[16], inv[16], cpv[16], worst = 0.0;
    uint32_t X, Y;
    camera(30, w, h, &f);
    CHECK(vdi_level_header(&f, &c) == VDI_OK, "header");
    CHECK(c.width == (w + 1) / 2 && c.height == (h + 1) / 2, "size %ux%u", c.width, c.height);
    vdi_mat4_mul(f.proj, f.view, pv);
    vdi_mat4_invert(pv, inv);
    vdi_mat4_mul(c.proj, c.view, cpv);
    for (Y = 0; Y <= c.height; Y++)
        for (X = 0; X <= c.width; X++) {
            double ndc[4] = { -1.0 + 4.0 * X / w, 1.0 - 4.0 * Y / h, 0.3, 1.0 }, wp[4], q[4];
            vdi_mat4_transform(inv, ndc, wp);
            vdi_mat4_transform(cpv, wp, q);
            worst = fmax(worst, fabs(q[0] / q[3] - (-1.0 + 2.0 * X / c.width)));
            worst = fmax(worst, fabs(q[1] / q[3] - (1.0 - 2.0 * Y / c.height)));
            worst = fmax(worst, fabs(q[2] / q[3] - 0.3));
        }
    CHECK(worst < 1e-12, "%ux%u: coarse edges off by %g", w, h, worst);
    if (!(w & 1u) && !(h & 1u))
        CHECK(memcmp(c.proj, f.proj, sizeof c.proj) == 0, "even size: proj copied");
}

/* 2. Generating view against the box filter; near views. */
static void test_box(const char *name, vdi_image *fine, double gamma, double tol_max,
                     double tol_rmse, double tol_near)
{
    vdi_header ch = fine->h;
    vdi_image *c = level(fine, gamma);
    uint32_t w = fine->h.width, h = fine->h.height;
    double mx, rmse, hmx, hrmse, deg[2] = { 5.0, 10.0 };
    float *ff, *bf, *cf, *hf;
    int i;
    ch = c->h;
    ff = render(fine, fine->h.view, fine->h.proj, w, h);
    bf = box(ff, w, h);
    cf = render(c, ch.view, ch.proj, ch.width, ch.height);
    errors(bf, cf, (size_t)ch.width * ch.height * 4, &mx, &rmse);
    printf("%s gamma %.2f: %llu -> %llu supersegments; generating view vs box filter: "
           "max %.4f rmse %.5f\n",
           name, gamma, (unsigned long long)fine->count, (unsigned long long)c->count, mx, rmse);
    CHECK(mx < tol_max && rmse < tol_rmse, "%s gamma %g: max %g rmse %g", name, gamma, mx, rmse);
    free(ff);
    free(bf);
    free(cf);
    for (i = 0; i < 2; i++) {
        double v[16], cproj[16];
        vdi_camera_rotate(fine->h.view, fine->h.up, fine->h.bounds_min, fine->h.bounds_max,
                          deg[i], v);
        /* the coarse draw at half size of the same new camera */
        memcpy(cproj, ch.proj, sizeof cproj);
        ff = render(fine, v, fine->h.proj, w, h);
        bf = box(ff, w, h);
        cf = render(c, v, cproj, ch.width, ch.height);
        errors(bf, cf, (size_t)ch.width * ch.height * 4, &mx, &rmse);
        /* the fine level sampled at the coarse pixels' rays: what any
         * half-size draw of the new view gives up (set_scale(2) without
         * its upsampling) */
        hf = render(fine, v, cproj, ch.width, ch.height);
        errors(bf, hf, (size_t)ch.width * ch.height * 4, &hmx, &hrmse);
        printf("  at %g degrees: max %.4f rmse %.5f (fine level at half size: max %.4f "
               "rmse %.5f)\n", deg[i], mx, rmse, hmx, hrmse);
        CHECK(rmse < tol_near * hrmse, "%s at %g degrees: rmse %g, fine at half size %g", name,
              deg[i], rmse, hrmse);
        free(ff);
        free(bf);
        free(cf);
        free(hf);
    }
    vdi_image_destroy(c);
}

/* ---- 3. one block by hand ----------------------------------------------- */

/* A 2 x 2 fine image (one coarse pixel) from four lists of code tuples
 * {front, back, grey, alpha code}. */
static vdi_image *block_image(const uint16_t (*const segs[4])[4], const uint32_t n[4])
{
    vdi_header cam;
    vdi_image *img;
    uint64_t k = 0, total = n[0] + n[1] + n[2] + n[3];
    uint32_t p, i;
    camera(30, 2, 2, &cam);
    if (vdi_image_create(&cam, NULL, &img) != VDI_OK || vdi_image_alloc(img, total, 0, 1) != VDI_OK)
        exit(1);
    for (p = 0; p < 4; p++) {
        img->offsets[p] = k;
        for (i = 0; i < n[p]; i++) {
            vdi_qsegment q;
            q.front = segs[p][i][0];
            q.back = segs[p][i][1];
            q.r = q.g = q.b = (uint8_t)segs[p][i][2];
            q.a = (uint8_t)segs[p][i][3];
            img->qseg[k++] = q;
        }
    }
    img->offsets[4] = k;
    return img;
}

/* Composites a list of codes front to back at kappa = alpha (Eq. 4). */
static void composite(const vdi_qsegment *q, uint64_t n, double *c, double *a)
{
    double T = 1.0, C = 0.0;
    uint64_t i;
    for (i = 0; i < n; i++) {
        double al = vdi_alpha_decode(q[i].a);
        C += T * al * vdi_colour_decode(q[i].r);
        T *= 1.0 - al;
    }
    *c = C;
    *a = 1.0 - T;
}

/* The coarse pixel composites to the mean of the four fine ones. */
static void check_mean(const char *name, const vdi_image *f, const vdi_image *c, double tol)
{
    double mc = 0.0, ma = 0.0, cc, ca;
    int p;
    for (p = 0; p < 4; p++) {
        double x, y;
        composite(f->qseg + f->offsets[p], f->offsets[p + 1] - f->offsets[p], &x, &y);
        mc += 0.25 * x;
        ma += 0.25 * y;
    }
    composite(c->qseg, c->count, &cc, &ca);
    CHECK(fabs(cc - mc) < tol && fabs(ca - ma) < tol, "%s: coarse (%g, %g) mean (%g, %g)", name,
          cc, ca, mc, ma);
}

static double part(uint8_t code, double share)
{
    return -expm1(share * log1p(-(double)vdi_alpha_decode(code)));
}

static void test_blocks(void)
{
    /* Opacity over merged ranges: A = [1000, 3000] alpha code 200 grey
     * 255; B = [2000, 5000] code 180 grey 0; gamma 0: [1000, 2000],
     * [2000, 3000], [3000, 5000], each the transmittance-weighted mean of
     * Eq. 6 on the parts (depth is linear in codes, spec §6). */
    {
        static const uint16_t a[][4] = { { 1000, 3000, 255, 200 } },
                              b[][4] = { { 2000, 5000, 0, 180 } };
        const uint16_t (*const s[4])[4] = { a, b, NULL, NULL };
        const uint32_t n[4] = { 1, 1, 0, 0 };
        vdi_image *f = block_image(s, n), *c = level(f, 0.0);
        double a1 = part(200, 0.5), b1 = part(180, 1.0 / 3.0), b2 = part(180, 2.0 / 3.0);
        double al[3], col[3];
        int i;
        al[0] = a1 / 4.0;
        col[0] = 1.0;
        /* [2000, 3000]: T_A = 1 - a1, T_B = 1, two empty rays */
        al[1] = ((1.0 - a1) * a1 + b1) / ((1.0 - a1) + 3.0);
        col[1] = (1.0 - a1) * a1 / ((1.0 - a1) * a1 + b1);
        /* [3000, 5000]: T_A = (1 - a1)^2, T_B = 1 - b1 */
        al[2] = (1.0 - b1) * b2 / ((1.0 - a1) * (1.0 - a1) + (1.0 - b1) + 2.0);
        col[2] = 0.0;
        CHECK(c->count == 3, "merged ranges: %llu supersegments", (unsigned long long)c->count);
        for (i = 0; i < 3 && c->count == 3; i++) {
            static const uint16_t fr[3] = { 1000, 2000, 3000 }, bk[3] = { 2000, 3000, 5000 };
            CHECK(c->qseg[i].front == fr[i] && c->qseg[i].back == bk[i], "range %d", i);
            CHECK(c->qseg[i].a == vdi_alpha_encode(al[i]), "range %d: alpha code %u, want %u (%g)",
                  i, c->qseg[i].a, vdi_alpha_encode(al[i]), al[i]);
            CHECK(c->qseg[i].r == vdi_colour_encode(col[i]), "range %d: colour %u want %g", i,
                  c->qseg[i].r, col[i]);
        }
        check_mean("merged ranges", f, c, 0.01);
        vdi_image_destroy(c);
        vdi_image_destroy(f);
    }
    /* alpha = 1 in front on one ray: that ray sees nothing behind; the
     * others do. Lists of different lengths (3, 1, 0, 2). */
    {
        static const uint16_t a[][4] = { { 100, 900, 200, 255 }, { 900, 1500, 50, 120 },
                                         { 2000, 2100, 10, 90 } },
                              b[][4] = { { 500, 2500, 128, 60 } },
                              d[][4] = { { 0, 50, 255, 255 }, { 3000, 3000, 30, 250 } };
        const uint16_t (*const s[4])[4] = { a, b, NULL, d };
        const uint32_t n[4] = { 3, 1, 0, 2 };
        vdi_image *f = block_image(s, n), *c = level(f, 0.0);
        uint64_t i;
        int finite = 1;
        for (i = 0; i < c->count; i++)
            finite &= c->qseg[i].front <= c->qseg[i].back;
        CHECK(finite, "alpha 1: ranges");
        check_mean("alpha 1, different lengths", f, c, 0.01);
        /* ray a is opaque after [100, 900]: nothing of its [900, 1500]
         * reaches the coarse list, so [900, 1500] is B's colour only */
        for (i = 0; i < c->count; i++)
            if (c->qseg[i].front == 900 && c->qseg[i].back == 1500)
                CHECK(c->qseg[i].r == 128, "behind alpha 1: colour %u", c->qseg[i].r);
        vdi_image_destroy(c);
        vdi_image_destroy(f);
    }
    /* alpha -> 0: code 1 on one ray; a quarter of it encodes to 0 and is
     * left out (transparent from every view); an empty block is empty. */
    {
        static const uint16_t a[][4] = { { 100, 900, 200, 1 } };
        const uint16_t (*const s[4])[4] = { a, NULL, NULL, NULL };
        const uint16_t (*const e[4])[4] = { NULL, NULL, NULL, NULL };
        const uint32_t n[4] = { 1, 0, 0, 0 }, z[4] = { 0, 0, 0, 0 };
        vdi_image *f = block_image(s, n), *c = level(f, 0.0);
        CHECK(c->count == 0, "alpha -> 0: %llu supersegments", (unsigned long long)c->count);
        vdi_image_destroy(c);
        vdi_image_destroy(f);
        f = block_image(e, z);
        c = level(f, 0.05);
        CHECK(c->count == 0 && c->offsets[1] == 0, "empty block");
        vdi_image_destroy(c);
        vdi_image_destroy(f);
    }
    /* Thin surfaces: [400, 400] on one ray inside [200, 800] of another
     * and a thin surface at the same depth on a third: the coarse list is
     * [200, 400], [400, 400], [400, 800]. */
    {
        static const uint16_t a[][4] = { { 200, 800, 100, 150 } },
                              b[][4] = { { 400, 400, 255, 200 } },
                              d[][4] = { { 400, 400, 0, 100 } };
        const uint16_t (*const s[4])[4] = { a, b, d, NULL };
        const uint32_t n[4] = { 1, 1, 1, 0 };
        vdi_image *f = block_image(s, n), *c = level(f, 0.0);
        double a1 = part(150, 1.0 / 3.0), ab = vdi_alpha_decode(200), ad = vdi_alpha_decode(100);
        double want = (ab + ad) / ((1.0 - a1) + 3.0);
        CHECK(c->count == 3 && c->qseg[1].front == 400 && c->qseg[1].back == 400,
              "thin: %llu supersegments", (unsigned long long)c->count);
        if (c->count == 3)
            CHECK(c->qseg[1].a == vdi_alpha_encode(want), "thin: alpha code %u want %u",
                  c->qseg[1].a, vdi_alpha_encode(want));
        check_mean("thin surfaces", f, c, 0.01);
        vdi_image_destroy(c);
        vdi_image_destroy(f);
    }
    /* Eq. 5 again: one uniform medium (grey 128, code 150 per 1000 codes)
     * cut at different depths on the four rays: gamma 0 keeps every
     * range; gamma 0.05 gives back one supersegment over [1000, 3000]. */
    {
        static const uint16_t a[][4] = { { 1000, 1300, 128, 0 }, { 1300, 3000, 128, 0 } },
                              b[][4] = { { 1000, 2100, 128, 0 }, { 2100, 3000, 128, 0 } },
                              d[][4] = { { 1000, 3000, 128, 0 } },
                              e[][4] = { { 1000, 1700, 128, 0 }, { 1700, 3000, 128, 0 } };
        uint16_t (*m[4])[4];
        const uint16_t (*s[4])[4];
        const uint32_t n[4] = { 2, 2, 1, 2 };
        const uint16_t (*src[4])[4] = { a, b, d, e };
        vdi_image *f, *c0, *c1;
        double sigma = -log1p(-(double)vdi_alpha_decode(150)) / 1000.0;
        int p;
        uint32_t i;
        for (p = 0; p < 4; p++) {
            m[p] = malloc(sizeof *m[p] * n[p]);
            for (i = 0; i < n[p]; i++) {
                memcpy(m[p][i], src[p][i], sizeof m[p][i]);
                m[p][i][3] = vdi_alpha_encode(-expm1(-sigma * (m[p][i][1] - m[p][i][0])));
            }
            s[p] = (const uint16_t (*)[4])m[p];
        }
        f = block_image(s, n);
        c0 = level(f, 0.0);
        c1 = level(f, 0.05);
        CHECK(c0->count == 4, "uniform, gamma 0: %llu", (unsigned long long)c0->count);
        CHECK(c1->count == 1 && c1->qseg[0].front == 1000 && c1->qseg[0].back == 3000 &&
                  c1->qseg[0].r == 128,
              "uniform, gamma 0.05: %llu supersegments", (unsigned long long)c1->count);
        if (c1->count == 1)
            CHECK(abs((int)c1->qseg[0].a - (int)vdi_alpha_encode(-expm1(-sigma * 2000.0))) <= 1,
                  "uniform: alpha code %u want %u", c1->qseg[0].a,
                  vdi_alpha_encode(-expm1(-sigma * 2000.0)));
        {
            vdi_image *cd = NULL;
            CHECK(vdi_level_build(f, NULL, &cd) == VDI_OK && cd && cd->count == c1->count &&
                      memcmp(cd->qseg, c1->qseg, sizeof *cd->qseg * (size_t)cd->count) == 0,
                  "the defaults are not gamma 0.05");
            vdi_image_destroy(cd);
        }
        check_mean("uniform gamma 0", f, c0, 0.01);
        check_mean("uniform gamma 0.05", f, c1, 0.01);
        vdi_image_destroy(c0);
        vdi_image_destroy(c1);
        vdi_image_destroy(f);
        for (p = 0; p < 4; p++)
            free(m[p]);
    }
}

static void test_args(void)
{
    vdi_header cam;
    vdi_image *img, *c = (vdi_image *)&cam;
    vdi_level_options o;
    camera(30, 4, 4, &cam);
    CHECK(vdi_image_create(&cam, NULL, &img) == VDI_OK, "create");
    CHECK(vdi_level_build(NULL, NULL, &c) == VDI_ERR_ARG, "NULL image");
    CHECK(vdi_level_build(img, NULL, NULL) == VDI_ERR_ARG, "NULL out");
    memset(&o, 0, sizeof o);
    o.gamma = NAN;
    CHECK(vdi_level_build(img, &o, &c) == VDI_ERR_ARG && c == NULL, "NaN gamma");
    o.gamma = 0.05;
    o.lref = -1.0;
    CHECK(vdi_level_build(img, &o, &c) == VDI_ERR_ARG, "negative lref");
    CHECK(vdi_image_alloc(img, 1, 1, 0) == VDI_OK, "alloc");
    img->offsets[16] = 1;
    CHECK(vdi_level_build(img, NULL, &c) == VDI_ERR_ARG, "float form only");
    vdi_image_destroy(img);
}

int main(void)
{
    vdi_header cam;
    vdi_image *img;
    test_camera(40, 30);
    test_camera(41, 31);
    test_camera(1, 1);
    test_blocks();
    test_args();
    /* Quantization bounds the generating-view error: a colour code is
     * within 1/510, an opacity code within 2.2% of its optical depth (spec
     * §7.2), per coarse supersegment (measured: max 0.0066, rmse 0.0022).
     * At 5 and 10 degrees the reference is the box filter of the fine
     * level's full-size draw; the coarse level must do better than the
     * fine level drawn at the coarse pixels (0.43x on random lists, whose
     * neighbours share nothing; within 1% on a smooth medium). */
    camera(30, 40, 30, &cam);
    img = random_vdi(&cam);
    test_box("random 40x30", img, 0.0, 0.02, 0.005, 0.7);
    vdi_image_destroy(img);
    camera(30, 41, 31, &cam);
    img = random_vdi(&cam);
    test_box("random 41x31", img, 0.0, 0.02, 0.005, 0.7);
    vdi_image_destroy(img);
    camera(30, 64, 48, &cam);
    img = smooth_vdi(&cam);
    test_box("smooth 64x48", img, 0.0, 0.02, 0.005, 1.05);
    test_box("smooth 64x48", img, 0.05, 0.02, 0.005, 1.05);
    vdi_image_destroy(img);
    return failures != 0;
}
