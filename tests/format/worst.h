/* worst.h — valid files of at most 1 MiB that maximise what `vdi validate`
 * and `vdi info` must do (issue #16 item 2): the most supersegments, the
 * most unpacked bytes, the most lists, the most tiles and the most chunks a
 * packed byte can buy under the default limits of spec §12. The bytes are
 * built here, chunk by chunk (HEAD by vdi__head_encode, every CRC by
 * vdi__buf_chunk), because the images they describe would take gigabytes
 * in the model. Every non-empty list has list_len supersegments of depth
 * code 0 (front = back = 0 touches the next: valid, and the most
 * compressible), colour 0 and opacity 255; lists fill tiles in tile order,
 * each tile from its first pixel. Used by test_hostile.c and worst_gen.c. */
#ifndef VDI_WORST_H
#define VDI_WORST_H

#include "internal.h"
#include "testutil.h"

#include <zlib.h>

typedef struct worst_spec {
    const char *name;
    uint32_t w, h, tw, th;
    uint32_t layout;          /* VDI_LAYOUT_* */
    int filter;               /* 0, 1 (spec §10.2) or 2 (§10.4, a 1.1 file) */
    int level;                /* zlib level 1..9, 0: stored */
    uint32_t list_len;        /* supersegments of each non-empty list */
    uint64_t lists;           /* non-empty lists */
    uint32_t ancillary;       /* empty unknown ancillary chunks before VEND */
    uint32_t stored;          /* the last `stored` present tiles are stored */
    uint32_t meta_pairs;      /* a meta chunk of keys "k00000".., empty values */
} worst_spec;

/* The unpacked bytes (spec §9.2) of a tile of P lists whose first k hold
 * L supersegments each; *len gets their length. */
static inline unsigned char *worst_tile_bytes(const worst_spec *s, uint64_t P, uint64_t k,
                                              uint64_t *len)
{
    uint64_t n = k * s->list_len, D, i, ch = (s->layout & VDI_LAYOUT_GREY) ? 2 : 4;
    unsigned char *b, *col;
    if (!vdi__tile_unpacked_len(s->layout, P, n, k, len))
        return NULL;
    b = (unsigned char *)calloc((size_t)*len, 1);
    if (!b)
        return NULL;
    for (i = 0; i < k; i++) {
        if (s->filter) {
            b[i] = (unsigned char)s->list_len;
            b[P + i] = (unsigned char)(s->list_len >> 8);
        } else {
            vdi__wr16(b + 2 * i, (uint16_t)s->list_len);
        }
    }
    /* all depth codes 0: every stored depth value 0 with each filter (filter
     * 2's first fronts, gaps and lengths too: every prediction is 0) */
    D = (s->layout & VDI_LAYOUT_CONTIGUOUS) ? n + k : 2 * n;
    col = b + 2 * P + 2 * D;
    for (i = 0; i < n; i++) /* opacity 255, the rest 0 */
        col[s->filter == 1 ? (ch - 1) * n + i : ch * i + ch - 1] = 255;
    return b;
}

/* One TILE payload: the 24-byte header and the packed bytes. */
static inline int worst_tile_chunk(const worst_spec *s, int level, uint32_t index,
                                   uint64_t P, uint64_t k, vdi__buf *out)
{
    uint64_t len;
    unsigned char *raw = worst_tile_bytes(s, P, k, &len), *hdr;
    uLongf zlen;
    if (!raw)
        return 0;
    zlen = level ? compressBound((uLong)len) : (uLongf)len;
    if (!vdi__buf_reserve(out, VDI__TILE_HDR_LEN + (size_t)zlen)) {
        free(raw);
        return 0;
    }
    hdr = out->p + out->len;
    if (level) {
        if (compress2(hdr + VDI__TILE_HDR_LEN, &zlen, raw, (uLong)len, level) != Z_OK) {
            free(raw);
            return 0;
        }
    } else {
        memcpy(hdr + VDI__TILE_HDR_LEN, raw, (size_t)len);
    }
    free(raw);
    vdi__wr32(hdr, index);
    hdr[4] = (unsigned char)(level != 0);
    hdr[5] = (unsigned char)s->filter;
    vdi__wr16(hdr + 6, 0);
    vdi__wr64(hdr + 8, len);
    vdi__wr64(hdr + 16, zlen);
    out->len += VDI__TILE_HDR_LEN + (size_t)zlen;
    return 1;
}

/* The whole file (malloc'd), or NULL when it cannot be built. Tiles whose
 * bytes are the same (the same P and k) are deflated once. */
static inline unsigned char *worst_file(const worst_spec *s, size_t *size)
{
    vdi__head hd;
    vdi__buf f, tile, tidx;
    unsigned char head[VDI__HEAD_LEN];
    uint64_t left = s->lists, lastP = 0, lastk = 0, lastlevel = 0;
    uint32_t tx, ty, t, ntiles = 0, i;
    size_t tidx_at, last_at = 0, last_len = 0;
    memset(&hd, 0, sizeof hd);
    tu_camera(&hd.h, s->w, s->h, 0);
    hd.h.tile_width = s->tw;
    hd.h.tile_height = s->th;
    hd.h.layout = s->layout;
    hd.major = 1;
    hd.minor = s->filter == 2; /* R-0507 */
    hd.total = s->lists * s->list_len;
    hd.max_per_list = s->lists ? s->list_len : 0;
    tx = vdi__tiles_x(&hd.h);
    ty = vdi__tiles_y(&hd.h);
    if (s->lists > (uint64_t)s->w * s->h)
        return NULL;
    memset(&f, 0, sizeof f);
    memset(&tile, 0, sizeof tile);
    memset(&tidx, 0, sizeof tidx);
    vdi__alloc_resolve(&f.a, NULL);
    tile.a = tidx.a = f.a;
    /* how many tiles hold lists */
    for (t = 0; t < tx * ty && left; t++) {
        uint32_t x0, y0, w, h;
        vdi__tile_rect(&hd.h, t, &x0, &y0, &w, &h);
        left -= left < (uint64_t)w * h ? left : (uint64_t)w * h;
        ntiles++;
    }
    vdi__head_encode(&hd, head);
    if (!vdi__buf_reserve(&f, VDI__SIG_LEN) ||
        !vdi__buf_reserve(&tidx, VDI__TIDX_FIXED + (size_t)ntiles * VDI__TIDX_ENTRY))
        goto fail;
    memcpy(f.p, vdi__signature, VDI__SIG_LEN);
    f.len = VDI__SIG_LEN;
    if (!vdi__buf_chunk(&f, "HEAD", head, VDI__HEAD_LEN))
        goto fail;
    if (s->meta_pairs) {
        /* 14 bytes a pair: u32 6, "kXXXXX", u32 0 */
        tile.len = 4 + (size_t)s->meta_pairs * 14;
        if (!vdi__buf_reserve(&tile, tile.len))
            goto fail;
        vdi__wr32(tile.p, s->meta_pairs);
        for (i = 0; i < s->meta_pairs; i++) {
            unsigned char *e = tile.p + 4 + (size_t)i * 14;
            char k[16];
            snprintf(k, sizeof k, "k%05x", i);
            vdi__wr32(e, 6);
            memcpy(e + 4, k, 6);
            vdi__wr32(e + 10, 0);
        }
        if (!vdi__buf_chunk(&f, "meta", tile.p, tile.len))
            goto fail;
        tile.len = 0;
    }
    tidx_at = f.len;
    tidx.len = VDI__TIDX_FIXED + (size_t)ntiles * VDI__TIDX_ENTRY;
    memset(tidx.p, 0, tidx.len);
    vdi__wr32(tidx.p, tx);
    vdi__wr32(tidx.p + 4, ty);
    vdi__wr32(tidx.p + 8, ntiles);
    if (!vdi__buf_chunk(&f, "TIDX", tidx.p, tidx.len))
        goto fail;
    left = s->lists;
    for (t = 0; t < ntiles; t++) {
        uint32_t x0, y0, w, h;
        uint64_t P, k;
        int level;
        unsigned char *e = tidx.p + VDI__TIDX_FIXED + (size_t)t * VDI__TIDX_ENTRY;
        vdi__tile_rect(&hd.h, t, &x0, &y0, &w, &h);
        P = (uint64_t)w * h;
        k = left < P ? left : P;
        left -= k;
        vdi__wr32(e, t);
        vdi__wr64(e + 8, k * s->list_len);
        vdi__wr64(e + 16, f.len);
        level = t + s->stored >= ntiles ? 0 : s->level;
        if (!last_len || P != lastP || k != lastk || (uint64_t)level != lastlevel) {
            tile.len = 0;
            if (!worst_tile_chunk(s, level, t, P, k, &tile))
                goto fail;
            lastP = P;
            lastk = k;
            lastlevel = (uint64_t)level;
            last_len = tile.len;
            last_at = f.len;
            if (!vdi__buf_chunk(&f, "TILE", tile.p, tile.len))
                goto fail;
        } else {
            /* the same bytes as the last tile's, but for its index */
            if (!vdi__buf_reserve(&f, last_len + VDI__CHUNK_OVERHEAD))
                goto fail;
            memcpy(f.p + f.len, f.p + last_at, last_len + VDI__CHUNK_OVERHEAD);
            vdi__wr32(f.p + f.len + 8, t);
            vdi__wr32(f.p + f.len + 8 + last_len,
                      vdi__crc(f.p + f.len + 4, f.p + f.len + 8, (uint32_t)last_len));
            f.len += last_len + VDI__CHUNK_OVERHEAD;
        }
    }
    for (i = 0; i < s->ancillary; i++)
        if (!vdi__buf_chunk(&f, "zpad", NULL, 0))
            goto fail;
    if (!vdi__buf_chunk(&f, "VEND", NULL, 0))
        goto fail;
    /* the index with its offsets, in place (same length) */
    memcpy(f.p + tidx_at + 8, tidx.p, tidx.len);
    vdi__wr32(f.p + tidx_at + 8 + tidx.len,
              vdi__crc(f.p + tidx_at + 4, f.p + tidx_at + 8, (uint32_t)tidx.len));
    vdi__buf_free(&tile);
    vdi__buf_free(&tidx);
    *size = f.len;
    return f.p;
fail:
    vdi__buf_free(&f);
    vdi__buf_free(&tile);
    vdi__buf_free(&tidx);
    return NULL;
}

/* What a file of at most 1 MiB could cost before R-0707, under the other
 * default limits of spec §12 (2^27 supersegments, 1 GiB unpacked, 2^26
 * pixels): refused by R-0707 at the defaults, valid with
 * max_inflate_ratio at its maximum.
 *   segments: 2048 GREY|CONTIGUOUS lists of 65535 (2^27 - 2048
 *             supersegments, 512 MiB unpacked in 128 tiles of 4 MiB);
 *   bytes:    2030 RGBA lists of 65535 (8 bytes a supersegment: 1015 MiB);
 *   pixels:   2^26 lists of one supersegment in 64 tiles of 1024 x 1024
 *             (8 bytes a list: 512 MiB). */
static const worst_spec worst_unlimited[] = {
    { "segments", 64, 32, 4, 4, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS, 1, 9, 65535, 2048,
      0, 0, 0 },
    { "bytes", 2030, 1, 16, 1, 0, 1, 9, 65535, 2030, 0, 0, 0 },
    { "pixels", 8192, 8192, 1024, 1024, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS, 1, 9, 1,
      (uint64_t)1 << 26, 0, 0, 0 },
};

/* The most a valid file of at most 1 MiB asks of a validator at the
 * default limits. R-0707 bounds the unpacked bytes by 128 x the packed
 * bytes, so the worst files pair tiles that inflate ~1000:1 with stored
 * tiles that lend them packed bytes; one more zlib tile breaks R-0707
 * (test_hostile checks both):
 *   limit-segments: 440 zlib and 3 stored 1 x 1 tiles of one GREY|
 *             CONTIGUOUS list of 65535 (256 KiB a tile: 111 MiB, 29M
 *             supersegments);
 *   limit-lists: 897 zlib and 6 stored 128 x 128 tiles of lists of one
 *             supersegment (128 KiB a tile: 113 MiB, 14.8M lists);
 *   limit-segments-f2, limit-lists-f2: the same with filter 2 (a 1.1
 *             file; its bytes deflate a little differently: 441 + 3 tiles,
 *             895 + 6 tiles);
 *   tiles:    stored 1 x 1 tiles of one supersegment, as many as 1 MiB holds;
 *   chunks:   one tile and as many empty ancillary chunks as 1 MiB holds;
 *   meta:     one tile and 74000 pairs (1 MiB of meta is the limit). */
static const worst_spec worst_cases[] = {
    { "limit-segments", 64, 8, 1, 1, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS, 1, 9, 65535,
      443, 0, 3, 0 },
    { "limit-lists", 4096, 4096, 128, 128, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS, 1, 9, 1,
      903 * 16384, 0, 6, 0 },
    { "limit-segments-f2", 64, 8, 1, 1, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS, 2, 9, 65535,
      444, 0, 3, 0 },
    { "limit-lists-f2", 4096, 4096, 128, 128, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS, 2, 9,
      1, 901 * 16384, 0, 6, 0 },
    { "tiles", 128, 120, 1, 1, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS, 0, 0, 1, 15360, 0,
      0, 0 },
    { "chunks", 1, 1, 1, 1, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS, 0, 0, 1, 1, 87000, 0, 0 },
    { "meta", 1, 1, 1, 1, VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS, 0, 0, 1, 1, 0, 0, 74000 },
};

#endif
