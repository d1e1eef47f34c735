/* reader.c — what the volume readers (nrrd.c, nifti.c and the raw reader
 * of volume.c) share, beneath them all: the volume in memory that they fill,
 * the caller's limits, the dimension check before any allocation, the
 * stored-voxel buffer and the conversion of stored voxels to floats. */
#include "reader.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void vdi__limits_resolve(vdi_volume_limits *out, const vdi_volume_limits *in)
{
    memset(out, 0, sizeof *out);
    if (in)
        *out = *in;
    if (!out->max_dim)
        out->max_dim = 8192;
    if (!out->max_voxels)
        out->max_voxels = (uint64_t)1 << 28;
    if (!out->max_header)
        out->max_header = (uint64_t)1 << 20;
}

vdi_enc_result vdi__check_dims(const uint32_t dim[3], const vdi_volume_limits *lim,
                               const char *file, const char *field,
                               vdi_enc_error *err)
{
    uint64_t n = 1;
    int i;
    for (i = 0; i < 3; i++) {
        if (dim[i] == 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                 "%s: field '%s': size %d is 0", file, field, i);
        if (dim[i] > lim->max_dim)
            return vdi__enc_fail(err, VDI_ENC_ERR_LIMIT,
                                 "%s: field '%s': size %u exceeds the limit %u",
                                 file, field, (unsigned)dim[i], (unsigned)lim->max_dim);
        if (!vdi__enc_mul(n, dim[i], &n) || n > lim->max_voxels)
            return vdi__enc_fail(err, VDI_ENC_ERR_LIMIT,
                                 "%s: field '%s': more than %llu voxels", file, field,
                                 (unsigned long long)lim->max_voxels);
    }
    return VDI_ENC_OK;
}

unsigned vdi__voxel_size(int type)
{
    static const unsigned sizes[4] = { 1, 2, 2, 4 };
    return type >= 0 && type < 4 ? sizes[type] : 0;
}

vdi_enc_result vdi__alloc_stored_voxels(uint64_t n, int type, const char *file,
                                        unsigned char **raw, uint64_t *bytes,
                                        vdi_enc_error *err)
{
    *raw = NULL;
    if (!vdi__enc_mul(n, vdi__voxel_size(type), bytes) || *bytes > SIZE_MAX)
        return vdi__enc_fail(err, VDI_ENC_ERR_LIMIT, "%s: data too large", file);
    *raw = (unsigned char *)malloc(*bytes ? (size_t)*bytes : 1);
    if (!*raw)
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: out of memory", file);
    return VDI_ENC_OK;
}

void vdi__convert_voxels(const unsigned char *src, uint64_t n, int type,
                         int big_endian, float *dst)
{
    uint64_t i;
    switch (type) {
    case 0:
        for (i = 0; i < n; i++)
            dst[i] = (float)src[i];
        break;
    case 1:
    case 2:
        for (i = 0; i < n; i++) {
            const unsigned char *p = src + 2 * i;
            unsigned v = big_endian ? ((unsigned)p[0] << 8 | p[1])
                                    : ((unsigned)p[1] << 8 | p[0]);
            dst[i] = type == 1 ? (float)(v >= 32768u ? (int)v - 65536 : (int)v)
                               : (float)v;
        }
        break;
    default:
        for (i = 0; i < n; i++) {
            const unsigned char *p = src + 4 * i;
            uint32_t u = big_endian
                             ? ((uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 |
                                (uint32_t)p[2] << 8 | p[3])
                             : ((uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 |
                                (uint32_t)p[1] << 8 | p[0]);
            float f;
            memcpy(&f, &u, sizeof f);
            /* Non-finite voxels would poison the min/max normalisation. */
            dst[i] = isfinite(f) ? f : 0.0f;
        }
        break;
    }
}

vdi_enc_result vdi_volume_create(const uint32_t dim[3], const double spacing[3],
                                 const vdi_volume_limits *lim, vdi_volume **out,
                                 vdi_enc_error *err)
{
    vdi_volume_limits l;
    vdi_volume *v;
    uint64_t n;
    vdi_enc_result r;
    int i;
    if (!dim || !out)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "volume: no size");
    *out = NULL;
    vdi__limits_resolve(&l, lim);
    r = vdi__check_dims(dim, &l, "volume", "size", err);
    if (r != VDI_ENC_OK)
        return r;
    n = (uint64_t)dim[0] * dim[1] * dim[2];
    if (n > SIZE_MAX / sizeof(float))
        return vdi__enc_fail(err, VDI_ENC_ERR_LIMIT, "volume: too large for memory");
    v = (vdi_volume *)calloc(1, sizeof *v);
    if (!v)
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "volume: out of memory");
    v->data = (float *)calloc((size_t)n, sizeof(float));
    if (!v->data) {
        free(v);
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "volume: out of memory for %llu voxels",
                             (unsigned long long)n);
    }
    for (i = 0; i < 3; i++) {
        v->dim[i] = dim[i];
        v->spacing[i] = spacing ? spacing[i] : 1.0;
        if (!(v->spacing[i] > 0.0) || !isfinite(v->spacing[i])) {
            vdi_volume_destroy(v);
            return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                 "volume: spacing %d is not a positive number", i);
        }
    }
    *out = v;
    return VDI_ENC_OK;
}

void vdi_volume_destroy(vdi_volume *vol)
{
    if (!vol)
        return;
    free(vol->data);
    free(vol);
}

void vdi_volume_update_range(vdi_volume *vol)
{
    uint64_t i, n = (uint64_t)vol->dim[0] * vol->dim[1] * vol->dim[2];
    float lo = INFINITY, hi = -INFINITY;
    for (i = 0; i < n; i++) {
        float f = vol->data[i];
        if (f < lo) lo = f;
        if (f > hi) hi = f;
    }
    if (n == 0)
        lo = hi = 0.0f;
    vol->vmin = lo;
    vol->vmax = hi;
}

void vdi_volume_bounds(const vdi_volume *vol, double bmin[3], double bmax[3])
{
    int i;
    for (i = 0; i < 3; i++) {
        double half = 0.5 * (double)(vol->dim[i] - 1) * vol->spacing[i];
        bmin[i] = -half;
        bmax[i] = half;
    }
}

vdi_enc_result vdi__read_voxels(FILE *f, vdi_volume *vol, int type, int big,
                                  const char *file, vdi_enc_error *err)
{
    uint64_t n = (uint64_t)vol->dim[0] * vol->dim[1] * vol->dim[2], done = 0;
    unsigned es = vdi__voxel_size(type);
    enum { CHUNK = 1 << 16 };
    unsigned char *buf = (unsigned char *)malloc((size_t)CHUNK * es);
    if (!buf)
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: out of memory", file);
    while (done < n) {
        size_t want = (size_t)(n - done < CHUNK ? n - done : CHUNK);
        size_t got = fread(buf, es, want, f);
        vdi__convert_voxels(buf, got, type, big, vol->data + done);
        done += got;
        if (got < want) {
            free(buf);
            return vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                                 "%s: data: %llu of %llu voxels present", file,
                                 (unsigned long long)done, (unsigned long long)n);
        }
    }
    free(buf);
    return VDI_ENC_OK;
}
