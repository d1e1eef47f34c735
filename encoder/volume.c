/* volume.c — the INPUT dispatch of ../shared/CLI.md (vdi_volume_load:
 * a file by its suffix to nrrd.c or nifti.c, raw:, phantom:), the raw
 * reader and the built-in phantoms. What the readers share is in reader.c,
 * beneath the readers and this file. */
#include "reader.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- raw --------------------------------------------------------------- */

static int type_code(const char *t)
{
    if (strcmp(t, "u8") == 0) return 0;
    if (strcmp(t, "i16") == 0) return 1;
    if (strcmp(t, "u16") == 0) return 2;
    if (strcmp(t, "f32") == 0) return 3;
    return -1;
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
        r = vdi__read_voxels(f, vol->data, (uint64_t)dim[0] * dim[1] * dim[2], tc, 0, path,
                             err);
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
        memset(st, 0, sizeof *st);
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
    if (ends_with(input, ".nii") || ends_with(input, ".nii.gz") || ends_with(input, ".hdr") ||
        ends_with(input, ".hdr.gz"))
        return vdi_volume_read_nifti(input, lim, out, err);
    return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                         "%s: unknown input kind (.nrrd, .nhdr, .nii, .nii.gz, .hdr, raw:, "
                         "phantom:)",
                         input);
}
