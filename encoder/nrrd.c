/* nrrd.c — NRRD reader (http://teem.sourceforge.net/nrrd/format.html, the
 * fields of NRRD0001..NRRD0005): attached .nrrd and detached .nhdr headers
 * (one data file, a LIST of them or a printf pattern, each checked as
 * #16 says), every scalar type (int8 ... uint64, float, double in all the
 * spellings of the format), the encodings raw, gzip, bzip2, ascii/text and
 * hex, either endian, `line skip` and `byte skip` (-1 too), 3 spatial axes
 * among up to 16 (the others of size 1), the spacing from `spacings` or
 * `space directions`, and an axis-aligned orientation (flips, permutations)
 * reordered into index order (reader.c); an oblique one is refused.
 * `sample units: HU` marks the values as Hounsfield units. The voxels are
 * decoded in slabs: no buffer of the stored bytes is allocated. */
#define _XOPEN_SOURCE 700 /* realpath (POSIX.1-2008, XSI) */
#include "reader.h"

#ifndef VDI_NO_BZIP2 /* the WebAssembly build (samples/web) has no libbz2 */
#include <bzlib.h>
#endif
#include <ctype.h>
#include <fcntl.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#include <zlib.h>

enum { MAX_AXES = 16 };
enum { ENC_RAW, ENC_GZIP, ENC_BZIP2, ENC_ASCII, ENC_HEX };

typedef struct nrrd_hdr {
    int type;                  /* VDI__U8 ...; -1 unset */
    int dimension;             /* 0 unset */
    uint64_t size[MAX_AXES];
    int nsizes;
    double spacing[MAX_AXES];  /* NaN: none given for that axis */
    int have_spacing;
    double dir[MAX_AXES][3];
    int dir_none[MAX_AXES];    /* `none` in space directions */
    int have_dirs;
    int space_dim;             /* from `space` or `space dimension`; 0 unset */
    int spatial[MAX_AXES];     /* 0: a non-spatial kind (vector, colour ...) */
    int encoding;              /* ENC_*; -1 unset */
    int endian;                /* 0 little, 1 big; -1 unset */
    long long line_skip, byte_skip;
    int hu;                    /* sample units: HU */
    /* Data files: one name; or the names of a LIST (in `names`, NUL
     * separated); or a pattern with min, max, step. */
    char data_file[1024];
    int list;
    char *names;
    size_t names_len, names_cap;
    long long fmt_min, fmt_max, fmt_step;
    int is_fmt, subdim;        /* subdim 0: dimension - 1 */
    uint64_t nfiles;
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

static vdi_enc_result bad(vdi_enc_error *err, const char *file, const char *field,
                          const char *why)
{
    return vdi__enc_fail(err, VDI_ENC_ERR_HEADER, "%s: field '%s': %s", file, field, why);
}

static int parse_type(const char *v)
{
    static const struct { const char *name; int code; } types[] = {
        { "signed char", VDI__I8 }, { "int8", VDI__I8 }, { "int8_t", VDI__I8 },
        { "uchar", VDI__U8 }, { "unsigned char", VDI__U8 }, { "uint8", VDI__U8 },
        { "uint8_t", VDI__U8 },
        { "short", VDI__I16 }, { "short int", VDI__I16 }, { "signed short", VDI__I16 },
        { "signed short int", VDI__I16 }, { "int16", VDI__I16 }, { "int16_t", VDI__I16 },
        { "ushort", VDI__U16 }, { "unsigned short", VDI__U16 },
        { "unsigned short int", VDI__U16 }, { "uint16", VDI__U16 }, { "uint16_t", VDI__U16 },
        { "int", VDI__I32 }, { "signed int", VDI__I32 }, { "int32", VDI__I32 },
        { "int32_t", VDI__I32 },
        { "uint", VDI__U32 }, { "unsigned int", VDI__U32 }, { "uint32", VDI__U32 },
        { "uint32_t", VDI__U32 },
        { "longlong", VDI__I64 }, { "long long", VDI__I64 }, { "long long int", VDI__I64 },
        { "signed long long", VDI__I64 }, { "signed long long int", VDI__I64 },
        { "int64", VDI__I64 }, { "int64_t", VDI__I64 },
        { "ulonglong", VDI__U64 }, { "unsigned long long", VDI__U64 },
        { "unsigned long long int", VDI__U64 }, { "uint64", VDI__U64 },
        { "uint64_t", VDI__U64 },
        { "float", VDI__F32 }, { "double", VDI__F64 },
    };
    size_t i;
    for (i = 0; i < sizeof types / sizeof types[0]; i++)
        if (strcasecmp(v, types[i].name) == 0)
            return types[i].code;
    return -1;
}

/* A kind that is one sample of a spatial domain (or says nothing). Teem
 * reads the names of types, encodings, endians, spaces and kinds in any
 * case (and writes "ASCII"), so this reader does too. */
static int kind_is_spatial(const char *k, size_t n)
{
    static const char *const spatial[] = { "domain", "space", "time", "???", "none",
                                           "scalar" };
    size_t i;
    for (i = 0; i < sizeof spatial / sizeof spatial[0]; i++)
        if (strlen(spatial[i]) == n && strncasecmp(k, spatial[i], n) == 0)
            return 1;
    return 0;
}

static const char *skip_blank(const char *v)
{
    while (*v == ' ' || *v == '\t')
        v++;
    return v;
}

/* `dimension` numbers (NaN allowed, as teem writes for non-spatial axes). */
static int parse_spacings(const char *v, int dimension, double *sp)
{
    char *e;
    int i;
    for (i = 0; i < dimension; i++) {
        v = skip_blank(v);
        sp[i] = strtod(v, &e);
        if (e == v || (!isnan(sp[i]) && (!(sp[i] > 0.0) || !isfinite(sp[i]))))
            return 0;
        v = e;
    }
    return *skip_blank(v) == '\0';
}

/* "(a,b,c) none (d,e,f) ...": one vector of space_dim components or `none`
 * per axis. */
static int parse_directions(const char *v, nrrd_hdr *h)
{
    int i, j;
    for (i = 0; i < h->dimension; i++) {
        char *e;
        v = skip_blank(v);
        if (strncmp(v, "none", 4) == 0) {
            h->dir_none[i] = 1;
            v += 4;
            continue;
        }
        if (*v++ != '(')
            return 0;
        for (j = 0; j < h->space_dim; j++) {
            double c;
            v = skip_blank(v);
            c = strtod(v, &e);
            if (e == v || !isfinite(c))
                return 0;
            if (j < 3)
                h->dir[i][j] = c;
            v = skip_blank(e);
            if (*v++ != (j + 1 < h->space_dim ? ',' : ')'))
                return 0;
        }
    }
    return *skip_blank(v) == '\0';
}

static int parse_ll(const char *v, long long *out)
{
    char *e;
    long long x;
    v = skip_blank(v);
    x = strtoll(v, &e, 10);
    if (e == v || *skip_blank(e))
        return 0;
    *out = x;
    return 1;
}

static int space_dimension(const char *v)
{
    static const struct { const char *name; int dim; } spaces[] = {
        { "right-anterior-superior", 3 }, { "RAS", 3 }, { "left-anterior-superior", 3 },
        { "LAS", 3 }, { "left-posterior-superior", 3 }, { "LPS", 3 },
        { "scanner-xyz", 3 }, { "3D-right-handed", 3 }, { "3D-left-handed", 3 },
        { "right-anterior-superior-time", 4 }, { "RAST", 4 },
        { "left-anterior-superior-time", 4 }, { "LAST", 4 },
        { "left-posterior-superior-time", 4 }, { "LPST", 4 },
        { "scanner-xyz-time", 4 }, { "3D-right-handed-time", 4 },
        { "3D-left-handed-time", 4 },
    };
    size_t i;
    for (i = 0; i < sizeof spaces / sizeof spaces[0]; i++)
        if (strcasecmp(v, spaces[i].name) == 0)
            return spaces[i].dim;
    return 0;
}

static int append_name(nrrd_hdr *h, const char *name)
{
    size_t n = strlen(name) + 1;
    if (h->names_len + n > h->names_cap) {
        size_t cap = h->names_cap ? 2 * h->names_cap : 1024;
        char *p;
        while (cap < h->names_len + n)
            cap *= 2;
        p = (char *)realloc(h->names, cap);
        if (!p)
            return 0;
        h->names = p;
        h->names_cap = cap;
    }
    memcpy(h->names + h->names_len, name, n);
    h->names_len += n;
    h->nfiles++;
    return 1;
}

/* "data file: NAME", "data file: LIST [SUBDIM]" or
 * "data file: PATTERN MIN MAX STEP [SUBDIM]" (PATTERN with one %d). */
static vdi_enc_result parse_data_file(nrrd_hdr *h, const char *key, char *val,
                                      const char *file, vdi_enc_error *err)
{
    char *words[6];
    int nw = 0;
    char *p = val;
    long long sub = 0;
    if (!*val || strlen(val) >= sizeof h->data_file)
        return bad(err, file, key, "empty or too long");
    if (strncmp(val, "LIST", 4) == 0 && (val[4] == '\0' || val[4] == ' ')) {
        if (val[4] && (!parse_ll(val + 4, &sub) || sub < 1 || sub > MAX_AXES))
            return bad(err, file, key, "LIST wants at most a sub-dimension >= 1");
        h->list = 1;
        h->subdim = (int)sub;
        return VDI_ENC_OK;
    }
    if (!strchr(val, '%')) {
        strcpy(h->data_file, val);
        return VDI_ENC_OK;
    }
    while (*p && nw < 6) {
        p = (char *)skip_blank(p);
        if (!*p)
            break;
        words[nw++] = p;
        while (*p && *p != ' ' && *p != '\t')
            p++;
        if (*p)
            *p++ = '\0';
    }
    if (nw < 4 || nw > 5 || !parse_ll(words[1], &h->fmt_min) ||
        !parse_ll(words[2], &h->fmt_max) || !parse_ll(words[3], &h->fmt_step) ||
        h->fmt_step == 0 || (nw == 5 && (!parse_ll(words[4], &sub) || sub < 1 ||
                                          sub > MAX_AXES)))
        return bad(err, file, key, "a pattern wants 'PATTERN MIN MAX STEP [SUBDIM]'");
    {
        /* The pattern: one %d (with flags and width), no other conversion. */
        const char *q = strchr(words[0], '%');
        q++;
        while (*q == '0' || *q == '-' || *q == '+' || *q == ' ')
            q++;
        if (isdigit((unsigned char)*q))
            q++;
        if (isdigit((unsigned char)*q))
            q++;   /* a width of at most two digits */
        if ((*q != 'd' && *q != 'i') || strchr(q, '%'))
            return bad(err, file, key, "a pattern wants exactly one %d (width < 100)");
    }
    if (h->fmt_min < INT_MIN || h->fmt_min > INT_MAX || h->fmt_max < INT_MIN ||
        h->fmt_max > INT_MAX)
        return bad(err, file, key, "the pattern's MIN and MAX must be int");
    if ((h->fmt_max - h->fmt_min) / h->fmt_step < 0)
        return bad(err, file, key, "the pattern's STEP does not lead from MIN to MAX");
    strcpy(h->data_file, words[0]);
    h->is_fmt = 1;
    h->subdim = (int)sub;
    h->nfiles = (uint64_t)((h->fmt_max - h->fmt_min) / h->fmt_step) + 1;
    return VDI_ENC_OK;
}

static vdi_enc_result parse_field(nrrd_hdr *h, char *key, char *val,
                                  const char *file, vdi_enc_error *err)
{
    int needs_dim = strcmp(key, "sizes") == 0 || strcmp(key, "spacings") == 0 ||
                    strcmp(key, "space directions") == 0 || strcmp(key, "kinds") == 0;
    if (needs_dim && !h->dimension)
        return bad(err, file, key, "comes before 'dimension'");
    if (strcmp(key, "type") == 0) {
        h->type = parse_type(val);
        if (h->type < 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field 'type': '%s' is not a scalar type of NRRD "
                                 "(int8 ... uint64, float, double)", file, val);
    } else if (strcmp(key, "dimension") == 0) {
        long long d;
        if (!parse_ll(val, &d))
            return bad(err, file, key, "not an integer");
        if (d < 3 || d > MAX_AXES)
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field 'dimension': %lld (3 spatial axes are read, "
                                 "among at most %d)", file, d, MAX_AXES);
        h->dimension = (int)d;
    } else if (strcmp(key, "sizes") == 0) {
        const char *p = val;
        char *e;
        for (h->nsizes = 0; *(p = skip_blank(p)); h->nsizes++) {
            unsigned long long v;
            if (h->nsizes == h->dimension || !isdigit((unsigned char)*p))
                return bad(err, file, key, "want one positive integer per axis");
            v = strtoull(p, &e, 10);
            if (v == 0 || v > 0xFFFFFFFFull)
                return bad(err, file, key, "a size is 0 or too large");
            h->size[h->nsizes] = v;
            p = e;
        }
        if (h->nsizes != h->dimension)
            return bad(err, file, key, "want one positive integer per axis");
    } else if (strcmp(key, "spacings") == 0) {
        if (!parse_spacings(val, h->dimension, h->spacing))
            return bad(err, file, key, "want one positive number (or nan) per axis");
        h->have_spacing = 1;
    } else if (strcmp(key, "space") == 0) {
        h->space_dim = space_dimension(val);
        if (!h->space_dim)
            return bad(err, file, key, "not a space the format names");
    } else if (strcmp(key, "space dimension") == 0) {
        long long d;
        if (!parse_ll(val, &d) || d < 1 || d > 16)
            return bad(err, file, key, "want an integer in 1..16");
        h->space_dim = (int)d;
    } else if (strcmp(key, "space directions") == 0) {
        if (!h->space_dim)
            return bad(err, file, key, "comes before 'space' or 'space dimension'");
        if (h->space_dim != 3)
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field 'space directions': a space of %d dimensions "
                                 "(3 are read)", file, h->space_dim);
        if (!parse_directions(val, h))
            return bad(err, file, key, "want one vector (x,y,z) or 'none' per axis");
        h->have_dirs = 1;
    } else if (strcmp(key, "kinds") == 0) {
        const char *p = val;
        int i;
        for (i = 0; i < h->dimension; i++) {
            size_t n;
            p = skip_blank(p);
            n = strcspn(p, " \t");
            if (n == 0)
                return bad(err, file, key, "want one kind per axis");
            h->spatial[i] = kind_is_spatial(p, n);
            p += n;
        }
        if (*skip_blank(p))
            return bad(err, file, key, "want one kind per axis");
    } else if (strcmp(key, "encoding") == 0) {
        if (strcasecmp(val, "raw") == 0)
            h->encoding = ENC_RAW;
        else if (strcasecmp(val, "gzip") == 0 || strcasecmp(val, "gz") == 0)
            h->encoding = ENC_GZIP;
        else if (strcasecmp(val, "bzip2") == 0 || strcasecmp(val, "bz2") == 0)
#ifdef VDI_NO_BZIP2
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field 'encoding': bzip2, and this build has no libbz2",
                                 file);
#else
            h->encoding = ENC_BZIP2;
#endif
        else if (strcasecmp(val, "ascii") == 0 || strcasecmp(val, "text") == 0 ||
                 strcasecmp(val, "txt") == 0)
            h->encoding = ENC_ASCII;
        else if (strcasecmp(val, "hex") == 0)
            h->encoding = ENC_HEX;
        else
            return vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                                 "%s: field 'encoding': '%s' (raw, gzip, bzip2, ascii and "
                                 "hex are read)", file, val);
    } else if (strcmp(key, "endian") == 0) {
        if (strcasecmp(val, "little") == 0)
            h->endian = 0;
        else if (strcasecmp(val, "big") == 0)
            h->endian = 1;
        else
            return bad(err, file, key, "want little or big");
    } else if (strcmp(key, "byte skip") == 0 || strcmp(key, "byteskip") == 0) {
        if (!parse_ll(val, &h->byte_skip) || h->byte_skip < -1)
            return bad(err, file, key, "want an integer >= -1");
    } else if (strcmp(key, "line skip") == 0 || strcmp(key, "lineskip") == 0) {
        if (!parse_ll(val, &h->line_skip) || h->line_skip < 0)
            return bad(err, file, key, "want an integer >= 0");
    } else if (strcmp(key, "data file") == 0 || strcmp(key, "datafile") == 0) {
        return parse_data_file(h, key, val, file, err);
    } else if (strcmp(key, "sample units") == 0 || strcmp(key, "sampleunits") == 0) {
        h->hu = strcasecmp(val, "HU") == 0 || strcasecmp(val, "hounsfield") == 0 ||
                strcasecmp(val, "hounsfield units") == 0;
    }
    /* Other fields (space origin, content, centers, units, ...) do not
     * change how the voxels are read or where they lie. */
    return VDI_ENC_OK;
}

/* One header line into buf (NUL-terminated, with its '\n'), reading byte by
 * byte so that every byte counts against the header limit: 1 line, 0 end
 * of file, -1 a NUL byte (it would hide the rest of the line from strlen),
 * -2 a line longer than buf. *len: the bytes read. */
static int read_line(FILE *f, char *buf, size_t cap, size_t *len)
{
    int ch;
    *len = 0;
    while ((ch = getc(f)) != EOF) {
        if (ch == '\0')
            return -1;
        if (*len + 1 >= cap)
            return -2;
        buf[(*len)++] = (char)ch;
        if (ch == '\n')
            break;
    }
    buf[*len] = '\0';
    return *len > 0;
}

/* The detached data file (#16): relative to the header's folder; by
 * default it must resolve (symbolic links too) to a regular file in or
 * below that folder. It is opened without blocking and checked with fstat
 * on the descriptor, so a FIFO or a device is refused, not waited on. */
static vdi_enc_result open_data_file(const char *path, const char *name,
                                     const vdi_volume_limits *l, char *dpath, size_t cap,
                                     FILE **out, vdi_enc_error *err)
{
    const char *slash = strrchr(path, '/');
    char *dir_real = NULL, *file_real = NULL;
    struct stat st;
    int fd = -1, fl;
    vdi_enc_result r = VDI_ENC_OK;
    size_t dl = slash ? (size_t)(slash - path) + 1 : 0;
    *out = NULL;
    if (name[0] == '/' && !l->data_file_anywhere)
        return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                             "%s: field 'data file': '%s' is an absolute path; a detached "
                             "data file must lie in or below the header's folder", path, name);
    if (name[0] == '/')
        dl = 0;
    if (dl + strlen(name) >= cap)
        return bad(err, path, "data file", "path too long");
    memcpy(dpath, path, dl);
    strcpy(dpath + dl, name);
    if (!l->data_file_anywhere) {
        char dir[2048];
        size_t n;
        if (dl) {
            memcpy(dir, path, dl);
            dir[dl] = '\0';
        } else {
            strcpy(dir, ".");
        }
        dir_real = realpath(dir, NULL);
        file_real = realpath(dpath, NULL);
        if (!dir_real || !file_real) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: field 'data file': cannot open '%s'",
                              path, dpath);
            goto out;
        }
        n = strlen(dir_real);
        if (strncmp(file_real, dir_real, n) != 0 ||
            (file_real[n] != '/' && !(n == 1 && dir_real[0] == '/'))) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                              "%s: field 'data file': '%s' resolves to '%s', outside the "
                              "header's folder '%s'", path, name, file_real, dir_real);
            goto out;
        }
    }
    fd = open(dpath, O_RDONLY | O_NONBLOCK);
    if (fd < 0) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: field 'data file': cannot open '%s'",
                          path, dpath);
        goto out;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                          "%s: field 'data file': '%s' is not a regular file (a FIFO, "
                          "device or directory is never read)", path, dpath);
        goto out;
    }
    fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) != 0 || !(*out = fdopen(fd, "rb"))) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: field 'data file': cannot read '%s'",
                          path, dpath);
        goto out;
    }
    fd = -1;
out:
    if (fd >= 0)
        close(fd);
    free(dir_real);
    free(file_real);
    return r;
}

/* ---- the voxels -------------------------------------------------------- */

/* The stored bytes of one data file, decoded: raw, gzip (or zlib), bzip2
 * or hex. */
typedef struct byte_src {
    FILE *f;
    int enc, ended;
    z_stream z;
#ifndef VDI_NO_BZIP2
    bz_stream bz;
#endif
    int z_on, bz_on;
    unsigned char in[1 << 16];
    const char *file;
} byte_src;

static vdi_enc_result src_open(byte_src *s, FILE *f, int enc, const char *file,
                               vdi_enc_error *err)
{
    memset(s, 0, sizeof *s);
    s->f = f;
    s->enc = enc;
    s->file = file;
    if (enc == ENC_GZIP) {
        if (inflateInit2(&s->z, 15 + 32) != Z_OK)
            return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: zlib init failed", file);
        s->z_on = 1;
    }
#ifndef VDI_NO_BZIP2
    if (enc == ENC_BZIP2) {
        if (BZ2_bzDecompressInit(&s->bz, 0, 0) != BZ_OK)
            return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: bzip2 init failed", file);
        s->bz_on = 1;
    }
#endif
    return VDI_ENC_OK;
}

static void src_close(byte_src *s)
{
    if (s->z_on)
        inflateEnd(&s->z);
#ifndef VDI_NO_BZIP2
    if (s->bz_on)
        BZ2_bzDecompressEnd(&s->bz);
#endif
}

static int hex_digit(int c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Up to n decoded bytes into out; *got < n only at the end of the data. */
static vdi_enc_result src_read(byte_src *s, unsigned char *out, size_t n, size_t *got,
                               vdi_enc_error *err)
{
    *got = 0;
    if (s->enc == ENC_RAW) {
        *got = fread(out, 1, n, s->f);
        return VDI_ENC_OK;
    }
    if (s->enc == ENC_HEX) {
        while (*got < n) {
            int c, hi, lo;
            do
                c = getc(s->f);
            while (c != EOF && isspace(c));
            if (c == EOF)
                return VDI_ENC_OK;
            hi = hex_digit(c);
            lo = hex_digit(getc(s->f));
            if (hi < 0 || lo < 0)
                return vdi__enc_fail(err, VDI_ENC_ERR_DATA,
                                     "%s: data: byte %llu is not two hex digits", s->file,
                                     (unsigned long long)*got);
            out[(*got)++] = (unsigned char)(hi << 4 | lo);
        }
        return VDI_ENC_OK;
    }
    while (*got < n && !s->ended) {
        size_t want = n - *got;
        /* avail_out is a 32-bit count: pieces below 1 GiB. */
        unsigned piece = (unsigned)(want < (1u << 30) ? want : (1u << 30)), left;
        int more;
        if (s->enc == ENC_GZIP) {
            int zr;
            if (s->z.avail_in == 0) {
                s->z.avail_in = (uInt)fread(s->in, 1, sizeof s->in, s->f);
                s->z.next_in = s->in;
            }
            more = s->z.avail_in > 0;
            s->z.next_out = out + *got;
            s->z.avail_out = piece;
            zr = inflate(&s->z, Z_NO_FLUSH);
            left = s->z.avail_out;
            if (zr == Z_STREAM_END)
                s->ended = 1;
            else if (zr != Z_OK && !(zr == Z_BUF_ERROR && !more))
                return vdi__enc_fail(err, VDI_ENC_ERR_DATA,
                                     "%s: data: corrupt gzip stream (%s)", s->file,
                                     s->z.msg ? s->z.msg : "zlib error");
        } else {
#ifndef VDI_NO_BZIP2
            int br;
            if (s->bz.avail_in == 0) {
                s->bz.avail_in = (unsigned)fread(s->in, 1, sizeof s->in, s->f);
                s->bz.next_in = (char *)s->in;
            }
            more = s->bz.avail_in > 0;
            s->bz.next_out = (char *)out + *got;
            s->bz.avail_out = piece;
            br = BZ2_bzDecompress(&s->bz);
            left = s->bz.avail_out;
            if (br == BZ_STREAM_END)
                s->ended = 1;
            else if (br != BZ_OK)
                return vdi__enc_fail(err, VDI_ENC_ERR_DATA,
                                     "%s: data: corrupt bzip2 stream (code %d)", s->file, br);
#else
            more = 0;   /* unreachable: parse_field refuses bzip2 */
            left = piece;
#endif
        }
        *got += piece - left;
        if (!more && left == piece)
            s->ended = 1;   /* the file ends inside the stream */
    }
    return VDI_ENC_OK;
}

/* `line skip` lines, then `byte skip` bytes of the file (raw, ascii, hex;
 * -1 for raw: the data are the file's last bytes), before any decoding. */
static vdi_enc_result skip_file(FILE *f, const nrrd_hdr *h, uint64_t bytes,
                                const char *file, vdi_enc_error *err)
{
    long long k;
    for (k = 0; k < h->line_skip; k++) {
        int c;
        while ((c = getc(f)) != EOF && c != '\n')
            ;
        if (c == EOF)
            return vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                                 "%s: field 'line skip': the file has fewer than %lld lines",
                                 file, h->line_skip);
    }
    if (h->byte_skip == -1) {
        struct stat sb;
        off_t at = ftello(f);
        if (h->encoding != ENC_RAW)
            return vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                                 "%s: field 'byte skip': -1 is only for raw data", file);
        if (at < 0 || fstat(fileno(f), &sb) != 0 || (uint64_t)sb.st_size < bytes ||
            (uint64_t)sb.st_size - bytes < (uint64_t)at ||
            fseeko(f, (off_t)((uint64_t)sb.st_size - bytes), SEEK_SET) != 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                                 "%s: field 'byte skip': -1, and the file holds fewer than "
                                 "the %llu bytes of the data", file, (unsigned long long)bytes);
    } else if (h->byte_skip > 0 && h->encoding != ENC_GZIP && h->encoding != ENC_BZIP2) {
        /* Read, not seeked: past the end must be noticed. */
        long long left = h->byte_skip;
        while (left > 0 && getc(f) != EOF)
            left--;
        if (left > 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                                 "%s: field 'byte skip': past the end", file);
    }
    return VDI_ENC_OK;
}

/* n numbers of the ascii encoding, separated by blanks or commas. */
static vdi_enc_result read_ascii(FILE *f, float *dst, uint64_t n, const char *file,
                                 vdi_enc_error *err)
{
    uint64_t i;
    for (i = 0; i < n; i++) {
        char tok[80], *e;
        size_t len = 0;
        double d;
        int c;
        while ((c = getc(f)) != EOF && (isspace(c) || c == ','))
            ;
        while (c != EOF && !isspace(c) && c != ',') {
            if (len + 1 >= sizeof tok)
                return vdi__enc_fail(err, VDI_ENC_ERR_DATA,
                                     "%s: data: value %llu is not a number", file,
                                     (unsigned long long)i);
            tok[len++] = (char)c;
            c = getc(f);
        }
        tok[len] = '\0';
        if (len == 0)
            return vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                                 "%s: data: %llu of %llu values present", file,
                                 (unsigned long long)i, (unsigned long long)n);
        d = strtod(tok, &e);
        if (*e)
            return vdi__enc_fail(err, VDI_ENC_ERR_DATA,
                                 "%s: data: value %llu ('%.20s') is not a number", file,
                                 (unsigned long long)i, tok);
        dst[i] = isfinite(d) && fabs(d) <= FLT_MAX ? (float)d : 0.0f;
    }
    return VDI_ENC_OK;
}

/* The n voxels of one data file, positioned after its header (attached)
 * or at its start (detached). */
static vdi_enc_result read_part(FILE *f, const nrrd_hdr *h, float *dst, uint64_t n,
                                const char *file, vdi_enc_error *err)
{
    enum { CHUNK = 1 << 16 };
    unsigned es = vdi__voxel_size(h->type);
    uint64_t done = 0, skip;
    unsigned char *buf;
    byte_src src;
    vdi_enc_result r = skip_file(f, h, n * es, file, err);
    if (r != VDI_ENC_OK)
        return r;
    if (h->encoding == ENC_ASCII)
        return read_ascii(f, dst, n, file, err);
    buf = (unsigned char *)malloc((size_t)CHUNK * es);
    if (!buf)
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: out of memory", file);
    r = src_open(&src, f, h->encoding, file, err);
    /* A compressed stream's byte skip counts decompressed bytes. */
    skip = h->encoding == ENC_GZIP || h->encoding == ENC_BZIP2
               ? (uint64_t)(h->byte_skip > 0 ? h->byte_skip : 0) : 0;
    while (r == VDI_ENC_OK && skip > 0) {
        size_t want = (size_t)(skip < (uint64_t)CHUNK * es ? skip : (uint64_t)CHUNK * es), got;
        r = src_read(&src, buf, want, &got, err);
        if (r == VDI_ENC_OK && got < want)
            r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                              "%s: field 'byte skip': past the end of the data", file);
        skip -= got;
    }
    while (r == VDI_ENC_OK && done < n) {
        size_t want = (size_t)(n - done < CHUNK ? n - done : CHUNK), got;
        r = src_read(&src, buf, want * es, &got, err);
        if (r != VDI_ENC_OK)
            break;
        vdi__convert_voxels(buf, got / es, h->type, h->endian == 1, dst + done);
        done += got / es;
        if (got < want * es)
            r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                              "%s: data: %llu of %llu voxels present", file,
                              (unsigned long long)done, (unsigned long long)n);
    }
    src_close(&src);
    free(buf);
    return r;
}

/* The name of data file k: the next of a LIST (*cursor walks h->names),
 * the pattern's k-th or the one name. */
static int data_file_name(const nrrd_hdr *h, uint64_t k, const char **cursor, char *name,
                          size_t cap)
{
    int len;
    if (h->list) {
        len = snprintf(name, cap, "%s", *cursor);
        *cursor += strlen(*cursor) + 1;
    } else if (h->is_fmt) {
        len = snprintf(name, cap, h->data_file, (int)(h->fmt_min + (long long)k * h->fmt_step));
    } else {
        len = snprintf(name, cap, "%s", h->data_file);
    }
    return len > 0 && (size_t)len < cap;
}

/* ---- the header ------------------------------------------------------- */

vdi_enc_result vdi_volume_read_nrrd(const char *path, const vdi_volume_limits *lim,
                                    vdi_volume **out, vdi_enc_error *err)
{
    return vdi__nrrd_read(path, lim, NULL, out, err);
}

vdi_enc_result vdi__nrrd_read(const char *path, const vdi_volume_limits *lim,
                              vdi__stored *st, vdi_volume **out, vdi_enc_error *err)
{
    vdi_volume_limits l;
    nrrd_hdr h;
    vdi__orient o;
    FILE *f, *df = NULL;
    char line[4096], dpath[2048], name[1024];
    uint64_t hbytes = 0, n, per, k;
    uint32_t dim[3];
    int first = 1, ended = 0, ax[MAX_AXES], nax = 0, i;
    vdi_enc_result r;
    vdi_volume *vol = NULL;

    if (!path || !out)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "nrrd: missing argument");
    *out = NULL;
    vdi__limits_resolve(&l, lim);
    memset(&h, 0, sizeof h);
    h.type = h.encoding = h.endian = -1;
    for (i = 0; i < MAX_AXES; i++) {
        h.spatial[i] = 1;
        h.spacing[i] = NAN;
    }
    f = fopen(path, "rb");
    if (!f)
        return vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: cannot open", path);

    for (;;) {
        size_t len;
        char *s, *colon;
        int got = read_line(f, line, sizeof line, &len);
        hbytes += len;
        if (hbytes > l.max_header) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_LIMIT, "%s: header longer than %llu bytes",
                              path, (unsigned long long)l.max_header);
            goto done;
        }
        if (got == 0)
            break;
        if (got == -1) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                              "%s: header byte %llu is NUL (a NRRD header is text)", path,
                              (unsigned long long)hbytes + 1);
            goto done;
        }
        if (got == -2) {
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
        if (h.list) {   /* the rest of the header names the data files */
            if (*s && !append_name(&h, s)) {
                r = vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: out of memory", path);
                goto done;
            }
            continue;
        }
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
    if (!h.dimension) { r = bad(err, path, "dimension", "missing"); goto done; }
    if (!h.nsizes) { r = bad(err, path, "sizes", "missing"); goto done; }
    if (h.encoding < 0) { r = bad(err, path, "encoding", "missing"); goto done; }
    if (h.endian < 0 && vdi__voxel_size(h.type) > 1 && h.encoding != ENC_ASCII) {
        r = bad(err, path, "endian", "missing (required for multi-byte types)");
        goto done;
    }

    /* The three spatial axes; every other axis must hold one sample. */
    for (i = 0; i < h.dimension; i++)
        if (h.spatial[i] && !(h.have_dirs && h.dir_none[i]))
            ax[nax++] = i;
    for (i = 0; i < h.dimension && nax > 3; i++)
        if (h.size[i] == 1 && !h.have_dirs) {
            int j, m = 0;
            for (j = 0; j < nax; j++)
                if (ax[j] != i)
                    ax[m++] = ax[j];
            nax = m;
        }
    for (i = 0, k = 0; i < h.dimension; i++) {
        int j, in = 0;
        for (j = 0; j < nax; j++)
            in |= ax[j] == i;
        if (!in && h.size[i] != 1) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                              "%s: field '%s': axis %d holds %llu samples per voxel (a "
                              "vector or non-spatial axis); only scalar volumes are read",
                              path, h.have_dirs && h.dir_none[i] ? "space directions" : "kinds",
                              i, (unsigned long long)h.size[i]);
            goto done;
        }
    }
    if (nax != 3) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_UNSUPPORTED,
                          "%s: field 'sizes': %d spatial axes of more than one sample "
                          "(3 are read)", path, nax);
        goto done;
    }
    for (i = 0; i < 3; i++)
        dim[i] = (uint32_t)h.size[ax[i]];
    if (h.have_dirs) {
        double col[3][3];
        for (i = 0; i < 3; i++)
            memcpy(col[i], h.dir[ax[i]], sizeof col[i]);
        r = vdi__orient_from_columns(col, path, "space directions", &o, err);
        if (r != VDI_ENC_OK)
            goto done;
    } else {
        for (i = 0; i < 3; i++) {
            double sp = h.spacing[ax[i]];
            o.axis[i] = i;
            o.flip[i] = 0;
            o.spacing[i] = isnan(sp) ? 1.0 : sp;
        }
    }
    {
        /* Located only (a brick will be read): max_voxels bounds the brick,
         * not the whole volume; max_dim still bounds each axis. */
        vdi_volume_limits wide = l;
        if (st && h.encoding == ENC_RAW)
            wide.max_voxels = UINT64_MAX;
        r = vdi__check_dims(dim, &wide, path, "sizes", err);
        if (r != VDI_ENC_OK)
            goto done;
    }
    n = (uint64_t)dim[0] * dim[1] * dim[2];

    /* The data files: each holds the same share of the voxels. */
    if (h.list || h.is_fmt) {
        int sub = h.subdim ? h.subdim : h.dimension - 1;
        uint64_t want = 1;
        if (sub > h.dimension) {
            r = bad(err, path, "data file", "sub-dimension larger than 'dimension'");
            goto done;
        }
        for (i = sub; i < h.dimension; i++)
            want *= h.size[i];   /* divides n, so no overflow */
        if (h.nfiles != want) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_HEADER,
                              "%s: field 'data file': %llu files for the %llu slabs of "
                              "'sizes'", path, (unsigned long long)h.nfiles,
                              (unsigned long long)want);
            goto done;
        }
    } else if (h.data_file[0]) {
        h.nfiles = 1;
    } else if (!ended) {
        r = bad(err, path, "data file", "missing, and no blank line before attached data");
        goto done;
    }
    per = h.nfiles ? n / h.nfiles : n;

    if (st && h.encoding == ENC_RAW && h.nfiles <= 1 && vdi__orient_identity(&o)) {
        /* Uncompressed, one file, index order: say where the voxels are;
         * brick.c reads boxes. */
        const char *dfile = path;
        off_t at;
        if (h.nfiles) {
            r = open_data_file(path, h.data_file, &l, dpath, sizeof dpath, &df, err);
            if (r != VDI_ENC_OK)
                goto done;
            dfile = dpath;
        }
        r = skip_file(df ? df : f, &h, n * vdi__voxel_size(h.type), dfile, err);
        if (r != VDI_ENC_OK)
            goto done;
        at = ftello(df ? df : f);
        if (at < 0 || strlen(dfile) >= sizeof st->path) {
            r = bad(err, path, "data file", "cannot locate the voxels");
            goto done;
        }
        strcpy(st->path, dfile);
        st->offset = (uint64_t)at;
        st->type = h.type;
        st->big_endian = h.endian == 1;
        st->hu = h.hu;
        memcpy(st->dim, dim, sizeof dim);
        memcpy(st->spacing, o.spacing, sizeof o.spacing);
        goto done;
    }
    r = vdi_volume_create(dim, o.spacing, &l, &vol, err);
    if (r != VDI_ENC_OK)
        goto done;
    if (!h.nfiles) {
        r = read_part(f, &h, vol->data, n, path, err);
    } else {
        const char *cursor = h.names;
        for (k = 0; k < h.nfiles && r == VDI_ENC_OK; k++) {
            if (!data_file_name(&h, k, &cursor, name, sizeof name)) {
                r = bad(err, path, "data file", "a name is too long");
                break;
            }
            r = open_data_file(path, name, &l, dpath, sizeof dpath, &df, err);
            if (r == VDI_ENC_OK)
                r = read_part(df, &h, vol->data + k * per, per, dpath, err);
            if (df)
                fclose(df);
            df = NULL;
        }
    }
    if (r == VDI_ENC_OK)
        r = vdi__orient_apply(vol, &o, path, err);
    if (r != VDI_ENC_OK)
        goto done;
    vol->hu = h.hu;
    vdi_volume_update_range(vol);
    *out = vol;
    vol = NULL;
done:
    free(h.names);
    vdi_volume_destroy(vol);
    if (df)
        fclose(df);
    fclose(f);
    return r;
}
