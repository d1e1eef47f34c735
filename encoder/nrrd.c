/* nrrd.c — NRRD reader (http://teem.sourceforge.net/nrrd/format.html):
 * attached .nrrd and detached .nhdr headers, raw and gzip encodings, types
 * uchar, short, ushort and float, 3 dimensions, spacing from `spacings` or
 * the lengths of the `space directions` vectors (a rotation in the
 * directions is ignored: the volume is axis-aligned in world space). */
#include "reader.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

typedef struct nrrd_hdr {
    int type;              /* 0 u8, 1 i16, 2 u16, 3 f32; -1 unset */
    int dimension;
    uint32_t dim[3];
    int have_sizes;
    double spacing[3];
    int have_spacing;
    int encoding;          /* 0 raw, 1 gzip; -1 unset */
    int endian;            /* 0 little, 1 big; -1 unset */
    long byte_skip;
    char data_file[1024];
} nrrd_hdr;

static char *trim(char *s)
{
    char *e;
    while (*s == ' ' || *s == '\t')
        s++;
    e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n'))
        *--e = '\0';
    return s;
}

static int parse_type(const char *v)
{
    static const struct { const char *name; int code; } types[] = {
        { "uchar", 0 }, { "unsigned char", 0 }, { "uint8", 0 }, { "uint8_t", 0 },
        { "short", 1 }, { "short int", 1 }, { "signed short", 1 },
        { "signed short int", 1 }, { "int16", 1 }, { "int16_t", 1 },
        { "ushort", 2 }, { "unsigned short", 2 }, { "unsigned short int", 2 },
        { "uint16", 2 }, { "uint16_t", 2 }, { "float", 3 },
    };
    size_t i;
    for (i = 0; i < sizeof types / sizeof types[0]; i++)
        if (strcmp(v, types[i].name) == 0)
            return types[i].code;
    return -1;
}

/* Three positive numbers separated by blanks. */
static int parse_spacings(const char *v, double sp[3])
{
    char *e;
    int i;
    for (i = 0; i < 3; i++) {
        sp[i] = strtod(v, &e);
        if (e == v || !(sp[i] > 0.0) || !isfinite(sp[i]))
            return 0;
        v = e;
    }
    while (*v == ' ' || *v == '\t')
        v++;
    return *v == '\0';
}

/* "(a,b,c) (d,e,f) (g,h,i)": spacing = length of each vector. */
static int parse_directions(const char *v, double sp[3])
{
    int i, j;
    for (i = 0; i < 3; i++) {
        double c[3], len2 = 0.0;
        char *e;
        while (*v == ' ' || *v == '\t')
            v++;
        if (*v++ != '(')
            return 0;
        for (j = 0; j < 3; j++) {
            c[j] = strtod(v, &e);
            if (e == v || !isfinite(c[j]))
                return 0;
            v = e;
            while (*v == ' ')
                v++;
            if (*v++ != (j < 2 ? ',' : ')'))
                return 0;
            len2 += c[j] * c[j];
        }
        sp[i] = sqrt(len2);
        if (!(sp[i] > 0.0) || !isfinite(sp[i]))
            return 0;
    }
    while (*v == ' ' || *v == '\t')
        v++;
    return *v == '\0';
}

static vdi_enc_result bad(vdi_enc_error *err, const char *file, const char *field,
                          const char *why)
{
    return vdi__enc_fail(err, VDI_ENC_ERR_HEADER, "%s: field '%s': %s", file, field, why);
}

static vdi_enc_result parse_field(nrrd_hdr *h, char *key, char *val,
                                  const char *file, vdi_enc_error *err)
{
    if (strcmp(key, "type") == 0) {
        h->type = parse_type(val);
        if (h->type < 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field 'type': '%s' is not uchar, short, ushort or float",
                                 file, val);
    } else if (strcmp(key, "dimension") == 0) {
        char *e;
        long d = strtol(val, &e, 10);
        if (e == val || *e)
            return bad(err, file, key, "not an integer");
        if (d != 3)
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field 'dimension': %ld (only 3 is read)", file, d);
        h->dimension = 3;
    } else if (strcmp(key, "sizes") == 0) {
        char *p = val, *e;
        int i;
        for (i = 0; i < 3; i++) {
            unsigned long long v;
            while (*p == ' ' || *p == '\t')
                p++;
            if (!isdigit((unsigned char)*p))
                return bad(err, file, key, "want three positive integers");
            v = strtoull(p, &e, 10);
            if (v == 0 || v > 0xFFFFFFFFull)
                return bad(err, file, key, "a size is 0 or too large");
            h->dim[i] = (uint32_t)v;
            p = e;
        }
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p)
            return bad(err, file, key, "more than three sizes");
        h->have_sizes = 1;
    } else if (strcmp(key, "spacings") == 0) {
        if (!parse_spacings(val, h->spacing))
            return bad(err, file, key, "want three positive numbers");
        h->have_spacing = 1;
    } else if (strcmp(key, "space directions") == 0) {
        if (!parse_directions(val, h->spacing))
            return bad(err, file, key, "want three non-zero vectors (x,y,z)");
        h->have_spacing = 1;
    } else if (strcmp(key, "encoding") == 0) {
        if (strcmp(val, "raw") == 0)
            h->encoding = 0;
        else if (strcmp(val, "gzip") == 0 || strcmp(val, "gz") == 0)
            h->encoding = 1;
        else
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field 'encoding': '%s' (only raw and gzip are read)",
                                 file, val);
    } else if (strcmp(key, "endian") == 0) {
        if (strcmp(val, "little") == 0)
            h->endian = 0;
        else if (strcmp(val, "big") == 0)
            h->endian = 1;
        else
            return bad(err, file, key, "want little or big");
    } else if (strcmp(key, "byte skip") == 0) {
        char *e;
        long v = strtol(val, &e, 10);
        if (e == val || *e || v < 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field 'byte skip': want an integer >= 0", file);
        h->byte_skip = v;
    } else if (strcmp(key, "data file") == 0 || strcmp(key, "datafile") == 0) {
        if (strncmp(val, "LIST", 4) == 0 || strchr(val, '%'))
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field '%s': only a single data file is read", file, key);
        if (strlen(val) >= sizeof h->data_file || !*val)
            return bad(err, file, key, "empty or too long");
        strcpy(h->data_file, val);
    } else if (strcmp(key, "line skip") == 0 || strcmp(key, "lineskip") == 0) {
        if (strcmp(val, "0") != 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field '%s': only 0 is read", file, key);
    }
    /* Other fields (space, space origin, kinds, content, ...) do not change
     * how the voxels are read. */
    return VDI_ENC_OK;
}

/* Inflates exactly `size` bytes (gzip or zlib) from f. */
static vdi_enc_result inflate_file(FILE *f, unsigned char *out, size_t size,
                                   const char *file, vdi_enc_error *err)
{
    unsigned char in[1 << 16];
    z_stream z;
    int zr = Z_OK;
    memset(&z, 0, sizeof z);
    if (inflateInit2(&z, 15 + 32) != Z_OK)
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: zlib init failed", file);
    z.next_out = out;
    z.avail_out = 0;
    while (size > 0 || z.avail_out > 0) {
        /* avail_out is a uInt: feed the output in pieces below 1 GiB. */
        if (z.avail_out == 0) {
            size_t piece = size < (1u << 30) ? size : (1u << 30);
            z.avail_out = (uInt)piece;
            size -= piece;
        }
        if (z.avail_in == 0) {
            size_t n = fread(in, 1, sizeof in, f);
            if (n == 0) {
                inflateEnd(&z);
                return vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                                     "%s: data: gzip stream ends before all voxels", file);
            }
            z.next_in = in;
            z.avail_in = (uInt)n;
        }
        zr = inflate(&z, Z_NO_FLUSH);
        if (zr == Z_STREAM_END && (size > 0 || z.avail_out > 0)) {
            inflateEnd(&z);
            return vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                                 "%s: data: gzip stream holds fewer bytes than 'sizes' says", file);
        }
        if (zr != Z_OK && zr != Z_STREAM_END) {
            inflateEnd(&z);
            return vdi__enc_fail(err, VDI_ENC_ERR_DATA, "%s: data: corrupt gzip stream (%s)",
                                 file, z.msg ? z.msg : "zlib error");
        }
        if (zr == Z_STREAM_END)
            break;
    }
    inflateEnd(&z);
    return VDI_ENC_OK;
}

vdi_enc_result vdi_volume_read_nrrd(const char *path, const vdi_volume_limits *lim,
                                    vdi_volume **out, vdi_enc_error *err)
{
    vdi_volume_limits l;
    nrrd_hdr h;
    FILE *f, *df = NULL;
    char line[4096];
    uint64_t hbytes = 0, n, bytes;
    int first = 1, ended = 0;
    vdi_enc_result r;
    vdi_volume *vol = NULL;
    unsigned char *raw = NULL;
    const char *dfile = path;
    char dpath[2048];

    if (!path || !out)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "nrrd: missing argument");
    *out = NULL;
    vdi__limits_resolve(&l, lim);
    memset(&h, 0, sizeof h);
    h.type = h.encoding = h.endian = -1;
    f = fopen(path, "rb");
    if (!f)
        return vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: cannot open", path);

    while (fgets(line, sizeof line, f)) {
        size_t len = strlen(line);
        char *s, *colon;
        hbytes += len;
        if (hbytes > l.max_header) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_LIMIT, "%s: header longer than %llu bytes",
                              path, (unsigned long long)l.max_header);
            goto done;
        }
        if (len == sizeof line - 1 && line[len - 1] != '\n') {
            r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER, "%s: header line too long", path);
            goto done;
        }
        if (first) {
            first = 0;
            if (strncmp(line, "NRRD000", 7) != 0 || line[7] < '1' || line[7] > '5') {
                r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                  "%s: field 'magic': not a NRRD file (want NRRD0001..NRRD0005)",
                                  path);
                goto done;
            }
            continue;
        }
        s = trim(line);
        if (*s == '\0') {
            ended = 1;   /* the blank line: attached data follows */
            break;
        }
        if (*s == '#')
            continue;
        if (strstr(s, ":="))
            continue;    /* key/value pairs carry no geometry */
        colon = strstr(s, ": ");
        if (!colon) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER, "%s: header line '%.40s' has no ': '",
                              path, s);
            goto done;
        }
        *colon = '\0';
        r = parse_field(&h, trim(s), trim(colon + 2), path, err);
        if (r != VDI_ENC_OK)
            goto done;
    }
    if (first) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER, "%s: field 'magic': empty file", path);
        goto done;
    }
    if (h.type < 0) { r = bad(err, path, "type", "missing"); goto done; }
    if (h.dimension != 3) { r = bad(err, path, "dimension", "missing"); goto done; }
    if (!h.have_sizes) { r = bad(err, path, "sizes", "missing"); goto done; }
    if (h.encoding < 0) { r = bad(err, path, "encoding", "missing"); goto done; }
    if (h.endian < 0 && vdi__voxel_size(h.type) > 1) {
        r = bad(err, path, "endian", "missing (required for multi-byte types)");
        goto done;
    }
    if (!h.have_spacing)
        h.spacing[0] = h.spacing[1] = h.spacing[2] = 1.0;
    r = vdi__check_dims(h.dim, &l, path, "sizes", err);
    if (r != VDI_ENC_OK)
        goto done;

    if (h.data_file[0]) {
        /* Detached: relative to the header's folder. */
        const char *slash = strrchr(path, '/');
        if (h.data_file[0] != '/' && slash) {
            size_t dl = (size_t)(slash - path) + 1;
            if (dl + strlen(h.data_file) >= sizeof dpath) {
                r = bad(err, path, "data file", "path too long");
                goto done;
            }
            memcpy(dpath, path, dl);
            strcpy(dpath + dl, h.data_file);
        } else {
            strcpy(dpath, h.data_file);
        }
        dfile = dpath;
        df = fopen(dpath, "rb");
        if (!df) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: field 'data file': cannot open '%s'",
                              path, dpath);
            goto done;
        }
    } else if (!ended) {
        r = bad(err, path, "data file", "missing, and no blank line before attached data");
        goto done;
    }
    if (h.byte_skip > 0 && fseek(df ? df : f, h.byte_skip, SEEK_CUR) != 0) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED, "%s: field 'byte skip': past the end",
                          path);
        goto done;
    }

    r = vdi_volume_create(h.dim, h.spacing, &l, &vol, err);
    if (r != VDI_ENC_OK)
        goto done;
    n = (uint64_t)h.dim[0] * h.dim[1] * h.dim[2];
    if (h.encoding == 0) {
        r = vdi__read_voxels(df ? df : f, vol, h.type, h.endian == 1, dfile, err);
        if (r != VDI_ENC_OK)
            goto done;
    } else {
        r = vdi__alloc_stored_voxels(n, h.type, path, &raw, &bytes, err);
        if (r != VDI_ENC_OK)
            goto done;
        r = inflate_file(df ? df : f, raw, (size_t)bytes, dfile, err);
        if (r != VDI_ENC_OK)
            goto done;
        vdi__convert_voxels(raw, n, h.type, h.endian == 1, vol->data);
    }
    vdi_volume_update_range(vol);
    *out = vol;
    vol = NULL;
    r = VDI_ENC_OK;
done:
    free(raw);
    vdi_volume_destroy(vol);
    if (df)
        fclose(df);
    fclose(f);
    return r;
}
