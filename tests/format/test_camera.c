/* test_camera.c — the orbit camera at and past the poles (docs/camera.md,
 * issue 19 §7): at elevation +-90 the eye lies exactly on the up axis and
 * the image's roll is the defined -sign(el) (cos az e1 + sin az e2), equal
 * to the limit from either side; past a pole the orbit goes on over the
 * top (the view of (180 - el, az + 180) turned by 180 degrees); elevation
 * wraps by 360; below the poles the camera is vdi_mat4_lookat(eye, centre,
 * up) bit for bit. */
#include "vdi.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"

#define PI 3.14159265358979323846

static const double bmin[3] = { -10.0, -8.0, -6.0 }, bmax[3] = { 10.0, 8.0, 6.0 };

static void cam(double az, double el, vdi_axis up, double view[16])
{
    vdi_orbit o;
    vdi_header h;
    vdi_orbit_defaults(&o);
    o.azimuth_deg = az;
    o.elevation_deg = el;
    o.up = up;
    memset(&h, 0, sizeof h);
    CHECK(vdi_camera_orbit(&o, bmin, bmax, 64, 48, &h) == VDI_OK, "camera az %g el %g", az, el);
    memcpy(view, h.view, sizeof h.view);
}

/* Largest difference of the rotation parts (rows 0..2 of the upper 3x3)
 * with row signs s0, s1 (a 180-degree roll negates rows 0 and 1). */
static double rot_diff(const double a[16], const double b[16], double s0, double s1)
{
    double m = 0.0, s[3];
    int r, c;
    s[0] = s0;
    s[1] = s1;
    s[2] = 1.0;
    for (c = 0; c < 3; c++)
        for (r = 0; r < 3; r++) {
            double d = fabs(a[c * 4 + r] - s[r] * b[c * 4 + r]);
            if (d > m)
                m = d;
        }
    return m;
}

int main(void)
{
    double v[16], w[16], eye[3];
    const double az[] = { 0.0, 30.0, 77.0, 200.0, -135.0 };
    size_t i;
    int k;

    for (i = 0; i < sizeof az / sizeof *az; i++) {
        double a = az[i] * PI / 180.0;
        for (k = -1; k <= 1; k += 2) {
            double el = 90.0 * k;
            cam(az[i], el, VDI_AXIS_Z, v);
            vdi_view_eye(v, eye);
            /* Exactly over the centre (0, 0, 0) on the z axis. */
            CHECK(fabs(eye[0]) < 1e-12 && fabs(eye[1]) < 1e-12 && eye[2] * k > 0.0,
                  "pole %g az %g: eye (%g, %g, %g)", el, az[i], eye[0], eye[1], eye[2]);
            /* Row 0 (image right) is (-sin az, cos az, 0) and row 1 (image
             * up) -sign(el) (cos az, sin az, 0), to rounding. */
            CHECK(fabs(v[0] + sin(a)) < 1e-15 && fabs(v[4] - cos(a)) < 1e-15 && v[8] == 0.0,
                  "pole %g az %g: right (%.17g, %.17g, %.17g)", el, az[i], v[0], v[4], v[8]);
            CHECK(fabs(v[1] + k * cos(a)) < 1e-15 && fabs(v[5] + k * sin(a)) < 1e-15 &&
                      v[9] == 0.0,
                  "pole %g az %g: up (%.17g, %.17g, %.17g)", el, az[i], v[1], v[5], v[9]);
            /* Continuous: the limit from below and from past the pole. */
            cam(az[i], el - k * 1e-6, VDI_AXIS_Z, w);
            CHECK(rot_diff(v, w, 1.0, 1.0) < 1e-6, "pole %g az %g: not the limit from inside",
                  el, az[i]);
            cam(az[i], el + k * 1e-6, VDI_AXIS_Z, w);
            CHECK(rot_diff(v, w, 1.0, 1.0) < 1e-6, "pole %g az %g: not the limit from past it",
                  el, az[i]);
            /* Wrapping by 360. */
            cam(az[i], el + 360.0 * k, VDI_AXIS_Z, w);
            CHECK(memcmp(v, w, sizeof v) == 0, "pole %g az %g: el + 360 differs", el, az[i]);
        }
        /* Past the pole: (100, az) is (80, az + 180) turned by 180 degrees,
         * and (-100, az) is (-80, az + 180) likewise. */
        for (k = -1; k <= 1; k += 2) {
            cam(az[i], 100.0 * k, VDI_AXIS_Z, v);
            cam(az[i] + 180.0, 80.0 * k, VDI_AXIS_Z, w);
            CHECK(rot_diff(v, w, -1.0, -1.0) < 1e-12 && fabs(v[14] - w[14]) < 1e-9,
                  "el %g az %g: not the turned view of the other side", 100.0 * k, az[i]);
        }
        /* Below the poles: lookat(eye, centre, up) bit for bit. */
        {
            double c[3] = { 0.0, 0.0, 0.0 }, up[3] = { 0.0, 0.0, 1.0 }, e[3], r = 0.0, l[16];
            double el = 20.0 * PI / 180.0, ext[3];
            int j;
            for (j = 0; j < 3; j++) {
                ext[j] = bmax[j] - bmin[j];
                r += ext[j] * ext[j];
            }
            r = 0.5 * sqrt(r);
            e[0] = 2.5 * r * (cos(el) * cos(a) * 1.0);
            e[1] = 2.5 * r * (cos(el) * sin(a) * 1.0);
            e[2] = 2.5 * r * (sin(el) * 1.0);
            for (j = 0; j < 3; j++)
                e[j] = c[j] + e[j];
            vdi_mat4_lookat(e, c, up, l);
            cam(az[i], 20.0, VDI_AXIS_Z, v);
            CHECK(memcmp(v, l, sizeof v) == 0, "az %g el 20: not the lookat bit for bit", az[i]);
        }
    }
    /* Another up axis: at the pole of -y the eye lies on -y. */
    cam(30.0, 90.0, VDI_AXIS_NEG_Y, v);
    vdi_view_eye(v, eye);
    CHECK(fabs(eye[0]) < 1e-12 && fabs(eye[2]) < 1e-12 && eye[1] < 0.0,
          "up -y pole: eye (%g, %g, %g)", eye[0], eye[1], eye[2]);
    {
        vdi_orbit o;
        vdi_header h;
        vdi_orbit_defaults(&o);
        o.elevation_deg = NAN;
        CHECK(vdi_camera_orbit(&o, bmin, bmax, 8, 8, &h) == VDI_ERR_ARG, "NaN elevation accepted");
    }
    if (failures)
        fprintf(stderr, "test_camera: %d failures\n", failures);
    else
        printf("test_camera: ok\n");
    return failures != 0;
}
