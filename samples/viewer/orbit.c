/* orbit.c — the interactive camera (orbit.h). */
#include <math.h>
#include <string.h>

#include "orbit.h"

#define ORBIT_PI 3.14159265358979323846

void orbit_reset(orbit_view *o)
{
    memset(o, 0, sizeof *o);
    o->zoom = 1.0;
}

static double zoom_of(const orbit_view *o)
{
    return o->zoom > 0.0 ? o->zoom : 1.0;
}

/* The box centre in the eye space of `view`. */
static void centre_eye(const vdi_header *h, const double view[16], double ce[4])
{
    double c[4];
    int i;
    for (i = 0; i < 3; i++)
        c[i] = 0.5 * (h->bounds_min[i] + h->bounds_max[i]);
    c[3] = 1.0;
    vdi_mat4_transform(view, c, ce);
}

void orbit_matrices(const vdi_header *h, const orbit_view *o, uint32_t width,
                    uint32_t height, double view[16], double proj[16])
{
    double ce[4], M[16], T[16], s, cs, sn;
    double z = zoom_of(o);

    /* yaw: the CLI's --orbit, so that the viewer and `vdi render` agree */
    vdi_camera_rotate(h->view, h->up, h->bounds_min, h->bounds_max, o->yaw_deg, view);
    centre_eye(h, view, ce);

    /* pitch: turn the scene about the eye x axis through the centre,
     * view = T(ce) Rx T(-ce) view */
    s = o->pitch_deg * ORBIT_PI / 180.0;
    cs = cos(s);
    sn = sin(s);
    vdi_mat4_identity(M);
    M[5] = cs;
    M[6] = sn;
    M[9] = -sn;
    M[10] = cs;
    M[12] = 0.0;
    M[13] = ce[1] - (cs * ce[1] - sn * ce[2]);
    M[14] = ce[2] - (sn * ce[1] + cs * ce[2]);
    vdi_mat4_mul(M, view, view);

    /* zoom (perspective: the centre's depth divided by z) and pan */
    vdi_mat4_identity(T);
    T[12] = o->pan[0];
    T[13] = o->pan[1];
    if (h->projection == VDI_PERSPECTIVE)
        T[14] = -ce[2] * (1.0 - 1.0 / z);
    vdi_mat4_mul(T, view, view);

    vdi_camera_reaspect(h->proj, h->projection, width, height, proj);
    if (h->projection == VDI_ORTHOGRAPHIC) {
        proj[0] *= z;
        proj[5] *= z;
    }
}

double orbit_pixel_size(const vdi_header *h, const orbit_view *o, uint32_t height)
{
    double view[16], proj[16], ce[4];
    if (height == 0 || h->proj[5] == 0.0)
        return 0.0;
    orbit_matrices(h, o, height, height, view, proj);
    /* visible height at the centre's depth: 2 d / P11 (ortho: 2 / P11) */
    if (h->projection == VDI_ORTHOGRAPHIC)
        return 2.0 / (proj[5] * height);
    centre_eye(h, view, ce);
    return 2.0 * fabs(ce[2]) / (proj[5] * height);
}

void orbit_drag(orbit_view *o, double dx, double dy)
{
    o->yaw_deg = fmod(o->yaw_deg - 0.4 * dx, 360.0);
    o->pitch_deg = fmod(o->pitch_deg + 0.4 * dy, 360.0);
}

void orbit_wheel(orbit_view *o, double notches)
{
    double z = zoom_of(o) * pow(1.1, notches);
    o->zoom = z < 1.0 / 16 ? 1.0 / 16 : z > 64.0 ? 64.0 : z;
}

void orbit_pan(orbit_view *o, const vdi_header *h, uint32_t height, double dx,
               double dy)
{
    double px = orbit_pixel_size(h, o, height);
    /* the scene follows the cursor: right moves it right, down (window y
     * grows downward) moves it down */
    o->pan[0] += dx * px;
    o->pan[1] -= dy * px;
}
