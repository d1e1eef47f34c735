/* preint.c — the pieces of a transfer function for its exact evaluation and
 * pre-integration (preint.h), and the segments that reach infinite
 * extinction. */
#include "preint.h"

#include <stdlib.h>
#include <string.h>

#define GRID_MAX 4096u   /* cells of the piece index: one lookup and a short walk */

/* K_p and E_p over a whole piece (v = its width). */
static void piece_total(const vdi__piece *p, double w, double *kw, double ew[3])
{
    double eps = p->beta * w, l = 0.0, psi = 0.0, chi = 0.0, kp, jp;
    int j;
    if (p->opaque || w == 0.0) {
        *kw = 0.0;
        ew[0] = ew[1] = ew[2] = 0.0;
        return;
    }
    if (eps < -1.0)
        eps = -1.0;
    if (eps != 0.0)
        l = log1p(eps);
    if (p->beta != 0.0)
        vdi__preint_psichi(eps, l, &psi, &chi);
    kp = w * (p->ka - psi);
    jp = w * w * (0.5 * p->ka - chi);
    *kw = kp;
    for (j = 0; j < 3; j++)
        ew[j] = p->ca[j] * kp + p->n[j] * jp;
}

/* A constant piece beyond an end point, anchored at it. */
static void end_piece(vdi__piece *p, const vdi_tf_point *q, double x0, double x1, double sgn)
{
    memset(p, 0, sizeof *p);
    p->x0 = x0;
    p->x1 = x1;
    p->xa = q->value;
    p->sgn = sgn;
    p->aa = q->opacity;
    p->ca[0] = q->r;
    p->ca[1] = q->g;
    p->ca[2] = q->b;
    p->opaque = q->opacity >= 1.0f;
    p->xone = NAN;
    p->ka = p->opaque ? INFINITY : -log1p(-(double)q->opacity);
}

/* One linear side of a midpoint-rule cell (preint.h): x in [xa, xb], f in
 * [fa, fb], inside piece i; its node at f = 0 and slope in f in a[0..7]. In
 * a piece, colour is linear (exact up to float rounding) and the step
 * opacity alpha = 1 - y^s (y = 1 - a linear in x, s = step_vox) has
 * |alpha''| = s |s - 1| y^(s-2) m^2, monotone in y: linear interpolation
 * over width w errs by at most w^2 / 8 times its larger value at the two
 * ends. 0 where that exceeds VDI__MID_TOL or opacity reaches 1 (y = 0). */
static int mid_side(const vdi__preint *pi, uint32_t i, double xa, double xb, double fa,
                    double fb, float a[8])
{
    const vdi__piece *p = &pi->p[i];
    const double s = pi->step_vox;
    float va[4], vb[4];
    int j;
    if (!p->opaque) {
        double y0 = 1.0 - (p->aa + p->m * (xa - p->xa) * p->sgn);
        double y1 = 1.0 - (p->aa + p->m * (xb - p->xa) * p->sgn);
        double ym = y0 < y1 ? y0 : y1, yM = y0 < y1 ? y1 : y0, d2;
        if (!(ym > 0.0) || xa == p->xone || xb == p->xone)
            return 0;
        d2 = s * fabs(s - 1.0) * (s < 2.0 ? pow(ym, s - 2.0) : pow(yM, s - 2.0)) * p->m * p->m;
        if ((xb - xa) * (xb - xa) / 8.0 * d2 > VDI__MID_TOL)
            return 0;
    }
    vdi__preint_mid(pi, xa, i, va);
    vdi__preint_mid(pi, xb, i, vb);
    for (j = 0; j < 4; j++) {
        double slope = fb > fa ? ((double)vb[j] - va[j]) / (fb - fa) : 0.0;
        a[j] = (float)(va[j] - fa * slope);
        a[4 + j] = (float)slope;
    }
    return 1;
}

/* The piece that holds x's neighbourhood above (x inside a piece: its own). */
static uint32_t piece_of(const vdi__preint *pi, double x)
{
    return vdi__preint_piece(pi, &x);
}

/* The midpoint rule's table (preint.h): each cell over the closed interval
 * [x0, x1], one linear side where it holds no control point, two where it
 * holds one, exact otherwise or where a side errs by more than
 * VDI__MID_TOL (mid_side). */
static int mid_table(vdi__preint *pi)
{
    double w;
    uint32_t c, nsplit = 0;
    pi->mcell = (float (*)[8])calloc(VDI__MID_N + 1, sizeof *pi->mcell);
    pi->mpiece = (int32_t *)malloc((VDI__MID_N + 1) * sizeof *pi->mpiece);
    pi->msplit = (struct vdi__split *)calloc(pi->np, sizeof *pi->msplit);
    if (!pi->mcell || !pi->mpiece || !pi->msplit)
        return 0;
    w = (pi->xhi - pi->xlo) / VDI__MID_N;
    pi->mscale = w > 0.0 ? 1.0 / w : 0.0;
    pi->mg_a = pi->norm_scale * pi->mscale;
    pi->mg_b = (-pi->norm_lo * pi->norm_scale - pi->xlo) * pi->mscale;
    for (c = 0; c <= VDI__MID_N; c++) {
        /* cell N is xhi alone: a value at the top of the range */
        double x0 = c < VDI__MID_N ? pi->xlo + (double)c * w : pi->xhi;
        double x1 = c + 1 < VDI__MID_N ? pi->xlo + (double)(c + 1) * w : pi->xhi, xs = 0.0;
        uint32_t i = piece_of(pi, x0), ncp = 0, lo = 0;
        int32_t id = -1;
        /* control points in [x0, x1): one at x0 splits the cell there too,
         * since x0 itself is the lower piece's (vdi__preint_piece) */
        for (; pi->p[i].x1 < x1; i++)
            if (pi->p[i].x1 >= x0) {
                ncp++;
                xs = pi->p[i].x1;
                lo = i;
            }
        if (ncp == 0) {
            uint32_t pm = piece_of(pi, 0.5 * (x0 + x1));
            if (mid_side(pi, pm, x0, x1, 0.0, 1.0, pi->mcell[c]))
                id = (int32_t)pm;
        } else if (ncp == 1) {
            struct vdi__split *sp = &pi->msplit[nsplit];   /* one per control point at most */
            sp->f = (xs - x0) * pi->mscale;
            sp->x = xs;
            sp->lo = lo;
            sp->hi = lo + 1;
            if (mid_side(pi, lo, x0, xs, 0.0, sp->f, pi->mcell[c]) &&
                mid_side(pi, lo + 1, xs, x1, sp->f, 1.0, sp->side))
                id = -2 - (int32_t)nsplit++;
        }
        pi->mpiece[c] = id;
    }
    return 1;
}

int vdi__preint_init(vdi__preint *pi, const vdi_tf *tf, double vmin, double vmax,
                     double step_vox)
{
    const vdi_tf_point *q = tf->points;
    uint32_t n = tf->count, i, j;
    double kcur = 0.0, ecur[3] = { 0.0, 0.0, 0.0 }, range, xv0, xv1;
    memset(pi, 0, sizeof *pi);
    pi->step_vox = step_vox;
    if (tf->data_units) {
        pi->norm_lo = 0.0;
        pi->norm_scale = 1.0;
    } else {
        pi->norm_lo = vmin;
        pi->norm_scale = vmax > vmin ? 1.0 / (vmax - vmin) : 0.0;
    }
    if (n == 0) {
        /* vdi_tf_eval's convention: no points, no colour, no opacity. */
        static const vdi_tf_point none = { 0.0, 0.0f, 0.0f, 0.0f, 0.0f };
        q = &none;
        n = 1;
    }
    pi->np = n + 1;
    pi->p = (vdi__piece *)calloc(pi->np, sizeof *pi->p);
    pi->opq_before = (uint32_t *)calloc(pi->np + 1, sizeof *pi->opq_before);
    pi->zrun = (int32_t *)calloc(pi->np, sizeof *pi->zrun);
    range = q[n - 1].value - q[0].value;
    pi->ngrid = n > 1 ? GRID_MAX : 1;
    pi->grid = (uint32_t *)calloc(pi->ngrid, sizeof *pi->grid);
    if (!pi->p || !pi->opq_before || !pi->zrun || !pi->grid) {
        vdi__preint_free(pi);
        return 0;
    }
    end_piece(&pi->p[0], &q[0], -INFINITY, q[0].value, -1.0);
    for (i = 1; i < n; i++) {
        vdi__piece *p = &pi->p[i];
        const vdi_tf_point *a = &q[i - 1], *b = &q[i];
        double w = b->value - a->value, kw, ew[3];
        int lo_first = a->opacity <= b->opacity;
        const vdi_tf_point *an = lo_first ? a : b, *far = lo_first ? b : a;
        p->x0 = a->value;
        p->x1 = b->value;
        p->xa = an->value;
        p->sgn = lo_first ? 1.0 : -1.0;
        p->opaque = a->opacity >= 1.0f && b->opacity >= 1.0f;
        p->xone = far->opacity >= 1.0f ? far->value : NAN;
        p->aa = an->opacity;
        p->m = ((double)far->opacity - an->opacity) / w;
        p->ka = p->opaque ? INFINITY : -log1p(-p->aa);
        p->beta = p->opaque ? 0.0 : -p->m / (1.0 - p->aa);
        p->ca[0] = an->r;
        p->ca[1] = an->g;
        p->ca[2] = an->b;
        p->n[0] = ((double)far->r - an->r) / w;
        p->n[1] = ((double)far->g - an->g) / w;
        p->n[2] = ((double)far->b - an->b) / w;
        piece_total(p, w, &kw, ew);
        p->k0 = kcur;
        p->kw = kw;
        for (j = 0; j < 3; j++) {
            p->e0[j] = ecur[j];
            p->ew[j] = ew[j];
        }
        kcur += kw;
        for (j = 0; j < 3; j++)
            ecur[j] += ew[j];
    }
    end_piece(&pi->p[n], &q[n - 1], q[n - 1].value, INFINITY, 1.0);
    pi->p[n].k0 = kcur;
    memcpy(pi->p[n].e0, ecur, sizeof ecur);
    for (i = 0; i < pi->np; i++) {
        const vdi__piece *p = &pi->p[i];
        int zero = !p->opaque && p->aa == 0.0 && p->m == 0.0;
        pi->opq_before[i + 1] = pi->opq_before[i] + (uint32_t)p->opaque;
        pi->zrun[i] = !zero ? -1 : i > 0 && pi->zrun[i - 1] >= 0 ? pi->zrun[i - 1] : (int32_t)i;
    }
    /* The piece index: cell c starts at g0 + c / gscale; its entry is the
     * first piece that ends at or after half a cell before that, so rounding
     * of the cell never starts the walk past the right piece. */
    pi->g0 = q[0].value;
    pi->gscale = range > 0.0 ? (double)pi->ngrid / range : 0.0;
    for (i = 0, j = 0; i < pi->ngrid; i++) {
        double start = range > 0.0 ? pi->g0 + ((double)i - 0.5) / pi->gscale : pi->g0;
        while (pi->p[j].x1 < start)
            j++;
        pi->grid[i] = j;
    }
    /* Values outside the volume's range come only from non-finite data. */
    xv0 = (vmin - pi->norm_lo) * pi->norm_scale;
    xv1 = (vmax - pi->norm_lo) * pi->norm_scale;
    pi->xlo = isfinite(xv0) && xv0 < q[0].value ? xv0 : q[0].value;
    pi->xhi = isfinite(xv1) && xv1 > q[n - 1].value ? xv1 : q[n - 1].value;
    if (!mid_table(pi)) {
        vdi__preint_free(pi);
        return 0;
    }
    return 1;
}

uint32_t vdi__preint_mid_exact(const vdi__preint *pi, double x, float out[4])
{
    uint32_t i = vdi__preint_piece(pi, &x);
    vdi__preint_mid(pi, x, i, out);
    return i;
}

void vdi__preint_free(vdi__preint *pi)
{
    free(pi->p);
    free(pi->opq_before);
    free(pi->zrun);
    free(pi->grid);
    free(pi->mcell);
    free(pi->mpiece);
    free(pi->msplit);
    memset(pi, 0, sizeof *pi);
}

int32_t vdi__preint_zone(const vdi__preint *pi, double lo, double hi)
{
    vdi__tfpt a, b;
    int32_t z;
    if (!(lo <= hi))
        return -1;
    vdi__preint_at(pi, (lo - pi->norm_lo) * pi->norm_scale, &a);
    vdi__preint_at(pi, (hi - pi->norm_lo) * pi->norm_scale, &b);
    z = pi->zrun[a.piece];
    return z >= 0 && pi->zrun[b.piece] == z ? z : -1;
}

/* A segment that reaches infinite extinction: opaque, with the colour of
 * the point where it enters the opaque part, over what the segment emits
 * (pre-integrated, as in vdi__preint_segment) before it. */
void vdi__preint_opaque(const vdi__preint *pi, const vdi__tfpt *f, const vdi__tfpt *b,
                        double len, float out[4])
{
    double dx = b->x - f->x, xe = b->x, dk, apre, c, de[3];
    vdi__tfpt e;
    uint32_t i;
    int j;
    out[3] = 1.0f;
    if (f->opq) {
        memcpy(out, f->c, sizeof f->c);
        return;
    }
    if (dx > 0.0) {
        for (i = f->piece + 1; i <= b->piece; i++)
            if (pi->p[i].opaque) {
                xe = pi->p[i].x0;
                break;
            }
    } else {
        for (i = f->piece; i-- > b->piece;)
            if (pi->p[i].opaque) {
                xe = pi->p[i].x1;
                break;
            }
    }
    vdi__preint_at(pi, xe, &e);
    dk = e.x != f->x ? vdi__preint_between(pi, f, &e, de) : 0.0;
    apre = dk > 0.0 ? -expm1(-len * dk / fabs(dx)) : 0.0;
    for (j = 0; j < 3; j++) {
        c = apre > 0.0 ? de[j] / dk : 0.0;
        c = c < 0.0 ? 0.0 : c > 1.0 ? 1.0 : c;   /* rounding */
        c = apre * c + (1.0 - apre) * e.c[j];
        out[j] = (float)(c < 0.0 ? 0.0 : c > 1.0 ? 1.0 : c);
    }
}
