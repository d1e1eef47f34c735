/* level.c — the coarse level of a VDI: a VDI of half the resolution whose
 * lists merge each 2 x 2 block of lists by depth (the merging of
 * neighbouring lists that Frey, Sadlo, Ertl 2013 leave to future work).
 *
 * The coarse camera is the generating camera at ceil(W/2) x ceil(H/2): the
 * NDC rectangle of coarse pixel (X, Y) is the union of those of fine
 * pixels 2X..2X+1 x 2Y..2Y+1 (vdi_level_header), so its frustums are the
 * unions of the fine ones at every depth. A coarse pixel stands for the
 * average of its four rays; a fine pixel outside the image (odd sizes) is
 * an empty ray.
 *
 * What "composited exactly" means here. The breakpoints (fronts and backs)
 * of the four lists cut depth into elementary intervals, and a point
 * interval at each breakpoint where a list has a supersegment of no
 * thickness. Over an elementary interval [d0, d1] inside supersegment
 * [f, b] of opacity a, sub-pixel i has the opacity of that part of its
 * medium, a_i = 1 - (1 - a)^((d1 - d0) / (b - f)) (paper Eq. 6: the
 * opacity correction with l / mu, where lengths along one ray are
 * proportional to planar depth), and colour c_i. With T_i the transmittance
 * of sub-pixel i in front of d0, the coarse interval gets
 *     alpha = sum T_i a_i / sum T_i,   colour = sum T_i a_i c_i / sum T_i a_i
 * (sums over the four rays; a ray with no medium there has a_i = 0). These
 * are the only values for which the coarse list, composited front to back
 * at the generating view (paper Eq. 4), gives at every breakpoint the
 * average of the four fine pixels' accumulated colour and transmittance:
 * mean T_i (1 - a_i) = (mean T_i)(1 - alpha) and mean T_i a_i c_i =
 * (mean T_i) alpha colour. So the coarse level drawn at its own camera is
 * the 2 x 2 box filter of the fine level drawn at its camera, up to the
 * codes' rounding (spec §6, §7). alpha and colour are weighted means of
 * values in [0, 1], so they stay in [0, 1]; where sum T_i = 0 (all four
 * rays opaque) nothing behind is seen from the generating view and the
 * list ends.
 *
 * Then Eq. 5 again: front to back, an interval joins the open supersegment
 * when they touch (no gap), both have thickness, every colour channel
 * differs by less than gamma from the supersegment's (C_S / A_S), and the
 * opacities corrected to the reference length l_ref, 1 - exp(-tau l_ref /
 * L) with tau = -log(1 - alpha) over depth length L, differ by less than
 * gamma; joining composites the two (Eq. 4) and adds their optical depths
 * and lengths. l_ref defaults to the coarse pixel's height at the depth of
 * the scene box's centre: depth detail finer than the level's lateral
 * resolution is what the level gives up. A supersegment whose opacity code
 * is 0 is left out (vdi_image_drop_transparent's rule).
 *
 * Cost: per coarse pixel, sorting its at most 2 n breakpoints (n the four
 * lists' supersegments) and one pass over them; memory: the output codes
 * (grown by doubling), 512 KiB of depth table and 228 n bytes of scratch
 * for the longest block. */
#include "internal.h"

#include <math.h>
#include <string.h>

#define LEVEL_MAX_LIST 65535u   /* the format's bound on one list (spec §12) */

#define LEVEL_DEFAULT_GAMMA 0.05   /* `vdi encode`'s (samples/vdi/cmd_encode.c) */

vdi_result vdi_level_header(const vdi_header *fine, vdi_header *coarse)
{
    double s[2], t[2], p[16];
    uint32_t w, hh;
    int c;
    if (!fine || !coarse || fine->width == 0 || fine->height == 0)
        return VDI_ERR_ARG;
    w = fine->width / 2u + (fine->width & 1u);
    hh = fine->height / 2u + (fine->height & 1u);
    /* NDC x' + 1 = (x + 1) W / (2 W'), y' - 1 = (y - 1) H / (2 H') (row 0
     * at the top, vdi_pixel_ray): fine edge 2X lands on coarse edge X. In
     * clip space x'_c = s x_c + t w_c: rows 0 and 1 of proj gain row 3.
     * Even sizes: s = 1, t = 0, and proj is copied bit for bit. */
    s[0] = (double)fine->width / (2.0 * (double)w);
    t[0] = s[0] - 1.0;
    s[1] = (double)fine->height / (2.0 * (double)hh);
    t[1] = 1.0 - s[1];
    memcpy(p, fine->proj, sizeof p);
    for (c = 0; c < 4; c++) {
        if (fine->width & 1u)
            p[c * 4 + 0] = s[0] * fine->proj[c * 4 + 0] + t[0] * fine->proj[c * 4 + 3];
        if (fine->height & 1u)
            p[c * 4 + 1] = s[1] * fine->proj[c * 4 + 1] + t[1] * fine->proj[c * 4 + 3];
    }
    *coarse = *fine;
    coarse->width = w;
    coarse->height = hh;
    memcpy(coarse->proj, p, sizeof p);
    coarse->layout = 0;
    return VDI_OK;
}

/* The default l_ref: the coarse pixel's height, 2 / (proj[5] H / 2), at the
 * planar depth of the box centre (perspective; orthographic: any depth). A
 * centre at or in front of the near plane uses the near plane; a
 * projection without a finite proj[5] (a rotated one) the depth range over
 * the coarse height. */
static double default_lref(const vdi_header *h)
{
    double c[4], e[4], d, k = fabs(h->proj[5]) * (double)h->height;
    int i;
    for (i = 0; i < 3; i++)
        c[i] = 0.5 * (h->bounds_min[i] + h->bounds_max[i]);
    c[3] = 1.0;
    vdi_mat4_transform(h->view, c, e);
    d = -e[2];
    if (!(d > h->depth_near))
        d = h->depth_near;
    if (h->projection == VDI_ORTHOGRAPHIC)
        d = 1.0;
    return k > 0.0 && isfinite(k) ? 4.0 * d / k
                                  : 2.0 * (h->depth_far - h->depth_near) / (double)h->height;
}

/* A supersegment of the coarse list while it is built: codes of its ends,
 * depth length, premultiplied colour, opacity and optical depth. */
typedef struct run {
    uint16_t front, back;
    double len, p[3], a, tau;
} run;

typedef struct level {
    double gamma, lref;
    double depth[65536];
    double logt[256];        /* log1p(-alpha) of each opacity code */
    uint16_t *bp;            /* breakpoints of one block */
    run *rn;                 /* its runs */
    vdi_qsegment *out;
    uint64_t nout, outcap;
    vdi_allocator a;
} level;

static int cmp_u16(const void *x, const void *y)
{
    uint16_t a = *(const uint16_t *)x, b = *(const uint16_t *)y;
    return (a > b) - (a < b);
}

/* Eq. 5 between the open supersegment s and the next interval e. */
static int joins(const level *L, const run *s, const run *e)
{
    double g = L->gamma, ga = g * s->a * e->a, hs, he;
    int c;
    if (!(g > 0.0) || s->back != e->front || !(s->len > 0.0) || !(e->len > 0.0))
        return 0;
    /* |e.p / e.a - s.p / s.a| < g, without the divisions */
    for (c = 0; c < 3; c++)
        if (!(fabs(e->p[c] * s->a - s->p[c] * e->a) < ga))
            return 0;
    hs = isinf(s->tau) ? 1.0 : -expm1(-s->tau * (L->lref / s->len));
    he = isinf(e->tau) ? 1.0 : -expm1(-e->tau * (L->lref / e->len));
    return fabs(hs - he) < g;
}

static vdi_result emit(level *L, const run *s)
{
    vdi_qsegment q;
    uint8_t ac = vdi_alpha_encode(s->a);
    if (ac == 0)
        return VDI_OK;
    if (L->nout == L->outcap) {
        uint64_t nc = L->outcap ? 2 * L->outcap : 4096;
        vdi_qsegment *n = (vdi_qsegment *)vdi__calloc(&L->a, nc, sizeof *n);
        if (!n)
            return VDI_ERR_NOMEM;
        if (L->nout)
            memcpy(n, L->out, (size_t)L->nout * sizeof *n);
        vdi__free(&L->a, L->out);
        L->out = n;
        L->outcap = nc;
    }
    q.front = s->front;
    q.back = s->back;
    q.r = vdi_colour_encode(s->p[0] / s->a);
    q.g = vdi_colour_encode(s->p[1] / s->a);
    q.b = vdi_colour_encode(s->p[2] / s->a);
    q.a = ac;
    L->out[L->nout++] = q;
    return VDI_OK;
}

/* One coarse pixel from up to four fine lists (src[i], n[i]). */
static vdi_result block(level *L, const vdi_qsegment *const src[4], const uint32_t n[4],
                        uint64_t *count)
{
    double T[4] = {1.0, 1.0, 1.0, 1.0};
    uint32_t j[4] = {0, 0, 0, 0};
    size_t nb = 0, k, u, nr = 0, i;
    uint64_t first = L->nout;
    vdi_result r;
    for (i = 0; i < 4; i++)
        for (u = 0; u < n[i]; u++) {
            L->bp[nb++] = src[i][u].front;
            L->bp[nb++] = src[i][u].back;
        }
    qsort(L->bp, nb, sizeof *L->bp, cmp_u16);
    for (k = u = 0; k < nb; k++)
        if (u == 0 || L->bp[k] != L->bp[u - 1])
            L->bp[u++] = L->bp[k];
    nb = u;
    /* Elementary intervals front to back: the point at bp[k], then the
     * open interval (bp[k], bp[k + 1]). */
    for (k = 0; k < nb; k++) {
        int point;
        for (point = 1; point >= 0; point--) {
            uint16_t d0 = L->bp[k], d1;
            double W = 0.0, A = 0.0, P[3] = {0.0, 0.0, 0.0};
            if (!point && k + 1 == nb)
                break;
            d1 = point ? d0 : L->bp[k + 1];
            for (i = 0; i < 4; i++) {
                const vdi_qsegment *q = src[i];
                double ai = 0.0, pi[3] = {0.0, 0.0, 0.0};
                if (point) {
                    /* past what ends before d0 or ends at d0 with thickness */
                    while (j[i] < n[i] && (q[j[i]].back < d0 ||
                                           (q[j[i]].back == d0 && q[j[i]].front < d0)))
                        j[i]++;
                    /* the surfaces of no thickness at d0, in list order */
                    while (j[i] < n[i] && q[j[i]].front == d0 && q[j[i]].back == d0) {
                        double x = (double)vdi_alpha_decode(q[j[i]].a), w = (1.0 - ai) * x;
                        pi[0] += w * (double)vdi_colour_decode(q[j[i]].r);
                        pi[1] += w * (double)vdi_colour_decode(q[j[i]].g);
                        pi[2] += w * (double)vdi_colour_decode(q[j[i]].b);
                        ai += w;
                        j[i]++;
                    }
                } else {
                    while (j[i] < n[i] && q[j[i]].back <= d0)
                        j[i]++;
                    if (j[i] < n[i] && q[j[i]].front <= d0 && q[j[i]].back >= d1) {
                        const vdi_qsegment *s = &q[j[i]];
                        /* Eq. 6 over the part (d1 - d0) / (b - f) > 0 of
                         * the supersegment; alpha = 1: logt = -inf, ai = 1 */
                        double ratio = (L->depth[d1] - L->depth[d0]) /
                                       (L->depth[s->back] - L->depth[s->front]);
                        ai = -expm1(ratio * L->logt[s->a]);
                        pi[0] = ai * (double)vdi_colour_decode(s->r);
                        pi[1] = ai * (double)vdi_colour_decode(s->g);
                        pi[2] = ai * (double)vdi_colour_decode(s->b);
                    }
                }
                W += T[i];
                A += T[i] * ai;
                P[0] += T[i] * pi[0];
                P[1] += T[i] * pi[1];
                P[2] += T[i] * pi[2];
                T[i] *= 1.0 - ai;
            }
            if (A > 0.0 && W > 0.0) {
                run *e = &L->rn[nr];
                double a = A / W;
                e->front = d0;
                e->back = d1;
                e->len = L->depth[d1] - L->depth[d0];
                e->a = a > 1.0 ? 1.0 : a;   /* A <= W up to rounding */
                e->p[0] = P[0] / W;
                e->p[1] = P[1] / W;
                e->p[2] = P[2] / W;
                e->tau = -log1p(-e->a);
                /* Eq. 5 against the open supersegment rn[nr - 1] */
                if (nr > 0 && joins(L, &L->rn[nr - 1], e)) {
                    run *s = &L->rn[nr - 1];
                    double t = 1.0 - s->a;
                    s->p[0] += t * e->p[0];
                    s->p[1] += t * e->p[1];
                    s->p[2] += t * e->p[2];
                    s->a += t * e->a;
                    s->tau += e->tau;
                    s->len += e->len;
                    s->back = e->back;
                } else {
                    nr++;
                }
            }
            if (!(W > 0.0))
                break;
        }
        if (!(T[0] + T[1] + T[2] + T[3] > 0.0))
            break;
    }
    for (u = 0; u < nr; u++)
        if ((r = emit(L, &L->rn[u])) != VDI_OK)
            return r;
    *count = L->nout - first;
    return *count > LEVEL_MAX_LIST ? VDI_ERR_LIMIT : VDI_OK;
}

vdi_result vdi_level_build(const vdi_image *fine, const vdi_level_options *opt,
                           vdi_image **out)
{
    vdi_level_options o;
    vdi_allocator a;
    vdi_header ch;
    vdi_image *img = NULL;
    level *L;
    vdi_result r;
    uint64_t most = 0, pix;
    uint32_t X, Y, W, H, c;
    int grey = 1, contiguous = 1;
    if (!fine || !out || !fine->offsets || (fine->count && !fine->qseg))
        return VDI_ERR_ARG;
    *out = NULL;
    memset(&o, 0, sizeof o);
    if (opt)
        o = *opt;
    if (!isfinite(o.gamma) || !(o.lref >= 0.0) || !isfinite(o.lref))
        return VDI_ERR_ARG;
    o.gamma = o.gamma == 0.0 ? LEVEL_DEFAULT_GAMMA : o.gamma < 0.0 ? 0.0 : o.gamma;
    if ((r = vdi_level_header(&fine->h, &ch)) != VDI_OK)
        return r;
    W = fine->h.width;
    H = fine->h.height;
    pix = (uint64_t)W * H;
    if (fine->offsets[pix] != fine->count)
        return VDI_ERR_ARG;
    /* The longest block, and lists that are sorted and within the image. */
    for (Y = 0; Y < ch.height; Y++)
        for (X = 0; X < ch.width; X++) {
            uint64_t sum = 0;
            for (c = 0; c < 4; c++) {
                uint32_t x = 2 * X + (c & 1u), y = 2 * Y + (c >> 1);
                uint64_t p = (uint64_t)y * W + x;
                if (x >= W || y >= H)
                    continue;
                if (fine->offsets[p] > fine->offsets[p + 1] || fine->offsets[p + 1] > fine->count)
                    return VDI_ERR_ARG;
                sum += fine->offsets[p + 1] - fine->offsets[p];
            }
            most = sum > most ? sum : most;
        }
    if (most > 4u * (uint64_t)LEVEL_MAX_LIST)
        return VDI_ERR_LIMIT;
    vdi__alloc_resolve(&a, &fine->alloc);
    L = (level *)vdi__calloc(&a, 1, sizeof *L);
    if (!L)
        return VDI_ERR_NOMEM;
    L->a = a;
    L->gamma = o.gamma;
    L->lref = o.lref > 0.0 ? o.lref : default_lref(&fine->h);
    /* 2 breakpoints per supersegment, 2 intervals per breakpoint */
    L->bp = (uint16_t *)vdi__calloc(&L->a, 2 * most + 2, sizeof *L->bp);
    L->rn = (run *)vdi__calloc(&L->a, 4 * most + 2, sizeof *L->rn);
    r = VDI_ERR_NOMEM;
    if (!L->bp || !L->rn)
        goto done;
    for (pix = 0; pix < 65536; pix++)
        L->depth[pix] = vdi_depth_decode(&fine->h, (uint16_t)pix);
    for (c = 0; c < 256; c++)
        L->logt[c] = log1p(-(double)vdi_alpha_decode((uint8_t)c));
    if ((r = vdi_image_create(&ch, &a, &img)) != VDI_OK)
        goto done;
    for (Y = 0; Y < ch.height; Y++)
        for (X = 0; X < ch.width; X++) {
            const vdi_qsegment *src[4] = {NULL, NULL, NULL, NULL};
            uint32_t n[4] = {0, 0, 0, 0};
            uint64_t got;
            for (c = 0; c < 4; c++) {
                uint32_t x = 2 * X + (c & 1u), y = 2 * Y + (c >> 1);
                uint64_t p = (uint64_t)y * W + x;
                if (x >= W || y >= H)
                    continue;
                src[c] = fine->qseg + fine->offsets[p];
                n[c] = (uint32_t)(fine->offsets[p + 1] - fine->offsets[p]);
            }
            if ((r = block(L, src, n, &got)) != VDI_OK)
                goto done;
            img->offsets[(uint64_t)Y * ch.width + X + 1] =
                img->offsets[(uint64_t)Y * ch.width + X] + got;
        }
    if ((r = vdi_image_alloc(img, L->nout, 0, 1)) != VDI_OK)
        goto done;
    if (L->nout)
        memcpy(img->qseg, L->out, (size_t)L->nout * sizeof *img->qseg);
    for (pix = 0; pix < L->nout; pix++) {
        const vdi_qsegment *q = &img->qseg[pix];
        grey &= q->r == q->g && q->g == q->b;
    }
    for (pix = 0; pix < (uint64_t)ch.width * ch.height && contiguous; pix++) {
        uint64_t b = img->offsets[pix], e = img->offsets[pix + 1], i;
        for (i = b; i + 1 < e && contiguous; i++)
            contiguous = img->qseg[i].back == img->qseg[i + 1].front;
    }
    img->h.layout = (grey ? VDI_LAYOUT_GREY : 0u) | (contiguous ? VDI_LAYOUT_CONTIGUOUS : 0u);
    *out = img;
    img = NULL;
    r = VDI_OK;
done:
    vdi_image_destroy(img);
    vdi__free(&L->a, L->out);
    vdi__free(&L->a, L->bp);
    vdi__free(&L->a, L->rn);
    vdi__free(&a, L);
    return r;
}
