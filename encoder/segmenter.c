/* segmenter.c — the streaming segmenter: paper Alg. 1 with the merging
 * criterion of Eq. 5 and the length-corrected opacity of Eq. 6, and the
 * per-list cap K with its strategies (see vdi_encoder.h). */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A supersegment while it is built: premultiplied colour and opacity
 * composited over it, in double so that merging many samples or many
 * supersegments stays exact to float output precision. */
typedef struct ss {
    double front, back;   /* planar eye depths */
    double len;           /* length of medium along the ray (gaps excluded) */
    double cr, cg, cb;    /* premultiplied colour of the supersegment */
    double a;             /* its opacity 1 - prod(1 - alpha_i) */
    double tau;           /* its optical depth sum(-log(1 - alpha_i)) */
} ss;

typedef struct sample {
    double front, back, len;
    float r, g, b, alpha;
} sample;

struct vdi_segmenter {
    vdi_segmenter_options opt;
    int buffered;           /* keep the ray's samples (resegment, budget) */
    double lref;            /* reference length of alpha_hat (Eq. 5) */
    /* the open supersegment */
    int open;
    ss cur;
    /* Eq. 5 bounds of samples seen before, by opacity (see sample_bounds) */
    struct bound { uint32_t key; double gamma, tau, lo, hi; } *cache;
    /* closed supersegments of this ray */
    ss *list;
    uint32_t n, cap;
    /* samples of this ray */
    sample *smp;
    size_t ns, scap;
    vdi_segment *out;
    uint32_t out_cap;
    vdi__recording *rec;    /* feed_hits calls also go here (record.c) */
    vdi_enc_result err;
};

#define SS_MAX_LIST 65535u  /* the format's bound on one list */
#define CACHE_SIZE 4096u    /* a raycaster's opacity table has about as many */

vdi_enc_result vdi_segmenter_create(const vdi_segmenter_options *opt,
                                    vdi_segmenter **out)
{
    vdi_segmenter *s;
    if (!out)
        return VDI_ENC_ERR_ARG;
    *out = NULL;
    if (opt && (!(opt->gamma >= 0.0) || !isfinite(opt->gamma) ||
                opt->max_per_list > SS_MAX_LIST || opt->per_ray_budget > SS_MAX_LIST ||
                (int)opt->cap < 0 || opt->cap > VDI_CAP_SMEAR))
        return VDI_ENC_ERR_ARG;
    s = (vdi_segmenter *)calloc(1, sizeof *s);
    if (!s)
        return VDI_ENC_ERR_NOMEM;
    s->cache = (struct bound *)calloc(CACHE_SIZE, sizeof *s->cache);
    if (!s->cache) {
        free(s);
        return VDI_ENC_ERR_NOMEM;
    }
    if (opt)
        s->opt = *opt;
    if (s->opt.max_per_list == 0)
        s->opt.max_per_list = SS_MAX_LIST;
    s->buffered = s->opt.per_ray_budget > 0 ||
                  (s->opt.cap == VDI_CAP_RESEGMENT && s->opt.max_per_list < SS_MAX_LIST);
    *out = s;
    return VDI_ENC_OK;
}

void vdi_segmenter_destroy(vdi_segmenter *s)
{
    if (!s)
        return;
    free(s->list);
    free(s->smp);
    free(s->out);
    free(s->cache);
    free(s);
}

void vdi_segmenter_begin(vdi_segmenter *s)
{
    s->open = 0;
    s->n = 0;
    s->ns = 0;
    s->lref = 0.0;
    s->err = VDI_ENC_OK;
}

/* Eq. 6: the opacity a supersegment of optical depth tau over length len
 * would have over the reference length: 1 - exp(-tau lref / len). */
static double alpha_hat(double tau, double len, double lref)
{
    return -expm1(-tau * (lref / len));
}

/* Optical depth of a sample and the open interval of optical depth per
 * reference length that Eq. 5 lets a supersegment have for this sample to
 * join it: |alpha_hat - alpha_hat_S| < gamma  <=>
 * -log(1 - (alpha_hat - gamma)) < tau_S lref / L_S < -log(1 - (alpha_hat + gamma)),
 * since -log(1 - x) is strictly increasing. Comparing optical depths this
 * way costs no transcendental function per sample: the bounds depend only
 * on the sample's opacity, and a raycaster's opacities repeat (uniform
 * regions give identical steps), so they are cached by the opacity's bits. */
/* The bounds for a sample whose length-corrected opacity is ah. */
static void bounds_of(double gamma, double ah, double *lo, double *hi)
{
    double x = ah - gamma;
    *lo = x < 0.0 ? -INFINITY : -log1p(-x);
    x = ah + gamma;
    *hi = x >= 1.0 ? INFINITY : -log1p(-x);
}

static void sample_bounds(vdi_segmenter *s, double gamma, double len, float alpha,
                          double *tau, double *lo, double *hi)
{
    struct bound *c = NULL;
    if (len == s->lref) {
        uint32_t key;
        memcpy(&key, &alpha, sizeof key);
        c = &s->cache[(key * 2654435761u) >> 20 & (CACHE_SIZE - 1)];
        if (c->key == key && c->gamma == gamma) {
            *tau = c->tau;
            *lo = c->lo;
            *hi = c->hi;
            return;
        }
    }
    *tau = -log1p(-(double)alpha);
    bounds_of(gamma, len == s->lref ? (double)alpha : alpha_hat(*tau, len, s->lref), lo, hi);
    if (c) {
        memcpy(&c->key, &alpha, sizeof c->key);
        c->gamma = gamma;
        c->tau = *tau;
        c->lo = *lo;
        c->hi = *hi;
    }
}

static void close_open(vdi_segmenter *s)
{
    if (!s->open)
        return;
    s->open = 0;
    if (s->n == s->cap) {
        uint32_t ncap = s->cap ? 2 * s->cap : 64;
        ss *nl;
        if (ncap > SS_MAX_LIST + 1u)
            ncap = SS_MAX_LIST + 1u;
        if (s->n >= ncap) {
            /* More than the format can hold in one list, before the cap:
             * fold into the last one (only reachable with K = 65535). */
            ss *l = &s->list[s->n - 1];
            double t = 1.0 - l->a;
            l->cr += t * s->cur.cr;
            l->cg += t * s->cur.cg;
            l->cb += t * s->cur.cb;
            l->a += t * s->cur.a;
            l->tau += s->cur.tau;
            l->back = s->cur.back;
            l->len += s->cur.len;
            return;
        }
        nl = (ss *)realloc(s->list, (size_t)ncap * sizeof *nl);
        if (!nl) {
            s->err = VDI_ENC_ERR_NOMEM;
            return;
        }
        s->list = nl;
        s->cap = ncap;
    }
    s->list[s->n++] = s->cur;
}

/* Closes the open supersegment *c, which is s->cur or the raycaster's
 * path's local copy of it (feed_hits). */
static void close_cur(vdi_segmenter *s, const ss *c)
{
    if (c != &s->cur)
        s->cur = *c;
    s->open = 1;
    close_open(s);
}

/* Alg. 1 for one non-empty sample (alpha in (0, 1]) whose optical depth
 * and Eq. 5 bounds are known. The open supersegment is *c, open or not as
 * *open says: s->cur and s->open, or feed_hits' locals, which the compiler
 * then keeps in registers across the ray (s->cur is written only when a
 * supersegment closes). */
static inline void feed_known(vdi_segmenter *s, ss *c, int *open, double gamma, double front,
                              double back, double len, float r, float g, float b,
                              float alpha, double tau, double lo, double hi)
{
    if (*open) {
        /* Eq. 5, strict so that gamma = 0 never merges. The colour test
         * |c - C_S / A_S| < gamma is written |c A_S - C_S| < gamma A_S, and
         * the opacity test lo < tau_S lref / L_S < hi as
         * lo L_S < tau_S lref < hi L_S (L_S > 0), to avoid divisions. */
        double a = c->a, ga = gamma * a, ts = c->tau * s->lref;
        if (fabs(r * a - c->cr) < ga && fabs(g * a - c->cg) < ga &&
            fabs(b * a - c->cb) < ga && ts > lo * c->len && ts < hi * c->len) {
            double w = (1.0 - a) * alpha;
            c->cr += w * r;
            c->cg += w * g;
            c->cb += w * b;
            c->a += w;
            c->tau += tau;
            c->back = back;
            c->len += len;
            return;
        }
        close_cur(s, c);
    }
    *open = 1;
    c->front = front;
    c->back = back;
    c->len = len;
    c->cr = (double)alpha * r;
    c->cg = (double)alpha * g;
    c->cb = (double)alpha * b;
    c->a = alpha;
    c->tau = tau;
}

/* Alg. 1 for one sample at threshold gamma. */
static void feed(vdi_segmenter *s, double gamma, double front, double back,
                 double len, float r, float g, float b, float alpha)
{
    double tau, lo, hi;
    if (!(alpha > 0.0f)) {
        close_open(s);   /* empty space closes the open supersegment */
        return;
    }
    if (alpha > 1.0f)
        alpha = 1.0f;
    if (s->lref == 0.0)
        s->lref = len;
    sample_bounds(s, gamma, len, alpha, &tau, &lo, &hi);
    feed_known(s, &s->cur, &s->open, gamma, front, back, len, r, g, b, alpha, tau, lo, hi);
}

static int buffer_sample(vdi_segmenter *s, double front, double back, double length,
                         float r, float g, float b, float alpha)
{
    sample *p;
    if (s->ns == s->scap) {
        size_t ncap = s->scap ? 2 * s->scap : 256;
        sample *np = (sample *)realloc(s->smp, ncap * sizeof *np);
        if (!np) {
            s->err = VDI_ENC_ERR_NOMEM;
            return 0;
        }
        s->smp = np;
        s->scap = ncap;
    }
    p = &s->smp[s->ns++];
    p->front = front;
    p->back = back;
    p->len = length;
    p->r = r;
    p->g = g;
    p->b = b;
    p->alpha = alpha;
    return 1;
}

/* Runs of at least this many identical samples after the first are merged
 * in closed form (one expm1 instead of one test and update each). */
#define RUN_MIN 4

void vdi__segmenter_record(vdi_segmenter *s, vdi__recording *rec)
{
    s->rec = rec;
}

void vdi__segmenter_feed_hits(vdi_segmenter *s, const vdi__hit *hits, size_t n,
                              double dnear, double sc, double step)
{
    size_t j = 0, m, i;
    const double gamma = s->opt.gamma;
    ss cur = s->cur;
    int open = s->open;
    if (s->rec && !s->rec->failed && !vdi__record_ray(s->rec, hits, n, dnear, sc, step))
        s->rec->failed = 1;
    if (s->lref == 0.0)
        s->lref = step;
    while (j < n) {
        const int64_t k = hits[j].k;
        const float *e = hits[j].c;
        double tau, lo, hi;
        /* A run of touching, identical steps (a uniform region). */
        for (m = 1; j + m < n && hits[j + m].k == k + (int64_t)m &&
                    memcmp(hits[j + m].c, e, sizeof hits[j].c) == 0;
             m++)
            ;
        if (j > 0 && k != hits[j - 1].k + 1 && open) {
            close_cur(s, &cur);   /* empty space between the two */
            open = 0;
        }
        if (s->buffered)
            for (i = 0; i < m; i++)
                if (!buffer_sample(s, dnear + (double)(k + (int64_t)i) * sc,
                                   dnear + (double)(k + (int64_t)i + 1) * sc, step, e[0], e[1],
                                   e[2], e[3]))
                    break;
        if (s->err != VDI_ENC_OK)
            break;
        sample_bounds(s, gamma, step, e[3], &tau, &lo, &hi);
        feed_known(s, &cur, &open, gamma, dnear + (double)k * sc, dnear + (double)(k + 1) * sc,
                   step, e[0], e[1], e[2], e[3], tau, lo, hi);
        if (m - 1 >= RUN_MIN && gamma > 0.0) {
            /* The first sample of the run is now in the open supersegment,
             * so the rest all join it (Eq. 5): adding a sample moves the
             * running colour and optical depth per length towards the
             * sample's own, so its distance only shrinks, and a supersegment
             * of that sample alone is at distance 0 < gamma. Composite the
             * m - 1 samples at once: 1 - (1 - alpha)^(m-1) = -expm1(-(m-1) tau). */
            double q = (double)(m - 1), w = (1.0 - cur.a) * -expm1(-q * tau);
            cur.cr += w * e[0];
            cur.cg += w * e[1];
            cur.cb += w * e[2];
            cur.a += w;
            cur.tau += q * tau;
            cur.len += q * step;
            cur.back = dnear + (double)(k + (int64_t)m) * sc;
        } else {
            for (i = 1; i < m; i++)
                feed_known(s, &cur, &open, gamma, dnear + (double)(k + (int64_t)i) * sc,
                           dnear + (double)(k + (int64_t)i + 1) * sc, step, e[0], e[1], e[2],
                           e[3], tau, lo, hi);
        }
        j += m;
    }
    s->cur = cur;
    s->open = open;
}

vdi_enc_result vdi_segmenter_push(vdi_segmenter *s, double front, double back,
                                  double length, float r, float g, float b,
                                  float alpha)
{
    if (s->buffered && alpha > 0.0f &&
        !buffer_sample(s, front, back, length, r, g, b, alpha > 1.0f ? 1.0f : alpha))
        return s->err;
    feed(s, s->opt.gamma, front, back, length, r, g, b, alpha);
    return s->err;
}

/* Re-runs Alg. 1 over the buffered samples at another gamma. Buffered
 * samples are the non-empty ones; a gap shows as back != next front. */
static uint32_t resegment(vdi_segmenter *s, double gamma)
{
    size_t i;
    s->open = 0;
    s->n = 0;
    for (i = 0; i < s->ns; i++) {
        const sample *p = &s->smp[i];
        if (i > 0 && s->smp[i - 1].back != p->front)
            close_open(s);
        feed(s, gamma, p->front, p->back, p->len, p->r, p->g, p->b, p->alpha);
    }
    close_open(s);
    return s->n;
}

/* Composites b behind a (a in place). */
static void merge_into(ss *a, const ss *b)
{
    double t = 1.0 - a->a;
    a->cr += t * b->cr;
    a->cg += t * b->cg;
    a->cb += t * b->cb;
    a->a += t * b->a;
    a->tau += b->tau;
    a->back = b->back;
    a->len += b->len;
}

/* Eq. 5 distance of two neighbours; a gap between them costs 1 more, so
 * that touching pairs are merged before empty space is bridged. */
static double pair_cost(const ss *a, const ss *b, double lref)
{
    double d = 0.0, e;
    double ia = a->a > 0.0 ? 1.0 / a->a : 0.0, ib = b->a > 0.0 ? 1.0 / b->a : 0.0;
    e = fabs(a->cr * ia - b->cr * ib); if (e > d) d = e;
    e = fabs(a->cg * ia - b->cg * ib); if (e > d) d = e;
    e = fabs(a->cb * ia - b->cb * ib); if (e > d) d = e;
    e = fabs(alpha_hat(a->tau, a->len, lref) - alpha_hat(b->tau, b->len, lref));
    if (e > d) d = e;
    return d + (a->back != b->front ? 1.0 : 0.0);
}

/* VDI_CAP_MERGE: greedily merges the cheapest neighbouring pair until the
 * list fits k. O(n (n - k)), only for lists over the cap. */
static void cap_merge(vdi_segmenter *s, uint32_t k)
{
    while (s->n > k) {
        uint32_t i, best = 0;
        double bc = INFINITY;
        for (i = 0; i + 1 < s->n; i++) {
            double c = pair_cost(&s->list[i], &s->list[i + 1], s->lref);
            if (c < bc) {
                bc = c;
                best = i;
            }
        }
        merge_into(&s->list[best], &s->list[best + 1]);
        memmove(&s->list[best + 1], &s->list[best + 2],
                (size_t)(s->n - best - 2) * sizeof *s->list);
        s->n--;
    }
}

/* The paper's smearing: the k-th supersegment swallows the rest. */
static void cap_smear(vdi_segmenter *s, uint32_t k)
{
    uint32_t i;
    for (i = k; i < s->n; i++)
        merge_into(&s->list[k - 1], &s->list[i]);
    s->n = k;
}

/* Smallest gamma in [lo, 1] (to 2^-12) whose list fits k; falls back to
 * merging when even gamma just above 1 (every touching pair merges: colour
 * and alpha_hat differ by at most 1) does not fit. */
static void bisect_gamma(vdi_segmenter *s, double lo, uint32_t k)
{
    const double top = 1.0 + 1e-6;
    double hi = top;
    int it;
    if (resegment(s, top) > k) {
        cap_merge(s, k);
        return;
    }
    for (it = 0; it < 12 && hi - lo > 1.0 / 4096.0; it++) {
        double mid = 0.5 * (lo + hi);
        if (resegment(s, mid) <= k)
            hi = mid;
        else
            lo = mid;
    }
    resegment(s, hi);
}

vdi_enc_result vdi__segmenter_finish(vdi_segmenter *s, uint32_t *count)
{
    uint32_t k = s->opt.max_per_list;
    close_open(s);
    if (s->err == VDI_ENC_OK) {
        if (s->opt.per_ray_budget > 0) {
            /* Budget per ray: the smallest gamma that fits the budget, from 0. */
            uint32_t kb = s->opt.per_ray_budget < k ? s->opt.per_ray_budget : k;
            if (resegment(s, 0.0) > kb)
                bisect_gamma(s, 0.0, kb);
        } else if (s->n > k) {
            /* Unbuffered (K = 65535, the list folded at the format's
             * bound) there are no samples to re-segment: merge instead. */
            if (s->opt.cap == VDI_CAP_RESEGMENT && s->buffered)
                bisect_gamma(s, s->opt.gamma, k);
            else if (s->opt.cap == VDI_CAP_SMEAR)
                cap_smear(s, k);
            else
                cap_merge(s, k);
        }
    }
    *count = s->err == VDI_ENC_OK ? s->n : 0;
    return s->err;
}

void vdi__segmenter_emit(const vdi_segmenter *s, vdi_segment *dst)
{
    uint32_t i;
    for (i = 0; i < s->n; i++) {
        const ss *p = &s->list[i];
        vdi_segment *o = &dst[i];
        double inv = p->a > 0.0 ? 1.0 / p->a : 0.0;
        /* Alg. 1 line 9: stored colour is non-premultiplied; the clamps
         * only catch rounding of the division. */
        o->front = (float)p->front;
        o->back = (float)p->back;
        o->r = (float)(p->cr * inv < 1.0 ? p->cr * inv : 1.0);
        o->g = (float)(p->cg * inv < 1.0 ? p->cg * inv : 1.0);
        o->b = (float)(p->cb * inv < 1.0 ? p->cb * inv : 1.0);
        o->a = (float)(p->a < 1.0 ? p->a : 1.0);
    }
}

vdi_enc_result vdi_segmenter_end(vdi_segmenter *s, const vdi_segment **segs,
                                 uint32_t *count)
{
    uint32_t n;
    vdi_enc_result r = vdi__segmenter_finish(s, &n);
    *segs = NULL;
    *count = 0;
    if (r != VDI_ENC_OK)
        return r;
    if (n > s->out_cap) {
        vdi_segment *no = (vdi_segment *)realloc(s->out, (size_t)n * sizeof *no);
        if (!no)
            return VDI_ENC_ERR_NOMEM;
        s->out = no;
        s->out_cap = n;
    }
    vdi__segmenter_emit(s, s->out);
    *segs = s->out;
    *count = n;
    return VDI_ENC_OK;
}
