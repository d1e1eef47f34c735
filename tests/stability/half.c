/* half.c — the mediump model of the GLES2 fragment math (README,
 * "Precision"): the back-face fragment of a supersegment's box traces the
 * view ray backwards to its entry in box-local coordinates (box [-1, 1]^3,
 * the generating ray along local z, so mu = 2 local units), then
 * kappa = 1 - exp2((l / mu) L2) with L2 = log2(1 - alpha) clamped to
 * >= -24 (paper Eq. 6 in the form the runtime uses: no pow(), no division
 * by mu per fragment). Evaluated in _Float16 with one rounding per
 * operation (ES 1.00 mediump is at least this), in float32, and compared
 * with the float64 reference -expm1((l / mu) log1p(-alpha)) on the exact
 * l. One row per precision: worst error against the first-order bound. */
#include <math.h>
#include <stdio.h>

#include "stab.h"

__extension__ typedef _Float16 half;

#define UH (1.0 / 2048.0)   /* 2^-11, the unit roundoff of binary16 */

static uint32_t rng = 0x9e3779b9u;
static double rnd(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return (rng >> 8) / 16777216.0;
}

/* The clamp: a float alpha below 1 has log2(1 - alpha) >= -24; alpha = 1
 * (log2 0 = -inf) maps to -2^14, finite in binary16 so that r = 0 gives
 * x = 0 and not 0 * inf = NaN, and large enough that kappa = 1 to 2^-24
 * for r > 1.5e-3 (an earlier choice, -24, left an opaque supersegment
 * crossed over 1% of its length with kappa = 0.15: see the README). */
static double l2_clamped(double alpha)
{
    return alpha < 1.0 ? log2(1.0 - alpha) : -16384.0;
}

/* Entry distance backwards from the back-face point o along -d. */
static half frag_half(const double o[3], const double d[3], double alpha)
{
    half t = (half)65504.0f, L2 = (half)(float)l2_clamped(alpha), r, x, e, k;
    int i;
    for (i = 0; i < 3; i++) {
        half oi = (half)(float)o[i], di = (half)(float)d[i], s, num, ti;
        if (di == (half)0.0f)
            continue;
        s = di > (half)0.0f ? (half)1.0f : (half)-1.0f;
        num = oi * s;
        num = num + (half)1.0f;
        di = di * s;
        ti = num / di;
        if (ti < t)
            t = ti;
    }
    r = t * (half)0.5f;        /* l / mu, mu = 2 */
    x = r * L2;
    e = (half)exp2f((float)x);
    k = (half)1.0f - e;
    return k;
}

static float frag_float(const double o[3], const double d[3], double alpha)
{
    float t = 3.0e38f, L2 = (float)l2_clamped(alpha);
    int i;
    for (i = 0; i < 3; i++) {
        float oi = (float)o[i], di = (float)d[i], s, ti;
        if (di == 0.0f)
            continue;
        s = di > 0.0f ? 1.0f : -1.0f;
        ti = (oi * s + 1.0f) / (di * s);
        if (ti < t)
            t = ti;
    }
    return 1.0f - exp2f(t * 0.5f * L2);
}

/* float64 reference on the exact geometry; *r gets l / mu, *dl the
 * absolute bound of the half evaluation of t (README). */
static double frag_ref(const double o[3], const double d[3], double alpha, double *r,
                       double *dt)
{
    double t = INFINITY;
    int i, best = 0;
    for (i = 0; i < 3; i++) {
        double s, ti;
        if (d[i] == 0.0)
            continue;
        s = d[i] > 0.0 ? 1.0 : -1.0;
        ti = (o[i] * s + 1.0) / (d[i] * s);
        if (ti < t) {
            t = ti;
            best = i;
        }
    }
    *r = 0.5 * t;
    /* inputs rounded (o, d: 1 u each), numerator 2 roundings on a value
     * <= 2, the division 1 more: dt <= (4 t + 3 / |d|) u */
    *dt = 4.0 * t + 3.0 / fabs(d[best]);   /* in units of the roundoff */
    if (alpha >= 1.0)
        return t > 0.0 ? 1.0 : 0.0;
    return -expm1(*r * log1p(-alpha));
}

/* First-order bound for unit roundoff u: d kappa = (1 - kappa) ln 2 |L2|
 * d r, d r = (dt / 2 + 2 r) u (r = t / 2 and its product with L2), plus
 * exp2's error (3 + 2 |x|) u (the GLSL ES 3.00 highp accuracy of exp2, the
 * only one the ES specifications state) and the final subtraction. */
static double bound(double u, double tr, double L2, double dt, double r, double x)
{
    return tr * log(2.0) * L2 * (0.5 * dt + 2.0 * r) * u + u * (3.0 + 2.0 * x) * tr + u;
}

void stab_half_cases(void)
{
    static const double alphas[] = { 1e-4, 1e-2, 0.1, 0.5, 0.9, 0.999, 1.0 - 1.0 / 16777216.0, 1.0 };
    /* worst error over bound, per group: [0] alpha < 1 in half, [1] in
     * float, [2] alpha = 1 in half (r >= 2^-9), [3] in float */
    double err[4] = { 0, 0, 0, 0 }, bnd[4] = { 0, 0, 0, 0 }, worst[4] = { -1, -1, -1, -1 };
    double e16_32 = 0.0, amax = 0.0, abnd = 0.0, fmax_ = 0.0, fbnd = 0.0;
    uint64_t bad = 0, tried = 0;
    int n, a, g;
    for (n = 0; n < 20000; n++) {
        double o[3], d[3], len = 0.0;
        int i, face = (int)(rnd() * 6.0) % 6;
        /* a unit direction, 1 in 8 of them grazing (one component tiny) */
        for (i = 0; i < 3; i++) {
            d[i] = 2.0 * rnd() - 1.0;
            if (n % 8 == 0 && i == n % 3)
                d[i] = (rnd() - 0.5) * 1e-3;
            len += d[i] * d[i];
        }
        len = sqrt(len);
        if (!(len > 0.0))
            continue;
        for (i = 0; i < 3; i++)
            d[i] /= len;
        /* a point on a back face: the face the ray leaves through */
        for (i = 0; i < 3; i++)
            o[i] = 2.0 * rnd() - 1.0;
        if (d[face / 2] == 0.0)
            continue;
        o[face / 2] = d[face / 2] > 0.0 ? 1.0 : -1.0;
        for (a = 0; a < (int)(sizeof alphas / sizeof alphas[0]); a++) {
            double r, dt, ref = frag_ref(o, d, alphas[a], &r, &dt);
            double kh = (double)frag_half(o, d, alphas[a]);
            double kf = (double)frag_float(o, d, alphas[a]);
            double L2 = fabs(l2_clamped(alphas[a]));
            double x = r * L2, tr = 1.0 - ref, clamp = 0.0, b, e;
            tried++;
            if (!isfinite(kh) || !isfinite(kf)) {
                bad++;
                continue;
            }
            if (alphas[a] >= 1.0) {
                /* The CPU reference has kappa = 1 for l > 0; the clamped
                 * form deviates by 2^(-2^14 r): counted where r >= 2^-9
                 * (at most 2^-32 there), at the sensitivity of L2 = 2^14. */
                if (r < 1.0 / 512.0)
                    continue;
                clamp = exp2(-16384.0 * r);
                tr = clamp;
                g = 2;
            } else {
                g = 0;
                if (fabs(kh - kf) > e16_32)
                    e16_32 = fabs(kh - kf);
            }
            b = bound(UH, tr, L2, dt, r, x) + clamp;
            e = fabs(kh - ref);
            if (g == 0 && e > amax) {
                amax = e;
                abnd = b;
            }
            if (e / b > worst[g]) {
                worst[g] = e / b;
                err[g] = e;
                bnd[g] = b;
            }
            b = bound(STAB_UF, tr, L2, dt, r, x) + clamp;
            e = fabs(kf - ref);
            if (g == 0 && e > fmax_) {
                fmax_ = e;
                fbnd = b;
            }
            if (e / b > worst[g + 1]) {
                worst[g + 1] = e / b;
                err[g + 1] = e;
                bnd[g + 1] = b;
            }
        }
    }
    stab_row("mediump fragment math", "_Float16 vs f64, a<1", err[0], bnd[0], bad);
    stab_row("mediump fragment math", "_Float16 max abs err, a<1", amax, abnd, bad);
    stab_row("mediump fragment math", "float32 vs f64, a<1", err[1], bnd[1], bad);
    stab_row("mediump fragment math", "float32 max abs err, a<1", fmax_, fbnd, bad);
    stab_row("mediump fragment math", "_Float16 vs f64, a=1", err[2], bnd[2], bad);
    stab_row("mediump fragment math", "float32 vs f64, a=1", err[3], bnd[3], bad);
    printf("| %-30s | %-22s | %10.3g | %10s | %s |\n", "mediump fragment math",
           "_Float16 vs f32, a<1", e16_32, "(info)", "-");
    stab_check("mediump fragment math", "fragments", tried > 100000, "160000 evaluated");
}
