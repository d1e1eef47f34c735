/* raycast.c — the CPU raycaster: pixel-centre rays of the generating
 * camera, trilinear sampling, the 1D RGBA transfer function evaluated
 * exactly and pre-integrated over each step (preint.h), front-to-back
 * compositing with early ray termination,
 * empty-space skipping over min/max blocks, optional gradient shading
 * (shade.c), and the segmenter fed in the same pass. Multi-threaded over bands of rows; every pixel is computed by
 * the same code whatever the thread, so the result does not depend on the
 * threads. */
#include "internal.h"
#include "preint.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define BAND 4         /* image rows per work unit of the threads */
#define MAX_THREADS 256

/* A band's lists, in pixel order, in a buffer of the pool while the band is
 * traced. Bands are whole rows, so the image's lists are the bands' lists
 * one after the other: each finished band is appended to the output as soon
 * as every band before it is, and its buffer goes back to the pool. The
 * buffers stay few and warm, and the output is the only fresh memory the
 * supersegments touch (first touch of fresh pages is what costs most when
 * the segmenter itself is cheap; measured in a VM: 4.5 ms per MiB). */
typedef struct band_out {
    vdi_segment *buf;
    size_t cap;
    uint64_t nseg, samples, nonempty;
    int done;
} band_out;

typedef struct pooled {
    vdi_segment *buf;
    size_t cap;
} pooled;

typedef struct rc {
    const vdi_volume *vol;
    const vdi_header *cam;
    double inv[16];         /* inverse(proj view) */
    uint32_t W, H;
    double bmin[3];
    /* a brick (spec §15): the whole volume's size, the brick volume's place
     * in it, and the box of samples it owns; without one, the volume's own */
    const vdi_brick *brick;
    uint32_t gdim[3], off[3];
    /* transfer function, exact, per step (preint.h) */
    vdi__preint pre;
    int point_sampling;     /* VDI_SAMPLING_POINT */
    /* empty-space skipping */
    int32_t *zone;          /* per block: vdi__preint_zone of its values, -1: visible */
    uint32_t nb[3];
    int bshift;
    int skip;
    /* sampling */
    double step;            /* world units */
    float ert;
    int shade;              /* gradient shading (shade.c) */
    vdi__shader shader;
    vdi_shade_options shade_opt;
    int want_vdi, want_image;
    vdi_segmenter_options seg;
    uint32_t stride;        /* 1: every pixel; 4: the budget-search subset */
    vdi__recording *recs;   /* the budget search's rays, per band (record.c) */
    int replay;             /* 1: segment recs instead of raycasting */
    float *rgba;
    uint32_t *counts;       /* W*H list lengths */
    band_out *bands;
    /* the placed lists, in pixel order (under lock) */
    vdi_segment *out;
    uint64_t nout, outcap;
    pooled *pool;
    size_t npool, poolcap;
    /* work queue */
    pthread_mutex_t lock;
    uint32_t next_band, done_bands, nbands, next_place;
    vdi_enc_result status;
    vdi_progress_fn progress;
    void *progress_user;
} rc;

/* The pixel-centre ray through inv = inverse(proj view) (vdi_pixel_ray),
 * with the cosine between it and the view axis that turns step lengths
 * into planar depths (1 for ortho). */
static int pixel_ray(const vdi_header *cam, const double inv[16], uint32_t x,
                     uint32_t y, double origin[3], double dir[3], double *cos_theta)
{
    double len, fwd[3];
    if (!vdi_pixel_ray(inv, cam->width, cam->height, x, y, origin, dir, &len))
        return 0;
    /* The view axis in world space is minus the third row of the view. */
    fwd[0] = -cam->view[2];
    fwd[1] = -cam->view[6];
    fwd[2] = -cam->view[10];
    *cos_theta = cam->projection == VDI_ORTHOGRAPHIC
                     ? 1.0
                     : dir[0] * fwd[0] + dir[1] * fwd[1] + dir[2] * fwd[2];
    return 1;
}

/* Min/max blocks: a block of 2^bshift cells is empty when the range of the
 * values of its voxels, with a one-voxel apron (so that rounding of a
 * sample position never leaves the block's data) and 2^-20 of the range's
 * magnitude each side (float rounding of the interpolation), lies in one
 * interval of zero opacity of the transfer function: its zone
 * (vdi__preint_zone). A step whose two ends lie in blocks of one zone has
 * zero opacity: the values between theirs lie in that interval too. */
static vdi_enc_result build_blocks(rc *c, uint32_t block)
{
    const vdi_volume *v = c->vol;
    uint32_t B, bx, by, bz, cells[3];
    int i;
    size_t nblocks;
    c->bshift = 0;
    while ((1u << c->bshift) < block && c->bshift < 10)
        c->bshift++;
    B = 1u << c->bshift;
    for (i = 0; i < 3; i++) {
        cells[i] = v->dim[i] - 1;
        c->nb[i] = (cells[i] + B - 1) / B;
    }
    nblocks = (size_t)c->nb[0] * c->nb[1] * c->nb[2];
    c->zone = (int32_t *)malloc(nblocks * sizeof *c->zone);
    if (!c->zone)
        return VDI_ENC_ERR_NOMEM;
    for (bz = 0; bz < c->nb[2]; bz++)
        for (by = 0; by < c->nb[1]; by++)
            for (bx = 0; bx < c->nb[0]; bx++) {
                uint32_t lo[3], hi[3], b3[3] = { bx, by, bz }, x, y, z;
                float mn = INFINITY, mx = -INFINITY;
                double margin;
                for (i = 0; i < 3; i++) {
                    lo[i] = b3[i] * B > 0 ? b3[i] * B - 1 : 0;
                    hi[i] = b3[i] * B + B + 1;
                    if (hi[i] > v->dim[i] - 1)
                        hi[i] = v->dim[i] - 1;
                }
                for (z = lo[2]; z <= hi[2]; z++)
                    for (y = lo[1]; y <= hi[1]; y++) {
                        const float *row = v->data + ((size_t)z * v->dim[1] + y) * v->dim[0];
                        for (x = lo[0]; x <= hi[0]; x++) {
                            if (row[x] < mn) mn = row[x];
                            if (row[x] > mx) mx = row[x];
                        }
                    }
                margin = (fabs((double)mn) + fabs((double)mx)) * 0x1p-20;
                c->zone[((size_t)bz * c->nb[1] + by) * c->nb[0] + bx] =
                    vdi__preint_zone(&c->pre, mn - margin, mx + margin);
            }
    return VDI_ENC_OK;
}

/* Ray parameter interval inside the box [lo, hi] (voxel coordinates). */
static int slab(const double o[3], const double d[3], const double lo[3],
                const double hi[3], double *t0, double *t1)
{
    double a = -INFINITY, b = INFINITY;
    int i;
    for (i = 0; i < 3; i++) {
        if (d[i] == 0.0) {
            if (o[i] < lo[i] || o[i] > hi[i])
                return 0;
            continue;
        }
        {
            double u = (lo[i] - o[i]) / d[i], w = (hi[i] - o[i]) / d[i];
            if (u > w) { double t = u; u = w; w = t; }
            if (u > a) a = u;
            if (w < b) b = w;
        }
    }
    *t0 = a;
    *t1 = b;
    return a <= b;
}

/* Non-empty steps of one ray (step index, colour and opacity), kept while
 * the ray is marched and fed to the segmenter afterwards: the marching loop
 * then makes no calls, which keeps its state in registers. */
typedef vdi__hit hit;

typedef struct hitbuf {
    hit *h;
    size_t cap;
} hitbuf;

/* Trilinear interpolation at voxel coordinates p of vol's own grid,
 * clamped to the grid (a step's back end may lie up to a step outside). */
static inline float trilinear(const vdi_volume *v, double px, double py, double pz)
{
    const size_t sy = v->dim[0], sz = (size_t)v->dim[0] * v->dim[1];
    int ix = (int)px, iy = (int)py, iz = (int)pz;
    float fx, fy, fz;
    const float *p;
    if (ix > (int)v->dim[0] - 2) ix = (int)v->dim[0] - 2;
    if (iy > (int)v->dim[1] - 2) iy = (int)v->dim[1] - 2;
    if (iz > (int)v->dim[2] - 2) iz = (int)v->dim[2] - 2;
    if (ix < 0) ix = 0;
    if (iy < 0) iy = 0;
    if (iz < 0) iz = 0;
    fx = (float)(px - ix);
    fy = (float)(py - iy);
    fz = (float)(pz - iz);
    fx = fx < 0.0f ? 0.0f : fx > 1.0f ? 1.0f : fx;
    fy = fy < 0.0f ? 0.0f : fy > 1.0f ? 1.0f : fy;
    fz = fz < 0.0f ? 0.0f : fz > 1.0f ? 1.0f : fz;
    p = v->data + (size_t)iz * sz + (size_t)iy * sy + (size_t)ix;
    {
        float c00 = p[0] + fx * (p[1] - p[0]);
        float c10 = p[sy] + fx * (p[sy + 1] - p[sy]);
        float c01 = p[sz] + fx * (p[sz + 1] - p[sz]);
        float c11 = p[sz + sy] + fx * (p[sz + sy + 1] - p[sz + sy]);
        float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
        return c0 + fz * (c1 - c0);
    }
}

/* The block of voxel index (x, y, z) of vol's own grid, clamped to it. */
static inline size_t block_of(const rc *c, int x, int y, int z)
{
    const uint32_t *dim = c->vol->dim;
    if (x > (int)dim[0] - 2) x = (int)dim[0] - 2;
    if (y > (int)dim[1] - 2) y = (int)dim[1] - 2;
    if (z > (int)dim[2] - 2) z = (int)dim[2] - 2;
    if (x < 0) x = 0;
    if (y < 0) y = 0;
    if (z < 0) z = 0;
    return (((size_t)(z >> c->bshift) * c->nb[1]) + (size_t)(y >> c->bshift)) * c->nb[0] +
           (size_t)(x >> c->bshift);
}

/* A ray in the whole volume's voxel coordinates, and the offset of the part
 * held (a brick); value_at: the trilinear value at t. */
typedef struct raypos {
    double o[3], d[3], off[3];   /* the whole volume's voxels; the held part's offset */
} raypos;

static float value_at(const rc *c, const raypos *r, double t)
{
    return trilinear(c->vol, r->o[0] + t * r->d[0] - r->off[0],
                     r->o[1] + t * r->d[1] - r->off[1], r->o[2] + t * r->d[2] - r->off[2]);
}

/* The midpoint rule at value val (data units) in e: its piece. */
static uint32_t mid_at(const rc *c, float val, float e[4])
{
    uint32_t i;
    vdi__preint_mid_fast(&c->pre, val, &i, e);
    return i;
}

/* Step k at a TF boundary (raycast's sampling rule, trace): pre-integrated
 * (preint.h) from t - step/2 (the TF there in *half when have_lo, else
 * evaluated) through t (value vm) to t + step/2 (the TF there left in
 * *half), the two halves composited front to back into the step's one
 * colour and opacity in e. */
#if defined(__GNUC__)
__attribute__((noinline))   /* rare: out of the marching loop's registers */
#endif
static void straddle(const rc *c, const raypos *r, double t, int have_lo, float vm,
                     vdi__tfpt *half, float e[4])
{
    double C[3] = { 0.0, 0.0, 0.0 }, T = 1.0, h = 0.5 * c->step;
    vdi__tfpt p[3];
    int i, j;
    if (have_lo)
        p[0] = *half;
    else
        vdi__preint_point(&c->pre, value_at(c, r, t - h), &p[0]);
    vdi__preint_point(&c->pre, vm, &p[1]);
    vdi__preint_point(&c->pre, value_at(c, r, t + h), &p[2]);
    *half = p[2];
    for (j = 0; j < 2; j++) {
        float s[4];
        vdi__preint_segment(&c->pre, &p[j], &p[j + 1], 0.5 * c->pre.step_vox, s);
        for (i = 0; i < 3; i++)
            C[i] += T * s[3] * s[i];
        T *= 1.0 - s[3];
    }
    e[3] = (float)(1.0 - T);
    for (i = 0; i < 3; i++) {
        double x = T < 1.0 ? C[i] / (1.0 - T) : 0.0;
        e[i] = (float)(x < 1.0 ? x : 1.0);   /* rounding */
    }
}

/* One pixel: composites the image and, with sg, feeds the segmenter.
 * Step k spans t_k - step/2 .. t_k + step/2 (t_k = k step; the segmenter
 * is fed that span): the midpoint rule, or pre-integration where the step
 * straddles the TF's pieces (straddle; vdi_encoder.h, "Sampling"), or with
 * point sampling the midpoint rule always. Adds the steps taken to
 * *samples; 0 if the hit buffer cannot grow. */
static int trace(const rc *c, uint32_t x, uint32_t y, vdi_segmenter *sg, hitbuf *hb,
                 float out[4], uint64_t *samples_out)
{
    const vdi_volume *v = c->vol;
    const vdi_brick *br = c->brick;
    const uint32_t nx = c->gdim[0], ny = c->gdim[1], nz = c->gdim[2];
    double o[3], d[3], cth, ov[3], dv[3], lo[3] = { 0, 0, 0 }, hi[3], t0, t1;
    double dnear, sc, offv[3];
    float C0 = 0.0f, C1 = 0.0f, C2 = 0.0f, A = 0.0f;
    int64_t k, kend;
    uint64_t samples = 0;
    size_t nh = 0;
    hit *hits = NULL;
    raypos r;
    int i, have_front = 0, forced = 0;
    int32_t zone;
    uint32_t ip = 0, iff = 0;
    int64_t khalf = INT64_MIN;   /* the step whose t - step/2 has the TF in half */
    vdi__tfpt half;
    float vf = 0.0f, ef[4] = { 0.0f, 0.0f, 0.0f, 0.0f };   /* the TF at t */

    out[0] = out[1] = out[2] = out[3] = 0.0f;
    if (sg)
        vdi_segmenter_begin(sg);
    if (!pixel_ray(c->cam, c->inv, x, y, o, d, &cth))
        return 1;
    /* Planar depth along the ray: d(t) = dnear + t cos(theta). */
    dnear = -(c->cam->view[2] * o[0] + c->cam->view[6] * o[1] +
              c->cam->view[10] * o[2] + c->cam->view[14]);
    for (i = 0; i < 3; i++) {
        ov[i] = (o[i] - c->bmin[i]) / v->spacing[i];
        dv[i] = d[i] / v->spacing[i];
        hi[i] = (double)(c->gdim[i] - 1);
        offv[i] = (double)c->off[i];
        r.o[i] = ov[i];
        r.d[i] = dv[i];
        r.off[i] = offv[i];
    }
    if (!slab(ov, dv, lo, hi, &t0, &t1) || t1 < 0.0)
        return 1;
    k = t0 > 0.0 ? (int64_t)ceil(t0 / c->step) : 0;
    kend = (int64_t)floor(t1 / c->step);
    if (br) {
        /* Only the brick's stretch of the ray, one step of margin each side;
         * the test per sample below decides exactly. */
        double blo[3], bhi[3], u0, u1;
        for (i = 0; i < 3; i++) {
            blo[i] = br->lo[i] > 0 ? (double)br->lo[i] : lo[i];
            bhi[i] = br->hi[i] < c->gdim[i] ? (double)br->hi[i] : hi[i];
        }
        if (!slab(ov, dv, blo, bhi, &u0, &u1))
            return 1;
        if ((int64_t)ceil(u0 / c->step) - 1 > k)
            k = (int64_t)ceil(u0 / c->step) - 1;
        if ((int64_t)floor(u1 / c->step) + 1 < kend)
            kend = (int64_t)floor(u1 / c->step) + 1;
    }
    sc = c->step * cth;
    if (sg && kend >= k) {
        size_t need = (size_t)(kend - k + 1);
        if (need > hb->cap) {
            hit *nb = (hit *)realloc(hb->h, need * sizeof *nb);
            if (!nb)
                return 0;
            hb->h = nb;
            hb->cap = need;
        }
        hits = hb->h;
    }
    for (; k <= kend; k++) {
        double t = (double)k * c->step;
        double px = ov[0] + t * dv[0], py = ov[1] + t * dv[1], pz = ov[2] + t * dv[2];
        double tn, pn[3];
        float e[4], a, vn;
        int cx, cy, cz;
        if (br) {
            /* The step is the brick's when its middle p has lo <= p < hi on
             * every axis, a face of the volume standing for -inf or +inf:
             * disjoint bricks that cover the volume take each step exactly
             * once. */
            if ((br->lo[0] > 0 && !(px >= br->lo[0])) || (br->hi[0] < nx && !(px < br->hi[0])) ||
                (br->lo[1] > 0 && !(py >= br->lo[1])) || (br->hi[1] < ny && !(py < br->hi[1])) ||
                (br->lo[2] > 0 && !(pz >= br->lo[2])) || (br->hi[2] < nz && !(pz < br->hi[2]))) {
                have_front = 0;
                continue;
            }
        }
        /* The sample this step reads: its middle with point sampling, else
         * the next step's middle (the neighbour the rule looks at); its
         * cell, clamped as in trilinear, also names the block tested. */
        tn = c->point_sampling ? t : t + c->step;
        pn[0] = ov[0] + tn * dv[0] - offv[0];
        pn[1] = ov[1] + tn * dv[1] - offv[1];
        pn[2] = ov[2] + tn * dv[2] - offv[2];
        cx = (int)pn[0]; cy = (int)pn[1]; cz = (int)pn[2];
        if (cx > (int)v->dim[0] - 2) cx = (int)v->dim[0] - 2;
        if (cy > (int)v->dim[1] - 2) cy = (int)v->dim[1] - 2;
        if (cz > (int)v->dim[2] - 2) cz = (int)v->dim[2] - 2;
        if (cx < 0) cx = 0;
        if (cy < 0) cy = 0;
        if (cz < 0) cz = 0;
        if (c->skip && !forced &&
            c->zone[(((size_t)(cz >> c->bshift) * c->nb[1]) + (size_t)(cy >> c->bshift)) *
                    c->nb[0] + (size_t)(cx >> c->bshift)] >= 0) {
            /* The step stands for t - step/2 .. t + step/2 (its footprint);
             * the sample it reads lies in an empty block. When the footprint starts
             * in an empty block: the steps whose footprints lie in
             * it have zero opacity, exactly as if they had been taken; so
             * has the last step that starts in it when it ends in a block
             * of the same zone. Jump past them; a last step that leaves the
             * zone is taken. */
            double s0 = t - 0.5 * c->step, blo[3], bhi[3], u0, u1;
            int b3[3];
            for (i = 0; i < 3; i++) {
                b3[i] = (int)(ov[i] + s0 * dv[i]) - (int)c->off[i];
                if (b3[i] > (int)v->dim[i] - 2) b3[i] = (int)v->dim[i] - 2;
                if (b3[i] < 0) b3[i] = 0;
            }
            zone = c->zone[block_of(c, b3[0], b3[1], b3[2])];
            for (i = 0; i < 3; i++)
                b3[i] >>= c->bshift;
            for (i = 0; i < 3 && zone >= 0; i++) {
                blo[i] = (double)((uint32_t)b3[i] << c->bshift);
                bhi[i] = blo[i] + (double)(1u << c->bshift);
                if (bhi[i] > (double)(v->dim[i] - 1))
                    bhi[i] = (double)(v->dim[i] - 1);
                blo[i] += c->off[i];   /* back to the whole volume's voxels */
                bhi[i] += c->off[i];
            }
            if (zone >= 0 && slab(ov, dv, blo, bhi, &u0, &u1)) {
                /* the last whose footprint starts in it, and where it ends */
                int64_t kl = (int64_t)floor(u1 / c->step + 0.5);
                double tb = ((double)kl + 0.5) * c->step;
                int jx = (int)(ov[0] + tb * dv[0]) - (int)c->off[0];
                int jy = (int)(ov[1] + tb * dv[1]) - (int)c->off[1];
                int jz = (int)(ov[2] + tb * dv[2]) - (int)c->off[2];
                if (kl >= k && c->zone[block_of(c, jx, jy, jz)] == zone) {
                    k = kl;   /* the loop adds 1 */
                    have_front = 0;
                    continue;
                }
                if (kl - 1 > k) {
                    k = kl - 1;
                    have_front = 0;
                    forced = 1;
                    continue;
                }
            }
        }
        forced = 0;
        samples++;
        {
            /* trilinear at pn, in its cell */
            const size_t sy = v->dim[0], sz = (size_t)v->dim[0] * v->dim[1];
            float fx = (float)(pn[0] - cx), fy = (float)(pn[1] - cy), fz = (float)(pn[2] - cz);
            const float *p = v->data + (size_t)cz * sz + (size_t)cy * sy + (size_t)cx;
            fx = fx < 0.0f ? 0.0f : fx > 1.0f ? 1.0f : fx;
            fy = fy < 0.0f ? 0.0f : fy > 1.0f ? 1.0f : fy;
            fz = fz < 0.0f ? 0.0f : fz > 1.0f ? 1.0f : fz;
            {
                float c00 = p[0] + fx * (p[1] - p[0]);
                float c10 = p[sy] + fx * (p[sy + 1] - p[sy]);
                float c01 = p[sz] + fx * (p[sz + 1] - p[sz]);
                float c11 = p[sz + sy] + fx * (p[sz + sy + 1] - p[sz + sy]);
                float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
                vn = c0 + fz * (c1 - c0);
            }
        }
        if (c->point_sampling) {
            double xm = ((double)vn - c->pre.norm_lo) * c->pre.norm_scale;
            uint32_t pm = vdi__preint_piece(&c->pre, &xm);
            vdi__preint_mid(&c->pre, xm, pm, e);   /* exact: the study's reference */
        } else {
            /* The sampling rule (vdi_encoder.h, "Sampling"): a step whose
             * neighbours' values lie in its own piece or the next ones
             * takes the midpoint rule at t; one whose neighbours lie
             * beyond (the data jumps over a piece of the TF, which the
             * midpoint can miss) is pre-integrated over its footprint. */
            float vb = vn, eb[4];
            uint32_t ib;
            if (vb == vf && have_front) {
                ib = iff;   /* a uniform stretch */
                eb[0] = ef[0]; eb[1] = ef[1]; eb[2] = ef[2]; eb[3] = ef[3];
            } else {
                vdi__preint_mid_fast(&c->pre, vb, &ib, eb);
            }
            if (!have_front) {
                float ep[4];
                ip = mid_at(c, value_at(c, &r, t - c->step), ep);
                vf = value_at(c, &r, t);
                iff = mid_at(c, vf, ef);
            }
            if (ip - iff + 1u <= 2u && ib - iff + 1u <= 2u) {   /* |i - iff| <= 1 */
                e[0] = ef[0]; e[1] = ef[1]; e[2] = ef[2]; e[3] = ef[3];
            } else {
                /* t - step/2 is the last straddling step's t + step/2 */
                float s[4];
                straddle(c, &r, t, khalf == k, vf, &half, s);
                e[0] = s[0]; e[1] = s[1]; e[2] = s[2]; e[3] = s[3];
                khalf = k + 1;
            }
            ip = iff;
            iff = ib;
            ef[0] = eb[0]; ef[1] = eb[1]; ef[2] = eb[2]; ef[3] = eb[3];
            vf = vb;
            have_front = 1;
        }
        a = e[3];
        if (a == 0.0f)
            continue;
        if (c->shade) {
            /* Shading changes the colour only (a stays the step's), lit at
             * the step's sample, its middle and the point a brick owns
             * (lo <= p < hi: the ghost layer of VDI__SHADE_GHOST_HI covers
             * its gradient). The shader works in whole-volume voxels, where
             * ov and dv are, so a brick computes the single-process point
             * bit for bit. */
            double q[3];
            float s[4];
            q[0] = px;
            q[1] = py;
            q[2] = pz;
            s[0] = e[0]; s[1] = e[1]; s[2] = e[2]; s[3] = e[3];
            vdi__shade(&c->shader, q, d, s, s);
            e[0] = s[0]; e[1] = s[1]; e[2] = s[2]; e[3] = s[3];
        }
        {
            float w = (1.0f - A) * a;   /* front to back, premultiplied */
            C0 += w * e[0];
            C1 += w * e[1];
            C2 += w * e[2];
            A += w;
        }
        if (hits) {
            hits[nh].k = k;
            hits[nh].c[0] = e[0];
            hits[nh].c[1] = e[1];
            hits[nh].c[2] = e[2];
            hits[nh].c[3] = e[3];
            nh++;
        }
        if (A >= c->ert)
            break;   /* early ray termination, for the image and the VDI */
    }
    out[0] = C0;
    out[1] = C1;
    out[2] = C2;
    out[3] = A;
    *samples_out += samples;
    if (sg && nh)
        vdi__segmenter_feed_hits(sg, hits, nh, dnear - 0.5 * sc, sc, c->step);
    return 1;
}

/* Room for n more supersegments at the end of the band's buffer. */
static int band_reserve(band_out *b, uint32_t n)
{
    if (b->nseg + n > b->cap) {
        size_t ncap = b->cap ? 2 * b->cap : 4096;
        vdi_segment *nb;
        while (ncap < b->nseg + n)
            ncap *= 2;
        if (ncap > SIZE_MAX / sizeof *nb)
            return 0;
        nb = (vdi_segment *)realloc(b->buf, ncap * sizeof *nb);
        if (!nb)
            return 0;
        b->buf = nb;
        b->cap = ncap;
    }
    return 1;
}

/* Under lock: appends every finished band that now follows the placed
 * ones to the output, and recycles its buffer. */
static void place_bands(rc *c)
{
    while (c->next_place < c->nbands && c->bands[c->next_place].done) {
        band_out *p = &c->bands[c->next_place];
        if (c->stride == 1 && p->nseg) {
            if (c->nout + p->nseg > c->outcap) {
                uint64_t ncap = c->outcap ? 2 * c->outcap : 65536;
                vdi_segment *no;
                while (ncap < c->nout + p->nseg)
                    ncap *= 2;
                no = ncap <= SIZE_MAX / sizeof *no
                         ? (vdi_segment *)realloc(c->out, (size_t)ncap * sizeof *no)
                         : NULL;
                if (!no) {
                    c->status = VDI_ENC_ERR_NOMEM;
                    return;
                }
                c->out = no;
                c->outcap = ncap;
            }
            memcpy(c->out + c->nout, p->buf, (size_t)p->nseg * sizeof *p->buf);
            c->nout += p->nseg;
        }
        if (p->buf && c->npool == c->poolcap) {
            size_t ncap = c->poolcap ? 2 * c->poolcap : 16;
            pooled *np = (pooled *)realloc(c->pool, ncap * sizeof *np);
            if (np) {
                c->pool = np;
                c->poolcap = ncap;
            }
        }
        if (p->buf && c->npool < c->poolcap) {
            c->pool[c->npool].buf = p->buf;
            c->pool[c->npool].cap = p->cap;
            c->npool++;
        } else {
            free(p->buf);
        }
        p->buf = NULL;
        p->cap = 0;
        c->next_place++;
    }
}

static void *worker(void *arg)
{
    rc *c = (rc *)arg;
    vdi_segmenter *sg = NULL;
    vdi_enc_result st = VDI_ENC_OK;
    hitbuf hb = { NULL, 0 };
    if (c->want_vdi && vdi_segmenter_create(&c->seg, &sg) != VDI_ENC_OK)
        st = VDI_ENC_ERR_NOMEM;
    for (;;) {
        uint32_t bi, x, y, y1;
        band_out *b;
        pthread_mutex_lock(&c->lock);
        if (st != VDI_ENC_OK && c->status == VDI_ENC_OK)
            c->status = st;
        bi = c->status == VDI_ENC_OK ? c->next_band++ : c->nbands;
        if (bi < c->nbands && c->npool > 0) {
            c->npool--;
            c->bands[bi].buf = c->pool[c->npool].buf;
            c->bands[bi].cap = c->pool[c->npool].cap;
        }
        pthread_mutex_unlock(&c->lock);
        if (bi >= c->nbands)
            break;
        b = &c->bands[bi];
        y1 = (bi + 1) * BAND < c->H ? (bi + 1) * BAND : c->H;
        if (c->recs && sg) {
            /* The budget's bisection (choose_gamma): the first pass records
             * the band's rays, the later ones replay them. */
            if (c->replay)
                st = vdi__recording_replay(&c->recs[bi], sg, &b->nseg, &b->nonempty);
            else
                vdi__segmenter_record(sg, &c->recs[bi]);
        }
        for (y = bi * BAND; y < y1 && st == VDI_ENC_OK && !c->replay; y++)
            for (x = 0; x < c->W; x++) {
                float px[4];
                if (c->stride > 1 && (x % c->stride != c->stride / 2 ||
                                      y % c->stride != c->stride / 2))
                    continue;
                if (!trace(c, x, y, sg, &hb, px, &b->samples)) {
                    st = VDI_ENC_ERR_NOMEM;
                    break;
                }
                if (c->rgba)
                    memcpy(c->rgba + ((size_t)y * c->W + x) * 4, px, sizeof px);
                if (sg) {
                    uint32_t n;
                    st = vdi__segmenter_finish(sg, &n);
                    if (st != VDI_ENC_OK)
                        break;
                    if (n) {
                        if (!band_reserve(b, n)) {
                            st = VDI_ENC_ERR_NOMEM;
                            break;
                        }
                        vdi__segmenter_emit(sg, b->buf + b->nseg);
                        b->nseg += n;
                    }
                    c->counts[(size_t)y * c->W + x] = n;
                    b->nonempty += n > 0;
                }
            }
        if (c->recs && sg) {
            vdi__segmenter_record(sg, NULL);
            if (c->recs[bi].failed && st == VDI_ENC_OK)
                st = VDI_ENC_ERR_NOMEM;
        }
        pthread_mutex_lock(&c->lock);
        b->done = st == VDI_ENC_OK;
        if (st != VDI_ENC_OK && c->status == VDI_ENC_OK)
            c->status = st;
        if (c->status == VDI_ENC_OK)
            place_bands(c);
        c->done_bands++;
        if (c->progress && st == VDI_ENC_OK)
            c->progress(c->progress_user, (double)c->done_bands / c->nbands);
        pthread_mutex_unlock(&c->lock);
    }
    pthread_mutex_lock(&c->lock);
    if (st != VDI_ENC_OK && c->status == VDI_ENC_OK)
        c->status = st;
    pthread_mutex_unlock(&c->lock);
    vdi_segmenter_destroy(sg);
    free(hb.h);
    return NULL;
}

static void free_pass(rc *c)
{
    size_t i;
    if (c->bands)
        for (i = 0; i < c->nbands; i++)
            free(c->bands[i].buf);
    free(c->bands);
    c->bands = NULL;
    for (i = 0; i < c->npool; i++)
        free(c->pool[i].buf);
    free(c->pool);
    c->pool = NULL;
    c->npool = c->poolcap = 0;
    free(c->out);
    c->out = NULL;
    c->nout = c->outcap = 0;
}

/* Runs one pass over all bands with `threads` threads (the caller's thread
 * is one of them; if no other can start, it does all the work). */
static vdi_enc_result run_pass(rc *c, int threads)
{
    pthread_t *th = NULL;
    int i, started = 0;
    c->nbands = (c->H + BAND - 1) / BAND;
    c->next_band = c->done_bands = c->next_place = 0;
    c->status = VDI_ENC_OK;
    c->bands = (band_out *)calloc(c->nbands, sizeof *c->bands);
    if (!c->bands)
        return VDI_ENC_ERR_NOMEM;
    if (threads > 1) {
        th = (pthread_t *)malloc((size_t)(threads - 1) * sizeof *th);
        if (!th)
            return VDI_ENC_ERR_NOMEM;
        for (i = 0; i < threads - 1; i++) {
            if (pthread_create(&th[i], NULL, worker, c) != 0)
                break;
            started++;
        }
    }
    worker(c);
    for (i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    free(th);
    return c->status;
}

/* Mean list length over non-empty lists of the last pass. */
static double pass_mean(const rc *c)
{
    uint64_t n = 0, ne = 0;
    uint32_t i;
    for (i = 0; i < c->nbands; i++) {
        n += c->bands[i].nseg;
        ne += c->bands[i].nonempty;
    }
    return ne ? (double)n / (double)ne : 0.0;
}

/* Budget, global: the smallest gamma (to 2^-12) whose mean list length on
 * the 1/16 subset of rays is at most the budget. The subset is raycast once
 * (at gamma 0), and each bisection step re-segments its recorded samples
 * (record.c): the same lists as raycasting it again, for a 16th of the
 * segmenter's work of a full pass instead of 13 16ths of a whole pass. */
static vdi_enc_result choose_gamma(rc *c, int threads, double budget, double *gamma)
{
    double lo = 0.0, hi = 1.0 + 1e-6, m;
    vdi_enc_result r;
    int it;
    uint32_t i, nbands = (c->H + BAND - 1) / BAND;
    float *rgba = c->rgba;
    vdi_progress_fn pf = c->progress;
    c->recs = (vdi__recording *)calloc(nbands, sizeof *c->recs);
    if (!c->recs)
        return VDI_ENC_ERR_NOMEM;
    c->rgba = NULL;
    c->progress = NULL;
    c->stride = 4;
    c->seg.gamma = 0.0;
    r = run_pass(c, threads);
    m = pass_mean(c);
    free_pass(c);
    c->replay = 1;
    if (r == VDI_ENC_OK && m > budget) {
        for (it = 0; it < 12 && r == VDI_ENC_OK; it++) {
            double mid = 0.5 * (lo + hi);
            c->seg.gamma = mid;
            r = run_pass(c, threads);
            m = pass_mean(c);
            free_pass(c);
            if (m <= budget)
                hi = mid;
            else
                lo = mid;
        }
        *gamma = hi;
    } else {
        *gamma = 0.0;
    }
    for (i = 0; i < nbands; i++)
        vdi__recording_free(&c->recs[i]);
    free(c->recs);
    c->recs = NULL;
    c->replay = 0;
    c->stride = 1;
    c->rgba = rgba;
    c->progress = pf;
    return r;
}

/* The work a raycast may take, bounded before any ray is cast (#16): a
 * ray is clipped to the grid box, so it takes at most diagonal / step + 2
 * samples; every ray parameter t is at most the distance from a near-plane
 * corner to the box's centre plus half the diagonal, and t / step must fit
 * an int64 (the sample index). */
static vdi_enc_result work_bound(const vdi_volume *vol, const vdi_header *cam,
                                 const double inv[16], const vdi_raycast_options *o,
                                 vdi_enc_error *err)
{
    double voxel = vol->spacing[0], step, diag = 0.0, per_ray, total, tmax = 0.0;
    double bmin[3], bmax[3], mid[3];
    uint32_t corner;
    int i;
    for (i = 1; i < 3; i++)
        if (vol->spacing[i] < voxel)
            voxel = vol->spacing[i];
    step = o->step * voxel;
    vdi_volume_bounds(vol, bmin, bmax);
    for (i = 0; i < 3; i++) {
        diag += (bmax[i] - bmin[i]) * (bmax[i] - bmin[i]);
        mid[i] = 0.5 * (bmin[i] + bmax[i]);
    }
    diag = sqrt(diag);
    per_ray = diag / step + 2.0;
    if (!(per_ray <= (double)o->max_samples_per_ray))
        return vdi__enc_fail(err, VDI_ENC_ERR_LIMIT,
                             "raycast: a ray may take %.3g samples (the grid's diagonal %.3g "
                             "over the step %.3g = %g x the smallest spacing %.3g), over the "
                             "limit of %llu per ray", per_ray, diag, step, o->step, voxel,
                             (unsigned long long)o->max_samples_per_ray);
    total = per_ray * (double)cam->width * (double)cam->height;
    if (!(total <= (double)o->max_samples))
        return vdi__enc_fail(err, VDI_ENC_ERR_LIMIT,
                             "raycast: %ux%u rays of up to %.3g samples may take %.3g, over "
                             "the limit of %llu", cam->width, cam->height, per_ray, total,
                             (unsigned long long)o->max_samples);
    for (corner = 0; corner < 4; corner++) {
        double org[3], dir[3], cth, dist = 0.0;
        uint32_t x = (corner & 1) ? cam->width - 1 : 0, y = (corner & 2) ? cam->height - 1 : 0;
        if (!pixel_ray(cam, inv, x, y, org, dir, &cth))
            continue;
        for (i = 0; i < 3; i++)
            dist += (org[i] - mid[i]) * (org[i] - mid[i]);
        if (sqrt(dist) + 0.5 * diag > tmax)
            tmax = sqrt(dist) + 0.5 * diag;
    }
    if (!(tmax / step < 0x1p62))
        return vdi__enc_fail(err, VDI_ENC_ERR_LIMIT,
                             "raycast: the camera is %.3g steps from the volume; sample "
                             "indices would overflow 64 bits", tmax / step);
    return VDI_ENC_OK;
}

static int online_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)(n < 256 ? n : 256) : 1;
}

/* Moves the band lists into one vdi_image, lists in pixel order. */
static vdi_enc_result assemble(rc *c, const vdi_tf *tf, double step_vox,
                               vdi_image **out, uint64_t *nonempty)
{
    vdi_header h = *c->cam;
    vdi_image *img;
    uint64_t total = 0, ne = 0, p, np = (uint64_t)c->W * c->H;
    uint32_t i;
    char buf[128];
    vdi_result fr;

    h.layout = 0;
    if (vdi_image_create(&h, NULL, &img) != VDI_OK)
        return VDI_ENC_ERR_FORMAT;
    for (i = 0; i < c->nbands; i++) {
        total += c->bands[i].nseg;
        ne += c->bands[i].nonempty;
    }
    /* The placed lists become the image's array (the image was made with
     * the default allocator, whose free() releases it). */
    if (total != c->nout) {
        vdi_image_destroy(img);
        return VDI_ENC_ERR_NOMEM;
    }
    if (!c->out && !(c->out = (vdi_segment *)malloc(sizeof *c->out))) {
        vdi_image_destroy(img);
        return VDI_ENC_ERR_NOMEM;
    }
    img->seg = c->out;
    img->count = total;
    c->out = NULL;
    c->nout = c->outcap = 0;
    img->offsets[0] = 0;
    for (p = 0; p < np; p++)
        img->offsets[p + 1] = img->offsets[p] + c->counts[p];
    fr = vdi_image_set_meta(img, "generator", "vdi-encoder " VDI_VERSION_STRING);
    if (fr == VDI_OK)
        fr = vdi_image_set_meta(img, "tf", tf->name);
    if (c->seg.per_ray_budget)
        snprintf(buf, sizeof buf, "per ray, budget %u", (unsigned)c->seg.per_ray_budget);
    else
        snprintf(buf, sizeof buf, "%.9g", c->seg.gamma);
    if (fr == VDI_OK)
        fr = vdi_image_set_meta(img, "gamma", buf);
    snprintf(buf, sizeof buf, "%.9g", step_vox);
    if (fr == VDI_OK)
        fr = vdi_image_set_meta(img, "step", buf);
    if (fr == VDI_OK && c->shade)
        fr = vdi__shade_meta(&c->shade_opt, buf, sizeof buf)
                 ? vdi_image_set_meta(img, "shade", buf) : VDI_ERR_ARG;
    if (fr != VDI_OK) {
        vdi_image_destroy(img);
        return VDI_ENC_ERR_NOMEM;
    }
    *out = img;
    *nonempty = ne;
    return VDI_ENC_OK;
}

vdi_enc_result vdi_raycast(const vdi_volume *vol, const vdi_tf *tf,
                           const vdi_header *cam, const vdi_raycast_options *opt,
                           vdi_raycast_output *out, vdi_enc_error *err)
{
    vdi_raycast_options o;
    rc c;
    double step_vox, voxel, pv[16], inv[16];
    int threads, i;
    uint32_t x;
    vdi_enc_result r;
    vdi_segmenter *probe;
    uint64_t ns = 0;

    if (!vol || !tf || !cam || !out)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "raycast: missing argument");
    memset(out, 0, sizeof *out);
    memset(&o, 0, sizeof o);
    if (opt)
        o = *opt;
    if (o.step == 0.0)
        o.step = 0.5;
    if (o.ert == 0.0)
        o.ert = 0.999;
    if (o.block == 0)
        o.block = 8;
    if (!(o.step > 0.0) || !isfinite(o.step) || !(o.ert > 0.0 && o.ert <= 1.0) ||
        !(o.budget >= 0.0) || !isfinite(o.budget) ||
        (o.sampling != VDI_SAMPLING_PREINTEGRATED && o.sampling != VDI_SAMPLING_POINT) ||
        (o.budget_mode != VDI_BUDGET_GLOBAL && o.budget_mode != VDI_BUDGET_PER_RAY))
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "raycast: bad option (step, ert, budget or sampling)");
    if (cam->width == 0 || cam->height == 0)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "raycast: image size is 0");
    for (i = 0; i < 3; i++)
        if (vol->dim[i] < 2)
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                                 "raycast: the volume needs at least 2 voxels per axis");
    vdi_mat4_mul(cam->proj, cam->view, pv);
    if (!vdi_mat4_invert(pv, inv))
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "raycast: singular camera matrices");
    if (!isfinite(cam->view[14]) || !isfinite(inv[15]))
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "raycast: camera matrices not finite");
    /* The segmenter checks its own options; fail early, not per thread. */
    if (o.want_vdi) {
        if (vdi_segmenter_create(&o.seg, &probe) != VDI_ENC_OK)
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "raycast: bad segmenter options");
        vdi_segmenter_destroy(probe);
    }

    if (o.max_samples_per_ray == 0)
        o.max_samples_per_ray = (uint64_t)1 << 21;
    if (o.max_samples == 0)
        o.max_samples = (uint64_t)1 << 40;
    r = work_bound(vol, cam, inv, &o, err);
    if (r != VDI_ENC_OK)
        return r;

    memset(&c, 0, sizeof c);
    c.vol = vol;
    c.cam = cam;
    memcpy(c.inv, inv, sizeof inv);
    c.W = cam->width;
    c.H = cam->height;
    vdi_volume_bounds(vol, c.bmin, pv);
    memcpy(c.gdim, vol->dim, sizeof c.gdim);
    if (o.brick) {
        vdi_volume whole;
        const vdi_brick *b = o.brick;
        for (i = 0; i < 3; i++)
            if (!(b->lo[i] < b->hi[i] && b->hi[i] <= b->full[i] && b->origin[i] <= b->lo[i] &&
                  (uint64_t)b->origin[i] + vol->dim[i] <= b->full[i] &&
                  (b->hi[i] == b->full[i] || (uint64_t)b->origin[i] + vol->dim[i] > b->hi[i]) &&
                  b->spacing[i] == vol->spacing[i]))
                return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                                     "raycast: the brick does not fit its volume (axis %d)", i);
        memset(&whole, 0, sizeof whole);
        memcpy(whole.dim, b->full, sizeof whole.dim);
        memcpy(whole.spacing, b->spacing, sizeof whole.spacing);
        vdi_volume_bounds(&whole, c.bmin, pv);
        memcpy(c.gdim, b->full, sizeof c.gdim);
        memcpy(c.off, b->origin, sizeof c.off);
        c.brick = b;
    }
    voxel = vol->spacing[0];
    for (i = 1; i < 3; i++)
        if (vol->spacing[i] < voxel)
            voxel = vol->spacing[i];
    step_vox = o.step;
    c.step = o.step * voxel;
    c.ert = (float)o.ert;
    c.want_vdi = o.want_vdi;
    c.skip = !o.no_skip;
    c.seg = o.seg;
    c.stride = 1;
    c.progress = o.progress;
    c.progress_user = o.progress_user;
    if (o.budget > 0.0 && o.budget_mode == VDI_BUDGET_PER_RAY) {
        double b = floor(o.budget + 0.5);
        c.seg.per_ray_budget = b < 1.0 ? 1u : b > 65535.0 ? 65535u : (uint32_t)b;
    }
    c.point_sampling = o.sampling == VDI_SAMPLING_POINT;
    if (o.shade.model != VDI_SHADE_NONE) {
        r = vdi__shader_init(&c.shader, vol, o.brick, cam, &o.shade, err);
        if (r != VDI_ENC_OK)
            return r;
        c.shade = 1;
        c.shade_opt = o.shade;
    }
    if (!vdi__preint_init(&c.pre, tf, vol->vmin, vol->vmax, step_vox))
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "raycast: out of memory");
    r = build_blocks(&c, o.block);
    if (r != VDI_ENC_OK)
        goto done;
    if (pthread_mutex_init(&c.lock, NULL) != 0) {
        r = VDI_ENC_ERR_THREAD;
        goto done;
    }
    threads = o.threads > 0 ? o.threads : online_cores();
    if (threads > MAX_THREADS)
        threads = MAX_THREADS;
    if ((uint32_t)threads > (c.H + BAND - 1) / BAND)
        threads = (int)((c.H + BAND - 1) / BAND);
    if (o.want_vdi) {
        c.counts = (uint32_t *)calloc((size_t)c.W * c.H, sizeof *c.counts);
        if (!c.counts) {
            r = VDI_ENC_ERR_NOMEM;
            goto unlock;
        }
    }

    if (o.want_vdi && o.budget > 0.0 && o.budget_mode == VDI_BUDGET_GLOBAL) {
        r = choose_gamma(&c, threads, o.budget, &c.seg.gamma);
        if (r != VDI_ENC_OK)
            goto unlock;
    }
    if (!o.no_image) {
        c.rgba = (float *)calloc((size_t)c.W * c.H * 4, sizeof(float));
        if (!c.rgba) {
            r = VDI_ENC_ERR_NOMEM;
            goto unlock;
        }
    }
    r = run_pass(&c, threads);
    if (r == VDI_ENC_OK) {
        for (x = 0; x < c.nbands; x++)
            ns += c.bands[x].samples;
        out->samples = ns;
        out->gamma = c.seg.per_ray_budget ? NAN : c.seg.gamma;
        if (o.want_vdi)
            r = assemble(&c, tf, step_vox, &out->vdi, &out->nonempty_lists);
    }
    if (r == VDI_ENC_OK) {
        out->rgba = c.rgba;
        c.rgba = NULL;
    }
unlock:
    pthread_mutex_destroy(&c.lock);
done:
    free_pass(&c);
    free(c.counts);
    free(c.rgba);
    vdi__preint_free(&c.pre);
    free(c.zone);
    if (r != VDI_ENC_OK)
        return vdi__enc_fail(err, r, "raycast: %s", vdi_enc_result_string(r));
    return VDI_ENC_OK;
}

void vdi_raycast_output_free(vdi_raycast_output *out)
{
    if (!out)
        return;
    free(out->rgba);
    vdi_image_destroy(out->vdi);
    memset(out, 0, sizeof *out);
}

/* Eq. 4: the lists composited front to back at the generating view. */
void vdi_enc_composite(const vdi_image *img, float *rgba)
{
    uint64_t p, n = (uint64_t)img->h.width * img->h.height, i;
    for (p = 0; p < n; p++) {
        double C0 = 0.0, C1 = 0.0, C2 = 0.0, A = 0.0;
        for (i = img->offsets[p]; i < img->offsets[p + 1]; i++) {
            const vdi_segment *s = &img->seg[i];
            double w = (1.0 - A) * s->a;
            C0 += w * s->r;
            C1 += w * s->g;
            C2 += w * s->b;
            A += w;
        }
        rgba[p * 4 + 0] = (float)C0;
        rgba[p * 4 + 1] = (float)C1;
        rgba[p * 4 + 2] = (float)C2;
        rgba[p * 4 + 3] = (float)A;
    }
}
