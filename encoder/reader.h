/* reader.h — what the volume readers share (private; reader.c): nrrd.c,
 * nifti.c and volume.c include it, and it includes nothing of theirs. */
#ifndef VDI_ENCODER_READER_H
#define VDI_ENCODER_READER_H

#include "internal.h"

#include <stdio.h>

/* Resolves zero limit fields to their defaults. */
void vdi__limits_resolve(vdi_volume_limits *out, const vdi_volume_limits *in);

/* Checks dim against the limits before anything is allocated; the message
 * names `file` and `field`. */
vdi_enc_result vdi__check_dims(const uint32_t dim[3], const vdi_volume_limits *lim,
                               const char *file, const char *field,
                               vdi_enc_error *err);

/* The stored voxel types of every reader (NRRD's and NIfTI's scalar types). */
enum {
    VDI__U8 = 0, VDI__I16, VDI__U16, VDI__F32, VDI__I8, VDI__I32, VDI__U32,
    VDI__I64, VDI__U64, VDI__F64, VDI__NTYPES
};
/* One stored element of size bytes as the unsigned integer of its bytes,
 * little- or big-endian. */
static inline uint64_t vdi__load_bits(const unsigned char *p, unsigned size, int big)
{
    uint64_t u = 0;
    unsigned k;
    for (k = 0; k < size; k++)
        u |= (uint64_t)p[big ? size - 1 - k : k] << (8 * k);
    return u;
}

/* Converts n little-endian (or big-endian when big_endian) elements of a
 * voxel type (VDI__U8 ...) to floats; 64-bit integers round to the nearest
 * float, non-finite floats become 0. */
void vdi__convert_voxels(const unsigned char *src, uint64_t n, int type,
                         int big_endian, float *dst);
/* Reads n voxels of `type` from f into dst, in slabs so that no second
 * full-size buffer is needed; TRUNCATED names `file`. */
vdi_enc_result vdi__read_voxels(FILE *f, float *dst, uint64_t n, int type, int big_endian,
                                const char *file, vdi_enc_error *err);
/* Bytes per element of a voxel type code; 0 for no type. */
unsigned vdi__voxel_size(int type);

/* Orientation (NRRD `space directions`, NIfTI sform/qform): col[i] is the
 * world vector of one step along stored index axis i. Axis-aligned columns
 * (one non-zero component each, in distinct world axes) give the world axis
 * and sign of each stored axis and the spacing |col[i]|; anything else is
 * oblique (UNSUPPORTED, the message naming `file` and `field`). */
typedef struct vdi__orient {
    int axis[3];      /* world axis of stored axis i */
    int flip[3];      /* 1: the index runs against that world axis */
    double spacing[3];/* world units per step of stored axis i */
} vdi__orient;
vdi_enc_result vdi__orient_from_columns(double col[3][3], const char *file,
                                        const char *field, vdi__orient *o,
                                        vdi_enc_error *err);
/* 1 when o keeps the stored order (no permutation, no flip). */
int vdi__orient_identity(const vdi__orient *o);
/* Reorders vol (dims and spacing in stored order) so that index axis k runs
 * along +world axis k: a second buffer of the volume's size (NOMEM). */
vdi_enc_result vdi__orient_apply(vdi_volume *vol, const vdi__orient *o,
                                 const char *file, vdi_enc_error *err);

#endif
