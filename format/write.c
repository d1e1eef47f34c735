/* write.c — the writer (spec §3–§10): picks the smallest lossless layout,
 * encodes every present tile with the filter that deflates smallest (chosen
 * by an estimate, tile.c; stored when zlib does not shrink), marks the file
 * version 1.1 when a tile uses filter 2, and writes to
 * memory, a FILE* or a path through a temporary file that is renamed on
 * success. */
#include "internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* spec §5.4: GREY when r == g == b everywhere, CONTIGUOUS when every list's
 * back[i] == front[i + 1]; both are exact, as codes. */
static uint32_t pick_layout(const vdi_image *img, const vdi_qsegment *q,
                            uint64_t pixels)
{
    uint32_t layout = VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS;
    uint64_t p, e;
    for (p = 0; p < pixels && layout; p++)
        for (e = img->offsets[p]; e < img->offsets[p + 1]; e++) {
            if (q[e].r != q[e].g || q[e].r != q[e].b)
                layout &= ~VDI_LAYOUT_GREY;
            if (e + 1 < img->offsets[p + 1] && q[e].back != q[e + 1].front)
                layout &= ~VDI_LAYOUT_CONTIGUOUS;
        }
    return layout;
}

static vdi_result put_meta(const vdi__ctx *c, const vdi_image *img,
                           const vdi_limits *lim, vdi__buf *out)
{
    vdi__buf m;
    size_t i;
    int ok = 1;
    memset(&m, 0, sizeof m);
    m.a = c->a;
    ok = vdi__buf_reserve(&m, 4);
    if (ok) {
        vdi__wr32(m.p, (uint32_t)img->meta_count);
        m.len = 4;
    }
    for (i = 0; ok && i < img->meta_count; i++) {
        size_t kl = strlen(img->meta[i].key), vl = strlen(img->meta[i].value);
        if (kl > UINT32_MAX || vl > UINT32_MAX ||
            !vdi__buf_reserve(&m, 8 + kl + vl)) {
            ok = 0;
            break;
        }
        vdi__wr32(m.p + m.len, (uint32_t)kl);
        memcpy(m.p + m.len + 4, img->meta[i].key, kl);
        m.len += 4 + kl;
        vdi__wr32(m.p + m.len, (uint32_t)vl);
        memcpy(m.p + m.len + 4, img->meta[i].value, vl);
        m.len += 4 + vl;
    }
    if (ok && m.len > lim->max_meta_bytes) {
        size_t len = m.len;
        vdi__buf_free(&m);
        return vdi__fail(c, VDI_ERR_LIMIT, "R-0706", -1, -1,
                         "meta: %zu bytes exceed the reader limit %u", len,
                         lim->max_meta_bytes);
    }
    ok = ok && vdi__buf_chunk(out, "meta", m.p, m.len);
    vdi__buf_free(&m);
    return ok ? VDI_OK : vdi__fail(c, VDI_ERR_NOMEM, "", -1, -1, "meta: out of memory");
}

vdi_result vdi__write_buf(const vdi_image *img, const vdi_write_options *opt,
                          int check, vdi__buf *out, vdi_error *err)
{
    vdi__ctx c;
    vdi__head hd;
    vdi_limits lim;
    uint64_t unpacked_sum = 0, packed_sum = 0;
    vdi_qsegment *own = NULL;
    const vdi_qsegment *q;
    uint64_t pixels, p, maxlen = 0, *tile_n = NULL;
    uint32_t ntiles, t, present = 0, k;
    size_t tidx_at;
    int level, filter2 = 0;
    vdi__buf tb;
    vdi__deflater zd;
    unsigned char head[VDI__HEAD_LEN];
    vdi_result r;

    vdi__ctx_init(&c, err, opt ? opt->on_error : NULL, opt ? opt->user : NULL,
                  opt && opt->alloc.alloc ? &opt->alloc : (img ? &img->alloc : NULL));
    memset(&tb, 0, sizeof tb);
    tb.a = c.a;
    memset(&zd, 0, sizeof zd);
    zd.a = c.a;
    out->a = c.a;
    if (!img || !img->offsets || (img->count && !img->qseg && !img->seg))
        return vdi__fail(&c, VDI_ERR_ARG, "", -1, -1, "no image or no segments");
    level = opt ? opt->level : 0;
    if (level == 0)
        level = 6;
    if (level != VDI_LEVEL_STORE && (level < 1 || level > 9))
        return vdi__fail(&c, VDI_ERR_ARG, "", -1, -1, "zlib level %d outside 1..9", level);
    zd.level = level;
    memset(&hd, 0, sizeof hd);
    hd.h = img->h;
    if (vdi_header_resolve(&hd.h) != VDI_OK)
        return vdi__fail(&c, VDI_ERR_HEADER, "R-0202", 0, -1, "image size %ux%u is empty",
                         img->h.width, img->h.height);
    if (hd.h.tile_width > 4096 || hd.h.tile_height > 4096)
        return vdi__fail(&c, VDI_ERR_HEADER, "R-0203", 0, -1,
                         "tile size %ux%u outside 1..4096", hd.h.tile_width,
                         hd.h.tile_height);
    pixels = (uint64_t)hd.h.width * hd.h.height;
    /* Offsets must describe the segment arrays before anything is read
     * through them (memory safety, even when the semantic check is off). */
    r = vdi__offsets_check(&c, img, pixels);
    if (r != VDI_OK)
        return r;
    q = img->qseg;
    if (!q && img->count) {
        vdi_image tmp = *img;
        tmp.qseg = NULL;
        r = vdi_image_quantize(&tmp);
        if (r != VDI_OK)
            return vdi__fail(&c, r, "", -1, -1, "quantize: %s", vdi_result_string(r));
        own = tmp.qseg;
        q = own;
    }
    if (check) {
        vdi_image tmp = *img;
        tmp.qseg = (vdi_qsegment *)q;
        tmp.h = hd.h;
        tmp.h.layout = 0;
        vdi_error local, *e = err ? err : &local;
        r = vdi_validate(&tmp, e);
        if (r != VDI_OK) {
            if (c.fn)
                c.fn(c.user, e);
            goto done;
        }
    }
    hd.major = VDI_VERSION_MAJOR;
    hd.minor = 0; /* 1 once a tile uses filter 2, below */
    hd.h.layout = pick_layout(img, q, pixels);
    hd.total = img->count;
    for (p = 0; p < pixels; p++)
        if (img->offsets[p + 1] - img->offsets[p] > maxlen)
            maxlen = img->offsets[p + 1] - img->offsets[p];
    hd.max_per_list = (uint32_t)maxlen;
    /* spec §12: the reader's limits, checked here so that the writer never
     * writes what its reader refuses (check == 0 is the conformance
     * generator, which writes such files on purpose). */
    vdi__read_limits_resolve(&lim, opt ? &opt->limits : NULL);
    if (!check) {
        vdi_limits_max(&lim);
    } else if (hd.h.width > lim.max_width || hd.h.height > lim.max_height ||
               pixels > lim.max_pixels) {
        r = vdi__fail(&c, VDI_ERR_LIMIT, "R-0701", 0, -1,
                      "image %ux%u (%llu pixels) exceeds the reader limit %ux%u, "
                      "%llu pixels", hd.h.width, hd.h.height, (unsigned long long)pixels,
                      lim.max_width, lim.max_height, (unsigned long long)lim.max_pixels);
        goto done;
    } else if (hd.total > lim.max_supersegments) {
        r = vdi__fail(&c, VDI_ERR_LIMIT, "R-0704", 0, -1,
                      "%llu supersegments exceed the reader limit %llu",
                      (unsigned long long)hd.total,
                      (unsigned long long)lim.max_supersegments);
        goto done;
    } else if (hd.max_per_list > lim.max_per_list) {
        r = vdi__fail(&c, VDI_ERR_LIMIT, "R-0705", 0, -1,
                      "a list of %u supersegments exceeds the reader limit %u",
                      hd.max_per_list, lim.max_per_list);
        goto done;
    }

    /* Supersegments per tile decide which tiles are present (spec §8).
     * Tile indices are u32 and TIDX must fit a chunk: check both. */
    {
        uint64_t nt = (uint64_t)vdi__tiles_x(&hd.h) * vdi__tiles_y(&hd.h);
        if (nt > UINT32_MAX) {
            r = vdi__fail(&c, VDI_ERR_OVERFLOW, "R-0702", -1, -1,
                          "%llu tiles: tile indices do not fit 32 bits; use larger tiles",
                          (unsigned long long)nt);
            goto done;
        }
        ntiles = (uint32_t)nt;
    }
    tile_n = (uint64_t *)vdi__calloc(&c.a, ntiles, sizeof *tile_n);
    if (!tile_n) {
        r = vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "out of memory");
        goto done;
    }
    for (p = 0; p < pixels; p++) {
        uint32_t x = (uint32_t)(p % hd.h.width), y = (uint32_t)(p / hd.h.width);
        tile_n[(y / hd.h.tile_height) * vdi__tiles_x(&hd.h) + x / hd.h.tile_width] +=
            img->offsets[p + 1] - img->offsets[p];
    }
    for (t = 0; t < ntiles; t++)
        present += tile_n[t] != 0;
    /* HEAD, meta, TIDX, the tiles, VEND */
    if ((uint64_t)present + 3 + (img->meta_count && !(opt && opt->no_meta)) >
        lim.max_chunks) {
        r = vdi__fail(&c, VDI_ERR_LIMIT, "R-0708", -1, -1,
                      "%u tiles make more than the reader limit of %u chunks", present,
                      lim.max_chunks);
        goto done;
    }
    if (present > (UINT32_MAX - VDI__TIDX_FIXED) / VDI__TIDX_ENTRY ||
        (uint64_t)present * VDI__TIDX_ENTRY > SIZE_MAX / 2) {
        r = vdi__fail(&c, VDI_ERR_OVERFLOW, "R-0702", -1, -1,
                      "%u present tiles do not fit one TIDX chunk", present);
        goto done;
    }

    vdi__head_encode(&hd, head);
    if (!vdi__buf_reserve(out, VDI__SIG_LEN)) {
        r = vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "out of memory");
        goto done;
    }
    memcpy(out->p + out->len, vdi__signature, VDI__SIG_LEN);
    out->len += VDI__SIG_LEN;
    if (!vdi__buf_chunk(out, "HEAD", head, VDI__HEAD_LEN)) {
        r = vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "out of memory");
        goto done;
    }
    if (img->meta_count && !(opt && opt->no_meta)) {
        r = put_meta(&c, img, &lim, out);
        if (r != VDI_OK)
            goto done;
    }
    /* TIDX is written with zero entries first and filled in once the tile
     * chunks' offsets are known; its size is known now. */
    tidx_at = out->len;
    if (!vdi__buf_reserve(out, VDI__TIDX_FIXED + (size_t)present * VDI__TIDX_ENTRY +
                                   VDI__CHUNK_OVERHEAD)) {
        r = vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "out of memory");
        goto done;
    }
    memset(out->p + out->len, 0, VDI__TIDX_FIXED + (size_t)present * VDI__TIDX_ENTRY);
    vdi__buf_chunk(out, "TIDX", out->p + out->len,
                   VDI__TIDX_FIXED + (size_t)present * VDI__TIDX_ENTRY);
    {
        unsigned char *e = out->p + tidx_at + 8;
        vdi__wr32(e, vdi__tiles_x(&hd.h));
        vdi__wr32(e + 4, vdi__tiles_y(&hd.h));
        vdi__wr32(e + 8, present);
    }
    for (t = 0, k = 0; t < ntiles; t++) {
        unsigned char *e;
        size_t at = out->len;
        if (!tile_n[t])
            continue;
        tb.len = 0;
        r = vdi__tile_encode(&c, &hd.h, hd.h.layout, t,
                              level == VDI_LEVEL_STORE ? NULL : &zd,
                              opt && opt->format_1_0 ? 2 : 3, img->offsets, q, &tb);
        if (r != VDI_OK)
            goto done;
        filter2 |= tb.p[5] == 2;
        if (!vdi__add_u64(unpacked_sum, vdi__rd64(tb.p + 8), &unpacked_sum) ||
            unpacked_sum > lim.max_unpacked_bytes) {
            r = vdi__fail(&c, VDI_ERR_LIMIT, "R-0703", -1, -1,
                          "tile %u: the tiles' unpacked bytes exceed the reader "
                          "limit %llu", t, (unsigned long long)lim.max_unpacked_bytes);
            goto done;
        }
        packed_sum += tb.len - VDI__TILE_HDR_LEN;
        if (!vdi__buf_chunk(out, "TILE", tb.p, tb.len)) {
            r = vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "out of memory");
            goto done;
        }
        e = out->p + tidx_at + 8 + VDI__TIDX_FIXED + (size_t)k * VDI__TIDX_ENTRY;
        vdi__wr32(e, t);
        vdi__wr32(e + 4, 0);
        vdi__wr64(e + 8, tile_n[t]);
        vdi__wr64(e + 16, (uint64_t)at);
        k++;
    }
    if (!vdi__inflate_ratio_ok(unpacked_sum, packed_sum, lim.max_inflate_ratio)) {
        r = vdi__fail(&c, VDI_ERR_LIMIT, "R-0707", -1, -1,
                      "the tiles unpack to %llu bytes from %llu packed, more than %u x "
                      "max(packed, 512 KiB) (the reader limit)", (unsigned long long)unpacked_sum,
                      (unsigned long long)packed_sum, lim.max_inflate_ratio);
        goto done;
    }
    {
        uint32_t len = VDI__TIDX_FIXED + present * VDI__TIDX_ENTRY;
        unsigned char *ch = out->p + tidx_at;
        vdi__wr32(ch + 8 + len, vdi__crc(ch + 4, ch + 8, len));
    }
    /* spec §4.2: version 1.1 only when a tile uses filter 2, so that a file
     * without one stays a 1.0 file, byte for byte, for 1.0 readers. */
    if (filter2) {
        unsigned char *ch = out->p + VDI__SIG_LEN;
        hd.minor = 1;
        vdi__head_encode(&hd, ch + 8);
        vdi__wr32(ch + 8 + VDI__HEAD_LEN, vdi__crc(ch + 4, ch + 8, VDI__HEAD_LEN));
    }
    if (!vdi__buf_chunk(out, "VEND", NULL, 0)) {
        r = vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "out of memory");
        goto done;
    }
    r = VDI_OK;
done:
    vdi__deflater_end(&zd);
    vdi__free(&c.a, own);
    vdi__free(&c.a, tile_n);
    vdi__buf_free(&tb);
    if (r != VDI_OK)
        vdi__buf_free(out);
    return r;
}

vdi_result vdi_write_size(const vdi_image *img, const vdi_write_options *opt,
                          size_t *size, vdi_error *err)
{
    vdi__buf b;
    vdi_result r;
    memset(&b, 0, sizeof b);
    if (!size)
        return VDI_ERR_ARG;
    r = vdi__write_buf(img, opt, 1, &b, err);
    *size = r == VDI_OK ? b.len : 0;
    vdi__buf_free(&b);
    return r;
}

vdi_result vdi_write_memory(const vdi_image *img, const vdi_write_options *opt,
                            void *buf, size_t cap, size_t *written,
                            vdi_error *err)
{
    vdi__buf b;
    vdi_result r;
    memset(&b, 0, sizeof b);
    if (written)
        *written = 0;
    if (!buf && cap)
        return VDI_ERR_ARG;
    r = vdi__write_buf(img, opt, 1, &b, err);
    if (r != VDI_OK)
        return r;
    if (b.len > cap) {
        vdi__ctx c;
        vdi__ctx_init(&c, err, opt ? opt->on_error : NULL, opt ? opt->user : NULL, NULL);
        if (written)
            *written = b.len;
        r = vdi__fail(&c, VDI_ERR_BUFFER, "", -1, -1,
                      "the file needs %zu bytes, the buffer holds %zu", b.len, cap);
        vdi__buf_free(&b);
        return r;
    }
    memcpy(buf, b.p, b.len);
    if (written)
        *written = b.len;
    vdi__buf_free(&b);
    return VDI_OK;
}

vdi_result vdi_write_file(const vdi_image *img, const vdi_write_options *opt,
                          FILE *f, vdi_error *err)
{
    vdi__buf b;
    vdi__ctx c;
    vdi_result r;
    memset(&b, 0, sizeof b);
    vdi__ctx_init(&c, err, opt ? opt->on_error : NULL, opt ? opt->user : NULL, NULL);
    if (!f)
        return vdi__fail(&c, VDI_ERR_ARG, "", -1, -1, "no FILE");
    r = vdi__write_buf(img, opt, 1, &b, err);
    if (r != VDI_OK)
        return r;
    if (fwrite(b.p, 1, b.len, f) != b.len || fflush(f) != 0)
        r = vdi__fail(&c, VDI_ERR_IO, "", -1, -1, "write failed: %s", strerror(errno));
    vdi__buf_free(&b);
    return r;
}

/* Creates tmp = path + ".XXXXXX" (n = strlen(path); tmp has room for 8
 * more bytes) with O_EXCL and mode 0666, so that the umask applies, unlike
 * mkstemp's 0600. The six characters come from the process id, the time
 * and a counter; O_EXCL makes a collision a retry, not a clobber. */
static int open_temp(char *tmp, size_t n)
{
    static const char digits[] = "abcdefghijklmnopqrstuvwxyz0123456789";
    static unsigned counter;
    uint64_t seed = (uint64_t)getpid() * 2654435761u ^ (uint64_t)time(NULL) << 20;
    int attempt, i, fd = -1;
    for (attempt = 0; attempt < 100; attempt++) {
        uint64_t v = seed ^ ((uint64_t)++counter * 0x9E3779B97F4A7C15ull);
        tmp[n] = '.';
        for (i = 0; i < 6; i++, v /= 36)
            tmp[n + 1 + i] = digits[v % 36];
        tmp[n + 7] = '\0';
        fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
        if (fd >= 0 || errno != EEXIST)
            return fd;
    }
    return fd;
}

vdi_result vdi_write_path(const vdi_image *img, const vdi_write_options *opt,
                          const char *path, vdi_error *err)
{
    vdi__ctx c;
    vdi__buf b;
    char *tmp;
    size_t n;
    int fd;
    FILE *f;
    struct stat st;
    vdi_result r;

    memset(&b, 0, sizeof b);
    vdi__ctx_init(&c, err, opt ? opt->on_error : NULL, opt ? opt->user : NULL,
                  opt && opt->alloc.alloc ? &opt->alloc : (img ? &img->alloc : NULL));
    if (!path || !*path)
        return vdi__fail(&c, VDI_ERR_ARG, "", -1, -1, "no path");
    r = vdi__write_buf(img, opt, 1, &b, err);
    if (r != VDI_OK)
        return r;
    /* The temporary file lives in the same directory so that rename() is
     * atomic: an existing file is replaced whole or not at all. */
    n = strlen(path);
    tmp = (char *)vdi__malloc(&c.a, n + 8);
    if (!tmp) {
        vdi__buf_free(&b);
        return vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "out of memory");
    }
    memcpy(tmp, path, n);
    fd = open_temp(tmp, n);
    if (fd < 0) {
        r = vdi__fail(&c, VDI_ERR_IO, "", -1, -1, "cannot create a temporary file "
                      "next to %s: %s", path, strerror(errno));
        goto out;
    }
    /* The new file keeps the mode of the one it replaces; a new path gets
     * 0666 less the umask (open applied it), like any other document. */
    if (stat(path, &st) == 0 && S_ISREG(st.st_mode))
        (void)fchmod(fd, st.st_mode & 07777);
    f = fdopen(fd, "wb");
    if (!f) {
        close(fd);
        unlink(tmp);
        r = vdi__fail(&c, VDI_ERR_IO, "", -1, -1, "fdopen: %s", strerror(errno));
        goto out;
    }
    if (fwrite(b.p, 1, b.len, f) != b.len || fflush(f) != 0 || fsync(fileno(f)) != 0) {
        r = vdi__fail(&c, VDI_ERR_IO, "", -1, -1, "writing %s: %s", tmp, strerror(errno));
        fclose(f);
        unlink(tmp);
        goto out;
    }
    if (fclose(f) != 0) {
        r = vdi__fail(&c, VDI_ERR_IO, "", -1, -1, "closing %s: %s", tmp, strerror(errno));
        unlink(tmp);
        goto out;
    }
    if (rename(tmp, path) != 0) {
        r = vdi__fail(&c, VDI_ERR_IO, "", -1, -1, "renaming to %s: %s", path,
                      strerror(errno));
        unlink(tmp);
        goto out;
    }
    r = VDI_OK;
out:
    vdi__free(&c.a, tmp);
    vdi__buf_free(&b);
    return r;
}
