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

/* Resolves zero limit fields to their defaults. */
void vdi__limits_resolve(vdi_volume_limits *out, const vdi_volume_limits *in);

/* Checks dim against the limits before anything is allocated; the message
 * names `file` and `field`. */
vdi_enc_result vdi__check_dims(const uint32_t dim[3], const vdi_volume_limits *lim,
                               const char *file, const char *field,
                               vdi_enc_error *err);

/* Converts n little-endian (or big-endian when swap) elements of a voxel type
 * to floats. type: 0 u8, 1 i16, 2 u16, 3 f32. */
void vdi__convert_voxels(const unsigned char *src, uint64_t n, int type,
                         int big_endian, float *dst);
/* Reads all voxels of vol (dim set) as `type` from f, in slabs so that no
 * second full-size buffer is needed; TRUNCATED names `file`. */
vdi_enc_result vdi__read_voxels(FILE *f, vdi_volume *vol, int type, int big_endian,
                                const char *file, vdi_enc_error *err);
/* Bytes per element of a voxel type code. */
unsigned vdi__voxel_size(int type);
/* A buffer for the n voxels of `type` as they are stored (for readers that
 * must decompress or scan them whole): the byte count checked against
 * 64 bits and size_t (LIMIT), then malloc (NOMEM); messages name `file`. */
vdi_enc_result vdi__alloc_stored_voxels(uint64_t n, int type, const char *file,
                                        unsigned char **raw, uint64_t *bytes,
                                        vdi_enc_error *err);

/* The raycaster's path into the segmenter: a ray's non-empty samples as
 * (step index, table entry), the table of colour and opacity per step, and
 * per entry {optical depth, Eq. 5 lower and upper bound} from
 * vdi__segmenter_bounds() at the segmenter's gamma. Equivalent to pushing
 * each sample (with an empty one wherever k jumps), without the per-sample
 * cache lookups. Sample k spans depths dnear + k sc .. dnear + (k + 1) sc. */
typedef struct vdi__hit {
    int64_t k;
    int li;
} vdi__hit;
void vdi__segmenter_bounds(double gamma, float alpha, double out[3]);
void vdi__segmenter_feed_hits(vdi_segmenter *s, const vdi__hit *hits, size_t n,
                              const float (*lut)[4], const double (*bounds)[3],
                              double dnear, double sc, double step);

/* Where the voxels of an uncompressed input lie, so that brick.c can read a
 * box of them without the rest (raw inputs and raw-encoded NRRD). */
typedef struct vdi__stored {
    char path[2048];        /* the file holding the voxels; "" when not stored */
    uint64_t offset;        /* byte of voxel (0, 0, 0) in it */
    int type, big_endian;   /* vdi__convert_voxels' codes */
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
