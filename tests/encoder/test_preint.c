/* test_preint.c — the transfer function evaluated exactly and pre-integrated
 * over a step (encoder/preint.h) against a float64 quadrature of the same
 * model, on stiff TFs: a shell 0.0002 wide, a spike 2e-9 wide reaching
 * opacity 1, opacity 1e-7 (alpha -> 0), opaque pieces (alpha = 1); then the
 * raycaster end to end on a linear field, where pre-integration is exact at
 * any step, and the segmenter's divisibility (Eq. 4) with it; the sampling
 * rule: the midpoint rule inside a piece, pre-integration across a jump. */
#include "vdi_encoder.h"
#include "../../encoder/preint.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cast.h"
#include "check.h"

static const char *const tfs[] = {
    /* shell: opacity 0.9 over [0.5, 0.5002], ramps of 1e-4 */
    "0 0 0 0 0\n0.4999 1 0 0 0\n0.5 1 0.5 0 0.9\n0.5002 0 0.5 1 0.9\n0.5003 0 0 1 0\n"
    "1 0 0 0 0\n",
    /* spike: 2e-9 wide, to opacity 1 at one point */
    "0 0 0 0 0\n0.3 1 1 1 0\n0.300000001 1 0 1 1\n0.300000002 0 1 1 0\n1 0 0 0 0\n",
    /* faint */
    "0 1 0 0 1e-7\n1 0 1 0 1e-7\n",
    /* opaque pieces */
    "0 0 0 0 0\n0.6 1 0 0 0.5\n0.7 0 1 0 1\n0.8 0 0 1 1\n1 0 0 1 0.2\n",
};

/* ---- the float64 model ------------------------------------------------- */

/* The TF at x in double, by its definition (vdi_encoder.h). */
static void tf_at(const vdi_tf *tf, double x, double c[3], double *a)
{
    const vdi_tf_point *p = tf->points;
    uint32_t i, n = tf->count;
    double w;
    if (x <= p[0].value || n == 1) {
        c[0] = p[0].r; c[1] = p[0].g; c[2] = p[0].b; *a = p[0].opacity;
        return;
    }
    if (x >= p[n - 1].value) {
        c[0] = p[n - 1].r; c[1] = p[n - 1].g; c[2] = p[n - 1].b; *a = p[n - 1].opacity;
        return;
    }
    for (i = 1; p[i].value < x; i++)
        ;
    w = (x - p[i - 1].value) / (p[i].value - p[i - 1].value);
    c[0] = p[i - 1].r + w * ((double)p[i].r - p[i - 1].r);
    c[1] = p[i - 1].g + w * ((double)p[i].g - p[i - 1].g);
    c[2] = p[i - 1].b + w * ((double)p[i].b - p[i - 1].b);
    *a = p[i - 1].opacity + w * ((double)p[i].opacity - p[i - 1].opacity);
}

/* int kappa and int c kappa over [lo, hi] (lo < hi): split at the control
 * points, 8-point Gauss-Legendre on 512 parts of each piece, graded towards
 * the ends (x = t^2 on each half) so that a log singularity where a reaches
 * 1 at a control point is integrated accurately. */
static void integrate(const vdi_tf *tf, double lo, double hi, double *K, double E[3])
{
    static const double gx[4] = { 0.1834346424956498, 0.5255324099163290,
                                  0.7966664774136267, 0.9602898564975363 };
    static const double gw[4] = { 0.3626837833783620, 0.3137066458778873,
                                  0.2223810344533745, 0.1012285362903763 };
    double cuts[260];
    uint32_t nc = 0, i, j;
    int q, h, s;
    *K = 0.0;
    E[0] = E[1] = E[2] = 0.0;
    cuts[nc++] = lo;
    for (i = 0; i < tf->count; i++)
        if (tf->points[i].value > lo && tf->points[i].value < hi)
            cuts[nc++] = tf->points[i].value;
    cuts[nc++] = hi;
    for (i = 0; i + 1 < nc; i++) {
        double a0 = cuts[i], a1 = cuts[i + 1], mid = 0.5 * (a0 + a1);
        for (h = 0; h < 2; h++) {
            /* half h: from the end (a0 or a1) towards mid, x = end + (mid-end) u^2 */
            double end = h == 0 ? a0 : a1, span = mid - end;
            for (j = 0; j < 256; j++) {
                double u0 = j / 256.0, u1 = (j + 1) / 256.0;
                for (q = 0; q < 4; q++)
                    for (s = -1; s <= 1; s += 2) {
                        double u = 0.5 * (u0 + u1) + s * 0.5 * (u1 - u0) * gx[q];
                        double wt = gw[q] * 0.5 * (u1 - u0) * 2.0 * u * fabs(span);
                        double x = end + span * u * u, c[3], a, k;
                        tf_at(tf, x, c, &a);
                        k = a >= 1.0 ? 0.0 : -log1p(-a);
                        *K += wt * k;
                        E[0] += wt * k * c[0];
                        E[1] += wt * k * c[1];
                        E[2] += wt * k * c[2];
                    }
            }
        }
    }
}

/* 1 when [lo, hi] meets a piece of constant opacity 1 or an end has a = 1. */
static int opaque_at(const vdi_tf *tf, double x)
{
    double c[3], a;
    tf_at(tf, x, c, &a);
    return a >= 1.0;
}

/* The model's step from xf to xb over len voxels (preint.h's header). */
static void model_step(const vdi_tf *tf, double xf, double xb, double len, double out[4])
{
    double K, E[3], c[3], a, xe = xb, lo, hi;
    uint32_t i;
    int j, opq = opaque_at(tf, xf) || opaque_at(tf, xb);
    /* the entry into an opaque piece, walking from xf towards xb */
    for (i = 0; i + 1 < tf->count; i++) {
        const vdi_tf_point *p = &tf->points[i], *q = &tf->points[i + 1];
        if (p->opacity >= 1.0f && q->opacity >= 1.0f) {
            double e = xb > xf ? p->value : q->value;
            if ((xb > xf && e >= xf && e <= xb && (opq == 0 || e < xe)) ||
                (xb < xf && e <= xf && e >= xb && (opq == 0 || e > xe))) {
                xe = e;
                opq = 1;
            }
        }
    }
    if (opaque_at(tf, xf)) {
        tf_at(tf, xf, c, &a);
        out[0] = c[0]; out[1] = c[1]; out[2] = c[2]; out[3] = 1.0;
        return;
    }
    if (!opq)
        xe = xb;
    if (xe == xf) {
        tf_at(tf, xf, c, &a);
        K = -log1p(-a);
        E[0] = K * c[0]; E[1] = K * c[1]; E[2] = K * c[2];
        lo = hi = 1.0;
    } else {
        lo = xe < xf ? xe : xf;
        hi = xe < xf ? xf : xe;
        integrate(tf, lo, hi, &K, E);
        K /= fabs(xb - xf);   /* per unit of the whole step */
        for (j = 0; j < 3; j++)
            E[j] /= fabs(xb - xf);
    }
    a = -expm1(-len * K);
    for (j = 0; j < 3; j++)
        out[j] = K > 0.0 ? E[j] / K : 0.0;
    out[3] = a;
    if (opq) {
        tf_at(tf, xe, c, &a);
        for (j = 0; j < 3; j++)
            out[j] = out[3] * out[j] + (1.0 - out[3]) * c[j];
        out[3] = 1.0;
    }
}

static void test_segments(void)
{
    static const double xs[] = { 0.0,    0.1,        0.3,         0.3000000005, 0.300000001,
                                 0.3000000015, 0.4999, 0.49995,   0.5,          0.5001,
                                 0.50015, 0.5002,    0.50025,     0.5003,       0.55,
                                 0.6,    0.65,       0.7,         0.75,         0.8,
                                 0.9,    1.0 };
    const size_t nx = sizeof xs / sizeof xs[0];
    size_t t, i, j;
    for (t = 0; t < sizeof tfs / sizeof tfs[0]; t++) {
        vdi_tf tf;
        vdi_enc_error err;
        vdi__preint pi;
        double worst_a = 0.0, worst_c = 0.0;
        CHECK(vdi_tf_parse(tfs[t], "test", &tf, &err) == VDI_ENC_OK, "tf %zu: %s", t,
              err.message);
        CHECK(vdi__preint_init(&pi, &tf, 0.0, 1.0, 0.5), "init");
        for (i = 0; i < nx; i++)
            for (j = 0; j < nx; j++) {
                vdi__tfpt f, b;
                float out[4];
                double ref[4], ea, ec = 0.0;
                int ch;
                vdi__preint_at(&pi, xs[i], &f);
                vdi__preint_at(&pi, xs[j], &b);
                vdi__preint_segment(&pi, &f, &b, 0.5, out);
                model_step(&tf, xs[i], xs[j], 0.5, ref);
                CHECK(isfinite(out[0]) && isfinite(out[1]) && isfinite(out[2]) &&
                          isfinite(out[3]), "tf %zu: %g..%g not finite", t, xs[i], xs[j]);
                /* alpha: float rounding and the reference's quadrature */
                ea = fabs(out[3] - ref[3]) / (1e-6 + ref[3]);
                if (ref[3] > 1e-9)
                    for (ch = 0; ch < 3; ch++)
                        if (fabs(out[ch] - ref[ch]) > ec)
                            ec = fabs(out[ch] - ref[ch]);
                CHECK(ea <= 1e-5, "tf %zu: %.10g..%.10g alpha %.9g, want %.9g", t, xs[i], xs[j],
                      out[3], ref[3]);
                CHECK(ec <= 1e-5, "tf %zu: %.10g..%.10g colour off by %g", t, xs[i], xs[j], ec);
                if (ea > worst_a) worst_a = ea;
                if (ec > worst_c) worst_c = ec;
            }
        printf("tf %zu: worst alpha error %.3g (relative), colour %.3g\n", t, worst_a, worst_c);
        vdi__preint_free(&pi);
    }
    /* The shell's point value: a uniform region inside it has exactly the
     * shell's opacity (a 4,096-entry table's nearest entry had none or all). */
    {
        vdi_tf tf;
        vdi__preint pi;
        vdi__tfpt f;
        float out[4];
        vdi_tf_parse(tfs[0], "shell", &tf, NULL);
        vdi__preint_init(&pi, &tf, 0.0, 1.0, 1.0);
        vdi__preint_at(&pi, 0.50013, &f);
        vdi__preint_segment(&pi, &f, &f, 1.0, out);
        CHECK(fabs(out[3] - 0.9) < 1e-6, "inside the shell: alpha %g, want 0.9", out[3]);
        vdi__preint_free(&pi);
    }
}

/* ---- the raycaster on a linear field ----------------------------------- */

/* 64 x 9 x 9 voxels of value f(x), the camera looking along x
 * (orthographic): a field that varies along every ray. */
static vdi_volume *field_along_x(double (*f)(uint32_t), vdi_header *cam)
{
    uint32_t dim[3] = { 64, 9, 9 }, x, y, z;
    double sp[3] = { 1.0, 1.0, 1.0 };
    vdi_volume *v;
    if (vdi_volume_create(dim, sp, NULL, &v, NULL) != VDI_ENC_OK)
        exit(1);
    for (z = 0; z < 9; z++)
        for (y = 0; y < 9; y++)
            for (x = 0; x < 64; x++)
                v->data[((size_t)z * 9 + y) * 64 + x] = (float)f(x);
    vdi_volume_update_range(v);
    v->vmin = 0.0f;   /* normalise over 0..1, so the value is itself */
    v->vmax = 1.0f;
    camera_axis(v, 9, 9, cam);
    return v;
}

/* x / 63 (normalised: the value itself): the scalar is linear along every
 * ray, so pre-integration is exact at any step. */
static double ramp(uint32_t x)
{
    return (double)((float)x / 63.0f);
}

static void test_raycast_linear(void)
{
    static const double steps[] = { 1.0, 0.5, 0.3, 0.0625 };
    vdi_header cam;
    vdi_volume *v = field_along_x(ramp, &cam);
    size_t t, s;
    for (t = 0; t < sizeof tfs / sizeof tfs[0]; t++) {
        vdi_tf tf;
        double K, E[3], want;
        vdi_tf_parse(tfs[t], "test", &tf, NULL);
        if (t == 2 || t == 3)
            continue;   /* opaque at the volume's ends: below */
        /* along x: d(value)/dt = 1/63 per voxel, so int kappa dt = 63 int kappa dx */
        integrate(&tf, 0.0, 1.0, &K, E);
        want = -expm1(-63.0 * K);
        for (s = 0; s < sizeof steps / sizeof steps[0]; s++) {
            vdi_raycast_options o;
            vdi_raycast_output out;
            vdi_enc_error err;
            double a;
            memset(&o, 0, sizeof o);
            o.step = steps[s];
            o.threads = 1;
            if (vdi_raycast(v, &tf, &cam, &o, &out, &err) != VDI_ENC_OK)
                exit(1);
            a = out.rgba[(4 * 9 + 4) * 4 + 3];
            /* float values: 2^-24 relative in each end's value, over the
             * step's change of value step/63, in each step's quotient */
            CHECK(fabs(a - want) <= (1e-5 + 2.0 * 0x1p-24 * 63.0 / steps[s]) * want + 1e-7,
                  "tf %zu step %g: centre alpha %.8g, want %.8g", t, steps[s], a, want);
            vdi_raycast_output_free(&out);
        }
    }
    /* alpha -> 0 and alpha = 1 along the whole ray */
    {
        static const char *const cases[] = { "0 0.2 0.4 0.6 1e-7\n1 0.2 0.4 0.6 1e-7\n",
                                             "0 0.2 0.4 0.6 1\n1 0.2 0.4 0.6 1\n" };
        int c;
        for (c = 0; c < 2; c++) {
            vdi_tf tf;
            vdi_raycast_options o;
            vdi_raycast_output out;
            vdi_enc_error err;
            size_t p;
            int bad = 0;
            vdi_tf_parse(cases[c], "uniform", &tf, NULL);
            memset(&o, 0, sizeof o);
            o.step = 0.5;
            if (vdi_raycast(v, &tf, &cam, &o, &out, &err) != VDI_ENC_OK)
                exit(1);
            for (p = 0; p < 81 * 4; p++)
                bad += !isfinite(out.rgba[p]);
            CHECK(bad == 0, "case %d: %d values not finite", c, bad);
            if (c == 0) {
                /* 63 voxels, +- one step of coverage */
                double L = -log1p(-(double)out.rgba[(4 * 9 + 4) * 4 + 3]) / 1e-7;
                CHECK(fabs(L - 63.0) <= 0.5 + 1e-3, "faint: path %g voxels, want 63", L);
            } else {
                const float *q = &out.rgba[(4 * 9 + 4) * 4];
                CHECK(q[3] == 1.0f && fabsf(q[0] - 0.2f) < 1e-6f && fabsf(q[1] - 0.4f) < 1e-6f &&
                          fabsf(q[2] - 0.6f) < 1e-6f,
                      "opaque: %g %g %g %g, want 0.2 0.4 0.6 1", q[0], q[1], q[2], q[3]);
            }
            vdi_raycast_output_free(&out);
        }
    }
    vdi_volume_destroy(v);
}


static double wave(uint32_t x)
{
    return 0.5 + 0.45 * sin(6.283185307179586 * x / 7.0);
}

static double jump(uint32_t x)
{
    return x < 32 ? 0.0 : 1.0;
}

static int cast_centre(const vdi_volume *v, const vdi_tf *tf, const vdi_header *cam,
                       double step, vdi_sampling sm, float px[4])
{
    vdi_raycast_options o;
    vdi_raycast_output out;
    vdi_enc_error err;
    memset(&o, 0, sizeof o);
    o.step = step;
    o.threads = 1;
    o.ert = 1.0;
    o.sampling = sm;
    if (vdi_raycast(v, tf, cam, &o, &out, &err) != VDI_ENC_OK)
        return 0;
    memcpy(px, &out.rgba[(4 * 9 + 4) * 4], 4 * sizeof *px);
    vdi_raycast_output_free(&out);
    return 1;
}

/* The sampling rule (vdi_encoder.h, "Sampling"). Steps whose neighbours lie
 * in their own piece take the midpoint rule: on a wave inside one piece the
 * default equals point sampling (the exact TF at each step's middle) within
 * the table's bound (for this TF w^2/8 |alpha''| < 2e-9 per step, float
 * rounding 1e-7; 130 steps). Steps across a jump of the data over a spike of
 * the TF 0.002 wide are pre-integrated: the ray's alpha is the exact
 * 1 - exp(-int kappa dx) (the trilinear ramp crosses the spike over one
 * voxel), which the midpoint rule misses. */
static void test_sampling_rule(void)
{
    static const double steps[] = { 1.0, 0.5, 0.3 };
    const char *smooth = "0 0.2 0.4 0.6 0\n1 0.8 0.6 0.4 0.5\n";
    const char *spike = "0 0 0 0 0\n0.499 1 0 0 0\n0.5 1 0 0 0.9\n0.501 1 0 0 0\n"
                        "1 0 0 0 0\n";
    vdi_header cam;
    vdi_volume *v = field_along_x(wave, &cam);
    vdi_tf tf;
    size_t s;
    int j;
    vdi_tf_parse(smooth, "smooth", &tf, NULL);
    for (s = 0; s < sizeof steps / sizeof steps[0]; s++) {
        float d[4], p[4];
        if (!cast_centre(v, &tf, &cam, steps[s], VDI_SAMPLING_PREINTEGRATED, d) ||
            !cast_centre(v, &tf, &cam, steps[s], VDI_SAMPLING_POINT, p))
            exit(1);
        for (j = 0; j < 4; j++)
            CHECK(fabsf(d[j] - p[j]) <= 2e-5f, "wave step %g: channel %d %.8g, midpoint %.8g",
                  steps[s], j, d[j], p[j]);
    }
    vdi_volume_destroy(v);
    v = field_along_x(jump, &cam);
    vdi_tf_parse(spike, "spike", &tf, NULL);
    for (s = 0; s < sizeof steps / sizeof steps[0]; s++) {
        double K, E[3], want;
        float d[4], p[4];
        integrate(&tf, 0.0, 1.0, &K, E);
        want = -expm1(-K);   /* dx/dt = 1 per voxel over the ramp */
        if (!cast_centre(v, &tf, &cam, steps[s], VDI_SAMPLING_PREINTEGRATED, d) ||
            !cast_centre(v, &tf, &cam, steps[s], VDI_SAMPLING_POINT, p))
            exit(1);
        CHECK(fabs(d[3] - want) <= 1e-5 * want + 1e-7 && fabsf(d[0] - d[3]) <= 1e-6f * d[3],
              "jump step %g: alpha %.8g, want %.8g (red %g premultiplied)", steps[s], d[3], want, d[0]);
        CHECK(p[3] < 0.5 * want, "jump step %g: the midpoint rule found the spike (%g)",
              steps[s], p[3]);
    }
    vdi_volume_destroy(v);
}

/* Point sampling (the study's comparison) takes the exact TF at each
 * step's front: a uniform field on the shell's outer ramp has exactly the
 * TF's opacity there (a 4,096-entry table's nearest entry had 0); an
 * unknown sampling is refused. */
static void test_point_sampling(void)
{
    uint32_t dim[3] = { 8, 8, 8 };
    double sp[3] = { 1.0, 1.0, 1.0 };
    vdi_volume *v;
    vdi_tf tf;
    vdi_header cam;
    vdi_raycast_options o;
    vdi_raycast_output out;
    vdi_enc_error err;
    size_t i;
    if (vdi_volume_create(dim, sp, NULL, &v, NULL) != VDI_ENC_OK)
        exit(1);
    for (i = 0; i < 512; i++)
        v->data[i] = 0.50025f;
    vdi_volume_update_range(v);
    v->vmin = 0.0f;   /* normalise over 0..1, so the value is itself */
    v->vmax = 1.0f;
    vdi_tf_parse(tfs[0], "shell", &tf, NULL);
    camera_axis(v, 5, 5, &cam);
    memset(&o, 0, sizeof o);
    o.step = 0.5;
    o.ert = 1.0;
    o.sampling = VDI_SAMPLING_POINT;
    if (vdi_raycast(v, &tf, &cam, &o, &out, &err) != VDI_ENC_OK)
        exit(1);
    {
        /* 7 voxels along x, +- one step: tau = L -log(1 - a) */
        double a = 0.9 * (0.5003 - (double)0.50025f) / 0.0001;
        double L = -log1p(-(double)out.rgba[(2 * 5 + 2) * 4 + 3]) / -log1p(-a);
        CHECK(fabs(L - 7.0) <= 0.5 + 1e-3, "point: path %g voxels, want 7", L);
    }
    vdi_raycast_output_free(&out);
    o.sampling = (vdi_sampling)7;
    CHECK(vdi_raycast(v, &tf, &cam, &o, &out, &err) == VDI_ENC_ERR_ARG,
          "an unknown sampling accepted");
    vdi_volume_destroy(v);
}

/* Eq. 4: the lists of what pre-integration composites reproduce the image,
 * on a tilted view of the shell and of the opaque pieces. */
static void test_divisibility(void)
{
    vdi_header cam;
    vdi_volume *v = field_along_x(ramp, &cam);
    double bmin[3], bmax[3];
    vdi_orbit orb;
    size_t t;
    vdi_volume_bounds(v, bmin, bmax);
    vdi_orbit_defaults(&orb);
    memset(&cam, 0, sizeof cam);
    vdi_camera_orbit(&orb, bmin, bmax, 32, 32, &cam);
    cam.width = cam.height = 32;
    for (t = 0; t < sizeof tfs / sizeof tfs[0]; t++) {
        vdi_tf tf;
        vdi_raycast_options o;
        vdi_raycast_output out;
        vdi_enc_error err;
        float *comp = (float *)malloc(32 * 32 * 4 * sizeof *comp);
        double m = 0.0;
        size_t i;
        vdi_tf_parse(tfs[t], "test", &tf, NULL);
        memset(&o, 0, sizeof o);
        o.want_vdi = 1;
        o.seg.gamma = 0.05;
        if (!comp || vdi_raycast(v, &tf, &cam, &o, &out, &err) != VDI_ENC_OK)
            exit(1);
        vdi_enc_composite(out.vdi, comp);
        for (i = 0; i < 32 * 32 * 4; i++)
            if (fabs((double)comp[i] - out.rgba[i]) > m)
                m = fabs((double)comp[i] - out.rgba[i]);
        CHECK(m <= 2e-5, "tf %zu: lists composite to the image within %g", t, m);
        free(comp);
        vdi_raycast_output_free(&out);
    }
    vdi_volume_destroy(v);
}

/* The midpoint rule's table (preint.h, vdi__preint_mid_table) against the
 * exact midpoint rule (vdi__preint_mid), on the stiff TFs, the presets and
 * a TF in data units, at four steps: at every cell edge and centre, every
 * control point and its float neighbours, the range's ends and 4,000
 * random values. Where the table answers: colour within float rounding
 * (2e-6), step opacity within VDI__MID_TOL (+ rounding), the piece the
 * exact form names (at a control point itself the lower one). A
 * cell holding one control point is in the table (two linear sides): the
 * presets need no exact evaluation at all; the old table sent every cell
 * holding a control point, and the value at the top of the range, to it. */
static void test_mid_table(void)
{
    static const char *const presets[] = { "phantom", "ct-bone", "ct-soft", "mri", "ml" };
    static const double steps[] = { 0.5, 1.0, 0.3, 2.5 };
    const char *hu = "units data\n-1000 0 0 0 0\n150 0.6 0.45 0.35 0\n300 0.9 0.8 0.7 0.2\n"
                     "700 1 0.97 0.9 0.6\n1500 1 1 1 0.8\n";
    size_t t, si;
    uint32_t seed = 12345;
    for (t = 0; t < sizeof tfs / sizeof tfs[0] + sizeof presets / sizeof presets[0] + 1; t++) {
        vdi_tf tf;
        double vmin = 0.0, vmax = 1.0;
        size_t nt = sizeof tfs / sizeof tfs[0];
        if (t < nt)
            CHECK(vdi_tf_parse(tfs[t], "test", &tf, NULL) == VDI_ENC_OK, "tf %zu", t);
        else if (t < nt + sizeof presets / sizeof presets[0])
            CHECK(vdi_tf_preset(presets[t - nt], &tf) == VDI_ENC_OK, "preset %s", presets[t - nt]);
        else {
            CHECK(vdi_tf_parse(hu, "hu", &tf, NULL) == VDI_ENC_OK, "hu tf");
            vmin = -3024.0;
            vmax = 3071.0;
        }
        double worst_a = 0.0, worst_c = 0.0;
        uint32_t most_exact = 0;
        for (si = 0; si < sizeof steps / sizeof steps[0]; si++) {
            vdi__preint pi;
            double span = vmax - vmin;
            uint32_t nexact = 0, i, n = 0;
            float vals[3 * (VDI__MID_N + 1) + 3 * VDI_TF_MAX_POINTS + 4000 + 2];
            CHECK(vdi__preint_init(&pi, &tf, vmin, vmax, steps[si]), "init");
            for (i = 0; i <= VDI__MID_N; i++) {
                double x0 = pi.xlo + (double)i / pi.mscale;
                /* the cell's lower edge and centre, in data units */
                vals[n++] = (float)(x0 / pi.norm_scale + pi.norm_lo);
                vals[n++] = (float)((x0 + 0.5 / pi.mscale) / pi.norm_scale + pi.norm_lo);
                if (i < VDI__MID_N && pi.mpiece[i] == -1)
                    nexact++;
            }
            for (i = 0; i < tf.count; i++) {
                float v = (float)(tf.data_units ? tf.points[i].value
                                                : vmin + tf.points[i].value * span);
                vals[n++] = v;
                vals[n++] = nextafterf(v, -INFINITY);
                vals[n++] = nextafterf(v, INFINITY);
            }
            vals[n++] = (float)vmin;
            vals[n++] = (float)vmax;
            for (i = 0; i < 4000; i++) {
                seed = seed * 1664525u + 1013904223u;
                vals[n++] = (float)(vmin + span * (double)(seed >> 8) / 16777216.0);
            }
            for (i = 0; i < n; i++) {
                float tab[4], ex[4];
                uint32_t pt, pe;
                double x = ((double)vals[i] - pi.norm_lo) * pi.norm_scale;
                int j;
                if (!(vals[i] >= vmin && vals[i] <= vmax))
                    continue;
                if (!vdi__preint_mid_table(&pi, vals[i], &pt, tab))
                    continue;
                pe = vdi__preint_mid_exact(&pi, x, ex);
                for (j = 0; j < 3; j++)
                    if (fabs(tab[j] - ex[j]) > worst_c)
                        worst_c = fabs(tab[j] - ex[j]);
                if (fabs(tab[3] - ex[3]) > worst_a)
                    worst_a = fabs(tab[3] - ex[3]);
                CHECK(fabsf(tab[0] - ex[0]) <= 2e-6f && fabsf(tab[1] - ex[1]) <= 2e-6f &&
                          fabsf(tab[2] - ex[2]) <= 2e-6f,
                      "table %zu step %g: value %.9g colour %g %g %g, exact %g %g %g", t,
                      steps[si], vals[i], tab[0], tab[1], tab[2], ex[0], ex[1], ex[2]);
                CHECK(fabs(tab[3] - ex[3]) <= VDI__MID_TOL + 2e-6,
                      "table %zu step %g: value %.9g opacity %.9g, exact %.9g", t, steps[si],
                      vals[i], tab[3], ex[3]);
                CHECK(pt == pe,
                      "table %zu step %g: value %.9g piece %u, exact %u", t, steps[si], vals[i],
                      pt, pe);
            }
            if (t >= nt)   /* the presets and the HU TF: every cell in the table */
                CHECK(nexact == 0, "table %zu step %g: %u cells evaluated exactly", t, steps[si],
                      nexact);
            if (nexact > most_exact)
                most_exact = nexact;
            vdi__preint_free(&pi);
        }
        printf("table %zu: at most %u of %u cells exact, worst opacity %.3g, colour %.3g\n", t,
               most_exact, VDI__MID_N, worst_a, worst_c);
    }
}

int main(void)
{
    test_segments();
    test_mid_table();
    test_raycast_linear();
    test_divisibility();
    test_point_sampling();
    test_sampling_rule();
    if (!failures)
        printf("preint: all checks passed\n");
    return failures != 0;
}
