/* gen.c — writes the conformance suite of spec/vdi-format.md: valid files
 * (with the CRC-32 of their canonical dump, computed from the in-memory
 * image the file was written from, not by reading the file back) and
 * invalid files named after the one rule each breaks. Deterministic: the
 * same bytes on every run, so `make` can check the committed files.
 *
 *   conformance_gen DIR     writes the .vdi files, their .txt dumps and
 *                           DIR/MANIFEST
 *
 * MANIFEST lines: NAME EXPECT [EXPECT_MAX]. EXPECT is `valid crc32:X:LEN` or
 * the rule id that the default limits must report; EXPECT_MAX, when given,
 * is the rule reported with every limit raised to its maximum. */
#include "internal.h"
#include "testutil.h"
#include "dump.h"

#include <math.h>
#include <zlib.h>

/* HEAD payload offsets (spec §4.1). */
enum {
    H_MAJOR = 0, H_WIDTH = 4, H_HEIGHT = 8, H_TW = 12, H_TH = 14, H_PROJ = 16,
    H_LAYOUT = 17, H_RESERVED = 18, H_VIEW = 20, H_PROJM = 148, H_BMIN = 276,
    H_BMAX = 300, H_UP = 324, H_NEAR = 348, H_FAR = 356, H_TOTAL = 364,
    H_MAXLIST = 372
};

static const char *outdir;
static FILE *manifest;
static int files;

/* ---- a file as a list of chunks ---------------------------------------- */

#define MAXCH 64
typedef struct gch {
    char type[5];
    unsigned char *d;
    size_t len;
    int bad_crc;
} gch;
typedef struct gfile {
    gch c[MAXCH];
    int n;
} gfile;

static void die(const char *what)
{
    fprintf(stderr, "conformance_gen: %s\n", what);
    exit(1);
}

static void parse(const unsigned char *b, size_t size, gfile *g)
{
    size_t pos = 8;
    memset(g, 0, sizeof *g);
    while (pos < size) {
        gch *c = &g->c[g->n++];
        if (g->n > MAXCH)
            die("too many chunks");
        c->len = vdi__rd32(b + pos);
        memcpy(c->type, b + pos + 4, 4);
        c->d = (unsigned char *)malloc(c->len + 1);
        memcpy(c->d, b + pos + 8, c->len);
        pos += c->len + 12;
    }
}

static void copy(const gfile *a, gfile *b)
{
    int i;
    *b = *a;
    for (i = 0; i < a->n; i++) {
        b->c[i].d = (unsigned char *)malloc(a->c[i].len + 1);
        memcpy(b->c[i].d, a->c[i].d, a->c[i].len);
    }
}

static void release(gfile *g)
{
    int i;
    for (i = 0; i < g->n; i++)
        free(g->c[i].d);
    g->n = 0;
}

static int find(const gfile *g, const char *type, int nth)
{
    int i;
    for (i = 0; i < g->n; i++)
        if (memcmp(g->c[i].type, type, 4) == 0 && nth-- == 0)
            return i;
    die("chunk not found");
    return -1;
}

/* d may point into the chunk's own payload. */
static void set_payload(gch *c, const unsigned char *d, size_t len)
{
    unsigned char *n = (unsigned char *)malloc(len + 1);
    if (len)
        memcpy(n, d, len);
    free(c->d);
    c->d = n;
    c->len = len;
}

static void insert(gfile *g, int at, const char *type, const unsigned char *d, size_t len)
{
    if (g->n == MAXCH)
        die("too many chunks");
    memmove(&g->c[at + 1], &g->c[at], (size_t)(g->n - at) * sizeof g->c[0]);
    g->n++;
    memset(&g->c[at], 0, sizeof g->c[at]);
    memcpy(g->c[at].type, type, 4);
    g->c[at].d = NULL;
    set_payload(&g->c[at], d, len);
}

static void remove_chunk(gfile *g, int at)
{
    free(g->c[at].d);
    memmove(&g->c[at], &g->c[at + 1], (size_t)(g->n - at - 1) * sizeof g->c[0]);
    g->n--;
}

/* Serialises; with fix_offsets the TIDX entries get the offsets of the
 * TILE chunks in file order (as a writer would). */
static unsigned char *serialize(gfile *g, size_t *size, int fix_offsets)
{
    size_t total = 8, pos;
    int i, tiles = 0, tidx = -1;
    unsigned char *b;
    for (i = 0; i < g->n; i++)
        total += g->c[i].len + 12;
    if (fix_offsets) {
        for (i = 0; i < g->n; i++)
            if (memcmp(g->c[i].type, "TIDX", 4) == 0)
                tidx = i;
        pos = 8;
        for (i = 0; i < g->n; i++) {
            if (memcmp(g->c[i].type, "TILE", 4) == 0 && tidx >= 0 &&
                12 + 24 * (size_t)(tiles + 1) <= g->c[tidx].len) {
                vdi__wr64(g->c[tidx].d + 12 + 24 * (size_t)tiles + 16, pos);
                tiles++;
            }
            pos += g->c[i].len + 12;
        }
    }
    b = (unsigned char *)malloc(total);
    memcpy(b, vdi__signature, 8);
    pos = 8;
    for (i = 0; i < g->n; i++) {
        gch *c = &g->c[i];
        uint32_t crc;
        vdi__wr32(b + pos, (uint32_t)c->len);
        memcpy(b + pos + 4, c->type, 4);
        memcpy(b + pos + 8, c->d, c->len);
        crc = vdi__crc(b + pos + 4, b + pos + 8, (uint32_t)c->len);
        vdi__wr32(b + pos + 8 + c->len, c->bad_crc ? crc ^ 0x00010000u : crc);
        pos += c->len + 12;
    }
    *size = total;
    return b;
}

/* ---- output ------------------------------------------------------------ */

static void put_file(const char *name, const void *d, size_t len)
{
    char path[1024];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", outdir, name);
    f = fopen(path, "wb");
    if (!f || (len && fwrite(d, 1, len, f) != len) || fclose(f) != 0)
        die(path);
    files++;
}

static void emit_bytes(const char *name, const unsigned char *b, size_t len,
                       const char *expect, const char *expect_max)
{
    put_file(name, b, len);
    fprintf(manifest, "%s %s%s%s\n", name, expect, expect_max ? " " : "",
            expect_max ? expect_max : "");
}

static void emit(const char *name, gfile *g, int fix_offsets, const char *rule,
                 const char *rule_max)
{
    size_t len;
    unsigned char *b = serialize(g, &len, fix_offsets);
    emit_bytes(name, b, len, rule, rule_max);
    free(b);
}

/* Writes img (unchecked when check == 0) into *g, as a file format 1.0
 * file (filters 0 and 1) or, v11, with filter 2 where it is smaller. */
static void build_v(const vdi_image *img, int level, int no_meta, int check, int v11,
                    gfile *g)
{
    vdi__buf b;
    vdi_write_options o;
    vdi_error err;
    memset(&b, 0, sizeof b);
    memset(&o, 0, sizeof o);
    o.level = level;
    o.no_meta = no_meta;
    o.format_1_0 = !v11;
    if (vdi__write_buf(img, &o, check, &b, &err) != VDI_OK) {
        fprintf(stderr, "write: %s %s\n", err.rule, err.message);
        die("writer failed");
    }
    parse(b.p, b.len, g);
    vdi__buf_free(&b);
}

/* The files of spec 1.1 and before: format 1.0, byte for byte as then. */
static void build(const vdi_image *img, int level, int no_meta, int check, gfile *g)
{
    build_v(img, level, no_meta, check, 0, g);
}

/* A valid file: its dump digest comes from the source image, with the
 * layout the spec says a writer picks (given by the caller). */
static void emit_valid(const char *name, vdi_image *img, uint32_t layout, gfile *g,
                       int write_dump)
{
    char digest[32], expect[48], txt[256];
    vdi_header keep = img->h;
    vdi_header_resolve(&img->h);
    img->h.layout = layout;
    dump_digest(img, digest);
    if (write_dump) {
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        dump_image(img, f);
        fclose(f);
        snprintf(txt, sizeof txt, "%.*s.txt", (int)(strlen(name) - 4), name);
        put_file(txt, buf, len);
        free(buf);
    }
    img->h = keep;
    snprintf(expect, sizeof expect, "valid %s", digest);
    emit(name, g, 0, expect, NULL);
}

/* ---- images ------------------------------------------------------------ */

/* Compressible: two supersegments per pixel on a smooth pattern. */
static vdi_image *smooth(uint32_t w, uint32_t h, uint32_t t)
{
    vdi_header hd;
    vdi_image *img;
    uint64_t p, pixels = (uint64_t)w * h;
    tu_camera(&hd, w, h, 0);
    hd.tile_width = hd.tile_height = t;
    if (vdi_image_create(&hd, NULL, &img) != VDI_OK)
        die("create");
    for (p = 0; p < pixels; p++)
        img->offsets[p + 1] = img->offsets[p] + 2;
    vdi_image_alloc(img, 2 * pixels, 0, 1);
    for (p = 0; p < pixels; p++) {
        vdi_qsegment *q = &img->qseg[2 * p];
        uint16_t base = (uint16_t)(1000 + 10 * (p % w) + 7 * (p / w));
        q[0].front = base;
        q[0].back = (uint16_t)(base + 100);
        q[1].front = (uint16_t)(base + 300);
        q[1].back = (uint16_t)(base + 450);
        q[0].r = 200; q[0].g = 100; q[0].b = 50; q[0].a = 128;
        q[1].r = 20; q[1].g = 40; q[1].b = 60; q[1].a = 255;
    }
    vdi_image_set_meta(img, "generator", "spec/conformance/gen.c");
    return img;
}

static void valid_random(const char *name, uint32_t w, uint32_t h, uint32_t t, int kind,
                         uint32_t maxlen, uint64_t seed, int level)
{
    vdi_image *img = tu_random(w, h, t, t, kind, maxlen, seed);
    gfile g;
    vdi_image_set_meta(img, "generator", "spec/conformance/gen.c");
    vdi_image_set_meta(img, "gamma", "0.02");
    build(img, level, 0, 1, &g);
    emit_valid(name, img, tu_layout(img), &g, 1);
    release(&g);
    vdi_image_destroy(img);
}

/* ---- HEAD edits ---------------------------------------------------------- */

static void head_edit(const gfile *base, const char *name, const char *rule,
                      const char *rule_max, size_t off, const void *bytes, size_t n)
{
    gfile g;
    copy(base, &g);
    memcpy(g.c[find(&g, "HEAD", 0)].d + off, bytes, n);
    emit(name, &g, 0, rule, rule_max);
    release(&g);
}

static void head_u16(const gfile *b, const char *name, const char *rule, size_t off,
                     uint16_t v)
{
    unsigned char x[2];
    vdi__wr16(x, v);
    head_edit(b, name, rule, NULL, off, x, 2);
}

static void head_u32(const gfile *b, const char *name, const char *rule, size_t off,
                     uint32_t v)
{
    unsigned char x[4];
    vdi__wr32(x, v);
    head_edit(b, name, rule, NULL, off, x, 4);
}

static void head_f64(const gfile *b, const char *name, const char *rule, size_t off,
                     double v)
{
    unsigned char x[8];
    vdi__wrf64(x, v);
    head_edit(b, name, rule, NULL, off, x, 8);
}

/* ---- TILE payload helpers ------------------------------------------------ */

static unsigned char *tile_inflate(const gch *c, size_t *len)
{
    uLongf n = (uLongf)vdi__rd64(c->d + 8);
    unsigned char *out = (unsigned char *)malloc(n + 64);
    if (c->d[4] != 1 || uncompress(out, &n, c->d + 24, (uLong)(c->len - 24)) != Z_OK)
        die("tile is not zlib-compressed");
    *len = n;
    return out;
}

/* Replaces a TILE's packed bytes (keeps its declared unpacked length). */
static void tile_repack(gch *c, const unsigned char *packed, size_t plen)
{
    unsigned char *d = (unsigned char *)malloc(24 + plen);
    memcpy(d, c->d, 24);
    vdi__wr64(d + 16, plen);
    memcpy(d + 24, packed, plen);
    set_payload(c, d, 24 + plen);
    free(d);
}

static void tile_deflate_into(gch *c, const unsigned char *raw, size_t len)
{
    uLongf n = compressBound((uLong)len);
    unsigned char *z = (unsigned char *)malloc(n);
    if (compress2(z, &n, raw, (uLong)len, 6) != Z_OK)
        die("compress2");
    tile_repack(c, z, n);
    free(z);
}

/* ---- the suite ------------------------------------------------------------ */

static void framing(const gfile *base, const unsigned char *bytes, size_t size)
{
    gfile g;
    unsigned char *b;
    size_t pos, i;
    char name[128];
    int k;

    /* R-0101: a wrong first byte, and what a text-mode transfer does. */
    b = (unsigned char *)malloc(size + 1);
    memcpy(b, bytes, size);
    b[0] = 'V';
    emit_bytes("R-0101_bad_signature.vdi", b, size, "R-0101", NULL);
    memcpy(b, bytes, 4);
    memcpy(b + 4, bytes + 5, size - 5); /* CR LF -> LF */
    emit_bytes("R-0101_text_mode_crlf_to_lf.vdi", b, size - 1, "R-0101", NULL);
    memcpy(b, bytes, size);
    b[0] = 0x09; /* 7-bit transfer strips the high bit */
    emit_bytes("R-0101_high_bit_stripped.vdi", b, size, "R-0101", NULL);
    free(b);

    /* R-0102: truncation at every chunk boundary and inside every chunk. */
    emit_bytes("R-0102_empty_file.vdi", bytes, 0, "R-0102", NULL);
    emit_bytes("R-0102_truncated_in_signature.vdi", bytes, 5, "R-0102", NULL);
    pos = 8;
    for (k = 0; k < base->n; k++) {
        const gch *c = &base->c[k];
        snprintf(name, sizeof name, "R-0102_truncated_before_chunk%02d_%s.vdi", k, c->type);
        emit_bytes(name, bytes, pos, "R-0102", NULL);
        snprintf(name, sizeof name, "R-0102_truncated_in_chunk%02d_%s_length.vdi", k,
                 c->type);
        emit_bytes(name, bytes, pos + 2, "R-0102", NULL);
        if (c->len > 1) {
            snprintf(name, sizeof name, "R-0102_truncated_in_chunk%02d_%s_payload.vdi",
                     k, c->type);
            emit_bytes(name, bytes, pos + 8 + c->len / 2, "R-0102", NULL);
        }
        snprintf(name, sizeof name, "R-0102_truncated_in_chunk%02d_%s_crc.vdi", k, c->type);
        emit_bytes(name, bytes, pos + 8 + c->len + 3, "R-0102", NULL);
        pos += c->len + 12;
    }

    /* R-0103 .. R-0109: chunk structure. */
    copy(base, &g);
    memcpy(g.c[find(&g, "meta", 0)].type, "me7a", 4);
    emit("R-0103_chunk_type_not_letters.vdi", &g, 1, "R-0103", NULL);
    release(&g);

    copy(base, &g);
    g.c[find(&g, "HEAD", 0)].bad_crc = 1;
    emit("R-0104_bad_crc_HEAD.vdi", &g, 0, "R-0104", NULL);
    release(&g);
    copy(base, &g);
    g.c[find(&g, "TIDX", 0)].bad_crc = 1;
    emit("R-0104_bad_crc_TIDX.vdi", &g, 0, "R-0104", NULL);
    release(&g);
    copy(base, &g);
    g.c[find(&g, "TILE", 1)].bad_crc = 1;
    emit("R-0104_bad_crc_TILE.vdi", &g, 0, "R-0104", NULL);
    release(&g);
    copy(base, &g);
    g.c[find(&g, "VEND", 0)].bad_crc = 1;
    emit("R-0104_bad_crc_VEND.vdi", &g, 0, "R-0104", NULL);
    release(&g);
    copy(base, &g);
    g.c[find(&g, "TILE", 0)].d[30] ^= 0x40; /* a payload bit, CRC left as it was */
    {
        size_t len;
        unsigned char *s = serialize(&g, &len, 0);
        /* restore the original CRC so that only the payload changed */
        size_t at = 8;
        int i2;
        for (i2 = 0; i2 < find(&g, "TILE", 0); i2++)
            at += g.c[i2].len + 12;
        memcpy(s + at + 8 + g.c[find(&g, "TILE", 0)].len,
               bytes + at + 8 + g.c[find(&g, "TILE", 0)].len, 4);
        emit_bytes("R-0104_tile_payload_bit_flip.vdi", s, len, "R-0104", NULL);
        free(s);
    }
    release(&g);

    copy(base, &g);
    insert(&g, 1, "XTRA", (const unsigned char *)"abc", 3);
    emit("R-0105_unknown_critical_chunk.vdi", &g, 1, "R-0105", NULL);
    release(&g);

    copy(base, &g);
    {
        gch h = g.c[0];
        g.c[0] = g.c[1];
        g.c[1] = h;
    }
    emit("R-0106_head_not_first.vdi", &g, 1, "R-0106", NULL);
    release(&g);
    copy(base, &g);
    insert(&g, 1, "HEAD", base->c[0].d, base->c[0].len);
    emit("R-0106_two_head_chunks.vdi", &g, 1, "R-0106", NULL);
    release(&g);

    copy(base, &g);
    {
        int m = find(&g, "meta", 0), t = find(&g, "TIDX", 0);
        gch h = g.c[m];
        g.c[m] = g.c[t];
        g.c[t] = h;
    }
    emit("R-0107_meta_after_TIDX.vdi", &g, 1, "R-0107", NULL);
    release(&g);
    copy(base, &g);
    {
        int t = find(&g, "TIDX", 0);
        insert(&g, t + 1, "TIDX", g.c[t].d, g.c[t].len);
    }
    emit("R-0107_two_TIDX_chunks.vdi", &g, 1, "R-0107", NULL);
    release(&g);
    copy(base, &g);
    remove_chunk(&g, find(&g, "TIDX", 0));
    emit("R-0107_no_TIDX.vdi", &g, 0, "R-0107", NULL);
    release(&g);
    copy(base, &g);
    insert(&g, find(&g, "meta", 0), "meta", g.c[find(&g, "meta", 0)].d,
           g.c[find(&g, "meta", 0)].len);
    emit("R-0107_two_meta_chunks.vdi", &g, 1, "R-0107", NULL);
    release(&g);

    b = (unsigned char *)malloc(size + 1);
    memcpy(b, bytes, size);
    b[size] = 0;
    emit_bytes("R-0108_trailing_byte_after_VEND.vdi", b, size + 1, "R-0108", NULL);
    free(b);
    copy(base, &g);
    insert(&g, g.n, "VEND", NULL, 0);
    emit("R-0108_two_VEND_chunks.vdi", &g, 0, "R-0108", NULL);
    release(&g);
    copy(base, &g);
    insert(&g, g.n, "xtra", (const unsigned char *)"late", 4);
    emit("R-0108_ancillary_after_VEND.vdi", &g, 0, "R-0108", NULL);
    release(&g);

    copy(base, &g);
    {
        gch *h = &g.c[0];
        unsigned char d[VDI__HEAD_LEN + 4];
        memcpy(d, h->d, h->len);
        memset(d + h->len, 0, 4);
        set_payload(h, d, h->len + 4);
    }
    emit("R-0109_HEAD_wrong_length.vdi", &g, 1, "R-0109", NULL);
    release(&g);
    copy(base, &g);
    set_payload(&g.c[find(&g, "VEND", 0)], (const unsigned char *)"x", 1);
    emit("R-0109_VEND_not_empty.vdi", &g, 0, "R-0109", NULL);
    release(&g);
    copy(base, &g);
    {
        gch *t = &g.c[find(&g, "TIDX", 0)];
        set_payload(t, t->d, t->len - 24); /* one entry short of its count */
    }
    emit("R-0109_TIDX_length_disagrees_with_count.vdi", &g, 1, "R-0109", NULL);
    release(&g);
    copy(base, &g);
    set_payload(&g.c[find(&g, "TILE", 0)], g.c[find(&g, "TILE", 0)].d, 20);
    emit("R-0109_TILE_shorter_than_its_header.vdi", &g, 1, "R-0109", NULL);
    release(&g);

    /* An unknown ancillary chunk is skipped: the file stays valid. */
    (void)i;
}

static void header_rules(const gfile *one, const gfile *ortho)
{
    double zero16[16];
    memset(zero16, 0, sizeof zero16);
    head_u16(one, "R-0201_major_version_2.vdi", "R-0201", H_MAJOR, 2);
    head_u32(one, "R-0202_width_0.vdi", "R-0202", H_WIDTH, 0);
    {
        unsigned char z[8] = { 0 };
        head_edit(one, "R-0202_image_0x0.vdi", "R-0202", NULL, H_WIDTH, z, 8);
    }
    head_u16(one, "R-0203_tile_width_0.vdi", "R-0203", H_TW, 0);
    head_u16(one, "R-0203_tile_height_4097.vdi", "R-0203", H_TH, 4097);
    {
        unsigned char v = 2;
        head_edit(one, "R-0204_projection_2.vdi", "R-0204", NULL, H_PROJ, &v, 1);
        v = 0x04;
        head_edit(one, "R-0205_reserved_layout_bit.vdi", "R-0205", NULL, H_LAYOUT, &v, 1);
    }
    head_u16(one, "R-0205_reserved_field_set.vdi", "R-0205", H_RESERVED, 1);
    head_f64(one, "R-0206_nan_in_view.vdi", "R-0206", H_VIEW + 8 * 5, NAN);
    head_f64(one, "R-0206_inf_in_projection.vdi", "R-0206", H_PROJM + 8 * 0, INFINITY);
    head_f64(one, "R-0206_negative_inf_in_view.vdi", "R-0206", H_VIEW + 8 * 14, -INFINITY);
    {
        unsigned char m[128];
        int i;
        for (i = 0; i < 16; i++)
            vdi__wrf64(m + 8 * i, 0.0);
        head_edit(one, "R-0207_singular_view.vdi", "R-0207", NULL, H_VIEW, m, 128);
    }
    head_f64(one, "R-0208_singular_projection.vdi", "R-0208", H_PROJM + 8 * 0, 0.0);
    head_f64(one, "R-0209_projection_row3_not_perspective.vdi", "R-0209",
             H_PROJM + 8 * 11, -0.5);
    {
        unsigned char v = 1; /* perspective matrix, ortho flag */
        head_edit(one, "R-0209_projection_kind_mismatch.vdi", "R-0209", NULL, H_PROJ, &v, 1);
    }
    {
        /* spec §4.6: |det| <= 2^-30 of the sum of its terms' absolute values.
         * view: column 1 := column 0 + 1e-12 column 1 (all but 12 digits
         * cancel); proj: the top-left 2 x 2 [a a; b(1 - 1e-12) b]. A cofactor
         * expansion along any row or column finds det != 0 in both. */
        const unsigned char *hp = one->c[find(one, "HEAD", 0)].d;
        unsigned char m[128];
        int i;
        memcpy(m, hp + H_VIEW, 128);
        for (i = 0; i < 4; i++)
            vdi__wrf64(m + 8 * (4 + i), vdi__rdf64(hp + H_VIEW + 8 * i) +
                                            1e-12 * vdi__rdf64(hp + H_VIEW + 8 * (4 + i)));
        head_edit(one, "R-0207_view_nearly_singular.vdi", "R-0207", NULL, H_VIEW, m, 128);
        memcpy(m, hp + H_PROJM, 128);
        vdi__wrf64(m + 8 * 4, vdi__rdf64(hp + H_PROJM));
        vdi__wrf64(m + 8 * 1, vdi__rdf64(hp + H_PROJM + 8 * 5) * (1.0 - 1e-12));
        head_edit(one, "R-0208_projection_nearly_singular.vdi", "R-0208", NULL, H_PROJM, m,
                  128);
    }
    head_f64(one, "R-0210_far_beyond_float32.vdi", "R-0210", H_FAR, 1e39);
    head_f64(one, "R-0210_far_not_after_near.vdi", "R-0210", H_FAR, 0.5);
    head_f64(one, "R-0210_near_zero_perspective.vdi", "R-0210", H_NEAR, 0.0);
    head_f64(one, "R-0210_far_nan.vdi", "R-0210", H_FAR, NAN);
    {
        /* far - near = 2e308 overflows: every code would decode to inf or
         * NaN (spec §6), so nothing could be drawn. */
        unsigned char d[16];
        vdi__wrf64(d, -1e308);
        vdi__wrf64(d + 8, 1e308);
        head_edit(ortho, "R-0210_far_minus_near_overflows.vdi", "R-0210", NULL, H_NEAR, d, 16);
    }
    head_f64(one, "R-0211_bounds_min_after_max.vdi", "R-0211", H_BMIN, 5.0);
    head_f64(one, "R-0211_bounds_inf.vdi", "R-0211", H_BMAX + 16, INFINITY);
    {
        unsigned char z[24] = { 0 };
        head_edit(one, "R-0212_up_zero.vdi", "R-0212", NULL, H_UP, z, 24);
    }
    head_u32(one, "R-0213_max_per_list_over_65535.vdi", "R-0213", H_MAXLIST, 65536);
    head_u32(one, "R-0213_max_per_list_zero_with_supersegments.vdi", "R-0213",
             H_MAXLIST, 0);
}

static void list_rules(void)
{
    vdi_image *img = tu_random(12, 10, 4, 4, TU_RGBA, 4, 77);
    gfile g;
    uint64_t p, at = 0;
    /* the first pixel with two or more supersegments */
    for (p = 0; p < 120; p++)
        if (img->offsets[p + 1] - img->offsets[p] >= 2) {
            at = img->offsets[p];
            break;
        }
    {
        vdi_qsegment keep = img->qseg[at];
        img->qseg[at].front = (uint16_t)(img->qseg[at].back + 1);
        build(img, 0, 1, 0, &g);
        emit("R-0301_front_after_back.vdi", &g, 0, "R-0301", NULL);
        release(&g);
        img->qseg[at] = keep;
    }
    {
        vdi_qsegment keep = img->qseg[at + 1];
        img->qseg[at + 1].front = (uint16_t)(img->qseg[at].back - 1);
        build(img, 0, 1, 0, &g);
        emit("R-0302_overlapping_supersegments.vdi", &g, 0, "R-0302", NULL);
        release(&g);
        img->qseg[at + 1] = keep;
        keep = img->qseg[at + 1];
        img->qseg[at + 1].front = (uint16_t)(img->qseg[at].front - 1);
        img->qseg[at + 1].back = (uint16_t)(img->qseg[at].front - 1);
        build(img, 0, 1, 0, &g);
        emit("R-0302_list_not_sorted.vdi", &g, 0, "R-0302", NULL);
        release(&g);
        img->qseg[at + 1] = keep;
    }
    vdi_image_destroy(img);
}

static void tile_rules(const gfile *base, const gfile *stored)
{
    gfile g;
    int t;
    unsigned char *raw;
    size_t rawlen;

    copy(base, &g);
    vdi__wr32(g.c[find(&g, "TIDX", 0)].d, 7);
    emit("R-0401_tile_grid_disagrees.vdi", &g, 0, "R-0401", NULL);
    release(&g);

    copy(base, &g);
    {
        unsigned char *e = g.c[find(&g, "TIDX", 0)].d + 12;
        vdi__wr32(e + 24, vdi__rd32(e)); /* entry 1 repeats entry 0's index */
    }
    emit("R-0402_tile_indices_not_increasing.vdi", &g, 0, "R-0402", NULL);
    release(&g);
    copy(base, &g);
    {
        unsigned char *d = g.c[find(&g, "TIDX", 0)].d;
        uint32_t n = vdi__rd32(d + 8);
        vdi__wr32(d + 12 + 24 * (n - 1), 1000);
    }
    emit("R-0402_tile_index_out_of_range.vdi", &g, 0, "R-0402", NULL);
    release(&g);
    copy(base, &g);
    vdi__wr32(g.c[find(&g, "TIDX", 0)].d + 12 + 4, 1);
    emit("R-0402_entry_reserved_field_set.vdi", &g, 0, "R-0402", NULL);
    release(&g);

    copy(base, &g);
    {
        unsigned char *e = g.c[find(&g, "TIDX", 0)].d + 12, tmp[8];
        memcpy(tmp, e + 16, 8); /* swap the offsets of entries 0 and 1 */
        memcpy(e + 16, e + 24 + 16, 8);
        memcpy(e + 24 + 16, tmp, 8);
    }
    emit("R-0403_offsets_not_monotonic.vdi", &g, 0, "R-0403", NULL);
    release(&g);
    copy(base, &g);
    vdi__wr64(g.c[find(&g, "TIDX", 0)].d + 12 + 16,
              vdi__rd64(g.c[find(&g, "TIDX", 0)].d + 12 + 16) + 1);
    emit("R-0403_offset_off_by_one.vdi", &g, 0, "R-0403", NULL);
    release(&g);
    copy(base, &g);
    {
        int last = find(&g, "VEND", 0) - 1;
        remove_chunk(&g, last);
    }
    emit("R-0403_missing_TILE_chunk.vdi", &g, 1, "R-0403", NULL);
    release(&g);

    copy(base, &g);
    vdi__wr32(g.c[find(&g, "TILE", 0)].d, 5);
    emit("R-0404_TILE_index_disagrees_with_TIDX.vdi", &g, 0, "R-0404", NULL);
    release(&g);

    copy(base, &g);
    vdi__wr64(g.c[0].d + H_TOTAL, vdi__rd64(g.c[0].d + H_TOTAL) + 1);
    emit("R-0405_header_total_disagrees.vdi", &g, 0, "R-0405", NULL);
    release(&g);
    /* A count table that disagrees with the payload: the first list of a
     * stored tile (filter 0: counts come first) loses a supersegment,
     * nothing else changes. */
    copy(stored, &g);
    {
        gch *c = &g.c[find(&g, "TILE", 0)];
        vdi__wr16(c->d + 24, (uint16_t)(vdi__rd16(c->d + 24) - 1));
    }
    emit("R-0405_count_table_sum_disagrees.vdi", &g, 0, "R-0405", NULL);
    release(&g);
    /* ... and one that the index agrees with but the payload cannot hold. */
    copy(stored, &g);
    {
        gch *c = &g.c[find(&g, "TILE", 0)];
        unsigned char *e = g.c[find(&g, "TIDX", 0)].d + 12;
        vdi__wr16(c->d + 24, (uint16_t)(vdi__rd16(c->d + 24) - 1));
        vdi__wr64(e + 8, vdi__rd64(e + 8) - 1);
        vdi__wr64(g.c[0].d + H_TOTAL, vdi__rd64(g.c[0].d + H_TOTAL) - 1);
    }
    emit("R-0407_count_table_disagrees_with_payload.vdi", &g, 0, "R-0407", NULL);
    release(&g);

    copy(base, &g);
    vdi__wr32(g.c[0].d + H_MAXLIST, vdi__rd32(g.c[0].d + H_MAXLIST) + 1);
    emit("R-0406_max_per_list_too_large.vdi", &g, 0, "R-0406", NULL);
    release(&g);
    copy(base, &g);
    vdi__wr32(g.c[0].d + H_MAXLIST, vdi__rd32(g.c[0].d + H_MAXLIST) - 1);
    emit("R-0406_list_longer_than_max_per_list.vdi", &g, 0, "R-0406", NULL);
    release(&g);

    t = find(base, "TILE", 0);
    copy(base, &g);
    vdi__wr64(g.c[t].d + 8, vdi__rd64(g.c[t].d + 8) + 2);
    emit("R-0407_unpacked_size_disagrees.vdi", &g, 0, "R-0407", NULL);
    release(&g);

    copy(base, &g);
    vdi__wr64(g.c[find(&g, "TIDX", 0)].d + 12 + 8, 0);
    emit("R-0408_present_tile_without_supersegments.vdi", &g, 0, "R-0408", NULL);
    release(&g);

    /* R-05xx: compression. */
    copy(base, &g);
    g.c[t].d[4] = 2;
    emit("R-0501_unknown_compression.vdi", &g, 0, "R-0501", NULL);
    release(&g);
    copy(base, &g);
    g.c[t].d[5] = 3;
    emit("R-0501_unknown_filter.vdi", &g, 0, "R-0501", NULL);
    release(&g);
    copy(base, &g);
    vdi__wr16(g.c[t].d + 6, 9);
    emit("R-0501_tile_reserved_field_set.vdi", &g, 0, "R-0501", NULL);
    release(&g);
    copy(base, &g);
    vdi__wr64(g.c[t].d + 16, vdi__rd64(g.c[t].d + 16) + 1);
    emit("R-0502_packed_length_disagrees.vdi", &g, 0, "R-0502", NULL);
    release(&g);
    copy(stored, &g);
    vdi__wr64(g.c[t].d + 8, vdi__rd64(g.c[t].d + 8) + 4);
    emit("R-0503_stored_unpacked_length_disagrees.vdi", &g, 0, "R-0503", NULL);
    release(&g);

    copy(base, &g);
    g.c[t].d[24] ^= 0xFF;
    emit("R-0504_corrupt_zlib_header.vdi", &g, 0, "R-0504", NULL);
    release(&g);
    copy(base, &g);
    g.c[t].d[g.c[t].len - 1] ^= 0x01;
    emit("R-0504_corrupt_zlib_checksum.vdi", &g, 0, "R-0504", NULL);
    release(&g);
    copy(base, &g);
    g.c[t].d[26] |= 0x06; /* first deflate block: BTYPE = 11, reserved */
    emit("R-0504_invalid_deflate_block_type.vdi", &g, 0, "R-0504", NULL);
    release(&g);

    copy(base, &g);
    {
        size_t pl = g.c[t].len - 24;
        unsigned char *z = (unsigned char *)malloc(pl + 3);
        memcpy(z, g.c[t].d + 24, pl);
        memcpy(z + pl, "\x01\x02\x03", 3);
        tile_repack(&g.c[t], z, pl + 3);
        free(z);
    }
    emit("R-0505_bytes_after_zlib_stream.vdi", &g, 1, "R-0505", NULL);
    release(&g);
    copy(base, &g);
    tile_repack(&g.c[t], g.c[t].d + 24, g.c[t].len - 24 - 6);
    emit("R-0505_zlib_stream_cut_short.vdi", &g, 1, "R-0505", NULL);
    release(&g);

    raw = tile_inflate(&base->c[t], &rawlen);
    copy(base, &g);
    memset(raw + rawlen, 0x55, 64);
    tile_deflate_into(&g.c[t], raw, rawlen + 64);
    emit("R-0506_zlib_inflates_past_declared_length.vdi", &g, 1, "R-0506", NULL);
    release(&g);
    copy(base, &g);
    tile_deflate_into(&g.c[t], raw, rawlen - 5);
    emit("R-0506_zlib_inflates_short_of_declared_length.vdi", &g, 1, "R-0506", NULL);
    release(&g);
    /* A compression bomb: a few hundred bytes that claim 2 GiB, past the
     * default 1 GiB limit; the reader refuses before allocating. */
    copy(base, &g);
    {
        size_t big = 1u << 20;
        unsigned char *zeros = (unsigned char *)calloc(1, big);
        tile_deflate_into(&g.c[t], zeros, big);
        vdi__wr64(g.c[t].d + 8, (uint64_t)1 << 31);
        free(zeros);
    }
    emit("R-0703_compression_bomb_past_limit.vdi", &g, 1, "R-0703", NULL);
    release(&g);

    /* Past the inflate ratio: the first tile's TIDX count and HEAD's total
     * grow by 2^24, its header declares the length that count needs (over
     * 128 MiB, within R-0703 and R-0407), and its stream is 1 MiB of zeros
     * deflated (about 1 KiB). Every check of the walk passes; at VEND the
     * tiles unpack to more than 128 x 512 KiB (R-0707). With every limit
     * raised the stream ends short of the declared length: R-0506. */
    copy(base, &g);
    {
        size_t big = 1u << 20;
        unsigned char *zeros = (unsigned char *)calloc(1, big), *hd = g.c[0].d;
        unsigned char *e = g.c[find(&g, "TIDX", 0)].d + 12;
        uint64_t add = (uint64_t)1 << 24, n = vdi__rd64(e + 8) + add, len;
        vdi_header vh;
        uint32_t x0, y0, w, h;
        memset(&vh, 0, sizeof vh);
        vh.width = vdi__rd32(hd + H_WIDTH);
        vh.height = vdi__rd32(hd + H_HEIGHT);
        vh.tile_width = vdi__rd16(hd + H_TW);
        vh.tile_height = vdi__rd16(hd + H_TH);
        vdi__tile_rect(&vh, vdi__rd32(e), &x0, &y0, &w, &h);
        if (!vdi__tile_unpacked_len(hd[H_LAYOUT], (uint64_t)w * h, n, 1, &len))
            die("tile length");
        tile_deflate_into(&g.c[t], zeros, big);
        vdi__wr64(g.c[t].d + 8, len);
        vdi__wr64(e + 8, n);
        vdi__wr64(hd + H_TOTAL, vdi__rd64(hd + H_TOTAL) + add);
        free(zeros);
    }
    emit("R-0707_tiles_unpack_past_the_inflate_ratio.vdi", &g, 1, "R-0707", "R-0506");
    release(&g);
    free(raw);
}

/* base with its meta payload replaced by p (n bytes). */
static void meta_emit(const gfile *base, const unsigned char *p, size_t n, const char *name,
                      const char *rule)
{
    gfile g;
    copy(base, &g);
    set_payload(&g.c[find(&g, "meta", 0)], p, n);
    emit(name, &g, 1, rule, NULL);
    release(&g);
}

static void meta_rules(const gfile *base)
{
    gfile g;
    int m = find(base, "meta", 0);
    copy(base, &g);
    vdi__wr32(g.c[m].d + 4, 0x7FFFFFF0u);
    emit("R-0601_meta_key_overruns_chunk.vdi", &g, 1, "R-0601", NULL);
    release(&g);
    copy(base, &g);
    {
        unsigned char d[256];
        memcpy(d, g.c[m].d, g.c[m].len);
        d[g.c[m].len] = 0;
        set_payload(&g.c[m], d, g.c[m].len + 1);
    }
    emit("R-0601_meta_trailing_byte.vdi", &g, 1, "R-0601", NULL);
    release(&g);
    copy(base, &g);
    vdi__wr32(g.c[m].d, 1000);
    emit("R-0601_meta_count_too_large.vdi", &g, 1, "R-0601", NULL);
    release(&g);
    {
        static const unsigned char bad_utf8[] =
            "\x01\x00\x00\x00" "\x03\x00\x00\x00" "key" "\x02\x00\x00\x00" "\xC0\xAF";
        static const unsigned char nul_key[] =
            "\x01\x00\x00\x00" "\x03\x00\x00\x00" "k\0y" "\x01\x00\x00\x00" "v";
        static const unsigned char empty_key[] =
            "\x01\x00\x00\x00" "\x00\x00\x00\x00" "\x01\x00\x00\x00" "v";
        static const unsigned char dup[] =
            "\x02\x00\x00\x00" "\x01\x00\x00\x00" "k" "\x01\x00\x00\x00" "a"
            "\x01\x00\x00\x00" "k" "\x01\x00\x00\x00" "b";
        meta_emit(base, bad_utf8, sizeof bad_utf8 - 1, "R-0602_meta_overlong_utf8.vdi", "R-0602");
        meta_emit(base, nul_key, sizeof nul_key - 1, "R-0602_meta_nul_in_key.vdi", "R-0602");
        meta_emit(base, empty_key, sizeof empty_key - 1, "R-0602_meta_empty_key.vdi", "R-0602");
        meta_emit(base, dup, sizeof dup - 1, "R-0603_meta_duplicate_key.vdi", "R-0603");
    }
}

/* ---- files that break several rules: the name gives the one spec §13.1
 * reports first ------------------------------------------------------------ */

static void nan_view(gfile *g)
{
    vdi__wrf64(g->c[find(g, "HEAD", 0)].d + H_VIEW + 8 * 5, NAN);
}

static void order_rules(void)
{
    vdi_image *img = smooth(8, 8, 4);
    gfile g;
    vdi_qsegment k0, k1;
    /* pixel 0 breaks R-0301 and the view has a NaN: the header first */
    k0 = img->qseg[0];
    img->qseg[0].front = (uint16_t)(img->qseg[0].back + 1);
    build(img, 0, 1, 0, &g);
    nan_view(&g);
    emit("R-0206_first_before_R-0301.vdi", &g, 0, "R-0206", NULL);
    release(&g);
    img->qseg[0] = k0;
    /* pixel 0's second supersegment ends before it starts and starts
     * before the first ends: R-0301 first for the same supersegment */
    k1 = img->qseg[1];
    img->qseg[1].front = (uint16_t)(img->qseg[0].back - 50);
    img->qseg[1].back = (uint16_t)(img->qseg[0].back - 60);
    build(img, 0, 1, 0, &g);
    emit("R-0301_first_before_R-0302_same_supersegment.vdi", &g, 0, "R-0301", NULL);
    release(&g);
    img->qseg[1] = k1;
    /* tile 0 breaks R-0301 at pixel (1, 3) = 25, tile 1 R-0302 at pixel
     * (5, 0) = 5: pixel order, not tile order, decides */
    k0 = img->qseg[2 * 25];
    k1 = img->qseg[2 * 5 + 1];
    img->qseg[2 * 25].front = (uint16_t)(img->qseg[2 * 25].back + 1);
    img->qseg[2 * 5 + 1].front = (uint16_t)(img->qseg[2 * 5].back - 1);
    build(img, 0, 1, 0, &g);
    emit("R-0302_first_in_pixel_order_not_tile_order.vdi", &g, 0, "R-0302", NULL);
    release(&g);
    img->qseg[2 * 25] = k0;
    img->qseg[2 * 5 + 1] = k1;
    /* the longest list (2) is not max_per_list (3), and a NaN view:
     * R-0406 comes after the tiles, before the header's semantics */
    build(img, 0, 1, 0, &g);
    vdi__wr32(g.c[find(&g, "HEAD", 0)].d + H_MAXLIST, 3);
    nan_view(&g);
    emit("R-0406_first_before_R-0206.vdi", &g, 0, "R-0406", NULL);
    release(&g);
    /* a tile's CRC (decoded with the tiles) before the header's semantics */
    build(img, 0, 1, 0, &g);
    g.c[find(&g, "TILE", 1)].bad_crc = 1;
    nan_view(&g);
    emit("R-0104_tile_crc_first_before_R-0206.vdi", &g, 0, "R-0104", NULL);
    release(&g);
    /* a stream that runs past its declared length, with a bad Adler-32:
     * the overrun is met first */
    build(img, 0, 1, 0, &g);
    {
        gch *t = &g.c[find(&g, "TILE", 0)];
        size_t len;
        unsigned char *raw = tile_inflate(t, &len), *more;
        uLongf n;
        unsigned char *z;
        more = (unsigned char *)calloc(len + 4096, 1);
        memcpy(more, raw, len);
        n = compressBound((uLong)len + 4096);
        z = (unsigned char *)malloc(n);
        if (compress2(z, &n, more, (uLong)len + 4096, 6) != Z_OK)
            die("compress2");
        z[n - 1] ^= 0x5A; /* Adler-32 */
        tile_repack(t, z, n);
        free(z);
        free(more);
        free(raw);
    }
    emit("R-0506_overrun_first_before_R-0504_adler.vdi", &g, 1, "R-0506", NULL);
    release(&g);
    vdi_image_destroy(img);
}

static void meta_order(const gfile *base)
{
    /* pair by pair: pair 1 repeats pair 0, pair 2 is not UTF-8 (R-0603
     * first), and the other way round (R-0602 first) */
    static const unsigned char dup_then_bad[] =
        "\x03\x00\x00\x00" "\x01\x00\x00\x00" "k" "\x01\x00\x00\x00" "a"
        "\x01\x00\x00\x00" "k" "\x01\x00\x00\x00" "b"
        "\x01\x00\x00\x00" "z" "\x02\x00\x00\x00" "\xC0\xAF";
    static const unsigned char bad_then_dup[] =
        "\x03\x00\x00\x00" "\x01\x00\x00\x00" "k" "\x01\x00\x00\x00" "a"
        "\x01\x00\x00\x00" "z" "\x02\x00\x00\x00" "\xC0\xAF"
        "\x01\x00\x00\x00" "k" "\x01\x00\x00\x00" "b";
    meta_emit(base, dup_then_bad, sizeof dup_then_bad - 1,
              "R-0603_first_before_R-0602_pair_by_pair.vdi", "R-0603");
    meta_emit(base, bad_then_dup, sizeof bad_then_dup - 1,
              "R-0602_first_before_R-0603_pair_by_pair.vdi", "R-0602");
}

static void limit_rules(const gfile *empty1, const gfile *base)
{
    gfile g;
    unsigned char *d;
    copy(empty1, &g);
    vdi__wr32(g.c[0].d + H_WIDTH, 16385);
    vdi__wr32(g.c[find(&g, "TIDX", 0)].d, 513);
    emit("R-0701_width_over_limit.vdi", &g, 0, "R-0701", NULL);
    release(&g);
    /* 65536 x 65536 = 2^32 pixels: the product overflows 32 bits. */
    copy(empty1, &g);
    vdi__wr32(g.c[0].d + H_WIDTH, 65536);
    vdi__wr32(g.c[0].d + H_HEIGHT, 65536);
    d = g.c[find(&g, "TIDX", 0)].d;
    vdi__wr32(d, 2048);
    vdi__wr32(d + 4, 2048);
    emit("R-0701_pixel_count_overflows_32_bits.vdi", &g, 0, "R-0701", NULL);
    release(&g);
    /* (2^32 - 1)^2 pixels: 8-byte offsets for them overflow 64 bits. With
     * every limit raised the whole-image read must say so (R-0702). */
    copy(empty1, &g);
    vdi__wr32(g.c[0].d + H_WIDTH, 0xFFFFFFFFu);
    vdi__wr32(g.c[0].d + H_HEIGHT, 0xFFFFFFFFu);
    vdi__wr16(g.c[0].d + H_TW, 4096);
    vdi__wr16(g.c[0].d + H_TH, 4096);
    d = g.c[find(&g, "TIDX", 0)].d;
    vdi__wr32(d, 1048576);
    vdi__wr32(d + 4, 1048576);
    emit("R-0701_offsets_overflow_64_bits.vdi", &g, 0, "R-0701", "R-0702");
    release(&g);
    copy(base, &g);
    d = g.c[find(&g, "TIDX", 0)].d + 12;
    vdi__wr64(d + 8, (uint64_t)1 << 63);
    vdi__wr64(d + 24 + 8, (uint64_t)1 << 63);
    emit("R-0702_tile_supersegments_overflow_64_bits.vdi", &g, 0, "R-0702", NULL);
    release(&g);
    copy(base, &g);
    vdi__wr64(g.c[0].d + H_TOTAL, ((uint64_t)1 << 27) + 1);
    emit("R-0704_supersegments_over_limit.vdi", &g, 0, "R-0704", NULL);
    release(&g);
}

/* ---- filter 2 (spec §10.4, file format 1.1) ------------------------------ */

/* Surfaces seen through a w x h image: 0..3 supersegments per pixel, about
 * a quarter of the lists empty (so every case of the first-front
 * prediction occurs: left, upper, previous list, none), fronts rising and
 * falling across the image (the residuals wrap mod 2^16), colours that
 * repeat from list to list. The writer picks filter 2 for every tile. */
static vdi_image *surfaces(uint32_t w, uint32_t h, uint32_t t, int kind)
{
    vdi_header hd;
    vdi_image *img;
    uint64_t p, pixels = (uint64_t)w * h, s = 0;
    tu_camera(&hd, w, h, 0);
    hd.tile_width = hd.tile_height = t;
    if (vdi_image_create(&hd, NULL, &img) != VDI_OK)
        die("create");
    for (p = 0; p < pixels; p++) {
        uint32_t x = (uint32_t)(p % w), y = (uint32_t)(p / w);
        uint32_t hsh = (x * 73856093u) ^ (y * 19349663u);
        img->offsets[p + 1] = img->offsets[p] + ((hsh >> 4) % 4 == 0 ? 0 : 1 + (x + 2 * y) % 3);
    }
    vdi_image_alloc(img, img->offsets[pixels], 0, 1);
    for (p = 0; p < pixels; p++) {
        uint32_t x = (uint32_t)(p % w), y = (uint32_t)(p / w), e;
        uint32_t n = (uint32_t)(img->offsets[p + 1] - img->offsets[p]);
        uint32_t d = 20000 + 40 * x + 900 * (uint32_t)(x > w / 2) - 25 * y;
        for (e = 0; e < n; e++, s++) {
            vdi_qsegment *q = &img->qseg[s];
            q->front = (uint16_t)(e && (kind & TU_CONTIG) ? img->qseg[s - 1].back
                                                          : d + (e ? 200 + 3 * e : 0));
            q->back = (uint16_t)(q->front + 100 + (x + y) % 13);
            d = q->back;
            q->r = (uint8_t)(200 - 40 * e);
            q->g = (kind & TU_GREY) ? q->r : (uint8_t)(90 + 30 * e);
            q->b = (kind & TU_GREY) ? q->r : (uint8_t)(30 + 50 * e);
            q->a = (uint8_t)(60 + 60 * e);
        }
    }
    vdi_image_set_meta(img, "generator", "spec/conformance/gen.c");
    return img;
}

/* Dies unless every tile of g has filter 2 (the file must test it). */
static void need_filter2(const gfile *g)
{
    int i;
    for (i = 0; i < g->n; i++)
        if (memcmp(g->c[i].type, "TILE", 4) == 0 && g->c[i].d[5] != 2)
            die("a tile the suite needs in filter 2 is not");
    if (vdi__rd16(g->c[0].d + 2) != 1)
        die("a file with filter 2 is not version 1.1");
}

static void filter2_files(void)
{
    static const struct { const char *name; int kind; } valid[] = {
        { "valid_filter2_rgba.vdi", TU_RGBA },
        { "valid_filter2_grey.vdi", TU_GREY },
        { "valid_filter2_contiguous.vdi", TU_CONTIG },
        { "valid_filter2_grey_contiguous.vdi", TU_GREY | TU_CONTIG },
    };
    size_t i;
    gfile g, h;
    vdi_image *img;
    uint64_t at;
    for (i = 0; i < sizeof valid / sizeof valid[0]; i++) {
        img = surfaces(37, 29, 8, valid[i].kind);
        build_v(img, 0, 0, 1, 1, &g);
        need_filter2(&g);
        emit_valid(valid[i].name, img, tu_layout(img), &g, i == 0);
        if (i == 0) {
            /* The same tiles stored (compression 0 keeps filter 2). */
            int k;
            copy(&g, &h);
            for (k = 0; k < h.n; k++)
                if (memcmp(h.c[k].type, "TILE", 4) == 0) {
                    size_t len;
                    unsigned char *raw = tile_inflate(&h.c[k], &len);
                    tile_repack(&h.c[k], raw, len);
                    h.c[k].d[4] = 0;
                    free(raw);
                }
            {
                size_t n;
                unsigned char *b = serialize(&h, &n, 1);
                release(&h);
                parse(b, n, &h);
                free(b);
            }
            emit_valid("valid_filter2_stored.vdi", img, tu_layout(img), &h, 0);
            release(&h);
            /* R-0507: filter 2 in a file that says 1.0. */
            copy(&g, &h);
            vdi__wr16(h.c[0].d + 2, 0);
            emit("R-0507_filter2_in_version_1_0.vdi", &h, 0, "R-0507", NULL);
            release(&h);
        }
        release(&g);
        vdi_image_destroy(img);
    }
    /* Lengths and gaps are differences mod 2^16: a back before its front
     * and a front before the previous back decode as such, and break the
     * list rules, not a filter rule. */
    img = surfaces(37, 29, 8, TU_RGBA);
    for (at = 0; img->offsets[at + 1] - img->offsets[at] < 2; at++)
        ;
    at = img->offsets[at];
    {
        vdi_qsegment keep = img->qseg[at];
        img->qseg[at].back = (uint16_t)(img->qseg[at].front - 1);
        build_v(img, 0, 1, 0, 1, &g);
        need_filter2(&g);
        emit("R-0301_filter2_length_wraps.vdi", &g, 0, "R-0301", NULL);
        release(&g);
        img->qseg[at] = keep;
        keep = img->qseg[at + 1];
        img->qseg[at + 1].front = (uint16_t)(img->qseg[at].back - 1);
        build_v(img, 0, 1, 0, 1, &g);
        need_filter2(&g);
        emit("R-0302_filter2_gap_wraps.vdi", &g, 0, "R-0302", NULL);
        release(&g);
        img->qseg[at + 1] = keep;
    }
    vdi_image_destroy(img);
}

int main(int argc, char **argv)
{
    vdi_image *img, *one, *empty;
    gfile base, stored, g1, ge, go, g;
    unsigned char *bytes;
    size_t size;
    char path[1024];

    if (argc != 2) {
        fprintf(stderr, "usage: conformance_gen DIR\n");
        return 1;
    }
    outdir = argv[1];
    snprintf(path, sizeof path, "%s/MANIFEST", outdir);
    manifest = fopen(path, "w");
    if (!manifest)
        die(path);

    /* ---- valid files ---- */
    img = smooth(24, 20, 8);
    build(img, 0, 0, 1, &base);
    if (base.c[find(&base, "TILE", 0)].d[4] != 1)
        die("the base tile must be zlib-compressed");
    emit_valid("valid_smooth.vdi", img, tu_layout(img), &base, 1);
    build(img, VDI_LEVEL_STORE, 0, 1, &stored);
    emit_valid("valid_stored.vdi", img, tu_layout(img), &stored, 0);
    build(img, 0, 1, 1, &g);
    {
        vdi_meta *keep = img->meta;
        size_t kc = img->meta_count;
        img->meta = NULL;
        img->meta_count = 0;
        emit_valid("valid_no_meta.vdi", img, tu_layout(img), &g, 0);
        img->meta = keep;
        img->meta_count = kc;
    }
    release(&g);
    copy(&base, &g);
    insert(&g, 1, "xtra", (const unsigned char *)"ancillary data", 14);
    insert(&g, find(&g, "VEND", 0), "zzzz", (const unsigned char *)"", 0);
    {
        /* offsets move: rebuild them as a writer would */
        size_t n;
        unsigned char *b = serialize(&g, &n, 1);
        release(&g);
        parse(b, n, &g);
        free(b);
    }
    emit_valid("valid_unknown_ancillary_chunks.vdi", img, tu_layout(img), &g, 0);
    release(&g);

    valid_random("valid_rgba.vdi", 24, 20, 8, TU_RGBA, 4, 10, 0);
    valid_random("valid_grey.vdi", 24, 20, 8, TU_GREY, 4, 12, 0);
    valid_random("valid_contiguous.vdi", 24, 20, 8, TU_CONTIG, 4, 14, 0);
    valid_random("valid_grey_contiguous.vdi", 24, 20, 8, TU_GREY | TU_CONTIG, 4, 16, 0);
    valid_random("valid_orthographic.vdi", 16, 12, 8, TU_RGBA, 3, 15, 0);
    valid_random("valid_clipped_tiles.vdi", 37, 29, 8, TU_RGBA, 3, 20, 0);
    valid_random("valid_tile_1x1.vdi", 5, 4, 1, TU_GREY, 3, 22, 0);
    {
        /* Meta may hold any UTF-8 but NUL: '=', '\\', line breaks, terminal
         * escape sequences (ESC [, and U+009B, the 8-bit CSI). The dump
         * escapes '=', '\\', LF and CR (README.md); `vdi info` escapes
         * every non-printable character (#16 items 9 and 14). */
        vdi_image *mi = tu_random(6, 5, 4, 4, TU_RGBA, 2, 31);
        vdi_image_set_meta(mi, "key=with\\equals", "a=b");
        vdi_image_set_meta(mi, "escape", "\x1b[2J\x1b]0;title\x07red\r\nline 2\t\xc2\x9b" "31m");
        build(mi, 0, 0, 1, &g);
        emit_valid("valid_meta_escapes.vdi", mi, tu_layout(mi), &g, 1);
        release(&g);
        vdi_image_destroy(mi);
    }

    {
        vdi_header h;
        tu_camera(&h, 1, 1, 0);
        vdi_image_create(&h, NULL, &one);
        one->offsets[1] = 2;
        vdi_image_alloc(one, 2, 0, 1);
        one->qseg[0].front = 100; one->qseg[0].back = 200;
        one->qseg[0].r = 255; one->qseg[0].g = 0; one->qseg[0].b = 0; one->qseg[0].a = 64;
        one->qseg[1].front = 300; one->qseg[1].back = 65535;
        one->qseg[1].r = 0; one->qseg[1].g = 0; one->qseg[1].b = 255; one->qseg[1].a = 255;
        build(one, 0, 1, 1, &g1);
        emit_valid("valid_1x1.vdi", one, tu_layout(one), &g1, 1);
        {
            /* -0.0 is 0 in proj row 3 (spec §4.6 compares numbers), and an
             * orthographic 1 x 1 base for header edits. */
            vdi_image *z;
            vdi_header ho;
            if (vdi_image_clone(one, &z) != VDI_OK)
                die("clone");
            z->h.proj[3] = -0.0;
            z->h.proj[7] = -0.0;
            build(z, 0, 1, 1, &g);
            emit_valid("valid_negative_zero_in_projection_row3.vdi", z, tu_layout(z), &g, 1);
            release(&g);
            vdi_image_destroy(z);
            tu_camera(&ho, 1, 1, 1);
            vdi_image_create(&ho, NULL, &z);
            z->offsets[1] = 1;
            vdi_image_alloc(z, 1, 0, 1);
            z->qseg[0] = one->qseg[0];
            build(z, 0, 1, 1, &go);
            vdi_image_destroy(z);
        }
        vdi_image_create(&h, NULL, &empty);
        build(empty, 0, 1, 1, &ge);
        emit_valid("valid_1x1_empty.vdi", empty, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS,
                   &ge, 1);
    }
    {
        /* The longest list the format and the default limits allow: 65535
         * touching supersegments covering every depth code once. */
        vdi_header h;
        vdi_image *ll;
        uint32_t i;
        tu_camera(&h, 1, 1, 0);
        vdi_image_create(&h, NULL, &ll);
        ll->offsets[1] = 65535;
        vdi_image_alloc(ll, 65535, 0, 1);
        for (i = 0; i < 65535; i++) {
            vdi_qsegment *q = &ll->qseg[i];
            q->front = (uint16_t)i;
            q->back = (uint16_t)(i + 1);
            q->r = (uint8_t)(i >> 8);
            q->g = (uint8_t)(i >> 4);
            q->b = (uint8_t)i;
            q->a = (uint8_t)(i % 251);
        }
        build(ll, 0, 1, 1, &g);
        emit_valid("valid_longest_list_65535.vdi", ll, VDI_LAYOUT_CONTIGUOUS, &g, 0);
        release(&g);
        vdi_image_destroy(ll);
    }

    filter2_files();

    /* ---- invalid files ---- */
    bytes = serialize(&base, &size, 0);
    framing(&base, bytes, size);
    free(bytes);
    header_rules(&g1, &go);
    list_rules();
    tile_rules(&base, &stored);
    meta_rules(&base);
    order_rules();
    meta_order(&base);
    limit_rules(&ge, &base);

    release(&base);
    release(&stored);
    release(&g1);
    release(&ge);
    release(&go);
    vdi_image_destroy(img);
    vdi_image_destroy(one);
    vdi_image_destroy(empty);
    fclose(manifest);
    printf("conformance_gen: %d files in %s\n", files, outdir);
    return 0;
}
