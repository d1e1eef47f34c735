/* test_shade.c — gradient shading (encoder/shade.c, issue 19 §2):
 *   - a flat volume (and a NaN voxel in it) shades to its transfer-function
 *     colour, with no NaN anywhere;
 *   - shading changes colour only: the alpha of every pixel, and at gamma 0
 *     every supersegment's depths and opacity, are the unshaded ones bit
 *     for bit;
 *   - a shaded raycast differs from the unshaded one; its VDI composites to
 *     it (Eq. 4, the tolerance of test_raycast); threads and empty-space
 *     skipping change nothing, bit for bit;
 *   - Lambert on a linear ramp against the float64 formula;
 *   - bricks (spec §15): looking down z, every ray stays in one brick of an
 *     x/y split, and each brick's shaded lists and pixels are the
 *     single-process ones bit for bit (the gradient reads the ghost layer
 *     past the brick's faces, one-sided only at the volume's faces); a
 *     brick loaded without the shading ghost layer is refused;
 *   - the meta key `shade`; bad options refused. */
#include "vdi_encoder.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cast.h"
#include "check.h"

static int finite_all(const float *a, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(a[i]))
            return 0;
    return 1;
}

static void test_flat(void)
{
    const uint32_t dim[3] = { 12, 10, 9 }, W = 24, H = 20;
    const double sp[3] = { 1.0, 1.0, 1.5 };
    vdi_volume *v = NULL;
    vdi_tf tf;
    vdi_header cam;
    vdi_raycast_options o;
    vdi_raycast_output a, b;
    vdi_enc_error e;
    size_t i, n = (size_t)dim[0] * dim[1] * dim[2];
    CHECK(vdi_volume_create(dim, sp, NULL, &v, &e) == VDI_ENC_OK, "create");
    for (i = 0; i < n; i++)
        v->data[i] = 0.5f;
    vdi_volume_update_range(v);
    CHECK(vdi_tf_parse("units data\n0 0.8 0.6 0.4 0.2\n1 0.8 0.6 0.4 0.2\n", "flat", &tf, &e) ==
              VDI_ENC_OK, "tf");
    camera(v, W, H, 0, 0.0, &cam);
    memset(&o, 0, sizeof o);
    o.want_vdi = 1;
    cast(v, &tf, &cam, &o, &a);
    o.shade.model = VDI_SHADE_BLINN_PHONG;
    cast(v, &tf, &cam, &o, &b);
    CHECK(finite_all(b.rgba, (size_t)W * H * 4), "flat: NaN in the shaded image");
    CHECK(memcmp(a.rgba, b.rgba, (size_t)W * H * 4 * sizeof *a.rgba) == 0,
          "flat: zero gradient must keep the TF colour");
    vdi_raycast_output_free(&b);

    /* A NaN voxel (a caller's volume may hold one): no NaN comes out. */
    v->data[(size_t)4 * dim[0] * dim[1] + 5 * dim[0] + 6] = NAN;
    cast(v, &tf, &cam, &o, &b);
    CHECK(finite_all(b.rgba, (size_t)W * H * 4), "NaN voxel: NaN in the shaded image");
    for (i = 0; i < b.vdi->count; i++)
        CHECK(isfinite(b.vdi->seg[i].r) && isfinite(b.vdi->seg[i].g) &&
                  isfinite(b.vdi->seg[i].b) && isfinite(b.vdi->seg[i].a),
              "NaN voxel: supersegment %zu not finite", i);
    vdi_raycast_output_free(&a);
    vdi_raycast_output_free(&b);
    vdi_volume_destroy(v);
}

static void test_phantom(int ortho)
{
    vdi_volume *v = NULL;
    vdi_tf tf;
    vdi_header cam;
    vdi_raycast_options o;
    vdi_raycast_output a, b, c;
    vdi_enc_error e;
    const uint32_t W = 72, H = 55;
    size_t n = (size_t)W * H * 4, p, i;
    float *comp = (float *)malloc(n * sizeof *comp);
    double d = 0.0, m = 0.0;
    const char *s;

    CHECK(vdi_volume_load("phantom:shepp-logan:40", NULL, &v, &e) == VDI_ENC_OK, "load");
    CHECK(vdi_tf_preset("phantom", &tf) == VDI_ENC_OK, "preset");
    camera(v, W, H, ortho, 0.0, &cam);
    memset(&o, 0, sizeof o);
    o.want_vdi = 1;
    o.threads = 1;
    o.seg.gamma = 0.0;   /* one supersegment per sample: compare them one to one */
    cast(v, &tf, &cam, &o, &a);
    CHECK(vdi_image_get_meta(a.vdi, "shade") == NULL, "unshaded VDI has a shade key");
    o.shade.model = VDI_SHADE_LAMBERT;
    cast(v, &tf, &cam, &o, &b);
    s = vdi_image_get_meta(b.vdi, "shade");
    CHECK(s && strcmp(s, "lambert, headlight") == 0, "shade key: %s", s ? s : "(none)");

    /* Colour only: alpha per pixel, and depths and opacity per sample. */
    for (p = 0; p < (size_t)W * H; p++) {
        CHECK(a.rgba[p * 4 + 3] == b.rgba[p * 4 + 3], "alpha of pixel %zu changed", p);
        for (i = 0; i < 3; i++) {
            double dd = fabs((double)a.rgba[p * 4 + i] - b.rgba[p * 4 + i]);
            if (dd > m)
                m = dd;
        }
    }
    CHECK(m > 0.05, "shading changed no colour (max %g)", m);
    CHECK(a.vdi->count == b.vdi->count &&
              memcmp(a.vdi->offsets, b.vdi->offsets,
                     ((size_t)W * H + 1) * sizeof *a.vdi->offsets) == 0,
          "gamma 0: the shaded lists differ in length");
    if (a.vdi->count == b.vdi->count)
        for (i = 0; i < a.vdi->count; i++)
            if (a.vdi->seg[i].front != b.vdi->seg[i].front ||
                a.vdi->seg[i].back != b.vdi->seg[i].back || a.vdi->seg[i].a != b.vdi->seg[i].a) {
                CHECK(0, "supersegment %zu: depth or opacity changed by shading", i);
                break;
            }
    vdi_raycast_output_free(&b);

    /* At the default gamma: Eq. 4, threads, skipping. */
    o.seg.gamma = 0.05;
    cast(v, &tf, &cam, &o, &b);
    vdi_enc_composite(b.vdi, comp);
    for (i = 0; i < n; i++)
        if (fabs((double)comp[i] - b.rgba[i]) > d)
            d = fabs((double)comp[i] - b.rgba[i]);
    CHECK(d < 1e-5, "shaded VDI: divisibility error %g", d);
    o.threads = 3;
    cast(v, &tf, &cam, &o, &c);
    CHECK(memcmp(b.rgba, c.rgba, n * sizeof *b.rgba) == 0 && b.vdi->count == c.vdi->count &&
              memcmp(b.vdi->seg, c.vdi->seg, b.vdi->count * sizeof *b.vdi->seg) == 0,
          "shaded: 3 threads differ");
    vdi_raycast_output_free(&c);
    o.no_skip = 1;
    cast(v, &tf, &cam, &o, &c);
    CHECK(memcmp(b.rgba, c.rgba, n * sizeof *b.rgba) == 0, "shaded: skipping changed the image");
    vdi_raycast_output_free(&c);
    o.no_skip = 0;

    /* The fixed light at the camera's own headlight is the headlight. */
    o.shade.fixed_light = 1;
    vdi_shade_headlight(&cam, o.shade.light);
    o.shade.light[0] *= 3.0;   /* need not be unit */
    o.shade.light[1] *= 3.0;
    o.shade.light[2] *= 3.0;
    cast(v, &tf, &cam, &o, &c);
    d = 0.0;
    for (i = 0; i < n; i++)
        if (fabs((double)c.rgba[i] - b.rgba[i]) > d)
            d = fabs((double)c.rgba[i] - b.rgba[i]);
    CHECK(d < 1e-6, "fixed light along the headlight differs by %g", d);
    s = vdi_image_get_meta(c.vdi, "shade");
    CHECK(s && strncmp(s, "lambert, light towards ", 23) == 0, "fixed light's key: %s",
          s ? s : "(none)");
    vdi_raycast_output_free(&c);

    /* Refused: a zero light, an unknown model. */
    o.shade.light[0] = o.shade.light[1] = o.shade.light[2] = 0.0;
    CHECK(vdi_raycast(v, &tf, &cam, &o, &c, &e) == VDI_ENC_ERR_ARG, "zero light accepted");
    o.shade.fixed_light = 0;
    o.shade.model = (vdi_shade_model)7;
    CHECK(vdi_raycast(v, &tf, &cam, &o, &c, &e) == VDI_ENC_ERR_ARG, "model 7 accepted");
    vdi_raycast_output_free(&a);
    vdi_raycast_output_free(&b);
    vdi_volume_destroy(v);
    free(comp);
}

/* f = 2 x_world: the gradient is (2, 0, 0) everywhere (one-sided at the
 * faces gives the same slope), n = -x. With a constant colour c and the
 * light l, every sample's colour is c (0.3 + 0.7 |l_x| / |l|), so C / A of
 * every pixel is that, in float64. Spacing 0.5 along x checks the world
 * units of the gradient only through the threshold (a ramp's direction does
 * not depend on it). */
static void test_lambert_ramp(void)
{
    const uint32_t dim[3] = { 16, 12, 10 }, W = 32, H = 32;
    const double sp[3] = { 0.5, 1.0, 1.0 }, l[3] = { 1.0, 2.0, -2.0 };
    const double c[3] = { 0.9, 0.5, 0.25 };
    vdi_volume *v = NULL;
    vdi_tf tf;
    vdi_header cam;
    vdi_raycast_options o;
    vdi_raycast_output a;
    vdi_enc_error e;
    uint32_t x, y, z;
    size_t p, lit = 0;
    double k = 0.3 + 0.7 * fabs(l[0]) / 3.0, worst = 0.0;
    CHECK(vdi_volume_create(dim, sp, NULL, &v, &e) == VDI_ENC_OK, "create");
    for (z = 0; z < dim[2]; z++)
        for (y = 0; y < dim[1]; y++)
            for (x = 0; x < dim[0]; x++)
                v->data[((size_t)z * dim[1] + y) * dim[0] + x] = (float)(2.0 * x * sp[0]);
    vdi_volume_update_range(v);
    CHECK(vdi_tf_parse("units data\n0 0.9 0.5 0.25 0.1\n100 0.9 0.5 0.25 0.1\n", "const", &tf,
                       &e) == VDI_ENC_OK, "tf");
    camera(v, W, H, 1, 0.0, &cam);
    memset(&o, 0, sizeof o);
    o.shade.model = VDI_SHADE_LAMBERT;
    o.shade.fixed_light = 1;
    memcpy(o.shade.light, l, sizeof l);
    cast(v, &tf, &cam, &o, &a);
    for (p = 0; p < (size_t)W * H; p++) {
        double A = a.rgba[p * 4 + 3];
        int i;
        if (A < 0.05)
            continue;
        lit++;
        for (i = 0; i < 3; i++) {
            double err = fabs(a.rgba[p * 4 + i] / A - c[i] * k);
            if (err > worst)
                worst = err;
        }
    }
    CHECK(lit > W * H / 4, "ramp: only %zu pixels see the volume", lit);
    CHECK(worst < 1e-5, "ramp: Lambert off by %g (factor %g)", worst, k);
    vdi_raycast_output_free(&a);
    vdi_volume_destroy(v);
}

/* Four bricks cut in x and y; an orthographic camera looking down z, so
 * each pixel's ray lies in one brick and its samples are that brick's. */
static void test_bricks(void)
{
    static const uint32_t box[4][6] = { { 0, 0, 0, 13, 40, 40 }, { 13, 0, 0, 40, 24, 40 },
                                        { 13, 24, 0, 27, 40, 40 }, { 27, 24, 0, 40, 40, 40 } };
    const char *in = "phantom:shepp-logan:40";
    const uint32_t W = 48, H = 48;
    vdi_volume *v = NULL;
    vdi_tf tf;
    vdi_header cam;
    vdi_orbit orb;
    vdi_raycast_options o;
    vdi_raycast_output a, b[4];
    vdi_enc_error e;
    double bmin[3], bmax[3];
    size_t p, seen = 0, shaded = 0, bad_list = 0, bad_pixel = 0, k;
    int i, ok = 1;

    CHECK(vdi_volume_load(in, NULL, &v, &e) == VDI_ENC_OK, "load");
    CHECK(vdi_tf_preset("phantom", &tf) == VDI_ENC_OK, "preset");
    vdi_volume_bounds(v, bmin, bmax);
    vdi_orbit_defaults(&orb);
    orb.ortho = 1;
    orb.elevation_deg = 90.0;
    memset(&cam, 0, sizeof cam);
    CHECK(vdi_camera_orbit(&orb, bmin, bmax, W, H, &cam) == VDI_OK, "camera");
    cam.width = W;
    cam.height = H;
    memset(&o, 0, sizeof o);
    o.want_vdi = 1;
    o.threads = 1;
    o.seg.gamma = 0.05;
    o.shade.model = VDI_SHADE_LAMBERT;
    cast(v, &tf, &cam, &o, &a);
    for (k = 0; k < 4; k++) {
        vdi_volume *bv = NULL;
        vdi_brick br;
        CHECK(vdi_volume_load_brick(in, NULL, box[k], box[k] + 3, 1, &bv, &br, &e) ==
                  VDI_ENC_OK, "brick %zu: %s", k, e.message);
        if (!bv) {
            ok = 0;
            memset(&b[k], 0, sizeof b[k]);
            continue;
        }
        bv->vmin = v->vmin;   /* the whole volume's normalisation */
        bv->vmax = v->vmax;
        o.brick = &br;
        cast(bv, &tf, &cam, &o, &b[k]);
        if (k == 0) {
            /* The ghost of an unshaded load (to hi + 2, for a step's back
             * end) is too thin for the gradient (to hi + 3). */
            vdi_volume *thin = NULL;
            vdi_brick tb;
            vdi_raycast_output t;
            CHECK(vdi_volume_load_brick(in, NULL, box[k], box[k] + 3, 0, &thin, &tb, &e) ==
                      VDI_ENC_OK, "thin brick: %s", e.message);
            if (thin) {
                thin->vmin = v->vmin;
                thin->vmax = v->vmax;
                o.brick = &tb;
                CHECK(vdi_raycast(thin, &tf, &cam, &o, &t, &e) == VDI_ENC_ERR_ARG &&
                          strstr(e.message, "vdi_volume_load_brick with shade"),
                      "shading a brick without its ghost layer: %s", e.message);
                CHECK(tb.origin[0] + thin->dim[0] == 15 && br.origin[0] + bv->dim[0] == 16,
                      "ghost layers past x = 13: to %u unshaded, %u shaded",
                      tb.origin[0] + thin->dim[0], br.origin[0] + bv->dim[0]);
                vdi_volume_destroy(thin);
            }
        }
        o.brick = NULL;
        vdi_volume_destroy(bv);
    }
    for (p = 0; ok && p < (size_t)W * H; p++) {
        uint64_t n = a.vdi->offsets[p + 1] - a.vdi->offsets[p];
        size_t owners = 0;
        float sum[4] = { 0, 0, 0, 0 };
        for (k = 0; k < 4; k++) {
            uint64_t m = b[k].vdi->offsets[p + 1] - b[k].vdi->offsets[p];
            for (i = 0; i < 4; i++)
                sum[i] += b[k].rgba[p * 4 + i];
            if (!m)
                continue;
            owners++;
            if (m != n || memcmp(b[k].vdi->seg + b[k].vdi->offsets[p],
                                 a.vdi->seg + a.vdi->offsets[p], n * sizeof *a.vdi->seg) != 0)
                bad_list++;
        }
        if (n) {
            seen++;
            if (owners != 1)
                bad_list++;
        }
        /* One brick's pixel plus zeros: exactly the whole raycast's. */
        if (memcmp(sum, a.rgba + p * 4, sizeof sum) != 0)
            bad_pixel++;
    }
    CHECK(seen > (size_t)W * H / 8, "bricks: only %zu pixels see the volume", seen);
    CHECK(bad_list == 0, "bricks: %zu lists differ from the single-process ones", bad_list);
    CHECK(bad_pixel == 0, "bricks: %zu pixels differ from the single-process ones", bad_pixel);
    /* And shading did something there: the unshaded colours differ. */
    o.shade.model = VDI_SHADE_NONE;
    {
        vdi_raycast_output u;
        cast(v, &tf, &cam, &o, &u);
        for (p = 0; p < (size_t)W * H * 4; p++)
            shaded += u.rgba[p] != a.rgba[p];
        vdi_raycast_output_free(&u);
    }
    CHECK(shaded > (size_t)W * H / 8, "bricks: shading changed only %zu channels", shaded);
    for (k = 0; k < 4; k++)
        vdi_raycast_output_free(&b[k]);
    vdi_raycast_output_free(&a);
    vdi_volume_destroy(v);
}

int main(void)
{
    test_flat();
    test_phantom(0);
    test_phantom(1);
    test_lambert_ramp();
    test_bricks();
    if (failures)
        fprintf(stderr, "test_shade: %d failures\n", failures);
    else
        printf("test_shade: ok\n");
    return failures != 0;
}
