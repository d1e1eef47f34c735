/* test_gles2_f16.c — a CPU model of the fragment math of shaders/box.frag
 * (with the varyings of shaders/box.vert) in three precisions, against the
 * exact ray/box intersection in double:
 *   - float: the highp path (GL_FRAGMENT_PRECISION_HIGH);
 *   - _Float16 with every operation rounded: the mediump-only path at its
 *     weakest (GLSL ES 1.00 mediump: 2^-10 relative, range 2^+-14; fp16 is
 *     2^-11 relative). Varyings are rounded to fp16 on entry.
 * Random boxes of a 64x48 perspective VDI seen from random perspective
 * cameras (0.3 to 4 radii from the centre, some inside), the fragment on a
 * back face of the dilated box (as rasterized) or, half of them, inside it
 * (a silhouette triangle, order.c), its ray through the box.
 * It reports and bounds the error in kappa and in l / mu.
 *
 * Why mediump holds: every varying is a box-local quantity, O(1) at the
 * fragment (constraints divided by the box's extent, the eye-space position
 * divided by the box's distance L) or a per-box constant (the eye's
 * constraint values divided by lv = L / mu, also O(1)); the ray parameter
 * is in units of mu / |V|, so the box's piece of it is O(1) long whatever
 * the distance. Entry and exit are ratios of such values, so their error is
 * relative (a few 2^-11), and l / mu = (uhi - ulo) |v_pe| carries it into
 * kappa = 1 - 2^(log2(1 - alpha) l / mu), whose derivative in l / mu is at
 * most |log2(1 - alpha)| 2^(...) ln 2 <= 1 / e per unit of relative error.
 *
 * This file uses _Float16 (a GCC extension on x86-64): it is compiled
 * without -pedantic (tests/gles2/module.mk). */
#include "scenes.h"

typedef struct varyings {
    double plo[3], phi[3], klo[3], khi[3];
    double col_a, aux[4], pe[3];
} varyings;

/* The fragment shader in type T, every operation rounded to T by R(). */
/* A ray in a face plane (|g(V)| < PAR, |g(P)| < TOL): x0, y1 and the
 * front closed (inside), x1, y0 and the back open (outside), as box.frag. */
static const int CLOSED_LO[3] = { 1, 0, 1 };
#define FRAG_MODEL(NAME, T, EPS, BIG, TOL, PAR)                                        \
    static double NAME(const varyings *v)                                              \
    {                                                                                  \
        T plo[3], phi[3], vlo[3], vhi[3], hi = (T)(BIG), lo = (T)(-(BIG)), umax, pe2, len; \
        T lmu, kappa, e;                                                               \
        int i;                                                                         \
        for (i = 0; i < 3; i++) {                                                      \
            T klo = (T)v->klo[i], khi = (T)v->khi[i];                                   \
            plo[i] = (T)v->plo[i];                                                     \
            phi[i] = (T)v->phi[i];                                                     \
            vlo[i] = (T)(klo - (T)(plo[i] * (T)v->aux[1]));                           \
            vhi[i] = (T)(khi - (T)(phi[i] * (T)v->aux[1]));                           \
            if ((vlo[i] < (T)0.0f ? (T)-vlo[i] : vlo[i]) < (T)(PAR) &&                 \
                (plo[i] < (T)0.0f ? (T)-plo[i] : plo[i]) < (T)(TOL)) {                 \
                plo[i] = CLOSED_LO[i] ? (T)1.0f : (T)-1.0f;                            \
                vlo[i] = (T)0.0f;                                                      \
            }                                                                          \
            if ((vhi[i] < (T)0.0f ? (T)-vhi[i] : vhi[i]) < (T)(PAR) &&                 \
                (phi[i] < (T)0.0f ? (T)-phi[i] : phi[i]) < (T)(TOL)) {                 \
                phi[i] = CLOSED_LO[i] ? (T)-1.0f : (T)1.0f;                            \
                vhi[i] = (T)0.0f;                                                      \
            }                                                                          \
        }                                                                              \
        {                                                                              \
            T pz = (T)(-(T)v->pe[2]);                                                  \
            T den = pz > (T)(EPS) ? pz : (T)(EPS);                                     \
            umax = (T)((T)((T)1.0f - (T)((T)v->aux[2] / den)) * (T)v->aux[3]);         \
            if (umax > (T)(BIG)) umax = (T)(BIG);                                      \
        }                                                                              \
        for (i = 0; i < 3; i++) {                                                      \
            T avl = vlo[i] < (T)0.0f ? (T)-vlo[i] : vlo[i];                            \
            T avh = vhi[i] < (T)0.0f ? (T)-vhi[i] : vhi[i];                            \
            T rl = (T)(plo[i] / (avl > (T)(EPS) ? avl : (T)(EPS)));                    \
            T rh = (T)(phi[i] / (avh > (T)(EPS) ? avh : (T)(EPS)));                    \
            T nl = vlo[i] < (T)0.0f ? (T)1.0f : (T)0.0f;                               \
            T nh = vhi[i] < (T)0.0f ? (T)1.0f : (T)0.0f;                               \
            T h1 = (T)(rl + (T)((T)(BIG) * (T)((T)1.0f - nl)));                        \
            T h2 = (T)(rh + (T)((T)(BIG) * (T)((T)1.0f - nh)));                        \
            T l1 = (T)((T)-rl - (T)((T)(BIG) * nl));                                   \
            T l2 = (T)((T)-rh - (T)((T)(BIG) * nh));                                   \
            T hm = h1 < h2 ? h1 : h2, lm = l1 > l2 ? l1 : l2;                          \
            if (hm < hi) hi = hm;                                                      \
            if (lm > lo) lo = lm;                                                      \
        }                                                                              \
        if (umax < hi) hi = umax;                                                      \
        pe2 = (T)((T)((T)v->pe[0] * (T)v->pe[0]) + (T)((T)v->pe[1] * (T)v->pe[1]));    \
        pe2 = (T)(pe2 + (T)((T)v->pe[2] * (T)v->pe[2]));                               \
        len = (T)sqrtf((float)pe2);                                                    \
        lmu = (T)(hi - lo);                                                            \
        if (lmu < (T)0.0f) lmu = (T)0.0f;                                              \
        lmu = (T)(lmu * len);                                                          \
        if (lmu > (T)2048.0f) lmu = (T)2048.0f;                                        \
        e = (T)((T)((T)v->aux[0] * (T)(lo <= hi ? 1.0f : 0.0f)) +                      \
                (T)((T)v->col_a * lmu));                                               \
        kappa = (T)((T)1.0f - (T)exp2f((float)e));                                     \
        return (double)kappa;                                                          \
    }

FRAG_MODEL(frag_highp, float, 1.0e-30f, 1.0e30f, 1.0e-5f, 1.0e-6f)
FRAG_MODEL(frag_mediump, _Float16, 6.1035156e-5f, 16384.0f, 3.90625e-3f, 6.1035156e-5f)

#define MARGIN (1.0 / 64.0)

static double rnd(void) { return scene_rnd(); }

int main(void)
{
    vdi_image *img = scene_synthetic(64, 48, 0, 0);
    double qeye[16], qworld[16], pinv[16], vinv[16], a[16];
    double worst_h = 0.0, worst_m = 0.0, worst_rel_h = 0.0, worst_rel_m = 0.0;
    double sum_m = 0.0;
    long trials = 0, t, bad = 0;
    double step;
    const vdi_header *g;
    if (!img)
        return 1;
    g = &img->h;
    step = (g->depth_far - g->depth_near) / 65535.0;
    /* Q -> gen eye -> world (as runtime.c's q_maps, perspective) */
    memset(a, 0, sizeof a);
    a[0] = a[5] = 1.0;
    a[10] = -g->proj[10];
    a[14] = g->proj[14];
    a[11] = 1.0;
    vdi_mat4_invert(g->proj, pinv);
    vdi_mat4_invert(g->view, vinv);
    vdi_mat4_mul(pinv, a, qeye);
    vdi_mat4_mul(vinv, qeye, qworld);

    for (t = 0; t < 200000 && trials < 60000; t++) {
        uint64_t p, i;
        double view[16], proj[16], m[16], eyew[3], c[3], K[4], e4[4], c4[4], pw4[4];
        double x0, x1, y0, y1, df, db, cf, cb, alpha, mu, L, kinv[3];
        double B[3], dir[3], tin = 0.0, tout = 1e30, lex, kex, dist;
        double qP[4], pe[4], q[4], wq, r = 0.0;
        varyings v;
        int k, ok = 1, face;
        /* a random non-empty list and one of its boxes */
        p = (uint64_t)(rnd() * 64 * 48);
        if (img->offsets[p] == img->offsets[p + 1])
            continue;
        i = img->offsets[p] + (uint64_t)(rnd() * (double)(img->offsets[p + 1] - img->offsets[p]));
        cf = img->qseg[i].front;
        cb = img->qseg[i].back;
        if (cb == cf)
            continue;   /* thin boxes: kappa = alpha, no l / mu to model */
        alpha = vdi_alpha_decode(img->qseg[i].a);   /* spec 7.2 */
        if (alpha >= 1.0)
            continue;
        x0 = -1.0 + 2.0 * (double)(p % 64) / 64;
        x1 = x0 + 2.0 / 64;
        y1 = 1.0 - 2.0 * (double)(p / 64) / 48;
        y0 = y1 - 2.0 / 48;
        df = g->depth_near + cf * step;
        db = g->depth_near + cb * step;
        /* a random camera */
        for (k = 0; k < 3; k++) {
            c[k] = 0.5 * (g->bounds_min[k] + g->bounds_max[k]);
            r += 0.25 * (g->bounds_max[k] - g->bounds_min[k]) * (g->bounds_max[k] - g->bounds_min[k]);
        }
        r = sqrt(r);
        dist = rnd() < 0.2 ? 0.3 + 0.5 * rnd() : 1.5 + 2.5 * rnd();
        {
            double th = 6.2831853 * rnd(), ph = 1.2 * (rnd() - 0.5);
            eyew[0] = c[0] + dist * r * cos(th) * cos(ph);
            eyew[1] = c[1] + dist * r * sin(th) * cos(ph);
            eyew[2] = c[2] + dist * r * sin(ph);
        }
        /* a point B inside the box (Q space -> world) and the ray to it */
        {
            double xn = x0 + (x1 - x0) * rnd(), yn = y0 + (y1 - y0) * rnd();
            double d = df + (db - df) * rnd(), qb[4] = { xn * d, yn * d, d, 1.0 }, wb[4];
            vdi_mat4_transform(qworld, qb, wb);
            for (k = 0; k < 3; k++)
                B[k] = wb[k] / wb[3];
        }
        vdi_mat4_lookat(eyew, B, g->up, view);
        vdi_mat4_perspective(50.0, 64.0 / 48.0, 0.01 * r, 10.0 * r, proj);
        for (k = 0; k < 3; k++)
            dir[k] = B[k] - eyew[k];
        /* exact crossing of the exact box along eye + s dir (s >= near) */
        {
            double o4[4] = { eyew[0], eyew[1], eyew[2], 1.0 }, d4[4] = { dir[0], dir[1], dir[2], 0.0 };
            double qo[4], qd[4], go[6], gd[6], eo[4], ed[4], co[4], cd[4];
            double dn = 0.01 * r / sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
            vdi_mat4_transform(g->view, o4, eo);
            vdi_mat4_transform(g->view, d4, ed);
            vdi_mat4_transform(g->proj, eo, co);
            vdi_mat4_transform(g->proj, ed, cd);
            qo[0] = co[0]; qo[1] = co[1]; qo[2] = -eo[2]; qo[3] = 1.0;
            qd[0] = cd[0]; qd[1] = cd[1]; qd[2] = -ed[2]; qd[3] = 0.0;
#define GF(Q, G) do { G[0] = Q[0] - x0 * Q[2]; G[1] = x1 * Q[2] - Q[0]; \
                      G[2] = Q[1] - y0 * Q[2]; G[3] = y1 * Q[2] - Q[1]; \
                      G[4] = Q[2] - df * Q[3]; G[5] = db * Q[3] - Q[2]; } while (0)
            GF(qo, go);
            GF(qd, gd);
            /* the near plane: the new eye's depth along dir grows 1:1 with
             * the planar depth of the camera looking at B; use s >= dn */
            tin = dn;
            for (k = 0; k < 6 && ok; k++) {
                if (gd[k] > 0.0)
                    tin = fmax(tin, -go[k] / gd[k]);
                else if (gd[k] < 0.0)
                    tout = fmin(tout, -go[k] / gd[k]);
                else if (go[k] < 0.0)
                    ok = 0;
            }
            if (!ok || !(tout > tin))
                continue;
            /* the exit through the dilated box: where the rasterized back
             * face is; the first dilated constraint to fail after tout */
            {
                double gdil[6], tx = 1e30;
                double mx = MARGIN * (x1 - x0), my = MARGIN * (y1 - y0), md = MARGIN * (db - df);
                double g2[6], g3[6];
                (void)gdil;
                for (k = 0; k < 6; k++) {
                    g2[k] = go[k];
                    g3[k] = gd[k];
                }
                /* dilated: x0 - mx etc. */
                g2[0] += mx * qo[2]; g3[0] += mx * qd[2];
                g2[1] += mx * qo[2]; g3[1] += mx * qd[2];
                g2[2] += my * qo[2]; g3[2] += my * qd[2];
                g2[3] += my * qo[2]; g3[3] += my * qd[2];
                g2[4] += md * qo[3]; g3[4] += md * qd[3];
                g2[5] += md * qo[3]; g3[5] += md * qd[3];
                face = -1;
                for (k = 0; k < 6; k++)
                    if (g3[k] < 0.0 && -g2[k] / g3[k] < tx) {
                        tx = -g2[k] / g3[k];
                        face = k;
                    }
                if (face < 0)
                    continue;
                /* half of the fragments: a point inside the dilated box
                 * (beyond the near plane), where a triangle of a box drawn
                 * as its silhouette hexagon (order.c) cuts through it */
                if (rnd() < 0.5) {
                    double te = dn;
                    for (k = 0; k < 6; k++)
                        if (g3[k] > 0.0)
                            te = fmax(te, -g2[k] / g3[k]);
                    if (te < tx)
                        tx = te + (tx - te) * rnd();
                }
                for (k = 0; k < 4; k++)
                    qP[k] = qo[k] + tx * qd[k];
            }
            lex = (tout - tin) * sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        }
        /* mu (Eq. 6) and kappa, exact */
        {
            double dq[4] = { 0.5 * (x0 + x1), 0.5 * (y0 + y1), 1.0, 0.0 }, de[4];
            vdi_mat4_transform(qeye, dq, de);
            mu = (db - df) * sqrt(de[0] * de[0] + de[1] * de[1] + de[2] * de[2]);
        }
        kex = -expm1((lex / mu) * log1p(-alpha));
        /* the varyings at P (exact linear functions of the fragment's point) */
        vdi_mat4_mul(view, qworld, m);
        vdi_mat4_transform(m, qP, pe);
        for (k = 0; k < 4; k++)
            q[k] = qP[k];
        wq = q[2];
        kinv[0] = 1.0 / ((x1 - x0) * db);
        kinv[1] = 1.0 / ((y1 - y0) * db);
        kinv[2] = 1.0 / fmax(db - df, step);
        {
            double p4[4] = { eyew[0], eyew[1], eyew[2], 1.0 };
            vdi_mat4_transform(g->view, p4, e4);
            vdi_mat4_transform(g->proj, e4, c4);
            K[0] = c4[0]; K[1] = c4[1]; K[2] = -e4[2]; K[3] = 1.0;
        }
        v.plo[0] = (q[0] - x0 * wq) * kinv[0];
        v.plo[1] = (q[1] - y0 * wq) * kinv[1];
        v.plo[2] = (q[2] - df * q[3]) * kinv[2];
        v.phi[0] = (x1 * wq - q[0]) * kinv[0];
        v.phi[1] = (y1 * wq - q[1]) * kinv[1];
        v.phi[2] = (db * q[3] - q[2]) * kinv[2];
        v.klo[0] = (K[0] - x0 * K[2]) * kinv[0];
        v.klo[1] = (K[1] - y0 * K[2]) * kinv[1];
        v.klo[2] = (K[2] - df * K[3]) * kinv[2];
        v.khi[0] = (x1 * K[2] - K[0]) * kinv[0];
        v.khi[1] = (y1 * K[2] - K[1]) * kinv[1];
        v.khi[2] = (db * K[3] - K[2]) * kinv[2];
        {
            double dm = 0.5 * (df + db), qc[4] = { 0.5 * (x0 + x1) * dm, 0.5 * (y0 + y1) * dm, dm, 1.0 }, pc[4];
            vdi_mat4_transform(m, qc, pc);
            L = sqrt(pc[0] * pc[0] + pc[1] * pc[1] + pc[2] * pc[2]);
        }
        for (k = 0; k < 3; k++) {
            v.pe[k] = pe[k] / L;
            v.klo[k] /= L / mu;
            v.khi[k] /= L / mu;
        }
        v.col_a = log2(1.0 - alpha);   /* -lambda of the code (box.vert) */
        v.aux[0] = 0.0;
        v.aux[1] = mu / L;
        v.aux[2] = 0.01 * r / L;
        v.aux[3] = L / mu;   /* capped for mediump only (box.vert) */
        (void)pw4;
        /* the mediump vertex stage clamps (box.vert) */
        {
            varyings vm = v;
            double kh, km;
            vm.aux[3] = fmin(vm.aux[3], 60000.0);
            for (k = 0; k < 3; k++) {
                vm.klo[k] = fmax(-16384.0, fmin(16384.0, vm.klo[k]));
                vm.khi[k] = fmax(-16384.0, fmin(16384.0, vm.khi[k]));
            }
            kh = frag_highp(&v);
            km = frag_mediump(&vm);
            if (kh != kh || km != km) {
                bad++;
                continue;
            }
            worst_h = fmax(worst_h, fabs(kh - kex));
            worst_m = fmax(worst_m, fabs(km - kex));
            sum_m += fabs(km - kex);
            if (kex > 1e-3) {
                worst_rel_h = fmax(worst_rel_h, fabs(kh - kex) / kex);
                worst_rel_m = fmax(worst_rel_m, fabs(km - kex) / kex);
            }
            (void)face;
            (void)kinv;
            (void)B;
        }
        trials++;
    }
    printf("%ld fragments (random boxes, cameras 0.3-4 radii away, some inside)\n", trials);
    printf("highp (float):     max |kappa error| %.3g (%.3g of 1/255), max relative %.3g\n",
           worst_h, worst_h * 255.0, worst_rel_h);
    printf("mediump (fp16):    max |kappa error| %.3g (%.3g of 1/255), mean %.3g, max relative %.3g\n",
           worst_m, worst_m * 255.0, sum_m / (double)(trials ? trials : 1), worst_rel_m);
    vdi_image_destroy(img);
    if (bad || trials < 10000) {
        fprintf(stderr, "%ld NaN results, %ld trials\n", bad, trials);
        return 1;
    }
    /* The bounds this test holds the shader to (measured values above). */
    if (worst_h > 1e-5 || worst_m > 1.0 / 255.0) {
        fprintf(stderr, "fragment math beyond its bound: highp %.3g (1e-5), mediump %.3g (1/255)\n",
                worst_h, worst_m);
        return 1;
    }
    printf("fragment math: within the bounds (highp 1e-5, mediump 1/255)\n");
    return 0;
}
