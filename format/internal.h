/* internal.h — private helpers of the format library (vdi__ prefix). */
#ifndef VDI_INTERNAL_H
#define VDI_INTERNAL_H

#include "vdi.h"
#include <stdlib.h>

/* Checked 64-bit arithmetic: return 1 on success, 0 on overflow. */
static inline int vdi__mul_u64(uint64_t a, uint64_t b, uint64_t *out)
{
    if (a != 0 && b > UINT64_MAX / a)
        return 0;
    *out = a * b;
    return 1;
}

static inline int vdi__add_u64(uint64_t a, uint64_t b, uint64_t *out)
{
    if (b > UINT64_MAX - a)
        return 0;
    *out = a + b;
    return 1;
}

void vdi__alloc_resolve(vdi_allocator *out, const vdi_allocator *in);
void *vdi__malloc(const vdi_allocator *a, size_t size);
void *vdi__calloc(const vdi_allocator *a, uint64_t n, uint64_t size);
void vdi__free(const vdi_allocator *a, void *p);
char *vdi__strdup(const vdi_allocator *a, const char *s);

/* Fills zero fields of *in (NULL: all) with the defaults of spec §12. The
 * reader and the writer share it: the writer refuses what a reader with
 * the same limits would refuse. */
void vdi__read_limits_resolve(vdi_limits *out, const vdi_limits *in);
/* R-0707 (spec §12): the tiles' unpacked bytes at most ratio x their
 * packed bytes or VDI__INFLATE_FLOOR, whichever is more (a product that
 * overflows 64 bits allows anything). */
#define VDI__INFLATE_FLOOR ((uint64_t)1 << 19)
int vdi__inflate_ratio_ok(uint64_t unpacked, uint64_t packed, uint32_t ratio);

/* ---- byte order (spec §2: little endian everywhere) -------------------- */

static inline uint16_t vdi__rd16(const unsigned char *p)
{
    return (uint16_t)(p[0] | (p[1] << 8));
}
static inline uint32_t vdi__rd32(const unsigned char *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}
static inline uint64_t vdi__rd64(const unsigned char *p)
{
    return (uint64_t)vdi__rd32(p) | ((uint64_t)vdi__rd32(p + 4) << 32);
}
static inline void vdi__wr16(unsigned char *p, uint16_t v)
{
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
}
static inline void vdi__wr32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
    p[2] = (unsigned char)(v >> 16);
    p[3] = (unsigned char)(v >> 24);
}
static inline void vdi__wr64(unsigned char *p, uint64_t v)
{
    vdi__wr32(p, (uint32_t)v);
    vdi__wr32(p + 4, (uint32_t)(v >> 32));
}
double vdi__rdf64(const unsigned char *p);
void vdi__wrf64(unsigned char *p, double v);

/* ---- errors ------------------------------------------------------------ */

/* Where one public call reports to: the caller's vdi_error (may be NULL)
 * and the optional callback. */
typedef struct vdi__ctx {
    vdi_error *err;
    vdi_message_fn fn;
    void *user;
    vdi_allocator a;
} vdi__ctx;

void vdi__ctx_init(vdi__ctx *c, vdi_error *err, vdi_message_fn fn, void *user,
                   const vdi_allocator *a);
/* Records a failure (code, rule "R-xxxx" or "", chunk, pixel, message) and
 * returns code. */
vdi_result vdi__fail(const vdi__ctx *c, vdi_result code, const char *rule,
                     int64_t chunk, int64_t pixel, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 6, 7)))
#endif
    ;

/* ---- framing (chunk.c, spec §3) ---------------------------------------- */

extern const unsigned char vdi__signature[8];
#define VDI__SIG_LEN 8u
#define VDI__CHUNK_OVERHEAD 12u   /* length + type + CRC */
#define VDI__HEAD_LEN 376u        /* spec §4 */
#define VDI__TILE_HDR_LEN 24u     /* spec §9 */
#define VDI__MAX_TILE 4096u       /* tile_width, tile_height: spec §4.3 */
#define VDI__TIDX_FIXED 12u       /* spec §8 */
#define VDI__TIDX_ENTRY 24u

uint32_t vdi__crc(const unsigned char *type, const unsigned char *payload,
                  uint32_t len);
int vdi__type_is(const unsigned char *type, const char *name);
/* spec §11.2: well-formed UTF-8 without NUL. */
int vdi__utf8_ok(const unsigned char *s, uint64_t n);

/* A growable output buffer through the allocator hooks. */
typedef struct vdi__buf {
    unsigned char *p;
    size_t len, cap;
    vdi_allocator a;    /* a copy: the buffer may outlive the call's context */
} vdi__buf;
int vdi__buf_reserve(vdi__buf *b, size_t extra);   /* 0: out of memory/overflow */
/* Appends a whole chunk (length, type, payload, CRC). */
int vdi__buf_chunk(vdi__buf *b, const char *type, const unsigned char *payload,
                   size_t len);
void vdi__buf_free(vdi__buf *b);

/* ---- header (header.c, spec §4) ---------------------------------------- */

typedef struct vdi__head {
    vdi_header h;
    uint16_t major, minor;
    uint64_t total;
    uint32_t max_per_list;
} vdi__head;

void vdi__head_encode(const vdi__head *hd, unsigned char out[VDI__HEAD_LEN]);
/* Structural checks (R-0201..R-0205, R-0701) needed before anything is
 * sized from the header. */
vdi_result vdi__head_decode(const vdi__ctx *c, const unsigned char *p,
                            const vdi_limits *lim, vdi__head *out);
/* spec §4.6: finite, and |det| > 2^-30 of the sum of its 24 terms' absolute
 * values (R-0207, R-0208). */
int vdi__mat4_invertible(const double m[16]);
/* Semantic header rules (R-0206..R-0212). */
vdi_result vdi__header_check(const vdi__ctx *c, const vdi_header *h);
/* R-0409/R-0410: offsets[0] == 0, offsets[pixels] == count, monotonic,
 * lists of at most 65535 (validate.c; the writer's memory-safety check). */
vdi_result vdi__offsets_check(const vdi__ctx *c, const vdi_image *img, uint64_t pixels);

/* R-0301, R-0302 on one list of n codes: the index of the first
 * supersegment that breaks one (R-0301 checked first), or n; and its report
 * (prev: the supersegment before it, NULL for the first). validate.c. */
uint64_t vdi__list_first_bad(const vdi_qsegment *q, uint64_t n);
int vdi__seg_bad(const vdi_qsegment *prev, const vdi_qsegment *q); /* its test */
vdi_result vdi__list_fail(const vdi__ctx *c, const vdi_qsegment *prev,
                          const vdi_qsegment *q, uint64_t e, uint64_t pixel);
/* Whether (pixels + 1) 8-byte offsets fit 64 bits and size_t (R-0702). */
int vdi__offsets_fit(uint64_t pixels);

/* R-0603: *first = the index of the first of m[0..n) whose key equals an
 * earlier one's, or n; O(n log n). 0: out of memory (validate.c). */
int vdi__meta_first_dup(const vdi_allocator *a, const vdi_meta *m, size_t n,
                        size_t *first);

/* ---- tiles (tile.c, spec §9, §10) -------------------------------------- */

/* Tile geometry for tile index t of an image. */
void vdi__tile_rect(const vdi_header *h, uint32_t t, uint32_t *x0, uint32_t *y0,
                    uint32_t *w, uint32_t *h_out);
uint32_t vdi__tiles_x(const vdi_header *h);
uint32_t vdi__tiles_y(const vdi_header *h);

/* Exact unpacked length of a tile with `pixels` lists and n supersegments of
 * which `nonempty` lists are non-empty (spec §9.2). 0 on overflow. */
int vdi__tile_unpacked_len(uint32_t layout, uint64_t pixels, uint64_t n,
                           uint64_t nonempty, uint64_t *len);

/* One zlib deflate state shared by the tiles of a file. z is created on
 * first use. */
typedef struct vdi__deflater {
    void *z;
    int level;
    vdi_allocator a;
} vdi__deflater;
void vdi__deflater_end(vdi__deflater *d);

/* Encodes one tile's payload (24-byte header + packed bytes) into *out
 * with the smallest of filters 0 .. filters - 1 (2: a file format 1.0
 * tile, 3: filter 2 too; spec §10.1); zd NULL means stored. */
#define VDI__FILTERS 3
vdi_result vdi__tile_encode(const vdi__ctx *c, const vdi_header *h,
                            uint32_t layout, uint32_t tile, vdi__deflater *zd,
                            int filters, const uint64_t *offsets, const vdi_qsegment *q,
                            vdi__buf *out);

/* One zlib inflate state shared by the tiles a reader decodes. */
typedef struct vdi__inflater {
    void *z;
    vdi_allocator a;
} vdi__inflater;
void vdi__inflater_end(vdi__inflater *d);

/* Inflates packed bytes into exactly `unpacked` bytes at *dst (spec §10):
 * R-0504, R-0505, R-0506. *dst (capacity *cap, through inf's allocator)
 * grows, by doubling from 64 KiB, only as the stream produces bytes: a
 * declared length costs memory only once the stream delivers it. */
vdi_result vdi__inflate_exact(const vdi__ctx *c, vdi__inflater *inf, int64_t chunk,
                              const unsigned char *src, uint64_t packed,
                              unsigned char **dst, size_t *cap, uint64_t unpacked);

/* A tile's unpacked bytes read in place, list by list, supersegment by
 * supersegment (spec §9.2, §10.2, §10.4): what the validator uses so that a
 * tile costs its inflated bytes and nothing more. vdi__tile_open checks the
 * counts (R-0406 for the longest list, then R-0405, then R-0407);
 * then, for each of the `pixels` lists (w to a row) in turn, vdi__tile_list
 * returns its length and vdi__tile_seg decodes its supersegments in order. */
typedef struct vdi__tile_cur {
    const unsigned char *cnt, *dep, *col;
    const unsigned char *firsts, *gaps, *lengths; /* filter 2's depth streams */
    uint64_t pixels, n, ndepth, nonempty; /* nonempty: lists with a count > 0 */
    uint64_t nfirst, ngap;                /* filter 2: elements of firsts, gaps */
    uint32_t longest;                     /* the longest list's count */
    uint64_t p, k, s, kf, kg;             /* next list, depth, supersegment, first, gap */
    uint32_t layout, e, left, w;          /* e: the list's next; left of it */
    int filter, channels;
    uint16_t prev;                        /* the last depth decoded */
    uint16_t last;                        /* filter 2: the last first front decoded */
    uint16_t up[VDI__MAX_TILE];           /* filter 2: each column's last first front */
} vdi__tile_cur;
vdi_result vdi__tile_open(const vdi__ctx *c, int64_t chunk, uint32_t layout, int filter,
                          const unsigned char *d, uint64_t len, uint32_t w, uint64_t pixels,
                          uint64_t n, uint32_t max_per_list, vdi__tile_cur *cur);
uint32_t vdi__tile_list(vdi__tile_cur *cur);
void vdi__tile_seg(vdi__tile_cur *cur, vdi_qsegment *q);
/* R-0301/R-0302 on every list of an opened tile at once, from the depth
 * bytes alone (no call per supersegment; filter 2: its gap and length
 * streams and each list's predicted first front): the tile-local index
 * of the first list that breaks one, or cur->pixels. vdi__tile_seek puts
 * the cursor at the start of list `list` (O(list)), so that the broken
 * list can be decoded to find its supersegment and rule. */
uint64_t vdi__tile_first_bad_list(const vdi__tile_cur *cur);
void vdi__tile_seek(vdi__tile_cur *cur, uint64_t list);

/* ---- writer without the validity check (for the conformance generator,
 * which must be able to write files that break semantic rules) --------- */
vdi_result vdi__write_buf(const vdi_image *img, const vdi_write_options *opt,
                          int check, vdi__buf *out, vdi_error *err);

#endif
