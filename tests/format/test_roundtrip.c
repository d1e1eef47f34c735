/* test_roundtrip.c — float -> quantize -> write -> read is bit-exact on the
 * codes, for every layout, for random VDIs (fixed seeds), for both
 * compression modes; the writer picks the expected layout; the tile reader,
 * write_size, write_path and read_path agree. */
#include "testutil.h"

#include <math.h>

static void same_image(const vdi_image *a, const vdi_image *b)
{
    uint64_t pixels = (uint64_t)a->h.width * a->h.height;
    TU_CHECK(a->h.width == b->h.width && a->h.height == b->h.height);
    TU_CHECK(a->count == b->count);
    TU_CHECK(memcmp(a->offsets, b->offsets, (size_t)(pixels + 1) * 8) == 0);
    TU_CHECK(a->count == 0 ||
             memcmp(a->qseg, b->qseg, (size_t)a->count * sizeof *a->qseg) == 0);
    TU_CHECK(memcmp(a->h.view, b->h.view, sizeof a->h.view) == 0);
    TU_CHECK(memcmp(a->h.proj, b->h.proj, sizeof a->h.proj) == 0);
    TU_CHECK(a->h.depth_near == b->h.depth_near && a->h.depth_far == b->h.depth_far);
    TU_CHECK(a->h.projection == b->h.projection);
}

/* Tile access must give the same lists as the whole-image read. */
static void check_tiles(const unsigned char *data, size_t size, const vdi_image *img)
{
    vdi_reader *rd;
    vdi_error err;
    uint32_t i, x, y;
    uint64_t seen = 0;
    TU_CHECK(vdi_reader_open(data, size, NULL, &rd, &err) == VDI_OK);
    for (i = 0; i < vdi_reader_tile_count(rd); i++) {
        vdi_tile t;
        const vdi_qsegment *q;
        TU_CHECK(vdi_reader_decode_tile(rd, i, &t, &err) == VDI_OK);
        q = t.qseg;
        for (y = 0; y < t.info.h; y++)
            for (x = 0; x < t.info.w; x++) {
                uint64_t p = (uint64_t)(t.info.y0 + y) * img->h.width + t.info.x0 + x;
                uint32_t n = t.counts[y * t.info.w + x];
                TU_CHECK(n == img->offsets[p + 1] - img->offsets[p]);
                TU_CHECK(n == 0 ||
                         memcmp(q, img->qseg + img->offsets[p], n * sizeof *q) == 0);
                q += n;
            }
        seen += t.info.supersegments;
    }
    TU_CHECK(seen == img->count);
    vdi_reader_close(rd);
}

static void roundtrip(vdi_image *src, int kind, int level)
{
    vdi_image *back = NULL, *fl = NULL;
    vdi_write_options wo;
    vdi_read_options ro;
    vdi_error err;
    size_t size, written;
    unsigned char *buf;

    memset(&wo, 0, sizeof wo);
    wo.level = level;
    /* float -> quantize reproduces the codes: decode(code) encodes back. */
    TU_CHECK(vdi_image_clone(src, &fl) == VDI_OK);
    TU_CHECK(vdi_image_dequantize(fl) == VDI_OK);
    {
        vdi_allocator a = fl->alloc;
        a.free(a.user, fl->qseg);
        fl->qseg = NULL;
    }
    TU_CHECK(vdi_write_size(fl, &wo, &size, &err) == VDI_OK);
    buf = (unsigned char *)malloc(size);
    TU_CHECK(vdi_write_memory(fl, &wo, buf, size - 1, &written, &err) == VDI_ERR_BUFFER);
    TU_CHECK(written == size);
    TU_CHECK(vdi_write_memory(fl, &wo, buf, size, &written, &err) == VDI_OK);
    TU_CHECK(written == size);
    memset(&ro, 0, sizeof ro);
    ro.want_float = 1;
    if (vdi_read_memory(buf, size, &ro, &back, &err) != VDI_OK) {
        fprintf(stderr, "read: %s %s\n", err.rule, err.message);
        exit(1);
    }
    same_image(src, back);
    TU_CHECK(back->h.layout == tu_layout(src));
    /* The generator's kind is a lower bound (random data may be more). */
    TU_CHECK(!(kind & TU_GREY) || (back->h.layout & VDI_LAYOUT_GREY));
    TU_CHECK(!(kind & TU_CONTIG) || (back->h.layout & VDI_LAYOUT_CONTIGUOUS));
    TU_CHECK(back->seg != NULL);
    TU_CHECK(vdi_validate(back, &err) == VDI_OK);
    TU_CHECK(vdi_validate_memory(buf, size, NULL, &err) == VDI_OK);
    check_tiles(buf, size, src);
    vdi_image_destroy(back);
    vdi_image_destroy(fl);
    free(buf);
}

static void check_encodings(void)
{
    vdi_header h;
    unsigned c;
    tu_camera(&h, 4, 4, 0);
    for (c = 0; c < 65536; c++)
        TU_CHECK(vdi_depth_encode(&h, vdi_depth_decode(&h, (uint16_t)c)) == c);
    for (c = 0; c < 256; c++) {
        TU_CHECK(vdi_colour_encode(vdi_colour_decode((uint8_t)c)) == c);
        TU_CHECK(vdi_alpha_encode(vdi_alpha_decode((uint8_t)c)) == c);
    }
    TU_CHECK(vdi_depth_encode(&h, NAN) == 0);
    TU_CHECK(vdi_depth_encode(&h, -1e300) == 0);
    TU_CHECK(vdi_depth_encode(&h, 1e300) == 65535);
}

static void check_path(void)
{
    vdi_image *img = tu_random(40, 30, 16, 16, TU_RGBA, 6, 99), *back;
    vdi_error err;
    const char *dir = getenv("TMPDIR");
    char path[512];
    snprintf(path, sizeof path, "%s/vdi_roundtrip_%ld.vdi", dir ? dir : "/tmp",
             (long)(uintptr_t)&err % 100000);
    TU_CHECK(img != NULL);
    TU_CHECK(vdi_image_set_meta(img, "generator", "test_roundtrip") == VDI_OK);
    TU_CHECK(vdi_image_set_meta(img, "gamma", "0.05") == VDI_OK);
    TU_CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK);
    TU_CHECK(vdi_read_path(path, NULL, &back, &err) == VDI_OK);
    same_image(img, back);
    TU_CHECK(back->meta_count == 2);
    TU_CHECK(strcmp(vdi_image_get_meta(back, "gamma"), "0.05") == 0);
    vdi_image_destroy(back);
    TU_CHECK(vdi_read_path("/nonexistent/x.vdi", NULL, &back, &err) == VDI_ERR_IO);
    remove(path);
    vdi_image_destroy(img);
}

int main(void)
{
    static const struct { uint32_t w, h, tw, th, maxlen; } sizes[] = {
        { 1, 1, 0, 0, 3 }, { 7, 5, 3, 2, 4 }, { 100, 37, 0, 0, 8 },
        { 33, 65, 32, 32, 1 }, { 64, 64, 64, 1, 20 }, { 5, 300, 1, 4096, 2 },
    };
    int kind, level, i, seed;
    check_encodings();
    for (i = 0; i < (int)(sizeof sizes / sizeof sizes[0]); i++)
        for (kind = 0; kind < 4; kind++)
            for (seed = 1; seed <= 3; seed++) {
                vdi_image *img = tu_random(sizes[i].w, sizes[i].h, sizes[i].tw,
                                           sizes[i].th, kind, sizes[i].maxlen,
                                           (uint64_t)seed * 7919 + (uint64_t)i);
                TU_CHECK(img != NULL);
                for (level = 0; level < 3; level++)
                    roundtrip(img, kind, level == 0 ? 0 : level == 1 ? VDI_LEVEL_STORE : 9);
                vdi_image_destroy(img);
            }
    check_path();
    printf("roundtrip ok\n");
    return 0;
}
