/* scenes.h — test VDIs and camera poses shared by the GLES2 image tests
 * (header-only, static functions). */
#ifndef VDI_TESTS_GLES2_SCENES_H
#define VDI_TESTS_GLES2_SCENES_H

#include "vdi.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint64_t scene_rng = 0x9E3779B97F4A7C15ull;
static inline double scene_rnd(void)
{
    scene_rng ^= scene_rng << 13;
    scene_rng ^= scene_rng >> 7;
    scene_rng ^= scene_rng << 17;
    return (double)(scene_rng >> 11) * (1.0 / 9007199254740992.0);
}

static const double scene_bmin[3] = { -1.0, -0.8, -0.9 };
static const double scene_bmax[3] = { 1.0, 0.8, 0.9 };

/* A synthetic VDI of w x h lists over a disc of the image: 0..5 boxes per
 * list with gaps, contiguous neighbours, thin boxes (front == back) and
 * opacities from 1/255 to 1; grey: r == g == b (the L+A layout). */
static inline vdi_image *scene_synthetic(uint32_t w, uint32_t h, int ortho, int grey)
{
    vdi_header hd;
    vdi_orbit o;
    vdi_image *img = NULL;
    uint64_t p, n = 0, cap = (uint64_t)w * h * 5;
    memset(&hd, 0, sizeof hd);
    vdi_orbit_defaults(&o);
    o.ortho = ortho;
    if (vdi_camera_orbit(&o, scene_bmin, scene_bmax, w, h, &hd) != VDI_OK)
        return NULL;
    hd.width = w;
    hd.height = h;
    if (vdi_image_create(&hd, NULL, &img) != VDI_OK ||
        vdi_image_alloc(img, cap, 0, 1) != VDI_OK)
        return NULL;
    for (p = 0; p < (uint64_t)w * h; p++) {
        double x = ((double)(p % w) + 0.5) / w - 0.5, y = ((double)(p / w) + 0.5) / h - 0.5;
        int k, m = x * x + y * y < 0.2 ? (int)(scene_rnd() * 6.0) : 0;
        int code = 20000 + (int)(scene_rnd() * 3000.0);
        img->offsets[p] = n;
        for (k = 0; k < m; k++) {
            vdi_qsegment *q = &img->qseg[n++];
            int after_thin = k > 0 && q[-1].front == q[-1].back;
            code += scene_rnd() < 0.3 && !after_thin ? 0 : 1 + (int)(scene_rnd() * 2500.0);
            q->front = (uint16_t)code;
            code += scene_rnd() < 0.15 ? 0 : 1 + (int)(scene_rnd() * 2500.0);
            q->back = (uint16_t)code;
            q->r = (uint8_t)(scene_rnd() * 256);
            q->g = grey ? q->r : (uint8_t)(scene_rnd() * 256);
            q->b = grey ? q->r : (uint8_t)(scene_rnd() * 256);
            /* opacity 1/255 .. 200/255 as a value, whatever the code (spec §7.2) */
            q->a = scene_rnd() < 0.1
                       ? 255
                       : vdi_alpha_encode((double)(1 + (int)(scene_rnd() * 200)) / 255.0);
        }
    }
    img->offsets[(uint64_t)w * h] = n;
    img->count = n;
    return img;
}

/* The .vdi bytes of an image (the writer picks the layout). */
static inline unsigned char *scene_bytes(const vdi_image *img, size_t *size)
{
    unsigned char *buf;
    size_t n = 0, written = 0;
    if (vdi_write_size(img, NULL, &n, NULL) != VDI_OK || !(buf = malloc(n)))
        return NULL;
    if (vdi_write_memory(img, NULL, buf, n, &written, NULL) != VDI_OK) {
        free(buf);
        return NULL;
    }
    *size = written;
    return buf;
}

#define SCENE_POSES 22

/* Pose i of the image's generating camera: view and projection, and a name.
 * 0-8 orbits about the up axis (0 = the generating view; 181 faces it from
 * the far side), 9-13 look-at eyes on a sphere, 14 behind the generating
 * eye (w < 0), 15 beside it in its eye plane (w = 0), 16-17 inside the
 * volume, 18-19 orthographic new cameras, 20 grazing (90 degrees, close),
 * 21 far and narrow. */
static inline const char *scene_pose(const vdi_header *g, int i, uint32_t w, uint32_t h,
                              double view[16], double proj[16])
{
    /* 181, not 180: the CLI's default elevation equals half its field of
     * view, so at exactly 180 degrees the new eye lies on the plane of the
     * grid's top edge and pixel rays meet box edges in exact ties (zero
     * length pieces of opaque boxes) that no renderer resolves alike. */
    static const double orbits[9] = { 0, 5, 12, 30, 45, 90, 135, 181, 290 };
    double c[3], r = 0.0, eye[3], fwd[3], right[3], up[3];
    double aspect = (double)w / h;
    int k;
    for (k = 0; k < 3; k++) {
        c[k] = 0.5 * (g->bounds_min[k] + g->bounds_max[k]);
        r += 0.25 * (g->bounds_max[k] - g->bounds_min[k]) * (g->bounds_max[k] - g->bounds_min[k]);
    }
    r = sqrt(r);
    vdi_view_eye(g->view, eye);
    for (k = 0; k < 3; k++) {
        right[k] = g->view[4 * k + 0];
        up[k] = g->view[4 * k + 1];
        fwd[k] = -g->view[4 * k + 2];
    }
    if (i < 9) {
        vdi_camera_rotate(g->view, g->up, g->bounds_min, g->bounds_max, orbits[i], view);
        vdi_camera_reaspect(g->proj, g->projection, w, h, proj);
        return "orbit";
    }
    if (i < 14) {
        double th = 1.3 * i, ph = 0.7 * i, d = 1.8 + 0.5 * (i % 3), e[3];
        e[0] = c[0] + d * r * cos(th) * cos(ph);
        e[1] = c[1] + d * r * sin(th) * cos(ph);
        e[2] = c[2] + d * r * sin(ph);
        vdi_mat4_lookat(e, c, g->up, view);
        vdi_mat4_perspective(35.0 + 5 * (i % 4), aspect, 0.05 * r, (d + 2.0) * r, proj);
        return "sphere";
    }
    if (i == 14 || i == 15) {
        double e[3], t[3];
        for (k = 0; k < 3; k++) {
            e[k] = i == 14 ? eye[k] - 1.2 * r * fwd[k] : eye[k] + 0.6 * r * right[k];
            t[k] = c[k];
        }
        vdi_mat4_lookat(e, t, up, view);
        vdi_mat4_perspective(40.0, aspect, 0.05 * r, 6.0 * r, proj);
        return i == 14 ? "behind" : "eye-plane";
    }
    if (i == 16 || i == 17) {
        double e[3], t[3];
        for (k = 0; k < 3; k++) {
            e[k] = c[k] + (i == 16 ? 0.15 : -0.1) * r * right[k] + 0.05 * r * up[k];
            t[k] = e[k] + (i == 16 ? fwd[k] + 0.3 * right[k] : right[k] - 0.5 * fwd[k]);
        }
        vdi_mat4_lookat(e, t, up, view);
        vdi_mat4_perspective(100.0, aspect, 0.01 * r, 4.0 * r, proj);
        return "inside";
    }
    if (i == 18 || i == 19) {
        double e[3], hh = r, ww = r * aspect;
        for (k = 0; k < 3; k++)
            e[k] = c[k] + 3.0 * r * (i == 18 ? -fwd[k] * 0.9 + 0.44 * right[k]
                                             : 0.3 * up[k] - 0.95 * right[k]);
        vdi_mat4_lookat(e, c, up, view);
        vdi_mat4_ortho(-ww, ww, -hh, hh, 0.5 * r, 6.0 * r, proj);
        return "ortho";
    }
    if (i == 20) {
        double e[3];
        for (k = 0; k < 3; k++)
            e[k] = c[k] + 1.6 * r * right[k];
        vdi_mat4_lookat(e, c, up, view);
        vdi_mat4_perspective(60.0, aspect, 0.05 * r, 4.0 * r, proj);
        return "grazing";
    }
    {
        double e[3];
        for (k = 0; k < 3; k++)
            e[k] = c[k] - 8.0 * r * fwd[k] + 2.0 * r * up[k];
        vdi_mat4_lookat(e, c, up, view);
        vdi_mat4_perspective(12.0, aspect, 1.0 * r, 12.0 * r, proj);
        return "far";
    }
}

#endif
