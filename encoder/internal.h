/* internal.h — private helpers of the encoder library (vdi__ prefix). */
#ifndef VDI_ENCODER_INTERNAL_H
#define VDI_ENCODER_INTERNAL_H

#include "vdi_encoder.h"

#include <stdarg.h>
#include <stdio.h>

/* Fills err (if any) with code and a printf-style message; returns code. */
vdi_enc_result vdi__enc_fail(vdi_enc_error *err, vdi_enc_result code,
                             const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Checked 64-bit multiply: 1 on success, 0 on overflow. */
static inline int vdi__enc_mul(uint64_t a, uint64_t b, uint64_t *out)
{
    if (a != 0 && b > UINT64_MAX / a)
        return 0;
    *out = a * b;
    return 1;
}

/* The raycaster's path into the segmenter: a ray's non-empty steps as
 * (step index, non-premultiplied colour and opacity in (0, 1]).
 * Equivalent to pushing each step (with an empty one wherever k jumps),
 * without the per-sample call overhead. Step k spans depths
 * dnear + k sc .. dnear + (k + 1) sc and has length `step`. */
typedef struct vdi__hit {
    int64_t k;
    float c[4];
} vdi__hit;
void vdi__segmenter_feed_hits(vdi_segmenter *s, const vdi__hit *hits, size_t n,
                              double dnear, double sc, double step);

/* Gradient shading (shade.c): a shader made once per raycast from the
 * volume (with brick non-NULL: one brick of it, vdi_volume_load_brick with
 * shade) and vdi_shade_options, then vdi__shade() per non-empty sample at
 * voxel coordinates p of the whole volume on a ray of world direction dir.
 * A brick's gradient is the whole volume's bit for bit: the same
 * arithmetic on the same coordinates, with the faces of the one-sided
 * differences at the whole volume's faces. */
typedef struct vdi__shader {
    const float *data;
    uint32_t dim[3];        /* the whole volume's size */
    uint32_t off[3];        /* whole-volume index of data's voxel (0, 0, 0) */
    size_t sy, sz;          /* data's strides in y and z */
    double inv_spacing[3];
    float light[3];         /* unit, world space, towards the light */
    double min_gradient;    /* |g| at or below it: no normal */
    int specular;           /* Blinn-Phong */
} vdi__shader;
/* The ghost layer shading needs beyond a brick's hi (voxels [hi, hi + 3)):
 * a sample owned by the brick has p < hi, its gradient's far sample p + 1
 * rounds at worst to hi + 1, and the trilinear field there reads voxels
 * hi + 1 and hi + 2. Below lo it needs one voxel, lo - 1. */
#define VDI__SHADE_GHOST_HI 3u
/* ERR_ARG (message in err) for an unknown model, a zero or non-finite
 * light direction, or a brick volume without the ghost layer above. */
vdi_enc_result vdi__shader_init(vdi__shader *sh, const vdi_volume *vol,
                                const vdi_brick *brick, const vdi_header *cam,
                                const vdi_shade_options *o, vdi_enc_error *err);
void vdi__shade(const vdi__shader *sh, const double p[3], const double dir[3],
                const float in[3], float out[3]);
/* The value of the meta key `shade`; 0 if it does not fit. */
int vdi__shade_meta(const vdi_shade_options *o, char *buf, size_t cap);

/* vdi_segmenter_end in two steps, for the raycaster to write each list
 * straight into its band's buffer: finish closes the list and applies the
 * cap (*count: its length, 0 on error); emit writes those *count
 * supersegments to dst. */
vdi_enc_result vdi__segmenter_finish(vdi_segmenter *s, uint32_t *count);
void vdi__segmenter_emit(const vdi_segmenter *s, vdi_segment *dst);

/* The rays fed to a segmenter, kept for replay (record.c): the global
 * budget's bisection raycasts its subset once and re-segments it at every
 * gamma from here. */
typedef struct vdi__rec_ray {
    size_t first, n;                /* its hits in the recording */
    double dnear, sc, step;         /* vdi__segmenter_feed_hits' arguments */
} vdi__rec_ray;
typedef struct vdi__recording {
    vdi__hit *hits;
    size_t nh, hcap;
    vdi__rec_ray *rays;
    size_t nr, rcap;
    int failed;                     /* out of memory while recording */
} vdi__recording;
/* While rec is set (NULL: no longer), every vdi__segmenter_feed_hits call
 * is also appended to it; an allocation failure sets rec->failed. */
void vdi__segmenter_record(vdi_segmenter *s, vdi__recording *rec);
/* Appends one ray; 0 when out of memory. */
int vdi__record_ray(vdi__recording *r, const vdi__hit *hits, size_t n, double dnear,
                    double sc, double step);
/* Feeds each recorded ray to s (begin, feed_hits, finish) at s's gamma,
 * adding the list lengths to *segs and the non-empty lists to *nonempty:
 * what a raycast pass of those rays would count. */
vdi_enc_result vdi__recording_replay(const vdi__recording *r, vdi_segmenter *s,
                                     uint64_t *segs, uint64_t *nonempty);
void vdi__recording_free(vdi__recording *r);

/* Where the voxels of an uncompressed input lie, so that brick.c can read a
 * box of them without the rest (raw inputs and raw-encoded NRRD). */
typedef struct vdi__stored {
    char path[2048];        /* the file holding the voxels; "" when not stored */
    uint64_t offset;        /* byte of voxel (0, 0, 0) in it */
    int type, big_endian;   /* vdi__convert_voxels' codes */
    int hu;                 /* the values are Hounsfield units */
    uint32_t dim[3];
    double spacing[3];
} vdi__stored;
/* vdi_volume_load, except that with st non-NULL a raw or uncompressed NRRD
 * input is only located (*st filled, *out NULL); any other input is loaded
 * whole into *out (st->path ""). */
vdi_enc_result vdi__volume_locate(const char *input, const vdi_volume_limits *lim,
                                  vdi__stored *st, vdi_volume **out, vdi_enc_error *err);
/* The NRRD reader, locating as vdi__volume_locate says when st is non-NULL. */
vdi_enc_result vdi__nrrd_read(const char *path, const vdi_volume_limits *lim,
                              vdi__stored *st, vdi_volume **out, vdi_enc_error *err);

#endif
