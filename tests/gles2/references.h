/* references.h — the CPU reference images a GLES2 image is held to, with
 * ties settled: the golden poses (scenes.h) put some pixel rays exactly on
 * frustum faces, edges and corners (a ray through the corner of four
 * columns, along an opaque box's edge), where float and double, or two
 * tie rules, give different but equally exact answers (the ray moved by
 * any amount gives one of them). A pixel is therefore compared with the
 * reference of its ray and of the ray moved by SCENE_REF_SHIFT pixel along
 * +x, -x, +y and -y, and its error is the smallest of the five. */
#ifndef VDI_TESTS_GLES2_REFERENCES_H
#define VDI_TESTS_GLES2_REFERENCES_H

#include <math.h>
#include <string.h>
#include "vdi.h"
#include "vdi_cpu.h"

#define SCENE_REFS 5
#define SCENE_REF_SHIFT 1e-5

/* SCENE_REFS images of w x h premultiplied RGBA into out (w h 4 floats
 * each) for the view and projection: the unmoved one first. Returns 0. */
static inline int scene_references(vdi_cpu_renderer *r, const double view[16],
                                   const double proj[16], uint32_t w, uint32_t h, float *out)
{
    int i;
    for (i = 0; i < SCENE_REFS; i++) {
        /* NDC moved by (dx, dy): clip x += dx w_clip (a shear of proj) */
        double m[16], p[16], d = i == 0 ? 0.0 : (i % 2 ? 1.0 : -1.0) * SCENE_REF_SHIFT;
        memset(m, 0, sizeof m);
        m[0] = m[5] = m[10] = m[15] = 1.0;
        m[12] = i == 1 || i == 2 ? 2.0 * d / w : 0.0;
        m[13] = i == 3 || i == 4 ? 2.0 * d / h : 0.0;
        vdi_mat4_mul(m, proj, p);
        if (vdi_cpu_set_view(r, view, p, w, h) != VDI_CPU_OK ||
            vdi_cpu_render(r, out + (size_t)i * w * h * 4, NULL) != VDI_CPU_OK)
            return -1;
    }
    return 0;
}

/* The nearest of the n-pixel references to pixel i (px): the reference's
 * pixel, and in *err its largest channel difference. */
static inline const float *scene_ref_nearest(const double px[4], const float *refs, size_t n,
                                             size_t i, double *err)
{
    const float *best = refs + i * 4;
    int r, k;
    *err = INFINITY;
    for (r = 0; r < SCENE_REFS; r++) {
        const float *q = refs + ((size_t)r * n + i) * 4;
        double e = 0.0;
        for (k = 0; k < 4; k++)
            e = fmax(e, fabs(px[k] - q[k]));
        if (e < *err) {
            *err = e;
            best = q;
        }
    }
    return best;
}

/* 1 when each channel of px is within tol of the range that the
 * references of pixel i span: the value of a ray moved by less than
 * SCENE_REF_SHIFT where the image changes fast, but continuously, with the
 * position (a row of columns crossed at grazing incidence; float32 places
 * a ray to about 1e-7 W pixels). */
static inline int scene_ref_between(const double px[4], const float *refs, size_t n, size_t i,
                                    double tol)
{
    int r, k;
    for (k = 0; k < 4; k++) {
        double lo = INFINITY, hi = -INFINITY;
        for (r = 0; r < SCENE_REFS; r++) {
            double v = refs[((size_t)r * n + i) * 4 + k];
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
        if (!(px[k] >= lo - tol && px[k] <= hi + tol))
            return 0;
    }
    return 1;
}

/* 1 when the references of pixel i differ by more than tol (a tie). */
static inline int scene_ref_tie(const float *refs, size_t n, size_t i, double tol)
{
    int r, k;
    for (r = 1; r < SCENE_REFS; r++)
        for (k = 0; k < 4; k++)
            if (fabs(refs[((size_t)r * n + i) * 4 + k] - refs[i * 4 + k]) > tol)
                return 1;
    return 0;
}

#endif
