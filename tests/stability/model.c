/* model.c — the harness and the long-double models of the stability suite
 * (stab.h). The model of the renderers is a brute-force evaluation of
 * paper Alg. 2 / Eq. 6 over every supersegment, independent of the CPU
 * reference's clip-to-bounds, DDA and half-open bookkeeping. */
#include "stab.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vdi_cpu.h"

#if defined(__x86_64__) && defined(__SSE3__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#define STAB_HAVE_FTZ 1
#endif

static int failures;

void stab_row(const char *name, const char *stage, double err, double bound,
              uint64_t nonfinite)
{
    int ok = err <= bound && nonfinite == 0;
    printf("| %-30s | %-22s | %10.3g | %10.3g | %s |\n", name, stage, err, bound,
           ok ? "ok" : "FAIL");
    if (!ok) {
        failures++;
        fprintf(stderr, "FAIL %s / %s: error %.6g, bound %.6g, %llu non-finite\n", name,
                stage, err, bound, (unsigned long long)nonfinite);
    }
}

void stab_check(const char *name, const char *stage, int ok, const char *what)
{
    printf("| %-30s | %-22s | %10s | %10s | %s |\n", name, stage, what, "(check)",
           ok ? "ok" : "FAIL");
    if (!ok) {
        failures++;
        fprintf(stderr, "FAIL %s / %s: %s\n", name, stage, what);
    }
}

int stab_failures(void)
{
    return failures;
}

uint64_t stab_nonfinite(const float *v, uint64_t n)
{
    uint64_t i, bad = 0;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i]))
            bad++;
    return bad;
}

int stab_have_ftz(void)
{
#ifdef STAB_HAVE_FTZ
    return 1;
#else
    return 0;
#endif
}

int stab_set_ftz(int on)
{
#ifdef STAB_HAVE_FTZ
    unsigned m = _mm_getcsr() & ~(unsigned)(_MM_FLUSH_ZERO_ON | _MM_DENORMALS_ZERO_ON);
    if (on)
        m |= _MM_FLUSH_ZERO_ON | _MM_DENORMALS_ZERO_ON;
    _mm_setcsr(m);
    return 1;
#else
    (void)on;
    return 0;
#endif
}

/* ---- long-double linear algebra ----------------------------------------- */

static void ld_mul(const double a[16], const double b[16], ld out[16])
{
    int r, c, k;
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++) {
            ld s = 0.0L;
            for (k = 0; k < 4; k++)
                s += (ld)a[k * 4 + r] * (ld)b[c * 4 + k];
            out[c * 4 + r] = s;
        }
}

/* Gauss-Jordan with partial pivoting, column-major. 0 if singular. */
static int ld_invert(const ld m[16], ld out[16])
{
    ld a[4][8];
    int r, c, k;
    for (r = 0; r < 4; r++)
        for (c = 0; c < 4; c++) {
            a[r][c] = m[c * 4 + r];
            a[r][c + 4] = r == c ? 1.0L : 0.0L;
        }
    for (c = 0; c < 4; c++) {
        int p = c;
        for (r = c + 1; r < 4; r++)
            if (fabsl(a[r][c]) > fabsl(a[p][c]))
                p = r;
        if (a[p][c] == 0.0L)
            return 0;
        if (p != c)
            for (k = 0; k < 8; k++) {
                ld t = a[c][k];
                a[c][k] = a[p][k];
                a[p][k] = t;
            }
        for (k = 7; k >= c; k--)
            a[c][k] /= a[c][c];
        for (r = 0; r < 4; r++)
            if (r != c && a[r][c] != 0.0L) {
                ld f = a[r][c];
                for (k = c; k < 8; k++)
                    a[r][k] -= f * a[c][k];
            }
    }
    for (r = 0; r < 4; r++)
        for (c = 0; c < 4; c++)
            out[c * 4 + r] = a[r][c + 4];
    return 1;
}

static void ld_xform(const ld m[16], ld x, ld y, ld z, ld w, ld out[4])
{
    int r;
    for (r = 0; r < 4; r++)
        out[r] = m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r] * w;
}

int stab_pixel_ray(const double view[16], const double proj[16], uint32_t w,
                   uint32_t h, uint32_t x, uint32_t y, stab_ray *ray)
{
    ld pv[16], inv[16], a[4], b[4], n;
    ld nx = -1.0L + (2.0L * x + 1.0L) / w, ny = 1.0L - (2.0L * y + 1.0L) / h;
    int i;
    ld_mul(proj, view, pv);
    if (!ld_invert(pv, inv))
        return 0;
    ld_xform(inv, nx, ny, -1.0L, 1.0L, a);
    ld_xform(inv, nx, ny, 1.0L, 1.0L, b);
    if (a[3] == 0.0L || b[3] == 0.0L)
        return 0;
    for (i = 0; i < 3; i++) {
        ray->o[i] = a[i] / a[3];
        ray->u[i] = b[i] / b[3] - ray->o[i];
    }
    n = sqrtl(ray->u[0] * ray->u[0] + ray->u[1] * ray->u[1] + ray->u[2] * ray->u[2]);
    if (!(n > 0.0L))
        return 0;
    for (i = 0; i < 3; i++)
        ray->u[i] /= n;
    ray->tmax = n;
    return 1;
}

ld stab_cos_theta(const vdi_header *h, uint32_t x, uint32_t y)
{
    stab_ray r;
    ld v[16], e;
    int i;
    if (h->projection == VDI_ORTHOGRAPHIC)
        return 1.0L;
    if (!stab_pixel_ray(h->view, h->proj, h->width, h->height, x, y, &r))
        return 0.0L;
    for (i = 0; i < 16; i++)
        v[i] = h->view[i];
    e = v[2] * r.u[0] + v[6] * r.u[1] + v[10] * r.u[2];
    return fabsl(e);
}

/* ---- the brute-force model of Alg. 2 ------------------------------------ */

/* A face a + b t >= 0 with the magnitudes of the terms of a and b (for the
 * forward error bound of the same root computed in double). */
typedef struct face {
    ld a, b, sa, sb;
} face;

typedef struct ivl {
    ld lo, hi, dlo, dhi;   /* interval and the error bounds of its ends */
    int empty;
} ivl;

/* The root of face f in double carries |dt| <= 32 u (sa + t sb) / |b|:
 * a and b are sums of at most eight products, each rounded once in double,
 * and the ray itself (origin, direction) carries a relative error of a few
 * u from the unprojection. */
static void clip_face(const face *f, int open, ivl *v)
{
    if (f->b > 0.0L) {
        ld t = -f->a / f->b;
        if (t > v->lo) {
            v->lo = t;
            v->dlo = 32.0L * STAB_U * (f->sa + fabsl(t) * f->sb) / f->b;
        }
    } else if (f->b < 0.0L) {
        ld t = -f->a / f->b;
        if (t < v->hi) {
            v->hi = t;
            v->dhi = 32.0L * STAB_U * (f->sa + fabsl(t) * f->sb) / -f->b;
        }
    } else if (open ? !(f->a > 0.0L) : !(f->a >= 0.0L)) {
        v->empty = 1;
    }
}

/* A pixel face of the clip matrix M: row_r - k row_w >= 0 (sign +1) or
 * k row_w - row_r >= 0 (sign -1), r = 0 (x) or 1 (y), on the ray. */
static void clip_row_face(const ld M[16], int row, ld k, int sign, const stab_ray *r,
                          face *f)
{
    int i;
    ld a = 0.0L, b = 0.0L, sa = 0.0L, sb = 0.0L;
    for (i = 0; i < 4; i++) {
        ld m = (ld)sign * (M[i * 4 + row] - k * M[i * 4 + 3]);
        ld mag = fabsl(M[i * 4 + row]) + fabsl(k) * fabsl(M[i * 4 + 3]);
        ld oi = i < 3 ? r->o[i] : 1.0L, ui = i < 3 ? r->u[i] : 0.0L;
        a += m * oi;
        b += m * ui;
        sa += mag * fabsl(oi);
        sb += mag * fabsl(ui);
    }
    f->a = a;
    f->b = b;
    f->sa = sa;
    f->sb = sb;
}

typedef struct piece {
    ld t, l, kappa, dkdl, sens_mu;
    float c[3];
} piece;

static int piece_cmp(const void *pa, const void *pb)
{
    const piece *a = pa, *b = pb;
    if (a->t < b->t) return -1;
    if (a->t > b->t) return 1;
    if (a->l < b->l) return -1;   /* a thin surface on the plane first */
    if (a->l > b->l) return 1;
    return 0;
}

static ld kappa_ld(ld alpha, ld l, ld mu)
{
    if (!(alpha > 0.0L))
        return 0.0L;
    if (!(mu > 0.0L))
        return alpha < 1.0L ? alpha : 1.0L;
    if (!(l > 0.0L))
        return 0.0L;
    if (alpha >= 1.0L)
        return 1.0L;
    return -expm1l((l / mu) * log1pl(-alpha));
}

static long owner(ld c, ld w, uint32_t size, int flip)
{
    ld f = flip ? (1.0L - c / w) * 0.5L * size : (c / w + 1.0L) * 0.5L * size;
    long k = (long)floorl(f);
    if (k < 0) k = 0;
    if (k > (long)size - 1) k = (long)size - 1;
    return k;
}

void stab_model_ray(const vdi_image *img, int quantized, const stab_ray *ray,
                    ld rgba[4], double *bound)
{
    stab_model_ray_n(img, quantized, ray, rgba, bound, NULL);
}

void stab_model_ray_n(const vdi_image *img, int quantized, const stab_ray *ray,
                      ld rgba[4], double *bound, double *sum_t)
{
    const vdi_header *h = &img->h;
    ld M[16], V[16], d0 = 0.0L, dd = 0.0L, sd0 = 0.0L, sdd = 0.0L, T = 1.0L, err = 0.0L;
    ld C[3] = { 0.0L, 0.0L, 0.0L }, st = 0.0L;
    uint64_t npix = (uint64_t)h->width * h->height, p, i, n = 0, cap = 64;
    piece *pc = malloc(cap * sizeof *pc);
    int k;
    if (!pc) {
        fprintf(stderr, "model: out of memory\n");
        exit(1);
    }
    ld_mul(h->proj, h->view, M);
    for (k = 0; k < 16; k++)
        V[k] = h->view[k];
    for (k = 0; k < 4; k++) {
        ld oi = k < 3 ? ray->o[k] : 1.0L, ui = k < 3 ? ray->u[k] : 0.0L;
        d0 -= V[k * 4 + 2] * oi;
        dd -= V[k * 4 + 2] * ui;
        sd0 += fabsl(V[k * 4 + 2] * oi);
        sdd += fabsl(V[k * 4 + 2] * ui);
    }
    for (p = 0; p < npix; p++) {
        uint32_t x = (uint32_t)(p % h->width), y = (uint32_t)(p / h->width);
        ld X0 = -1.0L + 2.0L * x / h->width, X1 = -1.0L + 2.0L * (x + 1) / h->width;
        ld Yt = 1.0L - 2.0L * y / h->height, Yb = 1.0L - 2.0L * (y + 1) / h->height;
        face fx0, fx1, fy0, fy1;
        ld cth = -1.0L;
        if (img->offsets[p + 1] == img->offsets[p])
            continue;
        clip_row_face(M, 0, X0, 1, ray, &fx0);
        clip_row_face(M, 0, X1, -1, ray, &fx1);
        clip_row_face(M, 1, Yb, 1, ray, &fy0);
        clip_row_face(M, 1, Yt, -1, ray, &fy1);
        for (i = img->offsets[p]; i < img->offsets[p + 1]; i++) {
            ld front, back, alpha, mu;
            float c[3];
            ivl v;
            face ff, fb;
            if (quantized) {
                const vdi_qsegment *q = &img->qseg[i];
                front = vdi_depth_decode(h, q->front);
                back = vdi_depth_decode(h, q->back);
                c[0] = vdi_colour_decode(q->r);
                c[1] = vdi_colour_decode(q->g);
                c[2] = vdi_colour_decode(q->b);
                alpha = vdi_alpha_decode(q->a);
            } else {
                const vdi_segment *s = &img->seg[i];
                front = s->front;
                back = s->back;
                c[0] = s->r;
                c[1] = s->g;
                c[2] = s->b;
                alpha = s->a;
            }
            if (!(alpha > 0.0L) || !(front <= back))
                continue;
            v.lo = 0.0L;
            v.hi = ray->tmax;
            v.dlo = 0.0L;
            v.dhi = 8.0L * STAB_U * ray->tmax;
            v.empty = 0;
            clip_face(&fx0, 0, &v);
            clip_face(&fx1, 0, &v);
            clip_face(&fy0, 0, &v);
            clip_face(&fy1, 0, &v);
            if (n == cap) {
                piece *np;
                cap *= 2;
                np = realloc(pc, cap * sizeof *pc);
                if (!np) {
                    fprintf(stderr, "model: out of memory\n");
                    exit(1);
                }
                pc = np;
            }
            if (front == back) {
                /* Thin (mu = 0): kappa = alpha where the ray crosses. */
                ld tc, wc, cx, cy;
                if (dd == 0.0L || v.empty)
                    continue;
                tc = (front - d0) / dd;
                if (!(tc >= v.lo && tc <= v.hi))
                    continue;
                wc = M[3] * (ray->o[0] + tc * ray->u[0]) + M[7] * (ray->o[1] + tc * ray->u[1]) +
                     M[11] * (ray->o[2] + tc * ray->u[2]) + M[15];
                cx = M[0] * (ray->o[0] + tc * ray->u[0]) + M[4] * (ray->o[1] + tc * ray->u[1]) +
                     M[8] * (ray->o[2] + tc * ray->u[2]) + M[12];
                cy = M[1] * (ray->o[0] + tc * ray->u[0]) + M[5] * (ray->o[1] + tc * ray->u[1]) +
                     M[9] * (ray->o[2] + tc * ray->u[2]) + M[13];
                if (owner(cx, wc, h->width, 0) != (long)x || owner(cy, wc, h->height, 1) != (long)y)
                    continue;
                pc[n].t = tc;
                pc[n].l = 0.0L;
                pc[n].kappa = alpha < 1.0L ? alpha : 1.0L;
                pc[n].dkdl = 0.0L;
                pc[n].sens_mu = 0.0L;
                memcpy(pc[n].c, c, sizeof c);
                n++;
                continue;
            }
            ff.a = d0 - front;
            ff.b = dd;
            ff.sa = sd0 + fabsl(front);
            ff.sb = sdd;
            fb.a = back - d0;
            fb.b = -dd;
            fb.sa = sd0 + fabsl(back);
            fb.sb = sdd;
            clip_face(&ff, 0, &v);
            clip_face(&fb, 1, &v);
            if (v.empty || !(v.hi > v.lo))
                continue;
            {
                ld tm = 0.5L * (v.lo + v.hi), o3[3], wc, cx, cy;
                for (k = 0; k < 3; k++)
                    o3[k] = ray->o[k] + tm * ray->u[k];
                wc = M[3] * o3[0] + M[7] * o3[1] + M[11] * o3[2] + M[15];
                cx = M[0] * o3[0] + M[4] * o3[1] + M[8] * o3[2] + M[12];
                cy = M[1] * o3[0] + M[5] * o3[1] + M[9] * o3[2] + M[13];
                if (owner(cx, wc, h->width, 0) != (long)x || owner(cy, wc, h->height, 1) != (long)y)
                    continue;
            }
            if (cth < 0.0L)
                cth = stab_cos_theta(h, x, y);
            mu = cth > 0.0L ? (back - front) / cth : 0.0L;
            pc[n].t = v.lo;
            pc[n].l = v.hi - v.lo;
            pc[n].kappa = kappa_ld(alpha, pc[n].l, mu);
            /* d kappa / d l = (1 - kappa) tau / mu, tau = -log(1 - alpha)
             * (Eq. 6); alpha = 1 has kappa = 1 for every l > 0. */
            if (alpha < 1.0L && mu > 0.0L) {
                ld tau = -log1pl(-alpha);
                pc[n].dkdl = (1.0L - pc[n].kappa) * tau / mu * (v.dlo + v.dhi);
                pc[n].sens_mu = (1.0L - pc[n].kappa) * tau * (pc[n].l / mu) * 16.0L * STAB_U;
            } else {
                pc[n].dkdl = 0.0L;
                pc[n].sens_mu = 0.0L;
            }
            memcpy(pc[n].c, c, sizeof c);
            n++;
        }
    }
    qsort(pc, (size_t)n, sizeof *pc, piece_cmp);
    for (i = 0; i < n; i++) {
        ld kp = pc[i].kappa;
        for (k = 0; k < 3; k++)
            C[k] += T * kp * pc[i].c[k];
        /* first order: an error dk of one kappa moves the output by at most
         * T dk (the rest of the ray is weighted by T(1 - kappa)). */
        err += T * (pc[i].dkdl + pc[i].sens_mu);
        st += T;
        T *= 1.0L - kp;
    }
    rgba[0] = C[0];
    rgba[1] = C[1];
    rgba[2] = C[2];
    rgba[3] = 1.0L - T;
    /* The CPU reference composites n pieces in double (about 3 roundings
     * each, relative to values <= 1) and rounds to float once. */
    *bound = (double)(err + 4.0L * n * STAB_U) + 2.0 * STAB_UF;
    if (sum_t)
        *sum_t = (double)st;
    free(pc);
}

void stab_cpu_vs_model(const char *name, const vdi_image *img, int quantized,
                       const double view[16], const double proj[16], uint32_t w,
                       uint32_t h, int threads)
{
    stab_cpu_vs_model_edge(name, img, quantized, view, proj, w, h, threads, 0);
}

void stab_cpu_vs_model_edge(const char *name, const vdi_image *img, int quantized,
                            const double view[16], const double proj[16], uint32_t w,
                            uint32_t h, int threads, uint32_t either_cols)
{
    vdi_cpu_options opt;
    vdi_cpu_renderer *r = NULL;
    float *out = malloc((size_t)w * h * 4 * sizeof *out);
    double worst = -1.0, werr = 0.0, wbound = 0.0;
    uint32_t x, y;
    int c;
    char stage[64];
    memset(&opt, 0, sizeof opt);
    opt.threads = threads;
    opt.use_quantized = quantized;
    snprintf(stage, sizeof stage, "cpu%s vs model", quantized ? " (codes)" : "");
    if (!out || vdi_cpu_create(img, &opt, &r) != VDI_CPU_OK ||
        vdi_cpu_set_view(r, view, proj, w, h) != VDI_CPU_OK ||
        vdi_cpu_render(r, out, NULL) != VDI_CPU_OK) {
        stab_check(name, stage, 0, "cpu create/set_view/render");
        vdi_cpu_destroy(r);
        free(out);
        return;
    }
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            stab_ray ray;
            ld m[4] = { 0.0L, 0.0L, 0.0L, 0.0L };
            double b = 2.0 * STAB_UF, e = 0.0;
            const float *o = out + 4 * ((size_t)y * w + x);
            if (stab_pixel_ray(view, proj, w, h, x, y, &ray))
                stab_model_ray(img, quantized, &ray, m, &b);
            for (c = 0; c < 4; c++) {
                double d = fabs((double)o[c] - (double)m[c]);
                if (!(d <= e))
                    e = d;   /* NaN propagates as the error */
            }
            if (x < 32 && (either_cols >> x & 1u)) {
                double z = 0.0;
                for (c = 0; c < 4; c++)
                    if (!(fabs((double)o[c]) <= z))
                        z = fabs((double)o[c]);
                if (z < e)
                    e = z;
            }
            if (!(e <= b) && worst <= 1.0)   /* the first bad pixel, for the log */
                fprintf(stderr, "%s: pixel (%u, %u): cpu %.9g %.9g %.9g %.9g, model %.9Lg "
                        "%.9Lg %.9Lg %.9Lg, bound %.3g\n", name, x, y, o[0], o[1], o[2], o[3],
                        m[0], m[1], m[2], m[3], b);
            if (!(e / b <= worst)) {
                worst = e / b;
                werr = e;
                wbound = b;
            }
        }
    stab_row(name, stage, werr, wbound, stab_nonfinite(out, (uint64_t)w * h * 4));
    vdi_cpu_destroy(r);
    free(out);
}

/* ---- scenes ------------------------------------------------------------- */

void stab_camera(const double eye[3], const double centre[3], const double up[3],
                 int ortho, double fov_deg, double half, double aspect, double znear,
                 double zfar, double view[16], double proj[16])
{
    vdi_mat4_lookat(eye, centre, up, view);
    if (ortho)
        vdi_mat4_ortho(-half * aspect, half * aspect, -half, half, znear, zfar, proj);
    else
        vdi_mat4_perspective(fov_deg, aspect, znear, zfar, proj);
}

void stab_header(vdi_header *h, uint32_t w, uint32_t hgt, int ortho, const double eye[3],
                 const double centre[3], double fov_deg, double half, double znear,
                 double zfar)
{
    static const double up[3] = { 0.0, 1.0, 0.0 };
    int i;
    memset(h, 0, sizeof *h);
    h->width = w;
    h->height = hgt;
    h->projection = ortho ? VDI_ORTHOGRAPHIC : VDI_PERSPECTIVE;
    stab_camera(eye, centre, up, ortho, fov_deg, half, (double)w / hgt, znear, zfar,
                h->view, h->proj);
    for (i = 0; i < 3; i++) {
        h->bounds_min[i] = centre[i] - 1.0;
        h->bounds_max[i] = centre[i] + 1.0;
        h->up[i] = up[i];
    }
    h->depth_near = znear;
    h->depth_far = zfar;
    if (vdi_header_resolve(h) != VDI_OK) {
        fprintf(stderr, "stab_header: bad header\n");
        exit(1);
    }
}

vdi_image *stab_block(const vdi_header *h, uint32_t x0, uint32_t x1, uint32_t y0,
                      uint32_t y1, double front, double back, double sigma,
                      const float rgb[3])
{
    vdi_image *img = NULL;
    uint64_t npix = (uint64_t)h->width * h->height, p, k = 0;
    if (vdi_image_create(h, NULL, &img) != VDI_OK ||
        vdi_image_alloc(img, (uint64_t)(x1 - x0) * (y1 - y0), 1, 0) != VDI_OK) {
        fprintf(stderr, "stab_block: out of memory\n");
        exit(1);
    }
    for (p = 0; p < npix; p++) {
        uint32_t x = (uint32_t)(p % h->width), y = (uint32_t)(p / h->width);
        img->offsets[p] = k;
        if (x >= x0 && x < x1 && y >= y0 && y < y1) {
            vdi_segment *s = &img->seg[k++];
            s->front = (float)front;
            s->back = (float)back;
            s->r = rgb[0];
            s->g = rgb[1];
            s->b = rgb[2];
            if (sigma < 0.0) {
                s->a = (float)-sigma;
            } else {
                ld mu = ((ld)s->back - (ld)s->front) / stab_cos_theta(h, x, y);
                s->a = (float)-expm1l(-(ld)sigma * mu);
            }
        }
    }
    img->offsets[npix] = k;
    return img;
}

vdi_image *stab_one_pixel(const vdi_segment *l, uint32_t n, double znear, double zfar)
{
    static const double origin[3] = { 0.0, 0.0, 0.0 }, ahead[3] = { 0.0, 0.0, -1.0 };
    vdi_header h;
    vdi_image *img = NULL;
    stab_header(&h, 1, 1, 1, origin, ahead, 0.0, 0.5, znear, zfar);
    if (vdi_image_create(&h, NULL, &img) != VDI_OK || vdi_image_alloc(img, n, 1, 0) != VDI_OK) {
        fprintf(stderr, "stab_one_pixel: out of memory\n");
        exit(1);
    }
    memcpy(img->seg, l, (size_t)n * sizeof *l);
    img->offsets[0] = 0;
    img->offsets[1] = n;
    return img;
}

void stab_oblique(const double c[3], double th_deg, double half, uint32_t w, uint32_t h,
                  double view[16], double proj[16])
{
    static const double up[3] = { 0.0, 1.0, 0.0 };
    double th = th_deg * 3.14159265358979323846 / 180.0, eye[3];
    eye[0] = c[0] + 10.0 * sin(th);
    eye[1] = c[1];
    eye[2] = c[2] + 10.0 * cos(th);
    stab_camera(eye, c, up, 1, 0.0, half, (double)w / h, 0.01, 40.0, view, proj);
}

/* 4096 x 4096, orthographic, eye at the origin looking down -z: a dense
 * 64 x 64 patch at the centre and a sparse grid every 64 pixels, with
 * deterministic colours and lengths. Exits the test on allocation failure. */
vdi_image *stab_big_image(vdi_header *g)
{
    const uint64_t npix = 4096ull * 4096ull;
    const double origin[3] = { 0.0, 0.0, 0.0 }, ahead[3] = { 0.0, 0.0, -1.0 };
    uint64_t pix, k = 0, cnt = 0;
    uint32_t x, y;
    vdi_image *img = NULL;
    stab_header(g, 4096, 4096, 1, origin, ahead, 0.0, 2048.0, 0.5, 4.0);
    for (pix = 0; pix < npix; pix++) {
        x = (uint32_t)(pix % 4096);
        y = (uint32_t)(pix / 4096);
        if ((x >= 2016 && x < 2080 && y >= 2016 && y < 2080) || (x % 64 == 0 && y % 64 == 0))
            cnt++;
    }
    if (vdi_image_create(g, NULL, &img) != VDI_OK || vdi_image_alloc(img, cnt, 1, 0) != VDI_OK) {
        fprintf(stderr, "model: out of memory (4096)\n");
        exit(1);
    }
    for (pix = 0; pix < npix; pix++) {
        x = (uint32_t)(pix % 4096);
        y = (uint32_t)(pix / 4096);
        img->offsets[pix] = k;
        if ((x >= 2016 && x < 2080 && y >= 2016 && y < 2080) || (x % 64 == 0 && y % 64 == 0)) {
            vdi_segment *s = &img->seg[k++];
            s->front = 1.0f + (float)(x % 5) * 0.25f;
            s->back = s->front + 0.5f + (float)(y % 3) * 0.25f;
            s->r = (float)(x % 255) / 255.0f;
            s->g = (float)(y % 255) / 255.0f;
            s->b = 0.5f;
            s->a = 0.25f + 0.5f * (float)((x + y) % 3) / 2.0f;
        }
    }
    img->offsets[npix] = k;
    return img;
}
