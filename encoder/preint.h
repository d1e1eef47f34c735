/* preint.h — the transfer function evaluated exactly, and pre-integrated
 * over a ray segment (Engel, Kraus, Ertl 2001), for the raycaster.
 *
 * The model (vdi_encoder.h, "Sampling"): along a segment of length L
 * (world units) between two samples the scalar is taken as linear from the
 * front value x_f to the back value x_b (in the TF's units). The TF is
 * piecewise linear in value: colour c(x), opacity per voxel a(x), hence the
 * extinction per voxel length kappa(x) = -log(1 - a(x)) (Eq. 2 in the limit
 * of thin samples). The segment's optical depth is exact,
 *     tau = (L / voxel) (K(x_b) - K(x_f)) / (x_b - x_f),  K(x) = int kappa,
 * its opacity alpha = 1 - exp(-tau), and its colour the emission-weighted
 * mean (E(x_b) - E(x_f)) / (K(x_b) - K(x_f)), E(x) = int c kappa: the
 * approximation of the paper's Eq. 8 that leaves out the attenuation inside
 * one segment (its error is O(alpha_segment) times the colour's change over
 * the segment). K and E are evaluated in closed form from the control points
 * (no table): a feature of any width contributes its exact integral.
 *
 * Within a piece, anchored at its end of lower opacity (so that y = 1 - a > 0
 * there), with v >= 0 the distance from the anchor, a = a_a + m v and
 * eps = -m v / y_a in [-1, 0]:
 *     K_p(v) = v (kappa_a - psi(eps)),   psi(e) = ((1+e) log1p(e) - e) / e
 *     J_p(v) = int_0^v u kappa du = v^2 (kappa_a / 2 - chi(e)),
 *              chi(e) = (((e^2-1)/2) log1p(e) - e^2/4 + e/2) / e^2
 *     E_p(v) = c_a K_p(v) + n J_p(v)      (c = c_a + n v)
 * psi and chi are computed from their series when |eps| < 1/16 (the closed
 * forms cancel there); pieces of constant opacity 1 are opaque (infinite
 * extinction) and a segment that reaches one is opaque, with the colour of
 * the point where it enters plus what the segment emits before it.
 *
 * The raycaster's midpoint rule (a step inside one piece or the next,
 * vdi_encoder.h "Sampling") takes the TF at one value: vdi__preint_mid
 * exactly, vdi__preint_mid_fast from a table with a stated bound (mid_table
 * in preint.c). */
#ifndef VDI_ENCODER_PREINT_H
#define VDI_ENCODER_PREINT_H

#include "internal.h"

#include <math.h>

typedef struct vdi__piece {
    double x0, x1;          /* the piece's values (-inf / +inf beyond the ends) */
    double xa;              /* its anchor: the end of lower opacity */
    double sgn;             /* +1 anchored at x0, -1 at x1 */
    double ka;              /* kappa at the anchor */
    double aa, m;           /* opacity at the anchor and its slope in v */
    double beta;            /* -m / (1 - aa) */
    double ca[3], n[3];     /* colour at the anchor and its slope in v */
    double kw, ew[3];       /* K_p and E_p over the whole piece (0 if opaque) */
    double k0, e0[3];       /* K and E at x0: the sums of the pieces before */
    double xone;            /* the end where opacity reaches 1, else NaN */
    int opaque;             /* constant opacity 1 */
} vdi__piece;

typedef struct vdi__preint {
    vdi__piece *p;
    uint32_t np;
    uint32_t *opq_before;   /* opaque pieces before piece i (np + 1 entries) */
    int32_t *zrun;          /* piece i's run of pieces of opacity 0: its first
                               piece; -1 when piece i has opacity somewhere */
    uint32_t *grid;         /* first piece of each grid cell over [x_first, x_last] */
    uint32_t ngrid;
    double g0, gscale;
    double xlo, xhi;        /* clamp of x (non-finite data) */
    double norm_lo, norm_scale; /* x = (value - norm_lo) * norm_scale */
    double step_vox;        /* L / voxel */
    /* The midpoint rule's table (vdi__preint_mid_fast): MID_N cells over
     * [xlo, xhi] and one for xhi itself. Cell c (x = xlo + (c + f) /
     * mscale, f in [0, 1]) holds, as node at f = 0 and slope in f, the
     * colour and step opacity of all of it, or of the part below its
     * control point when it holds one: mcell[c][0..3], [4..7], in piece
     * mpiece[c]. mpiece[c] <= -2: it holds one in [x0, x1) (at x0 too:
     * x0 itself is the lower piece's), at f = msplit[-2 - mpiece[c]].f,
     * and msplit holds the pieces and the part above it; -1: it holds
     * more than one, or linear interpolation of its opacity could err by
     * more than VDI__MID_TOL, and is evaluated exactly. */
    float (*mcell)[8];
    int32_t *mpiece;
    struct vdi__split {
        double f, x;        /* the control point: in the cell, in the TF's units */
        uint32_t lo, hi;    /* the pieces below and above it */
        float side[8];      /* above it, as mcell */
    } *msplit;
    double mscale;
    double mg_a, mg_b;      /* a sample value's cell: value mg_a + mg_b */
} vdi__preint;

#define VDI__MID_N 4096u
#define VDI__MID_TOL 1e-4   /* opacity; colour is linear in a cell: exact */

/* The TF at one value: what a segment needs from each of its ends. */
typedef struct vdi__tfpt {
    double x, v;            /* the value and its distance from the anchor */
    double kp, ep[3];       /* K_p, E_p of its piece */
    double eps;             /* -m v / y_a of the header comment (0: opaque) */
    float c[3];             /* point colour */
    uint32_t piece;
    int opq;                /* a(x) = 1 */
} vdi__tfpt;

/* Builds the pieces of tf over the volume's range [vmin, vmax] for segments
 * of step_vox voxels. 0 if out of memory. */
int vdi__preint_init(vdi__preint *pi, const vdi_tf *tf, double vmin, double vmax,
                     double step_vox);
void vdi__preint_free(vdi__preint *pi);

/* The run of pieces of opacity 0 that holds every value in [lo, hi] (data
 * units): its id, or -1 when there is none (some value in [lo, hi] has
 * opacity). Two ranges with the same id lie in one interval of zero
 * opacity, and so does every value between them. */
int32_t vdi__preint_zone(const vdi__preint *pi, double lo, double hi);

/* psi(e) and chi(e) of the header comment, for e in [-1, 0], with l = log1p(e)
 * (unused on the series branch). */
static inline void vdi__preint_psichi(double e, double l, double *psi, double *chi)
{
    if (e > -0.0625) {
        /* psi = sum (-1)^(k+1) e^k / (k (k+1)), chi = sum (-1)^(k+1) e^k / (k (k+2)),
         * k = 1..11 by Horner: the first left out is below 16^-12 / 156 < 3e-17. */
        static const double P[11] = { 1.0 / 2, -1.0 / 6, 1.0 / 12, -1.0 / 20, 1.0 / 30,
                                      -1.0 / 42, 1.0 / 56, -1.0 / 72, 1.0 / 90, -1.0 / 110,
                                      1.0 / 132 };
        static const double X[11] = { 1.0 / 3, -1.0 / 8, 1.0 / 15, -1.0 / 24, 1.0 / 35,
                                      -1.0 / 48, 1.0 / 63, -1.0 / 80, 1.0 / 99, -1.0 / 120,
                                      1.0 / 143 };
        double s = 0.0, t = 0.0;
        int k;
        for (k = 10; k >= 0; k--) {
            s = s * e + P[k];
            t = t * e + X[k];
        }
        *psi = s * e;
        *chi = t * e;
    } else if (e <= -1.0) {
        *psi = -1.0;        /* the limits at y = 0 (0 log 0 = 0) */
        *chi = -0.75;
    } else {
        *psi = ((1.0 + e) * l - e) / e;
        *chi = ((e * e - 1.0) * 0.5 * l - 0.25 * e * e + 0.5 * e) / (e * e);
    }
}

/* x clamped to the range (NaN and infinities, which a caller's volume may
 * hold, to its ends) and the piece that holds it. */
static inline uint32_t vdi__preint_piece(const vdi__preint *pi, double *x)
{
    double g;
    uint32_t i;
    if (!(*x >= pi->xlo))
        *x = pi->xlo;
    if (*x > pi->xhi)
        *x = pi->xhi;
    g = (*x - pi->g0) * pi->gscale;
    if (!(g >= 0.0))
        i = 0;
    else
        i = pi->grid[g < (double)(pi->ngrid - 1) ? (uint32_t)g : pi->ngrid - 1];
    while (*x > pi->p[i].x1)
        i++;
    return i;
}

/* The TF at x (the TF's units). */
static inline void vdi__preint_at(const vdi__preint *pi, double x, vdi__tfpt *o)
{
    double v, eps = 0.0, l = 0.0, psi = 0.0, chi = 0.0, kp, jp;
    const vdi__piece *p;
    uint32_t i = vdi__preint_piece(pi, &x);
    int j;
    p = &pi->p[i];
    o->x = x;
    o->piece = i;
    v = (x - p->xa) * p->sgn;
    if (v < 0.0)
        v = 0.0;   /* rounding at the anchor */
    o->v = v;
    if (p->opaque) {
        o->kp = 0.0;
        o->ep[0] = o->ep[1] = o->ep[2] = 0.0;
        o->opq = 1;
    } else {
        eps = p->beta * v;
        if (eps < -1.0)
            eps = -1.0;   /* rounding: a reaches 1 at the piece's far end */
        if (eps <= -0.0625 && eps > -1.0)
            l = log1p(eps);   /* only psichi's closed form needs it here */
        if (p->beta != 0.0)
            vdi__preint_psichi(eps, l, &psi, &chi);
        kp = v * (p->ka - psi);
        jp = v * v * (0.5 * p->ka - chi);
        o->kp = kp;
        for (j = 0; j < 3; j++)
            o->ep[j] = p->ca[j] * kp + p->n[j] * jp;
        /* a = 1 exactly at the control point, not where rounding of a puts it */
        o->opq = x == p->xone;
    }
    o->eps = eps;
    for (j = 0; j < 3; j++) {
        double c = p->ca[j] + p->n[j] * v;
        o->c[j] = (float)(c < 0.0 ? 0.0 : c > 1.0 ? 1.0 : c);   /* rounding */
    }
}

/* The point extinction per voxel at o (inf: opaque), kappa_a - log1p(eps):
 * out of vdi__preint_at, which needs the logarithm only for large |eps|. */
static inline double vdi__preint_kappa(const vdi__preint *pi, const vdi__tfpt *o)
{
    if (o->opq)
        return INFINITY;
    return pi->p[o->piece].ka - (o->eps != 0.0 ? log1p(o->eps) : 0.0);
}

/* The TF at a sample value (data units). */
static inline void vdi__preint_point(const vdi__preint *pi, float value, vdi__tfpt *o)
{
    vdi__preint_at(pi, ((double)value - pi->norm_lo) * pi->norm_scale, o);
}

/* int kappa and int c kappa between the values of f and b (either order;
 * the result is >= 0), from the pieces' own integrals: the part of the
 * lower end's piece above it, the whole pieces between (sums of positive
 * terms), the part of the upper end's piece below it. Nothing of the
 * magnitude of K over the whole range cancels, so narrow features keep
 * their integral for any difference of the two values. */
static inline double vdi__preint_between(const vdi__preint *pi, const vdi__tfpt *f,
                                         const vdi__tfpt *b, double de[3])
{
    const vdi__tfpt *l = f->x <= b->x ? f : b, *u = l == f ? b : f;
    const vdi__piece *pl = &pi->p[l->piece], *pu = &pi->p[u->piece];
    double dk;
    int j;
    if (l->piece == u->piece) {
        dk = pl->sgn * (u->kp - l->kp);
        for (j = 0; j < 3; j++)
            de[j] = pl->sgn * (u->ep[j] - l->ep[j]);
        return dk;
    }
    dk = (pl->sgn > 0.0 ? pl->kw - l->kp : l->kp) + (pu->k0 - pi->p[l->piece + 1].k0) +
         (pu->sgn > 0.0 ? u->kp : pu->kw - u->kp);
    for (j = 0; j < 3; j++)
        de[j] = (pl->sgn > 0.0 ? pl->ew[j] - l->ep[j] : l->ep[j]) +
                (pu->e0[j] - pi->p[l->piece + 1].e0[j]) +
                (pu->sgn > 0.0 ? u->ep[j] : pu->ew[j] - u->ep[j]);
    return dk;
}

/* The segment from f to b (front to back) over len voxels: non-premultiplied
 * colour and opacity in out[0..3]. Out of line: the opaque case is rare. */
void vdi__preint_opaque(const vdi__preint *pi, const vdi__tfpt *f, const vdi__tfpt *b,
                        double len, float out[4]);

static inline double vdi__preint_segment(const vdi__preint *pi, const vdi__tfpt *f,
                                         const vdi__tfpt *b, double len, float out[4])
{
    double dx = fabs(b->x - f->x), dk, de[3], tau;
    int j;
    if (f->opq || b->opq) {
        vdi__preint_opaque(pi, f, b, len, out);
        return INFINITY;
    }
    if (f->piece != b->piece) {
        uint32_t lo = f->piece < b->piece ? f->piece : b->piece;
        uint32_t hi = f->piece ^ b->piece ^ lo;
        if (pi->opq_before[hi + 1] != pi->opq_before[lo]) {
            vdi__preint_opaque(pi, f, b, len, out);
            return INFINITY;
        }
    } else if (dx <= 0x1p-30 * (f->v > b->v ? f->v : b->v)) {
        /* One piece, nearly one value: the difference of K_p would keep
         * under 22 bits; the trapezoid rule of the two point values errs by
         * 2^-60 of the extinction's curvature. Also the case dx = 0. */
        double kf = vdi__preint_kappa(pi, f), kb = vdi__preint_kappa(pi, b);
        dk = 0.5 * (kf + kb);
        for (j = 0; j < 3; j++)
            de[j] = 0.5 * (kf * f->c[j] + kb * b->c[j]);
        tau = len * dk;
        goto done;
    }
    dk = vdi__preint_between(pi, f, b, de);
    tau = len * dk / dx;
done:
    if (!(tau > 0.0) || !(dk > 0.0)) {
        out[0] = out[1] = out[2] = out[3] = 0.0f;
        return 0.0;
    }
    out[3] = (float)-expm1(-tau);
    for (j = 0; j < 3; j++) {
        double c = de[j] / dk;
        out[j] = (float)(c < 0.0 ? 0.0 : c > 1.0 ? 1.0 : c);   /* rounding */
    }
    return tau;
}

/* The midpoint rule over one step of step_vox voxels: the colour at x (in
 * piece i, from vdi__preint_piece) and the opacity of a slab of that value,
 * 1 - (1 - a)^step_vox (Eq. 2), in out[0..3]. */
static inline void vdi__preint_mid(const vdi__preint *pi, double x, uint32_t i, float out[4])
{
    const vdi__piece *p = &pi->p[i];
    double v = (x - p->xa) * p->sgn, a;
    int j;
    if (v < 0.0)
        v = 0.0;   /* rounding at the anchor */
    for (j = 0; j < 3; j++) {
        double c = p->ca[j] + p->n[j] * v;
        out[j] = (float)(c < 0.0 ? 0.0 : c > 1.0 ? 1.0 : c);   /* rounding */
    }
    a = p->aa + p->m * v;
    if (p->opaque || x == p->xone || a >= 1.0)
        out[3] = 1.0f;   /* a = 1 at the control point, or rounding next to it */
    else
        out[3] = a > 0.0 ? (float)-expm1(pi->step_vox * log1p(-a)) : 0.0f;
}

/* vdi__preint_mid at x (the TF's units, clamped here): the piece. Out of
 * line: the table's fallback. */
uint32_t vdi__preint_mid_exact(const vdi__preint *pi, double x, float out[4]);

/* vdi__preint_mid at a sample value (data units) from the table: exact
 * colour, opacity within VDI__MID_TOL, in out[0..3]; its piece in *piece,
 * the one vdi__preint_piece names (at a control point the lower). 0 where
 * the table holds no entry (the caller evaluates exactly). */
static inline int vdi__preint_mid_table(const vdi__preint *pi, float value, uint32_t *piece,
                                        float out[4])
{
    double g = (double)value * pi->mg_a + pi->mg_b;
    if (g >= 0.0 && g < (double)(VDI__MID_N + 1)) {
        uint32_t c = (uint32_t)g;
        int32_t p = pi->mpiece[c];
        double f = g - (double)c;
        const float *a = pi->mcell[c];
        if (p < -1) {
            /* a cell with a control point (rare on most data): the side by
             * x against it, as vdi__preint_piece decides (x <= x1: the
             * lower piece), whatever the rounding of g */
            const struct vdi__split *s = &pi->msplit[-2 - p];
            if (((double)value - pi->norm_lo) * pi->norm_scale > s->x) {
                a = s->side;
                p = (int32_t)s->hi;
            } else {
                p = (int32_t)s->lo;
            }
        }
        if (p >= 0) {
            float ff = (float)f;
            out[0] = a[0] + ff * a[4];
            out[1] = a[1] + ff * a[5];
            out[2] = a[2] + ff * a[6];
            out[3] = a[3] + ff * a[7];
            *piece = (uint32_t)p;
            return 1;
        }
    }
    return 0;
}

/* The same, evaluated exactly where the table holds no entry. */
static inline void vdi__preint_mid_fast(const vdi__preint *pi, float value, uint32_t *piece,
                                        float out[4])
{
    if (!vdi__preint_mid_table(pi, value, piece, out)) {
        float x[4];   /* out itself stays the caller's registers */
        *piece = vdi__preint_mid_exact(pi, ((double)value - pi->norm_lo) * pi->norm_scale, x);
        out[0] = x[0];
        out[1] = x[1];
        out[2] = x[2];
        out[3] = x[3];
    }
}

#endif
