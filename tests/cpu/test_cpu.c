/* test_cpu.c — the exactness properties of the CPU reference renderer on
 * synthetic VDIs built here (no encoder needed):
 *   1. at the generating view each pixel is its own list composited with
 *      kappa = alpha (Eq. 6 with l = mu), and the list order is not used;
 *   2. a VDI whose supersegments are split at random depths (same optical
 *      depth per length) renders the same image at many views;
 *   3. a "block" of constant extinction sigma (two contiguous supersegments
 *      per pixel, alpha chosen from sigma and the pixel's mu) renders, at any
 *      camera, exactly 1 - exp(-sigma L) with L the length of the view ray
 *      inside the generating frustum, computed here independently: cameras
 *      behind the generating camera, at its eye, inside the volume,
 *      orthographic, grazing, and with rays lying exactly in pixel-face,
 *      edge, corner and depth planes. A hole or a double count shows as an
 *      error of order alpha;
 *   4. no NaN anywhere, quantized rendering, threads, argument errors. */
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

static void camera(double az, double el, double dist, int ortho, uint32_t w,
                   uint32_t h, vdi_header *cam)
{
    vdi_orbit o;
    vdi_orbit_defaults(&o);
    o.azimuth_deg = az;
    o.elevation_deg = el;
    o.distance = dist;
    o.ortho = ortho;
    memset(cam, 0, sizeof *cam);
    cam->width = w;
    cam->height = h;
    if (vdi_camera_orbit(&o, BMIN, BMAX, w, h, cam) != VDI_OK) {
        fprintf(stderr, "camera failed\n");
        exit(1);
    }
}

/* Renders img at (view, proj, w, h). */
static float *render(const vdi_image *img, const double view[16], const double proj[16],
                     uint32_t w, uint32_t h, int quant, int threads, vdi_cpu_stats *st)
{
    vdi_cpu_options opt;
    vdi_cpu_renderer *r;
    float *out = malloc((size_t)w * h * 4 * sizeof *out);
    memset(&opt, 0, sizeof opt);
    opt.use_quantized = quant;
    opt.threads = threads;
    if (!out || vdi_cpu_create(img, &opt, &r) != VDI_CPU_OK) {
        fprintf(stderr, "create failed\n");
        exit(1);
    }
    if (vdi_cpu_set_view(r, view, proj, w, h) != VDI_CPU_OK ||
        vdi_cpu_render(r, out, st) != VDI_CPU_OK) {
        fprintf(stderr, "render failed\n");
        exit(1);
    }
    vdi_cpu_destroy(r);
    return out;
}

static int all_finite(const float *p, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(p[i]) || p[i] < 0.0f || p[i] > 1.0f + 1e-6f)
            return 0;
    return 1;
}

/* Random lists: gaps, contiguous runs, thin (front == back) surfaces,
 * alphas from 1e-6 to 1, in the camera's depth range. */
static vdi_image *random_vdi(const vdi_header *cam)
{
    vdi_image *img;
    uint64_t p, n = (uint64_t)cam->width * cam->height, k = 0, cap = n * 8;
    vdi_segment *tmp = malloc(cap * sizeof *tmp);
    uint64_t *off = malloc((n + 1) * sizeof *off);
    double span = cam->depth_far - cam->depth_near;
    for (p = 0; p < n; p++) {
        int m = (int)(rnd() * 7.0), j;
        double d = cam->depth_near + rnd() * 0.2 * span;
        off[p] = k;
        if (rnd() < 0.15)
            m = 0;
        for (j = 0; j < m && d < cam->depth_far; j++) {
            vdi_segment s;
            double len = rnd() < 0.1 ? 0.0 : rnd() * 0.15 * span;
            double u = rnd();
            s.front = (float)d;
            s.back = (float)(d + len > cam->depth_far ? cam->depth_far : d + len);
            s.r = (float)rnd();
            s.g = (float)rnd();
            s.b = (float)rnd();
            s.a = (float)(u < 0.1 ? 1.0 : u < 0.2 ? 1e-6 : rnd() * 0.9);
            tmp[k++] = s;
            d = s.back;
            /* A gap; always after a thin surface, as two coincident
             * surfaces of no thickness have no order to render them in. */
            if (rnd() < 0.5 || len == 0.0)
                d += (0.01 + rnd()) * 0.1 * span;
        }
    }
    off[n] = k;
    if (vdi_image_create(cam, NULL, &img) != VDI_OK ||
        vdi_image_alloc(img, k, 1, 0) != VDI_OK) {
        fprintf(stderr, "image failed\n");
        exit(1);
    }
    memcpy(img->offsets, off, (n + 1) * sizeof *off);
    memcpy(img->seg, tmp, k * sizeof *tmp);
    free(tmp);
    free(off);
    return img;
}

/* Every supersegment of positive length cut into two at a random depth,
 * each with the opacity of its share of the optical depth. */
static vdi_image *split_vdi(const vdi_image *src)
{
    vdi_image *img;
    uint64_t p, n = (uint64_t)src->h.width * src->h.height, k = 0, i;
    if (vdi_image_create(&src->h, NULL, &img) != VDI_OK ||
        vdi_image_alloc(img, src->count * 2, 1, 0) != VDI_OK)
        exit(1);
    for (p = 0; p < n; p++) {
        img->offsets[p] = k;
        for (i = src->offsets[p]; i < src->offsets[p + 1]; i++) {
            vdi_segment s = src->seg[i], a = s, b = s;
            float z = (float)(s.front + (0.2 + 0.6 * rnd()) * (s.back - s.front));
            if (!(z > s.front && z < s.back) || s.a >= 1.0f) {
                img->seg[k++] = s;
                continue;
            }
            {
                double f = (double)(z - s.front) / (double)(s.back - s.front);
                double lg = log1p(-(double)s.a);
                a.back = z;
                b.front = z;
                a.a = (float)-expm1(f * lg);
                b.a = (float)-expm1((1.0 - f) * lg);
            }
            img->seg[k++] = a;
            img->seg[k++] = b;
        }
    }
    img->offsets[n] = k;
    img->count = k;
    return img;
}

static double max_diff(const float *a, const float *b, size_t n)
{
    size_t i;
    double m = 0.0;
    for (i = 0; i < n; i++) {
        double d = fabs((double)a[i] - (double)b[i]);
        if (!(d <= m))
            m = d;   /* NaN propagates as a failure */
    }
    return m;
}

/* 1. Generating view: kappa = alpha; and reversed lists give the same. */
static void test_generating_view(void)
{
    vdi_header cam;
    vdi_image *img, *rev;
    float *out, *out2;
    uint32_t p, n;
    double worst = 0.0;
    camera(30, 20, 2.5, 0, 40, 30, &cam);
    img = random_vdi(&cam);
    n = cam.width * cam.height;
    out = render(img, cam.view, cam.proj, cam.width, cam.height, 0, 0, NULL);
    for (p = 0; p < n; p++) {
        double C[3] = { 0, 0, 0 }, T = 1.0;
        uint64_t i;
        for (i = img->offsets[p]; i < img->offsets[p + 1]; i++) {
            const vdi_segment *s = &img->seg[i];
            C[0] += T * s->a * s->r;
            C[1] += T * s->a * s->g;
            C[2] += T * s->a * s->b;
            T *= 1.0 - s->a;
        }
        worst = fmax(worst, fabs(out[4 * p] - C[0]));
        worst = fmax(worst, fabs(out[4 * p + 1] - C[1]));
        worst = fmax(worst, fabs(out[4 * p + 2] - C[2]));
        worst = fmax(worst, fabs(out[4 * p + 3] - (1.0 - T)));
    }
    CHECK(worst < 1e-6, "generating view: max error %g", worst);
    printf("generating view vs list composite: max error %.3g\n", worst);

    /* The renderer sorts by itself: reversed lists render bit for bit alike. */
    CHECK(vdi_image_clone(img, &rev) == VDI_OK, "clone");
    for (p = 0; p < n; p++) {
        uint64_t a = rev->offsets[p], b = rev->offsets[p + 1];
        while (b > a + 1) {
            vdi_segment t = rev->seg[a];
            rev->seg[a] = rev->seg[b - 1];
            rev->seg[b - 1] = t;
            a++;
            b--;
        }
    }
    {
        vdi_header v;
        camera(70, -10, 2.2, 0, 37, 29, &v);
        free(out);
        out = render(img, v.view, v.proj, 37, 29, 0, 3, NULL);
        out2 = render(rev, v.view, v.proj, 37, 29, 0, 1, NULL);
        CHECK(memcmp(out, out2, (size_t)37 * 29 * 4 * sizeof *out) == 0,
              "reversed lists / thread count change the image");
        free(out2);
    }
    free(out);
    vdi_image_destroy(rev);
    vdi_image_destroy(img);
}

/* 2. Split invariance at many views. */
static void test_split(void)
{
    static const struct { double az, el, dist; int ortho; uint32_t w, h; } views[] = {
        { 30, 20, 2.5, 0, 40, 30 },  { 40, 20, 2.5, 0, 41, 33 }, { 75, 35, 2.5, 0, 32, 32 },
        { 120, -30, 3.0, 0, 45, 28 }, { 210, 20, 2.5, 0, 40, 30 }, { 300, 80, 1.8, 0, 30, 40 },
        { 30, 20, 0.4, 0, 40, 30 },  { 10, 5, 2.5, 1, 36, 30 },   { 95, 0, 2.5, 1, 30, 30 },
    };
    static const int gen_ortho[2] = { 0, 1 };
    size_t v;
    int g;
    double worst = 0.0;
    for (g = 0; g < 2; g++) {
        vdi_header cam;
        vdi_image *img, *spl;
        camera(30, 20, 2.5, gen_ortho[g], 40, 30, &cam);
        img = random_vdi(&cam);
        spl = split_vdi(img);
        CHECK(spl->count > img->count, "split made more supersegments");
        for (v = 0; v < sizeof views / sizeof views[0]; v++) {
            vdi_header nv;
            float *a, *b;
            size_t n = (size_t)views[v].w * views[v].h * 4;
            double d;
            camera(views[v].az, views[v].el, views[v].dist, views[v].ortho, views[v].w,
                   views[v].h, &nv);
            a = render(img, nv.view, nv.proj, views[v].w, views[v].h, 0, 0, NULL);
            b = render(spl, nv.view, nv.proj, views[v].w, views[v].h, 0, 0, NULL);
            d = max_diff(a, b, n);
            CHECK(all_finite(a, n) && all_finite(b, n), "split: NaN or out of range");
            CHECK(d < 5e-7, "split: gen %s view %zu max diff %g",
                  gen_ortho[g] ? "ortho" : "persp", v, d);
            if (d > worst)
                worst = d;
            free(a);
            free(b);
        }
        vdi_image_destroy(spl);
        vdi_image_destroy(img);
    }
    printf("split invariance: max diff %.3g over %zu views x 2 generating cameras\n", worst,
           sizeof views / sizeof views[0]);
}

/* ---- 3. the constant-extinction block ------------------------------------ */

typedef struct block {
    vdi_header cam;
    vdi_image *img;
    double f, z, b;   /* front, split depth, back of every list */
    double sigma;
    float c[3];
} block;

/* 1 / cos theta of the generating pixel-centre ray, from the projection
 * itself (independent of the renderer's unprojection). */
static double block_inv_cos(const vdi_header *cam, uint32_t x, uint32_t y)
{
    double nx = -1.0 + (2.0 * x + 1.0) / cam->width;
    double ny = 1.0 - (2.0 * y + 1.0) / cam->height;
    double ax, ay;
    if (cam->projection == VDI_ORTHOGRAPHIC)
        return 1.0;
    ax = nx / cam->proj[0];
    ay = ny / cam->proj[5];
    return sqrt(1.0 + ax * ax + ay * ay);
}

/* Two contiguous supersegments [f, z), [z, b) per pixel of cam. */
static void make_block_cam(const vdi_header *cam, double f, double z, double b, block *bk)
{
    uint32_t x, y, n;
    uint64_t k = 0;
    bk->cam = *cam;
    n = bk->cam.width * bk->cam.height;
    bk->f = (float)f;
    bk->z = (float)z;
    bk->b = (float)b;
    bk->sigma = 0.6;
    bk->c[0] = 0.9f; bk->c[1] = 0.5f; bk->c[2] = 0.25f;
    if (vdi_image_create(&bk->cam, NULL, &bk->img) != VDI_OK ||
        vdi_image_alloc(bk->img, (uint64_t)n * 2, 1, 0) != VDI_OK)
        exit(1);
    for (y = 0; y < bk->cam.height; y++)
        for (x = 0; x < bk->cam.width; x++) {
            double ic = block_inv_cos(&bk->cam, x, y);
            vdi_segment s;
            bk->img->offsets[y * bk->cam.width + x] = k;
            s.r = bk->c[0]; s.g = bk->c[1]; s.b = bk->c[2];
            s.front = (float)bk->f;
            s.back = (float)bk->z;
            s.a = (float)-expm1(-bk->sigma * (bk->z - bk->f) * ic);
            bk->img->seg[k++] = s;
            s.front = (float)bk->z;
            s.back = (float)bk->b;
            s.a = (float)-expm1(-bk->sigma * (bk->b - bk->z) * ic);
            bk->img->seg[k++] = s;
        }
    bk->img->offsets[n] = k;
}

static void make_block(int ortho, block *bk)
{
    vdi_header cam;
    double span;
    camera(30, 20, 2.5, ortho, 24, 18, &cam);
    span = cam.depth_far - cam.depth_near;
    make_block_cam(&cam, cam.depth_near + 0.1 * span, cam.depth_near + 0.5 * span,
                   cam.depth_far - 0.1 * span, bk);
}

/* a + b t >= 0 on [lo, hi]. */
static void clip(double a, double b, double *lo, double *hi)
{
    if (b > 0)
        *lo = fmax(*lo, -a / b);
    else if (b < 0)
        *hi = fmin(*hi, -a / b);
    else if (a < 0)
        *hi = -1.0;
}

/* Length of the new pixel-centre ray inside the generating frustum between
 * depths f and b, and whether that ray lies within 1e-9 of one of the
 * frustum's outer faces (where the answer depends on rounding). */
static double block_length(const block *bk, const double inv[16], uint32_t x, uint32_t y,
                           uint32_t w, uint32_t h, int *ambiguous)
{
    double nx = -1.0 + (2.0 * x + 1.0) / w, ny = 1.0 - (2.0 * y + 1.0) / h;
    double p0[4] = { nx, ny, -1, 1 }, p1[4] = { nx, ny, 1, 1 }, a[4], b[4], A[3], D[3];
    double M[16], c0[4], cd[4], e0[4], ed[4], len, lo, hi, mid, cm[4], em[4];
    double A4[4], D4[4];
    int i;
    vdi_mat4_transform(inv, p0, a);
    vdi_mat4_transform(inv, p1, b);
    for (i = 0; i < 3; i++) {
        A[i] = a[i] / a[3];
        D[i] = b[i] / b[3] - A[i];
    }
    len = sqrt(D[0] * D[0] + D[1] * D[1] + D[2] * D[2]);
    for (i = 0; i < 3; i++) {
        D[i] /= len;
        A4[i] = A[i];
        D4[i] = D[i];
    }
    A4[3] = 1.0;
    D4[3] = 0.0;
    vdi_mat4_mul(bk->cam.proj, bk->cam.view, M);
    vdi_mat4_transform(M, A4, c0);
    vdi_mat4_transform(M, D4, cd);
    vdi_mat4_transform(bk->cam.view, A4, e0);
    vdi_mat4_transform(bk->cam.view, D4, ed);
    lo = 0.0;
    hi = len;
    clip(c0[0] + c0[3], cd[0] + cd[3], &lo, &hi);
    clip(c0[3] - c0[0], cd[3] - cd[0], &lo, &hi);
    clip(c0[1] + c0[3], cd[1] + cd[3], &lo, &hi);
    clip(c0[3] - c0[1], cd[3] - cd[1], &lo, &hi);
    clip(-e0[2] - bk->f, -ed[2], &lo, &hi);
    clip(bk->b + e0[2], ed[2], &lo, &hi);
    /* Ambiguous: the ray runs (nearly) inside an outer face. */
    *ambiguous = 0;
    mid = hi > lo ? 0.5 * (lo + hi) : 0.5 * len;
    for (i = 0; i < 4; i++) {
        cm[i] = c0[i] + mid * cd[i];
        em[i] = e0[i] + mid * ed[i];
    }
    if (fabs(fabs(cm[0]) - cm[3]) < 1e-9 * fabs(cm[3]) + 1e-12 ||
        fabs(fabs(cm[1]) - cm[3]) < 1e-9 * fabs(cm[3]) + 1e-12 ||
        fabs(-em[2] - bk->f) < 1e-9 || fabs(-em[2] - bk->b) < 1e-9)
        *ambiguous = 1;
    return hi > lo ? hi - lo : 0.0;
}

static void check_block_view(const block *bk, const char *name, const double view[16],
                             const double proj[16], uint32_t w, uint32_t h, double *worst,
                             int *covered_out)
{
    double vp[16], inv[16];
    float *out = render(bk->img, view, proj, w, h, 0, 0, NULL);
    uint32_t x, y;
    int bad = 0, covered = 0;
    vdi_mat4_mul(proj, view, vp);
    if (!vdi_mat4_invert(vp, inv))
        exit(1);
    CHECK(all_finite(out, (size_t)w * h * 4), "%s: NaN or out of range", name);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            int amb;
            double L = block_length(bk, inv, x, y, w, h, &amb);
            double ea = -expm1(-bk->sigma * L);
            const float *p = out + 4 * ((size_t)y * w + x);
            double e = fabs(p[3] - ea);
            int c;
            for (c = 0; c < 3; c++)
                e = fmax(e, fabs(p[c] - bk->c[c] * ea));
            if (ea > 0.0)
                covered++;
            if (amb)
                continue;
            if (!(e < 2e-5)) {
                if (bad++ < 3)
                    fprintf(stderr, "%s: pixel %u,%u alpha %.7f want %.7f (L %g)\n", name, x,
                            y, p[3], ea, L);
            }
            if (e > *worst)
                *worst = e;
        }
    CHECK(bad == 0, "%s: %d pixels wrong (holes or double counts)", name, bad);
    if (covered_out)
        *covered_out = covered;
    free(out);
}

/* A camera at eye looking at centre with up, of the generating camera's
 * kind and field of view. */
static void look(const block *bk, const double eye[3], const double centre[3],
                 const double up[3], int ortho, uint32_t w, uint32_t h, double view[16],
                 double proj[16])
{
    vdi_mat4_lookat(eye, centre, up, view);
    if (ortho)
        vdi_mat4_ortho(-1.2 * w / h, 1.2 * w / h, -1.2, 1.2, 0.01, 10.0, proj);
    else
        vdi_mat4_perspective(50.0, (double)w / h, 0.01, 10.0, proj);
    (void)bk;
}

static void to_world(const double view[16], const double e[4], double out[3])
{
    double inv[16], o[4];
    if (!vdi_mat4_invert(view, inv))
        exit(1);
    vdi_mat4_transform(inv, e, o);
    out[0] = o[0]; out[1] = o[1]; out[2] = o[2];
}

static void test_block(int gen_ortho)
{
    block bk;
    double worst = 0.0, view[16], proj[16], eye[3], ctr[3], up[3];
    vdi_header v;
    const char *g = gen_ortho ? "ortho" : "persp";
    char name[96];
    int covered, k;
    make_block(gen_ortho, &bk);

    /* The generating view itself, at 1x and at half resolution (every new
     * ray then lies exactly on a pixel corner line of the generating grid:
     * the x and y face planes at once). */
    snprintf(name, sizeof name, "%s: generating view", g);
    check_block_view(&bk, name, bk.cam.view, bk.cam.proj, 24, 18, &worst, &covered);
    CHECK(covered > 0, "%s: nothing covered", name);
    {
        double p2[16];
        vdi_camera_reaspect(bk.cam.proj, bk.cam.projection, 12, 9, p2);
        snprintf(name, sizeof name, "%s: corner rays", g);
        check_block_view(&bk, name, bk.cam.view, p2, 12, 9, &worst, NULL);
    }
    /* Orbit views, perspective and orthographic, far and inside. */
    for (k = 0; k < 8; k++) {
        static const double az[8] = { 40, 75, 120, 180, 210, 270, 30, 100 };
        static const double el[8] = { 20, -40, 10, 20, 60, 0, 20, 30 };
        static const double di[8] = { 2.5, 3.0, 2.0, 2.5, 2.5, 2.5, 0.3, 0.5 };
        camera(az[k], el[k], di[k], k == 2 || k == 5, 31, 23, &v);
        snprintf(name, sizeof name, "%s: orbit %g/%g/%g%s", g, az[k], el[k], di[k],
                 (k == 2 || k == 5) ? " ortho" : "");
        check_block_view(&bk, name, v.view, v.proj, 31, 23, &worst, NULL);
    }
    /* Behind the generating camera, looking the same way (its eye and the
     * frustum's apex in view), and exactly at its eye. */
    {
        double e1[4] = { 0, 0, 1.5, 1 }, c1[4] = { 0, 0, -3, 1 }, u1[4] = { 0, 1, 0, 0 };
        double e2[4] = { 0, 0, 0, 1 };
        double upw[4], o[3];
        to_world(bk.cam.view, e1, eye);
        to_world(bk.cam.view, c1, ctr);
        to_world(bk.cam.view, u1, upw);
        to_world(bk.cam.view, e2, o);
        up[0] = upw[0] - o[0]; up[1] = upw[1] - o[1]; up[2] = upw[2] - o[2];
        look(&bk, eye, ctr, up, 0, 33, 25, view, proj);
        snprintf(name, sizeof name, "%s: behind the generating camera", g);
        check_block_view(&bk, name, view, proj, 33, 25, &worst, &covered);
        CHECK(covered > 0, "%s: nothing covered", name);
        look(&bk, o, ctr, up, 0, 33, 25, view, proj);
        snprintf(name, sizeof name, "%s: at the generating eye", g);
        check_block_view(&bk, name, view, proj, 33, 25, &worst, NULL);
        /* Looking back at the generating camera through the block. */
        look(&bk, ctr, o, up, 0, 33, 25, view, proj);
        snprintf(name, sizeof name, "%s: facing the generating camera", g);
        check_block_view(&bk, name, view, proj, 33, 25, &worst, NULL);
    }
    /* Grazing: a camera whose centre column of rays (odd width) lies in the
     * plane of an inner pixel line X_k, and one whose centre row lies in the
     * inner depth plane d = z between the two supersegments of every list.
     * Those rays run inside a face for their whole length. */
    /* Line 7 lies inside a block of the coarse DDA, line 8 on its edge. */
    for (k = 7; k <= 8; k++) {
        uint32_t kx = (uint32_t)k;
        double X = -1.0 + 2.0 * kx / bk.cam.width;
        double o4[4] = { 0, 0, 0, 1 }, aw[3], bw[3], ow[3];
        double d0 = 0.5 * (bk.f + bk.b);
        int i;
        if (gen_ortho) {
            /* The plane x_eye = X / P00 (P00 of the ortho projection). */
            double xe = (X - bk.cam.proj[12]) / bk.cam.proj[0];
            double e1[4] = { xe, 0, -d0 + 3.0, 1 }, c1[4] = { xe, 0, -d0, 1 };
            double u1[4] = { xe, 1, -d0, 1 };
            to_world(bk.cam.view, e1, eye);
            to_world(bk.cam.view, c1, ctr);
            to_world(bk.cam.view, u1, up);
            for (i = 0; i < 3; i++)
                up[i] -= ctr[i];
            /* Tilt the view inside the plane: the eye goes up the y axis. */
            {
                double e2[4] = { xe, 1.0, -d0 + 3.0, 1 };
                to_world(bk.cam.view, e2, eye);
            }
        } else {
            /* The plane through the eye spanned by (X/P00, 0, -1) and y. */
            double dir[4] = { X / bk.cam.proj[0], 0, -1, 0 }, yv[4] = { 0, 1, 0, 0 };
            to_world(bk.cam.view, o4, ow);
            to_world(bk.cam.view, dir, aw);
            to_world(bk.cam.view, yv, bw);
            for (i = 0; i < 3; i++) {
                aw[i] -= ow[i];
                bw[i] -= ow[i];
                /* Eye behind the apex on the plane, above the axis. */
                eye[i] = ow[i] - 1.0 * aw[i] + 0.4 * bw[i];
                ctr[i] = ow[i] + d0 * aw[i];
                up[i] = bw[i];
            }
        }
        look(&bk, eye, ctr, up, 0, 31, 23, view, proj);
        snprintf(name, sizeof name, "%s: centre column in pixel face %u", g, kx);
        check_block_view(&bk, name, view, proj, 31, 23, &worst, &covered);
        CHECK(covered > 0, "%s: nothing covered", name);
        look(&bk, eye, ctr, up, 1, 31, 23, view, proj);
        snprintf(name, sizeof name, "%s: ortho, centre column in pixel face %u", g, kx);
        check_block_view(&bk, name, view, proj, 31, 23, &worst, NULL);
    }
    {
        /* Depth plane d = z: eye on it, looking along it across the block.
         * In eye space of the generating camera the plane is z_eye = -z;
         * in perspective, look along a direction in that plane through the
         * axis point. */
        double e1[4] = { -3.0, 0.05, -bk.z, 1 }, c1[4] = { 0, 0.05, -bk.z, 1 };
        double u1[4] = { 0, 1, 0, 0 }, o4[4] = { 0, 0, 0, 1 }, ow[3];
        int i;
        to_world(bk.cam.view, e1, eye);
        to_world(bk.cam.view, c1, ctr);
        to_world(bk.cam.view, u1, up);
        to_world(bk.cam.view, o4, ow);
        for (i = 0; i < 3; i++)
            up[i] -= ow[i];
        look(&bk, eye, ctr, up, 0, 31, 23, view, proj);
        snprintf(name, sizeof name, "%s: centre column in the inner depth plane", g);
        check_block_view(&bk, name, view, proj, 31, 23, &worst, &covered);
        CHECK(covered > 0, "%s: nothing covered", name);
        look(&bk, eye, ctr, up, 1, 31, 23, view, proj);
        snprintf(name, sizeof name, "%s: ortho, centre column in the inner depth plane", g);
        check_block_view(&bk, name, view, proj, 31, 23, &worst, NULL);
    }
    printf("block (%s generating camera): max error %.3g against 1 - exp(-sigma L)\n", g,
           worst);
    vdi_image_destroy(bk.img);
}

/* Rays lying exactly (bit for bit: every matrix here is axis-aligned with
 * dyadic entries) in the inner depth plane d = z and in a pixel face: the
 * half-open faces must count each such ray once. */
static void test_exact_planes(void)
{
    vdi_header cam;
    block bk;
    double view[16], proj[16], worst = 0.0;
    static const double eyes[2][3] = { { -5, 0, -3 }, { 0.25, -5, -3 } };
    static const double ctrs[2][3] = { { 0, 0, -3 }, { 0.25, 0, -3 } };
    static const double up[3] = { 0, 0, 1 };
    static const char *names[2] = { "exact: rows in the depth plane",
                                    "exact: a column in a pixel face" };
    int k;
    memset(&cam, 0, sizeof cam);
    cam.width = cam.height = 8;
    cam.projection = VDI_ORTHOGRAPHIC;
    vdi_mat4_identity(cam.view);
    vdi_mat4_ortho(-1, 1, -1, 1, 1, 9, cam.proj);
    cam.depth_near = 1;
    cam.depth_far = 9;
    cam.bounds_min[0] = cam.bounds_min[1] = -1;
    cam.bounds_min[2] = -9;
    cam.bounds_max[0] = cam.bounds_max[1] = 1;
    cam.bounds_max[2] = -1;
    cam.up[1] = 1;
    make_block_cam(&cam, 2, 3, 4, &bk);
    for (k = 0; k < 2; k++) {
        float *out;
        vdi_mat4_lookat(eyes[k], ctrs[k], up, view);
        vdi_mat4_ortho(-2, 2, -2, 2, 1, 9, proj);
        check_block_view(&bk, names[k], view, proj, 9, 9, &worst, NULL);
        /* The centre pixel's ray runs in the plane for a length of 2. */
        out = render(bk.img, view, proj, 9, 9, 0, 0, NULL);
        CHECK(fabs(out[4 * (4 * 9 + 4) + 3] - -expm1(-2.0 * bk.sigma)) < 1e-6,
              "%s: centre alpha %.7f want %.7f", names[k], out[4 * (4 * 9 + 4) + 3],
              -expm1(-2.0 * bk.sigma));
        free(out);
    }
    printf("exact planes: max error %.3g\n", worst);
    vdi_image_destroy(bk.img);
}

/* Random cameras anywhere (inside, far, tiny near planes, any up, both
 * kinds): never NaN, never outside [0, 1]. */
static void test_random_cameras(void)
{
    vdi_header cam;
    vdi_image *img;
    int k, bad = 0;
    camera(30, 20, 2.5, 0, 24, 20, &cam);
    img = random_vdi(&cam);
    for (k = 0; k < 300; k++) {
        double eye[3], ctr[3], up[3], view[16], proj[16];
        float *out;
        int i, ortho = k % 3 == 0;
        double scale = k % 5 == 0 ? 0.3 : k % 5 == 1 ? 8.0 : 2.5;
        for (i = 0; i < 3; i++) {
            eye[i] = (rnd() * 2 - 1) * scale;
            ctr[i] = (rnd() * 2 - 1) * 0.5;
            up[i] = rnd() * 2 - 1;
        }
        vdi_mat4_lookat(eye, ctr, up, view);
        if (ortho)
            vdi_mat4_ortho(-2, 2, -1.5, 1.5, rnd() - 0.5, 4 + 10 * rnd(), proj);
        else
            vdi_mat4_perspective(1 + 170 * rnd(), 0.5 + rnd(), k % 7 == 0 ? 1e-6 : 0.05,
                                 3 + 20 * rnd(), proj);
        out = render(img, view, proj, 17, 13, 0, 0, NULL);
        if (!all_finite(out, (size_t)17 * 13 * 4))
            bad++;
        free(out);
    }
    CHECK(bad == 0, "random cameras: %d of 300 images with NaN or out of range", bad);
    vdi_image_destroy(img);
}

/* Long lists (40 per pixel): a reversed file renders bit for bit like the
 * sorted one (the renderer sorts by itself, O(n log n)); overlapping lists,
 * which valid files never have, still render finite images and, at the
 * generating view, composite in entry order. */
static void test_long_lists(void)
{
    vdi_header cam;
    vdi_image *a, *b, *c;
    uint32_t p, n, j;
    const uint32_t m = 40;
    double span;
    float *ia, *ib;
    camera(30, 20, 2.5, 0, 6, 5, &cam);
    n = cam.width * cam.height;
    span = cam.depth_far - cam.depth_near;
    if (vdi_image_create(&cam, NULL, &a) != VDI_OK || vdi_image_alloc(a, (uint64_t)n * m, 1, 0))
        exit(1);
    for (p = 0; p < n; p++) {
        a->offsets[p] = (uint64_t)p * m;
        for (j = 0; j < m; j++) {
            vdi_segment *s = &a->seg[p * m + j];
            s->front = (float)(cam.depth_near + span * j / m);
            s->back = (float)(cam.depth_near + span * (j + 1) / m);
            s->r = (float)rnd(); s->g = (float)rnd(); s->b = (float)rnd();
            s->a = (float)(0.05 * rnd());
        }
    }
    a->offsets[n] = (uint64_t)n * m;
    if (vdi_image_clone(a, &b) != VDI_OK || vdi_image_clone(a, &c) != VDI_OK)
        exit(1);
    for (p = 0; p < n; p++)
        for (j = 0; j < m; j++) {
            b->seg[p * m + j] = a->seg[p * m + (m - 1 - j)];
            /* c: every supersegment reaches into the next one. */
            c->seg[p * m + j].back = a->seg[p * m + (j + 1 < m ? j + 1 : j)].back;
        }
    {
        static const double az[3] = { 30, 100, 210 };
        int k;
        for (k = 0; k < 3; k++) {
            vdi_header v;
            float *ic;
            camera(az[k], 20, 2.5, 0, 13, 11, &v);
            ia = render(a, v.view, v.proj, 13, 11, 0, 0, NULL);
            ib = render(b, v.view, v.proj, 13, 11, 0, 0, NULL);
            ic = render(c, v.view, v.proj, 13, 11, 0, 0, NULL);
            CHECK(memcmp(ia, ib, (size_t)13 * 11 * 4 * sizeof *ia) == 0,
                  "long lists: reversed differs at azimuth %g", az[k]);
            CHECK(all_finite(ic, (size_t)13 * 11 * 4), "overlapping lists: NaN");
            free(ia);
            free(ib);
            free(ic);
        }
    }
    /* Generating view of the overlapping lists: > 16 pieces in one pixel,
     * sorted by the general path (merge sort). */
    ia = render(c, cam.view, cam.proj, cam.width, cam.height, 0, 0, NULL);
    ib = render(a, cam.view, cam.proj, cam.width, cam.height, 0, 0, NULL);
    CHECK(all_finite(ia, (size_t)n * 4), "overlapping lists at the generating view: NaN");
    /* Every piece there spans its whole supersegment (l = mu, kappa =
     * alpha) and entries keep the list order: the same image as a. */
    CHECK(max_diff(ia, ib, (size_t)n * 4) < 1e-6, "overlapping lists at the generating "
          "view: %g from the depth-ordered composite", max_diff(ia, ib, (size_t)n * 4));
    free(ia);
    free(ib);
    vdi_image_destroy(a);
    vdi_image_destroy(b);
    vdi_image_destroy(c);
}

/* 4. Quantized rendering, stats, errors. */
static void test_misc(void)
{
    vdi_header cam;
    vdi_image *img;
    vdi_cpu_renderer *r;
    vdi_cpu_options opt;
    vdi_cpu_stats st;
    float *a, *b, px[4];
    size_t n;
    camera(30, 20, 2.5, 0, 20, 16, &cam);
    img = random_vdi(&cam);
    n = (size_t)20 * 16 * 4;
    CHECK(vdi_image_quantize(img) == VDI_OK, "quantize");
    a = render(img, cam.view, cam.proj, 20, 16, 0, 0, &st);
    CHECK(st.pieces > 0 && st.covered_pixels > 0 && st.covered_pixels <= 320, "stats");
    b = render(img, cam.view, cam.proj, 20, 16, 1, 2, NULL);
    CHECK(all_finite(b, n), "quantized: NaN");
    /* Quantization moves opacities by at most half a code step (spec §7). */
    CHECK(max_diff(a, b, n) < 0.05, "quantized far from float: %g", max_diff(a, b, n));
    free(a);
    free(b);

    CHECK(vdi_cpu_create(NULL, NULL, &r) == VDI_CPU_ERR_ARG, "null image");
    memset(&opt, 0, sizeof opt);
    opt.threads = -1;
    CHECK(vdi_cpu_create(img, &opt, &r) == VDI_CPU_ERR_ARG, "bad threads");
    CHECK(vdi_cpu_create(img, NULL, &r) == VDI_CPU_OK, "create");
    CHECK(vdi_cpu_render(r, px, NULL) == VDI_CPU_ERR_ARG, "render before set_view");
    {
        double z[16] = { 0 };
        CHECK(vdi_cpu_set_view(r, z, cam.proj, 4, 4) == VDI_CPU_ERR_ARG, "singular view");
        z[0] = NAN;
        CHECK(vdi_cpu_set_view(r, z, cam.proj, 4, 4) == VDI_CPU_ERR_ARG, "NaN view");
    }
    CHECK(vdi_cpu_set_view(r, cam.view, cam.proj, 1, 1) == VDI_CPU_OK, "1x1");
    CHECK(vdi_cpu_render(r, px, NULL) == VDI_CPU_OK && isfinite(px[3]), "1x1 render");
    vdi_cpu_destroy(r);
    /* Hostile float data is dropped, not trusted. */
    img->seg[0].front = NAN;
    img->seg[1 % img->count].back = -5.0f;
    img->seg[2 % img->count].a = INFINITY;
    a = render(img, cam.view, cam.proj, 20, 16, 0, 0, NULL);
    CHECK(all_finite(a, n), "hostile data: NaN");
    free(a);
    img->offsets[3] = img->count + 10;
    CHECK(vdi_cpu_create(img, NULL, &r) == VDI_CPU_ERR_ARG, "bad offsets");
    vdi_image_destroy(img);
    CHECK(strcmp(vdi_cpu_result_string(VDI_CPU_ERR_THREAD), "unknown result code") != 0, "s");
    CHECK(strcmp(vdi_cpu_result_string((vdi_cpu_result)77), "unknown result code") == 0, "s");
}

int main(void)
{
    test_generating_view();
    test_split();
    test_block(0);
    test_block(1);
    test_exact_planes();
    test_random_cameras();
    test_long_lists();
    test_misc();
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("cpu: all checks passed\n");
    return 0;
}
