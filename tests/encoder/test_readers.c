/* test_readers.c — the volume readers on small files written here, valid
 * and broken (NRRD attached/detached, raw/gzip, every type, both spacing
 * fields; NIfTI-1 .nii/.nii.gz, both byte orders; raw specs; phantoms;
 * transfer-function files). Broken files must fail with the right code and
 * a message that names the file and the field. Hostile NRRD headers (#16
 * item 4): a detached data file outside the header's folder (absolute, ../,
 * a symbolic link out), a FIFO or a device as data, NUL bytes in a header. */
#include "vdi_encoder.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "check.h"
#include "files.h"
static void append_gzip(const char *p, const void *data, size_t n)
{
    gzFile g = gzopen(p, "ab");
    if (!g || gzwrite(g, data, (unsigned)n) != (int)n) {
        fprintf(stderr, "cannot gzip %s\n", p);
        exit(1);
    }
    gzclose(g);
}

/* Loads and expects success. */
static vdi_volume *ok(const char *input)
{
    vdi_volume *v = NULL;
    vdi_enc_error e;
    vdi_enc_result r = vdi_volume_load(input, NULL, &v, &e);
    CHECK(r == VDI_ENC_OK && v, "%s: %s", input, r ? e.message : "");
    return v;
}

/* Loads and expects failure `code` with `field` (and the file) in the message. */
static void bad(const char *input, const vdi_volume_limits *lim, vdi_enc_result code,
                const char *field)
{
    vdi_volume *v = NULL;
    vdi_enc_error e;
    vdi_enc_result r;
    memset(&e, 0, sizeof e);
    r = vdi_volume_load(input, lim, &v, &e);
    CHECK(r == code && v == NULL, "%s: got %d (%s), want %d", input, r, e.message, code);
    if (r != VDI_ENC_OK)
        CHECK(e.code == (int)r && strstr(e.message, field) != NULL,
              "%s: message '%s' does not name '%s'", input, e.message, field);
    if (strncmp(input, "raw:", 4) != 0 && strncmp(input, "phantom:", 8) != 0 && r != VDI_ENC_OK)
        CHECK(strstr(e.message, input) != NULL, "message '%s' does not name the file",
              e.message);
    vdi_volume_destroy(v);
}

static const unsigned char u8data[24] = { 0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11,
                                          12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 200 };

static void test_nrrd(void)
{
    char hdr[1024];
    vdi_volume *v;
    unsigned char be[48];
    int16_t s16[24];
    uint16_t u16[24];
    float f32[24];
    int i;
    vdi_volume_limits lim;

    /* uchar, raw, spacings. */
    snprintf(hdr, sizeof hdr,
             "NRRD0004\n# a comment\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
             "spacings: 0.5 1 2\nencoding: raw\nkey:=value\n\n");
    write_bytes(path("a.nrrd"), "wb", hdr, strlen(hdr));
    write_bytes(path("a.nrrd"), "ab", u8data, sizeof u8data);
    v = ok(path("a.nrrd"));
    if (v) {
        CHECK(v->dim[0] == 4 && v->dim[1] == 3 && v->dim[2] == 2, "dims");
        CHECK(v->spacing[0] == 0.5 && v->spacing[1] == 1.0 && v->spacing[2] == 2.0, "spacing");
        CHECK(v->data[5] == 5.0f && v->data[23] == 200.0f, "values");
        CHECK(v->vmin == 0.0f && v->vmax == 200.0f, "range %g %g", v->vmin, v->vmax);
        vdi_volume_destroy(v);
    }

    /* short, big endian, gzip, space directions (lengths 3, 4, 1.5). */
    for (i = 0; i < 24; i++) {
        int16_t x = (int16_t)(i * 100 - 1000);
        be[2 * i] = (unsigned char)((uint16_t)x >> 8);
        be[2 * i + 1] = (unsigned char)((uint16_t)x & 0xff);
    }
    snprintf(hdr, sizeof hdr,
             "NRRD0005\r\ntype: short\r\ndimension: 3\r\nsizes: 4 3 2\r\nendian: big\r\n"
             "space: left-posterior-superior\r\n"
             "space directions: (3,0,0) (0,4,0) (0,0,-1.5)\r\nencoding: gzip\r\n\r\n");
    write_bytes(path("b.nrrd"), "wb", hdr, strlen(hdr));
    append_gzip(path("b.nrrd"), be, sizeof be);
    v = ok(path("b.nrrd"));
    if (v) {
        CHECK(fabs(v->spacing[0] - 3.0) < 1e-12 && fabs(v->spacing[1] - 4.0) < 1e-12 &&
                  fabs(v->spacing[2] - 1.5) < 1e-12,
              "space directions %g %g %g", v->spacing[0], v->spacing[1], v->spacing[2]);
        /* the flipped z: stored slice 1 is the first */
        CHECK(v->data[12] == -1000.0f && v->data[11] == 1300.0f, "short values %g %g",
              v->data[12], v->data[11]);
        vdi_volume_destroy(v);
    }

    /* Detached .nhdr with ushort little endian. */
    for (i = 0; i < 24; i++)
        u16[i] = (uint16_t)(60000 + i);
    {
        unsigned char le[48];
        for (i = 0; i < 24; i++) {
            le[2 * i] = (unsigned char)(u16[i] & 0xff);
            le[2 * i + 1] = (unsigned char)(u16[i] >> 8);
        }
        write_bytes(path("c.raw"), "wb", le, sizeof le);
    }
    snprintf(hdr, sizeof hdr,
             "NRRD0004\ntype: unsigned short\ndimension: 3\nsizes: 4 3 2\nendian: little\n"
             "encoding: raw\ndata file: c.raw\n");
    write_bytes(path("c.nhdr"), "wb", hdr, strlen(hdr));
    v = ok(path("c.nhdr"));
    if (v) {
        CHECK(v->data[23] == 60023.0f && v->spacing[0] == 1.0, "ushort detached");
        vdi_volume_destroy(v);
    }

    /* float, little endian, gzip, detached. */
    for (i = 0; i < 24; i++)
        f32[i] = 0.25f * (float)i;
    {
        unsigned char le[96];
        for (i = 0; i < 24; i++) {
            uint32_t u;
            memcpy(&u, &f32[i], 4);
            le[4 * i] = (unsigned char)u;
            le[4 * i + 1] = (unsigned char)(u >> 8);
            le[4 * i + 2] = (unsigned char)(u >> 16);
            le[4 * i + 3] = (unsigned char)(u >> 24);
        }
        unlink(path("d.raw.gz"));
        append_gzip(path("d.raw.gz"), le, sizeof le);
    }
    snprintf(hdr, sizeof hdr,
             "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nendian: little\n"
             "encoding: gzip\ndatafile: d.raw.gz\n");
    write_bytes(path("d.nhdr"), "wb", hdr, strlen(hdr));
    v = ok(path("d.nhdr"));
    if (v) {
        CHECK(v->data[23] == 5.75f, "float %g", v->data[23]);
        vdi_volume_destroy(v);
    }
    (void)s16;

    /* Broken headers: each names its field. */
    {
        static const struct {
            const char *name, *text, *field;
            vdi_enc_result code;
        } cases[] = {
            { "m1.nrrd", "NRRX0004\ntype: uchar\n\n", "magic", VDI_ENC_ERR_HEADER },
            { "m2.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n\n", "sizes",
              VDI_ENC_ERR_HEADER },
            { "m3.nrrd", "NRRD0004\ntype: block\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n",
              "type", VDI_ENC_ERR_UNSUPPORTED },
            { "m4.nrrd", "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 4 3\nencoding: raw\n\n",
              "dimension", VDI_ENC_ERR_UNSUPPORTED },
            { "m5.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 0 2\nencoding: raw\n\n",
              "sizes", VDI_ENC_ERR_HEADER },
            { "m6.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n",
              "endian", VDI_ENC_ERR_HEADER },
            { "m7.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: zrl\n\n",
              "encoding", VDI_ENC_ERR_UNSUPPORTED },
            { "m8.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nspacings: 1 -1 1\n"
                         "encoding: raw\n\n", "spacings", VDI_ENC_ERR_HEADER },
            { "m9.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                         "space directions: (1,0,0) (0,1) (0,0,1)\nencoding: raw\n\n",
              "space directions", VDI_ENC_ERR_HEADER },
            { "m9b.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nspace: RAS\n"
                          "space directions: (1,0,0) (0,0.6,0.8) (0,0,1)\nencoding: raw\n\n",
              "space directions", VDI_ENC_ERR_UNSUPPORTED },
            { "m10.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n"
                          "data file: missing.raw\n", "data file", VDI_ENC_ERR_IO },
            { "m11.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n"
                          "short", "data", VDI_ENC_ERR_TRUNCATED },
            { "m12.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: gzip\n\n"
                          "this is not gzip data at all", "data", VDI_ENC_ERR_DATA },
            { "m13.nrrd", "NRRD0004\ntype uchar\n\n", "no ': '", VDI_ENC_ERR_HEADER },
            { "m14.nrrd", "", "magic", VDI_ENC_ERR_HEADER },
        };
        size_t k;
        for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
            write_bytes(path(cases[k].name), "wb", cases[k].text, strlen(cases[k].text));
            bad(path(cases[k].name), NULL, cases[k].code, cases[k].field);
        }
    }
    /* Truncated gzip: a valid stream with fewer bytes than sizes says. */
    snprintf(hdr, sizeof hdr,
             "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: gzip\n\n");
    write_bytes(path("t1.nrrd"), "wb", hdr, strlen(hdr));
    append_gzip(path("t1.nrrd"), u8data, 10);
    bad(path("t1.nrrd"), NULL, VDI_ENC_ERR_TRUNCATED, "data");

    /* Limits are enforced before any allocation: a header claiming 2^60
     * voxels with no data fails on the limit, not on memory. */
    snprintf(hdr, sizeof hdr,
             "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1048576 1048576 1048576\n"
             "encoding: raw\n\n");
    write_bytes(path("big.nrrd"), "wb", hdr, strlen(hdr));
    bad(path("big.nrrd"), NULL, VDI_ENC_ERR_LIMIT, "sizes");
    memset(&lim, 0, sizeof lim);
    lim.max_voxels = 10;
    bad(path("a.nrrd"), &lim, VDI_ENC_ERR_LIMIT, "sizes");
    lim.max_voxels = 0;
    lim.max_header = 20;
    bad(path("a.nrrd"), &lim, VDI_ENC_ERR_LIMIT, "header");
}

/* #16 item 4: what a NRRD header may make the reader open. */
static void test_nrrd_hostile(void)
{
    static const char head[] = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                               "encoding: raw\n";
    char hdr[1024], sub[600], outside[600];
    vdi_volume_limits lim;
    vdi_volume *v;
    /* in the folder and below it: read */
    snprintf(sub, sizeof sub, "%s/sub", dir);
    mkdir(sub, 0700);
    write_bytes(path("sub/in.raw"), "wb", u8data, sizeof u8data);
    snprintf(hdr, sizeof hdr, "%sdata file: sub/in.raw\n", head);
    write_bytes(path("h1.nhdr"), "wb", hdr, strlen(hdr));
    v = ok(path("h1.nhdr"));
    CHECK(v && v->data[23] == 200.0f, "sub/in.raw read");
    vdi_volume_destroy(v);
    /* ../ out of the folder, an absolute path, a symbolic link out */
    snprintf(outside, sizeof outside, "%s/../vdi_readers_outside_%d.raw", dir, (int)getpid());
    write_bytes(outside, "wb", u8data, sizeof u8data);
    snprintf(hdr, sizeof hdr, "%sdata file: ../%s\n", head, strrchr(outside, '/') + 1);
    write_bytes(path("h2.nhdr"), "wb", hdr, strlen(hdr));
    bad(path("h2.nhdr"), NULL, VDI_ENC_ERR_HEADER, "outside the header's folder");
    snprintf(hdr, sizeof hdr, "%sdata file: /etc/passwd\n", head);
    write_bytes(path("h3.nhdr"), "wb", hdr, strlen(hdr));
    bad(path("h3.nhdr"), NULL, VDI_ENC_ERR_HEADER, "absolute path");
    CHECK(symlink(outside, path("link.raw")) == 0, "symlink");
    snprintf(hdr, sizeof hdr, "%sdata file: link.raw\n", head);
    write_bytes(path("h4.nhdr"), "wb", hdr, strlen(hdr));
    bad(path("h4.nhdr"), NULL, VDI_ENC_ERR_HEADER, "outside the header's folder");
    /* the explicit option allows them */
    memset(&lim, 0, sizeof lim);
    lim.data_file_anywhere = 1;
    v = NULL;
    {
        vdi_enc_error e;
        CHECK(vdi_volume_load(path("h2.nhdr"), &lim, &v, &e) == VDI_ENC_OK, "anywhere: %s",
              e.message);
        vdi_volume_destroy(v);
        v = NULL;
        CHECK(vdi_volume_load(path("h4.nhdr"), &lim, &v, &e) == VDI_ENC_OK, "anywhere: %s",
              e.message);
        vdi_volume_destroy(v);
    }
    remove(outside);
    /* a FIFO would block for ever, /dev/zero reads to the voxel limit: both
     * are refused, even when any path is allowed */
    CHECK(mkfifo(path("fifo.raw"), 0600) == 0, "mkfifo");
    snprintf(hdr, sizeof hdr, "%sdata file: fifo.raw\n", head);
    write_bytes(path("h5.nhdr"), "wb", hdr, strlen(hdr));
    bad(path("h5.nhdr"), NULL, VDI_ENC_ERR_HEADER, "not a regular file");
    bad(path("h5.nhdr"), &lim, VDI_ENC_ERR_HEADER, "not a regular file");
    snprintf(hdr, sizeof hdr, "%sdata file: /dev/zero\n", head);
    write_bytes(path("h6.nhdr"), "wb", hdr, strlen(hdr));
    bad(path("h6.nhdr"), &lim, VDI_ENC_ERR_HEADER, "not a regular file");
    /* NUL bytes: they hid 2 MiB of header from strlen and the 1 MiB limit */
    {
        size_t n = (size_t)2 << 20, k;
        char *big = (char *)malloc(n);
        memcpy(big, "NRRD0004\n# ", 11);
        memset(big + 11, 0, n - 12);
        big[n - 1] = '\n';
        write_bytes(path("h7.nrrd"), "wb", big, n);
        bad(path("h7.nrrd"), NULL, VDI_ENC_ERR_HEADER, "NUL");
        /* and a NUL inside one field's line */
        k = (size_t)snprintf(big, n, "NRRD0004\ntype: uchar");
        big[k++] = '\0';
        k += (size_t)snprintf(big + k, n - k, "\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n");
        memcpy(big + k, u8data, sizeof u8data);
        write_bytes(path("h8.nrrd"), "wb", big, k + sizeof u8data);
        bad(path("h8.nrrd"), NULL, VDI_ENC_ERR_HEADER, "NUL");
        free(big);
    }
}

/* A NIfTI-1 header (nifti1.h offsets) for a 4x3x2 volume. */
static void nifti_header(unsigned char h[352], int big, int16_t datatype, int16_t bitpix,
                         float slope, float inter)
{
    int16_t dims[8] = { 3, 4, 3, 2, 1, 1, 1, 1 };
    float pix[8] = { 1, 0.5f, 0.75f, 2, 1, 1, 1, 1 };
    float vox = 352.0f;
    int i;
    memset(h, 0, 352);
#define PUT32(off, u)                                                          \
    do {                                                                       \
        uint32_t v_ = (u);                                                     \
        int b_;                                                                \
        for (b_ = 0; b_ < 4; b_++)                                             \
            h[(off) + (big ? 3 - b_ : b_)] = (unsigned char)(v_ >> (8 * b_));  \
    } while (0)
#define PUT16(off, u)                                                          \
    do {                                                                       \
        uint16_t v_ = (uint16_t)(u);                                           \
        h[(off) + (big ? 1 : 0)] = (unsigned char)v_;                          \
        h[(off) + (big ? 0 : 1)] = (unsigned char)(v_ >> 8);                   \
    } while (0)
    PUT32(0, 348);
    for (i = 0; i < 8; i++)
        PUT16(40 + 2 * i, (uint16_t)dims[i]);
    PUT16(70, (uint16_t)datatype);
    PUT16(72, (uint16_t)bitpix);
    for (i = 0; i < 8; i++) {
        uint32_t u;
        memcpy(&u, &pix[i], 4);
        PUT32(76 + 4 * i, u);
    }
    {
        uint32_t u;
        memcpy(&u, &vox, 4);
        PUT32(108, u);
        memcpy(&u, &slope, 4);
        PUT32(112, u);
        memcpy(&u, &inter, 4);
        PUT32(116, u);
    }
    memcpy(h + 344, "n+1\0", 4);
#undef PUT32
#undef PUT16
}

static void test_nifti(void)
{
    unsigned char h[352], d16[48];
    vdi_volume *v;
    int i;

    nifti_header(h, 0, 2, 8, 0.0f, 0.0f);
    write_bytes(path("a.nii"), "wb", h, sizeof h);
    write_bytes(path("a.nii"), "ab", u8data, sizeof u8data);
    v = ok(path("a.nii"));
    if (v) {
        CHECK(v->dim[0] == 4 && v->dim[2] == 2 && v->data[23] == 200.0f, "nii u8");
        CHECK(v->spacing[0] == 0.5 && v->spacing[1] == 0.75 && v->spacing[2] == 2.0,
              "pixdim %g %g %g", v->spacing[0], v->spacing[1], v->spacing[2]);
        vdi_volume_destroy(v);
    }

    /* Big-endian int16, gzip, with a slope and an intercept. */
    nifti_header(h, 1, 4, 16, 2.0f, 10.0f);
    for (i = 0; i < 24; i++) {
        int16_t x = (int16_t)(i - 12);
        d16[2 * i] = (unsigned char)((uint16_t)x >> 8);
        d16[2 * i + 1] = (unsigned char)((uint16_t)x & 0xff);
    }
    {
        unsigned char all[352 + 48];
        memcpy(all, h, 352);
        memcpy(all + 352, d16, 48);
        unlink(path("b.nii.gz"));
        append_gzip(path("b.nii.gz"), all, sizeof all);
    }
    v = ok(path("b.nii.gz"));
    if (v) {
        CHECK(v->data[0] == -14.0f && v->data[23] == 32.0f, "nii.gz scaled %g %g", v->data[0],
              v->data[23]);
        vdi_volume_destroy(v);
    }

    /* Broken. */
    nifti_header(h, 0, 32, 64, 0.0f, 0.0f);  /* complex64 */
    write_bytes(path("c.nii"), "wb", h, sizeof h);
    bad(path("c.nii"), NULL, VDI_ENC_ERR_UNSUPPORTED, "datatype");
    nifti_header(h, 0, 2, 8, 0.0f, 0.0f);
    h[0] = 7;
    write_bytes(path("d.nii"), "wb", h, sizeof h);
    bad(path("d.nii"), NULL, VDI_ENC_ERR_HEADER, "sizeof_hdr");
    nifti_header(h, 0, 2, 8, 0.0f, 0.0f);
    memcpy(h + 344, "ni1\0", 4);
    write_bytes(path("e.nii"), "wb", h, sizeof h);
    bad(path("e.nii"), NULL, VDI_ENC_ERR_HEADER, "magic");
    nifti_header(h, 0, 2, 8, 0.0f, 0.0f);
    write_bytes(path("f.nii"), "wb", h, sizeof h);
    write_bytes(path("f.nii"), "ab", u8data, 5);
    bad(path("f.nii"), NULL, VDI_ENC_ERR_TRUNCATED, "data");
    write_bytes(path("g.nii"), "wb", h, 100);
    bad(path("g.nii"), NULL, VDI_ENC_ERR_TRUNCATED, "sizeof_hdr");
    nifti_header(h, 0, 2, 8, 0.0f, 0.0f);
    h[42] = 0;
    h[43] = 0;   /* dim[1] = 0 */
    write_bytes(path("h.nii"), "wb", h, sizeof h);
    bad(path("h.nii"), NULL, VDI_ENC_ERR_HEADER, "dim[1]");
}

static void test_raw_and_phantoms(void)
{
    char spec[700];
    vdi_volume *v;
    unsigned char le[48];
    int i;
    for (i = 0; i < 24; i++) {
        le[2 * i] = (unsigned char)(i * 10);
        le[2 * i + 1] = 1;
    }
    write_bytes(path("r.bin"), "wb", le, sizeof le);
    snprintf(spec, sizeof spec, "raw:%s:4x3x2:u16:0.5,1,2", path("r.bin"));
    v = ok(spec);
    if (v) {
        CHECK(v->data[1] == 266.0f && v->spacing[0] == 0.5 && v->spacing[2] == 2.0, "raw u16");
        vdi_volume_destroy(v);
    }
    snprintf(spec, sizeof spec, "raw:%s:4x3x2:u8", path("r.bin"));
    v = ok(spec);
    if (v) {
        CHECK(v->data[1] == 1.0f && v->spacing[1] == 1.0, "raw u8 default spacing");
        vdi_volume_destroy(v);
    }
    snprintf(spec, sizeof spec, "raw:%s:4x3x2:f32", path("r.bin"));
    bad(spec, NULL, VDI_ENC_ERR_TRUNCATED, "voxels");
    snprintf(spec, sizeof spec, "raw:%s:4x3:u8", path("r.bin"));
    bad(spec, NULL, VDI_ENC_ERR_HEADER, "size");
    snprintf(spec, sizeof spec, "raw:%s:4x3x2:u32", path("r.bin"));
    bad(spec, NULL, VDI_ENC_ERR_HEADER, "type");
    snprintf(spec, sizeof spec, "raw:%s:4x3x2:u8:1,0,1", path("r.bin"));
    bad(spec, NULL, VDI_ENC_ERR_HEADER, "spacing");
    bad("raw:/nonexistent/x.bin:4x3x2:u8", NULL, VDI_ENC_ERR_IO, "x.bin");

    v = ok("phantom:shepp-logan:16");
    if (v) {
        CHECK(v->dim[0] == 16 && v->vmax > 0.99f && v->vmax < 1.01f && v->vmin > -0.01f,
              "shepp-logan range %g..%g", v->vmin, v->vmax);
        /* The centre is brain (1 - 0.8); the corner is outside the head. */
        CHECK(v->data[0] == 0.0f, "corner %g", v->data[0]);
        vdi_volume_destroy(v);
    }
    v = ok("phantom:marschner-lobb");
    if (v) {
        CHECK(v->dim[0] == 64 && v->vmin >= 0.0f && v->vmax <= 1.0f, "ml range %g %g", v->vmin,
              v->vmax);
        vdi_volume_destroy(v);
    }
    v = ok("phantom:shepp-logan");
    if (v) {
        CHECK(v->dim[0] == 128, "default size %u", v->dim[0]);
        vdi_volume_destroy(v);
    }
    bad("phantom:cube", NULL, VDI_ENC_ERR_ARG, "unknown phantom");
    bad("phantom:shepp-logan:1", NULL, VDI_ENC_ERR_ARG, "size");
    bad("phantom:shepp-logan:12x", NULL, VDI_ENC_ERR_ARG, "size");
    bad("volume.vtk", NULL, VDI_ENC_ERR_ARG, "unknown input");
}

static void test_tf(void)
{
    vdi_tf tf;
    vdi_enc_error e;
    float c[4];
    static const char *names[] = { "ct-bone", "ct-soft", "mri", "phantom", "ml" };
    size_t i;
    for (i = 0; i < 5; i++)
        CHECK(vdi_tf_preset(names[i], &tf) == VDI_ENC_OK && tf.count >= 2, "preset %s",
              names[i]);
    CHECK(vdi_tf_preset("nope", &tf) == VDI_ENC_ERR_ARG, "unknown preset");
    CHECK(vdi_tf_parse("# test\nunits data\n100 1 0 0 0\n200 0 0 1 0.5 # peak\n\n", "t", &tf,
                       &e) == VDI_ENC_OK,
          "parse: %s", e.message);
    CHECK(tf.data_units == 1 && tf.count == 2, "units/count");
    vdi_tf_eval(&tf, 150.0, 0.0, 1000.0, c);
    CHECK(fabsf(c[0] - 0.5f) < 1e-6f && fabsf(c[3] - 0.25f) < 1e-6f, "eval %g %g", c[0], c[3]);
    vdi_tf_eval(&tf, 50.0, 0.0, 1000.0, c);
    CHECK(c[3] == 0.0f && c[0] == 1.0f, "below the first point");
    CHECK(vdi_tf_parse("0.5 1 1 1 0.1\n0.2 1 1 1 0.1\n", "t", &tf, &e) == VDI_ENC_ERR_TF &&
              strstr(e.message, "t:2"),
          "decreasing values: %s", e.message);
    CHECK(vdi_tf_parse("0.5 1 1 1 1.5\n", "t", &tf, &e) == VDI_ENC_ERR_TF, "opacity > 1");
    CHECK(vdi_tf_parse("0.5 1 1 1\n", "t", &tf, &e) == VDI_ENC_ERR_TF, "four columns");
    CHECK(vdi_tf_parse("0.5 1 1 1 0 x\n", "t", &tf, &e) == VDI_ENC_ERR_TF, "extra text");
    CHECK(vdi_tf_parse("units furlongs\n", "t", &tf, &e) == VDI_ENC_ERR_TF, "bad units");
    CHECK(vdi_tf_parse("# nothing\n", "t", &tf, &e) == VDI_ENC_ERR_TF, "no points");
    write_bytes(path("tf.txt"), "wb", "0 0 0 0 0\n1 1 1 1 0.3\n", 22);
    CHECK(vdi_tf_resolve(path("tf.txt"), &tf, &e) == VDI_ENC_OK && tf.count == 2, "tf file");
    CHECK(vdi_tf_resolve(path("none.txt"), &tf, &e) == VDI_ENC_ERR_IO, "missing tf file");
}

int main(void)
{
    if (!files_open("vdi_test_readers"))
        return 1;
    test_nrrd();
    test_nrrd_hostile();
    test_nifti();
    test_raw_and_phantoms();
    test_tf();
    files_close();
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("readers: all checks passed\n");
    return 0;
}
