/* test_work_limits.c — the raycaster's work is bounded by documented,
 * caller-settable limits checked before any ray is cast (#16 item 3):
 * a grid with one tiny spacing (the step is half the smallest spacing)
 * is refused with VDI_ENC_ERR_LIMIT at once, instead of a 224 GB hit buffer
 * (spacing 1e-9) or 5.4 s of sampling for 65 x 65 rays (1e-7). */
#include "vdi_encoder.h"
#include "check.h"

#include <string.h>

static vdi_enc_result cast(const double spacing[3], uint32_t w, uint32_t h,
                           uint64_t per_ray, uint64_t total, vdi_enc_error *e)
{
    const uint32_t dim[3] = { 16, 16, 16 };
    vdi_volume *v = NULL;
    vdi_tf tf;
    vdi_header cam;
    vdi_orbit o;
    vdi_raycast_options ro;
    vdi_raycast_output out;
    double bmin[3], bmax[3];
    vdi_enc_result r;
    uint32_t i;
    memset(&out, 0, sizeof out);
    memset(e, 0, sizeof *e);
    CHECK(vdi_volume_create(dim, spacing, NULL, &v, e) == VDI_ENC_OK, "%s", e->message);
    if (!v)
        return VDI_ENC_ERR_ARG;
    for (i = 0; i < 16 * 16 * 16; i++)
        v->data[i] = (float)(i % 7);
    vdi_volume_update_range(v);
    CHECK(vdi_tf_preset("ct-bone", &tf) == VDI_ENC_OK, "tf preset");
    vdi_volume_bounds(v, bmin, bmax);
    vdi_orbit_defaults(&o);
    memset(&cam, 0, sizeof cam);
    CHECK(vdi_camera_orbit(&o, bmin, bmax, w, h, &cam) == VDI_OK, "camera");
    cam.width = w;
    cam.height = h;
    memset(&ro, 0, sizeof ro);
    ro.want_vdi = 1;
    ro.threads = 1;
    ro.max_samples_per_ray = per_ray;
    ro.max_samples = total;
    r = vdi_raycast(v, &tf, &cam, &ro, &out, e);
    vdi_raycast_output_free(&out);
    vdi_volume_destroy(v);
    return r;
}

int main(void)
{
    const double unit[3] = { 1, 1, 1 }, tiny9[3] = { 1, 1, 1e-9 }, tiny7[3] = { 1, 1, 1e-7 };
    vdi_enc_error e;
    vdi_enc_result r;
    r = cast(unit, 65, 65, 0, 0, &e);
    CHECK(r == VDI_ENC_OK, "a 16^3 grid at the defaults: %s", e.message);
    r = cast(tiny9, 65, 65, 0, 0, &e);
    CHECK(r == VDI_ENC_ERR_LIMIT && strstr(e.message, "per ray"),
          "spacing 1e-9: %s (%s)", vdi_enc_result_string(r), e.message);
    r = cast(tiny7, 65, 65, 0, 0, &e);
    CHECK(r == VDI_ENC_ERR_LIMIT && strstr(e.message, "per ray"),
          "spacing 1e-7: %s (%s)", vdi_enc_result_string(r), e.message);
    /* the unit grid's diagonal is 15 sqrt(3) = 26 voxels: 54 samples a ray
     * at step 0.5; 53 is refused, 54 taken */
    r = cast(unit, 8, 8, 53, 0, &e);
    CHECK(r == VDI_ENC_ERR_LIMIT, "per-ray limit 53: %s", vdi_enc_result_string(r));
    r = cast(unit, 8, 8, 54, 0, &e);
    CHECK(r == VDI_ENC_OK, "per-ray limit 54: %s", e.message);
    /* all rays: 64 rays of up to 53.96 samples */
    r = cast(unit, 8, 8, 0, 3400, &e);
    CHECK(r == VDI_ENC_ERR_LIMIT && strstr(e.message, "8x8 rays"), "total limit: %s",
          e.message);
    r = cast(unit, 8, 8, 0, 3500, &e);
    CHECK(r == VDI_ENC_OK, "total limit 3500: %s", e.message);
    if (!failures)
        printf("work limits ok\n");
    return failures != 0;
}
