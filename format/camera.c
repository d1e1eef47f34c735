/* camera.c — the orbit camera of ../shared/CLI.md and 4x4 helpers, shared by
 * the encoder and both runtimes so that `raycast --orbit` and
 * `render --orbit` see the same view. */
#include "vdi.h"

#include <math.h>
#include <string.h>

#define VDI_PI 3.14159265358979323846

void vdi_mat4_identity(double m[16])
{
    memset(m, 0, 16 * sizeof *m);
    m[0] = m[5] = m[10] = m[15] = 1.0;
}

void vdi_mat4_mul(const double a[16], const double b[16], double out[16])
{
    double t[16];
    int r, c, k;
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++) {
            double s = 0.0;
            for (k = 0; k < 4; k++)
                s += a[k * 4 + r] * b[c * 4 + k];
            t[c * 4 + r] = s;
        }
    memcpy(out, t, sizeof t);
}

void vdi_mat4_transform(const double m[16], const double v[4], double out[4])
{
    double t[4];
    int r;
    for (r = 0; r < 4; r++)
        t[r] = m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2] + m[12 + r] * v[3];
    memcpy(out, t, sizeof t);
}

/* Cofactor expansion; returns 0 when the determinant is 0 or not finite. */
int vdi_mat4_invert(const double m[16], double out[16])
{
    double inv[16], det;
    int i;
    inv[0] = m[5] * m[10] * m[15] - m[5] * m[11] * m[14] - m[9] * m[6] * m[15] +
             m[9] * m[7] * m[14] + m[13] * m[6] * m[11] - m[13] * m[7] * m[10];
    inv[4] = -m[4] * m[10] * m[15] + m[4] * m[11] * m[14] + m[8] * m[6] * m[15] -
             m[8] * m[7] * m[14] - m[12] * m[6] * m[11] + m[12] * m[7] * m[10];
    inv[8] = m[4] * m[9] * m[15] - m[4] * m[11] * m[13] - m[8] * m[5] * m[15] +
             m[8] * m[7] * m[13] + m[12] * m[5] * m[11] - m[12] * m[7] * m[9];
    inv[12] = -m[4] * m[9] * m[14] + m[4] * m[10] * m[13] + m[8] * m[5] * m[14] -
              m[8] * m[6] * m[13] - m[12] * m[5] * m[10] + m[12] * m[6] * m[9];
    inv[1] = -m[1] * m[10] * m[15] + m[1] * m[11] * m[14] + m[9] * m[2] * m[15] -
             m[9] * m[3] * m[14] - m[13] * m[2] * m[11] + m[13] * m[3] * m[10];
    inv[5] = m[0] * m[10] * m[15] - m[0] * m[11] * m[14] - m[8] * m[2] * m[15] +
             m[8] * m[3] * m[14] + m[12] * m[2] * m[11] - m[12] * m[3] * m[10];
    inv[9] = -m[0] * m[9] * m[15] + m[0] * m[11] * m[13] + m[8] * m[1] * m[15] -
             m[8] * m[3] * m[13] - m[12] * m[1] * m[11] + m[12] * m[3] * m[9];
    inv[13] = m[0] * m[9] * m[14] - m[0] * m[10] * m[13] - m[8] * m[1] * m[14] +
              m[8] * m[2] * m[13] + m[12] * m[1] * m[10] - m[12] * m[2] * m[9];
    inv[2] = m[1] * m[6] * m[15] - m[1] * m[7] * m[14] - m[5] * m[2] * m[15] +
             m[5] * m[3] * m[14] + m[13] * m[2] * m[7] - m[13] * m[3] * m[6];
    inv[6] = -m[0] * m[6] * m[15] + m[0] * m[7] * m[14] + m[4] * m[2] * m[15] -
             m[4] * m[3] * m[14] - m[12] * m[2] * m[7] + m[12] * m[3] * m[6];
    inv[10] = m[0] * m[5] * m[15] - m[0] * m[7] * m[13] - m[4] * m[1] * m[15] +
              m[4] * m[3] * m[13] + m[12] * m[1] * m[7] - m[12] * m[3] * m[5];
    inv[14] = -m[0] * m[5] * m[14] + m[0] * m[6] * m[13] + m[4] * m[1] * m[14] -
              m[4] * m[2] * m[13] - m[12] * m[1] * m[6] + m[12] * m[2] * m[5];
    inv[3] = -m[1] * m[6] * m[11] + m[1] * m[7] * m[10] + m[5] * m[2] * m[11] -
             m[5] * m[3] * m[10] - m[9] * m[2] * m[7] + m[9] * m[3] * m[6];
    inv[7] = m[0] * m[6] * m[11] - m[0] * m[7] * m[10] - m[4] * m[2] * m[11] +
             m[4] * m[3] * m[10] + m[8] * m[2] * m[7] - m[8] * m[3] * m[6];
    inv[11] = -m[0] * m[5] * m[11] + m[0] * m[7] * m[9] + m[4] * m[1] * m[11] -
              m[4] * m[3] * m[9] - m[8] * m[1] * m[7] + m[8] * m[3] * m[5];
    inv[15] = m[0] * m[5] * m[10] - m[0] * m[6] * m[9] - m[4] * m[1] * m[10] +
              m[4] * m[2] * m[9] + m[8] * m[1] * m[6] - m[8] * m[2] * m[5];
    det = m[0] * inv[0] + m[1] * inv[4] + m[2] * inv[8] + m[3] * inv[12];
    if (det == 0.0 || !isfinite(det))
        return 0;
    det = 1.0 / det;
    for (i = 0; i < 16; i++)
        out[i] = inv[i] * det;
    return 1;
}

/* Unprojects NDC (nx, ny) at z = -1 (near) and +1 (far) through inv, the
 * way vdi_mat4_transform() does, so that every caller gets the same bits. */
int vdi_pixel_ray(const double inv[16], uint32_t width, uint32_t height,
                  uint32_t x, uint32_t y, double origin[3], double dir[3],
                  double *length)
{
    double a[4], b[4], pa[4], pb[4], n;
    int i;
    if (!inv || !origin || !dir || !length || width == 0 || height == 0)
        return 0;
    a[0] = b[0] = -1.0 + (2.0 * x + 1.0) / (double)width;
    a[1] = b[1] = 1.0 - (2.0 * y + 1.0) / (double)height;
    a[2] = -1.0;
    b[2] = 1.0;
    a[3] = b[3] = 1.0;
    vdi_mat4_transform(inv, a, pa);
    vdi_mat4_transform(inv, b, pb);
    if (pa[3] == 0.0 || pb[3] == 0.0)
        return 0;
    for (i = 0; i < 3; i++) {
        origin[i] = pa[i] / pa[3];
        dir[i] = pb[i] / pb[3] - origin[i];
    }
    n = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    /* A finite length with an infinite origin is inf - inf = NaN in the
     * callers' depth and slab arithmetic: refuse it here. */
    if (!(n > 0.0) || !isfinite(n) || !isfinite(origin[0] + origin[1] + origin[2]))
        return 0;
    for (i = 0; i < 3; i++)
        dir[i] /= n;
    *length = n;
    return 1;
}

static void sub3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[0] - b[0]; o[1] = a[1] - b[1]; o[2] = a[2] - b[2];
}
static void cross3(const double a[3], const double b[3], double o[3])
{
    double t[3];
    t[0] = a[1] * b[2] - a[2] * b[1];
    t[1] = a[2] * b[0] - a[0] * b[2];
    t[2] = a[0] * b[1] - a[1] * b[0];
    memcpy(o, t, sizeof t);
}
static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static int normalize3(double v[3])
{
    double n = sqrt(dot3(v, v));
    if (!(n > 0.0))
        return 0;
    v[0] /= n; v[1] /= n; v[2] /= n;
    return 1;
}

void vdi_mat4_lookat(const double eye[3], const double centre[3],
                     const double up[3], double m[16])
{
    double f[3], s[3], u[3];
    sub3(centre, eye, f);
    normalize3(f);
    cross3(f, up, s);
    if (!normalize3(s)) {
        /* Looking along the up axis: any perpendicular side vector. */
        double alt[3] = { up[1], up[2], up[0] };
        cross3(f, alt, s);
        normalize3(s);
    }
    cross3(s, f, u);
    vdi_mat4_identity(m);
    m[0] = s[0]; m[4] = s[1]; m[8] = s[2];
    m[1] = u[0]; m[5] = u[1]; m[9] = u[2];
    m[2] = -f[0]; m[6] = -f[1]; m[10] = -f[2];
    m[12] = -dot3(s, eye);
    m[13] = -dot3(u, eye);
    m[14] = dot3(f, eye);
}

void vdi_mat4_perspective(double fovy_deg, double aspect, double znear,
                          double zfar, double m[16])
{
    double f = 1.0 / tan(fovy_deg * VDI_PI / 360.0);
    memset(m, 0, 16 * sizeof *m);
    m[0] = f / aspect;
    m[5] = f;
    m[10] = (zfar + znear) / (znear - zfar);
    m[11] = -1.0;
    m[14] = 2.0 * zfar * znear / (znear - zfar);
}

void vdi_mat4_ortho(double l, double r, double b, double t, double n, double f,
                    double m[16])
{
    memset(m, 0, 16 * sizeof *m);
    m[0] = 2.0 / (r - l);
    m[5] = 2.0 / (t - b);
    m[10] = -2.0 / (f - n);
    m[12] = -(r + l) / (r - l);
    m[13] = -(t + b) / (t - b);
    m[14] = -(f + n) / (f - n);
    m[15] = 1.0;
}

void vdi_view_eye(const double view[16], double eye[3])
{
    double inv[16];
    if (!vdi_mat4_invert(view, inv)) {
        eye[0] = eye[1] = eye[2] = 0.0;
        return;
    }
    eye[0] = inv[12]; eye[1] = inv[13]; eye[2] = inv[14];
}

void vdi_orbit_defaults(vdi_orbit *o)
{
    memset(o, 0, sizeof *o);
    o->azimuth_deg = 30.0;
    o->elevation_deg = 20.0;
    o->distance = 2.5;
    o->fov_deg = 40.0;
    o->up = VDI_AXIS_Z;
}

void vdi_axis_vector(vdi_axis a, double v[3])
{
    v[0] = v[1] = v[2] = 0.0;
    switch (a) {
    case VDI_AXIS_X: v[0] = 1.0; break;
    case VDI_AXIS_Y: v[1] = 1.0; break;
    case VDI_AXIS_NEG_X: v[0] = -1.0; break;
    case VDI_AXIS_NEG_Y: v[1] = -1.0; break;
    case VDI_AXIS_NEG_Z: v[2] = -1.0; break;
    case VDI_AXIS_Z:
    default: v[2] = 1.0; break;
    }
}

/* Planar eye depth range of the box's corners, as seen by `view`. */
static void box_depth_range(const double view[16], const double bmin[3],
                            const double bmax[3], double *dmin, double *dmax)
{
    int i;
    *dmin = INFINITY;
    *dmax = -INFINITY;
    for (i = 0; i < 8; i++) {
        double p[4], e[4];
        p[0] = (i & 1) ? bmax[0] : bmin[0];
        p[1] = (i & 2) ? bmax[1] : bmin[1];
        p[2] = (i & 4) ? bmax[2] : bmin[2];
        p[3] = 1.0;
        vdi_mat4_transform(view, p, e);
        if (-e[2] < *dmin) *dmin = -e[2];
        if (-e[2] > *dmax) *dmax = -e[2];
    }
}

vdi_result vdi_camera_orbit(const vdi_orbit *o, const double bmin[3],
                            const double bmax[3], uint32_t width,
                            uint32_t height, vdi_header *cam)
{
    double c[3], ext[3], r, u[3], e1[3], e2[3], eye[3], iup[3], dist, az, el, eld, cel, sel;
    double aspect, znear, zfar, dmin, dmax;
    int i;

    if (!o || !bmin || !bmax || !cam || width == 0 || height == 0)
        return VDI_ERR_ARG;
    for (i = 0; i < 3; i++) {
        c[i] = 0.5 * (bmin[i] + bmax[i]);
        ext[i] = bmax[i] - bmin[i];
    }
    r = 0.5 * sqrt(dot3(ext, ext));
    if (!(r > 0.0) || !isfinite(r) || !(o->distance > 0.0) ||
        (!o->ortho && !(o->fov_deg > 0.0 && o->fov_deg < 180.0)))
        return VDI_ERR_ARG;

    /* A right-handed basis (e1, e2, u): e1 is the next axis after u. */
    vdi_axis_vector(o->up, u);
    e1[0] = u[2] != 0.0 ? 1.0 : 0.0;
    e1[1] = u[0] != 0.0 ? 1.0 : 0.0;
    e1[2] = u[1] != 0.0 ? 1.0 : 0.0;
    cross3(u, e1, e2);

    /* docs/camera.md. Elevation wraps to (-180, 180]; cos and sin of the
     * poles +-90 are exactly 0 and +-1 (cos 90 deg in binary64 is 6e-17,
     * which would leave the image's roll to rounding). The image's up is the
     * direction in which elevation grows: the up axis for |el| < 90 (the
     * lookat of every camera before the poles were defined, bit for bit),
     * its opposite past the pole (the orbit goes on over the top rather than
     * flipping the image), and at a pole the limit of both,
     * -sign(el) (cos az e1 + sin az e2). */
    if (!isfinite(o->elevation_deg) || !isfinite(o->azimuth_deg + o->orbit_deg))
        return VDI_ERR_ARG;
    az = (o->azimuth_deg + o->orbit_deg) * VDI_PI / 180.0;
    eld = fmod(o->elevation_deg, 360.0);
    if (eld > 180.0)
        eld -= 360.0;
    else if (eld <= -180.0)
        eld += 360.0;
    el = eld * VDI_PI / 180.0;
    if (eld == 90.0 || eld == -90.0) {
        cel = 0.0;
        sel = eld > 0.0 ? 1.0 : -1.0;
    } else {
        cel = cos(el);
        sel = sin(el);
    }
    dist = o->distance * r;
    for (i = 0; i < 3; i++) {
        eye[i] = c[i] + dist * (cel * cos(az) * e1[i] + cel * sin(az) * e2[i] + sel * u[i]);
        if (eld > -90.0 && eld < 90.0)
            iup[i] = u[i];
        else if (cel == 0.0)
            iup[i] = -sel * (cos(az) * e1[i] + sin(az) * e2[i]);
        else
            iup[i] = -u[i];
    }
    vdi_mat4_lookat(eye, c, iup, cam->view);

    aspect = (double)width / (double)height;
    box_depth_range(cam->view, bmin, bmax, &dmin, &dmax);
    zfar = dist + r;
    if (o->ortho) {
        znear = dist - r;
        vdi_mat4_ortho(-r * aspect, r * aspect, -r, r, znear, zfar, cam->proj);
        cam->projection = VDI_ORTHOGRAPHIC;
    } else {
        /* Inside the bounding sphere the near plane cannot enclose the
         * scene; 1e-3 r keeps the depth buffer usable. */
        znear = dist - r > 1e-3 * r ? dist - r : 1e-3 * r;
        vdi_mat4_perspective(o->fov_deg, aspect, znear, zfar, cam->proj);
        cam->projection = VDI_PERSPECTIVE;
        if (dmin < znear)
            dmin = znear;
    }
    if (!(dmax > dmin))
        dmax = dmin + r;
    cam->depth_near = dmin;
    cam->depth_far = dmax;
    for (i = 0; i < 3; i++) {
        cam->bounds_min[i] = bmin[i];
        cam->bounds_max[i] = bmax[i];
        cam->up[i] = u[i];
    }
    return VDI_OK;
}

/* Rodrigues rotation of the world about `axis` through the box centre: the
 * camera moves by +deg, so the view matrix takes the inverse motion. */
void vdi_camera_rotate(const double view[16], const double up[3],
                       const double bmin[3], const double bmax[3], double deg,
                       double view_out[16])
{
    double k[3], c[3], R[16], T1[16], T2[16], M[16], th, cs, sn;
    int i;
    memcpy(k, up, sizeof k);
    if (!normalize3(k)) {
        memmove(view_out, view, 16 * sizeof *view);
        return;
    }
    for (i = 0; i < 3; i++)
        c[i] = 0.5 * (bmin[i] + bmax[i]);
    th = -deg * VDI_PI / 180.0;
    cs = cos(th);
    sn = sin(th);
    vdi_mat4_identity(R);
    R[0] = cs + k[0] * k[0] * (1 - cs);
    R[4] = k[0] * k[1] * (1 - cs) - k[2] * sn;
    R[8] = k[0] * k[2] * (1 - cs) + k[1] * sn;
    R[1] = k[1] * k[0] * (1 - cs) + k[2] * sn;
    R[5] = cs + k[1] * k[1] * (1 - cs);
    R[9] = k[1] * k[2] * (1 - cs) - k[0] * sn;
    R[2] = k[2] * k[0] * (1 - cs) - k[1] * sn;
    R[6] = k[2] * k[1] * (1 - cs) + k[0] * sn;
    R[10] = cs + k[2] * k[2] * (1 - cs);
    vdi_mat4_identity(T1);
    vdi_mat4_identity(T2);
    for (i = 0; i < 3; i++) {
        T1[12 + i] = c[i];
        T2[12 + i] = -c[i];
    }
    vdi_mat4_mul(T1, R, M);
    vdi_mat4_mul(M, T2, M);
    vdi_mat4_mul(view, M, view_out);
}

void vdi_camera_reaspect(const double proj[16], vdi_projection p,
                         uint32_t width, uint32_t height, double proj_out[16])
{
    (void)p; /* P00 = P11 / aspect holds for both kinds (symmetric frusta) */
    memmove(proj_out, proj, 16 * sizeof *proj);
    if (width && height)
        proj_out[0] = proj[5] * (double)height / (double)width;
}
