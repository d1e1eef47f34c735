/* volume.c — volumes in memory, the raw reader, the built-in phantoms, the
 * INPUT dispatch of ../shared/CLI.md and the result strings. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const result_strings[] = {
    "ok",
    "invalid argument",
    "out of memory",
    "cannot open or read the file",
    "bad header field",
    "unsupported volume",
    "voxel data ends early",
    "corrupt voxel data",
    "volume exceeds a reader limit",
    "bad transfer function",
    "cannot start a thread",
    "the format library refused the VDI",
};
typedef char vdi__enc_result_strings_match
    [(sizeof result_strings / sizeof result_strings[0]) == VDI_ENC_RESULT_COUNT ? 1 : -1];

const char *vdi_enc_result_string(vdi_enc_result r)
{
    if ((int)r < 0 || (int)r >= VDI_ENC_RESULT_COUNT)
        return "unknown result code";
    return result_strings[r];
}

vdi_enc_result vdi__enc_fail(vdi_enc_error *err, vdi_enc_result code,
                             const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->code = code;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return code;
}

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

/* ---- raw --------------------------------------------------------------- */

static int type_code(const char *t)
{
    if (strcmp(t, "u8") == 0) return 0;
    if (strcmp(t, "i16") == 0) return 1;
    if (strcmp(t, "u16") == 0) return 2;
    if (strcmp(t, "f32") == 0) return 3;
    return -1;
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

vdi_enc_result vdi_volume_read_raw(const char *path, const uint32_t dim[3],
                                   const char *type, const double spacing[3],
                                   const vdi_volume_limits *lim,
                                   vdi_volume **out, vdi_enc_error *err)
{
    vdi_volume_limits l;
    vdi_volume *vol;
    vdi_enc_result r;
    FILE *f;
    int tc;
    if (!path || !dim || !type || !out)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "raw: missing argument");
    *out = NULL;
    tc = type_code(type);
    if (tc < 0)
        return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                             "%s: field 'type': '%s' is not u8, i16, u16 or f32", path, type);
    vdi__limits_resolve(&l, lim);
    r = vdi__check_dims(dim, &l, path, "size", err);
    if (r != VDI_ENC_OK)
        return r;
    f = fopen(path, "rb");
    if (!f)
        return vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: cannot open", path);
    r = vdi_volume_create(dim, spacing, &l, &vol, err);
    if (r == VDI_ENC_OK) {
        r = vdi__read_voxels(f, vol, tc, 0, path, err);
        if (r == VDI_ENC_OK) {
            vdi_volume_update_range(vol);
            *out = vol;
        } else {
            vdi_volume_destroy(vol);
        }
    }
    fclose(f);
    return r;
}

/* ---- phantoms ---------------------------------------------------------- */

/* 3D Shepp-Logan head phantom: the ellipsoids of Kak & Slaney, "Principles
 * of Computerized Tomographic Imaging" (1988), p. 102, on [-1, 1]^3, with
 * the higher-contrast densities of Toft (1996) so that the structures are
 * visible to a transfer function (the original 2 / -0.98 / 0.01 give a brain
 * contrast of 1%). Columns: centre x, y, z; half-axes a, b, c; rotation phi
 * about z (degrees); density. */
static const double shepp_logan[10][8] = {
    {  0.00,  0.000,  0.000, 0.690, 0.920, 0.900,   0.0,  1.0 },
    {  0.00,  0.000,  0.000, 0.6624, 0.874, 0.880,  0.0, -0.8 },
    { -0.22,  0.000, -0.250, 0.410, 0.160, 0.210, 108.0, -0.2 },
    {  0.22,  0.000, -0.250, 0.310, 0.110, 0.220,  72.0, -0.2 },
    {  0.00,  0.350, -0.250, 0.210, 0.250, 0.500,   0.0,  0.1 },
    {  0.00,  0.100, -0.250, 0.046, 0.046, 0.046,   0.0,  0.1 },
    { -0.08, -0.650, -0.250, 0.046, 0.023, 0.020,   0.0,  0.1 },
    {  0.06, -0.650, -0.250, 0.046, 0.023, 0.020,  90.0,  0.1 },
    {  0.06, -0.105,  0.625, 0.056, 0.040, 0.100,  90.0,  0.1 },
    {  0.00,  0.100,  0.625, 0.056, 0.056, 0.100,   0.0,  0.1 },
};

/* cs: cos and sin of each ellipsoid's rotation, computed once. */
static float shepp_logan_at(double cs[10][2], double x, double y, double z)
{
    double v = 0.0;
    int k;
    for (k = 0; k < 10; k++) {
        const double *e = shepp_logan[k];
        double c = cs[k][0], s = cs[k][1];
        double dx = x - e[0], dy = y - e[1], dz = z - e[2];
        double u = (dx * c + dy * s) / e[3];
        double w = (-dx * s + dy * c) / e[4];
        double h = dz / e[5];
        if (u * u + w * w + h * h <= 1.0)
            v += e[7];
    }
    return (float)v;
}

/* Marschner & Lobb, "An evaluation of reconstruction filters for volume
 * rendering" (1994), Eq. 1, with f_M = 6 and alpha = 0.25, on [-1, 1]^3:
 * values in [0, 1]. */
static float marschner_lobb_at(double x, double y, double z)
{
    const double pi = 3.14159265358979323846, fm = 6.0, a = 0.25;
    double r = sqrt(x * x + y * y);
    double pr = cos(2.0 * pi * fm * cos(pi * r / 2.0));
    return (float)((1.0 - sin(pi * z / 2.0) + a * (1.0 + pr)) / (2.0 * (1.0 + a)));
}

vdi_enc_result vdi_volume_phantom(vdi_phantom kind, uint32_t n,
                                  vdi_volume **out, vdi_enc_error *err)
{
    uint32_t dim[3], i, j, k;
    vdi_volume *vol;
    vdi_enc_result r;
    double h, cs[10][2];
    if (!out || n < 2 || (kind != VDI_PHANTOM_SHEPP_LOGAN && kind != VDI_PHANTOM_MARSCHNER_LOBB))
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "phantom: size must be at least 2");
    dim[0] = dim[1] = dim[2] = n;
    r = vdi_volume_create(dim, NULL, NULL, &vol, err);
    if (r != VDI_ENC_OK)
        return r;
    for (i = 0; i < 10; i++) {
        cs[i][0] = cos(shepp_logan[i][6] * 3.14159265358979323846 / 180.0);
        cs[i][1] = sin(shepp_logan[i][6] * 3.14159265358979323846 / 180.0);
    }
    /* Voxel centres span [-1, 1] including both ends. */
    h = 2.0 / (double)(n - 1);
    for (k = 0; k < n; k++)
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                double x = -1.0 + h * i, y = -1.0 + h * j, z = -1.0 + h * k;
                float v = kind == VDI_PHANTOM_SHEPP_LOGAN ? shepp_logan_at(cs, x, y, z)
                                                          : marschner_lobb_at(x, y, z);
                vol->data[((size_t)k * n + j) * n + i] = v;
            }
    vdi_volume_update_range(vol);
    *out = vol;
    return VDI_ENC_OK;
}

/* ---- INPUT dispatch ---------------------------------------------------- */

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

static int parse_u32(const char *s, uint32_t *out)
{
    char *end;
    unsigned long v;
    if (!*s || *s == '-' || *s == '+')
        return 0;
    v = strtoul(s, &end, 10);
    if (*end || v == 0 || v > 0xFFFFFFFFul)
        return 0;
    *out = (uint32_t)v;
    return 1;
}

/* raw:PATH:WxHxD:TYPE[:SX,SY,SZ], parsed from the right so PATH may hold ':'. */
static vdi_enc_result load_raw_spec(const char *spec, const vdi_volume_limits *lim,
                                    vdi__stored *st, vdi_volume **out, vdi_enc_error *err)
{
    char buf[4096], *parts[3] = { NULL, NULL, NULL }, *c, *x1, *x2;
    uint32_t dim[3];
    double sp[3], *spp = NULL;
    int np = 0;
    if (strlen(spec) >= sizeof buf)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "raw input: too long");
    strcpy(buf, spec + 4);
    /* Split off up to three fields from the right: [spacing,] type, dims. */
    while (np < 3 && (c = strrchr(buf, ':')) != NULL) {
        parts[np++] = c + 1;
        *c = '\0';
        if (np == 2 && !strchr(parts[0], ',') && type_code(parts[0]) >= 0)
            break;  /* no spacing: parts are type, dims */
    }
    if (np == 3) {
        char *s = parts[0], *e;
        int i;
        for (i = 0; i < 3; i++) {
            sp[i] = strtod(s, &e);
            if (e == s || (i < 2 && *e != ',') || (i == 2 && *e) || !(sp[i] > 0.0) ||
                !isfinite(sp[i]))
                return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                     "%s: field 'spacing': want SX,SY,SZ > 0", spec);
            s = e + 1;
        }
        spp = sp;
        parts[0] = parts[1];
        parts[1] = parts[2];
    } else if (np != 2) {
        return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                             "%s: want raw:PATH:WxHxD:TYPE[:SX,SY,SZ]", spec);
    }
    /* parts[0] = type, parts[1] = dims, buf = path */
    x1 = strchr(parts[1], 'x');
    x2 = x1 ? strchr(x1 + 1, 'x') : NULL;
    if (!x1 || !x2)
        return vdi__enc_fail(err, VDI_ENC_ERR_HEADER, "%s: field 'size': want WxHxD", spec);
    *x1 = *x2 = '\0';
    if (!parse_u32(parts[1], &dim[0]) || !parse_u32(x1 + 1, &dim[1]) ||
        !parse_u32(x2 + 1, &dim[2]))
        return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                             "%s: field 'size': want three positive integers", spec);
    if (!*buf)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "%s: no path", spec);
    if (st) {
        vdi_volume_limits l;
        vdi__limits_resolve(&l, lim);
        if (type_code(parts[0]) < 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                 "%s: field 'type': '%s' is not u8, i16, u16 or f32", buf,
                                 parts[0]);
        if (strlen(buf) >= sizeof st->path)
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "%s: path too long", spec);
        strcpy(st->path, buf);
        st->offset = 0;
        st->type = type_code(parts[0]);
        st->big_endian = 0;
        memcpy(st->dim, dim, sizeof dim);
        st->spacing[0] = spp ? spp[0] : 1.0;
        st->spacing[1] = spp ? spp[1] : 1.0;
        st->spacing[2] = spp ? spp[2] : 1.0;
        l.max_voxels = UINT64_MAX;   /* bounds the brick, not the whole (nrrd.c) */
        return vdi__check_dims(dim, &l, buf, "size", err);
    }
    return vdi_volume_read_raw(buf, dim, parts[0], spp, lim, out, err);
}

vdi_enc_result vdi_volume_load(const char *input, const vdi_volume_limits *lim,
                               vdi_volume **out, vdi_enc_error *err)
{
    return vdi__volume_locate(input, lim, NULL, out, err);
}

vdi_enc_result vdi__volume_locate(const char *input, const vdi_volume_limits *lim,
                                  vdi__stored *st, vdi_volume **out, vdi_enc_error *err)
{
    if (!input || !out)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "no input");
    *out = NULL;
    if (st)
        st->path[0] = '\0';
    if (strncmp(input, "phantom:", 8) == 0) {
        const char *name = input + 8, *colon = strchr(name, ':');
        size_t len = colon ? (size_t)(colon - name) : strlen(name);
        uint32_t n = 0;
        vdi_phantom kind;
        if (len == 11 && strncmp(name, "shepp-logan", len) == 0) {
            kind = VDI_PHANTOM_SHEPP_LOGAN;
            n = 128;
        } else if (len == 14 && strncmp(name, "marschner-lobb", len) == 0) {
            kind = VDI_PHANTOM_MARSCHNER_LOBB;
            n = 64;
        } else {
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                                 "%s: unknown phantom (shepp-logan, marschner-lobb)", input);
        }
        if (colon && (!parse_u32(colon + 1, &n) || n < 2 || n > 1024))
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                                 "%s: phantom size must be an integer in 2..1024", input);
        return vdi_volume_phantom(kind, n, out, err);
    }
    if (strncmp(input, "raw:", 4) == 0)
        return load_raw_spec(input, lim, st, out, err);
    if (ends_with(input, ".nrrd") || ends_with(input, ".nhdr"))
        return vdi__nrrd_read(input, lim, st, out, err);
    if (ends_with(input, ".nii") || ends_with(input, ".nii.gz"))
        return vdi_volume_read_nifti(input, lim, out, err);
    return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                         "%s: unknown input kind (.nrrd, .nhdr, .nii, .nii.gz, raw:, phantom:)",
                         input);
}
