/* test_orbit.c — the viewer's and kiosk's camera (samples/viewer/orbit.c):
 * the reset view is the generating view, yaw D is exactly `--orbit D`,
 * zoom and pitch keep the box centre where they should, and a pan of n
 * pixels moves the projected centre by n pixels. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "orbit.h"

#include "check.h"

static double maxdiff(const double a[16], const double b[16])
{
    double m = 0;
    int i;
    for (i = 0; i < 16; i++)
        if (fabs(a[i] - b[i]) > m)
            m = fabs(a[i] - b[i]);
    return m;
}

/* Pixel coordinates (x right, y down) and eye position of the box centre. */
static void project_centre(const vdi_header *h, const double view[16],
                           const double proj[16], uint32_t w, uint32_t hh,
                           double px[2], double ce[4])
{
    double c[4], clip[4];
    int i;
    for (i = 0; i < 3; i++)
        c[i] = 0.5 * (h->bounds_min[i] + h->bounds_max[i]);
    c[3] = 1;
    vdi_mat4_transform(view, c, ce);
    vdi_mat4_transform(proj, ce, clip);
    px[0] = (clip[0] / clip[3] + 1) * 0.5 * w;
    px[1] = (1 - clip[1] / clip[3]) * 0.5 * hh;
}

static void camera(vdi_header *h, int ortho)
{
    vdi_orbit o;
    double bmin[3] = {-1.2, -0.8, -0.5}, bmax[3] = {1.0, 1.4, 0.9};
    memset(h, 0, sizeof *h);
    vdi_orbit_defaults(&o);
    o.ortho = ortho;
    if (vdi_camera_orbit(&o, bmin, bmax, 80, 60, h) != VDI_OK)
        printf("FAIL: vdi_camera_orbit\n"), failures++;
    h->width = 80;
    h->height = 60;
}

int main(void)
{
    vdi_header h;
    orbit_view o;
    double view[16], proj[16], ref[16], px0[2], px1[2], ce0[4], ce1[4];
    int ortho;

    for (ortho = 0; ortho <= 1; ortho++) {
        camera(&h, ortho);

        orbit_reset(&o);
        orbit_matrices(&h, &o, 80, 60, view, proj);
        CHECK(maxdiff(view, h.view) < 1e-12, "reset view differs (ortho %d)", ortho);
        CHECK(maxdiff(proj, h.proj) < 1e-12, "reset proj differs (ortho %d)", ortho);
        project_centre(&h, view, proj, 80, 60, px0, ce0);

        o.yaw_deg = 45;
        orbit_matrices(&h, &o, 80, 60, view, proj);
        vdi_camera_rotate(h.view, h.up, h.bounds_min, h.bounds_max, 45, ref);
        CHECK(maxdiff(view, ref) < 1e-12, "yaw 45 is not --orbit 45");

        orbit_reset(&o);
        o.pitch_deg = 70;
        orbit_matrices(&h, &o, 80, 60, view, proj);
        project_centre(&h, view, proj, 80, 60, px1, ce1);
        CHECK(fabs(ce1[0] - ce0[0]) + fabs(ce1[1] - ce0[1]) + fabs(ce1[2] - ce0[2]) < 1e-9,
              "pitch moved the centre");
        CHECK(fabs(view[1] - h.view[1]) > 1e-3, "pitch 70 changed nothing");

        orbit_reset(&o);
        orbit_wheel(&o, 7.2725); /* 1.1^7.2725 = 2 */
        orbit_matrices(&h, &o, 80, 60, view, proj);
        project_centre(&h, view, proj, 80, 60, px1, ce1);
        CHECK(fabs(px1[0] - px0[0]) + fabs(px1[1] - px0[1]) < 1e-9, "zoom moved the centre");
        if (ortho)
            CHECK(fabs(proj[5] - 2 * h.proj[5]) < 1e-3 * h.proj[5], "ortho zoom 2");
        else
            CHECK(fabs(ce1[2] - ce0[2] / 2) < 1e-3 * fabs(ce0[2]), "zoom 2: depth %g of %g",
                  ce1[2], ce0[2]);

        /* a pan of (7, -5) pixels, at another zoom and window size */
        orbit_reset(&o);
        o.zoom = 1.7;
        orbit_matrices(&h, &o, 120, 50, view, proj);
        project_centre(&h, view, proj, 120, 50, px0, ce0);
        orbit_pan(&o, &h, 50, 7, -5);
        orbit_matrices(&h, &o, 120, 50, view, proj);
        project_centre(&h, view, proj, 120, 50, px1, ce1);
        CHECK(fabs(px1[0] - px0[0] - 7) < 1e-6 && fabs(px1[1] - px0[1] + 5) < 1e-6,
              "pan (7,-5) moved the centre by (%g,%g) pixels", px1[0] - px0[0],
              px1[1] - px0[1]);

        /* the window's aspect changes the horizontal extent only */
        orbit_reset(&o);
        orbit_matrices(&h, &o, 160, 60, view, proj);
        CHECK(fabs(proj[5] - h.proj[5]) < 1e-12 && fabs(proj[0] - h.proj[0] / 2) < 1e-12,
              "reaspect to 160x60");
    }

    orbit_reset(&o);
    orbit_wheel(&o, 1000);
    CHECK(o.zoom == 64.0, "zoom clamp high: %g", o.zoom);
    orbit_wheel(&o, -10000);
    CHECK(o.zoom == 1.0 / 16, "zoom clamp low: %g", o.zoom);

    if (failures)
        return 1;
    printf("orbit: all checks passed\n");
    return 0;
}
