/* test_hostile.c — issue #16 on the format library: what hostile or
 * careless input may cost and what a write may change.
 *   - writes keep an existing file's mode and honour the umask (item 5);
 *   - the writer refuses what the reader's limits refuse (item 7);
 *   - a 2 KiB file whose header and index claim 2^26 pixels, 2^27
 *     supersegments and a 514 MiB tile costs what its bytes inflate to, not what they claim,
 *     in vdi_validate_memory and vdi_read_memory (item 1);
 *   - invertibility (spec §4.6) is a relative tolerance that a cofactor
 *     expansion along row 0 meets as well as the library's along column 0,
 *     on 40 nearly singular views (item 11);
 *   - supersegments with opacity code 0 are removed, the others kept in
 *     order (item 10);
 *   - meta costs O(n log n): a 1 MiB file with 74k keys reads, clones and
 *     validates within an allocation budget linear in its size (item 2);
 *   - a file of at most 1 MiB inflates at most 128 MiB (R-0707, item 2):
 *     the worst files of worst.h are valid and at that bound, the files
 *     the other limits allowed (512 MiB .. 1 GiB from 1 MiB) are refused
 *     before any tile inflates, and the writer refuses what R-0707 refuses;
 *   - the one-pass list check (vdi__tile_first_bad_list) reports the rule
 *     and pixel the model's vdi_validate reports, on filters 0, 1 and 2;
 *   - the reader's tables stay within 64 MiB for any file at the default
 *     limits: 2^20 chunks (R-0708) and 1 MiB of meta (item 1);
 * Each check names the bound it holds the library to. */
#include "testutil.h"
#include "check.h"
#include "internal.h"
#include "worst.h"

#include <zlib.h>

#include <math.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* An allocator that counts: bytes live now, their peak, bytes and calls in
 * all, and fails every request once `budget` bytes have been asked for in
 * all (so a quadratic path fails at once instead of taking minutes). */
typedef struct meter {
    size_t live, peak, total, calls, budget;
    size_t biggest;   /* the largest single request, granted or not */
    size_t cap;       /* refuse any single request above this (0: none) */
} meter;

typedef struct meter_hdr {
    size_t size;
    size_t pad;
} meter_hdr;

static void *meter_alloc(void *user, size_t size)
{
    meter *m = (meter *)user;
    meter_hdr *h;
    if (size > m->biggest)
        m->biggest = size;
    if ((m->budget && m->total + size > m->budget) || (m->cap && size > m->cap))
        return NULL;
    h = (meter_hdr *)malloc(sizeof *h + size);
    if (!h)
        return NULL;
    h->size = size;
    m->live += size;
    m->total += size;
    m->calls++;
    if (m->live > m->peak)
        m->peak = m->live;
    return h + 1;
}

static void meter_free(void *user, void *p)
{
    meter *m = (meter *)user;
    meter_hdr *h;
    if (!p)
        return;
    h = (meter_hdr *)p - 1;
    m->live -= h->size;
    free(h);
}

static void *meter_realloc(void *user, void *p, size_t size)
{
    void *q = meter_alloc(user, size);
    if (q && p) {
        size_t old = ((meter_hdr *)p - 1)->size;
        memcpy(q, p, old < size ? old : size);
        meter_free(user, p);
    }
    return q;
}

static vdi_allocator meter_hooks(meter *m)
{
    vdi_allocator a;
    a.alloc = meter_alloc;
    a.realloc = meter_realloc;
    a.free = meter_free;
    a.user = m;
    return a;
}

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static char dir[] = "/tmp/vdi_hostile_XXXXXX";

static unsigned mode_of(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (unsigned)(st.st_mode & 07777) : 0xFFFFu;
}

/* Item 5: the writer keeps an existing file's mode; a new file gets 0666
 * less the umask (format/vdi.h, vdi_write_path). */
static void write_modes(void)
{
    vdi_image *img = tu_random(8, 8, 0, 0, TU_RGBA, 2, 9);
    vdi_error err;
    char path[256];
    mode_t old;
    snprintf(path, sizeof path, "%s/m.vdi", dir);
    old = umask(077);
    CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK, "%s", err.message);
    CHECK(mode_of(path) == 0600, "new file under umask 077: %o", mode_of(path));
    umask(022);
    CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK, "%s", err.message);
    CHECK(mode_of(path) == 0600, "existing 0600 file became %o", mode_of(path));
    chmod(path, 0640);
    CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK, "%s", err.message);
    CHECK(mode_of(path) == 0640, "existing 0640 file became %o", mode_of(path));
    remove(path);
    CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK, "%s", err.message);
    CHECK(mode_of(path) == 0644, "new file under umask 022: %o", mode_of(path));
    umask(old);
    remove(path);
    vdi_image_destroy(img);
}

/* Item 7: one limit set. An image the default reader refuses (R-0701 for a
 * 20000 x 16 image, R-0706 for 2 MiB of meta, R-0705 past a caller's list
 * limit) is refused by the writer with the same rule. */
static void writer_limits(void)
{
    vdi_header h;
    vdi_image *img;
    vdi_write_options wo;
    vdi_error err;
    size_t n;
    char *big;
    tu_camera(&h, 20000, 16, 0);
    CHECK(vdi_image_create(&h, NULL, &img) == VDI_OK, "create");
    CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0701") == 0,
          "20000x16: %s %s", err.rule, err.message);
    memset(&wo, 0, sizeof wo);
    wo.limits.max_width = 20000;
    CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_OK, "raised width: %s", err.message);
    vdi_image_destroy(img);

    img = tu_random(8, 8, 0, 0, TU_RGBA, 3, 5);
    big = (char *)malloc((1u << 21) + 1);
    memset(big, 'v', 1u << 21);
    big[1u << 21] = 0;
    CHECK(vdi_image_set_meta(img, "big", big) == VDI_OK, "set_meta");
    CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0706") == 0,
          "2 MiB meta: %s %s", err.rule, err.message);
    wo.no_meta = 1;
    wo.limits.max_per_list = 2;
    CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0705") == 0,
          "lists of 3, limit 2: %s %s", err.rule, err.message);
    wo.limits.max_per_list = 0;
    wo.limits.max_unpacked_bytes = 16;
    CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0703") == 0,
          "16 unpacked bytes: %s %s", err.rule, err.message);
    free(big);
    vdi_image_destroy(img);
}

/* Recomputes the CRC of the chunk whose length field is at `at`. */
static void fix_crc(unsigned char *b, size_t at)
{
    uint32_t len = vdi__rd32(b + at);
    uLong crc = crc32(0L, b + at + 4, 4 + len);
    vdi__wr32(b + at + 8 + len, (uint32_t)crc);
}

/* Item 1: a valid 1024 x 1024 file of one 1024 x 1024 tile and one
 * supersegment, then HEAD says 16384 x 4096 pixels (TIDX 16 x 4 tiles) and
 * 2^27 supersegments in lists of up to 65535, TIDX gives tile 0 all of
 * them, and its TILE header declares the smallest unpacked length that
 * count allows in a GREY|CONTIGUOUS tile of P = 2^20 lists (2 P + 2 (n + 1)
 * + 2 n = 514 MiB + 2). Every check before inflating passes (the limits
 * too: 2^26 pixels, 2^27 supersegments, 514 MiB < 1 GiB); the stream
 * inflates to 2 MiB + 8 bytes and ends: R-0506. */
static unsigned char *claims_file(size_t *size)
{
    vdi_header h;
    vdi_image *img;
    vdi_error err;
    unsigned char *b;
    size_t at;
    uint64_t p;
    const uint64_t n = (uint64_t)1 << 27, P = (uint64_t)1 << 20;
    tu_camera(&h, 1024, 1024, 0);
    h.tile_width = h.tile_height = 1024;
    CHECK(vdi_image_create(&h, NULL, &img) == VDI_OK, "create");
    vdi_image_alloc(img, 1, 0, 1);
    for (p = 1; p <= P; p++)
        img->offsets[p] = 1;
    img->qseg[0].front = 10;
    img->qseg[0].back = 20;
    img->qseg[0].r = img->qseg[0].g = img->qseg[0].b = 7;
    img->qseg[0].a = 200;
    CHECK(vdi_write_size(img, NULL, size, &err) == VDI_OK, "%s", err.message);
    b = (unsigned char *)malloc(*size);
    CHECK(vdi_write_memory(img, NULL, b, *size, size, &err) == VDI_OK, "%s", err.message);
    vdi_image_destroy(img);
    /* signature, HEAD (376), TIDX, TILE, VEND: patch and re-CRC each */
    at = 8;
    CHECK(memcmp(b + at + 4, "HEAD", 4) == 0, "HEAD first");
    vdi__wr32(b + at + 8 + 4, 16384);
    vdi__wr32(b + at + 8 + 8, 4096);
    vdi__wr64(b + at + 8 + 364, n);
    vdi__wr32(b + at + 8 + 372, 65535);
    fix_crc(b, at);
    at += 12 + 376;
    CHECK(memcmp(b + at + 4, "TIDX", 4) == 0 && vdi__rd32(b + at + 8 + 8) == 1, "TIDX");
    vdi__wr32(b + at + 8, 16);
    vdi__wr32(b + at + 8 + 4, 4);
    vdi__wr64(b + at + 8 + 12 + 8, n);
    fix_crc(b, at);
    at += 12 + vdi__rd32(b + at);
    CHECK(memcmp(b + at + 4, "TILE", 4) == 0 && b[at + 8 + 4] == 1, "one zlib TILE");
    vdi__wr64(b + at + 8 + 8, 2 * P + 2 * (n + 1) + 2 * n);
    fix_crc(b, at);
    return b;
}

static void claims_cost(void)
{
    size_t size;
    unsigned char *b = claims_file(&size);
    meter m;
    vdi_read_options o;
    vdi_image *img = NULL;
    vdi_error err;
    vdi_result r;
    memset(&m, 0, sizeof m);
    m.cap = (size_t)256 << 20; /* nothing of 256 MiB or more is ever granted */
    memset(&o, 0, sizeof o);
    o.alloc = meter_hooks(&m);
    /* 514 MiB from 2 KiB: R-0707 at the defaults; without that limit the
     * stream's output is what costs memory */
    r = vdi_validate_memory(b, size, &o, &err);
    CHECK(r == VDI_ERR_LIMIT && strcmp(err.rule, "R-0707") == 0, "defaults: %s %s",
          err.rule, err.message);
    o.limits.max_inflate_ratio = UINT32_MAX;
    r = vdi_validate_memory(b, size, &o, &err);
    CHECK(r == VDI_ERR_SIZE && strcmp(err.rule, "R-0506") == 0, "validate: %s %s %s",
          vdi_result_string(r), err.rule, err.message);
    /* the stream's 2 MiB of output, grown by doubling, and no more */
    CHECK(m.peak <= (size_t)8 << 20, "validate: peak %zu bytes for a %zu-byte file", m.peak,
          size);
    printf("claims: %zu-byte file: validate peak %.1f MiB, largest request %.1f MiB\n",
           size, m.peak / 1048576.0, m.biggest / 1048576.0);
    memset(&m, 0, sizeof m);
    m.cap = (size_t)256 << 20;
    r = vdi_read_memory(b, size, &o, &img, &err);
    CHECK(r == VDI_ERR_SIZE && strcmp(err.rule, "R-0506") == 0, "read: %s %s %s",
          vdi_result_string(r), err.rule, err.message);
    CHECK(m.peak <= (size_t)8 << 20, "read: peak %zu bytes", m.peak);
    printf("claims: read peak %.1f MiB, largest request %.1f MiB\n", m.peak / 1048576.0,
           m.biggest / 1048576.0);
    vdi_image_destroy(img);
    free(b);
}

/* Item 1's bound for `vdi validate` and `vdi info` (vdi.h, spec §12): a
 * valid file's tiles cost at most 2 U for its largest unpacked tile length
 * U beyond the reader's tables (measured: the live bytes after
 * vdi_reader_open) and zlib's inflate state and window (about 40 KiB; 64
 * KiB allowed). GREY|CONTIGUOUS lists make 4 P + 8 n close to 2 U, so a
 * validator that expands a zlib tile into counts and codes beside its
 * inflated bytes needs about 3 U and fails. */
static void stream_bound(uint32_t w, uint32_t hh, uint32_t tw, uint32_t th)
{
    vdi_image *img = tu_random(w, hh, tw, th, TU_GREY | TU_CONTIG, 8, 5);
    vdi_reader *rd = NULL;
    vdi_read_options o;
    vdi_error err;
    meter m;
    unsigned char *b;
    size_t size, i, tables, bound, zlib_tiles = 0;
    uint64_t U = 0, nonempty = 0, want = 0, p;
    uint32_t t;
    CHECK(img && vdi_write_size(img, NULL, &size, &err) == VDI_OK, "write size");
    b = (unsigned char *)malloc(size);
    CHECK(vdi_write_memory(img, NULL, b, size, &size, &err) == VDI_OK, "%s", err.message);
    for (p = 0; p < (uint64_t)w * hh; p++)
        want += img->offsets[p + 1] != img->offsets[p];
    memset(&m, 0, sizeof m);
    memset(&o, 0, sizeof o);
    o.alloc = meter_hooks(&m);
    CHECK(vdi_reader_open(b, size, &o, &rd, &err) == VDI_OK, "%s", err.message);
    tables = m.live;
    for (i = 0; i < vdi_reader_chunk_count(rd); i++) {
        const vdi_chunk_info *ci = vdi_reader_chunk(rd, i);
        if (strcmp(ci->type, "TILE") == 0) {
            if (ci->unpacked - VDI__TILE_HDR_LEN > U)
                U = ci->unpacked - VDI__TILE_HDR_LEN;
            zlib_tiles += ci->packed < ci->unpacked;
        }
    }
    bound = tables + ((size_t)64 << 10) + 2 * (size_t)U;
    CHECK(zlib_tiles == vdi_reader_tile_count(rd), "%zu of %u tiles are zlib", zlib_tiles,
          vdi_reader_tile_count(rd));
    /* `vdi info`: a second reader checks each tile and counts its lists */
    for (t = 0; t < vdi_reader_tile_count(rd); t++) {
        vdi_tile_info ti;
        uint64_t n;
        CHECK(vdi_reader_check_tile(rd, t, &ti, &n, &err) == VDI_OK, "%s", err.message);
        nonempty += n;
    }
    CHECK(nonempty == want, "check_tile: %llu non-empty lists, %llu expected",
          (unsigned long long)nonempty, (unsigned long long)want);
    CHECK(m.peak <= bound, "info %ux%u tiles %ux%u: peak %zu > %zu (tables %zu + 64 KiB + "
          "2 U, U = %llu)", w, hh, tw, th, m.peak, bound, tables, (unsigned long long)U);
    printf("stream bound %ux%u, tiles %ux%u: U %llu, tables %zu; info peak %zu (%.2f U "
           "beyond the tables)", w, hh, tw, th, (unsigned long long)U, tables, m.peak,
           (double)(m.peak - tables) / (double)U);
    vdi_reader_close(rd);
    memset(&m, 0, sizeof m);
    CHECK(vdi_validate_memory(b, size, &o, &err) == VDI_OK, "%s", err.message);
    CHECK(m.peak <= bound, "validate %ux%u tiles %ux%u: peak %zu > %zu (tables %zu + 64 KiB "
          "+ 2 U, U = %llu)", w, hh, tw, th, m.peak, bound, tables, (unsigned long long)U);
    printf(", validate peak %zu (%.2f U)", m.peak, (double)(m.peak - tables) / (double)U);
    /* `vdi info`'s one pass: vdi_validate_reader counts the lists too */
    memset(&m, 0, sizeof m);
    CHECK(vdi_reader_open(b, size, &o, &rd, &err) == VDI_OK, "%s", err.message);
    nonempty = 0;
    CHECK(vdi_validate_reader(rd, &nonempty, &err) == VDI_OK, "%s", err.message);
    CHECK(nonempty == want, "validate_reader: %llu non-empty lists, %llu expected",
          (unsigned long long)nonempty, (unsigned long long)want);
    CHECK(m.peak <= bound, "validate_reader: peak %zu > %zu", m.peak, bound);
    printf(", validate_reader peak %zu\n", m.peak);
    vdi_reader_close(rd);
    vdi_image_destroy(img);
    free(b);
}

/* Item 11: the determinant by cofactors along row 0 (element (r, c) is
 * m[c * 4 + r]) and the sum of its terms' absolute values. */
static void det_row0(const double *m, double *d, double *p)
{
    int c, k, i;
    *d = *p = 0.0;
    for (c = 0; c < 4; c++) {
        double b[3][3], d3, p3;
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++)
                b[i][k] = m[(k < c ? k : k + 1) * 4 + i + 1];
        d3 = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) -
             b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) +
             b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
        p3 = fabs(b[0][0]) * (fabs(b[1][1] * b[2][2]) + fabs(b[1][2] * b[2][1])) +
             fabs(b[0][1]) * (fabs(b[1][0] * b[2][2]) + fabs(b[1][2] * b[2][0])) +
             fabs(b[0][2]) * (fabs(b[1][0] * b[2][1]) + fabs(b[1][1] * b[2][0]));
        *d += (c & 1 ? -1.0 : 1.0) * m[c * 4] * d3;
        *p += fabs(m[c * 4]) * p3;
    }
}

static void near_singular(void)
{
    vdi_image *img = tu_random(1, 1, 0, 0, TU_RGBA, 1, 3);
    uint64_t seed = 99;
    int i, agree = 0, refused = 0, old_disagree = 0;
    for (i = 0; i < 40; i++) {
        double *v = img->h.view, d, p;
        vdi_error err;
        int k, lib, row0, col0_old, row0_old;
        /* a random view, then column 1 := 3 column 0 + 10^-(i/2) noise:
         * from well conditioned to dependent in the last bit */
        for (k = 0; k < 16; k++)
            v[k] = (double)(tu_rand(&seed) % 2001) / 1000.0 - 1.0;
        for (k = 0; k < 4; k++)
            v[4 + k] = 3.0 * v[k] + pow(10.0, -0.5 * i) *
                                        ((double)(tu_rand(&seed) % 2001) / 1000.0 - 1.0);
        lib = vdi_validate(img, &err) == VDI_OK;
        CHECK(lib || strcmp(err.rule, "R-0207") == 0, "matrix %d: %s", i, err.rule);
        det_row0(v, &d, &p);
        row0 = isfinite(d) && fabs(d) > ldexp(p, -30);
        agree += lib == row0;
        refused += !lib;
        CHECK(lib == row0, "matrix %d: library %d, row-0 expansion %d (|d|/p = %g)", i, lib,
              row0, fabs(d) / p);
        /* the old rule (det != 0) on both expansions, for the record */
        {
            double inv[16];
            col0_old = vdi_mat4_invert(v, inv);
            row0_old = d != 0.0 && isfinite(d);
            old_disagree += col0_old != row0_old;
        }
    }
    CHECK(refused > 0 && refused < 40, "%d of 40 refused: the set must straddle 2^-30", refused);
    printf("near-singular views: %d of 40 agree, %d refused; det != 0 by row 0 and by "
           "column 0 disagree on %d\n", agree, refused, old_disagree);
    vdi_image_destroy(img);
}

/* Item 10: a random image where every third supersegment gets opacity
 * code 0 (and one list holds nothing else); dropping them keeps every
 * other supersegment in order and the offsets consistent. */
static void transparent(void)
{
    vdi_image *img = tu_random(16, 12, 8, 8, TU_RGBA, 5, 41), *copy = NULL;
    vdi_error err;
    uint64_t e, dropped = 0, zero = 0, k = 0, p, first = UINT64_MAX;
    for (p = 0; p < 16 * 12 && first == UINT64_MAX; p++)
        if (img->offsets[p + 1] > img->offsets[p])
            first = p;
    for (e = 0; e < img->count; e++) {
        int in_first = e >= img->offsets[first] && e < img->offsets[first + 1];
        if (e % 3 == 0 || in_first)
            img->qseg[e].a = 0;
        else if (img->qseg[e].a == 0)
            img->qseg[e].a = 1;
        zero += img->qseg[e].a == 0;
    }
    CHECK(vdi_image_clone(img, &copy) == VDI_OK, "clone");
    CHECK(vdi_image_drop_transparent(copy, &dropped) == VDI_OK, "drop");
    CHECK(dropped == zero && copy->count == img->count - zero, "dropped %llu of %llu",
          (unsigned long long)dropped, (unsigned long long)zero);
    CHECK(copy->offsets[first + 1] == copy->offsets[first], "the all-transparent list is empty");
    for (p = 0; p < 16 * 12; p++)
        for (e = img->offsets[p]; e < img->offsets[p + 1]; e++)
            if (img->qseg[e].a != 0) {
                CHECK(k < copy->count && memcmp(&copy->qseg[k], &img->qseg[e],
                                                sizeof img->qseg[e]) == 0,
                      "supersegment %llu kept in order", (unsigned long long)e);
                CHECK(k >= copy->offsets[p] && k < copy->offsets[p + 1],
                      "supersegment %llu in its pixel", (unsigned long long)e);
                k++;
            }
    CHECK(vdi_validate(copy, &err) == VDI_OK, "valid after dropping: %s", err.message);
    vdi_image_destroy(copy);
    vdi_image_destroy(img);
}

/* Item 2: n distinct keys "kXXXXX" with empty values, set in one array
 * (set_meta per key would itself be the quadratic path under test). */
static unsigned char *meta_file(uint32_t n, size_t *size)
{
    vdi_image *img = tu_random(4, 4, 0, 0, TU_RGBA, 2, 11);
    vdi_error err;
    unsigned char *b;
    uint32_t i;
    img->meta = (vdi_meta *)calloc(n, sizeof *img->meta);
    for (i = 0; i < n; i++) {
        char k[16];
        snprintf(k, sizeof k, "k%05x", i);
        img->meta[i].key = strdup(k);
        img->meta[i].value = strdup("");
    }
    img->meta_count = n;
    CHECK(vdi_write_size(img, NULL, size, &err) == VDI_OK, "%s", err.message);
    b = (unsigned char *)malloc(*size);
    CHECK(vdi_write_memory(img, NULL, b, *size, size, &err) == VDI_OK, "%s", err.message);
    vdi_image_destroy(img);
    return b;
}

static void meta_cost(void)
{
    const uint32_t n = 74000; /* 14 bytes a pair: 1,036,004 of meta */
    size_t size;
    unsigned char *b = meta_file(n, &size);
    meter m;
    vdi_read_options o;
    vdi_image *img = NULL, *copy = NULL;
    vdi_error err;
    double t0, t1, t2;
    CHECK(size <= (1u << 20), "the file is %zu bytes, over 1 MiB", size);
    memset(&m, 0, sizeof m);
    /* linear: 16 bytes of pair, key and value strings, 16 bytes of sort
     * index per pair, the file's own structures, with room to spare */
    m.budget = 16 * size + (4u << 20);
    memset(&o, 0, sizeof o);
    o.alloc = meter_hooks(&m);
    t0 = seconds();
    CHECK(vdi_validate_memory(b, size, &o, &err) == VDI_OK, "validate: %s %s", err.rule,
          err.message);
    t1 = seconds();
    CHECK(vdi_read_memory(b, size, &o, &img, &err) == VDI_OK, "read: %s", err.message);
    CHECK(img && img->meta_count == n, "read %zu pairs", img ? img->meta_count : 0);
    m.total = 0;
    CHECK(img && vdi_image_clone(img, &copy) == VDI_OK, "clone within %zu bytes", m.budget);
    m.total = 0;
    CHECK(copy && vdi_validate(copy, &err) == VDI_OK, "validate copy: %s", err.message);
    t2 = seconds();
    printf("meta: %u keys, %zu bytes: validate_memory %.3f s, read+clone+validate %.3f s "
           "(measured, not asserted); %zu allocations\n", n, size, t1 - t0, t2 - t1,
           m.calls);
    /* the first repeat in pair order is reported, whatever the key order */
    if (copy) {
        /* same length as the keys they replace: copy in place */
        memcpy(copy->meta[n - 1].key, "k00007", 7);
        memcpy(copy->meta[n - 2].key, "k0000a", 7);
        CHECK(vdi_validate(copy, &err) == VDI_ERR_INVALID && strcmp(err.rule, "R-0603") == 0 &&
                  strstr(err.message, "'k0000a'"),
              "duplicate: %s %s", err.rule, err.message);
    }
    vdi_image_destroy(img);
    vdi_image_destroy(copy);
    free(b);
}


/* Item 2: what a file of at most 1 MiB may cost. Each worst case of
 * worst.h is valid at the defaults, and at R-0707's bound: the same file
 * with one more zlib tile is refused by it. The unlimited cases are
 * refused before any tile inflates (a peak of a few MiB, not hundreds),
 * and they are valid files otherwise (checked for two of them with the
 * ratio at its maximum: 2^27 supersegments and 2^26 lists through the
 * one-pass list check). */
static void worst_time(void)
{
    size_t i;
    for (i = 0; i < sizeof worst_cases / sizeof worst_cases[0]; i++) {
        worst_spec s = worst_cases[i];
        size_t size;
        unsigned char *b = worst_file(&s, &size);
        vdi_error err;
        vdi_result r;
        CHECK(b && size <= (1u << 20), "%s: %zu bytes", s.name, size);
        r = vdi_validate_memory(b, size, NULL, &err);
        CHECK(r == VDI_OK, "%s: %s %s", s.name, err.rule, err.message);
        free(b);
        if (!s.stored)
            continue;
        s.lists += (uint64_t)s.tw * s.th; /* one more zlib tile */
        b = worst_file(&s, &size);
        r = vdi_validate_memory(b, size, NULL, &err);
        CHECK(r == VDI_ERR_LIMIT && strcmp(err.rule, "R-0707") == 0,
              "%s + one zlib tile: %s %s", s.name, err.rule, err.message);
        free(b);
    }
    for (i = 0; i < sizeof worst_unlimited / sizeof worst_unlimited[0]; i++) {
        const worst_spec *s = &worst_unlimited[i];
        size_t size;
        unsigned char *b = worst_file(s, &size);
        vdi_read_options o;
        vdi_error err;
        vdi_result r;
        meter m;
        CHECK(b && size <= (1u << 20), "%s: %zu bytes", s->name, size);
        memset(&m, 0, sizeof m);
        memset(&o, 0, sizeof o);
        o.alloc = meter_hooks(&m);
        r = vdi_validate_memory(b, size, &o, &err);
        CHECK(r == VDI_ERR_LIMIT && strcmp(err.rule, "R-0707") == 0, "%s: %s %s", s->name,
              err.rule, err.message);
        CHECK(m.peak <= (size_t)4 << 20, "%s: peak %zu before R-0707", s->name, m.peak);
        if (i != 1) {
            o.limits.max_inflate_ratio = UINT32_MAX;
            r = vdi_validate_memory(b, size, &o, &err);
            CHECK(r == VDI_OK, "%s with no ratio limit: %s %s", s->name, err.rule,
                  err.message);
        }
        free(b);
    }
}

/* The writer refuses what R-0707 refuses (item 7's one limit set): a 64 x
 * 64 image of touching [0, 0] lists unpacks to 3.2 MB and deflates about
 * 1000:1, within 128 x 512 KiB but not within 1 x 512 KiB; a reader with
 * that ratio refuses the file the default writer wrote. */
static void writer_ratio(void)
{
    vdi_image *img = tu_random(64, 64, 0, 0, TU_GREY | TU_CONTIG, 1, 7);
    vdi_write_options wo;
    vdi_read_options ro;
    vdi_error err;
    unsigned char *b;
    size_t n, size;
    uint64_t p, k = 0;
    free(img->qseg);
    img->qseg = NULL;
    for (p = 0; p < 64 * 64; p++)
        img->offsets[p + 1] = img->offsets[p] + 200;
    img->count = img->offsets[64 * 64];
    CHECK(vdi_image_alloc(img, img->count, 0, 1) == VDI_OK, "alloc");
    for (k = 0; k < img->count; k++)
        img->qseg[k].a = 255; /* depth and colour codes 0 */
    memset(&wo, 0, sizeof wo);
    wo.limits.max_inflate_ratio = 1;
    CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0707") == 0,
          "ratio 1: %s %s", err.rule, err.message);
    CHECK(vdi_write_size(img, NULL, &size, &err) == VDI_OK, "default: %s", err.message);
    b = (unsigned char *)malloc(size);
    CHECK(vdi_write_memory(img, NULL, b, size, &size, &err) == VDI_OK, "%s", err.message);
    memset(&ro, 0, sizeof ro);
    ro.limits.max_inflate_ratio = 1;
    CHECK(vdi_validate_memory(b, size, &ro, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0707") == 0,
          "reader, ratio 1: %s %s", err.rule, err.message);
    CHECK(vdi_validate_memory(b, size, NULL, &err) == VDI_OK, "reader: %s", err.message);
    free(b);
    vdi_image_destroy(img);
}

/* The one-pass list check against the model: random images (both
 * layouts) with one to three lists broken at random places (a front past
 * its back, or a supersegment starting before the previous one ends),
 * written without the validity check: half of them stored (filter 0), a
 * quarter as file format 1.0 (filters 0 and 1), a quarter by the default
 * writer (filter 2 where it is smaller, spec §10.4: its gaps and lengths
 * wrap, and the broken list's first front is predicted from the lists
 * before it); vdi_validate_memory must report
 * the rule, pixel and message that vdi_read_memory + vdi_validate report.
 * All three filters must occur among the tiles. */
static void list_check_agrees(void)
{
    uint64_t seed = 1234;
    int i, filters[3] = { 0, 0, 0 };
    for (i = 0; i < 60; i++) {
        int kind = i % 2 ? TU_GREY | TU_CONTIG : TU_RGBA;
        vdi_image *img = tu_random(40, 24, 8, 8, kind, 6 + i % 20, 100 + i), *back = NULL;
        vdi__buf out;
        vdi_error e1, e2;
        vdi_result r1, r2;
        int k, breaks = 1 + (int)(tu_rand(&seed) % 3);
        size_t at;
        for (k = 0; k < breaks && img->count > 1; k++) {
            uint64_t e = tu_rand(&seed) % img->count;
            vdi_qsegment *q = &img->qseg[e];
            if (tu_rand(&seed) % 2 && q->front > 0)
                q->back = (uint16_t)(q->front - 1); /* R-0301 */
            else if (q->front > 0)
                q->front = (uint16_t)(q->front - 1); /* R-0302 when a list goes before */
            if ((kind & TU_CONTIG) && e + 1 < img->count)
                img->qseg[e + 1].front = q->back; /* keep it CONTIGUOUS */
        }
        vdi_write_options wo;
        memset(&wo, 0, sizeof wo);
        wo.level = i % 4 < 2 ? VDI_LEVEL_STORE : 0; /* stored tiles are filter 0 */
        wo.format_1_0 = i % 4 == 2;
        memset(&out, 0, sizeof out);
        CHECK(vdi__write_buf(img, &wo, 0, &out, &e1) == VDI_OK, "write: %s", e1.message);
        r1 = vdi_validate_memory(out.p, out.len, NULL, &e1);
        r2 = vdi_read_memory(out.p, out.len, NULL, &back, &e2);
        if (r2 == VDI_OK)
            r2 = vdi_validate(back, &e2);
        CHECK(r1 == r2 && strcmp(e1.rule, e2.rule) == 0 && e1.pixel == e2.pixel &&
                  strcmp(e1.message, e2.message) == 0,
              "image %d: stream %s %s (pixel %lld), model %s %s (pixel %lld)", i, e1.rule,
              e1.message, (long long)e1.pixel, e2.rule, e2.message, (long long)e2.pixel);
        /* which filters the writer chose */
        for (at = 8; at + 12 <= out.len; at += 12 + vdi__rd32(out.p + at))
            if (memcmp(out.p + at + 4, "TILE", 4) == 0 && out.p[at + 8 + 5] < 3)
                filters[out.p[at + 8 + 5]]++;
        vdi_image_destroy(back);
        vdi_image_destroy(img);
        vdi__buf_free(&out);
    }
    CHECK(filters[0] && filters[1] && filters[2], "tiles of filter 0: %d, 1: %d, 2: %d",
          filters[0], filters[1], filters[2]);
    fprintf(stderr, "list check: 60 broken images agree; tiles of filter 0: %d, 1: %d, 2: %d\n",
            filters[0], filters[1], filters[2]);
}

/* Item 1's bound for any file: the reader's tables stay within 64 MiB at
 * the default limits (spec §12: 32 bytes a chunk, 24 a tile, at most 2^20
 * chunks, and at most 1 MiB of meta). The largest tables a valid file can
 * make: 2^20 - 4 stored 1 x 1 tiles and 74000 meta pairs (a 72 MB file);
 * vdi_validate_memory's peak stays within 64 MiB + 2 U, and one more chunk
 * is R-0708, refused by the reader and, with a caller's lower limit, by
 * the writer. */
static void table_bound(void)
{
    worst_spec s = { "tables", 1024, 1024, 1, 1, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS,
                     0, 0, 1, (1u << 20) - 4, 0, 0, 74000 };
    size_t size, bound = ((size_t)64 << 20) + 2 * 8; /* U = 8 (2 + 4 + 2) */
    unsigned char *b = worst_file(&s, &size);
    vdi_read_options o;
    vdi_write_options wo;
    vdi_image *img;
    vdi_error err;
    vdi_result r;
    meter m;
    memset(&m, 0, sizeof m);
    memset(&o, 0, sizeof o);
    o.alloc = meter_hooks(&m);
    CHECK(b, "the %u-tile file", (unsigned)s.lists);
    r = vdi_validate_memory(b, size, &o, &err);
    CHECK(r == VDI_OK, "2^20 chunks: %s %s", err.rule, err.message);
    CHECK(m.peak <= bound, "2^20 chunks, %zu-byte file: peak %zu > 64 MiB + 2 U", size,
          m.peak);
    printf("tables: 2^20 chunks, %zu-byte file: validate peak %.1f MiB\n", size,
           m.peak / 1048576.0);
    free(b);
    s.ancillary = 1; /* chunk 2^20 */
    b = worst_file(&s, &size);
    r = vdi_validate_memory(b, size, NULL, &err);
    CHECK(r == VDI_ERR_LIMIT && strcmp(err.rule, "R-0708") == 0 && err.chunk == 1 << 20,
          "2^20 + 1 chunks: %s %s (chunk %lld)", err.rule, err.message, (long long)err.chunk);
    o.limits.max_chunks = (1u << 20) + 1;
    CHECK(vdi_validate_memory(b, size, &o, &err) == VDI_OK, "raised: %s", err.message);
    free(b);
    /* the writer: 4 tiles make 7 chunks (HEAD, TIDX, 4 TILE, VEND) */
    img = tu_random(16, 16, 8, 8, TU_RGBA, 3, 77);
    memset(&wo, 0, sizeof wo);
    wo.no_meta = 1;
    wo.limits.max_chunks = 6;
    CHECK(vdi_write_size(img, &wo, &size, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0708") == 0,
          "writer, 6 chunks: %s %s", err.rule, err.message);
    wo.limits.max_chunks = 7;
    CHECK(vdi_write_size(img, &wo, &size, &err) == VDI_OK, "writer, 7: %s", err.message);
    vdi_image_destroy(img);
}

int main(void)
{
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    write_modes();
    writer_limits();
    claims_cost();
    stream_bound(512, 512, 256, 256); /* one tile size */
    stream_bound(300, 300, 256, 256); /* 256, 44 wide and high: four sizes */
    near_singular();
    transparent();
    meta_cost();
    worst_time();
    writer_ratio();
    list_check_agrees();
    table_bound();
    rmdir(dir);
    if (!failures)
        printf("hostile ok\n");
    return failures != 0;
}
