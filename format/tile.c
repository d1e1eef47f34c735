/* tile.c — TILE payloads (spec §9) and their compression (spec §10):
 * the unpacked layout, the byte-plane/delta filter (1) and the stream
 * filter (2), zlib through the caller's allocator, and an inflate that must
 * end exactly where the packed bytes and the declared unpacked length end. */
#include "internal.h"

#include <limits.h>
#include <stddef.h>
#include <string.h>
#include <zlib.h>

uint32_t vdi__tiles_x(const vdi_header *h)
{
    return h->width / h->tile_width + (h->width % h->tile_width != 0);
}

uint32_t vdi__tiles_y(const vdi_header *h)
{
    return h->height / h->tile_height + (h->height % h->tile_height != 0);
}

void vdi__tile_rect(const vdi_header *h, uint32_t t, uint32_t *x0, uint32_t *y0,
                    uint32_t *w, uint32_t *h_out)
{
    uint32_t tx = vdi__tiles_x(h);
    *x0 = (t % tx) * h->tile_width;
    *y0 = (t / tx) * h->tile_height;
    *w = h->width - *x0 < h->tile_width ? h->width - *x0 : h->tile_width;
    *h_out = h->height - *y0 < h->tile_height ? h->height - *y0 : h->tile_height;
}

/* spec §9.2: counts (2 bytes per list), depths (2 per depth: 2n, or n + 1
 * per non-empty list when CONTIGUOUS), colours (4 or, GREY, 2 per
 * supersegment). */
int vdi__tile_unpacked_len(uint32_t layout, uint64_t pixels, uint64_t n,
                           uint64_t nonempty, uint64_t *len)
{
    uint64_t depths, a, b, c;
    if (layout & VDI_LAYOUT_CONTIGUOUS) {
        if (!vdi__add_u64(n, nonempty, &depths))
            return 0;
    } else if (!vdi__mul_u64(n, 2, &depths)) {
        return 0;
    }
    if (!vdi__mul_u64(pixels, 2, &a) || !vdi__mul_u64(depths, 2, &b) ||
        !vdi__mul_u64(n, (layout & VDI_LAYOUT_GREY) ? 2 : 4, &c) ||
        !vdi__add_u64(a, b, &a) || !vdi__add_u64(a, c, len))
        return 0;
    return 1;
}

/* ---- zlib through the allocator hooks ---------------------------------- */

static voidpf z_alloc(voidpf opaque, uInt items, uInt size)
{
    const vdi_allocator *a = (const vdi_allocator *)opaque;
    uint64_t bytes;
    if (!vdi__mul_u64(items, size, &bytes) || bytes > SIZE_MAX)
        return Z_NULL;
    return a->alloc(a->user, (size_t)bytes);
}

static void z_free(voidpf opaque, voidpf p)
{
    const vdi_allocator *a = (const vdi_allocator *)opaque;
    if (p)
        a->free(a->user, p);
}

/* zlib counts in uInt; feed and drain in pieces no larger than this. */
#define Z_PIECE ((uint64_t)1 << 30)

void vdi__deflater_end(vdi__deflater *d)
{
    if (d->z) {
        deflateEnd((z_stream *)d->z);
        vdi__free(&d->a, d->z);
        d->z = NULL;
    }
}

/* Deflates src into *out (appended), reusing one zlib state for every tile
 * of a file (deflateReset) because its setup costs more than a small tile.
 * 0 ok, 1 out of memory, 2 zlib error. */
static int deflate_all(vdi__deflater *d, const unsigned char *src, size_t len,
                       vdi__buf *out)
{
    z_stream *z;
    int zr;
    size_t left = len;
    if (!d->z) {
        z = (z_stream *)vdi__calloc(&d->a, 1, sizeof *z);
        if (!z)
            return 1;
        z->zalloc = z_alloc;
        z->zfree = z_free;
        z->opaque = (voidpf)&d->a;
        if (deflateInit(z, d->level) != Z_OK) {
            vdi__free(&d->a, z);
            return 1;
        }
        d->z = z;
    } else {
        z = (z_stream *)d->z;
        if (deflateReset(z) != Z_OK)
            return 2;
    }
    z->next_in = (Bytef *)src;
    z->avail_in = 0;
    do {
        uInt before;
        if (z->avail_in == 0 && left) {
            uint64_t piece = left < Z_PIECE ? left : Z_PIECE;
            z->avail_in = (uInt)piece;
            left -= (size_t)piece;
        }
        /* deflateBound: one call usually finishes the stream. */
        if (!vdi__buf_reserve(out, (size_t)deflateBound(z, z->avail_in) + 64))
            return 1;
        z->next_out = out->p + out->len;
        z->avail_out = (uInt)(out->cap - out->len > Z_PIECE ? Z_PIECE : out->cap - out->len);
        before = z->avail_out;
        zr = deflate(z, left || z->avail_in > 0 ? Z_NO_FLUSH : Z_FINISH);
        out->len += before - z->avail_out;
        if (zr == Z_STREAM_ERROR)
            return 2;
    } while (zr != Z_STREAM_END);
    return 0;
}

void vdi__inflater_end(vdi__inflater *d)
{
    if (d->z) {
        inflateEnd((z_stream *)d->z);
        vdi__free(&d->a, d->z);
        d->z = NULL;
    }
}

static vdi_result inflate_fail(const vdi__ctx *c, z_stream *z, int64_t chunk,
                               int zr)
{
    if (zr == Z_MEM_ERROR)
        return vdi__fail(c, VDI_ERR_NOMEM, "", chunk, -1, "inflate: out of memory");
    if (zr == Z_BUF_ERROR)
        return vdi__fail(c, VDI_ERR_COMPRESSION, "R-0505", chunk, -1,
                         "zlib stream ends before its end marker");
    return vdi__fail(c, VDI_ERR_COMPRESSION, "R-0504", chunk, -1,
                     "corrupt zlib stream (%s)", z->msg ? z->msg : "inflate error");
}

/* Grows *buf (capacity *cap bytes) to hold at least `need` bytes, at least
 * doubling, through the allocator's realloc. 0: out of memory. */
static int grow_out(const vdi_allocator *a, unsigned char **buf, size_t *cap, uint64_t need,
                    uint64_t limit)
{
    uint64_t want = *cap > need / 2 ? (uint64_t)*cap * 2 : need;
    void *q;
    if (need <= *cap)
        return 1;
    if (want > limit)
        want = limit;
    if (want < need || want > SIZE_MAX)
        return 0;
    q = *buf ? a->realloc(a->user, *buf, (size_t)want) : vdi__malloc(a, (size_t)want);
    if (!q)
        return 0;
    *buf = (unsigned char *)q;
    *cap = (size_t)want;
    return 1;
}

#define OUT_FIRST ((uint64_t)1 << 16) /* the first output buffer, then doubled */

/* spec §10.3. One zlib state serves every tile of a reader (inflateReset):
 * its window costs more to set up than a small tile costs to inflate. */
vdi_result vdi__inflate_exact(const vdi__ctx *c, vdi__inflater *inf, int64_t chunk,
                              const unsigned char *src, uint64_t packed,
                              unsigned char **dst, size_t *cap, uint64_t unpacked)
{
    z_stream *z;
    int zr = Z_OK, full = 0;
    uint64_t in_left = packed, out_left = unpacked, made = 0;
    unsigned char probe;

    if (!inf->z) {
        z = (z_stream *)vdi__calloc(&inf->a, 1, sizeof *z);
        if (!z)
            return vdi__fail(c, VDI_ERR_NOMEM, "", chunk, -1, "inflate: out of memory");
        z->zalloc = z_alloc;
        z->zfree = z_free;
        z->opaque = (voidpf)&inf->a;
        zr = inflateInit(z);
        if (zr != Z_OK) {
            vdi__free(&inf->a, z);
            return vdi__fail(c, zr == Z_MEM_ERROR ? VDI_ERR_NOMEM : VDI_ERR_COMPRESSION,
                             "", chunk, -1, "inflateInit failed");
        }
        inf->z = z;
    } else {
        z = (z_stream *)inf->z;
        if (inflateReset(z) != Z_OK)
            return vdi__fail(c, VDI_ERR_COMPRESSION, "", chunk, -1, "inflateReset failed");
    }
    z->next_in = (Bytef *)src;
    z->avail_in = 0;
    z->next_out = *dst;
    z->avail_out = 0;
    for (;;) {
        if (z->avail_in == 0 && in_left) {
            z->avail_in = (uInt)(in_left < Z_PIECE ? in_left : Z_PIECE);
            in_left -= z->avail_in;
        }
        if (!full && z->avail_out == 0) {
            if (out_left) {
                /* The output buffer grows with what the stream produces,
                 * not with what the tile header declares (spec §12). */
                uint64_t room, step;
                made = unpacked - out_left;
                if (made == *cap && !grow_out(&inf->a, dst, cap,
                                              made + (out_left < OUT_FIRST ? out_left
                                                                           : OUT_FIRST),
                                              unpacked))
                    return vdi__fail(c, VDI_ERR_NOMEM, "", chunk, -1,
                                     "inflate: out of memory after %llu bytes",
                                     (unsigned long long)made);
                room = (uint64_t)*cap - made;
                step = room < out_left ? room : out_left;
                z->next_out = *dst + made;
                z->avail_out = (uInt)(step < Z_PIECE ? step : Z_PIECE);
                out_left -= z->avail_out;
            } else {
                full = 1;
            }
        }
        if (full) {
            /* The declared length is used up: the stream must end without
             * producing another byte (a stream that inflates past its
             * declared length is a bomb and is never followed). */
            z->next_out = &probe;
            z->avail_out = 1;
        }
        zr = inflate(z, Z_NO_FLUSH);
        if (full && z->avail_out == 0)
            return vdi__fail(c, VDI_ERR_SIZE, "R-0506", chunk, -1,
                             "zlib stream inflates past its declared %llu bytes",
                             (unsigned long long)unpacked);
        if (zr == Z_STREAM_END)
            break;
        if (zr == Z_OK && (z->avail_in || in_left || (!full && z->avail_out == 0)))
            continue;
        if (zr == Z_OK)
            zr = Z_BUF_ERROR; /* input used up before the end marker */
        return inflate_fail(c, z, chunk, zr);
    }
    /* Z_STREAM_END: the input and the declared length must both be used up. */
    if (z->avail_in != 0 || in_left != 0)
        return vdi__fail(c, VDI_ERR_COMPRESSION, "R-0505", chunk, -1,
                         "%llu bytes follow the end of the zlib stream",
                         (unsigned long long)(z->avail_in + in_left));
    if (!full && (z->avail_out != 0 || out_left != 0))
        return vdi__fail(c, VDI_ERR_SIZE, "R-0506", chunk, -1,
                         "zlib stream inflates to %llu bytes, declared %llu",
                         (unsigned long long)(unpacked - out_left - z->avail_out),
                         (unsigned long long)unpacked);
    return VDI_OK;
}

/* ---- the unpacked layout and its filters (spec §9.2, §10.2, §10.4) ----- */

/* Stores u16 value v as element i of an array of `count` u16 at base: LE
 * pairs (filter 0) or a low plane then a high plane (filters 1 and 2). */
static void put16(unsigned char *base, int planes, uint64_t count, uint64_t i,
                  uint16_t v)
{
    if (planes) {
        base[i] = (unsigned char)v;
        base[count + i] = (unsigned char)(v >> 8);
    } else {
        vdi__wr16(base + 2 * i, v);
    }
}

static uint16_t get16(const unsigned char *base, int planes, uint64_t count,
                      uint64_t i)
{
    if (planes)
        return (uint16_t)(base[i] | (base[count + i] << 8));
    return vdi__rd16(base + 2 * i);
}

/* Where each array starts in an unpacked tile, and how long it is. */
typedef struct tile_arrays {
    uint64_t pixels, n, ndepth;
    size_t counts, depths, colours, channels;
    /* Filter 2's depth streams (spec §10.4), in u16 elements: first
     * fronts (one per non-empty list), gaps (none when CONTIGUOUS),
     * lengths (one per supersegment); byte offsets from d. */
    uint64_t nfirst, ngap;
    size_t firsts, gaps, lengths;
} tile_arrays;

static void arrays_of(uint32_t layout, uint64_t pixels, uint64_t n,
                      uint64_t nonempty, tile_arrays *t)
{
    t->pixels = pixels;
    t->n = n;
    t->ndepth = (layout & VDI_LAYOUT_CONTIGUOUS) ? n + nonempty : 2 * n;
    t->channels = (layout & VDI_LAYOUT_GREY) ? 2 : 4;
    t->counts = 0;
    t->depths = (size_t)(2 * pixels);
    t->colours = t->depths + (size_t)(2 * t->ndepth);
    t->nfirst = nonempty;
    t->ngap = (layout & VDI_LAYOUT_CONTIGUOUS) ? 0 : n - nonempty;
    t->firsts = t->depths;
    t->gaps = t->firsts + (size_t)(2 * t->nfirst);
    t->lengths = t->gaps + (size_t)(2 * t->ngap);
}

/* spec §10.4: the prediction of the first front of list (x, y) of a tile
 * from the lists decoded before it: the left list's first front, else the
 * upper list's, else the previous non-empty list's in tile order (`last`),
 * else 0. `upper` is the first front of list (x, y - 1). */
static uint16_t first_pred(const unsigned char *cnt, uint64_t pixels, uint32_t w,
                           uint64_t p, uint16_t last, uint16_t upper)
{
    uint32_t x = (uint32_t)(p % w);
    if (x > 0 && get16(cnt, 1, pixels, p - 1) != 0)
        return last;
    if (p >= w && get16(cnt, 1, pixels, p - w) != 0)
        return upper;
    return last;
}

/* Fills the unpacked tile with `filter` (0 or 1). */
static void tile_fill(unsigned char *d, const tile_arrays *t, uint32_t layout,
                      int filter, const vdi_header *h, uint32_t x0, uint32_t y0,
                      uint32_t tw, uint32_t th, const uint64_t *offsets,
                      const vdi_qsegment *q)
{
    uint64_t p = 0, k = 0, s = 0;
    uint32_t i, j;
    unsigned char *cnt = d + t->counts, *dep = d + t->depths, *col = d + t->colours;
    for (j = 0; j < th; j++)
        for (i = 0; i < tw; i++, p++) {
            uint64_t pix = (uint64_t)(y0 + j) * h->width + (x0 + i);
            uint64_t a = offsets[pix], b = offsets[pix + 1], e;
            uint16_t prev = 0;
            int first = 1;
            put16(cnt, filter, t->pixels, p, (uint16_t)(b - a));
            for (e = a; e < b; e++) {
                uint16_t v[2];
                int nv = 0, m;
                if (!(layout & VDI_LAYOUT_CONTIGUOUS) || e == a)
                    v[nv++] = q[e].front;
                v[nv++] = q[e].back;
                for (m = 0; m < nv; m++) {
                    /* Filter 1: difference from the previous depth of the
                     * same list, mod 2^16; the first stays absolute. */
                    uint16_t out = (filter && !first) ? (uint16_t)(v[m] - prev) : v[m];
                    put16(dep, filter, t->ndepth, k++, out);
                    prev = v[m];
                    first = 0;
                }
                if (t->channels == 2) {
                    unsigned char c2[2];
                    c2[0] = q[e].r;
                    c2[1] = q[e].a;
                    if (filter) {
                        col[s] = c2[0];
                        col[t->n + s] = c2[1];
                    } else {
                        col[2 * s] = c2[0];
                        col[2 * s + 1] = c2[1];
                    }
                } else {
                    unsigned char c4[4];
                    int ch;
                    c4[0] = q[e].r;
                    c4[1] = q[e].g;
                    c4[2] = q[e].b;
                    c4[3] = q[e].a;
                    for (ch = 0; ch < 4; ch++) {
                        if (filter)
                            col[ch * t->n + s] = c4[ch];
                        else
                            col[4 * s + ch] = c4[ch];
                    }
                }
                s++;
            }
        }
}

/* Fills the unpacked tile with filter 2 (spec §10.4): counts in byte
 * planes as filter 1; the depths as three streams in byte planes, each
 * first front as its difference from first_pred(), each later front as its
 * gap after the previous back, each back as the length after its front
 * (all mod 2^16); colours as filter 0's records. */
static void tile_fill2(unsigned char *d, const tile_arrays *t, uint32_t layout,
                       const vdi_header *h, uint32_t x0, uint32_t y0, uint32_t tw,
                       uint32_t th, const uint64_t *offsets, const vdi_qsegment *q)
{
    uint64_t p = 0, kf = 0, kg = 0, s = 0;
    uint32_t i, j;
    uint16_t last = 0;
    unsigned char *cnt = d + t->counts, *col = d + t->colours;
    for (j = 0; j < th; j++)
        for (i = 0; i < tw; i++, p++) {
            uint64_t pix = (uint64_t)(y0 + j) * h->width + (x0 + i);
            uint64_t a = offsets[pix], b = offsets[pix + 1], e;
            put16(cnt, 1, t->pixels, p, (uint16_t)(b - a));
            for (e = a; e < b; e++, s++) {
                if (e == a) {
                    uint16_t up = j > 0 && offsets[pix - h->width] < offsets[pix - h->width + 1]
                                      ? q[offsets[pix - h->width]].front : 0;
                    uint16_t pred = first_pred(cnt, t->pixels, tw, p, last, up);
                    put16(d + t->firsts, 1, t->nfirst, kf++, (uint16_t)(q[e].front - pred));
                    last = q[e].front;
                } else if (!(layout & VDI_LAYOUT_CONTIGUOUS)) {
                    put16(d + t->gaps, 1, t->ngap, kg++, (uint16_t)(q[e].front - q[e - 1].back));
                }
                put16(d + t->lengths, 1, t->n, s, (uint16_t)(q[e].back - q[e].front));
                if (t->channels == 2) {
                    col[2 * s] = q[e].r;
                    col[2 * s + 1] = q[e].a;
                } else {
                    col[4 * s] = q[e].r;
                    col[4 * s + 1] = q[e].g;
                    col[4 * s + 2] = q[e].b;
                    col[4 * s + 3] = q[e].a;
                }
            }
        }
}

/* ---- the writer's filter choice (spec §10.1) --------------------------- */

/* log2(x) in 16.16 fixed point, x >= 1, in integers only: the choice below
 * must not depend on the platform's libm or floating point, or the writer
 * would not be deterministic (the conformance suite is regenerated byte for
 * byte). Normalise to [2^31, 2^32), then one squaring per fraction bit. */
static uint64_t log2_q16(uint64_t x)
{
    uint64_t r = (uint64_t)31 << 16;
    int i;
    while (x >= ((uint64_t)1 << 32)) {
        x >>= 1;
        r += 1u << 16;
    }
    while (x < ((uint64_t)1 << 31)) {
        x <<= 1;
        r -= 1u << 16;
    }
    for (i = 15; i >= 0; i--) {
        x = (x * x) >> 31;   /* x < 2^32: the square fits 64 bits */
        if (x >= ((uint64_t)1 << 32)) {
            x >>= 1;
            r += (uint64_t)1 << i;
        }
    }
    return r;
}

#define EST_HASH_BITS 12     /* one-entry hash table of 4-byte sequences */
#define EST_MATCH_BITS 10    /* the cost charged for one match */

/* A cheap stand-in for the deflated size of b, in 1/65536 bits: a greedy
 * LZ77 parse (deflate's 32 KiB window and 258-byte matches, but only the
 * last position of each hash, no chains), literals at the order-0 entropy
 * of the literals, each match EST_MATCH_BITS. It costs about 3 % of a
 * level-6 deflate and ranks the two filters of a tile like deflate does
 * when they differ by more than a few per cent (measured in
 * spec/rationale.md; the constants were chosen there). */
static uint64_t lz_estimate(const unsigned char *b, size_t n)
{
    uint32_t tab[1u << EST_HASH_BITS];   /* position + 1, 0 = empty */
    uint64_t hist[256], nlit = 0, matches = 0, bits = 0, ln;
    size_t i = 0;
    memset(tab, 0, sizeof tab);
    memset(hist, 0, sizeof hist);
    while (i + 4 <= n) {
        uint32_t v = vdi__rd32(b + i);
        uint32_t h = (uint32_t)(v * 2654435761u) >> (32 - EST_HASH_BITS);
        size_t c = tab[h];
        tab[h] = (uint32_t)(i + 1);
        if (c && i - (c - 1) <= 32768 && vdi__rd32(b + c - 1) == v) {
            size_t m = 4;
            c--;
            while (i + m < n && m < 258 && b[c + m] == b[i + m])
                m++;
            matches++;
            i += m;
            continue;
        }
        hist[b[i++]]++;
        nlit++;
    }
    for (; i < n; i++, nlit++)
        hist[b[i]]++;
    if (nlit) {
        ln = log2_q16(nlit);
        for (i = 0; i < 256; i++)
            if (hist[i])
                bits += hist[i] * (ln - log2_q16(hist[i]));
    }
    return bits + matches * ((uint64_t)EST_MATCH_BITS << 16);
}

vdi_result vdi__tile_encode(const vdi__ctx *c, const vdi_header *h,
                            uint32_t layout, uint32_t tile, vdi__deflater *zd,
                            int filters, const uint64_t *offsets, const vdi_qsegment *q,
                            vdi__buf *out)
{
    uint32_t x0, y0, tw, th, i, j;
    uint64_t n = 0, nonempty = 0, len;
    tile_arrays t;
    unsigned char *raw[VDI__FILTERS] = { NULL, NULL, NULL };
    vdi__buf z[VDI__FILTERS];
    int f, best_f = 0, best_comp = 0, nf, deflated[VDI__FILTERS] = { 0, 0, 0 };
    const unsigned char *best;
    uint64_t best_len;
    vdi_result r = VDI_OK;
    unsigned char hdr[VDI__TILE_HDR_LEN];

    vdi__tile_rect(h, tile, &x0, &y0, &tw, &th);
    for (j = 0; j < th; j++)
        for (i = 0; i < tw; i++) {
            uint64_t pix = (uint64_t)(y0 + j) * h->width + (x0 + i);
            uint64_t cnt = offsets[pix + 1] - offsets[pix];
            n += cnt;
            nonempty += cnt != 0;
        }
    if (!vdi__tile_unpacked_len(layout, (uint64_t)tw * th, n, nonempty, &len) ||
        len > SIZE_MAX / VDI__FILTERS || len + VDI__TILE_HDR_LEN > UINT32_MAX)
        return vdi__fail(c, VDI_ERR_OVERFLOW, "R-0702", -1, -1,
                         "tile %u: %llu unpacked bytes do not fit a chunk", tile,
                         (unsigned long long)len);
    arrays_of(layout, (uint64_t)tw * th, n, nonempty, &t);
    memset(z, 0, sizeof z);
    for (f = 0; f < VDI__FILTERS; f++)
        z[f].a = c->a;
    nf = zd ? filters : 1;
    for (f = 0; f < nf; f++) {
        raw[f] = (unsigned char *)vdi__malloc(&c->a, (size_t)len);
        if (!raw[f]) {
            r = vdi__fail(c, VDI_ERR_NOMEM, "", -1, -1, "tile %u: out of memory", tile);
            goto done;
        }
        if (f == 2)
            tile_fill2(raw[f], &t, layout, h, x0, y0, tw, th, offsets, q);
        else
            tile_fill(raw[f], &t, layout, f, h, x0, y0, tw, th, offsets, q);
    }
    /* spec §10.1: deflate only the filter the estimate ranks first, and
     * every other filter whose estimate is within 5 % of it: there the
     * estimate is unreliable (spec/rationale.md). */
    if (zd) {
        uint64_t e[VDI__FILTERS];
        int first = 0;
        for (f = 0; f < nf; f++) {
            e[f] = lz_estimate(raw[f], (size_t)len);
            if (e[f] < e[first])
                first = f;
        }
        for (f = 0; f < nf; f++)
            deflated[f] = f == first || (e[f] - e[first]) * 20 < e[first];
    }
    for (f = 0; f < nf && zd; f++) {
        int zr;
        if (!deflated[f])
            continue;
        zr = deflate_all(zd, raw[f], (size_t)len, &z[f]);
        if (zr) {
            r = vdi__fail(c, zr == 1 ? VDI_ERR_NOMEM : VDI_ERR_ARG, "", -1, -1,
                          "tile %u: deflate failed", tile);
            goto done;
        }
    }
    /* Keep the smallest form made; store when zlib does not shrink. */
    best = raw[0];
    best_len = len;
    for (f = 0; f < nf && zd; f++)
        if (deflated[f] && z[f].len < best_len) {
            best = z[f].p;
            best_len = z[f].len;
            best_f = f;
            best_comp = 1;
        }
    if (best_len > UINT32_MAX - VDI__TILE_HDR_LEN) {
        r = vdi__fail(c, VDI_ERR_OVERFLOW, "R-0702", -1, -1,
                      "tile %u: %llu packed bytes do not fit a chunk", tile,
                      (unsigned long long)best_len);
        goto done;
    }
    vdi__wr32(hdr, tile);
    hdr[4] = (unsigned char)best_comp;
    hdr[5] = (unsigned char)best_f;
    vdi__wr16(hdr + 6, 0);
    vdi__wr64(hdr + 8, len);
    vdi__wr64(hdr + 16, best_len);
    if (!vdi__buf_reserve(out, VDI__TILE_HDR_LEN + (size_t)best_len)) {
        r = vdi__fail(c, VDI_ERR_NOMEM, "", -1, -1, "tile %u: out of memory", tile);
        goto done;
    }
    memcpy(out->p + out->len, hdr, VDI__TILE_HDR_LEN);
    if (best_len)
        memcpy(out->p + out->len + VDI__TILE_HDR_LEN, best, (size_t)best_len);
    out->len += VDI__TILE_HDR_LEN + (size_t)best_len;
done:
    for (f = 0; f < VDI__FILTERS; f++) {
        vdi__free(&c->a, raw[f]);
        vdi__buf_free(&z[f]);
    }
    return r;
}

vdi_result vdi__tile_open(const vdi__ctx *c, int64_t chunk, uint32_t layout, int filter,
                          const unsigned char *d, uint64_t len, uint32_t w, uint64_t pixels,
                          uint64_t n, uint32_t max_per_list, vdi__tile_cur *cur)
{
    uint64_t p, sum = 0, nonempty = 0, want;
    uint32_t longest = 0;
    tile_arrays t;
    if (w < 1 || w > VDI__MAX_TILE || pixels % w != 0)
        return vdi__fail(c, VDI_ERR_ARG, "", chunk, -1, "tile width %u for %llu lists", w,
                         (unsigned long long)pixels);
    if (len < 2 * pixels)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0407", chunk, -1,
                         "unpacked tile of %llu bytes cannot hold %llu counts",
                         (unsigned long long)len, (unsigned long long)pixels);
    for (p = 0; p < pixels; p++) {
        uint32_t count = filter ? (uint32_t)(d[p] | d[pixels + p] << 8) : vdi__rd16(d + 2 * p);
        sum += count;
        nonempty += count != 0;
        longest = count > longest ? count : longest;
    }
    if (longest > max_per_list)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0406", chunk, -1,
                         "a list of %u supersegments is longer than the header's "
                         "max_per_list %u", longest, max_per_list);
    if (sum != n)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0405", chunk, -1,
                         "counts sum to %llu supersegments, the tile index says %llu",
                         (unsigned long long)sum, (unsigned long long)n);
    if (!vdi__tile_unpacked_len(layout, pixels, n, nonempty, &want) || want != len)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0407", chunk, -1,
                         "unpacked tile is %llu bytes, its counts imply %llu",
                         (unsigned long long)len, (unsigned long long)want);
    arrays_of(layout, pixels, n, nonempty, &t);
    /* up[] as far as the tile is wide: a 1-pixel tile costs no 8 KiB. */
    memset(cur, 0, offsetof(vdi__tile_cur, up) + (size_t)w * sizeof cur->up[0]);
    cur->cnt = d;
    cur->dep = d + t.depths;
    cur->col = d + t.colours;
    cur->firsts = d + t.firsts;
    cur->gaps = d + t.gaps;
    cur->lengths = d + t.lengths;
    cur->pixels = pixels;
    cur->n = n;
    cur->ndepth = t.ndepth;
    cur->nonempty = nonempty;
    cur->nfirst = t.nfirst;
    cur->ngap = t.ngap;
    cur->longest = longest;
    cur->layout = layout;
    cur->w = w;
    cur->filter = filter;
    cur->channels = t.channels;
    return VDI_OK;
}

uint32_t vdi__tile_list(vdi__tile_cur *cur)
{
    cur->left = get16(cur->cnt, cur->filter, cur->pixels, cur->p++);
    cur->e = 0;
    return cur->left;
}

/* spec §10.4: the first front of non-empty list p, the kf-th first front:
 * its prediction (first_pred) plus the stored difference. It becomes *last
 * and column x's up[x], the state the next lists predict from. */
static uint16_t first_front2(const vdi__tile_cur *cur, uint64_t p, uint64_t kf,
                             uint16_t *last, uint16_t *up)
{
    uint32_t x = (uint32_t)(p % cur->w);
    uint16_t f = (uint16_t)(first_pred(cur->cnt, cur->pixels, cur->w, p, *last, up[x]) +
                            get16(cur->firsts, 1, cur->nfirst, kf));
    *last = up[x] = f;
    return f;
}

/* Filter 2's depths of the next supersegment (spec §10.4). */
static void seg_depths2(vdi__tile_cur *cur, vdi_qsegment *o)
{
    if (cur->e == 0)
        o->front = first_front2(cur, cur->p - 1, cur->kf++, &cur->last, cur->up);
    else if (cur->layout & VDI_LAYOUT_CONTIGUOUS)
        o->front = cur->prev; /* the previous supersegment's back */
    else
        o->front = (uint16_t)(cur->prev + get16(cur->gaps, 1, cur->ngap, cur->kg++));
    o->back = (uint16_t)(o->front + get16(cur->lengths, 1, cur->n, cur->s));
    cur->prev = o->back;
}

void vdi__tile_seg(vdi__tile_cur *cur, vdi_qsegment *o)
{
    const unsigned char *col = cur->col;
    uint64_t s = cur->s, n = cur->n;
    int filter = cur->filter, planes = filter == 1;
    uint16_t v;
    if (filter == 2) {
        seg_depths2(cur, o);
    } else if (!(cur->layout & VDI_LAYOUT_CONTIGUOUS) || cur->e == 0) {
        v = get16(cur->dep, filter, cur->ndepth, cur->k++);
        o->front = (filter && cur->e != 0) ? (uint16_t)(cur->prev + v) : v;
        cur->prev = o->front;
    } else {
        o->front = cur->prev; /* the previous supersegment's back */
    }
    if (filter != 2) {
        v = get16(cur->dep, filter, cur->ndepth, cur->k++);
        o->back = filter ? (uint16_t)(cur->prev + v) : v;
        cur->prev = o->back;
    }
    cur->s++;
    cur->e++;
    cur->left--;
    if (cur->channels == 2) {
        o->r = o->g = o->b = planes ? col[s] : col[2 * s];
        o->a = planes ? col[n + s] : col[2 * s + 1];
    } else if (planes) {
        o->r = col[s];
        o->g = col[n + s];
        o->b = col[2 * n + s];
        o->a = col[3 * n + s];
    } else {
        o->r = col[4 * s];
        o->g = col[4 * s + 1];
        o->b = col[4 * s + 2];
        o->a = col[4 * s + 3];
    }
}

/* R-0301 and R-0302 say together that a list's depths, in their stored
 * order (front0 back0 front1 ... or, CONTIGUOUS, front0 back0 back1 ...),
 * never decrease. With filters 1 and 2 each depth after a list's first is
 * the previous one plus a stored value mod 2^16 (filter 1: a delta, spec
 * §10.2; filter 2: a gap after the previous back or a length after the
 * front, §10.4), and a step decreases exactly when that sum wraps: the
 * list's depths never decrease iff its first depth plus its stored values
 * is at most 65535. So a list costs one pass over its depth bytes and no
 * decoding (filter 2 predicts each first front, O(1) a list); colours are
 * not read. */
static uint64_t first_bad_list2(const vdi__tile_cur *cur)
{
    const unsigned char *c = cur->cnt, *L = cur->lengths, *G = cur->gaps;
    uint64_t P = cur->pixels, N = cur->n, NG = cur->ngap, p, kf = 0, kg = 0, s = 0, j;
    int contig = (cur->layout & VDI_LAYOUT_CONTIGUOUS) != 0;
    uint16_t up[VDI__MAX_TILE], last = 0;
    memset(up, 0, (size_t)cur->w * sizeof up[0]);
    for (p = 0; p < P; p++) {
        uint64_t n = (uint64_t)(c[p] | c[P + p] << 8), sl, sh = 0;
        if (!n)
            continue;
        sl = first_front2(cur, p, kf++, &last, up);
        for (j = 0; j < n; j++) {
            sl += L[s + j];
            sh += L[N + s + j];
        }
        s += n;
        if (!contig) {
            for (j = 0; j < n - 1; j++) {
                sl += G[kg + j];
                sh += G[NG + kg + j];
            }
            kg += n - 1;
        }
        if (sl + 256 * sh > 65535u)
            return p;
    }
    return P;
}

uint64_t vdi__tile_first_bad_list(const vdi__tile_cur *cur)
{
    const unsigned char *c = cur->cnt, *d = cur->dep;
    uint64_t P = cur->pixels, D = cur->ndepth, p, k = 0;
    int contig = (cur->layout & VDI_LAYOUT_CONTIGUOUS) != 0;
    if (cur->filter == 2)
        return first_bad_list2(cur);
    for (p = 0; p < P; p++) {
        uint64_t n, m, j;
        n = cur->filter ? (uint64_t)(c[p] | c[P + p] << 8) : vdi__rd16(c + 2 * p);
        if (!n)
            continue;
        m = contig ? n + 1 : 2 * n;
        if (cur->filter) {
            const unsigned char *lo = d + k, *hi = d + D + k;
            uint64_t sl = 0, sh = 0;
            for (j = 0; j < m; j++) {
                sl += lo[j];
                sh += hi[j];
            }
            if (sl + 256 * sh > 65535u)
                return p;
        } else {
            const unsigned char *q = d + 2 * k;
            unsigned bad = 0, prev = vdi__rd16(q), v;
            for (j = 1; j < m; j++, prev = v) {
                v = vdi__rd16(q + 2 * j);
                bad |= v < prev;
            }
            if (bad)
                return p;
        }
        k += m;
    }
    return P;
}

/* Filter 2 also replays the first fronts of the lists before `list`
 * (first_front2), so that the list's prediction is the decoder's. */
void vdi__tile_seek(vdi__tile_cur *cur, uint64_t list)
{
    int contig = (cur->layout & VDI_LAYOUT_CONTIGUOUS) != 0;
    uint64_t p;
    cur->p = cur->k = cur->s = cur->kf = cur->kg = 0;
    cur->last = 0;
    memset(cur->up, 0, (size_t)cur->w * sizeof cur->up[0]);
    for (p = 0; p < list; p++) {
        uint64_t n = get16(cur->cnt, cur->filter, cur->pixels, p);
        if (n == 0)
            continue;
        cur->s += n;
        if (cur->filter == 2) {
            first_front2(cur, p, cur->kf++, &cur->last, cur->up);
            cur->kg += contig ? 0 : n - 1;
        } else {
            cur->k += contig ? n + 1 : 2 * n;
        }
    }
    cur->p = list;
}
