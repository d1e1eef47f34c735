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

#endif
