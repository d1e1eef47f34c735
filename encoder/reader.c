/* reader.c — what the volume readers (nrrd.c, nifti.c and the raw reader
 * of volume.c) share, beneath them all: the volume in memory that they fill,
 * the caller's limits, the dimension check before any allocation, the
 * stored-voxel buffer, the conversion of stored voxels to floats and the
 * reordering of an axis-aligned orientation into index order. */
#include "reader.h"

#include <float.h>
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
    /* VDI__U8, I16, U16, F32, I8, I32, U32, I64, U64, F64 */
    static const unsigned sizes[VDI__NTYPES] = { 1, 2, 2, 4, 1, 4, 4, 8, 8, 8 };
    return type >= 0 && type < VDI__NTYPES ? sizes[type] : 0;
}

void vdi__convert_voxels(const unsigned char *src, uint64_t n, int type,
                         int big_endian, float *dst)
{
    unsigned es = vdi__voxel_size(type);
    uint64_t i;
    if (type == VDI__U8) {   /* the common case, without the byte loop */
        for (i = 0; i < n; i++)
            dst[i] = (float)src[i];
        return;
    }
    for (i = 0; i < n; i++) {
        uint64_t u = vdi__load_bits(src + es * i, es, big_endian);
        double d;
        float f;
        switch (type) {
        case VDI__I8: d = (double)(int8_t)(uint8_t)u; break;
        case VDI__I16: d = (double)(int16_t)(uint16_t)u; break;
        case VDI__U16: d = (double)(uint16_t)u; break;
        case VDI__I32: d = (double)(int32_t)(uint32_t)u; break;
        case VDI__U32: d = (double)(uint32_t)u; break;
        case VDI__I64: d = (double)(int64_t)u; break;
        case VDI__U64: d = (double)u; break;
        case VDI__F32: {
            uint32_t w = (uint32_t)u;
            memcpy(&f, &w, sizeof f);
            d = (double)f;
            break;
        }
        default: /* VDI__F64 */
            memcpy(&d, &u, sizeof d);
            break;
        }
        /* Non-finite voxels (and doubles beyond float) would poison the
         * min/max normalisation. */
        dst[i] = isfinite(d) && fabs(d) <= FLT_MAX ? (float)d : 0.0f;
    }
}

vdi_enc_result vdi__orient_from_columns(double col[3][3], const char *file,
                                        const char *field, vdi__orient *o,
                                        vdi_enc_error *err)
{
    /* A component below 1e-5 of its column's length counts as 0: stored
     * floats round an exact flip or permutation (a quaternion of 180 degrees
     * in float) to about 1e-7; a real tilt of 1e-5 rad moves the last voxel
     * of an 8192-voxel axis by less than 0.1 voxel. */
    const double tol = 1e-5;
    int used[3] = { 0, 0, 0 }, i, j;
    for (i = 0; i < 3; i++) {
        double len = sqrt(col[i][0] * col[i][0] + col[i][1] * col[i][1] +
                          col[i][2] * col[i][2]);
        int big = -1;
        if (!(len > 0.0) || !isfinite(len))
            return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                 "%s: field '%s': axis %d has no length", file, field, i);
        for (j = 0; j < 3; j++)
            if (fabs(col[i][j]) > tol * len) {
                if (big >= 0)
                    return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                         "%s: field '%s': axis %d is oblique (%g,%g,%g); only "
                                         "axis-aligned orientations (flips, permutations) "
                                         "are honoured, and an oblique one is never dropped",
                                         file, field, i, col[i][0], col[i][1], col[i][2]);
                big = j;
            }
        if (used[big])
            return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                 "%s: field '%s': axes run along the same world axis %d",
                                 file, field, big);
        used[big] = 1;
        o->axis[i] = big;
        o->flip[i] = col[i][big] < 0.0;
        o->spacing[i] = len;
    }
    return VDI_ENC_OK;
}

int vdi__orient_identity(const vdi__orient *o)
{
    int i;
    for (i = 0; i < 3; i++)
        if (o->axis[i] != i || o->flip[i])
            return 0;
    return 1;
}

vdi_enc_result vdi__orient_apply(vdi_volume *vol, const vdi__orient *o, const char *file,
                                 vdi_enc_error *err)
{
    uint32_t d[3], nd[3], c[3], x;
    uint64_t stride[3], n = (uint64_t)vol->dim[0] * vol->dim[1] * vol->dim[2];
    double sp[3];
    float *to;
    const float *from = vol->data;
    int i;
    if (vdi__orient_identity(o))
        return VDI_ENC_OK;
    to = (float *)malloc((size_t)n * sizeof *to);
    if (!to)
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM,
                             "%s: out of memory to reorient %llu voxels", file,
                             (unsigned long long)n);
    for (i = 0; i < 3; i++) {
        d[i] = vol->dim[i];
        nd[o->axis[i]] = d[i];
        sp[o->axis[i]] = o->spacing[i];
    }
    /* stride[i]: the step in the new order of one step along stored axis i
     * (negative steps as a flip of the start). */
    for (i = 0; i < 3; i++) {
        int w = o->axis[i];
        stride[i] = w == 0 ? 1 : w == 1 ? nd[0] : (uint64_t)nd[0] * nd[1];
    }
    for (c[2] = 0; c[2] < d[2]; c[2]++)
        for (c[1] = 0; c[1] < d[1]; c[1]++) {
            uint64_t base = 0;
            for (i = 1; i < 3; i++)
                base += (o->flip[i] ? d[i] - 1 - c[i] : c[i]) * stride[i];
            for (x = 0; x < d[0]; x++)
                to[base + (o->flip[0] ? d[0] - 1 - x : x) * stride[0]] = *from++;
        }
    free(vol->data);
    vol->data = to;
    for (i = 0; i < 3; i++) {
        vol->dim[i] = nd[i];
        vol->spacing[i] = sp[i];
    }
    return VDI_ENC_OK;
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

vdi_enc_result vdi__read_voxels(FILE *f, float *dst, uint64_t n, int type, int big,
                                const char *file, vdi_enc_error *err)
{
    uint64_t done = 0;
    unsigned es = vdi__voxel_size(type);
    enum { CHUNK = 1 << 16 };
    unsigned char *buf = (unsigned char *)malloc((size_t)CHUNK * es);
    if (!buf)
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: out of memory", file);
    while (done < n) {
        size_t want = (size_t)(n - done < CHUNK ? n - done : CHUNK);
        size_t got = fread(buf, es, want, f);
        vdi__convert_voxels(buf, got, type, big, dst + done);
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
