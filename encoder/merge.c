/* merge.c — partial VDIs of disjoint bricks into one VDI (spec §15), one
 * implementation for `vdi merge` (whole files) and vdi-mpi (per tile).
 *
 * Per pixel the bricks' lists are interleaved by depth. Bricks are disjoint
 * boxes, so their pieces do not overlap along a ray; pieces of different
 * bricks that touch (the back code of one is the front code of the next:
 * the raycaster gives touching samples bit-identical depths, spec §15.3)
 * are merged again when they pass Eq. 5 against each other, as the
 * single-process segmenter would have merged the samples on both sides of
 * the face. Pieces of one brick are never merged with each other: its
 * segmenter already decided. Early ray termination drops what lies behind
 * an accumulated opacity of at least `ert`, and the cap K merges the most
 * similar neighbours as VDI_CAP_MERGE does. A piece that is not merged
 * keeps its codes bit for bit; a merged one is composited in double from
 * its pieces' decoded values (Eq. 4) and encoded again (spec §6, §7). */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct piece {
    vdi_qsegment q;
    uint32_t src, idx;
} piece;

/* A supersegment of the merged list, in decoded form. */
typedef struct run {
    uint16_t qfront, qback;
    vdi_qsegment q;          /* the codes when unchanged */
    double front, back, r, g, b, a;
    uint32_t last_src;
    int changed;
} run;

struct vdi_merger {
    vdi_header h;
    double inv[16];
    vdi_partial p;
    piece *pc;
    run *rn;
    vdi_qsegment *out;
    size_t cap;              /* entries of pc, rn and out */
    double *asrc;            /* per brick: its own accumulated opacity */
    size_t nsrc;
};

vdi_enc_result vdi_merger_create(const vdi_header *h, const vdi_partial *p,
                                 vdi_merger **out)
{
    vdi_merger *m;
    double pv[16];
    if (!h || !p || !out || !(p->sample_length > 0.0) || !(p->ert > 0.0 && p->ert <= 1.0) ||
        !(p->gamma >= 0.0))
        return VDI_ENC_ERR_ARG;
    m = (vdi_merger *)calloc(1, sizeof *m);
    if (!m)
        return VDI_ENC_ERR_NOMEM;
    m->h = *h;
    m->p = *p;
    vdi_mat4_mul(h->proj, h->view, pv);
    if (!vdi_mat4_invert(pv, m->inv)) {
        free(m);
        return VDI_ENC_ERR_ARG;
    }
    *out = m;
    return VDI_ENC_OK;
}

void vdi_merger_destroy(vdi_merger *m)
{
    if (!m)
        return;
    free(m->pc);
    free(m->rn);
    free(m->out);
    free(m->asrc);
    free(m);
}

static int grow(vdi_merger *m, size_t n)
{
    size_t ncap = m->cap ? m->cap : 64;
    piece *pc;
    run *rn;
    vdi_qsegment *o;
    if (n <= m->cap)
        return 1;
    while (ncap < n)
        ncap *= 2;
    pc = (piece *)realloc(m->pc, ncap * sizeof *pc);
    if (pc)
        m->pc = pc;
    rn = (run *)realloc(m->rn, ncap * sizeof *rn);
    if (rn)
        m->rn = rn;
    o = (vdi_qsegment *)realloc(m->out, ncap * sizeof *o);
    if (o)
        m->out = o;
    if (!pc || !rn || !o)
        return 0;
    m->cap = ncap;
    return 1;
}

static int piece_cmp(const void *a, const void *b)
{
    const piece *x = (const piece *)a, *y = (const piece *)b;
    if (x->q.front != y->q.front)
        return x->q.front < y->q.front ? -1 : 1;
    if (x->q.back != y->q.back)
        return x->q.back < y->q.back ? -1 : 1;
    if (x->src != y->src)
        return x->src < y->src ? -1 : 1;
    return x->idx < y->idx ? -1 : x->idx > y->idx;
}

/* Eq. 5/6: the opacity over the reference length lref (in planar depth)
 * of a run of opacity a over [front, back]. */
static double alpha_hat(const run *r, double lref)
{
    double len = r->back - r->front;
    if (r->a >= 1.0)
        return 1.0;
    if (!(len > 0.0))
        return r->a;   /* no length to correct for: the run's own opacity */
    return -expm1(lref / len * log1p(-r->a));
}

/* The distance of Eq. 5 between two runs. */
static double eq5(const run *x, const run *y, double lref)
{
    double d = fabs(x->r - y->r), e;
    e = fabs(x->g - y->g);
    if (e > d) d = e;
    e = fabs(x->b - y->b);
    if (e > d) d = e;
    e = fabs(alpha_hat(x, lref) - alpha_hat(y, lref));
    return e > d ? e : d;
}

/* y composited behind x, into x (Eq. 4, premultiplied in double). */
static void absorb(run *x, const run *y)
{
    double a = x->a + y->a - x->a * y->a;
    double w = (1.0 - x->a) * y->a;
    if (a > 0.0) {
        x->r = (x->a * x->r + w * y->r) / a;
        x->g = (x->a * x->g + w * y->g) / a;
        x->b = (x->a * x->b + w * y->b) / a;
    }
    x->a = a;
    x->back = y->back;
    x->qback = y->qback;
    x->last_src = y->last_src;
    x->changed = 1;
}

static void decode(const vdi_header *h, const piece *p, run *r)
{
    r->q = p->q;
    r->qfront = p->q.front;
    r->qback = p->q.back;
    r->front = vdi_depth_decode(h, p->q.front);
    r->back = vdi_depth_decode(h, p->q.back);
    r->r = vdi_colour_decode(p->q.r);
    r->g = vdi_colour_decode(p->q.g);
    r->b = vdi_colour_decode(p->q.b);
    r->a = vdi_alpha_decode(p->q.a);
    r->last_src = p->src;
    r->changed = 0;
}

/* Early ray termination inside a piece whose own brick did not end its
 * ray there: the single-process raycaster stopped at the sample where the
 * opacity accumulated over every brick reached ert, so the piece is cut
 * after the first of its samples (of planar length lref) at which it does,
 * modelling its optical depth as uniform along it: with T0 the
 * transmittance in front, T0 (1 - a)^(m / ns) <= 1 - ert. */
static void cut_at_ert(const vdi_header *h, run *r, double T0, double ert, double lref)
{
    double ns = floor((r->back - r->front) / lref + 0.5), f, m, back;
    uint16_t code;
    if (!(ns >= 2.0) || r->a >= 1.0 || !(T0 > 1.0 - ert))
        return;
    f = log((1.0 - ert) / T0) / log1p(-r->a);
    m = ceil(f * ns - 1e-9);
    if (!(m >= 1.0))
        m = 1.0;
    if (m >= ns)
        return;
    back = r->front + m * lref;
    code = vdi_depth_encode(h, back);
    if (code <= r->qfront || code >= r->qback)
        return;
    r->a = -expm1(m / ns * log1p(-r->a));
    r->back = back;
    r->qback = code;
    r->changed = 1;
}

/* The planar-depth length of the reference sample at pixel (x, y): the
 * step along the pixel-centre ray times its cosine to the view axis. */
static double ref_length(const vdi_merger *m, uint32_t x, uint32_t y)
{
    double o[3], d[3], len, c = 1.0;
    if (m->h.projection != VDI_ORTHOGRAPHIC &&
        vdi_pixel_ray(m->inv, m->h.width, m->h.height, x, y, o, d, &len))
        c = -(d[0] * m->h.view[2] + d[1] * m->h.view[6] + d[2] * m->h.view[10]);
    return m->p.sample_length * c;
}

vdi_enc_result vdi_merge_pixel(vdi_merger *m, uint32_t x, uint32_t y,
                               const vdi_qsegment *const *lists, const uint32_t *counts,
                               uint32_t n, const vdi_qsegment **out, uint32_t *nout)
{
    size_t total = 0, np = 0, nr = 0, i;
    uint32_t s, j;
    double A = 0.0, lref, ert;
    run cur;
    int open = 0, mixed = 0;
    if (!m || (n && (!lists || !counts)) || !out || !nout)
        return VDI_ENC_ERR_ARG;
    for (s = 0; s < n; s++)
        total += counts[s];
    if (!grow(m, total + 1))
        return VDI_ENC_ERR_NOMEM;
    if (n > m->nsrc) {
        double *a = (double *)realloc(m->asrc, n * sizeof *a);
        if (!a)
            return VDI_ENC_ERR_NOMEM;
        m->asrc = a;
        m->nsrc = n;
    }
    for (s = 0; s < n; s++)
        m->asrc[s] = 0.0;
    for (s = 0; s < n; s++)
        for (j = 0; j < counts[s]; j++) {
            m->pc[np].q = lists[s][j];
            m->pc[np].src = s;
            m->pc[np].idx = j;
            np++;
        }
    qsort(m->pc, np, sizeof *m->pc, piece_cmp);
    lref = ref_length(m, x, y);
    ert = m->p.ert;
    memset(&cur, 0, sizeof cur);
    /* A: the opacity composited over all pieces so far (compositing is
     * associative, so it does not depend on how they are grouped). While
     * every piece so far is one brick's, that brick's raycaster applied
     * early ray termination itself, in float: the merge applies it only
     * once pieces of two bricks are in A. */
    for (i = 0; i < np; i++) {
        const piece *pc = &m->pc[i];
        double as;
        run nx;
        if (i > 0 && pc->src != m->pc[0].src)
            mixed = 1;
        if (mixed && A >= ert)
            break;
        decode(&m->h, pc, &nx);
        as = m->asrc[pc->src] + (1.0 - m->asrc[pc->src]) * nx.a;
        m->asrc[pc->src] = as;
        /* A brick whose own ray ended here (its last piece, at its own ert
         * up to the opacity code's 2.2 % in optical depth) is exact. */
        if (mixed && A + (1.0 - A) * nx.a >= ert &&
            !(pc->idx + 1 == counts[pc->src] && as >= 1.0 - 2.0 * (1.0 - ert)))
            cut_at_ert(&m->h, &nx, 1.0 - A, ert, lref);
        A += (1.0 - A) * nx.a;
        if (open && nx.qfront == cur.qback && nx.last_src != cur.last_src &&
            eq5(&cur, &nx, lref) < m->p.gamma) {
            absorb(&cur, &nx);   /* Eq. 5 across a brick face */
            continue;
        }
        if (open)
            m->rn[nr++] = cur;
        cur = nx;
        open = 1;
    }
    if (open)
        m->rn[nr++] = cur;
    /* The cap: merge the most similar neighbours (VDI_CAP_MERGE); a pair
     * with a gap between costs 1 more, so gaps close last. */
    while (m->p.max_per_list && nr > m->p.max_per_list) {
        size_t best = 0;
        double bc = INFINITY;
        for (i = 0; i + 1 < nr; i++) {
            double c = eq5(&m->rn[i], &m->rn[i + 1], lref) +
                       (m->rn[i].qback == m->rn[i + 1].qfront ? 0.0 : 1.0);
            if (c < bc) {
                bc = c;
                best = i;
            }
        }
        absorb(&m->rn[best], &m->rn[best + 1]);
        memmove(&m->rn[best + 1], &m->rn[best + 2], (nr - best - 2) * sizeof *m->rn);
        nr--;
    }
    if (nr > 65535)
        return VDI_ENC_ERR_LIMIT;   /* the format's bound on a list */
    for (i = 0; i < nr; i++) {
        const run *r = &m->rn[i];
        if (!r->changed) {
            m->out[i] = r->q;
            continue;
        }
        m->out[i].front = r->qfront;
        m->out[i].back = r->qback;
        m->out[i].r = vdi_colour_encode(r->r);
        m->out[i].g = vdi_colour_encode(r->g);
        m->out[i].b = vdi_colour_encode(r->b);
        m->out[i].a = vdi_alpha_encode(r->a);
    }
    *out = m->out;
    *nout = (uint32_t)nr;
    return VDI_ENC_OK;
}

/* ---- the partial meta (spec §15.1) ------------------------------------- */

vdi_enc_result vdi_partial_set_meta(vdi_image *img, const vdi_partial *p)
{
    char buf[128];
    vdi_result r;
    if (!img || !p)
        return VDI_ENC_ERR_ARG;
    snprintf(buf, sizeof buf, "%u,%u,%u,%u,%u,%u", p->lo[0], p->lo[1], p->lo[2], p->hi[0],
             p->hi[1], p->hi[2]);
    r = vdi_image_set_meta(img, "brick", buf);
    snprintf(buf, sizeof buf, "%u,%u,%u", p->full[0], p->full[1], p->full[2]);
    if (r == VDI_OK)
        r = vdi_image_set_meta(img, "volume", buf);
    snprintf(buf, sizeof buf, "%.9g,%.9g", p->vmin, p->vmax);
    if (r == VDI_OK)
        r = vdi_image_set_meta(img, "range", buf);
    snprintf(buf, sizeof buf, "%.17g", p->sample_length);
    if (r == VDI_OK)
        r = vdi_image_set_meta(img, "sample-length", buf);
    snprintf(buf, sizeof buf, "%.9g", p->ert);
    if (r == VDI_OK)
        r = vdi_image_set_meta(img, "ert", buf);
    snprintf(buf, sizeof buf, "%u", p->max_per_list);
    if (r == VDI_OK)
        r = vdi_image_set_meta(img, "max-per-list", buf);
    return r == VDI_OK ? VDI_ENC_OK : r == VDI_ERR_NOMEM ? VDI_ENC_ERR_NOMEM : VDI_ENC_ERR_FORMAT;
}

static const char *meta_get(const vdi_meta *meta, size_t n, const char *key)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (strcmp(meta[i].key, key) == 0)
            return meta[i].value;
    return NULL;
}

/* n comma-separated numbers, nothing else. */
static int parse_list(const char *s, int n, double *v)
{
    int i;
    char *e;
    for (i = 0; i < n; i++) {
        v[i] = strtod(s, &e);
        if (e == s || !isfinite(v[i]) || (i < n - 1 && *e != ',') || (i == n - 1 && *e))
            return 0;
        s = e + 1;
    }
    return 1;
}

static int to_u32(const double *v, int n, uint32_t *out)
{
    int i;
    for (i = 0; i < n; i++) {
        if (!(v[i] >= 0.0 && v[i] <= 4294967295.0) || v[i] != floor(v[i]))
            return 0;
        out[i] = (uint32_t)v[i];
    }
    return 1;
}

vdi_enc_result vdi_partial_get_meta(const vdi_meta *meta, size_t n, const char *name,
                                    vdi_partial *p, vdi_enc_error *err)
{
    static const char *const keys[] = { "brick", "volume", "range", "sample-length", "ert",
                                        "max-per-list", "gamma" };
    static const int counts[] = { 6, 3, 2, 1, 1, 1, 1 };
    double v[6];
    uint32_t u[6];
    size_t k;
    if (!p || !name)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "partial: missing argument");
    memset(p, 0, sizeof *p);
    if (!meta_get(meta, n, "brick"))
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                             "%s: not a partial VDI (no meta key 'brick', spec §15.1)", name);
    for (k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        const char *s = meta_get(meta, n, keys[k]);
        if (!s || !parse_list(s, counts[k], v) ||
            (k < 2 && !to_u32(v, counts[k], u)) || (k == 5 && !to_u32(v, 1, u)))
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                                 "%s: meta key '%s' %s (spec §15.1)", name, keys[k],
                                 s ? "is malformed" : "is missing");
        switch (k) {
        case 0:
            memcpy(p->lo, u, 3 * sizeof *u);
            memcpy(p->hi, u + 3, 3 * sizeof *u);
            break;
        case 1: memcpy(p->full, u, 3 * sizeof *u); break;
        case 2: p->vmin = v[0]; p->vmax = v[1]; break;
        case 3: p->sample_length = v[0]; break;
        case 4: p->ert = v[0]; break;
        case 5: p->max_per_list = u[0]; break;
        default: p->gamma = v[0]; break;
        }
    }
    for (k = 0; k < 3; k++)
        if (!(p->lo[k] < p->hi[k] && p->hi[k] <= p->full[k]))
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                                 "%s: meta key 'brick' is not a box inside 'volume' (spec §15.1)",
                                 name);
    if (!(p->sample_length > 0.0) || !(p->ert > 0.0 && p->ert <= 1.0) || !(p->gamma >= 0.0))
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                             "%s: meta keys 'sample-length', 'ert' or 'gamma' out of range "
                             "(spec §15.1)", name);
    return VDI_ENC_OK;
}

void vdi_brick_order(const vdi_partial *p, size_t n, size_t *idx)
{
    size_t i, j;
    for (i = 0; i < n; i++)
        idx[i] = i;
    for (i = 1; i < n; i++)   /* insertion sort: stable, n is small */
        for (j = i; j > 0; j--) {
            const uint32_t *a = p[idx[j - 1]].lo, *b = p[idx[j]].lo;
            size_t t;
            if (a[2] < b[2] || (a[2] == b[2] && (a[1] < b[1] || (a[1] == b[1] && a[0] <= b[0]))))
                break;
            t = idx[j];
            idx[j] = idx[j - 1];
            idx[j - 1] = t;
        }
}

vdi_enc_result vdi_merge_meta(vdi_image *out, const vdi_image *first, size_t n)
{
    size_t i;
    char buf[32];
    vdi_result r = VDI_OK;
    if (!out || !first)
        return VDI_ENC_ERR_ARG;
    for (i = 0; i < first->meta_count && r == VDI_OK; i++)
        if (strcmp(first->meta[i].key, "brick") != 0)
            r = vdi_image_set_meta(out, first->meta[i].key, first->meta[i].value);
    snprintf(buf, sizeof buf, "%llu", (unsigned long long)n);
    if (r == VDI_OK)
        r = vdi_image_set_meta(out, "bricks", buf);
    return r == VDI_OK ? VDI_ENC_OK : r == VDI_ERR_NOMEM ? VDI_ENC_ERR_NOMEM : VDI_ENC_ERR_FORMAT;
}

/* ---- whole images (`vdi merge`) ---------------------------------------- */

static int same_camera(const vdi_header *a, const vdi_header *b)
{
    return a->projection == b->projection && memcmp(a->view, b->view, sizeof a->view) == 0 &&
           memcmp(a->proj, b->proj, sizeof a->proj) == 0 &&
           memcmp(a->bounds_min, b->bounds_min, sizeof a->bounds_min) == 0 &&
           memcmp(a->bounds_max, b->bounds_max, sizeof a->bounds_max) == 0 &&
           memcmp(a->up, b->up, sizeof a->up) == 0 && a->depth_near == b->depth_near &&
           a->depth_far == b->depth_far;
}

static int boxes_overlap(const vdi_partial *a, const vdi_partial *b)
{
    int i;
    for (i = 0; i < 3; i++)
        if (a->hi[i] <= b->lo[i] || b->hi[i] <= a->lo[i])
            return 0;
    return 1;
}

static int covers(const vdi_partial *p, size_t n, const uint32_t v[3])
{
    size_t i;
    for (i = 0; i < n; i++)
        if (v[0] >= p[i].lo[0] && v[0] < p[i].hi[0] && v[1] >= p[i].lo[1] &&
            v[1] < p[i].hi[1] && v[2] >= p[i].lo[2] && v[2] < p[i].hi[2])
            return 1;
    return 0;
}

/* A voxel no brick covers. The least corner of an uncovered region has
 * every coordinate 0 or some brick's hi, so those are the candidates. */
static int find_uncovered(const vdi_partial *p, size_t n, uint32_t v[3])
{
    size_t a, b, c;
    for (c = 0; c <= n; c++) {
        v[2] = c == n ? 0 : p[c].hi[2];
        if (v[2] >= p[0].full[2])
            continue;
        for (b = 0; b <= n; b++) {
            v[1] = b == n ? 0 : p[b].hi[1];
            if (v[1] >= p[0].full[1])
                continue;
            for (a = 0; a <= n; a++) {
                v[0] = a == n ? 0 : p[a].hi[0];
                if (v[0] < p[0].full[0] && !covers(p, n, v))
                    return 1;
            }
        }
    }
    return 0;
}

/* Meta keys that must agree, and what a disagreement means. */
static const struct {
    const char *key, *what;
} agree[] = {
    { "volume", "different volumes" },  { "source", "different volumes" },
    { "range", "different volumes (normalisation)" },
    { "tf", "different transfer functions" }, { "gamma", "different encodings" },
    { "step", "different encodings" }, { "sample-length", "different encodings" },
    { "ert", "different encodings" }, { "max-per-list", "different encodings" },
    { "shade", "different shading" },
};

static vdi_enc_result check_pair(const vdi_image *a, const vdi_image *b, const char *na,
                                 const char *nb, vdi_enc_error *err)
{
    size_t k;
    if (a->h.width != b->h.width || a->h.height != b->h.height ||
        a->h.tile_width != b->h.tile_width || a->h.tile_height != b->h.tile_height)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                             "%s and %s: different sizes (%ux%u, tiles %ux%u; %ux%u, tiles %ux%u)",
                             na, nb, a->h.width, a->h.height, a->h.tile_width, a->h.tile_height,
                             b->h.width, b->h.height, b->h.tile_width, b->h.tile_height);
    if (!same_camera(&a->h, &b->h))
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "%s and %s: different cameras (HEAD)", na,
                             nb);
    for (k = 0; k < sizeof agree / sizeof agree[0]; k++) {
        const char *x = meta_get(a->meta, a->meta_count, agree[k].key);
        const char *y = meta_get(b->meta, b->meta_count, agree[k].key);
        if ((x || y) && (!x || !y || strcmp(x, y) != 0))
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "%s and %s: %s (meta '%s': '%s', '%s')",
                                 na, nb, agree[k].what, agree[k].key, x ? x : "(none)",
                                 y ? y : "(none)");
    }
    return VDI_ENC_OK;
}

vdi_enc_result vdi_merge_images(const vdi_image *const *in, const char *const *names,
                                size_t n, vdi_image **out, vdi_enc_error *err)
{
    vdi_partial *p = NULL;
    size_t *idx = NULL, i, j;
    const vdi_qsegment **lists = NULL;
    uint32_t *counts = NULL;
    vdi_merger *m = NULL;
    vdi_image *img = NULL;
    vdi_enc_result r = VDI_ENC_OK;
    vdi_header h;
    uint64_t np, px, used = 0, cap = 0, vol = 0, full;
    vdi_qsegment *seg = NULL;

    if (!in || !names || !out || n == 0)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "merge: no inputs");
    *out = NULL;
    p = (vdi_partial *)calloc(n, sizeof *p);
    idx = (size_t *)calloc(n, sizeof *idx);
    lists = (const vdi_qsegment **)calloc(n, sizeof *lists);
    counts = (uint32_t *)calloc(n, sizeof *counts);
    if (!p || !idx || !lists || !counts) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "merge: out of memory");
        goto done;
    }
    for (i = 0; i < n && r == VDI_ENC_OK; i++) {
        r = vdi_partial_get_meta(in[i]->meta, in[i]->meta_count, names[i], &p[i], err);
        if (r == VDI_ENC_OK && !in[i]->qseg)
            r = vdi__enc_fail(err, VDI_ENC_ERR_ARG, "%s: no quantized form", names[i]);
    }
    if (r != VDI_ENC_OK)
        goto done;
    vdi_brick_order(p, n, idx);
    /* Everything against the first in the canonical order, so that the
     * message does not depend on the order of the arguments either. */
    for (i = 1; i < n && r == VDI_ENC_OK; i++)
        r = check_pair(in[idx[0]], in[idx[i]], names[idx[0]], names[idx[i]], err);
    for (i = 0; i < n && r == VDI_ENC_OK; i++)
        for (j = i + 1; j < n && r == VDI_ENC_OK; j++)
            if (boxes_overlap(&p[idx[i]], &p[idx[j]]))
                r = vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                                  "%s and %s: bricks overlap (%u,%u,%u,%u,%u,%u and "
                                  "%u,%u,%u,%u,%u,%u)", names[idx[i]], names[idx[j]],
                                  p[idx[i]].lo[0], p[idx[i]].lo[1], p[idx[i]].lo[2],
                                  p[idx[i]].hi[0], p[idx[i]].hi[1], p[idx[i]].hi[2],
                                  p[idx[j]].lo[0], p[idx[j]].lo[1], p[idx[j]].lo[2],
                                  p[idx[j]].hi[0], p[idx[j]].hi[1], p[idx[j]].hi[2]);
    if (r != VDI_ENC_OK)
        goto done;
    full = (uint64_t)p[0].full[0] * p[0].full[1] * p[0].full[2];
    for (i = 0; i < n; i++)
        vol += (uint64_t)(p[i].hi[0] - p[i].lo[0]) * (p[i].hi[1] - p[i].lo[1]) *
               (p[i].hi[2] - p[i].lo[2]);
    if (vol != full) {   /* disjoint, so fewer voxels than the volume */
        uint32_t v[3] = { 0, 0, 0 };
        find_uncovered(p, n, v);
        r = vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                          "%s and %s: a brick is missing (no input covers voxel %u,%u,%u "
                          "of %u,%u,%u)", names[idx[0]], names[idx[n - 1]], v[0], v[1], v[2],
                          p[0].full[0], p[0].full[1], p[0].full[2]);
        goto done;
    }

    h = in[idx[0]]->h;
    h.layout = 0;
    if (vdi_image_create(&h, NULL, &img) != VDI_OK ||
        vdi_merger_create(&h, &p[idx[0]], &m) != VDI_ENC_OK) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "merge: out of memory");
        goto done;
    }
    np = (uint64_t)h.width * h.height;
    img->offsets[0] = 0;
    for (px = 0; px < np && r == VDI_ENC_OK; px++) {
        const vdi_qsegment *o;
        uint32_t no;
        for (i = 0; i < n; i++) {
            const vdi_image *s = in[idx[i]];
            lists[i] = s->qseg + s->offsets[px];
            counts[i] = (uint32_t)(s->offsets[px + 1] - s->offsets[px]);
        }
        r = vdi_merge_pixel(m, (uint32_t)(px % h.width), (uint32_t)(px / h.width), lists,
                            counts, (uint32_t)n, &o, &no);
        if (r != VDI_ENC_OK) {
            r = vdi__enc_fail(err, r, "%s: pixel %llu: %s", names[idx[0]],
                              (unsigned long long)px,
                              r == VDI_ENC_ERR_LIMIT ? "the merged list exceeds 65535"
                                                     : "out of memory");
            break;
        }
        if (used + no > cap) {
            uint64_t ncap = cap ? 2 * cap : 65536;
            vdi_qsegment *ns;
            while (ncap < used + no)
                ncap *= 2;
            ns = ncap <= SIZE_MAX / sizeof *ns
                     ? (vdi_qsegment *)realloc(seg, (size_t)ncap * sizeof *ns) : NULL;
            if (!ns) {
                r = vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "merge: out of memory");
                break;
            }
            seg = ns;
            cap = ncap;
        }
        if (no)
            memcpy(seg + used, o, (size_t)no * sizeof *o);
        used += no;
        img->offsets[px + 1] = used;
    }
    if (r == VDI_ENC_OK) {
        /* The image was made with the default allocator: it frees seg. */
        if (!seg && !(seg = (vdi_qsegment *)malloc(sizeof *seg))) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "merge: out of memory");
            goto done;
        }
        img->qseg = seg;
        img->count = used;
        seg = NULL;
        r = vdi_merge_meta(img, in[idx[0]], n);
        if (r != VDI_ENC_OK)
            r = vdi__enc_fail(err, r, "merge: cannot set the meta");
    }
    if (r == VDI_ENC_OK) {
        *out = img;
        img = NULL;
    }
done:
    free(seg);
    vdi_image_destroy(img);
    vdi_merger_destroy(m);
    free(p);
    free(idx);
    free(lists);
    free(counts);
    return r;
}
