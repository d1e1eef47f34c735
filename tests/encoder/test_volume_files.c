/* test_volume_files.c — the variants of real volume files (#17 item 9),
 * written here byte by byte: NRRD in every scalar type and spelling, every
 * encoding (raw, gzip, bzip2, ascii, hex) and both byte orders; line and
 * byte skips (-1 too); detached LIST and pattern data files; 4-D files
 * with a singleton axis and a refused vector axis; space directions that
 * flip and permute (honoured: the volume comes back in world order) and
 * oblique ones (refused, naming the field); bricks of those inputs. NIfTI-1
 * and NIfTI-2, both byte orders, every scalar datatype, .nii, .nii.gz and
 * .hdr/.img; sform and qform flips and permutations, oblique ones refused;
 * the Hounsfield-unit flag and the HU form of the CT presets. The files
 * that tools of the field write are test_volume_oracle's. */
#include "vdi_encoder.h"

#include <bzlib.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "check.h"
#include "files.h"

/* ---- the stored types ---------------------------------------------------- */

enum { NV = 24 };   /* 4 x 3 x 2 voxels */

typedef struct vtype {
    const char *nrrd[2];   /* two NRRD spellings */
    int nifti;             /* NIfTI datatype code */
    unsigned size;
    int is_signed, is_float;
} vtype;

static const vtype types[] = {
    { { "int8", "signed char" }, 256, 1, 1, 0 },
    { { "uchar", "unsigned char" }, 2, 1, 0, 0 },
    { { "short", "signed short int" }, 4, 2, 1, 0 },
    { { "ushort", "uint16_t" }, 512, 2, 0, 0 },
    { { "int", "int32" }, 8, 4, 1, 0 },
    { { "unsigned int", "uint" }, 768, 4, 0, 0 },
    { { "longlong", "signed long long int" }, 1024, 8, 1, 0 },
    { { "unsigned long long int", "uint64" }, 1280, 8, 0, 0 },
    { { "float", "float" }, 16, 4, 1, 1 },
    { { "double", "double" }, 64, 8, 1, 1 },
};
enum { NTYPES = sizeof types / sizeof types[0] };

/* Voxel i's value in type t: exact in every type and in float. */
static double value(const vtype *t, int i)
{
    if (t->is_float)
        return 0.25 * i - 3.0;
    return t->is_signed ? 5.0 * i - 60.0 : 10.0 * i;
}

static void put(unsigned char *p, const vtype *t, double v, int big)
{
    uint64_t u;
    unsigned k;
    if (t->is_float && t->size == 4) {
        float f = (float)v;
        uint32_t w;
        memcpy(&w, &f, 4);
        u = w;
    } else if (t->is_float) {
        memcpy(&u, &v, 8);
    } else {
        u = (uint64_t)(int64_t)v;
    }
    for (k = 0; k < t->size; k++)
        p[big ? t->size - 1 - k : k] = (unsigned char)(u >> (8 * k));
}

/* The NV voxels of t, stored. */
static size_t stored(const vtype *t, int big, unsigned char *out)
{
    int i;
    for (i = 0; i < NV; i++)
        put(out + i * t->size, t, value(t, i), big);
    return (size_t)NV * t->size;
}

static size_t gzip_bytes(const unsigned char *in, size_t n, unsigned char *out, size_t cap)
{
    z_stream z;
    memset(&z, 0, sizeof z);
    if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        exit(1);
    z.next_in = (unsigned char *)in;
    z.avail_in = (uInt)n;
    z.next_out = out;
    z.avail_out = (uInt)cap;
    if (deflate(&z, Z_FINISH) != Z_STREAM_END)
        exit(1);
    deflateEnd(&z);
    return cap - z.avail_out;
}

static size_t bzip2_bytes(const unsigned char *in, size_t n, unsigned char *out, size_t cap)
{
    unsigned len = (unsigned)cap;
    if (BZ2_bzBuffToBuffCompress((char *)out, &len, (char *)in, (unsigned)n, 9, 0, 0) != BZ_OK)
        exit(1);
    return len;
}

static const char *const encodings[] = { "raw", "gzip", "bzip2", "ascii", "hex" };

/* The data of t in encoding enc (index into encodings). */
static size_t encode(const vtype *t, int big, int enc, unsigned char *out, size_t cap)
{
    unsigned char raw[NV * 8];
    size_t n = stored(t, big, raw), k, len = 0;
    int i;
    switch (enc) {
    case 0:
        memcpy(out, raw, n);
        return n;
    case 1:
        return gzip_bytes(raw, n, out, cap);
    case 2:
        return bzip2_bytes(raw, n, out, cap);
    case 3:
        for (i = 0; i < NV; i++)   /* blanks, commas and line breaks mixed */
            len += (size_t)snprintf((char *)out + len, cap - len, "%.17g%s", value(t, i),
                                    i % 4 == 3 ? "\n" : i % 2 ? ", " : " ");
        return len;
    default:
        for (k = 0; k < n; k++)
            len += (size_t)snprintf((char *)out + len, cap - len, "%02x%s", raw[k],
                                    k % 16 == 15 ? "\n" : "");
        return len;
    }
}

static int values_match(const vdi_volume *v, const vtype *t, const char *what)
{
    int i, bad = 0;
    if (!v)
        return 0;
    CHECK(v->dim[0] == 4 && v->dim[1] == 3 && v->dim[2] == 2, "%s: dims %ux%ux%u", what,
          v->dim[0], v->dim[1], v->dim[2]);
    for (i = 0; i < NV && !bad; i++)
        if (v->data[i] != (float)value(t, i)) {
            CHECK(0, "%s: voxel %d is %g, want %g", what, i, v->data[i], value(t, i));
            bad = 1;
        }
    return !bad;
}

/* ---- NRRD ---------------------------------------------------------------- */

static void nrrd_types_and_encodings(void)
{
    int ti, enc, big, cases = 0;
    for (ti = 0; ti < NTYPES; ti++)
        for (enc = 0; enc < 5; enc++)
            for (big = 0; big < 2; big++) {
                const vtype *t = &types[ti];
                unsigned char data[4096];
                char hdr[512], name[64];
                size_t n;
                vdi_volume *v;
                if (big && (t->size == 1 || enc == 3))
                    continue;   /* no byte order to tell apart */
                n = encode(t, big, enc, data, sizeof data);
                snprintf(name, sizeof name, "t%d_%s_%d.nrrd", ti, encodings[enc], big);
                snprintf(hdr, sizeof hdr,
                         "NRRD0005\n# %s\ntype: %s\ndimension: 3\nsizes: 4 3 2\n%s"
                         "encoding: %s\n\n", name, t->nrrd[(enc + big) % 2],
                         t->size > 1 ? (big ? "endian: big\n" : "endian: little\n") : "",
                         encodings[enc]);
                write_bytes(path(name), "wb", hdr, strlen(hdr));
                write_bytes(path(name), "ab", data, n);
                v = load(path(name), VDI_ENC_OK, "");
                values_match(v, t, name);
                vdi_volume_destroy(v);
                cases++;
            }
    CHECK(cases == 10 * 5 + 8 * 4, "%d type/encoding/endian cases", cases);
}

/* line skip, byte skip (also -1 and after decompression), detached files,
 * LIST and pattern data files. */
static void nrrd_skips_and_files(void)
{
    const vtype *s16 = &types[2], *u8 = &types[1];
    unsigned char raw[NV * 8], z[4096], buf[8192];
    char hdr[1024];
    size_t n = stored(s16, 1, raw), m;
    vdi_volume *v;

    /* two lines, then 3 bytes, then the data */
    memcpy(buf, "junk line\nanother\nXYZ", 21);
    memcpy(buf + 21, raw, n);
    write_bytes(path("skip.raw"), "wb", buf, 21 + n);
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\n"
                              "endian: big\nencoding: raw\nline skip: 2\nbyte skip: 3\n"
                              "data file: skip.raw\n");
    write_bytes(path("skip.nhdr"), "wb", hdr, strlen(hdr));
    v = load(path("skip.nhdr"), VDI_ENC_OK, "");
    values_match(v, s16, "line and byte skip");
    vdi_volume_destroy(v);

    /* byte skip -1: the data are the last bytes of the file */
    memcpy(buf, "a header of some other program ....", 35);
    memcpy(buf + 35, raw, n);
    write_bytes(path("tail.raw"), "wb", buf, 35 + n);
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\n"
                              "endian: big\nencoding: raw\nbyte skip: -1\n"
                              "data file: tail.raw\n");
    write_bytes(path("tail.nhdr"), "wb", hdr, strlen(hdr));
    v = load(path("tail.nhdr"), VDI_ENC_OK, "");
    values_match(v, s16, "byte skip -1");
    vdi_volume_destroy(v);

    /* gzip: the byte skip counts decompressed bytes */
    memcpy(buf, "1234567", 7);
    memcpy(buf + 7, raw, n);
    m = gzip_bytes(buf, 7 + n, z, sizeof z);
    write_bytes(path("skip.raw.gz"), "wb", z, m);
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\n"
                              "endian: big\nencoding: gzip\nbyte skip: 7\n"
                              "data file: skip.raw.gz\n");
    write_bytes(path("skipz.nhdr"), "wb", hdr, strlen(hdr));
    v = load(path("skipz.nhdr"), VDI_ENC_OK, "");
    values_match(v, s16, "gzip byte skip");
    vdi_volume_destroy(v);
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\n"
                              "endian: big\nencoding: gzip\nbyte skip: -1\n"
                              "data file: skip.raw.gz\n");
    write_bytes(path("skipz1.nhdr"), "wb", hdr, strlen(hdr));
    load(path("skipz1.nhdr"), VDI_ENC_ERR_HEADER, "byte skip");

    /* LIST: one file per slice (sub-dimension 2 by default) */
    n = stored(u8, 0, raw);
    write_bytes(path("s0.raw"), "wb", raw, 12);
    write_bytes(path("s1.raw"), "wb", raw + 12, 12);
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: raw\ndata file: LIST\ns0.raw\ns1.raw\n");
    write_bytes(path("list.nhdr"), "wb", hdr, strlen(hdr));
    v = load(path("list.nhdr"), VDI_ENC_OK, "");
    values_match(v, u8, "LIST");
    vdi_volume_destroy(v);
    /* LIST 1: one file per row */
    {
        int r;
        char name[32];
        size_t len = (size_t)snprintf(hdr, sizeof hdr,
                                      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                                      "encoding: raw\ndata file: LIST 1\n");
        for (r = 0; r < 6; r++) {
            snprintf(name, sizeof name, "row%d.raw", r);
            write_bytes(path(name), "wb", raw + 4 * r, 4);
            len += (size_t)snprintf(hdr + len, sizeof hdr - len, "%s\n", name);
        }
        write_bytes(path("rows.nhdr"), "wb", hdr, len);
        v = load(path("rows.nhdr"), VDI_ENC_OK, "");
        values_match(v, u8, "LIST 1");
        vdi_volume_destroy(v);
    }
    /* a pattern, numbered 1 and 2 */
    write_bytes(path("p01.raw"), "wb", raw, 12);
    write_bytes(path("p02.raw"), "wb", raw + 12, 12);
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: raw\ndata file: p%%02d.raw 1 2 1\n");
    write_bytes(path("pat.nhdr"), "wb", hdr, strlen(hdr));
    v = load(path("pat.nhdr"), VDI_ENC_OK, "");
    values_match(v, u8, "pattern");
    vdi_volume_destroy(v);

    /* Broken or hostile lists and patterns. */
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: raw\ndata file: LIST\ns0.raw\n");
    write_bytes(path("list1.nhdr"), "wb", hdr, strlen(hdr));
    load(path("list1.nhdr"), VDI_ENC_ERR_HEADER, "data file");
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: raw\ndata file: LIST\nin.raw\n../s1.raw\n");
    mkdir(path("sub"), 0700);
    write_bytes(path("sub/in.raw"), "wb", raw, 12);
    write_bytes(path("sub/list2.nhdr"), "wb", hdr, strlen(hdr));
    load(path("sub/list2.nhdr"), VDI_ENC_ERR_HEADER, "outside");
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: raw\ndata file: p%%s.raw 1 2 1\n");
    write_bytes(path("pat2.nhdr"), "wb", hdr, strlen(hdr));
    load(path("pat2.nhdr"), VDI_ENC_ERR_HEADER, "data file");
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: raw\ndata file: p%%02d.raw 1 2000000000 1\n");
    write_bytes(path("pat3.nhdr"), "wb", hdr, strlen(hdr));
    load(path("pat3.nhdr"), VDI_ENC_ERR_HEADER, "data file");

    /* Broken data of the text and compressed encodings. */
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: ascii\n\n1 2 3 x 5\n");
    write_bytes(path("asc.nrrd"), "wb", hdr, strlen(hdr));
    load(path("asc.nrrd"), VDI_ENC_ERR_DATA, "data");
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: ascii\n\n1 2 3\n");
    write_bytes(path("asc2.nrrd"), "wb", hdr, strlen(hdr));
    load(path("asc2.nrrd"), VDI_ENC_ERR_TRUNCATED, "data");
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: hex\n\n0001020g\n");
    write_bytes(path("hex.nrrd"), "wb", hdr, strlen(hdr));
    load(path("hex.nrrd"), VDI_ENC_ERR_DATA, "hex");
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: bzip2\n\nBZh91AY&SY this is not bzip2");
    write_bytes(path("bz.nrrd"), "wb", hdr, strlen(hdr));
    load(path("bz.nrrd"), VDI_ENC_ERR_DATA, "bzip2");
    m = bzip2_bytes(raw, 10, z, sizeof z);
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "encoding: bzip2\n\n");
    write_bytes(path("bz2.nrrd"), "wb", hdr, strlen(hdr));
    write_bytes(path("bz2.nrrd"), "ab", z, m);
    load(path("bz2.nrrd"), VDI_ENC_ERR_TRUNCATED, "data");
}

/* 4-D files, and orientations. */
static void nrrd_axes(void)
{
    const vtype *u8 = &types[1];
    unsigned char raw[NV];
    char hdr[1024];
    vdi_volume *v;
    int x, y, z;
    stored(u8, 0, raw);

    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 1 4 3 2\n"
                              "encoding: raw\n\n");
    write_bytes(path("four.nrrd"), "wb", hdr, strlen(hdr));
    write_bytes(path("four.nrrd"), "ab", raw, NV);
    v = load(path("four.nrrd"), VDI_ENC_OK, "");
    values_match(v, u8, "4-D, singleton first");
    vdi_volume_destroy(v);
    snprintf(hdr, sizeof hdr, "NRRD0005\ntype: uchar\ndimension: 4\nsizes: 4 3 2 1\n"
                              "space: RAS\nspace directions: (2,0,0) (0,2,0) (0,0,2) none\n"
                              "kinds: domain domain domain scalar\nencoding: raw\n\n");
    write_bytes(path("four2.nrrd"), "wb", hdr, strlen(hdr));
    write_bytes(path("four2.nrrd"), "ab", raw, NV);
    v = load(path("four2.nrrd"), VDI_ENC_OK, "");
    if (values_match(v, u8, "4-D, singleton last"))
        CHECK(v->spacing[2] == 2.0, "4-D spacing %g", v->spacing[2]);
    vdi_volume_destroy(v);
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 4 3 2\n"
                              "kinds: 3-vector domain domain domain\nencoding: raw\n\n");
    write_bytes(path("vec.nrrd"), "wb", hdr, strlen(hdr));
    load(path("vec.nrrd"), VDI_ENC_ERR_UNSUPPORTED, "kinds");
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 4 3 2\n"
                              "encoding: raw\n\n");
    write_bytes(path("vec2.nrrd"), "wb", hdr, strlen(hdr));
    load(path("vec2.nrrd"), VDI_ENC_ERR_UNSUPPORTED, "sizes");
    snprintf(hdr, sizeof hdr, "NRRD0005\ntype: uchar\ndimension: 4\nsizes: 3 4 3 2\n"
                              "space: LPS\nspace directions: none (1,0,0) (0,1,0) (0,0,1)\n"
                              "encoding: raw\n\n");
    write_bytes(path("vec3.nrrd"), "wb", hdr, strlen(hdr));
    load(path("vec3.nrrd"), VDI_ENC_ERR_UNSUPPORTED, "space directions");

    /* Stored axis 0 (4 samples) along +z at 2, axis 1 (3) along -x at 1,
     * axis 2 (2) along +y at 3: the volume comes back 3 x 2 x 4, index
     * order = world order. */
    snprintf(hdr, sizeof hdr, "NRRD0005\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "space: left-posterior-superior\n"
                              "space directions: (0,0,2) (-1,0,0) (0,3,0)\n"
                              "space origin: (10,20,30)\nencoding: raw\n\n");
    write_bytes(path("perm.nrrd"), "wb", hdr, strlen(hdr));
    write_bytes(path("perm.nrrd"), "ab", raw, NV);
    v = load(path("perm.nrrd"), VDI_ENC_OK, "");
    if (v) {
        int bad = 0;
        CHECK(v->dim[0] == 3 && v->dim[1] == 2 && v->dim[2] == 4, "permuted dims %ux%ux%u",
              v->dim[0], v->dim[1], v->dim[2]);
        CHECK(v->spacing[0] == 1.0 && v->spacing[1] == 3.0 && v->spacing[2] == 2.0,
              "permuted spacing %g %g %g", v->spacing[0], v->spacing[1], v->spacing[2]);
        for (z = 0; z < 4 && !bad; z++)
            for (y = 0; y < 2 && !bad; y++)
                for (x = 0; x < 3 && !bad; x++) {
                    int i0 = z, i1 = 2 - x, i2 = y;   /* the stored index */
                    float want = (float)raw[(i2 * 3 + i1) * 4 + i0];
                    float got = v->data[(z * 2 + y) * 3 + x];
                    if (got != want) {
                        CHECK(0, "permuted (%d,%d,%d) = %g, want %g", x, y, z, got, want);
                        bad = 1;
                    }
                }
        vdi_volume_destroy(v);
    }
    snprintf(hdr, sizeof hdr, "NRRD0005\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "space: RAS\nspace directions: (1,0,0) (0,1,0) (0,1e-3,1)\n"
                              "encoding: raw\n\n");
    write_bytes(path("obl.nrrd"), "wb", hdr, strlen(hdr));
    write_bytes(path("obl.nrrd"), "ab", raw, NV);
    load(path("obl.nrrd"), VDI_ENC_ERR_UNSUPPORTED, "space directions");
    snprintf(hdr, sizeof hdr, "NRRD0005\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                              "space: RAS\nspace directions: (1,0,0) (2,0,0) (0,0,1)\n"
                              "encoding: raw\n\n");
    write_bytes(path("same.nrrd"), "wb", hdr, strlen(hdr));
    write_bytes(path("same.nrrd"), "ab", raw, NV);
    load(path("same.nrrd"), VDI_ENC_ERR_HEADER, "space directions");
}

/* Bricks: a raw int32 NRRD with a byte skip is read box by box; a flipped
 * one is read whole and cut; both equal the whole volume's voxels. */
static void bricks(void)
{
    static const char *const names[2] = { "brick.nrrd", "brickflip.nrrd" };
    enum { W = 9, H = 7, D = 5 };
    unsigned char data[W * H * D * 4];
    char hdr[512];
    int i, k;
    for (i = 0; i < W * H * D; i++) {
        uint32_t u = (uint32_t)(int32_t)(i * 37 - 4000);
        data[4 * i] = (unsigned char)(u >> 24);
        data[4 * i + 1] = (unsigned char)(u >> 16);
        data[4 * i + 2] = (unsigned char)(u >> 8);
        data[4 * i + 3] = (unsigned char)u;
    }
    for (k = 0; k < 2; k++) {
        uint32_t lo[3] = { 2, 1, 1 }, hi[3] = { 6, 5, 3 }, x, y, z;
        vdi_volume *whole, *b = NULL;
        vdi_brick br;
        vdi_enc_error e;
        int bad = 0;
        snprintf(hdr, sizeof hdr, "NRRD0004\ntype: int\ndimension: 3\nsizes: %d %d %d\n"
                                  "endian: big\nencoding: raw\nbyte skip: 5\n"
                                  "space: RAS\nspace directions: (1,0,0) (0,%s1,0) (0,0,1)\n\n"
                                  "12345", W, H, D, k ? "-" : "");
        write_bytes(path(names[k]), "wb", hdr, strlen(hdr));
        write_bytes(path(names[k]), "ab", data, sizeof data);
        whole = load(path(names[k]), VDI_ENC_OK, "");
        CHECK(vdi_volume_load_brick(path(names[k]), NULL, lo, hi, 0, &b, &br, &e) == VDI_ENC_OK,
              "brick of %s: %s", names[k], e.message);
        if (!whole || !b) {
            vdi_volume_destroy(whole);
            vdi_volume_destroy(b);
            continue;
        }
        CHECK(br.read_whole == k, "%s: read_whole %d", names[k], br.read_whole);
        for (z = 0; z < b->dim[2] && !bad; z++)
            for (y = 0; y < b->dim[1] && !bad; y++)
                for (x = 0; x < b->dim[0] && !bad; x++) {
                    size_t wi = ((size_t)(z + br.origin[2]) * H + y + br.origin[1]) * W + x +
                                br.origin[0];
                    if (b->data[((size_t)z * b->dim[1] + y) * b->dim[0] + x] != whole->data[wi]) {
                        CHECK(0, "%s: brick voxel (%u,%u,%u) differs", names[k], x, y, z);
                        bad = 1;
                    }
                }
        /* flipped y: world row 0 is stored row H - 1 */
        CHECK(whole->data[0] == (float)((k ? (H - 1) * W : 0) * 37 - 4000), "%s: voxel 0 %g",
              names[k], whole->data[0]);
        vdi_volume_destroy(whole);
        vdi_volume_destroy(b);
    }
}

/* ---- NIfTI --------------------------------------------------------------- */

typedef struct nii_spec {
    int version, big, datatype, bitpix, pair;
    double slope, inter;
    int qform_code, sform_code;
    double quatern[3], qfac;
    double srow[3][4];
} nii_spec;

static void putn(unsigned char *h, size_t off, uint64_t u, unsigned size, int big)
{
    unsigned k;
    for (k = 0; k < size; k++)
        h[off + (big ? size - 1 - k : k)] = (unsigned char)(u >> (8 * k));
}

static void putf(unsigned char *h, size_t off, double v, int big)
{
    float f = (float)v;
    uint32_t u;
    memcpy(&u, &f, 4);
    putn(h, off, u, 4, big);
}

static void putd(unsigned char *h, size_t off, double v, int big)
{
    uint64_t u;
    memcpy(&u, &v, 8);
    putn(h, off, u, 8, big);
}

/* A header for 4 x 3 x 2 voxels, pixdim 0.5 0.75 2; returns its bytes
 * (352 or 544 with the 4 extension bytes; vox_offset there, or 0 in a pair). */
static size_t nii_header(const nii_spec *s, unsigned char *h)
{
    static const int64_t dims[8] = { 3, 4, 3, 2, 1, 1, 1, 1 };
    const double pix[8] = { s->qfac, 0.5, 0.75, 2, 1, 1, 1, 1 };
    int i, b = s->big;
    memset(h, 0, 544);
    if (s->version == 1) {
        putn(h, 0, 348, 4, b);
        for (i = 0; i < 8; i++)
            putn(h, 40 + 2 * i, (uint64_t)dims[i], 2, b);
        putn(h, 70, (uint64_t)s->datatype, 2, b);
        putn(h, 72, (uint64_t)s->bitpix, 2, b);
        for (i = 0; i < 8; i++)
            putf(h, 76 + 4 * i, pix[i], b);
        putf(h, 108, s->pair ? 0 : 352, b);
        putf(h, 112, s->slope, b);
        putf(h, 116, s->inter, b);
        putn(h, 252, (uint64_t)s->qform_code, 2, b);
        putn(h, 254, (uint64_t)s->sform_code, 2, b);
        for (i = 0; i < 3; i++)
            putf(h, 256 + 4 * i, s->quatern[i], b);
        for (i = 0; i < 12; i++)
            putf(h, 280 + 4 * i, s->srow[i / 4][i % 4], b);
        memcpy(h + 344, s->pair ? "ni1\0" : "n+1\0", 4);
        return 352;
    }
    putn(h, 0, 540, 4, b);
    memcpy(h + 4, s->pair ? "ni2\0\r\n\032\n" : "n+2\0\r\n\032\n", 8);
    putn(h, 12, (uint64_t)s->datatype, 2, b);
    putn(h, 14, (uint64_t)s->bitpix, 2, b);
    for (i = 0; i < 8; i++)
        putn(h, 16 + 8 * i, (uint64_t)dims[i], 8, b);
    for (i = 0; i < 8; i++)
        putd(h, 104 + 8 * i, pix[i], b);
    putn(h, 168, s->pair ? 0 : 544, 8, b);
    putd(h, 176, s->slope, b);
    putd(h, 184, s->inter, b);
    putn(h, 344, (uint64_t)s->qform_code, 4, b);
    putn(h, 348, (uint64_t)s->sform_code, 4, b);
    for (i = 0; i < 3; i++)
        putd(h, 352 + 8 * i, s->quatern[i], b);
    for (i = 0; i < 12; i++)
        putd(h, 400 + 8 * i, s->srow[i / 4][i % 4], b);
    return 544;
}

/* Writes NAME (.nii, .nii.gz or .hdr with its .img) holding t's values. */
static void nii_write(const char *name, const nii_spec *s, const vtype *t)
{
    unsigned char h[544], data[NV * 8], all[544 + NV * 8];
    size_t hn = nii_header(s, h), dn = stored(t, s->big, data);
    if (s->pair) {
        char img[512];
        const char *full = path(name);
        snprintf(img, sizeof img, "%.*s.img", (int)(strlen(full) - 4), full);
        write_bytes(path(name), "wb", h, s->version == 1 ? 348 : 540);
        write_bytes(img, "wb", data, dn);
        return;
    }
    memcpy(all, h, hn);
    memcpy(all + hn, data, dn);
    if (strstr(name, ".gz")) {
        gzFile g = gzopen(path(name), "wb");
        if (!g || gzwrite(g, all, (unsigned)(hn + dn)) != (int)(hn + dn))
            exit(1);
        gzclose(g);
    } else {
        write_bytes(path(name), "wb", all, hn + dn);
    }
}

static void nifti_types(void)
{
    static const char *const suffix[3] = { ".nii", ".nii.gz", ".hdr" };
    int ti, version, big, kind, cases = 0;
    for (ti = 0; ti < NTYPES; ti++)
        for (version = 1; version <= 2; version++)
            for (big = 0; big < 2; big++)
                for (kind = 0; kind < 3; kind++) {
                    nii_spec s;
                    char name[64];
                    vdi_volume *v;
                    memset(&s, 0, sizeof s);
                    s.version = version;
                    s.big = big;
                    s.datatype = types[ti].nifti;
                    s.bitpix = (int)types[ti].size * 8;
                    s.qfac = 1;
                    s.pair = kind == 2;
                    snprintf(name, sizeof name, "n%d_v%d_%d%s", ti, version, big, suffix[kind]);
                    nii_write(name, &s, &types[ti]);
                    v = load(path(name), VDI_ENC_OK, "");
                    if (values_match(v, &types[ti], name))
                        CHECK(v->spacing[0] == 0.5 && v->spacing[1] == 0.75 &&
                                  v->spacing[2] == 2.0 && !v->hu,
                              "%s: spacing %g %g %g", name, v->spacing[0], v->spacing[1],
                              v->spacing[2]);
                    vdi_volume_destroy(v);
                    cases++;
                }
    CHECK(cases == 10 * 2 * 2 * 3, "%d NIfTI cases", cases);
}

/* The volume of `name` against t's values stored 4 x 3 x 2 and read back
 * with stored axis i along world axis ax[i], flipped where fl[i]. */
static void nii_oriented(const char *name, const vtype *t, const int ax[3], const int fl[3],
                         const double sp[3])
{
    static const int sd[3] = { 4, 3, 2 };
    vdi_volume *v = load(path(name), VDI_ENC_OK, "");
    int c[3], nd[3], i, bad = 0;
    if (!v)
        return;
    for (i = 0; i < 3; i++)
        nd[ax[i]] = sd[i];
    CHECK((int)v->dim[0] == nd[0] && (int)v->dim[1] == nd[1] && (int)v->dim[2] == nd[2],
          "%s: dims %ux%ux%u", name, v->dim[0], v->dim[1], v->dim[2]);
    for (i = 0; i < 3; i++)
        CHECK(fabs(v->spacing[ax[i]] - sp[i]) < 1e-6, "%s: spacing of axis %d: %g", name, i,
              v->spacing[ax[i]]);
    for (c[2] = 0; c[2] < 2 && !bad; c[2]++)
        for (c[1] = 0; c[1] < 3 && !bad; c[1]++)
            for (c[0] = 0; c[0] < 4 && !bad; c[0]++) {
                int w[3], si = (c[2] * 3 + c[1]) * 4 + c[0];
                for (i = 0; i < 3; i++)
                    w[ax[i]] = fl[i] ? sd[i] - 1 - c[i] : c[i];
                if (v->data[(w[2] * nd[1] + w[1]) * nd[0] + w[0]] != (float)value(t, si)) {
                    CHECK(0, "%s: stored voxel (%d,%d,%d) not at world (%d,%d,%d)", name, c[0],
                          c[1], c[2], w[0], w[1], w[2]);
                    bad = 1;
                }
            }
    vdi_volume_destroy(v);
}

static void nifti_orientation_and_hu(void)
{
    const vtype *s16 = &types[2];
    nii_spec s;
    vdi_volume *v;
    int version;
    for (version = 1; version <= 2; version++) {
        char name[64];
        memset(&s, 0, sizeof s);
        s.version = version;
        s.datatype = 4;
        s.bitpix = 16;
        s.qfac = 1;
        /* sform: i along -y (0.5), j along +z (0.75), k along -x (2) */
        s.sform_code = 1;
        s.srow[0][2] = -2;
        s.srow[1][0] = -0.5;
        s.srow[2][1] = 0.75;
        {
            const int ax[3] = { 1, 2, 0 }, fl[3] = { 1, 0, 1 };
            const double sp[3] = { 0.5, 0.75, 2 };
            snprintf(name, sizeof name, "sform%d.nii", version);
            nii_write(name, &s, s16);
            nii_oriented(name, s16, ax, fl, sp);
        }
        /* qform (sform_code 0): 180 degrees about z flips x and y; qfac -1
         * flips z too */
        s.sform_code = 0;
        s.qform_code = 1;
        s.quatern[2] = 1;
        s.qfac = -1;
        {
            const int ax[3] = { 0, 1, 2 }, fl[3] = { 1, 1, 1 };
            const double sp[3] = { 0.5, 0.75, 2 };
            snprintf(name, sizeof name, "qform%d.nii", version);
            nii_write(name, &s, s16);
            nii_oriented(name, s16, ax, fl, sp);
        }
        /* oblique: refused, naming the field */
        s.quatern[2] = 0.2;
        snprintf(name, sizeof name, "qobl%d.nii", version);
        nii_write(name, &s, s16);
        load(path(name), VDI_ENC_ERR_UNSUPPORTED, "quatern");
        s.sform_code = 2;
        s.srow[0][0] = 0.5;
        s.srow[1][0] = 0.1;
        s.srow[1][1] = 0.75;
        s.srow[2][2] = 2;
        s.srow[0][2] = s.srow[2][1] = 0;
        snprintf(name, sizeof name, "sobl%d.nii", version);
        nii_write(name, &s, s16);
        load(path(name), VDI_ENC_ERR_UNSUPPORTED, "srow");
    }

    /* Hounsfield units: DICOM CT's rescale (slope 1, intercept -1024). */
    memset(&s, 0, sizeof s);
    s.version = 1;
    s.datatype = 4;
    s.bitpix = 16;
    s.qfac = 1;
    s.slope = 1;
    s.inter = -1024;
    nii_write("hu.nii", &s, s16);
    v = load(path("hu.nii"), VDI_ENC_OK, "");
    if (v) {
        CHECK(v->hu == 1 && v->data[0] == -1084.0f, "HU: flag %d, voxel 0 %g", v->hu,
              v->data[0]);
        vdi_volume_destroy(v);
    }
    s.slope = 2;
    nii_write("nohu.nii", &s, s16);
    v = load(path("nohu.nii"), VDI_ENC_OK, "");
    if (v) {
        CHECK(v->hu == 0 && v->data[0] == -1144.0f, "slope 2: flag %d, voxel 0 %g", v->hu,
              v->data[0]);
        vdi_volume_destroy(v);
    }
    /* Broken: a pair's magic in a .nii, a missing .img, complex data. */
    s.slope = 0;
    s.pair = 1;
    nii_write("pair.hdr", &s, s16);
    rename(path("pair.hdr"), path("pair.nii"));
    load(path("pair.nii"), VDI_ENC_ERR_HEADER, "magic");
    nii_write("lone.hdr", &s, s16);
    unlink(path("lone.img"));
    load(path("lone.hdr"), VDI_ENC_ERR_IO, "img");
    s.pair = 0;
    s.datatype = 1792;   /* complex128 */
    nii_write("cplx.nii", &s, s16);
    load(path("cplx.nii"), VDI_ENC_ERR_UNSUPPORTED, "datatype");
}

/* The CT presets' HU form, chosen by the volume's flag. */
static void hu_presets(void)
{
    const vtype *s16 = &types[2];
    char hdr[256];
    unsigned char raw[NV * 2];
    vdi_volume *v;
    vdi_tf tf;
    vdi_enc_error e;
    float c[4];
    stored(s16, 0, raw);
    snprintf(hdr, sizeof hdr, "NRRD0005\ntype: short\ndimension: 3\nsizes: 4 3 2\n"
                              "endian: little\nsample units: HU\nencoding: raw\n\n");
    write_bytes(path("hu.nrrd"), "wb", hdr, strlen(hdr));
    write_bytes(path("hu.nrrd"), "ab", raw, sizeof raw);
    v = load(path("hu.nrrd"), VDI_ENC_OK, "");
    if (!v)
        return;
    CHECK(v->hu == 1, "NRRD sample units HU");
    CHECK(vdi_tf_resolve_for("ct-bone", v, &tf, &e) == VDI_ENC_OK && tf.data_units == 1 &&
              strcmp(tf.name, "ct-bone (HU)") == 0,
          "ct-bone on a HU volume: units %d name %s", tf.data_units, tf.name);
    vdi_tf_eval(&tf, 1500.0, v->vmin, v->vmax, c);
    CHECK(fabsf(c[3] - 0.8f) < 1e-6f, "ct-bone (HU) at 1500 HU: %g", c[3]);
    vdi_tf_eval(&tf, 100.0, v->vmin, v->vmax, c);
    CHECK(c[3] == 0.0f, "ct-bone (HU) at 100 HU is clear: %g", c[3]);
    CHECK(vdi_tf_preset_for("ct-soft", v, &tf) == VDI_ENC_OK && tf.data_units == 1,
          "ct-soft on a HU volume");
    vdi_tf_eval(&tf, 40.0, v->vmin, v->vmax, c);
    CHECK(fabsf(c[3] - 0.03f) < 1e-6f, "ct-soft (HU) at 40 HU: %g", c[3]);
    CHECK(vdi_tf_preset_for("mri", v, &tf) == VDI_ENC_OK && tf.data_units == 0,
          "mri has no HU form");
    v->hu = 0;
    CHECK(vdi_tf_resolve_for("ct-bone", v, &tf, &e) == VDI_ENC_OK && tf.data_units == 0 &&
              strcmp(tf.name, "ct-bone") == 0,
          "ct-bone on a volume without HU");
    vdi_volume_destroy(v);
}

int main(void)
{
    if (!files_open("vdi_test_volume_files"))
        return 1;
    nrrd_types_and_encodings();
    nrrd_skips_and_files();
    nrrd_axes();
    bricks();
    nifti_types();
    nifti_orientation_and_hu();
    hu_presets();
    files_close();
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("volume files: all checks passed\n");
    return 0;
}
