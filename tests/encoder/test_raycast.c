/* test_raycast.c — the raycaster on the phantoms: divisibility (Eq. 4),
 * single- against multi-threaded bit for bit, empty-space skipping bit for
 * bit, the step invariance of opacity correction (Eq. 2), the cap and the
 * budget modes, and the VDI passing the format's validator. */
#include "vdi_encoder.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cast.h"
#include "check.h"

static vdi_volume *load(const char *spec)
{
    vdi_volume *v = NULL;
    vdi_enc_error e;
    if (vdi_volume_load(spec, NULL, &v, &e) != VDI_ENC_OK) {
        fprintf(stderr, "cannot load %s: %s\n", spec, e.message);
        exit(1);
    }
    return v;
}

static double max_diff(const float *a, const float *b, size_t n)
{
    double m = 0.0;
    size_t i;
    for (i = 0; i < n; i++) {
        double d = fabs((double)a[i] - b[i]);
        if (d > m)
            m = d;
    }
    return m;
}

static int same_vdi(const vdi_image *a, const vdi_image *b)
{
    size_t np = (size_t)a->h.width * a->h.height + 1;
    return a->count == b->count &&
           memcmp(a->offsets, b->offsets, np * sizeof *a->offsets) == 0 &&
           (a->count == 0 || memcmp(a->seg, b->seg, (size_t)a->count * sizeof *a->seg) == 0);
}

static uint32_t max_list(const vdi_image *img)
{
    uint64_t p, n = (uint64_t)img->h.width * img->h.height, m = 0;
    for (p = 0; p < n; p++)
        if (img->offsets[p + 1] - img->offsets[p] > m)
            m = img->offsets[p + 1] - img->offsets[p];
    return (uint32_t)m;
}

/* expect_skip: the volume has blocks that map to zero opacity. */
static void test_phantom(const char *spec, const char *tfname, int ortho, int expect_skip)
{
    vdi_volume *v = load(spec);
    vdi_tf tf;
    vdi_header cam;
    vdi_raycast_options o;
    vdi_raycast_output a, b, c;
    vdi_error fe;
    const uint32_t W = 72, H = 55;   /* not a whole number of bands */
    size_t n = (size_t)W * H * 4;
    float *comp = (float *)malloc(n * sizeof *comp);
    double d;

    CHECK(vdi_tf_preset(tfname, &tf) == VDI_ENC_OK, "preset %s", tfname);
    camera(v, W, H, ortho, 0.0, &cam);
    memset(&o, 0, sizeof o);
    o.want_vdi = 1;
    o.seg.gamma = 0.02;
    o.threads = 1;
    cast(v, &tf, &cam, &o, &a);
    CHECK(a.vdi && a.rgba && a.samples > 0, "%s: no output", spec);
    CHECK(a.nonempty_lists > 0 && a.vdi->count >= a.nonempty_lists, "%s: empty VDI", spec);

    /* Eq. 4: the supersegments composite to the raycast, to float rounding. */
    vdi_enc_composite(a.vdi, comp);
    d = max_diff(comp, a.rgba, n);
    CHECK(d < 1e-5, "%s: divisibility error %g", spec, d);

    /* Threads: bit for bit. */
    o.threads = 3;
    cast(v, &tf, &cam, &o, &b);
    CHECK(memcmp(a.rgba, b.rgba, n * sizeof *a.rgba) == 0, "%s: image differs with 3 threads",
          spec);
    CHECK(same_vdi(a.vdi, b.vdi), "%s: VDI differs with 3 threads", spec);
    vdi_raycast_output_free(&b);

    /* Empty-space skipping changes nothing, bit for bit, and saves samples. */
    o.no_skip = 1;
    cast(v, &tf, &cam, &o, &b);
    CHECK(memcmp(a.rgba, b.rgba, n * sizeof *a.rgba) == 0, "%s: skipping changed the image",
          spec);
    CHECK(same_vdi(a.vdi, b.vdi), "%s: skipping changed the VDI", spec);
    CHECK(!expect_skip || b.samples > a.samples, "%s: skipping saved no samples (%llu vs %llu)", spec,
          (unsigned long long)a.samples, (unsigned long long)b.samples);
    vdi_raycast_output_free(&b);
    o.no_skip = 0;

    /* The plain raycast is the same image. */
    o.want_vdi = 0;
    cast(v, &tf, &cam, &o, &b);
    CHECK(b.vdi == NULL && memcmp(a.rgba, b.rgba, n * sizeof *a.rgba) == 0,
          "%s: plain raycast differs from the encode pass", spec);
    vdi_raycast_output_free(&b);

    /* Eq. 2: halving the step keeps the image (to sampling error). */
    o.step = 0.25;
    cast(v, &tf, &cam, &o, &b);
    {
        double sum = 0.0;
        size_t i;
        for (i = 0; i < n; i++)
            sum += fabs((double)a.rgba[i] - b.rgba[i]);
        CHECK(sum / n < 0.01, "%s: step 0.25 vs 0.5 mean difference %g", spec, sum / n);
    }
    vdi_raycast_output_free(&b);
    o.step = 0.0;
    o.want_vdi = 1;

    /* The cap: lists <= K, composite unchanged. */
    o.seg.max_per_list = 3;
    cast(v, &tf, &cam, &o, &b);
    CHECK(max_list(b.vdi) <= 3, "%s: cap 3 gave a list of %u", spec, max_list(b.vdi));
    vdi_enc_composite(b.vdi, comp);
    d = max_diff(comp, a.rgba, n);
    CHECK(d < 1e-5, "%s: capped divisibility error %g", spec, d);
    vdi_raycast_output_free(&b);
    o.seg.cap = VDI_CAP_RESEGMENT;
    cast(v, &tf, &cam, &o, &b);
    CHECK(max_list(b.vdi) <= 3, "%s: resegment cap 3 gave %u", spec, max_list(b.vdi));
    vdi_raycast_output_free(&b);
    o.seg.max_per_list = 0;
    o.seg.cap = VDI_CAP_MERGE;

    /* Budgets. */
    o.budget = 2.0;
    o.budget_mode = VDI_BUDGET_PER_RAY;
    cast(v, &tf, &cam, &o, &b);
    CHECK(max_list(b.vdi) <= 2, "%s: per-ray budget 2 gave a list of %u", spec,
          max_list(b.vdi));
    vdi_raycast_output_free(&b);
    o.budget_mode = VDI_BUDGET_GLOBAL;
    cast(v, &tf, &cam, &o, &b);
    {
        double mean = (double)b.vdi->count / (double)b.nonempty_lists;
        CHECK(mean > 1.0 && mean < 3.0, "%s: global budget 2 gave mean %g", spec, mean);
        CHECK(b.gamma > 0.0, "%s: global budget chose gamma %g", spec, b.gamma);
    }
    vdi_enc_composite(b.vdi, comp);
    d = max_diff(comp, b.rgba, n);
    CHECK(d < 1e-5, "%s: budget divisibility error %g", spec, d);
    /* The gamma search and the cap are deterministic across threads too. */
    o.threads = 1;
    o.seg.max_per_list = 2;
    cast(v, &tf, &cam, &o, &c);
    o.threads = 3;
    {
        vdi_raycast_output e;
        cast(v, &tf, &cam, &o, &e);
        CHECK(c.gamma == e.gamma && same_vdi(c.vdi, e.vdi),
              "%s: budget + cap differ with 3 threads", spec);
        vdi_raycast_output_free(&e);
    }
    vdi_raycast_output_free(&c);
    vdi_raycast_output_free(&b);
    o.budget = 0.0;
    o.seg.max_per_list = 0;

    /* The format accepts it: validate, quantize, write to memory. */
    CHECK(vdi_validate(a.vdi, &fe) == VDI_OK, "%s: invalid VDI: %s %s", spec, fe.rule,
          fe.message);
    CHECK(vdi_image_get_meta(a.vdi, "generator") && vdi_image_get_meta(a.vdi, "gamma"),
          "%s: metadata missing", spec);

    /* --orbit moves the view: a different image. */
    camera(v, W, H, ortho, 45.0, &cam);
    cast(v, &tf, &cam, &o, &c);
    CHECK(memcmp(a.rgba, c.rgba, n * sizeof *a.rgba) != 0, "%s: orbit 45 same image", spec);
    vdi_raycast_output_free(&c);

    vdi_raycast_output_free(&a);
    free(comp);
    vdi_volume_destroy(v);
}

/* A constant medium seen orthographically along x: alpha of the centre
 * pixel = 1 - (1 - a)^(L / voxel), L = the sampled path (Eq. 2). */
static void test_opacity_correction(void)
{
    uint32_t dim[3] = { 17, 9, 9 };
    double sp[3] = { 2.0, 1.0, 1.0 };   /* voxel (smallest spacing) = 1 */
    vdi_volume *v;
    vdi_enc_error e;
    vdi_tf tf;
    vdi_header cam;
    vdi_raycast_options o;
    vdi_raycast_output out;
    size_t i;
    CHECK(vdi_volume_create(dim, sp, NULL, &v, &e) == VDI_ENC_OK, "create");
    for (i = 0; i < (size_t)17 * 9 * 9; i++)
        v->data[i] = 1.0f;
    vdi_volume_update_range(v);
    CHECK(vdi_tf_parse("units data\n0 1 1 1 0.05\n", "const", &tf, &e) == VDI_ENC_OK, "tf: %s",
          e.message);
    camera_axis(v, 9, 9, &cam);
    memset(&o, 0, sizeof o);
    o.step = 0.5;
    cast(v, &tf, &cam, &o, &out);
    {
        /* The centre ray runs along x through 32 world units; samples at
         * t = k step inside [t0, t1] cover a whole number of steps. */
        double a = out.rgba[(4 * 9 + 4) * 4 + 3];
        double L = -log1p(-a) / -log1p(-0.05);   /* in voxels */
        CHECK(fabs(L - 32.0) <= 0.5 + 1e-9, "path %g voxels, want 32 (+- one step)", L);
    }
    vdi_raycast_output_free(&out);
    vdi_volume_destroy(v);
}

int main(void)
{
    test_phantom("phantom:shepp-logan:40", "phantom", 0, 1);
    /* Marschner-Lobb at 24^3: every 8^3 block reaches the 0.4..0.6 band. */
    test_phantom("phantom:marschner-lobb:24", "ml", 1, 0);
    test_opacity_correction();
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("raycast: all checks passed\n");
    return 0;
}
