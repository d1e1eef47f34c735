/* test_gles2_walk.c — a CPU model of the walk path's fragment math
 * (shaders/box.frag with WALK, its varyings as shaders/box.vert makes them)
 * in float, operation for operation, against the exact composite in double
 * of the supersegments the ray crosses in a brick of a tile (bricks.h: the
 * runtime's bricks, whose column entries the model reads).
 *
 * Tiles of 8 x 8 lists of the synthetic VDIs of scenes.h (perspective RGBA
 * and orthographic grey generation: gaps, contiguous neighbours, thin and
 * opaque supersegments), random new cameras: perspective at 1.5 to 4 radii,
 * inside the volume (0.3 to 0.8 radii), behind the generating eye, and
 * orthographic; the fragment at a random point of a random supersegment's
 * piece in a random brick of the tile (a silhouette triangle's fragment lies
 * anywhere in the box).
 *
 * The exact reference: per supersegment of every list of the tile, the
 * piece of the ray in its frustum cut to the brick's depth range (the six
 * linear constraints of box.vert and the brick's two, in double, closed;
 * ties are of measure zero for random rays),
 * cut at the near and far planes, l / mu with mu = (back - front) / cos of
 * the pixel's generating ray (spec §5.3), kappa = 1 - (1 - alpha)^(l / mu)
 * (log1p form), thin: alpha where the ray crosses its plane, opaque:
 * kappa = 1; composited front to back in the ray's order.
 *
 * Bound: |model - exact| <= 4e-4 per premultiplied channel: the walk stops
 * at opacity 0.99975586 (2.4e-4 of light left, VDI_OPAQUE) and float math
 * adds a few 1e-6; measured values are printed. */
#include "scenes.h"

#include "bricks.h"
#include "check.h"
#include "references.h"

#define OPAQUE_AT 0.99975586f
#define BOUND 4e-4

static uint32_t T = 8;   /* lists per tile side */

typedef struct varyings {
    float plo[3], phi[3], klo[3], khi[3], col[4], aux[4], pe[3];
} varyings;

typedef struct world {
    const vdi_image *img;
    int gen_ortho, new_ortho;
    double qworld[16], qeye[16];  /* Q -> world, Q -> generating eye */
    double view[16], proj[16];    /* the new camera */
    double K[4];                  /* the new eye (point) or direction, in Q */
    double near, far, step;
    uint32_t tx, ty;              /* the tile's cell */
    const vdi__bricks *bk;
    uint64_t brick;               /* the brick drawn */
    double cf, cb;                /* its codes */
} world;

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Q of a world point (h = 1) or direction (h = 0): runtime.c's K. */
static void world_to_q(const vdi_header *g, const double x[4], double q[4])
{
    double e[4], c[4];
    vdi_mat4_transform(g->view, x, e);
    vdi_mat4_transform(g->proj, e, c);
    q[0] = c[0];
    q[1] = c[1];
    q[2] = -e[2];
    q[3] = x[3];
}

/* The 6 constraints of box.vert at Q, undivided (g >= 0 inside) for the
 * cell rectangle [x0, x1] x [y0, y1] and depths [df, db]. */
static void gfun(int gen_ortho, double x0, double x1, double y0, double y1, double df, double db,
                 const double q[4], double g[6])
{
    double w = gen_ortho ? q[3] : q[2];
    g[0] = q[0] - x0 * w;
    g[1] = q[1] - y0 * w;
    g[2] = q[2] - df * q[3];
    g[3] = x1 * w - q[0];
    g[4] = y1 * w - q[1];
    g[5] = db * q[3] - q[2];
}

/* Clips [*lo, *hi] of the line X(u) = A + u V to the constraints g >= 0
 * (gp = g(A), gv = g(V), as gfun writes them); skip_depth leaves the two
 * depth constraints out. Returns 0 when the line misses them (a violated
 * constraint parallel to it). */
static int clip_line(const double gp[6], const double gv[6], int skip_depth, double *lo,
                     double *hi)
{
    int k;
    for (k = 0; k < 6; k++) {
        if (skip_depth && (k == 2 || k == 5))
            continue;
        if (gv[k] > 0.0)
            *lo = fmax(*lo, -gp[k] / gv[k]);
        else if (gv[k] < 0.0)
            *hi = fmin(*hi, -gp[k] / gv[k]);
        else if (gp[k] < 0.0)
            return 0;
    }
    return 1;
}

/* The NDC rectangle of W's brick (its rect of pixels in the tile). */
static void brick_rect(const world *W, double *x0, double *x1, double *y0, double *y1)
{
    const vdi_header *g = &W->img->h;
    const uint8_t *rc = W->bk->rect + 4 * W->brick;
    *x0 = -1.0 + 2.0 * (W->tx * T + rc[0]) / g->width;
    *x1 = -1.0 + 2.0 * (W->tx * T + rc[2] + 1.0) / g->width;
    *y1 = 1.0 - 2.0 * (W->ty * T + rc[1]) / g->height;
    *y0 = 1.0 - 2.0 * (W->ty * T + rc[3] + 1.0) / g->height;
}

/* box.vert (WALK) at the fragment point P of the brick. */
static void vertex(const world *W, const double P[4], varyings *v)
{
    const vdi_header *g = &W->img->h;
    const uint8_t *rc = W->bk->rect + 4 * W->brick;
    double x0, x1, y0, y1, gx, gy;
    double df = g->depth_near + W->cf * W->step, db = g->depth_near + W->cb * W->step;
    double kx, ky;
    double kz = fmax(db - df, W->step), gp[6], gk[6], dq[4], de[4], icos, mu, lv, lbox = 0.0;
    double m[16], pe[4], qc[4], ce[4];
    int i;
    brick_rect(W, &x0, &x1, &y0, &y1);
    gx = x1 - x0;
    gy = y1 - y0;
    kx = gx * (W->gen_ortho ? 1.0 : db);
    ky = gy * (W->gen_ortho ? 1.0 : db);
    gfun(W->gen_ortho, x0, x1, y0, y1, df, db, P, gp);
    gfun(W->gen_ortho, x0, x1, y0, y1, df, db, W->K, gk);
    dq[0] = W->gen_ortho ? 0.0 : x0 + 0.5 * gx;
    dq[1] = W->gen_ortho ? 0.0 : y0 + 0.5 * gy;
    dq[2] = 1.0;
    dq[3] = 0.0;
    vdi_mat4_transform(W->qeye, dq, de);
    icos = sqrt(dot3(de, de));
    mu = fmax(W->cb - W->cf, 1.0) * W->step * icos;
    vdi_mat4_mul(W->view, W->qworld, m);
    vdi_mat4_transform(m, P, pe);
    if (W->new_ortho) {
        lv = 1.0 / mu;
        v->aux[2] = (float)(-pe[2] - W->near);
        v->pe[0] = v->pe[1] = v->pe[2] = 0.0f;
    } else {
        double dm = 0.5 * (df + db);
        qc[0] = (x0 + 0.5 * gx) * (W->gen_ortho ? 1.0 : dm);
        qc[1] = (y0 + 0.5 * gy) * (W->gen_ortho ? 1.0 : dm);
        qc[2] = dm;
        qc[3] = 1.0;
        vdi_mat4_transform(m, qc, ce);
        lbox = fmax(sqrt(dot3(ce, ce)), 1e-30);
        lv = lbox / mu;
        v->aux[2] = (float)(W->near / lbox);
        for (i = 0; i < 3; i++)
            v->pe[i] = (float)(pe[i] / lbox);
    }
    for (i = 0; i < 3; i++) {
        double kk = i == 0 ? kx : (i == 1 ? ky : kz);
        v->plo[i] = (float)(gp[i] / kk);
        v->phi[i] = (float)(gp[3 + i] / kk);
        v->klo[i] = (float)(gk[i] / kk / lv);
        v->khi[i] = (float)(gk[3 + i] / kk / lv);
    }
    v->col[0] = (float)(W->tx * T + rc[0]);
    v->col[1] = (float)(W->ty * T + rc[1]);
    v->col[2] = (float)W->cf;
    v->col[3] = (float)(1.0 / fmax(W->cb - W->cf, 1.0));
    v->aux[0] = (float)(mu / W->step);
    v->aux[1] = (float)(1.0 / lv);
    v->aux[3] = (float)lv;
}

static float stepf(float edge, float x) { return x < edge ? 0.0f : 1.0f; }
static float signf(float x) { return x > 0.0f ? 1.0f : (x < 0.0f ? -1.0f : 0.0f); }
static float minf(float a, float b) { return a < b ? a : b; }
static float maxf(float a, float b) { return a > b ? a : b; }

/* box.frag: the slab test of the brick, then walk(), in float. */
static void fragment(const world *W, const varyings *v, float out[4])
{
    const vdi_image *img = W->img;
    const float EPS = 1.0e-30f, BIG = 1.0e30f, TOL = 1.0e-5f, PAR = 1.0e-6f, CELL_TOL = 1.0e-5f;
    float vlo[3], vhi[3], wlo[3], whi[3], plo[3], phi[3], umax, umin, uhi = BIG, ulo = -BIG;
    float L0[2], R0[2], L1[2], R1[2], Ls[2], Rs[2], Le[2], Re[2], fs[2], fe[2], stp[2], cell[2];
    float acc[4] = { 0.0f, 0.0f, 0.0f, 0.0f }, ucur, z0, z1, zpar, iz, fwd, lenv, far_ = 0.0f;
    static const float clo[3] = { 1.0f, 0.0f, 1.0f };
    /* the brick's rectangle: its first column and row, its columns, rows */
    const uint8_t *rc = W->bk->rect + 4 * W->brick;
    const float nc[2] = { (float)(rc[2] - rc[0] + 1), (float)(rc[3] - rc[1] + 1) };
    int i, k;
    far_ = (float)(W->new_ortho ? W->far - W->near : W->far / W->near);
    for (i = 0; i < 3; i++) {
        vlo[i] = W->new_ortho ? v->klo[i] : v->klo[i] - v->plo[i] * v->aux[1];
        vhi[i] = W->new_ortho ? v->khi[i] : v->khi[i] - v->phi[i] * v->aux[1];
    }
    if (W->new_ortho) {
        umax = minf(v->aux[2] * v->aux[3], BIG);
        umin = maxf((v->aux[2] - far_) * v->aux[3], -BIG);
    } else {
        umax = minf((1.0f - v->aux[2] / maxf(-v->pe[2], EPS)) * v->aux[3], BIG);
        umin = maxf((1.0f - minf(v->aux[2] * far_ / maxf(-v->pe[2], EPS), BIG)) * v->aux[3], -BIG);
    }
    for (i = 0; i < 3; i++) {
        float slo, shi, rlo, rhi, nlo, nhi;
        wlo[i] = vlo[i];
        whi[i] = vhi[i];
        slo = (1.0f - stepf(PAR, fabsf(vlo[i]))) * (1.0f - stepf(TOL, fabsf(v->plo[i])));
        shi = (1.0f - stepf(PAR, fabsf(vhi[i]))) * (1.0f - stepf(TOL, fabsf(v->phi[i])));
        plo[i] = (1.0f - slo) * v->plo[i] + slo * (2.0f * clo[i] - 1.0f);
        phi[i] = (1.0f - shi) * v->phi[i] + shi * (1.0f - 2.0f * clo[i]);
        vlo[i] *= 1.0f - slo;
        vhi[i] *= 1.0f - shi;
        rlo = plo[i] / maxf(fabsf(vlo[i]), EPS);
        rhi = phi[i] / maxf(fabsf(vhi[i]), EPS);
        nlo = 1.0f - stepf(0.0f, vlo[i]);
        nhi = 1.0f - stepf(0.0f, vhi[i]);
        uhi = minf(uhi, minf(rlo + BIG * (1.0f - nlo), rhi + BIG * (1.0f - nhi)));
        ulo = maxf(ulo, maxf(-rlo - BIG * nlo, -rhi - BIG * nhi));
    }
    uhi = minf(uhi, umax);
    ulo = maxf(ulo, umin);
    for (i = 0; i < 4; i++)
        out[i] = 0.0f;
    if (!(ulo < uhi))
        return;
    L0[0] = v->plo[0]; L0[1] = v->phi[1]; R0[0] = v->phi[0]; R0[1] = v->plo[1];
    L1[0] = wlo[0]; L1[1] = whi[1]; R1[0] = whi[0]; R1[1] = wlo[1];
    for (i = 0; i < 2; i++) {
        Ls[i] = L0[i] + uhi * L1[i];
        Rs[i] = R0[i] + uhi * R1[i];
        Le[i] = L0[i] + ulo * L1[i];
        Re[i] = R0[i] + ulo * R1[i];
        fs[i] = Ls[i] / maxf(Ls[i] + Rs[i], EPS);
        fe[i] = Le[i] / maxf(Le[i] + Re[i], EPS);
        stp[i] = signf(fe[i] - fs[i]) * stepf(CELL_TOL, fabsf(fe[i] - fs[i]) * nc[i]);
        cell[i] = minf(maxf(floorf(fs[i] * nc[i] + CELL_TOL), 0.0f), nc[i] - 1.0f);
    }
    z0 = v->plo[2];
    z1 = wlo[2];
    zpar = 1.0f - stepf(PAR, fabsf(z1));
    iz = 1.0f / (z1 + zpar);
    fwd = stepf(z1, 0.0f);
    lenv = W->new_ortho ? 1.0f
                        : sqrtf(v->pe[0] * v->pe[0] + v->pe[1] * v->pe[1] + v->pe[2] * v->pe[2]);
    ucur = uhi;
    for (k = 0; k < 2 * (int)T; k++) {
        float sb[2], Ga[2], Gb[2], past[2], meets[2], ub[2], un;
        float pix[2];
        for (i = 0; i < 2; i++) {
            float t;
            sb[i] = (cell[i] + stepf(0.5f, stp[i])) / nc[i];
            Ga[i] = (1.0f - sb[i]) * (L0[i] + ucur * L1[i]) - sb[i] * (R0[i] + ucur * R1[i]);
            Gb[i] = (1.0f - sb[i]) * Le[i] - sb[i] * Re[i];
            past[i] = fabsf(stp[i]) * stepf(0.0f, Ga[i] * stp[i]);
            meets[i] = fabsf(stp[i]) * stepf(0.0f, Gb[i] * stp[i]) * (1.0f - past[i]);
            t = Ga[i] / (meets[i] * (Ga[i] - Gb[i]) + (1.0f - meets[i]));
            ub[i] = past[i] * ucur + meets[i] * (ucur + (ulo - ucur) * t) -
                    (1.0f - past[i] - meets[i]) * BIG;
        }
        un = minf(maxf(maxf(ub[0], ub[1]), ulo), ucur);
        pix[0] = floorf(v->col[0] + 0.5f) + cell[0];
        pix[1] = floorf(v->col[1] + 0.5f) + cell[1];
        {
            uint32_t ent = W->bk->cols[W->brick * T * T + ((uint32_t)cell[1] + rc[1]) * T +
                                       (uint32_t)cell[0] + rc[0]];
            uint32_t cnt = ent & 255u;
            uint64_t p = (uint64_t)pix[1] * img->h.width + (uint64_t)pix[0];
            uint64_t b = cnt ? img->offsets[p] + (ent >> 8) : 0, e, j;
            double ndc[4], de[4];
            float icos, scale, zc, zn, zmax, cc[4] = { 0.0f, 0.0f, 0.0f, 0.0f };
            /* the column's entries in the brick (the texel of u_bricks);
             * the sentinel ends an open one */
            e = !cnt ? 0 : (cnt == VDI__BRICK_OPEN ? img->offsets[p + 1] : b + cnt);
            ndc[0] = W->gen_ortho ? 0.0 : -1.0 + (pix[0] + 0.5) * 2.0 / img->h.width;
            ndc[1] = W->gen_ortho ? 0.0 : 1.0 - (pix[1] + 0.5) * 2.0 / img->h.height;
            ndc[2] = 1.0;
            ndc[3] = 0.0;
            vdi_mat4_transform(W->qeye, ndc, de);
            icos = (float)sqrt(dot3(de, de));
            scale = lenv * v->aux[0] / icos;
            zc = z0 + ucur * z1;
            zn = z0 + un * z1;
            zmax = maxf(zc, zn) + TOL;
            for (j = b; j < e; j++) {
                const vdi_qsegment *q = &img->qseg[j];
                float code0 = q->front, code1 = q->back, zs0, zs1, uz0, uz1, ua, ub2, inpar;
                float ca = q->a, l2, thin, crosses, opaque, lmu, ex, kappa, sc[4], c[3];
                zs0 = (code0 - v->col[2]) * v->col[3];
                zs1 = (code1 - v->col[2]) * v->col[3];
                if (zs0 > zmax)
                    break;
                uz0 = (zs0 - z0) * iz;
                uz1 = (zs1 - z0) * iz;
                ua = maxf(minf(uz0, uz1), un);
                ub2 = minf(maxf(uz0, uz1), ucur);
                inpar = stepf(zs0, z0) * (1.0f - stepf(zs1, z0));
                ua = ua * (1.0f - zpar) + un * zpar;
                ub2 = ub2 * (1.0f - zpar) + (un + (ucur - un) * inpar) * zpar;
                l2 = ca < 0.5f ? 0.0f
                               : (ca > 254.5f ? -24.0f : -exp2f(-12.0f + (ca - 1.0f) * 0.06160064f));
                thin = stepf(code1, code0);
                crosses = thin * (1.0f - zpar) * stepf(un, uz0 - EPS) * stepf(uz0, ucur) +
                          (1.0f - thin) * (zpar > 0.5f ? inpar : 1.0f - stepf(ub2, ua));
                opaque = stepf(254.5f, ca);
                lmu = minf(maxf(ub2 - ua, 0.0f) * scale / maxf(code1 - code0, 1.0f), 2048.0f);
                ex = maxf(thin, opaque) * crosses + (1.0f - maxf(thin, opaque)) * lmu;
                kappa = 1.0f - exp2f(l2 * ex);
                c[0] = q->r / 255.0f;
                c[1] = q->g / 255.0f;
                c[2] = q->b / 255.0f;
                for (i = 0; i < 3; i++)
                    sc[i] = c[i] * kappa;
                sc[3] = kappa;
                for (i = 0; i < 4; i++) {
                    float front_to_back = cc[i] + (1.0f - cc[3]) * sc[i];
                    float over = sc[i] + (1.0f - kappa) * cc[i];
                    /* cc[3] is read by the first form before it changes */
                    sc[i] = fwd * front_to_back + (1.0f - fwd) * over;
                }
                for (i = 0; i < 4; i++)
                    cc[i] = sc[i];
            }
            for (i = 0; i < 4; i++)
                acc[i] += (1.0f - acc[3]) * cc[i];
        }
        if (un <= ulo || acc[3] > OPAQUE_AT)
            break;
        for (i = 0; i < 2; i++)
            cell[i] += stepf(un, ub[i]) * fabsf(stp[i]) * stp[i];
        ucur = un;
        if (cell[0] < 0.0f || cell[1] < 0.0f || cell[0] > nc[0] - 0.5f || cell[1] > nc[1] - 0.5f)
            break;
    }
    for (i = 0; i < 4; i++)
        out[i] = acc[i];
}

typedef struct piece {
    double u, l, mu;      /* entry (the larger u: nearer the eye), length, reference length */
    const vdi_qsegment *q;
} piece;

/* Ray order: the larger entry u first; at one u a thin supersegment
 * before the piece that starts on its plane (as cpu.c orders them). */
static int piece_cmp(const void *a, const void *b)
{
    const piece *x = a, *y = b;
    if (x->u != y->u)
        return x->u < y->u ? 1 : -1;
    return (x->l != 0.0) - (y->l != 0.0);
}

/* The exact composite of the tile's supersegments along X(u) = P + u V. */
static void exact(const world *W, const double P[4], const double V[4], double vlen, piece *pc,
                  double out[4])
{
    const vdi_image *img = W->img;
    const vdi_header *g = &img->h;
    double m[16], pe[4], ve[4], umax, umin, C[3] = { 0.0, 0.0, 0.0 }, Tr = 1.0;
    uint32_t x, y;
    size_t n = 0, i;
    vdi_mat4_mul(W->view, W->qworld, m);
    vdi_mat4_transform(m, P, pe);
    vdi_mat4_transform(m, V, ve);
    /* the new eye depth a + u d within [near, far] */
    {
        double a = -pe[2], d = -ve[2];
        double un = (W->near - a) / d, uf = (W->far - a) / d;
        umax = d < 0 ? un : uf;
        umin = d < 0 ? uf : un;
    }
    for (y = W->ty * T; y < (W->ty + 1) * T && y < g->height; y++)
        for (x = W->tx * T; x < (W->tx + 1) * T && x < g->width; x++) {
            uint64_t p = (uint64_t)y * g->width + x, j;
            double x0 = -1.0 + 2.0 * x / g->width, x1 = -1.0 + 2.0 * (x + 1) / g->width;
            double y1 = 1.0 - 2.0 * y / g->height, y0 = 1.0 - 2.0 * (y + 1) / g->height;
            double dq[4], de[4], icos;
            dq[0] = W->gen_ortho ? 0.0 : 0.5 * (x0 + x1);
            dq[1] = W->gen_ortho ? 0.0 : 0.5 * (y0 + y1);
            dq[2] = 1.0;
            dq[3] = 0.0;
            vdi_mat4_transform(W->qeye, dq, de);
            icos = sqrt(dot3(de, de));
            for (j = img->offsets[p]; j < img->offsets[p + 1]; j++) {
                const vdi_qsegment *q = &img->qseg[j];
                double df = g->depth_near + q->front * W->step, db = g->depth_near + q->back * W->step;
                double gp[6], gv[6], lo = umin, hi = umax, cdf, cdb;
                int ok;
                /* the part of it in the brick (mu stays the whole one's) */
                if (q->front == q->back ? q->front < W->cf || q->front > W->cb
                                        : q->back <= W->cf || q->front >= W->cb)
                    continue;
                cdf = fmax(df, g->depth_near + W->cf * W->step);
                cdb = fmin(db, g->depth_near + W->cb * W->step);
                gfun(W->gen_ortho, x0, x1, y0, y1, cdf, cdb, P, gp);
                gfun(W->gen_ortho, x0, x1, y0, y1, cdf, cdb, V, gv);
                /* V is a direction (h = 0): its constraint values are g(V);
                 * a thin one's depth is its plane, below */
                ok = clip_line(gp, gv, q->front == q->back, &lo, &hi);
                if (q->front == q->back) {
                    /* the plane d = front: u where gp[2] + u gv[2] = 0 */
                    double uc;
                    if (!ok || gv[2] == 0.0)
                        continue;
                    uc = -gp[2] / gv[2];
                    if (uc < lo || uc > hi)
                        continue;
                    pc[n].u = uc;
                    pc[n].l = 0.0;
                } else {
                    if (!ok || !(hi > lo))
                        continue;
                    pc[n].u = hi;
                    pc[n].l = (hi - lo) * vlen;
                }
                pc[n].mu = (db - df) * icos;
                pc[n].q = q;
                n++;
            }
        }
    qsort(pc, n, sizeof *pc, piece_cmp);
    for (i = 0; i < n; i++) {
        const vdi_qsegment *q = pc[i].q;
        double a = vdi_alpha_decode(q->a), kp;
        if (pc[i].l == 0.0 || q->a == 255)
            kp = a;
        else
            kp = -expm1(log1p(-a) * pc[i].l / pc[i].mu);
        C[0] += Tr * kp * q->r / 255.0;
        C[1] += Tr * kp * q->g / 255.0;
        C[2] += Tr * kp * q->b / 255.0;
        Tr *= 1.0 - kp;
    }
    out[0] = C[0];
    out[1] = C[1];
    out[2] = C[2];
    out[3] = 1.0 - Tr;
}

/* The generating camera's maps of W (Q -> generating eye, Q -> world). */
static void world_init(world *W, const vdi_image *img, int gen_ortho, const vdi__bricks *bk)
{
    const vdi_header *g = &img->h;
    double a[16], pinv[16], vinv[16];
    W->bk = bk;
    W->img = img;
    W->gen_ortho = gen_ortho;
    W->step = (g->depth_far - g->depth_near) / 65535.0;
    memset(a, 0, sizeof a);   /* Q -> generating clip (runtime.c q_to_clip) */
    a[0] = a[5] = 1.0;
    a[10] = -g->proj[10];
    a[14] = g->proj[14];
    if (gen_ortho)
        a[15] = 1.0;
    else
        a[11] = 1.0;
    vdi_mat4_invert(g->proj, pinv);
    vdi_mat4_invert(g->view, vinv);
    vdi_mat4_mul(pinv, a, W->qeye);
    vdi_mat4_mul(vinv, W->qeye, W->qworld);
}

static double run(vdi_image *img, int trials, int gen_ortho, double *mean_out, int *opaque_out)
{
    vdi__bricks bk;
    const vdi_header *g = &img->h;
    world W;
    double worst = 0.0, sum = 0.0, c[3], r = 0.0;
    piece *pc = malloc(sizeof *pc * (size_t)(img->count + 1));
    uint32_t ntx = (g->width + T - 1) / T, nty = (g->height + T - 1) / T;
    int t, done = 0, k, deep = 0;
    memset(&W, 0, sizeof W);
    if (vdi__bricks_build(g->width, g->height, T, img->offsets, img->qseg, &bk) != 0) {
        CHECK(0, "vdi__bricks_build: out of memory");
        free(pc);
        return 1.0;
    }
    world_init(&W, img, gen_ortho, &bk);
    for (k = 0; k < 3; k++) {
        c[k] = 0.5 * (g->bounds_min[k] + g->bounds_max[k]);
        r += 0.25 * (g->bounds_max[k] - g->bounds_min[k]) * (g->bounds_max[k] - g->bounds_min[k]);
    }
    r = sqrt(r);
    for (t = 0; done < trials && t < trials * 20; t++) {
        uint32_t px, py;
        uint64_t p, i, tp;
        double B[4], Bw[4], eyew[3], P[4], V[4], vlen, exact_out[4];
        float model[4];
        varyings v;
        int kind = t % 4;
        uint64_t nb;
        uint32_t ent, f0, f1;
        /* a random tile with data, a random brick of it */
        W.tx = (uint32_t)(scene_rnd() * ntx);
        W.ty = (uint32_t)(scene_rnd() * nty);
        tp = (uint64_t)W.ty * ntx + W.tx;
        nb = bk.offsets[tp + 1] - bk.offsets[tp];
        if (nb == 0)
            continue;
        W.brick = bk.offsets[tp] + (uint64_t)(scene_rnd() * (double)nb);
        W.cf = bk.box[W.brick].front;
        W.cb = bk.box[W.brick].back;
        /* a point in a random supersegment of a column of the brick, in
         * the brick */
        px = (uint32_t)(scene_rnd() * T);
        py = (uint32_t)(scene_rnd() * T);
        ent = bk.cols[W.brick * T * T + py * T + px];
        px += W.tx * T;
        py += W.ty * T;
        if ((ent & 255u) == 0)
            continue;
        p = (uint64_t)py * g->width + px;
        i = img->offsets[p] + (ent >> 8) +
            (uint64_t)(scene_rnd() * (double)((ent & 255u) == VDI__BRICK_OPEN
                                                  ? 1u : (ent & 255u)));
        f0 = img->qseg[i].front > W.cf ? img->qseg[i].front : (uint32_t)W.cf;
        f1 = img->qseg[i].back < W.cb ? img->qseg[i].back : (uint32_t)W.cb;
        if (f0 > f1 || (f0 == f1 && img->qseg[i].front != img->qseg[i].back))
            continue;   /* it only touches the brick */
        {
            double xn = -1.0 + 2.0 * (px + scene_rnd()) / g->width;
            double yn = 1.0 - 2.0 * (py + scene_rnd()) / g->height;
            double d = g->depth_near + (f0 + scene_rnd() * (f1 - f0)) * W.step;
            B[0] = xn * (gen_ortho ? 1.0 : d);
            B[1] = yn * (gen_ortho ? 1.0 : d);
            B[2] = d;
            B[3] = 1.0;
        }
        vdi_mat4_transform(W.qworld, B, Bw);
        for (k = 0; k < 3; k++)
            Bw[k] /= Bw[3];
        Bw[3] = 1.0;
        /* the new camera */
        {
            double th = 6.2831853 * scene_rnd(), ph = 1.2 * (scene_rnd() - 0.5), dist;
            double geye[3];
            vdi_view_eye(g->view, geye);
            dist = kind == 1 ? 0.3 + 0.5 * scene_rnd() : 1.5 + 2.5 * scene_rnd();
            for (k = 0; k < 3; k++)
                eyew[k] = c[k];
            eyew[0] += dist * r * cos(th) * cos(ph);
            eyew[1] += dist * r * sin(th) * cos(ph);
            eyew[2] += dist * r * sin(ph);
            if (kind == 2)   /* behind the generating eye */
                for (k = 0; k < 3; k++)
                    eyew[k] = geye[k] + (geye[k] - c[k]) * (0.2 + scene_rnd());
            vdi_mat4_lookat(eyew, Bw, g->up, W.view);
        }
        W.new_ortho = kind == 3;
        W.near = 0.01 * r;
        W.far = 20.0 * r;
        if (W.new_ortho) {
            double dir[4];
            vdi_mat4_ortho(-r, r, -r, r, W.near, W.far, W.proj);
            dir[0] = W.view[2];
            dir[1] = W.view[6];
            dir[2] = W.view[10];
            dir[3] = 0.0;
            world_to_q(g, dir, W.K);
            /* V: the unit direction towards the viewer, in Q */
            for (k = 0; k < 4; k++)
                V[k] = W.K[k];
            vlen = 1.0;
        } else {
            double ew[4] = { eyew[0], eyew[1], eyew[2], 1.0 };
            vdi_mat4_perspective(50.0, 1.0, W.near, W.far, W.proj);
            world_to_q(g, ew, W.K);
            for (k = 0; k < 4; k++)
                V[k] = W.K[k] - B[k];
            vlen = sqrt((ew[0] - Bw[0]) * (ew[0] - Bw[0]) + (ew[1] - Bw[1]) * (ew[1] - Bw[1]) +
                        (ew[2] - Bw[2]) * (ew[2] - Bw[2]));
        }
        for (k = 0; k < 4; k++)
            P[k] = B[k];
        vertex(&W, P, &v);
        fragment(&W, &v, model);
        exact(&W, P, V, vlen, pc, exact_out);
        {
            double e = 0.0;
            for (k = 0; k < 4; k++)
                e = fmax(e, fabs((double)model[k] - exact_out[k]));
            CHECK(e <= BOUND && model[3] == model[3],
                  "%s gen, kind %d, tile (%u, %u), brick %llu: model %.6f %.6f %.6f %.6f, exact %.6f %.6f "
                  "%.6f %.6f", gen_ortho ? "ortho" : "persp", kind, W.tx, W.ty,
                  (unsigned long long)W.brick, model[0],
                  model[1], model[2], model[3], exact_out[0], exact_out[1], exact_out[2],
                  exact_out[3]);
            worst = fmax(worst, e);
            sum += e;
            deep += exact_out[3] > 0.5;
        }
        done++;
    }
    free(pc);
    vdi__bricks_free(&bk);
    CHECK(done == trials, "only %d of %d trials found a tile with data", done, trials);
    *mean_out = done ? sum / done : 0.0;
    *opaque_out = deep;
    return worst;
}

/* The walk along whole rays, as GL draws it: for the pixel centres of the
 * golden poses (scenes.h), every brick whose dilated box (box.vert's
 * margin) the visible ray meets gets a fragment at the middle of that
 * piece, as the rasterizer gives it one; the fragments composite front to
 * back in the ray's order, and the pixel is compared with the CPU reference
 * renderer (runtime-cpu, the truth of the golden images). The golden poses
 * put some pixel rays exactly on frustum edges and corners (ties: a ray
 * through a column corner, through an opaque edge), which float and double
 * settle differently; so the walk must match the reference for the ray or
 * for the ray moved by 1e-5 pixel along x or y (scene_references), the
 * error of a pixel being the smallest of those five. Returns the worst
 * error; *n_out counts the pixels with data, *ties those where the five
 * references differ. */
static double pose_rays(vdi_image *img, int gen_ortho, long *n_out, long *ties)
{
    const vdi_header *g = &img->h;
    uint32_t w = g->width, h = g->height, ntx = (w + T - 1) / T, nty = (h + T - 1) / T;
    vdi__bricks bk;
    vdi_cpu_options co;
    vdi_cpu_renderer *cr = NULL;
    world W;
    double worst = 0.0;
    float *ref = malloc(sizeof *ref * 4 * (size_t)w * h * SCENE_REFS), *frag = NULL;
    double *fu = NULL;
    uint64_t cap = 0;
    int pose, k, m;
    long n = 0, nt = 0;
    memset(&W, 0, sizeof W);
    memset(&co, 0, sizeof co);
    co.use_quantized = 1;
    if (!ref || vdi__bricks_build(w, h, T, img->offsets, img->qseg, &bk) != 0) {
        CHECK(0, "pose rays: out of memory");
        free(ref);
        return 1.0;
    }
    cap = bk.count + 1;
    frag = malloc(sizeof *frag * 4 * (size_t)cap);
    fu = malloc(sizeof *fu * (size_t)cap);
    if (!frag || !fu || vdi_cpu_create(img, &co, &cr) != VDI_CPU_OK) {
        CHECK(0, "pose rays: out of memory");
        goto done;
    }
    world_init(&W, img, gen_ortho, &bk);
    for (pose = 0; pose < SCENE_POSES; pose++) {
        double pv[16], inv[16], eyew[3];
        uint32_t px, py;
        const char *name = scene_pose(g, pose, w, h, W.view, W.proj);
        if (scene_references(cr, W.view, W.proj, w, h, ref) != 0) {
            CHECK(0, "pose %d: the CPU reference failed", pose);
            continue;
        }
        W.new_ortho = W.proj[15] == 1.0;
        /* near and far from the projection (vdi_mat4_perspective, _ortho) */
        if (W.new_ortho) {
            W.near = (W.proj[14] + 1.0) / W.proj[10];
            W.far = (W.proj[14] - 1.0) / W.proj[10];
        } else {
            W.near = W.proj[14] / (W.proj[10] - 1.0);
            W.far = W.proj[14] / (W.proj[10] + 1.0);
        }
        vdi_mat4_mul(W.proj, W.view, pv);
        vdi_mat4_invert(pv, inv);
        vdi_view_eye(W.view, eyew);
        if (W.new_ortho) {
            double dir[4];
            dir[0] = W.view[2];
            dir[1] = W.view[6];
            dir[2] = W.view[10];
            dir[3] = 0.0;
            world_to_q(g, dir, W.K);
        } else {
            double ew[4];
            ew[0] = eyew[0];
            ew[1] = eyew[1];
            ew[2] = eyew[2];
            ew[3] = 1.0;
            world_to_q(g, ew, W.K);
        }
        for (py = 0; py < h; py++)
            for (px = 0; px < w; px++) {
                double ndc[4], Xw[4], Xq[4], V[4], xe[4], un, uf, e, acc[4] = { 0, 0, 0, 0 };
                uint64_t t, i, nf = 0, f;
                size_t pix = (size_t)py * w + px;
                const float *R = ref + 4 * pix;
                ndc[0] = -1.0 + (px + 0.5) * 2.0 / w;
                ndc[1] = 1.0 - (py + 0.5) * 2.0 / h;
                ndc[2] = 0.0;
                ndc[3] = 1.0;
                vdi_mat4_transform(inv, ndc, Xw);
                for (k = 0; k < 3; k++)
                    Xw[k] /= Xw[3];
                Xw[3] = 1.0;
                world_to_q(g, Xw, Xq);
                for (k = 0; k < 4; k++)
                    V[k] = W.new_ortho ? W.K[k] : W.K[k] - Xq[k];
                /* the visible ray X(u) = Xq + u V: eye depth a (1 - u)
                 * (perspective) or a - u (orthographic) in [near, far] */
                vdi_mat4_transform(W.view, Xw, xe);
                un = W.new_ortho ? -xe[2] - W.near : 1.0 - W.near / -xe[2];
                uf = W.new_ortho ? -xe[2] - W.far : 1.0 - W.far / -xe[2];
                for (t = 0; t < (uint64_t)ntx * nty; t++)
                    for (i = bk.offsets[t]; i < bk.offsets[t + 1]; i++) {
                        double gp[6], gv[6], lo = uf, hi = un;
                        double x0, x1, y0, y1, df, db, dm, P[4], key;
                        int ok = 0;
                        varyings v;
                        W.tx = (uint32_t)(t % ntx);
                        W.ty = (uint32_t)(t / ntx);
                        W.brick = i;
                        W.cf = bk.box[i].front;
                        W.cb = bk.box[i].back;
                        /* the exact box's piece orders the fragments along the
                         * ray (as order.c's order does); box.vert's dilated box
                         * (VDI_MARGIN = 1/64) decides which bricks get one */
                        key = -1e300;
                        for (m = 0; m < 2; m++) {
                            double mg = m ? 1.0 / 64.0 : 0.0, ex, ey;
                            brick_rect(&W, &x0, &x1, &y0, &y1);
                            ex = mg * (x1 - x0);
                            ey = mg * (y1 - y0);
                            x0 -= ex;
                            x1 += ex;
                            y1 += ey;
                            y0 -= ey;
                            dm = mg * fmax(W.cb - W.cf, 1.0);
                            df = g->depth_near + (W.cf - dm) * W.step;
                            db = g->depth_near + (W.cb + dm) * W.step;
                            gfun(gen_ortho, x0, x1, y0, y1, df, db, Xq, gp);
                            gfun(gen_ortho, x0, x1, y0, y1, df, db, V, gv);
                            lo = uf;
                            hi = un;
                            ok = clip_line(gp, gv, 0, &lo, &hi);
                            if (m == 0 && ok && hi > lo)
                                key = hi;
                        }
                        if (!ok || !(hi > lo))
                            continue;
                        for (k = 0; k < 4; k++)
                            P[k] = Xq[k] + 0.5 * (lo + hi) * V[k];
                        vertex(&W, P, &v);
                        fragment(&W, &v, frag + 4 * nf);
                        fu[nf++] = key > -1e300 ? key : 0.5 * (lo + hi);
                    }
                /* front to back: the largest u (nearest the eye) first */
                while (nf) {
                    uint64_t best = 0;
                    for (f = 1; f < nf; f++)
                        if (fu[f] > fu[best])
                            best = f;
                    for (k = 0; k < 4; k++)
                        acc[k] += (1.0 - acc[3]) * frag[4 * best + (uint64_t)k];
                    fu[best] = fu[nf - 1];
                    memcpy(frag + 4 * best, frag + 4 * (nf - 1), 4 * sizeof *frag);
                    nf--;
                }
                (void)scene_ref_nearest(acc, ref, (size_t)w * h, pix, &e);
                nt += scene_ref_tie(ref, (size_t)w * h, pix, BOUND);
                CHECK(e <= BOUND && acc[3] == acc[3],
                      "tile %u, pose %d (%s), pixel (%u, %u): walk %.6f %.6f %.6f %.6f, "
                      "runtime-cpu %.6f %.6f %.6f %.6f", T, pose, name, px, py, acc[0], acc[1],
                      acc[2], acc[3], R[0], R[1], R[2], R[3]);
                worst = fmax(worst, e);
                n += R[3] > 0.0f;
            }
    }
done:
    vdi_cpu_destroy(cr);
    free(ref);
    free(frag);
    free(fu);
    vdi__bricks_free(&bk);
    *n_out = n;
    *ties = nt;
    return worst;
}

int main(void)
{
    vdi_image *rgba = scene_synthetic(64, 48, 0, 0), *grey = scene_synthetic(48, 40, 1, 1);
    double mean, w1, w2;
    int deep1, deep2;
    if (!rgba || !grey)
        return 1;
    w1 = run(rgba, 20000, 0, &mean, &deep1);
    printf("walk model, perspective generation: 20000 fragments, max error %.3g, mean %.3g "
           "(%d with opacity > 0.5)\n", w1, mean, deep1);
    w2 = run(grey, 20000, 1, &mean, &deep2);
    printf("walk model, orthographic generation: 20000 fragments, max error %.3g, mean %.3g "
           "(%d with opacity > 0.5)\n", w2, mean, deep2);
    CHECK(deep1 > 2000 && deep2 > 2000, "too few fragments crossed opaque parts: the test is weak");
    {
        static const uint32_t tiles[4] = { 16, 8, 5, 1 };
        int i;
        for (i = 0; i < 4; i++) {
            long n1, n2, t1, t2;
            double r1, r2;
            T = tiles[i];
            r1 = pose_rays(rgba, 0, &n1, &t1);
            r2 = pose_rays(grey, 1, &n2, &t2);
            printf("walk model, whole rays of the %d golden poses, tile %u: %ld + %ld pixels "
                   "(%ld + %ld ties), max error %.3g / %.3g against runtime-cpu (bound %g)\n",
                   SCENE_POSES, T, n1, n2, t1, t2, r1, r2, BOUND);
        }
        T = 8;
    }
    vdi_image_destroy(rgba);
    vdi_image_destroy(grey);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("walk model: all checks passed (bound %g)\n", BOUND);
    return 0;
}
