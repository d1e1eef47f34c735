/* cpu.c — the exact reference renderer of VDIs (vdi_cpu.h), in double.
 *
 * Geometry. M = proj * view of the generating camera maps a world point to
 * clip coordinates c. Pixel (x, y) of the W x H generating image covers NDC
 * x in [X_x, X_(x+1)], X_k = -1 + 2k/W, and y in [Y_(y+1), Y_y],
 * Y_k = 1 - 2k/H. A supersegment of that pixel is the set of points with
 * X_x w <= c.x <= X_(x+1) w, Y_(y+1) w <= c.y <= Y_y w and planar eye depth
 * d = -(view X).z in [front, back]: a box in homogeneous clip space. Along a
 * new view ray X(t) = A + t u (u a unit vector, t in world units) c and d
 * are linear in t, so every face is a linear inequality a + b t >= 0 whose
 * root is found without a division by w: the slab test is exact and stays
 * finite at w = 0.
 *
 * Traversal (the acceleration structure). The ray is first clipped to the
 * depth range of all supersegments and to the clip-space rectangle of the
 * non-empty pixels; in perspective this leaves only w = d > 0, where the
 * projected NDC path is a monotonic function of t. The t at which the ray
 * crosses each pixel line X_k (Y_k) is the root of one linear function, the
 * same for both pixels that share the line, so the sorted crossings split
 * the ray into intervals that tile it exactly, with neither gap nor
 * overlap (a 2D DDA through the generating pixel grid, in t). Each interval
 * lies in one pixel, found from its midpoint; only that pixel's list is
 * tested, and only its supersegments whose depth range meets the interval's
 * (a binary search in the list, which the renderer sorts itself). The DDA
 * runs on two levels: blocks of 8 x 8 pixels first, skipping the blocks
 * with nothing in the ray's depth range there, then the pixels of the
 * others; a block line is the pixel line of the same index, computed alike,
 * so the two levels split the ray at the same t.
 * Faces are half-open (front closed, back open; a pixel owns its left/top
 * line through the floor of the midpoint), so a ray lying exactly in a face
 * plane is counted once, never twice or not at all.
 *
 * Compositing (paper Alg. 2, Eq. 6). A piece of length l of a supersegment
 * of opacity alpha and length mu along its generating pixel-centre ray
 * (mu = (back - front) / cos theta, theta between that ray and the
 * generating view axis) has opacity kappa = 1 - (1 - alpha)^(l / mu),
 * evaluated as -expm1((l / mu) log1p(-alpha)) (exact for alpha -> 0 and for
 * small l / mu). Limits: alpha = 1 gives kappa = 1 for l > 0; l = 0 gives 0;
 * mu = 0 (front == back, a surface of no thickness, as in an LDI) gives
 * kappa = alpha where the ray crosses its plane, the limit of a thin slab
 * crossed transversally (a ray lying in such a plane sees nothing: the
 * surface has no projected area). Pieces within a pixel come in entry-t
 * order (its list, sorted at creation, walked in the ray's depth direction;
 * lists that overlap, which valid files never have, are sorted by entry t);
 * the pixels are visited in t order and pieces of different frustums do
 * not overlap, so this is a full depth sort. Front to back:
 * C += T kappa c, T *= 1 - kappa; output (C, 1 - T), premultiplied. The
 * list order of the VDI is never used.
 *
 * Rays: pixel-centre rays of the new camera, NDC (-1 + (2x+1)/W,
 * 1 - (2y+1)/H) unprojected at NDC z = -1 and +1, running from the near to
 * the far plane: vdi_pixel_ray() of vdi.h, the same rays as the encoder's,
 * so that at the generating view the result is the raycast the VDI was made
 * from. */
#include "vdi_cpu.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const result_strings[] = {
    "ok",
    "invalid argument",
    "out of memory",
    "could not start a thread",
};
typedef char vdi__cpu_result_strings_match
    [(sizeof result_strings / sizeof result_strings[0]) == VDI_CPU_RESULT_COUNT ? 1 : -1];

const char *vdi_cpu_result_string(vdi_cpu_result r)
{
    if ((int)r < 0 || (int)r >= VDI_CPU_RESULT_COUNT)
        return "unknown result code";
    return result_strings[r];
}

/* One supersegment, decoded: depths in double so that the quantized form's
 * decoded depths (spec §6) are used exactly; colour clamped to [0, 1]. */
typedef struct cpu_seg {
    double front, back;
    double lg;        /* log1p(-a), once per supersegment (-inf for a = 1) */
    float c[3], a;
} cpu_seg;

#define MAX_THREADS 256
#define VDI__BLOCK 8      /* pixels per edge of the coarse DDA's blocks */

struct vdi_cpu_renderer {
    uint32_t gw, gh;          /* generating image size */
    double M[16];             /* generating proj * view */
    double view[16];          /* generating view */
    double invM[16];          /* world from generating clip */
    int perspective;
    cpu_seg *seg;             /* all valid supersegments, list by list */
    double *fb;               /* front, back of seg[i] at 2i, 2i+1: the depth
                                 searches touch this compact copy only */
    uint64_t *first;          /* gw*gh + 1 offsets into seg */
    double *cell_lo, *cell_hi;/* per pixel: min front, max back (or +inf, -inf) */
    double *cell_ic;          /* per non-empty pixel: 1 / cos theta (Eq. 6) */
    unsigned char *cell_disjoint; /* per pixel: sorted list with back_i <= front_i+1 */
    uint32_t nbx, nby;        /* blocks of VDI__BLOCK^2 pixels */
    double *block_lo, *block_hi; /* per block: min front, max back (or +inf, -inf) */
    uint32_t max_list;
    double dmin, dmax;        /* depth range of all supersegments */
    uint32_t bx0, bx1, by0, by1; /* inclusive rectangle of non-empty pixels */
    int any;                  /* at least one supersegment */
    int threads;
    /* The new camera. */
    double inv[16];           /* world from new clip */
    uint32_t w, h;
    int have_view;
};

/* ---- small helpers ------------------------------------------------------ */

static float clamp01f(float v)
{
    if (!(v > 0.0f))
        return 0.0f;   /* also NaN */
    return v < 1.0f ? v : 1.0f;
}

static int all_finite(const double *m, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(m[i]))
            return 0;
    return 1;
}

/* Clips [*lo, *hi] by a + b t >= 0 (closed) or a + b t > 0 (open). The
 * root -a/b is the same for every caller that passes the same (a, b), which
 * makes shared faces exact. The open/closed choice only matters when b == 0
 * (the ray lies parallel to the face). */
static void clip_lin(double a, double b, int open, double *lo, double *hi)
{
    if (b > 0.0) {
        double t = -a / b;
        if (t > *lo)
            *lo = t;
    } else if (b < 0.0) {
        double t = -a / b;
        if (t < *hi)
            *hi = t;
    } else if (open ? !(a > 0.0) : !(a >= 0.0)) {
        *hi = -INFINITY;
    }
}

/* Eq. 6 with its limits (see the top comment); lg = log1p(-alpha). */
static double kappa(double alpha, double lg, double l, double mu)
{
    if (!(alpha > 0.0))
        return 0.0;
    if (!(mu > 0.0))
        return alpha < 1.0 ? alpha : 1.0;  /* thin surface, crossed */
    if (!(l > 0.0))
        return 0.0;
    if (alpha >= 1.0)
        return 1.0;
    /* l / mu may overflow to +inf for a denormal mu: expm1(-inf) = -1. */
    return -expm1((l / mu) * lg);
}

/* 1 / cos theta for pixel p of the generating camera, so that the length
 * of its pixel-centre ray between depths front and back is
 * mu = (back - front) / cos theta (Eq. 6). cos theta is |d depth / d s|
 * along the unit world direction of that ray: the eye-space cosine for a
 * rigid view matrix, and 1 for an orthographic camera. 0 if degenerate. */
static double inv_cos(const vdi_cpu_renderer *r, uint64_t p)
{
    double A[3], u[4], len, e[4], c;
    if (!vdi_pixel_ray(r->invM, r->gw, r->gh, (uint32_t)(p % r->gw), (uint32_t)(p / r->gw),
                       A, u, &len))
        return 0.0;
    u[3] = 0.0;
    vdi_mat4_transform(r->view, u, e);
    c = fabs(e[2]);
    return c > 0.0 ? 1.0 / c : 0.0;
}

/* Stable bottom-up merge sort of n elements of `size` bytes; tmp holds n.
 * O(n log n) whatever the input, so that no list (or hostile file) makes a
 * pixel quadratic. */
static void merge_sort(void *base, size_t n, size_t size, void *tmp,
                       int (*after)(const void *, const void *))
{
    unsigned char *src = base, *dst = tmp, *t;
    size_t w, i;
    for (w = 1; w < n; w *= 2) {
        for (i = 0; i < n; i += 2 * w) {
            size_t a = i, am = i + w < n ? i + w : n, b = am;
            size_t bm = i + 2 * w < n ? i + 2 * w : n, o = i;
            while (a < am && b < bm) {
                /* Take from the right run only when strictly before: stable. */
                if (after(src + a * size, src + b * size))
                    memcpy(dst + (o++) * size, src + (b++) * size, size);
                else
                    memcpy(dst + (o++) * size, src + (a++) * size, size);
            }
            if (a < am)
                memcpy(dst + o * size, src + a * size, (am - a) * size);
            else if (b < bm)
                memcpy(dst + o * size, src + b * size, (bm - b) * size);
        }
        t = src;
        src = dst;
        dst = t;
    }
    if (src != base)
        memcpy(base, src, n * size);
}

/* Lists are kept sorted by (front, back), the renderer's own order: the
 * file's list order is never trusted. */
static int seg_after(const void *pa, const void *pb)
{
    const cpu_seg *a = pa, *b = pb;
    return a->front > b->front || (a->front == b->front && a->back > b->back);
}

/* ---- creation ----------------------------------------------------------- */

static int online_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1)
        return 1;
    return n > MAX_THREADS ? MAX_THREADS : (int)n;
}

vdi_cpu_result vdi_cpu_create(const vdi_image *img, const vdi_cpu_options *opt,
                              vdi_cpu_renderer **out)
{
    vdi_cpu_renderer *r;
    uint64_t npix, p, i, k;
    int quant;
    double inv_view_proj[16];
    cpu_seg *tmp = NULL;      /* sort buffer */
    uint64_t tmp_cap = 0;

    if (!out)
        return VDI_CPU_ERR_ARG;
    *out = NULL;
    if (!img || !img->offsets || img->h.width == 0 || img->h.height == 0)
        return VDI_CPU_ERR_ARG;
    quant = opt && opt->use_quantized ? 1 : (img->seg == NULL);
    if (quant ? !img->qseg : !img->seg)
        return VDI_CPU_ERR_ARG;
    if (opt && (opt->threads < 0 || opt->threads > MAX_THREADS))
        return VDI_CPU_ERR_ARG;
    npix = (uint64_t)img->h.width * img->h.height;
    if (img->offsets[0] != 0 || img->offsets[npix] != img->count)
        return VDI_CPU_ERR_ARG;
    if (!all_finite(img->h.view, 16) || !all_finite(img->h.proj, 16))
        return VDI_CPU_ERR_ARG;

    r = calloc(1, sizeof *r);
    if (!r)
        return VDI_CPU_ERR_NOMEM;
    r->gw = img->h.width;
    r->gh = img->h.height;
    r->perspective = img->h.projection == VDI_PERSPECTIVE;
    memcpy(r->view, img->h.view, sizeof r->view);
    vdi_mat4_mul(img->h.proj, img->h.view, r->M);
    if (!vdi_mat4_invert(r->M, inv_view_proj)) {
        free(r);
        return VDI_CPU_ERR_ARG;
    }
    memcpy(r->invM, inv_view_proj, sizeof r->invM);
    r->threads = opt && opt->threads > 0 ? opt->threads : online_cores();

    /* npix <= 2^64 / 8 is not guaranteed by the type: check size_t. */
    if (npix + 1 > SIZE_MAX / sizeof *r->first || img->count > SIZE_MAX / sizeof *r->seg) {
        free(r);
        return VDI_CPU_ERR_NOMEM;
    }
    r->first = malloc((size_t)(npix + 1) * sizeof *r->first);
    r->cell_lo = malloc((size_t)npix * sizeof *r->cell_lo);
    r->cell_hi = malloc((size_t)npix * sizeof *r->cell_hi);
    r->cell_ic = malloc((size_t)npix * sizeof *r->cell_ic);
    r->cell_disjoint = malloc((size_t)npix);
    r->nbx = (r->gw + VDI__BLOCK - 1) / VDI__BLOCK;
    r->nby = (r->gh + VDI__BLOCK - 1) / VDI__BLOCK;
    r->block_lo = malloc((size_t)r->nbx * r->nby * sizeof *r->block_lo);
    r->block_hi = malloc((size_t)r->nbx * r->nby * sizeof *r->block_hi);
    r->seg = malloc((size_t)(img->count ? img->count : 1) * sizeof *r->seg);
    if (!r->first || !r->cell_lo || !r->cell_hi || !r->cell_ic || !r->cell_disjoint ||
        !r->block_lo || !r->block_hi || !r->seg) {
        vdi_cpu_destroy(r);
        return VDI_CPU_ERR_NOMEM;
    }
    r->dmin = INFINITY;
    r->dmax = -INFINITY;
    for (i = 0; i < (uint64_t)r->nbx * r->nby; i++) {
        r->block_lo[i] = INFINITY;
        r->block_hi[i] = -INFINITY;
    }
    r->bx0 = r->gw;
    r->by0 = r->gh;
    k = 0;
    for (p = 0; p < npix; p++) {
        uint64_t b = img->offsets[p], e = img->offsets[p + 1];
        double lo = INFINITY, hi = -INFINITY;
        r->first[p] = k;
        if (e < b || e > img->count) {
            free(tmp);
            vdi_cpu_destroy(r);
            return VDI_CPU_ERR_ARG;
        }
        for (i = b; i < e; i++) {
            cpu_seg s;
            if (quant) {
                const vdi_qsegment *q = &img->qseg[i];
                s.front = vdi_depth_decode(&img->h, q->front);
                s.back = vdi_depth_decode(&img->h, q->back);
                s.c[0] = vdi_colour_decode(q->r);
                s.c[1] = vdi_colour_decode(q->g);
                s.c[2] = vdi_colour_decode(q->b);
                s.a = vdi_alpha_decode(q->a);
            } else {
                const vdi_segment *f = &img->seg[i];
                s.front = f->front;
                s.back = f->back;
                s.c[0] = f->r;
                s.c[1] = f->g;
                s.c[2] = f->b;
                s.a = f->a;
            }
            /* Data the renderer cannot draw is dropped, never trusted:
             * inverted or non-finite depths, a frustum reaching the eye
             * plane of a perspective camera, and nothing to see. */
            if (!(s.front <= s.back) || !isfinite(s.front) || !isfinite(s.back) ||
                (r->perspective && !(s.front > 0.0)) || !(s.a > 0.0f))
                continue;
            s.c[0] = clamp01f(s.c[0]);
            s.c[1] = clamp01f(s.c[1]);
            s.c[2] = clamp01f(s.c[2]);
            s.a = clamp01f(s.a);
            s.lg = log1p(-(double)s.a);
            r->seg[k++] = s;
            if (s.front < lo) lo = s.front;
            if (s.back > hi) hi = s.back;
        }
        {
            /* Sort the list if it is not sorted already (valid files are). */
            uint64_t m = k - r->first[p], j;
            cpu_seg *L = r->seg + r->first[p];
            int sorted = 1, disjoint = 1;
            for (j = 1; j < m && sorted; j++)
                if (seg_after(&L[j - 1], &L[j]))
                    sorted = 0;
            if (!sorted) {
                if (m > tmp_cap) {
                    cpu_seg *nt = realloc(tmp, (size_t)m * sizeof *tmp);
                    if (!nt) {
                        free(tmp);
                        vdi_cpu_destroy(r);
                        return VDI_CPU_ERR_NOMEM;
                    }
                    tmp = nt;
                    tmp_cap = m;
                }
                merge_sort(L, (size_t)m, sizeof *L, tmp, seg_after);
            }
            for (j = 1; j < m; j++)
                if (L[j - 1].back > L[j].front)
                    disjoint = 0;
            r->cell_disjoint[p] = (unsigned char)disjoint;
        }
        r->cell_lo[p] = lo;
        r->cell_hi[p] = hi;
        r->cell_ic[p] = k > r->first[p] ? inv_cos(r, p) : 0.0;
        if (k - r->first[p] > r->max_list)
            r->max_list = (uint32_t)(k - r->first[p] > UINT32_MAX ? UINT32_MAX
                                                                  : k - r->first[p]);
        if (k > r->first[p]) {
            uint32_t x = (uint32_t)(p % r->gw), y = (uint32_t)(p / r->gw);
            uint64_t q = (uint64_t)(y / VDI__BLOCK) * r->nbx + x / VDI__BLOCK;
            if (lo < r->dmin) r->dmin = lo;
            if (hi > r->dmax) r->dmax = hi;
            if (lo < r->block_lo[q]) r->block_lo[q] = lo;
            if (hi > r->block_hi[q]) r->block_hi[q] = hi;
            if (x < r->bx0) r->bx0 = x;
            if (x > r->bx1) r->bx1 = x;
            if (y < r->by0) r->by0 = y;
            if (y > r->by1) r->by1 = y;
            r->any = 1;
        }
    }
    r->first[npix] = k;
    free(tmp);
    r->fb = malloc((size_t)(k ? k : 1) * 2 * sizeof *r->fb);
    if (!r->fb) {
        vdi_cpu_destroy(r);
        return VDI_CPU_ERR_NOMEM;
    }
    for (i = 0; i < k; i++) {
        r->fb[2 * i] = r->seg[i].front;
        r->fb[2 * i + 1] = r->seg[i].back;
    }
    *out = r;
    return VDI_CPU_OK;
}

vdi_cpu_result vdi_cpu_set_view(vdi_cpu_renderer *r, const double view[16],
                                const double proj[16], uint32_t width,
                                uint32_t height)
{
    double vp[16];
    if (!r || !view || !proj || width == 0 || height == 0 || width > 65536 ||
        height > 65536 || !all_finite(view, 16) || !all_finite(proj, 16))
        return VDI_CPU_ERR_ARG;
    vdi_mat4_mul(proj, view, vp);
    if (!vdi_mat4_invert(vp, r->inv) || !all_finite(r->inv, 16))
        return VDI_CPU_ERR_ARG;
    r->w = width;
    r->h = height;
    r->have_view = 1;
    return VDI_CPU_OK;
}

void vdi_cpu_destroy(vdi_cpu_renderer *r)
{
    if (!r)
        return;
    free(r->seg);
    free(r->fb);
    free(r->first);
    free(r->cell_lo);
    free(r->cell_hi);
    free(r->cell_ic);
    free(r->cell_disjoint);
    free(r->block_lo);
    free(r->block_hi);
    free(r);
}

/* ---- one ray ------------------------------------------------------------ */

typedef struct piece {
    double t;        /* entry */
    double l;        /* length inside the frustum (0: thin surface) */
    const cpu_seg *s;
    double mu;
} piece;

typedef struct worker {
    const vdi_cpu_renderer *r;
    float *rgba;
    int index, count;
    double *xs, *ys;       /* crossings of the pixel lines, ascending t */
    double *cxs, *cys;     /* crossings of the block lines */
    piece *pc, *pc_tmp;    /* pieces of one pixel; a sort buffer */
    uint64_t pieces, covered;
} worker;

/* By entry t; at equal t a thin surface (l = 0) first: it lies on the
 * plane where the other piece begins. Insertion sort: lists are short and
 * mostly in (or in reverse) depth order. */
static int piece_after(const piece *a, const piece *b)
{
    return a->t > b->t || (a->t == b->t && a->l > b->l);
}

static int piece_after_v(const void *a, const void *b)
{
    return piece_after(a, b);
}

static void sort_pieces(piece *pc, uint32_t n, piece *tmp)
{
    uint32_t i, j;
    if (n > 16) {
        merge_sort(pc, n, sizeof *pc, tmp, piece_after_v);
        return;
    }
    for (i = 1; i < n; i++) {
        piece v = pc[i];
        for (j = i; j > 0 && piece_after(&pc[j - 1], &v); j--)
            pc[j] = pc[j - 1];
        pc[j] = v;
    }
}

/* One ray: its generating clip coordinates c0 + t cu and planar depth
 * d0 + t dd, and the running composite. */
typedef struct ray {
    double c0[4], cu[4];
    double d0, dd;
    double C[3], T;
    int covered;
} ray;

/* Crossings of the pixel lines k * unit for k in (ka, kb] (going up) or
 * (kb, ka] (going down) of one axis: line j is the plane c - L_j w = 0, L_j
 * its NDC coordinate, computed from the integer j alone so that the coarse
 * and the fine walk find the same t for the same line. Written to out[] in
 * ascending t, clamped to [lo, hi]. */
static uint32_t axis_crossings(const ray *ry, int axis, uint32_t size, int flip,
                               uint32_t unit, long ka, long kb, double lo, double hi,
                               double *out)
{
    uint32_t n = 0;
    long k, step = kb > ka ? 1 : -1;
    double prev = lo;
    if (ka == kb)
        return 0;
    /* Going up crosses line ka+1 first; going down, line ka. */
    for (k = step > 0 ? ka + 1 : ka; step > 0 ? k <= kb : k > kb; k += step) {
        double j = (double)k * (double)unit;
        double L = flip ? 1.0 - 2.0 * j / size : -1.0 + 2.0 * j / size;
        double a = ry->c0[axis] - L * ry->c0[3], b = ry->cu[axis] - L * ry->cu[3], t;
        t = b != 0.0 ? -a / b : lo;
        /* Rounding must not reorder them: keep them ascending in [lo, hi]. */
        if (!(t > prev))
            t = prev;
        if (t > hi)
            t = hi;
        out[n++] = t;
        prev = t;
    }
    return n;
}

/* The pixel index along one axis at clip coordinate c, w, within [lo, hi]. */
static long cell_of(double c, double w, uint32_t size, int flip, long lo, long hi)
{
    double ndc = c / w, f;
    long k;
    f = flip ? (1.0 - ndc) * 0.5 * size : (ndc + 1.0) * 0.5 * size;
    if (!(f >= (double)lo))  /* also NaN */
        return lo;
    if (f >= (double)hi + 1.0)
        return hi;
    k = (long)floor(f);
    if (k < lo) k = lo;
    if (k > hi) k = hi;
    return k;
}

/* The pieces of pixel p's supersegments on [s0, s1] (an interval of the
 * ray inside that pixel), composited in t order. */
static void process_cell(worker *wk, ray *ry, uint64_t p, double s0, double s1)
{
    const vdi_cpu_renderer *r = wk->r;
    const double d0 = ry->d0, dd = ry->dd;
    double da = d0 + s0 * dd, db = d0 + s1 * dd, dlo, dhi;
    uint64_t b0 = r->first[p], e0 = r->first[p + 1], m, i;
    uint32_t n = 0, j;
    int ordered = 0;

    dlo = da < db ? da : db;
    dhi = da < db ? db : da;
    if (e0 == b0 || r->cell_hi[p] < dlo || r->cell_lo[p] > dhi)
        return;
    if (r->cell_disjoint[p]) {
        /* Sorted, disjoint: fronts and backs both ascend. Only the run
         * from the first with back >= dlo to the last with front <= dhi
         * can meet [dlo, dhi]. */
        uint64_t lo_i = b0, hi_i = e0;
        while (lo_i < hi_i) {
            uint64_t mid_i = lo_i + (hi_i - lo_i) / 2;
            if (r->fb[2 * mid_i + 1] < dlo)
                lo_i = mid_i + 1;
            else
                hi_i = mid_i;
        }
        b0 = lo_i;
        for (hi_i = b0; hi_i < e0 && !(r->fb[2 * hi_i] > dhi); hi_i++)
            ;
        e0 = hi_i;
        /* Taken in depth order along the ray (ascending depth when depth
         * grows with t, else descending), the pieces come in t order, a
         * thin surface before the piece that starts on it: no sort. */
        ordered = 1;
    }
    for (m = 0; m < e0 - b0; m++) {
        const cpu_seg *s;
        i = (ordered && dd < 0.0) ? e0 - 1 - m : b0 + m;
        if (r->fb[2 * i + 1] < dlo || r->fb[2 * i] > dhi)
            continue;
        s = &r->seg[i];
        if (s->front < s->back) {
            double a = s0, b = s1;
            /* front <= d (closed), d < back (open). */
            clip_lin(d0 - s->front, dd, 0, &a, &b);
            clip_lin(s->back - d0, -dd, 1, &a, &b);
            if (b > a) {
                wk->pc[n].t = a;
                wk->pc[n].l = b - a;
                wk->pc[n].s = s;
                wk->pc[n].mu = (s->back - s->front) * r->cell_ic[p];
                n++;
            }
        } else if (dd != 0.0) {
            double tc = (s->front - d0) / dd;
            if (tc >= s0 && tc < s1) {
                wk->pc[n].t = tc;
                wk->pc[n].l = 0.0;
                wk->pc[n].s = s;
                wk->pc[n].mu = 0.0;
                n++;
            }
        }
    }
    if (!n)
        return;
    if (!ordered)
        sort_pieces(wk->pc, n, wk->pc_tmp);
    for (j = 0; j < n; j++) {
        const cpu_seg *s = wk->pc[j].s;
        double kp = kappa(s->a, s->lg, wk->pc[j].l, wk->pc[j].mu);
        ry->C[0] += ry->T * kp * s->c[0];
        ry->C[1] += ry->T * kp * s->c[1];
        ry->C[2] += ry->T * kp * s->c[2];
        ry->T *= 1.0 - kp;
    }
    wk->pieces += n;
    ry->covered = 1;
}

/* The DDA over [lo, hi] through the grid of cells `unit` pixels wide,
 * limited to the pixel rectangle [x0, x1] x [y0, y1]. The coarse level
 * (unit = VDI__BLOCK) skips blocks with no supersegment in the ray's depth
 * range over the interval and walks the others at unit 1. The crossings
 * tile [lo, hi]: each interval lies in one cell, found from its midpoint. */
static void walk(worker *wk, ray *ry, uint32_t unit, long x0, long x1, long y0, long y1,
                 double lo, double hi)
{
    const vdi_cpu_renderer *r = wk->r;
    double *xs = unit > 1 ? wk->cxs : wk->xs, *ys = unit > 1 ? wk->cys : wk->ys;
    double wa = ry->c0[3] + lo * ry->cu[3], wb = ry->c0[3] + hi * ry->cu[3], s_prev;
    long ka, kb;
    uint32_t nx, ny, ix = 0, iy = 0;

    ka = cell_of(ry->c0[0] + lo * ry->cu[0], wa, r->gw, 0, x0, x1) / (long)unit;
    kb = cell_of(ry->c0[0] + hi * ry->cu[0], wb, r->gw, 0, x0, x1) / (long)unit;
    nx = axis_crossings(ry, 0, r->gw, 0, unit, ka, kb, lo, hi, xs);
    ka = cell_of(ry->c0[1] + lo * ry->cu[1], wa, r->gh, 1, y0, y1) / (long)unit;
    kb = cell_of(ry->c0[1] + hi * ry->cu[1], wb, r->gh, 1, y0, y1) / (long)unit;
    ny = axis_crossings(ry, 1, r->gh, 1, unit, ka, kb, lo, hi, ys);

    s_prev = lo;
    while (ry->T > 0.0) {
        double s1, mid, wm;
        long px, py;
        if (ix < nx && (iy >= ny || xs[ix] <= ys[iy]))
            s1 = xs[ix++];
        else if (iy < ny)
            s1 = ys[iy++];
        else if (s_prev < hi)
            s1 = hi;
        else
            break;
        if (!(s1 > s_prev))
            continue;
        mid = 0.5 * (s_prev + s1);
        wm = ry->c0[3] + mid * ry->cu[3];
        px = cell_of(ry->c0[0] + mid * ry->cu[0], wm, r->gw, 0, x0, x1);
        py = cell_of(ry->c0[1] + mid * ry->cu[1], wm, r->gh, 1, y0, y1);
        if (unit == 1) {
            process_cell(wk, ry, (uint64_t)py * r->gw + (uint64_t)px, s_prev, s1);
        } else {
            long bx = px / (long)unit, by = py / (long)unit;
            uint64_t q = (uint64_t)by * r->nbx + (uint64_t)bx;
            double da = ry->d0 + s_prev * ry->dd, db = ry->d0 + s1 * ry->dd;
            double dlo = da < db ? da : db, dhi = da < db ? db : da;
            if (!(r->block_hi[q] < dlo) && !(r->block_lo[q] > dhi)) {
                long fx0 = bx * (long)unit, fx1 = fx0 + (long)unit - 1;
                long fy0 = by * (long)unit, fy1 = fy0 + (long)unit - 1;
                walk(wk, ry, 1, fx0 > x0 ? fx0 : x0, fx1 < x1 ? fx1 : x1,
                     fy0 > y0 ? fy0 : y0, fy1 < y1 ? fy1 : y1, s_prev, s1);
            }
        }
        s_prev = s1;
    }
}

static void trace(worker *wk, uint32_t x, uint32_t y, float *outp)
{
    const vdi_cpu_renderer *r = wk->r;
    double A[4], u[4], len, e0[4], eu[4], lo, hi, pad, Xl, Xh, Yl, Yh;
    const double *c0, *cu;
    ray ry;

    outp[0] = outp[1] = outp[2] = outp[3] = 0.0f;
    if (!r->any || !vdi_pixel_ray(r->inv, r->w, r->h, x, y, A, u, &len))
        return;
    A[3] = 1.0;   /* a point */
    u[3] = 0.0;   /* a direction */
    vdi_mat4_transform(r->M, A, ry.c0);
    vdi_mat4_transform(r->M, u, ry.cu);
    vdi_mat4_transform(r->view, A, e0);
    vdi_mat4_transform(r->view, u, eu);
    ry.d0 = -e0[2];
    ry.dd = -eu[2];
    ry.C[0] = ry.C[1] = ry.C[2] = 0.0;
    ry.T = 1.0;
    ry.covered = 0;
    c0 = ry.c0;
    cu = ry.cu;

    /* Clip to near..far, to the depth range of the data (padded so that an
     * all-thin VDI keeps a non-empty slab; in perspective never to d <= 0,
     * so that w > 0 holds after clipping) and to the rectangle of non-empty
     * pixels. All of it is only acceleration: the faces decide. */
    lo = 0.0;
    hi = len;
    pad = 1e-9 * (fabs(r->dmin) + fabs(r->dmax)) + 1e-300;
    {
        double dlo = r->dmin - pad;
        if (r->perspective && dlo < 0.5 * r->dmin)
            dlo = 0.5 * r->dmin;
        clip_lin(ry.d0 - dlo, ry.dd, 0, &lo, &hi);
        clip_lin(r->dmax + pad - ry.d0, -ry.dd, 0, &lo, &hi);
    }
    Xl = -1.0 + 2.0 * (double)r->bx0 / r->gw;
    Xh = -1.0 + 2.0 * (double)(r->bx1 + 1) / r->gw;
    Yh = 1.0 - 2.0 * (double)r->by0 / r->gh;
    Yl = 1.0 - 2.0 * (double)(r->by1 + 1) / r->gh;
    clip_lin(c0[0] - Xl * c0[3], cu[0] - Xl * cu[3], 0, &lo, &hi);
    clip_lin(Xh * c0[3] - c0[0], Xh * cu[3] - cu[0], 0, &lo, &hi);
    clip_lin(c0[1] - Yl * c0[3], cu[1] - Yl * cu[3], 0, &lo, &hi);
    clip_lin(Yh * c0[3] - c0[1], Yh * cu[3] - cu[1], 0, &lo, &hi);
    if (!(hi > lo))
        return;

    walk(wk, &ry, VDI__BLOCK, (long)r->bx0, (long)r->bx1, (long)r->by0, (long)r->by1, lo,
         hi);
    if (ry.covered)
        wk->covered++;
    outp[0] = (float)ry.C[0];
    outp[1] = (float)ry.C[1];
    outp[2] = (float)ry.C[2];
    outp[3] = (float)(1.0 - ry.T);
}

static void *worker_main(void *arg)
{
    worker *wk = arg;
    const vdi_cpu_renderer *r = wk->r;
    uint32_t x, y;
    /* Interleaved rows: balanced without a shared counter, and every pixel
     * is computed alone, so the result does not depend on the threads. */
    for (y = (uint32_t)wk->index; y < r->h; y += (uint32_t)wk->count)
        for (x = 0; x < r->w; x++)
            trace(wk, x, y, wk->rgba + 4 * ((size_t)y * r->w + x));
    return NULL;
}

vdi_cpu_result vdi_cpu_render(vdi_cpu_renderer *r, float *rgba, vdi_cpu_stats *stats)
{
    worker wk[MAX_THREADS];
    pthread_t tid[MAX_THREADS];
    int n, i, started = 0;
    vdi_cpu_result res = VDI_CPU_OK;

    if (stats)
        memset(stats, 0, sizeof *stats);
    if (!r || !rgba || !r->have_view)
        return VDI_CPU_ERR_ARG;
    n = r->threads;
    if ((uint32_t)n > r->h)
        n = (int)r->h;
    memset(wk, 0, sizeof wk);
    for (i = 0; i < n; i++) {
        wk[i].r = r;
        wk[i].rgba = rgba;
        wk[i].index = i;
        wk[i].count = n;
        wk[i].xs = malloc(((size_t)r->gw + 2) * sizeof *wk[i].xs);
        wk[i].ys = malloc(((size_t)r->gh + 2) * sizeof *wk[i].ys);
        wk[i].cxs = malloc(((size_t)r->nbx + 2) * sizeof *wk[i].cxs);
        wk[i].cys = malloc(((size_t)r->nby + 2) * sizeof *wk[i].cys);
        wk[i].pc = malloc(((size_t)r->max_list + 1) * sizeof *wk[i].pc);
        wk[i].pc_tmp = malloc(((size_t)r->max_list + 1) * sizeof *wk[i].pc_tmp);
        if (!wk[i].xs || !wk[i].ys || !wk[i].cxs || !wk[i].cys || !wk[i].pc ||
            !wk[i].pc_tmp)
            res = VDI_CPU_ERR_NOMEM;
    }
    if (res == VDI_CPU_OK) {
        for (i = 1; i < n; i++) {
            if (pthread_create(&tid[i], NULL, worker_main, &wk[i]) != 0) {
                res = VDI_CPU_ERR_THREAD;
                break;
            }
            started = i;
        }
        if (res == VDI_CPU_OK)
            worker_main(&wk[0]);
        for (i = 1; i <= started; i++)
            pthread_join(tid[i], NULL);
    }
    for (i = 0; i < n; i++) {
        if (stats) {
            stats->pieces += wk[i].pieces;
            stats->covered_pixels += wk[i].covered;
        }
        free(wk[i].xs);
        free(wk[i].ys);
        free(wk[i].cxs);
        free(wk[i].cys);
        free(wk[i].pc);
        free(wk[i].pc_tmp);
    }
    if (res != VDI_CPU_OK && stats)
        memset(stats, 0, sizeof *stats);
    return res;
}
