/* nifti.c — NIfTI-1 and NIfTI-2 reader (nifti1.h, nifti2.h): single files
 * (.nii, and .nii.gz through zlib's gz* API, which also reads uncompressed
 * files) and .hdr/.img pairs (magic ni1/ni2; the .img, or .img.gz, beside
 * the .hdr), either byte order, every scalar datatype (int8 ... uint64,
 * float32, float64), 3 dimensions (the 4th to 7th of size 1), scl_slope /
 * scl_inter applied when the slope is non-zero. The orientation is the
 * sform when sform_code > 0, else the qform when qform_code > 0 (Method 3,
 * then 2, of nifti1.h), else the axis-aligned pixdim (Method 1); an
 * axis-aligned one (flips, permutations) is reordered into index order in
 * RAS+ world axes (reader.c), an oblique one refused. scl_slope 1 with
 * scl_inter -1024 or -1000 (the rescale of DICOM CT) marks Hounsfield
 * units. */
#include "reader.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

static int16_t rd16(const unsigned char *p, int big) { return (int16_t)(uint16_t)vdi__load_bits(p, 2, big); }
static int32_t rd32(const unsigned char *p, int big) { return (int32_t)(uint32_t)vdi__load_bits(p, 4, big); }
static int64_t rd64(const unsigned char *p, int big) { return (int64_t)vdi__load_bits(p, 8, big); }

static double rdf(const unsigned char *p, int big)
{
    uint32_t u = (uint32_t)vdi__load_bits(p, 4, big);
    float f;
    memcpy(&f, &u, sizeof f);
    return (double)f;
}

static double rdd(const unsigned char *p, int big)
{
    uint64_t u = vdi__load_bits(p, 8, big);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

/* The header fields both versions share, in one form. */
typedef struct nii_hdr {
    int version, pair, big;
    int64_t ndim, dim[8];
    int datatype;
    double pixdim[8], vox_offset, slope, inter;
    int qform_code, sform_code;
    double quatern[3], srow[3][4];
} nii_hdr;

static int voxel_type(int datatype)
{
    switch (datatype) {
    case 2: return VDI__U8;      /* DT_UINT8 */
    case 4: return VDI__I16;     /* DT_INT16 */
    case 8: return VDI__I32;     /* DT_INT32 */
    case 16: return VDI__F32;    /* DT_FLOAT32 */
    case 64: return VDI__F64;    /* DT_FLOAT64 */
    case 256: return VDI__I8;    /* DT_INT8 */
    case 512: return VDI__U16;   /* DT_UINT16 */
    case 768: return VDI__U32;   /* DT_UINT32 */
    case 1024: return VDI__I64;  /* DT_INT64 */
    case 1280: return VDI__U64;  /* DT_UINT64 */
    default: return -1;          /* complex, RGB(A), float128, binary */
    }
}

/* Reads the 348- or 540-byte header; *h in one form. */
static vdi_enc_result read_header(gzFile gz, const char *path, nii_hdr *h,
                                  vdi_enc_error *err)
{
    unsigned char b[540];
    int big, i;
    memset(h, 0, sizeof *h);
    if (gzread(gz, b, 4) != 4)
        return vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                             "%s: field 'sizeof_hdr': file shorter than a header", path);
    if (rd32(b, 0) == 348 || rd32(b, 1) == 348)
        h->version = 1;
    else if (rd32(b, 0) == 540 || rd32(b, 1) == 540)
        h->version = 2;
    else
        return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                             "%s: field 'sizeof_hdr': neither 348 (NIfTI-1) nor 540 (NIfTI-2)",
                             path);
    big = rd32(b, 0) != (h->version == 1 ? 348 : 540);
    i = h->version == 1 ? 344 : 536;
    if (gzread(gz, b + 4, (unsigned)i) != i)
        return vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                             "%s: field 'sizeof_hdr': file shorter than the %d-byte header",
                             path, i + 4);
    if (h->version == 1) {
        const unsigned char *m = b + 344;
        if (memcmp(m, "ni1\0", 4) == 0)
            h->pair = 1;
        else if (memcmp(m, "n+1\0", 4) != 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                 "%s: field 'magic': neither 'n+1' nor 'ni1'", path);
        h->ndim = rd16(b + 40, big);
        for (i = 1; i < 8; i++)
            h->dim[i] = rd16(b + 40 + 2 * i, big);
        h->datatype = rd16(b + 70, big);
        for (i = 0; i < 8; i++)
            h->pixdim[i] = rdf(b + 76 + 4 * i, big);
        h->vox_offset = rdf(b + 108, big);
        h->slope = rdf(b + 112, big);
        h->inter = rdf(b + 116, big);
        h->qform_code = rd16(b + 252, big);
        h->sform_code = rd16(b + 254, big);
        for (i = 0; i < 3; i++)
            h->quatern[i] = rdf(b + 256 + 4 * i, big);
        for (i = 0; i < 12; i++)
            h->srow[i / 4][i % 4] = rdf(b + 280 + 4 * i, big);
    } else {
        const unsigned char *m = b + 4;
        if (memcmp(m, "ni2\0\r\n\032\n", 8) == 0)
            h->pair = 1;
        else if (memcmp(m, "n+2\0\r\n\032\n", 8) != 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                 "%s: field 'magic': neither 'n+2' nor 'ni2' with the "
                                 "\\r\\n\\032\\n of nifti2.h", path);
        h->datatype = rd16(b + 12, big);
        h->ndim = rd64(b + 16, big);
        for (i = 1; i < 8; i++)
            h->dim[i] = rd64(b + 16 + 8 * i, big);
        for (i = 0; i < 8; i++)
            h->pixdim[i] = rdd(b + 104 + 8 * i, big);
        h->vox_offset = (double)rd64(b + 168, big);
        h->slope = rdd(b + 176, big);
        h->inter = rdd(b + 184, big);
        h->qform_code = rd32(b + 344, big);
        h->sform_code = rd32(b + 348, big);
        for (i = 0; i < 3; i++)
            h->quatern[i] = rdd(b + 352 + 8 * i, big);
        for (i = 0; i < 12; i++)
            h->srow[i / 4][i % 4] = rdd(b + 400 + 8 * i, big);
    }
    h->big = big;
    return VDI_ENC_OK;
}

/* The world (RAS+) vector of one step along each index axis. */
static void orientation_columns(const nii_hdr *h, double col[3][3], const char **field)
{
    int i, j;
    if (h->sform_code > 0) {
        *field = "srow_x/srow_y/srow_z (sform_code > 0)";
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++)
                col[i][j] = h->srow[j][i];
    } else if (h->qform_code > 0) {
        /* nifti1.h, Method 2: R from the unit quaternion (a, b, c, d),
         * a = sqrt(1 - b^2 - c^2 - d^2) (0, and (b, c, d) normalised, when
         * rounding makes that negative, as nifti_quatern_to_mat44 does);
         * column i is R's times pixdim[i + 1], the third times qfac. */
        double b = h->quatern[0], c = h->quatern[1], d = h->quatern[2];
        double a = 1.0 - (b * b + c * c + d * d), R[3][3], qfac;
        if (a < 1e-7) {
            double s = 1.0 / sqrt(b * b + c * c + d * d);
            b *= s; c *= s; d *= s;
            a = 0.0;
        } else {
            a = sqrt(a);
        }
        R[0][0] = a * a + b * b - c * c - d * d;
        R[0][1] = 2.0 * (b * c - a * d);
        R[0][2] = 2.0 * (b * d + a * c);
        R[1][0] = 2.0 * (b * c + a * d);
        R[1][1] = a * a + c * c - b * b - d * d;
        R[1][2] = 2.0 * (c * d - a * b);
        R[2][0] = 2.0 * (b * d - a * c);
        R[2][1] = 2.0 * (c * d + a * b);
        R[2][2] = a * a + d * d - c * c - b * b;
        qfac = h->pixdim[0] < 0.0 ? -1.0 : 1.0;
        *field = "quatern_b/c/d (qform_code > 0)";
        for (i = 0; i < 3; i++) {
            double px = fabs(h->pixdim[i + 1]) > 0.0 && isfinite(h->pixdim[i + 1])
                            ? fabs(h->pixdim[i + 1]) : 1.0;
            for (j = 0; j < 3; j++)
                col[i][j] = R[j][i] * px * (i == 2 ? qfac : 1.0);
        }
    } else {
        /* Method 1: the index axes are the world axes, pixdim the steps
         * (0 is common in hand-made files and means "unknown": 1). */
        *field = "pixdim";
        for (i = 0; i < 3; i++) {
            double px = h->pixdim[i + 1];
            for (j = 0; j < 3; j++)
                col[i][j] = 0.0;
            col[i][i] = isfinite(px) && px != 0.0 ? fabs(px) : 1.0;
        }
    }
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

/* The .img (or .img.gz) beside a .hdr (or .hdr.gz). */
static gzFile open_image(const char *path, char *ipath, size_t cap)
{
    size_t n = strlen(path), stem = n - (ends_with(path, ".hdr.gz") ? 7 : 4);
    gzFile gz;
    if (stem + 8 > cap)
        return NULL;
    memcpy(ipath, path, stem);
    strcpy(ipath + stem, ".img");
    if ((gz = gzopen(ipath, "rb")) != NULL)
        return gz;
    strcpy(ipath + stem, ".img.gz");
    return gzopen(ipath, "rb");
}

vdi_enc_result vdi_volume_read_nifti(const char *path, const vdi_volume_limits *lim,
                                     vdi_volume **out, vdi_enc_error *err)
{
    enum { CHUNK = 1 << 16 };
    vdi_volume_limits l;
    nii_hdr h;
    vdi__orient o;
    double col[3][3];
    const char *field, *dfile = path;
    char ipath[2048];
    unsigned char *buf = NULL;
    gzFile gz, dgz = NULL;
    int i, type;
    unsigned es;
    uint32_t dim[3];
    uint64_t n, pos, done = 0, hsize;
    vdi_volume *vol = NULL;
    vdi_enc_result r;

    if (!path || !out)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "nifti: missing argument");
    *out = NULL;
    vdi__limits_resolve(&l, lim);
    gz = gzopen(path, "rb");
    if (!gz)
        return vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: cannot open", path);
    r = read_header(gz, path, &h, err);
    if (r != VDI_ENC_OK)
        goto done;
    hsize = h.version == 1 ? 348 : 540;
    if (h.pair != (ends_with(path, ".hdr") || ends_with(path, ".hdr.gz"))) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                          h.pair ? "%s: field 'magic': a .hdr/.img pair's header (ni%d) in a "
                                   "single file"
                                 : "%s: field 'magic': a single file's header (n+%d) in a .hdr",
                          path, h.version);
        goto done;
    }
    if (h.ndim < 3 || h.ndim > 7) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                          "%s: field 'dim[0]': %lld dimensions (3 are read)", path,
                          (long long)h.ndim);
        goto done;
    }
    for (i = 1; i <= 3; i++) {
        if (h.dim[i] <= 0 || h.dim[i] > 0xFFFFFFFFll) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                              "%s: field 'dim[%d]': %lld is not a positive 32-bit size", path,
                              i, (long long)h.dim[i]);
            goto done;
        }
        dim[i - 1] = (uint32_t)h.dim[i];
    }
    for (i = 4; i <= h.ndim; i++)
        if (h.dim[i] != 1) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                              "%s: field 'dim[%d]': %lld (only 3D volumes are read)", path, i,
                              (long long)h.dim[i]);
            goto done;
        }
    type = voxel_type(h.datatype);
    if (type < 0) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                          "%s: field 'datatype': %d is not a real scalar type (int8 256, "
                          "uint8 2, int16 4, uint16 512, int32 8, uint32 768, int64 1024, "
                          "uint64 1280, float32 16, float64 64 are read)", path, h.datatype);
        goto done;
    }
    if (!isfinite(h.vox_offset) || h.vox_offset < (h.pair ? 0.0 : (double)hsize) ||
        h.vox_offset > 1e9 || h.vox_offset != floor(h.vox_offset)) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                          "%s: field 'vox_offset': %g is not an integer >= %d", path,
                          h.vox_offset, h.pair ? 0 : (int)hsize);
        goto done;
    }
    orientation_columns(&h, col, &field);
    r = vdi__orient_from_columns(col, path, field, &o, err);
    if (r != VDI_ENC_OK)
        goto done;
    r = vdi__check_dims(dim, &l, path, "dim", err);
    if (r != VDI_ENC_OK)
        goto done;

    /* The data: after the extensions, up to vox_offset, or in the .img. */
    pos = h.pair ? 0 : hsize;
    if (h.pair) {
        dgz = open_image(path, ipath, sizeof ipath);
        if (!dgz) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_IO,
                              "%s: field 'magic': ni%d, and no .img or .img.gz beside it",
                              path, h.version);
            goto done;
        }
        dfile = ipath;
    }
    es = vdi__voxel_size(type);
    buf = (unsigned char *)malloc((size_t)CHUNK * es);
    if (!buf) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: out of memory", path);
        goto done;
    }
    while (pos < (uint64_t)h.vox_offset) {
        uint64_t want = (uint64_t)h.vox_offset - pos;
        int got = gzread(dgz ? dgz : gz, buf, (unsigned)(want < CHUNK ? want : CHUNK));
        if (got <= 0) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED, "%s: field 'vox_offset': past the end",
                              dfile);
            goto done;
        }
        pos += (uint64_t)got;
    }
    r = vdi_volume_create(dim, o.spacing, &l, &vol, err);
    if (r != VDI_ENC_OK)
        goto done;
    n = (uint64_t)dim[0] * dim[1] * dim[2];
    while (done < n) {
        unsigned want = (unsigned)((n - done < CHUNK ? n - done : CHUNK) * es), have = 0;
        while (have < want) {
            int got = gzread(dgz ? dgz : gz, buf + have, want - have);
            if (got < 0) {
                int zerr;
                const char *msg = gzerror(dgz ? dgz : gz, &zerr);
                r = vdi__enc_fail(err, VDI_ENC_ERR_DATA, "%s: data: %s", dfile,
                                  msg ? msg : "read error");
                goto done;
            }
            if (got == 0) {
                r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                                  "%s: data: %llu of %llu voxels present", dfile,
                                  (unsigned long long)(done + have / es),
                                  (unsigned long long)n);
                goto done;
            }
            have += (unsigned)got;
        }
        vdi__convert_voxels(buf, want / es, type, h.big, vol->data + done);
        done += want / es;
    }
    if (isfinite(h.slope) && h.slope != 0.0 && isfinite(h.inter)) {
        uint64_t k;
        for (k = 0; k < n; k++) {
            double f = vol->data[k] * h.slope + h.inter;
            /* An overflowing scale would poison the min/max normalisation. */
            vol->data[k] = isfinite(f) && fabs(f) <= 3.4e38 ? (float)f : 0.0f;
        }
        vol->hu = h.slope == 1.0 && (h.inter == -1024.0 || h.inter == -1000.0);
    }
    r = vdi__orient_apply(vol, &o, path, err);
    if (r != VDI_ENC_OK)
        goto done;
    vdi_volume_update_range(vol);
    *out = vol;
    vol = NULL;
done:
    free(buf);
    vdi_volume_destroy(vol);
    if (dgz)
        gzclose(dgz);
    gzclose(gz);
    return r;
}
