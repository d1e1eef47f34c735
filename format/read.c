/* read.c — the reader (spec §3–§11): walks the chunks, checks the
 * structural rules before anything is sized from the file, and decodes
 * tiles one at a time (vdi_reader) or all of them (vdi_read_memory). */
#include "internal.h"

#include <string.h>

/* A TILE chunk as the index describes it: 24 bytes a tile (spec §12's
 * tables). Its 24-byte header is read from the file where needed. */
typedef struct tile_ref {
    uint64_t offset;          /* of the chunk's length field */
    uint64_t supersegments;
    uint32_t index;
    uint32_t chunk;           /* chunk number in the file (< max_chunks) */
} tile_ref;

struct vdi_reader {
    vdi__ctx ctx;             /* allocator; err/fn are per call */
    vdi_message_fn fn;
    void *user;
    vdi_limits lim;
    const unsigned char *data;
    size_t size;
    vdi__head head;
    vdi_meta *meta;
    size_t meta_count;
    vdi_chunk_info *chunks;
    size_t chunk_count, chunk_cap;
    tile_ref *tiles;
    uint32_t tile_count;
    /* decode buffers, reused from tile to tile */
    unsigned char *raw;
    size_t raw_cap;
    uint32_t *counts;
    size_t counts_cap;
    vdi_qsegment *q;
    size_t q_cap;
    vdi__inflater inf;
};

void vdi_limits_defaults(vdi_limits *lim)
{
    lim->max_width = 16384;
    lim->max_height = 16384;
    lim->max_per_list = 65535;
    lim->max_supersegments = (uint64_t)1 << 27;
    lim->max_unpacked_bytes = (uint64_t)1 << 30;
    lim->max_meta_bytes = 1u << 20;
    lim->max_pixels = (uint64_t)1 << 26;
    lim->max_inflate_ratio = 128;
    lim->max_chunks = 1u << 20;
}

void vdi_limits_max(vdi_limits *lim)
{
    lim->max_width = UINT32_MAX;
    lim->max_height = UINT32_MAX;
    lim->max_per_list = UINT32_MAX;
    lim->max_supersegments = UINT64_MAX;
    lim->max_unpacked_bytes = UINT64_MAX;
    lim->max_meta_bytes = UINT32_MAX;
    lim->max_pixels = UINT64_MAX;
    lim->max_inflate_ratio = UINT32_MAX;
    lim->max_chunks = UINT32_MAX;
}

void vdi__read_limits_resolve(vdi_limits *out, const vdi_limits *in)
{
    vdi_limits d;
    vdi_limits_defaults(&d);
    if (!in) {
        *out = d;
        return;
    }
    out->max_width = in->max_width ? in->max_width : d.max_width;
    out->max_height = in->max_height ? in->max_height : d.max_height;
    out->max_per_list = in->max_per_list ? in->max_per_list : d.max_per_list;
    out->max_supersegments = in->max_supersegments ? in->max_supersegments
                                                   : d.max_supersegments;
    out->max_unpacked_bytes = in->max_unpacked_bytes ? in->max_unpacked_bytes
                                                     : d.max_unpacked_bytes;
    out->max_meta_bytes = in->max_meta_bytes ? in->max_meta_bytes : d.max_meta_bytes;
    out->max_pixels = in->max_pixels ? in->max_pixels : d.max_pixels;
    out->max_inflate_ratio = in->max_inflate_ratio ? in->max_inflate_ratio
                                                   : d.max_inflate_ratio;
    out->max_chunks = in->max_chunks ? in->max_chunks : d.max_chunks;
}

int vdi__inflate_ratio_ok(uint64_t unpacked, uint64_t packed, uint32_t ratio)
{
    uint64_t allowed;
    if (packed < VDI__INFLATE_FLOOR)
        packed = VDI__INFLATE_FLOOR;
    return !vdi__mul_u64(packed, ratio, &allowed) || unpacked <= allowed;
}

/* Grows an array owned by the reader to hold `n` elements of `size`. */
static int grow(const vdi_allocator *a, void **p, size_t *cap, uint64_t n,
                size_t size)
{
    uint64_t bytes;
    void *q;
    if (n <= *cap)
        return 1;
    if (!vdi__mul_u64(n, size, &bytes) || bytes > SIZE_MAX)
        return 0;
    q = vdi__malloc(a, (size_t)bytes);
    if (!q)
        return 0;
    vdi__free(a, *p);
    *p = q;
    *cap = (size_t)n;
    return 1;
}

static int is_letter(unsigned char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
}

static char *dup_bytes(const vdi_allocator *a, const unsigned char *s, uint32_t n)
{
    char *d = (char *)vdi__malloc(a, (size_t)n + 1);
    if (d) {
        if (n)
            memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

/* spec §11 (meta): u32 count, then count x {u32 klen, key, u32 vlen, value}.
 * Pair by pair (spec §13): the first pair that overruns (R-0601), is not
 * UTF-8 (R-0602) or repeats an earlier key (R-0603) is reported; the
 * repeats are found by sorting once, so n pairs cost O(n log n). */
static vdi_result parse_meta(vdi_reader *rd, const vdi__ctx *c, int64_t chunk,
                             const unsigned char *p, uint32_t len)
{
    uint32_t count, i, pos = 4;
    const char *rule = NULL, *what = "";
    size_t dup;
    if (len > rd->lim.max_meta_bytes)
        return vdi__fail(c, VDI_ERR_LIMIT, "R-0706", chunk, -1,
                         "meta: %u bytes exceed the reader limit %u", len,
                         rd->lim.max_meta_bytes);
    if (len < 4)
        return vdi__fail(c, VDI_ERR_INVALID, "R-0601", chunk, -1,
                         "meta: %u bytes cannot hold the pair count", len);
    count = vdi__rd32(p);
    /* Each pair takes at least 8 bytes, so this bounds the allocation. */
    if (count > (len - 4) / 8)
        return vdi__fail(c, VDI_ERR_INVALID, "R-0601", chunk, -1,
                         "meta: %u pairs cannot fit %u bytes", count, len);
    rd->meta = (vdi_meta *)vdi__calloc(&c->a, count, sizeof *rd->meta);
    if (!rd->meta)
        return vdi__fail(c, VDI_ERR_NOMEM, "", chunk, -1, "meta: out of memory");
    for (i = 0; i < count && !rule; i++) {
        uint32_t kl, vl;
        const unsigned char *k, *v;
        if (len - pos < 4 || (kl = vdi__rd32(p + pos)) > len - pos - 4) {
            rule = "R-0601", what = "key overruns the chunk";
            break;
        }
        k = p + pos + 4;
        pos += 4 + kl;
        if (len - pos < 4 || (vl = vdi__rd32(p + pos)) > len - pos - 4) {
            rule = "R-0601", what = "value overruns the chunk";
            break;
        }
        v = p + pos + 4;
        pos += 4 + vl;
        if (kl == 0 || !vdi__utf8_ok(k, kl) || !vdi__utf8_ok(v, vl)) {
            rule = "R-0602", what = "is not non-empty NUL-free UTF-8";
            break;
        }
        rd->meta[i].key = dup_bytes(&c->a, k, kl);
        rd->meta[i].value = dup_bytes(&c->a, v, vl);
        rd->meta_count++;
        if (!rd->meta[i].key || !rd->meta[i].value)
            return vdi__fail(c, VDI_ERR_NOMEM, "", chunk, -1, "meta: out of memory");
    }
    if (!vdi__meta_first_dup(&c->a, rd->meta, rd->meta_count, &dup))
        return vdi__fail(c, VDI_ERR_NOMEM, "", chunk, -1, "meta: out of memory");
    if (dup < rd->meta_count)
        return vdi__fail(c, VDI_ERR_INVALID, "R-0603", chunk, -1,
                         "meta: key '%s' appears twice", rd->meta[dup].key);
    if (rule)
        return vdi__fail(c, VDI_ERR_INVALID, rule, chunk, -1, "meta: pair %u %s", i, what);
    if (pos != len)
        return vdi__fail(c, VDI_ERR_INVALID, "R-0601", chunk, -1,
                         "meta: %u bytes after the last pair", len - pos);
    return VDI_OK;
}

/* spec §8: the tile index. */
static vdi_result parse_tidx(vdi_reader *rd, const vdi__ctx *c, int64_t chunk,
                             const unsigned char *p, uint32_t len)
{
    const vdi_header *h = &rd->head.h;
    uint32_t tx, ty, n, i;
    uint64_t want, total = 0, ntiles;
    if (len < VDI__TIDX_FIXED)
        return vdi__fail(c, VDI_ERR_CHUNK, "R-0109", chunk, -1,
                         "TIDX: %u bytes, at least 12 needed", len);
    tx = vdi__rd32(p);
    ty = vdi__rd32(p + 4);
    n = vdi__rd32(p + 8);
    if (!vdi__mul_u64(n, VDI__TIDX_ENTRY, &want) ||
        !vdi__add_u64(want, VDI__TIDX_FIXED, &want) || want != len)
        return vdi__fail(c, VDI_ERR_CHUNK, "R-0109", chunk, -1,
                         "TIDX: %u bytes, %u entries need %llu", len, n,
                         (unsigned long long)want);
    if (tx != vdi__tiles_x(h) || ty != vdi__tiles_y(h))
        return vdi__fail(c, VDI_ERR_SIZE, "R-0401", chunk, -1,
                         "TIDX: %ux%u tiles, the header implies %ux%u", tx, ty,
                         vdi__tiles_x(h), vdi__tiles_y(h));
    ntiles = (uint64_t)tx * ty;
    if (n > ntiles)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0402", chunk, -1,
                         "TIDX: %u entries for %llu tiles", n, (unsigned long long)ntiles);
    rd->tiles = (tile_ref *)vdi__calloc(&c->a, n, sizeof *rd->tiles);
    if (!rd->tiles)
        return vdi__fail(c, VDI_ERR_NOMEM, "", chunk, -1, "TIDX: out of memory");
    for (i = 0; i < n; i++) {
        const unsigned char *e = p + VDI__TIDX_FIXED + (size_t)i * VDI__TIDX_ENTRY;
        tile_ref *t = &rd->tiles[i];
        t->index = vdi__rd32(e);
        t->supersegments = vdi__rd64(e + 8);
        t->offset = vdi__rd64(e + 16);
        if (t->index >= ntiles || (i > 0 && t->index <= rd->tiles[i - 1].index) ||
            vdi__rd32(e + 4) != 0)
            return vdi__fail(c, VDI_ERR_SIZE, "R-0402", chunk, -1,
                             "TIDX: entry %u (tile %u) out of range, out of order "
                             "or with a reserved field set", i, t->index);
        if (t->supersegments == 0)
            return vdi__fail(c, VDI_ERR_SIZE, "R-0408", chunk, -1,
                             "TIDX: tile %u is present with no supersegments", t->index);
        if (!vdi__add_u64(total, t->supersegments, &total))
            return vdi__fail(c, VDI_ERR_OVERFLOW, "R-0702", chunk, -1,
                             "TIDX: the supersegment counts overflow 64 bits");
    }
    rd->tile_count = n;
    if (total != rd->head.total)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0405", chunk, -1,
                         "TIDX: tiles hold %llu supersegments, the header says %llu",
                         (unsigned long long)total, (unsigned long long)rd->head.total);
    return VDI_OK;
}

/* spec §9.1: the 24-byte TILE header, checked against the index entry. */
static vdi_result parse_tile(vdi_reader *rd, const vdi__ctx *c, int64_t chunk,
                             uint32_t seen, uint64_t at, const unsigned char *p,
                             uint32_t len, uint64_t *unpacked_sum)
{
    tile_ref *t;
    uint32_t x0, y0, w, h;
    uint64_t pixels, lo, hi, nmin, unpacked, packed;
    int compression, filter;
    if (seen >= rd->tile_count || rd->tiles[seen].offset != at)
        return vdi__fail(c, VDI_ERR_CHUNK, "R-0403", chunk, -1,
                         "TILE chunk %u at offset %llu is not where the index "
                         "points", seen, (unsigned long long)at);
    t = &rd->tiles[seen];
    t->chunk = (uint32_t)chunk;
    if (len < VDI__TILE_HDR_LEN)
        return vdi__fail(c, VDI_ERR_CHUNK, "R-0109", chunk, -1,
                         "TILE: %u bytes, at least 24 needed", len);
    if (vdi__rd32(p) != t->index)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0404", chunk, -1,
                         "TILE: tile %u where the index says %u", vdi__rd32(p), t->index);
    compression = p[4];
    filter = p[5];
    unpacked = vdi__rd64(p + 8);
    packed = vdi__rd64(p + 16);
    if (compression > 1 || filter > 2 || vdi__rd16(p + 6) != 0)
        return vdi__fail(c, VDI_ERR_COMPRESSION, "R-0501", chunk, -1,
                         "TILE %u: compression %d / filter %d / reserved field unknown",
                         t->index, compression, filter);
    if (filter == 2 && rd->head.minor < 1)
        return vdi__fail(c, VDI_ERR_COMPRESSION, "R-0507", chunk, -1,
                         "TILE %u: filter 2 in a file of version %u.%u (it needs 1.1)",
                         t->index, rd->head.major, rd->head.minor);
    if (packed != (uint64_t)len - VDI__TILE_HDR_LEN)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0502", chunk, -1,
                         "TILE %u: packed length %llu, the chunk holds %u", t->index,
                         (unsigned long long)packed, len - VDI__TILE_HDR_LEN);
    if (compression == 0 && unpacked != packed)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0503", chunk, -1,
                         "TILE %u: stored, but unpacked %llu != packed %llu", t->index,
                         (unsigned long long)unpacked, (unsigned long long)packed);
    /* The limit comes first: a declared length past it is never
     * allocated or inflated (spec §12, compression bombs). */
    if (!vdi__add_u64(*unpacked_sum, unpacked, unpacked_sum))
        return vdi__fail(c, VDI_ERR_OVERFLOW, "R-0702", chunk, -1,
                         "TILE %u: unpacked lengths overflow 64 bits", t->index);
    if (*unpacked_sum > rd->lim.max_unpacked_bytes)
        return vdi__fail(c, VDI_ERR_LIMIT, "R-0703", chunk, -1,
                         "TILE %u: %llu unpacked bytes in all exceed the reader "
                         "limit %llu", t->index, (unsigned long long)*unpacked_sum,
                         (unsigned long long)rd->lim.max_unpacked_bytes);
    /* spec §9.2: the unpacked length is exact once the counts are known;
     * here it must at least lie in the range the index's count allows
     * (one non-empty list ... as many as there are pixels). */
    vdi__tile_rect(&rd->head.h, t->index, &x0, &y0, &w, &h);
    pixels = (uint64_t)w * h;
    nmin = t->supersegments < pixels ? t->supersegments : pixels;
    if (!vdi__tile_unpacked_len(rd->head.h.layout, pixels, t->supersegments, 1, &lo) ||
        !vdi__tile_unpacked_len(rd->head.h.layout, pixels, t->supersegments, nmin, &hi))
        return vdi__fail(c, VDI_ERR_OVERFLOW, "R-0702", chunk, -1,
                         "TILE %u: size computation overflows", t->index);
    if (unpacked < lo || unpacked > hi)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0407", chunk, -1,
                         "TILE %u: unpacked length %llu, %llu supersegments in %llu "
                         "lists need %llu..%llu", t->index,
                         (unsigned long long)unpacked,
                         (unsigned long long)t->supersegments,
                         (unsigned long long)pixels, (unsigned long long)lo,
                         (unsigned long long)hi);
    return VDI_OK;
}

/* The chunks the walk will list: their framing only (lengths against the
 * file's size), up to VEND, the first chunk that does not fit, or `max`
 * (the walk refuses the next, R-0708). The chunk list is allocated once at
 * this size, 32 bytes a chunk the file's bytes hold: it never grows, so
 * it never holds an old and a new copy (spec §12). */
static size_t count_chunks(const unsigned char *d, size_t size, uint32_t max)
{
    size_t pos = VDI__SIG_LEN, n = 0;
    while (n < max && size - pos >= 8) {
        uint32_t len = vdi__rd32(d + pos);
        if ((uint64_t)len + VDI__CHUNK_OVERHEAD > size - pos)
            break;
        n++;
        if (vdi__type_is(d + pos + 4, "VEND"))
            break;
        pos += (size_t)len + VDI__CHUNK_OVERHEAD;
    }
    return n;
}

static vdi_result add_chunk(vdi_reader *rd, const vdi__ctx *c, const unsigned char *type,
                            uint64_t at, uint64_t packed, uint64_t unpacked)
{
    vdi_chunk_info *ci;
    if (rd->chunk_count == rd->chunk_cap) /* count_chunks counted every one */
        return vdi__fail(c, VDI_ERR_ARG, "", -1, -1, "chunk list: more chunks than counted");
    ci = &rd->chunks[rd->chunk_count++];
    memcpy(ci->type, type, 4);
    ci->type[4] = '\0';
    ci->offset = at;
    ci->packed = packed;
    ci->unpacked = unpacked;
    return VDI_OK;
}

/* Walks every chunk (spec §3): framing, CRC (except TILE payloads, which
 * are checked when decoded so that region access stays cheap), order. */
static vdi_result walk(vdi_reader *rd, const vdi__ctx *c)
{
    const unsigned char *d = rd->data;
    size_t size = rd->size, pos = VDI__SIG_LEN;
    int64_t chunk = 0;
    int stage = 0, have_meta = 0;  /* 0: HEAD next, 1: before TIDX, 2: tiles */
    uint32_t tiles_seen = 0;
    uint64_t unpacked_sum = 0, packed_sum = 0;
    vdi_result r;

    if (size < VDI__SIG_LEN || memcmp(d, vdi__signature, VDI__SIG_LEN) != 0) {
        if (size < VDI__SIG_LEN && (size == 0 || memcmp(d, vdi__signature, size) == 0))
            return vdi__fail(c, VDI_ERR_TRUNCATED, "R-0102", -1, -1,
                             "file ends inside the signature (%zu bytes)", size);
        return vdi__fail(c, VDI_ERR_SIGNATURE, "R-0101", -1, -1,
                         "bad signature: not a .vdi file, or damaged by a "
                         "text-mode transfer");
    }
    rd->chunk_cap = count_chunks(d, size, rd->lim.max_chunks);
    rd->chunks = (vdi_chunk_info *)vdi__calloc(&c->a, rd->chunk_cap ? rd->chunk_cap : 1,
                                               sizeof *rd->chunks);
    if (!rd->chunks)
        return vdi__fail(c, VDI_ERR_NOMEM, "", -1, -1, "chunk list: out of memory");
    for (;; chunk++) {
        uint32_t len;
        const unsigned char *type, *payload;
        int critical;
        if (size - pos < 8)
            return vdi__fail(c, VDI_ERR_TRUNCATED, "R-0102", chunk, -1,
                             "file ends at byte %zu, before the VEND chunk", size);
        len = vdi__rd32(d + pos);
        type = d + pos + 4;
        payload = d + pos + 8;
        if ((uint64_t)len + VDI__CHUNK_OVERHEAD > size - pos)
            return vdi__fail(c, VDI_ERR_TRUNCATED, "R-0102", chunk, -1,
                             "chunk at byte %zu (%u payload bytes) runs past the "
                             "end of the file", pos, len);
        if ((uint64_t)chunk >= rd->lim.max_chunks)
            return vdi__fail(c, VDI_ERR_LIMIT, "R-0708", chunk, -1,
                             "chunk %lld at byte %zu: more than the reader limit of %u "
                             "chunks", (long long)chunk, pos, rd->lim.max_chunks);
        if (!is_letter(type[0]) || !is_letter(type[1]) || !is_letter(type[2]) ||
            !is_letter(type[3]))
            return vdi__fail(c, VDI_ERR_CHUNK, "R-0103", chunk, -1,
                             "chunk at byte %zu: type is not 4 ASCII letters", pos);
        critical = type[0] >= 'A' && type[0] <= 'Z';
        if (!vdi__type_is(type, "TILE") &&
            vdi__crc(type, payload, len) != vdi__rd32(payload + len))
            return vdi__fail(c, VDI_ERR_CRC, "R-0104", chunk, -1,
                             "%.4s chunk at byte %zu: CRC mismatch", type, pos);
        if (stage == 0 && !vdi__type_is(type, "HEAD"))
            return vdi__fail(c, VDI_ERR_CHUNK, "R-0106", chunk, -1,
                             "the first chunk is %.4s, not HEAD", type);
        if (vdi__type_is(type, "HEAD")) {
            if (stage != 0)
                return vdi__fail(c, VDI_ERR_CHUNK, "R-0106", chunk, -1,
                                 "a second HEAD chunk");
            if (len != VDI__HEAD_LEN)
                return vdi__fail(c, VDI_ERR_CHUNK, "R-0109", chunk, -1,
                                 "HEAD: %u bytes, must be %u", len, VDI__HEAD_LEN);
            r = vdi__head_decode(c, payload, &rd->lim, &rd->head);
            if (r != VDI_OK)
                return r;
            stage = 1;
        } else if (vdi__type_is(type, "meta")) {
            if (stage != 1 || have_meta)
                return vdi__fail(c, VDI_ERR_CHUNK, "R-0107", chunk, -1,
                                 "meta chunk after TIDX or twice");
            r = parse_meta(rd, c, chunk, payload, len);
            if (r != VDI_OK)
                return r;
            have_meta = 1;
        } else if (vdi__type_is(type, "TIDX")) {
            if (stage != 1)
                return vdi__fail(c, VDI_ERR_CHUNK, "R-0107", chunk, -1,
                                 "a second TIDX chunk");
            r = parse_tidx(rd, c, chunk, payload, len);
            if (r != VDI_OK)
                return r;
            stage = 2;
        } else if (vdi__type_is(type, "TILE")) {
            if (stage != 2)
                return vdi__fail(c, VDI_ERR_CHUNK, "R-0107", chunk, -1,
                                 "TILE chunk before TIDX");
            r = parse_tile(rd, c, chunk, tiles_seen, pos, payload, len, &unpacked_sum);
            if (r != VDI_OK)
                return r;
            packed_sum += len - VDI__TILE_HDR_LEN; /* R-0502; < the file's size */
            tiles_seen++;
        } else if (vdi__type_is(type, "VEND")) {
            if (stage != 2)
                return vdi__fail(c, VDI_ERR_CHUNK, "R-0107", chunk, -1,
                                 "VEND before TIDX");
            if (len != 0)
                return vdi__fail(c, VDI_ERR_CHUNK, "R-0109", chunk, -1,
                                 "VEND: %u bytes, must be empty", len);
            if (tiles_seen != rd->tile_count)
                return vdi__fail(c, VDI_ERR_CHUNK, "R-0403", chunk, -1,
                                 "%u TILE chunks, the index lists %u", tiles_seen,
                                 rd->tile_count);
            /* Every tile header is known before any tile inflates: the
             * time a file costs is bounded by its bytes (spec §12). */
            if (!vdi__inflate_ratio_ok(unpacked_sum, packed_sum, rd->lim.max_inflate_ratio))
                return vdi__fail(c, VDI_ERR_LIMIT, "R-0707", chunk, -1,
                                 "the tiles unpack to %llu bytes from %llu packed, more "
                                 "than %u x max(packed, 512 KiB) (the reader limit)",
                                 (unsigned long long)unpacked_sum,
                                 (unsigned long long)packed_sum, rd->lim.max_inflate_ratio);
        } else if (critical) {
            return vdi__fail(c, VDI_ERR_CHUNK, "R-0105", chunk, -1,
                             "unknown critical chunk %.4s", type);
        }
        /* An unknown ancillary chunk is skipped (spec §3.3). */
        r = add_chunk(rd, c, type, pos, len,
                      vdi__type_is(type, "TILE")
                          ? vdi__rd64(payload + 8) + VDI__TILE_HDR_LEN
                          : len);
        if (r != VDI_OK)
            return r;
        pos += (size_t)len + VDI__CHUNK_OVERHEAD;
        if (vdi__type_is(type, "VEND")) {
            if (pos != size)
                return vdi__fail(c, VDI_ERR_CHUNK, "R-0108", chunk, -1,
                                 "%zu bytes after the VEND chunk", size - pos);
            return VDI_OK;
        }
    }
}

vdi_result vdi_reader_open(const void *data, size_t size,
                           const vdi_read_options *opt, vdi_reader **out,
                           vdi_error *err)
{
    vdi__ctx c;
    vdi_reader *rd;
    vdi_result r;
    vdi__ctx_init(&c, err, opt ? opt->on_error : NULL, opt ? opt->user : NULL,
                  opt ? &opt->alloc : NULL);
    if (!out || (!data && size))
        return vdi__fail(&c, VDI_ERR_ARG, "", -1, -1, "no data or no output pointer");
    *out = NULL;
    rd = (vdi_reader *)vdi__calloc(&c.a, 1, sizeof *rd);
    if (!rd)
        return vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "out of memory");
    rd->ctx = c;
    rd->ctx.err = NULL;
    rd->inf.a = c.a;
    rd->fn = c.fn;
    rd->user = c.user;
    vdi__read_limits_resolve(&rd->lim, opt ? &opt->limits : NULL);
    rd->data = (const unsigned char *)data;
    rd->size = size;
    r = walk(rd, &c);
    if (r != VDI_OK) {
        vdi_reader_close(rd);
        return r;
    }
    *out = rd;
    return VDI_OK;
}

void vdi_reader_close(vdi_reader *rd)
{
    const vdi_allocator *a;
    size_t i;
    if (!rd)
        return;
    a = &rd->ctx.a;
    for (i = 0; i < rd->meta_count; i++) {
        vdi__free(a, rd->meta[i].key);
        vdi__free(a, rd->meta[i].value);
    }
    vdi__free(a, rd->meta);
    vdi__free(a, rd->chunks);
    vdi__free(a, rd->tiles);
    vdi__free(a, rd->raw);
    vdi__free(a, rd->counts);
    vdi__free(a, rd->q);
    vdi__inflater_end(&rd->inf);
    {
        vdi_allocator keep = *a;
        vdi__free(&keep, rd);
    }
}

const vdi_header *vdi_reader_header(const vdi_reader *rd) { return &rd->head.h; }
uint64_t vdi_reader_supersegments(const vdi_reader *rd) { return rd->head.total; }
uint32_t vdi_reader_max_per_list(const vdi_reader *rd) { return rd->head.max_per_list; }
size_t vdi_reader_meta_count(const vdi_reader *rd) { return rd->meta_count; }
uint32_t vdi_reader_tile_count(const vdi_reader *rd) { return rd->tile_count; }
size_t vdi_reader_chunk_count(const vdi_reader *rd) { return rd->chunk_count; }

const vdi_meta *vdi_reader_meta(const vdi_reader *rd, size_t i)
{
    return i < rd->meta_count ? &rd->meta[i] : NULL;
}

const vdi_chunk_info *vdi_reader_chunk(const vdi_reader *rd, size_t i)
{
    return i < rd->chunk_count ? &rd->chunks[i] : NULL;
}

vdi_result vdi_reader_tile_info(const vdi_reader *rd, uint32_t i,
                                vdi_tile_info *info)
{
    const tile_ref *t;
    if (!rd || !info || i >= rd->tile_count)
        return VDI_ERR_ARG;
    t = &rd->tiles[i];
    info->index = t->index;
    vdi__tile_rect(&rd->head.h, t->index, &info->x0, &info->y0, &info->w, &info->h);
    info->supersegments = t->supersegments;
    return VDI_OK;
}

/* The context of one call on an open reader: its allocator and callback,
 * the caller's error struct (cleared). */
static void call_ctx(const vdi_reader *rd, vdi_error *err, vdi__ctx *c)
{
    *c = rd->ctx;
    c->err = err;
    c->fn = rd->fn;
    c->user = rd->user;
    if (err) {
        memset(err, 0, sizeof *err);
        err->chunk = err->pixel = -1;
    }
}

/* Tile i's CRC, then its bytes inflated into rd->raw (or in place when
 * stored), checked and opened for reading in place (vdi__tile_open). */
static vdi_result tile_open(vdi_reader *rd, uint32_t i, vdi__ctx *c, vdi_error *err,
                            vdi_tile_info *info, vdi__tile_cur *cur)
{
    const tile_ref *t;
    const unsigned char *chunk, *hdr, *packed, *src;
    uint64_t unpacked;
    vdi_result r;
    call_ctx(rd, err, c);
    if (i >= rd->tile_count)
        return vdi__fail(c, VDI_ERR_ARG, "", -1, -1, "tile %u of %u", i, rd->tile_count);
    t = &rd->tiles[i];
    chunk = rd->data + t->offset;
    hdr = chunk + 8;                 /* checked by parse_tile */
    packed = hdr + VDI__TILE_HDR_LEN;
    unpacked = vdi__rd64(hdr + 8);
    /* CRC over type + payload (spec §3.2), deferred from the walk. */
    if (vdi__crc(chunk + 4, chunk + 8, vdi__rd32(chunk)) !=
        vdi__rd32(chunk + 8 + vdi__rd32(chunk)))
        return vdi__fail(c, VDI_ERR_CRC, "R-0104", t->chunk, -1,
                         "TILE %u: CRC mismatch", t->index);
    vdi_reader_tile_info(rd, i, info);
    if (hdr[4] == 1) {
        r = vdi__inflate_exact(c, &rd->inf, t->chunk, packed, vdi__rd64(hdr + 16), &rd->raw,
                               &rd->raw_cap, unpacked);
        if (r != VDI_OK)
            return r;
        src = rd->raw;
    } else {
        src = packed;
    }
    return vdi__tile_open(c, t->chunk, rd->head.h.layout, hdr[5], src, unpacked,
                          info->w, (uint64_t)info->w * info->h, t->supersegments,
                          rd->head.max_per_list, cur);
}

/* Tile i's counts and codes, from its cursor at the first list, into
 * reader-owned memory (tile->info already filled). */
static vdi_result tile_expand(vdi_reader *rd, uint32_t i, vdi__ctx *c, vdi__tile_cur *cur,
                              vdi_tile *tile)
{
    uint64_t p, s = 0;
    uint32_t e;
    if (!grow(&c->a, (void **)&rd->counts, &rd->counts_cap, cur->pixels, sizeof *rd->counts) ||
        !grow(&c->a, (void **)&rd->q, &rd->q_cap, cur->n, sizeof *rd->q))
        return vdi__fail(c, VDI_ERR_NOMEM, "", rd->tiles[i].chunk, -1,
                         "TILE %u: out of memory", tile->info.index);
    for (p = 0; p < cur->pixels; p++) {
        rd->counts[p] = vdi__tile_list(cur);
        for (e = 0; e < rd->counts[p]; e++)
            vdi__tile_seg(cur, &rd->q[s++]);
    }
    tile->counts = rd->counts;
    tile->qseg = rd->q;
    return VDI_OK;
}

vdi_result vdi_reader_decode_tile(vdi_reader *rd, uint32_t i, vdi_tile *tile,
                                  vdi_error *err)
{
    vdi__ctx c;
    vdi__tile_cur cur;
    vdi_result r;
    if (!rd || !tile)
        return VDI_ERR_ARG;
    r = tile_open(rd, i, &c, err, &tile->info, &cur);
    return r == VDI_OK ? tile_expand(rd, i, &c, &cur, tile) : r;
}

vdi_result vdi_reader_check_tile(vdi_reader *rd, uint32_t i, vdi_tile_info *info,
                                 uint64_t *nonempty, vdi_error *err)
{
    vdi__ctx c;
    vdi__tile_cur cur;
    vdi_result r;
    if (!rd || !info || !nonempty)
        return VDI_ERR_ARG;
    r = tile_open(rd, i, &c, err, info, &cur);
    *nonempty = r == VDI_OK ? cur.nonempty : 0;
    return r;
}

/* ---- whole-file reading ------------------------------------------------ */

/* Appends n elements of `size` bytes (src NULL: leaves them for the caller
 * to fill) to a growing array whose capacity doubles, so that an array built
 * from decoded tiles follows the data. */
static int append(const vdi_allocator *a, void **p, size_t *len, size_t *cap,
                  const void *src, size_t n, size_t size)
{
    if (n > *cap - *len) {
        uint64_t want = (uint64_t)*cap * 2, bytes;
        void *q;
        if (want < (uint64_t)*len + n)
            want = (uint64_t)*len + n;
        if (want < 64)
            want = 64;
        if (!vdi__mul_u64(want, size, &bytes) || bytes > SIZE_MAX)
            return 0;
        q = *p ? a->realloc(a->user, *p, (size_t)bytes) : vdi__malloc(a, (size_t)bytes);
        if (!q)
            return 0;
        *p = q;
        *cap = (size_t)want;
    }
    if (n && src)
        memcpy((unsigned char *)*p + *len * size, src, n * size);
    *len += n;
    return 1;
}

/* R-0406 after the tiles (spec §13), then R-0702 for the offsets table. */
static vdi_result after_tiles(const vdi__ctx *c, const vdi_reader *rd, uint64_t maxlen)
{
    const vdi_header *h = &rd->head.h;
    if (maxlen != rd->head.max_per_list)
        return vdi__fail(c, VDI_ERR_SIZE, "R-0406", 0, -1,
                         "the longest list has %llu supersegments, the header says %u",
                         (unsigned long long)maxlen, rd->head.max_per_list);
    if (!vdi__offsets_fit((uint64_t)h->width * h->height))
        return vdi__fail(c, VDI_ERR_OVERFLOW, "R-0702", -1, -1,
                         "image of %ux%u: its offsets table overflows", h->width, h->height);
    return VDI_OK;
}

/* Memory: nothing is sized from HEAD's totals. Pass 1 decodes each tile
 * and appends its codes and its counts (u16) to arrays that grow with the
 * decoded data; only once every tile has decoded are the offsets table
 * (8 bytes a pixel, which the model holds) and the codes in raster order
 * allocated. */
vdi_result vdi_read_memory(const void *data, size_t size,
                           const vdi_read_options *opt, vdi_image **out,
                           vdi_error *err)
{
    vdi__ctx c;
    vdi_reader *rd = NULL;
    vdi_image *img = NULL;
    vdi_qsegment *tmp = NULL;
    uint16_t *cnt = NULL;
    size_t tmp_len = 0, tmp_cap = 0, cnt_len = 0, cnt_cap = 0;
    uint64_t pixels, p, maxlen = 0, s = 0;
    uint32_t i;
    vdi_result r;

    vdi__ctx_init(&c, err, opt ? opt->on_error : NULL, opt ? opt->user : NULL,
                  opt ? &opt->alloc : NULL);
    if (!out)
        return vdi__fail(&c, VDI_ERR_ARG, "", -1, -1, "no output pointer");
    *out = NULL;
    r = vdi_reader_open(data, size, opt, &rd, err);
    if (r != VDI_OK)
        return r;
    /* Pass 1: every tile's codes (tile order) and counts (tile order, each
     * tile row-major). */
    for (i = 0; i < rd->tile_count; i++) {
        vdi_tile t;
        uint64_t k, n;
        r = vdi_reader_decode_tile(rd, i, &t, err);
        if (r != VDI_OK)
            goto fail;
        n = (uint64_t)t.info.w * t.info.h;
        if (!append(&c.a, (void **)&tmp, &tmp_len, &tmp_cap, t.qseg,
                    (size_t)t.info.supersegments, sizeof *tmp) ||
            !append(&c.a, (void **)&cnt, &cnt_len, &cnt_cap, NULL, (size_t)n, sizeof *cnt)) {
            r = vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "out of memory after %llu "
                          "supersegments", (unsigned long long)tmp_len);
            goto fail;
        }
        for (k = 0; k < n; k++) {
            cnt[cnt_len - n + k] = (uint16_t)t.counts[k]; /* <= 65535 (R-0406) */
            if (t.counts[k] > maxlen)
                maxlen = t.counts[k];
        }
    }
    r = after_tiles(&c, rd, maxlen);
    if (r != VDI_OK)
        goto fail;
    r = vdi_image_create(&rd->head.h, &c.a, &img);
    if (r == VDI_OK)
        r = vdi_image_alloc(img, rd->head.total, 0, 1);
    if (r != VDI_OK) {
        r = vdi__fail(&c, r, "", -1, -1, "image of %ux%u, %llu supersegments: %s",
                      rd->head.h.width, rd->head.h.height,
                      (unsigned long long)rd->head.total, vdi_result_string(r));
        goto fail;
    }
    img->h.layout = rd->head.h.layout;
    pixels = (uint64_t)img->h.width * img->h.height;
    /* Counts to offsets[p + 1], then their running sum. */
    for (i = 0, s = 0; i < rd->tile_count; i++) {
        vdi_tile_info ti;
        uint32_t x, y;
        vdi_reader_tile_info(rd, i, &ti);
        for (y = 0; y < ti.h; y++)
            for (x = 0; x < ti.w; x++)
                img->offsets[(uint64_t)(ti.y0 + y) * img->h.width + ti.x0 + x + 1] = cnt[s++];
    }
    for (p = 0; p < pixels; p++)
        img->offsets[p + 1] += img->offsets[p];
    /* Pass 2: scatter each tile's lists to their raster-order places. */
    for (i = 0, s = 0; i < rd->tile_count; i++) {
        vdi_tile_info ti;
        uint32_t x, y;
        vdi_reader_tile_info(rd, i, &ti);
        for (y = 0; y < ti.h; y++)
            for (x = 0; x < ti.w; x++) {
                uint64_t pix = (uint64_t)(ti.y0 + y) * img->h.width + ti.x0 + x;
                uint64_t n = img->offsets[pix + 1] - img->offsets[pix];
                if (n)
                    memcpy(img->qseg + img->offsets[pix], tmp + s, (size_t)n * sizeof *tmp);
                s += n;
            }
    }
    /* The pairs move to the image (same allocator, keys already unique):
     * no copy, no search. */
    img->meta = rd->meta;
    img->meta_count = rd->meta_count;
    rd->meta = NULL;
    rd->meta_count = 0;
    if (opt && opt->want_float) {
        r = vdi_image_dequantize(img);
        if (r != VDI_OK) {
            r = vdi__fail(&c, r, "", -1, -1, "dequantize: %s", vdi_result_string(r));
            goto fail;
        }
    }
    vdi__free(&c.a, tmp);
    vdi__free(&c.a, cnt);
    vdi_reader_close(rd);
    *out = img;
    return VDI_OK;
fail:
    vdi__free(&c.a, tmp);
    vdi__free(&c.a, cnt);
    vdi_image_destroy(img);
    vdi_reader_close(rd);
    return r;
}

/* Reads a whole file through the allocator (no size from the file system
 * is trusted: the buffer grows as bytes arrive). */
static vdi_result slurp(const vdi__ctx *c, const char *path, unsigned char **data,
                        size_t *size)
{
    FILE *f = fopen(path, "rb");
    vdi__buf b;
    memset(&b, 0, sizeof b);
    b.a = c->a;
    *data = NULL;
    *size = 0;
    if (!f)
        return vdi__fail(c, VDI_ERR_IO, "", -1, -1, "cannot open %s", path);
    for (;;) {
        size_t got;
        if (!vdi__buf_reserve(&b, 65536)) {
            fclose(f);
            vdi__buf_free(&b);
            return vdi__fail(c, VDI_ERR_NOMEM, "", -1, -1, "%s: out of memory", path);
        }
        got = fread(b.p + b.len, 1, b.cap - b.len, f);
        b.len += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        fclose(f);
        vdi__buf_free(&b);
        return vdi__fail(c, VDI_ERR_IO, "", -1, -1, "read error on %s", path);
    }
    fclose(f);
    *data = b.p;
    *size = b.len;
    return VDI_OK;
}

vdi_result vdi_read_path(const char *path, const vdi_read_options *opt,
                         vdi_image **out, vdi_error *err)
{
    vdi__ctx c;
    unsigned char *data;
    size_t size;
    vdi_result r;
    vdi__ctx_init(&c, err, opt ? opt->on_error : NULL, opt ? opt->user : NULL,
                  opt ? &opt->alloc : NULL);
    if (!path || !out)
        return vdi__fail(&c, VDI_ERR_ARG, "", -1, -1, "no path or no output pointer");
    r = slurp(&c, path, &data, &size);
    if (r != VDI_OK)
        return r;
    r = vdi_read_memory(data, size, opt, out, err);
    vdi__free(&c.a, data);
    return r;
}

/* Streams tile by tile (spec §13's order): each tile's decode and lists,
 * R-0406 and R-0702, the header's semantics, then the first broken list
 * in pixel order. No image is built: memory is the reader's tables and one
 * tile's inflated bytes (vdi.h). A tile's lists are checked in one pass
 * over its depth bytes (vdi__tile_first_bad_list); only a broken list is
 * decoded, to name its supersegment. With fn (vdi_validate_decode), each
 * tile is also decoded from the same inflated bytes and handed to fn. */
static vdi_result validate(vdi_reader *rd, vdi_tile_fn fn, void *user, uint64_t *nonempty,
                           vdi_error *err)
{
    vdi__ctx c;
    vdi_header h;
    vdi_qsegment bad[2];
    uint64_t maxlen = 0, bad_pixel = UINT64_MAX, bad_e = 0, lists = 0;
    uint32_t i;
    vdi_result r = VDI_OK;

    if (!rd)
        return VDI_ERR_ARG;
    call_ctx(rd, err, &c);
    for (i = 0; i < rd->tile_count; i++) {
        vdi_tile_info ti;
        vdi__tile_cur cur;
        uint64_t k, pix;
        r = tile_open(rd, i, &c, err, &ti, &cur);
        if (r != VDI_OK)
            break;
        lists += cur.nonempty;
        if (cur.longest > maxlen)
            maxlen = cur.longest;
        /* Tile-local row-major order is pixel order within the tile, so
         * the tile's first broken list is its lowest pixel index. */
        k = vdi__tile_first_bad_list(&cur);
        if (k == cur.pixels) {
            vdi_tile t;
            /* the tile, once, while no list is broken (then the verdict is
             * an error whatever the tiles after it hold) */
            if (!fn || bad_pixel != UINT64_MAX)
                continue;
            t.info = ti;
            r = tile_expand(rd, i, &c, &cur, &t);
            if (r == VDI_OK)
                r = fn(user, &t);
            if (r != VDI_OK)
                break;
            continue;
        }
        pix = (uint64_t)(ti.y0 + k / ti.w) * rd->head.h.width + ti.x0 + k % ti.w;
        if (pix < bad_pixel) {
            vdi_qsegment prev, q;
            uint32_t len, e;
            vdi__tile_seek(&cur, k);
            len = vdi__tile_list(&cur);
            for (e = 0; e < len; e++, prev = q) {
                vdi__tile_seg(&cur, &q);
                if (vdi__seg_bad(e ? &prev : NULL, &q))
                    break;
            }
            bad_pixel = pix;
            bad_e = e;
            bad[0] = e ? prev : q;
            bad[1] = q;
        }
    }
    if (r == VDI_OK)
        r = after_tiles(&c, rd, maxlen);
    if (r == VDI_OK) {
        h = rd->head.h;
        r = vdi__header_check(&c, &h);
    }
    if (r == VDI_OK && bad_pixel != UINT64_MAX)
        r = vdi__list_fail(&c, &bad[0], &bad[1], bad_e, bad_pixel);
    if (nonempty)
        *nonempty = r == VDI_OK ? lists : 0;
    return r;
}

vdi_result vdi_validate_reader(vdi_reader *rd, uint64_t *nonempty, vdi_error *err)
{
    return validate(rd, NULL, NULL, nonempty, err);
}

vdi_result vdi_validate_decode(vdi_reader *rd, vdi_tile_fn fn, void *user, vdi_error *err)
{
    return fn ? validate(rd, fn, user, NULL, err) : VDI_ERR_ARG;
}

vdi_result vdi_validate_memory(const void *data, size_t size,
                               const vdi_read_options *opt, vdi_error *err)
{
    vdi_reader *rd = NULL;
    vdi_result r = vdi_reader_open(data, size, opt, &rd, err);
    if (r == VDI_OK)
        r = vdi_validate_reader(rd, NULL, err);
    vdi_reader_close(rd);
    return r;
}
