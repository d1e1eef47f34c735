/* shade.c — gradient shading of the raycaster's samples (issue 19 §2): the
 * gradient of the trilinear field by central differences, a Lambert or
 * Blinn-Phong lighting model, and the path of shaded samples into the
 * segmenter. Shading changes a sample's colour only, never its opacity, so
 * the segmenter's Eq. 5 opacity bands and the runtimes' opacity correction
 * (Eq. 2) see exactly the samples of the unshaded raycast. */
#include "internal.h"

#include <math.h>
#include <string.h>

/* Ambient and diffuse weights sum to 1: a surface facing the light keeps
 * its transfer-function colour. The specular term of Blinn-Phong is white. */
#define KA 0.3f
#define KD 0.7f
#define KS 0.25f
#define SHININESS 32

vdi_enc_result vdi__shader_init(vdi__shader *sh, const vdi_volume *vol,
                                const vdi_brick *brick, const vdi_header *cam,
                                const vdi_shade_options *o, vdi_enc_error *err)
{
    double l[3], n, voxel;
    int i;
    memset(sh, 0, sizeof *sh);
    if (o->model != VDI_SHADE_LAMBERT && o->model != VDI_SHADE_BLINN_PHONG)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "raycast: unknown shading model %d",
                             (int)o->model);
    if (o->fixed_light)
        memcpy(l, o->light, sizeof l);
    else
        vdi_shade_headlight(cam, l);
    n = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    if (!(n > 0.0) || !isfinite(n))
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                             "raycast: the light direction is zero or not finite");
    voxel = vol->spacing[0];
    for (i = 0; i < 3; i++) {
        sh->light[i] = (float)(l[i] / n);
        sh->inv_spacing[i] = 1.0 / vol->spacing[i];
        if (vol->spacing[i] < voxel)
            voxel = vol->spacing[i];
        sh->dim[i] = brick ? brick->full[i] : vol->dim[i];
        sh->off[i] = brick ? brick->origin[i] : 0;
        /* The voxels field() reads for a sample the brick owns (the ghost
         * layer of VDI__SHADE_GHOST_HI); the raycaster checked the rest of
         * the brick's fit. */
        if (brick && ((brick->lo[i] > 0 && brick->origin[i] >= brick->lo[i]) ||
                      (uint64_t)brick->origin[i] + vol->dim[i] <
                          ((uint64_t)brick->hi[i] + VDI__SHADE_GHOST_HI < brick->full[i]
                               ? (uint64_t)brick->hi[i] + VDI__SHADE_GHOST_HI
                               : brick->full[i])))
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                                 "raycast: shading the brick needs one voxel below it and "
                                 "%u above (axis %d; vdi_volume_load_brick with shade)",
                                 VDI__SHADE_GHOST_HI - 1, i);
    }
    sh->data = vol->data;
    sh->sy = vol->dim[0];
    sh->sz = (size_t)vol->dim[0] * vol->dim[1];
    /* No normal below a millionth of the value range per voxel: the
     * gradient there is rounding, not a surface. */
    sh->min_gradient = 1e-6 * ((double)vol->vmax - (double)vol->vmin) / voxel;
    sh->specular = o->model == VDI_SHADE_BLINN_PHONG;
    return VDI_ENC_OK;
}

void vdi_shade_headlight(const vdi_header *cam, double light[3])
{
    /* The eye's +z axis in world space (the third row of the view): from
     * the scene towards the camera, along the view axis. */
    light[0] = cam->view[2];
    light[1] = cam->view[6];
    light[2] = cam->view[10];
}

/* The trilinear field at whole-volume voxel coordinates p, each clamped to
 * the whole volume's grid; the voxels are read from the brick's data. */
static float field(const vdi__shader *sh, const double p[3])
{
    const size_t sy = sh->sy, sz = sh->sz;
    int ix[3], i;
    float f[3];
    const float *q;
    float c00, c10, c01, c11, c0, c1;
    for (i = 0; i < 3; i++) {
        double hi = (double)(sh->dim[i] - 1);
        double v = p[i] < 0.0 ? 0.0 : p[i] > hi ? hi : p[i];
        ix[i] = (int)v;
        if (ix[i] > (int)sh->dim[i] - 2)
            ix[i] = (int)sh->dim[i] - 2;
        f[i] = (float)(v - ix[i]);
    }
    q = sh->data + (size_t)(ix[2] - (int)sh->off[2]) * sz +
        (size_t)(ix[1] - (int)sh->off[1]) * sy + (size_t)(ix[0] - (int)sh->off[0]);
    c00 = q[0] + f[0] * (q[1] - q[0]);
    c10 = q[sy] + f[0] * (q[sy + 1] - q[sy]);
    c01 = q[sz] + f[0] * (q[sz + 1] - q[sz]);
    c11 = q[sz + sy] + f[0] * (q[sz + sy + 1] - q[sz + sy]);
    c0 = c00 + f[1] * (c10 - c00);
    c1 = c01 + f[1] * (c11 - c01);
    return c0 + f[2] * (c1 - c0);
}

void vdi__shade(const vdi__shader *sh, const double p[3], const double dir[3],
                const float in[3], float out[3])
{
    double g[3], m = 0.0, ndl, ndh = 0.0;
    float k, s = 0.0f;
    int i;
    /* Central differences of the trilinear field one voxel each side,
     * one-sided within a voxel of a face of the whole volume (h- + h+ is
     * then the span); a brick's own faces are not faces. */
    for (i = 0; i < 3; i++) {
        double a[3], b[3], hi = (double)(sh->dim[i] - 1);
        double hm = p[i] < 1.0 ? (p[i] > 0.0 ? p[i] : 0.0) : 1.0;
        double hp = hi - p[i] < 1.0 ? (hi - p[i] > 0.0 ? hi - p[i] : 0.0) : 1.0;
        memcpy(a, p, sizeof a);
        memcpy(b, p, sizeof b);
        a[i] -= hm;
        b[i] += hp;
        g[i] = hm + hp > 0.0
                   ? (double)(field(sh, b) - field(sh, a)) / (hm + hp) * sh->inv_spacing[i]
                   : 0.0;
        m += g[i] * g[i];
    }
    m = sqrt(m);
    /* Zero gradient (flat data, or a non-finite field): no normal, the
     * sample keeps its transfer-function colour. Written so that NaN takes
     * this branch. */
    if (!(m > sh->min_gradient)) {
        memcpy(out, in, 3 * sizeof *out);
        return;
    }
    /* Two-sided: the normal is -g / |g| or its opposite, whichever faces
     * the light, so a boundary is lit from both sides alike. */
    ndl = -(g[0] * sh->light[0] + g[1] * sh->light[1] + g[2] * sh->light[2]) / m;
    if (ndl < 0.0) {
        ndl = -ndl;
        for (i = 0; i < 3; i++)
            g[i] = -g[i];
    }
    if (sh->specular) {
        /* Blinn-Phong: h halves the light and the view direction -dir. */
        double h[3], hn;
        for (i = 0; i < 3; i++)
            h[i] = sh->light[i] - dir[i];
        hn = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        if (hn > 0.0)
            ndh = -(g[0] * h[0] + g[1] * h[1] + g[2] * h[2]) / (m * hn);
        if (ndh > 0.0) {
            double e = ndh;
            int j;
            for (j = 0; j < 5; j++)   /* ndh^32 */
                e *= e;
            s = KS * (float)e;
        }
    }
    k = KA + KD * (float)(ndl < 1.0 ? ndl : 1.0);
    for (i = 0; i < 3; i++) {
        float c = in[i] * k + s;
        out[i] = c < 1.0f ? c : 1.0f;
    }
}

int vdi__shade_meta(const vdi_shade_options *o, char *buf, size_t cap)
{
    const char *model = o->model == VDI_SHADE_BLINN_PHONG ? "blinn-phong" : "lambert";
    int n;
    if (o->fixed_light)
        n = snprintf(buf, cap, "%s, light towards %.9g,%.9g,%.9g", model, o->light[0],
                     o->light[1], o->light[2]);
    else
        n = snprintf(buf, cap, "%s, headlight", model);
    return n > 0 && (size_t)n < cap;
}
