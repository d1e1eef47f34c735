/* nifti.c — NIfTI-1 single-file reader (.nii, and .nii.gz through zlib's
 * gz* API, which also reads uncompressed files): the 348-byte header of
 * nifti1.h, either byte order, datatypes uint8, int16, uint16 and float32,
 * 3 dimensions (a 4th of size 1 is accepted), spacing from pixdim[1..3],
 * scl_slope / scl_inter applied when the slope is non-zero. */
#include "reader.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

static uint16_t rd16(const unsigned char *p, int big)
{
    return big ? (uint16_t)(p[0] << 8 | p[1]) : (uint16_t)(p[1] << 8 | p[0]);
}

static uint32_t rd32(const unsigned char *p, int big)
{
    return big ? ((uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3])
               : ((uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 | (uint32_t)p[1] << 8 | p[0]);
}

static float rdf(const unsigned char *p, int big)
{
    uint32_t u = rd32(p, big);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

vdi_enc_result vdi_volume_read_nifti(const char *path, const vdi_volume_limits *lim,
                                     vdi_volume **out, vdi_enc_error *err)
{
    vdi_volume_limits l;
    unsigned char h[348], skip[4096];
    gzFile gz;
    int big, i, ndim, type, n_read;
    int16_t dt;
    uint32_t dim[3];
    double sp[3];
    float vox_offset, slope, inter;
    uint64_t n, bytes, pos;
    vdi_volume *vol = NULL;
    unsigned char *raw = NULL;
    vdi_enc_result r;

    if (!path || !out)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "nifti: missing argument");
    *out = NULL;
    vdi__limits_resolve(&l, lim);
    gz = gzopen(path, "rb");
    if (!gz)
        return vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: cannot open", path);
    n_read = gzread(gz, h, sizeof h);
    if (n_read != (int)sizeof h) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                          "%s: field 'sizeof_hdr': file shorter than the 348-byte header", path);
        goto done;
    }
    if (rd32(h, 0) == 348)
        big = 0;
    else if (rd32(h, 1) == 348)
        big = 1;
    else {
        r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                          "%s: field 'sizeof_hdr': not 348 (not a NIfTI-1 file)", path);
        goto done;
    }
    if (memcmp(h + 344, "ni1\0", 4) == 0) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                          "%s: field 'magic': 'ni1' (a .hdr/.img pair; only single .nii files are read)",
                          path);
        goto done;
    }
    if (memcmp(h + 344, "n+1\0", 4) != 0) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER, "%s: field 'magic': not 'n+1'", path);
        goto done;
    }
    ndim = (int16_t)rd16(h + 40, big);
    if (ndim < 3 || ndim > 7) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                          "%s: field 'dim[0]': %d dimensions (3 are read)", path, ndim);
        goto done;
    }
    for (i = 0; i < 3; i++) {
        int16_t d = (int16_t)rd16(h + 42 + 2 * i, big);
        if (d <= 0) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER, "%s: field 'dim[%d]': %d is not positive",
                              path, i + 1, d);
            goto done;
        }
        dim[i] = (uint32_t)d;
    }
    for (i = 4; i <= ndim; i++) {
        int16_t d = (int16_t)rd16(h + 40 + 2 * i, big);
        if (d != 1) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                              "%s: field 'dim[%d]': %d (only 3D volumes are read)", path, i, d);
            goto done;
        }
    }
    dt = (int16_t)rd16(h + 70, big);
    switch (dt) {
    case 2: type = 0; break;    /* DT_UINT8 */
    case 4: type = 1; break;    /* DT_INT16 */
    case 512: type = 2; break;  /* DT_UINT16 */
    case 16: type = 3; break;   /* DT_FLOAT32 */
    default:
        r = vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                          "%s: field 'datatype': %d (uint8 2, int16 4, uint16 512, float32 16 are read)",
                          path, dt);
        goto done;
    }
    for (i = 0; i < 3; i++) {
        float p = rdf(h + 80 + 4 * i, big);  /* pixdim[1..3] */
        /* Spacing 0 is common in hand-made files; it means "unknown". */
        sp[i] = (isfinite(p) && p != 0.0f) ? fabs((double)p) : 1.0;
    }
    vox_offset = rdf(h + 108, big);
    if (!isfinite(vox_offset) || vox_offset < 348.0f || vox_offset > 1e9f ||
        vox_offset != floorf(vox_offset)) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                          "%s: field 'vox_offset': %g is not an integer >= 348", path,
                          (double)vox_offset);
        goto done;
    }
    slope = rdf(h + 112, big);
    inter = rdf(h + 116, big);
    r = vdi__check_dims(dim, &l, path, "dim", err);
    if (r != VDI_ENC_OK)
        goto done;

    /* Skip the extensions up to vox_offset. */
    pos = sizeof h;
    while (pos < (uint64_t)vox_offset) {
        uint64_t want = (uint64_t)vox_offset - pos;
        int got = gzread(gz, skip, (unsigned)(want < sizeof skip ? want : sizeof skip));
        if (got <= 0) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED, "%s: field 'vox_offset': past the end",
                              path);
            goto done;
        }
        pos += (uint64_t)got;
    }
    r = vdi_volume_create(dim, sp, &l, &vol, err);
    if (r != VDI_ENC_OK)
        goto done;
    n = (uint64_t)dim[0] * dim[1] * dim[2];
    r = vdi__alloc_stored_voxels(n, type, path, &raw, &bytes, err);
    if (r != VDI_ENC_OK)
        goto done;
    for (pos = 0; pos < bytes;) {
        uint64_t want = bytes - pos;
        int got = gzread(gz, raw + pos, (unsigned)(want < (1u << 30) ? want : (1u << 30)));
        if (got < 0) {
            int zerr;
            const char *msg = gzerror(gz, &zerr);
            r = vdi__enc_fail(err, VDI_ENC_ERR_DATA, "%s: data: %s", path,
                              msg ? msg : "read error");
            goto done;
        }
        if (got == 0) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                              "%s: data: %llu of %llu bytes present", path,
                              (unsigned long long)pos, (unsigned long long)bytes);
            goto done;
        }
        pos += (uint64_t)got;
    }
    vdi__convert_voxels(raw, n, type, big, vol->data);
    if (isfinite(slope) && slope != 0.0f && isfinite(inter)) {
        uint64_t k;
        for (k = 0; k < n; k++) {
            float f = vol->data[k] * slope + inter;
            /* An overflowing scale would poison the min/max normalisation. */
            vol->data[k] = isfinite(f) ? f : 0.0f;
        }
    }
    vdi_volume_update_range(vol);
    *out = vol;
    vol = NULL;
    r = VDI_ENC_OK;
done:
    free(raw);
    vdi_volume_destroy(vol);
    gzclose(gz);
    return r;
}
