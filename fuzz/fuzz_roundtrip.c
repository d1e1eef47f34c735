/* fuzz_roundtrip.c — libFuzzer target for write-then-read: the input is a
 * recipe (size, tiles, level, then per-pixel counts and codes); the image it
 * describes is written and read back, and the codes must come back bit for
 * bit whatever the writer chose (layout, filter, stored or zlib), from a
 * file format 1.1 file and from a 1.0 one (format_1_0). Images
 * that break a rule must be refused by the writer with that rule. */
#include "vdi.h"
#include "replay.h"

#define FUZZ_CHECK(c) do { if (!(c)) { fprintf(stderr, "check failed: %s\n", #c); abort(); } } while (0)

typedef struct recipe {
    const uint8_t *p;
    size_t n, at;
} recipe;

static unsigned take(recipe *r)
{
    return r->at < r->n ? r->p[r->at++] : 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    recipe rc = { data, size, 0 };
    vdi_header h;
    vdi_image *img, *back;
    vdi_orbit orb;
    vdi_write_options wo;
    vdi_error err;
    double bmin[3] = { -1, -1, -1 }, bmax[3] = { 1, 1, 1 };
    uint32_t w = 1 + take(&rc) % 48, hh = 1 + take(&rc) % 48;
    uint64_t p, pixels, total = 0;
    unsigned flags = take(&rc);
    size_t n;
    unsigned char *buf;
    vdi_result r;

    memset(&h, 0, sizeof h);
    vdi_orbit_defaults(&orb);
    orb.ortho = flags & 1;
    vdi_camera_orbit(&orb, bmin, bmax, w, hh, &h);
    h.width = w;
    h.height = hh;
    /* Tiles of 1..4 pixels now and then, else 8..40: zlib clears a 64 KiB
     * hash table per tile, so thousands of tiny tiles per input would cost
     * the fuzzer most of its speed (tiny tiles are in the conformance suite). */
    {
        unsigned a = take(&rc), b = take(&rc);
        h.tile_width = a < 16 ? 1 + a % 4 : 8 + a % 33;
        h.tile_height = b < 16 ? 1 + b % 4 : 8 + b % 33;
    }
    if (vdi_image_create(&h, NULL, &img) != VDI_OK)
        return 0;
    pixels = (uint64_t)w * hh;
    for (p = 0; p < pixels; p++) {
        unsigned c = take(&rc);
        /* mostly short lists, sometimes a long one, often empty */
        c = c < 128 ? 0 : c < 250 ? c % 5 : 40 + c;
        total += c;
        img->offsets[p + 1] = total;
    }
    if (vdi_image_alloc(img, total, 0, 1) != VDI_OK) {
        vdi_image_destroy(img);
        return 0;
    }
    for (p = 0; p < pixels; p++) {
        uint64_t e;
        unsigned d = take(&rc) * 16;
        for (e = img->offsets[p]; e < img->offsets[p + 1]; e++) {
            vdi_qsegment *q = &img->qseg[e];
            unsigned step = take(&rc);
            /* bit 7 of the step makes the supersegment touch the previous
             * one; flags bit 1 breaks the sort order now and then */
            if (!(step & 0x80) || e == img->offsets[p])
                d += step & 0x3F;
            q->front = (uint16_t)(d > 65535 ? 65535 : d);
            d += take(&rc) & 0x3F;
            q->back = (uint16_t)(d > 65535 ? 65535 : d);
            if ((flags & 2) && (step & 0x40))
                q->front = (uint16_t)(q->front + 7);
            q->r = (uint8_t)take(&rc);
            q->g = (flags & 4) ? q->r : (uint8_t)take(&rc);
            q->b = (flags & 4) ? q->r : (uint8_t)take(&rc);
            q->a = (uint8_t)take(&rc);
        }
    }
    memset(&wo, 0, sizeof wo);
    wo.level = (flags >> 4) % 11 - 1; /* -1 (store) .. 9 */
    if (wo.level == 0)
        wo.level = VDI_LEVEL_STORE;
    if (flags & 8)
        vdi_image_set_meta(img, "generator", "fuzz_roundtrip");
    r = vdi_write_size(img, &wo, &n, &err);
    if (r != VDI_OK) {
        /* only a broken rule may stop the writer */
        FUZZ_CHECK(r == VDI_ERR_INVALID && (strcmp(err.rule, "R-0301") == 0 ||
                                            strcmp(err.rule, "R-0302") == 0));
        FUZZ_CHECK(vdi_validate(img, &err) == VDI_ERR_INVALID);
        vdi_image_destroy(img);
        return 0;
    }
    /* Both writers: filter 2 where smaller (a 1.1 file), and format_1_0
     * (filters 0 and 1 only, a 1.0 file, HEAD version_minor 0). */
    for (wo.format_1_0 = 0; wo.format_1_0 < 2; wo.format_1_0++) {
        FUZZ_CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_OK);
        buf = (unsigned char *)malloc(n);
        FUZZ_CHECK(buf && vdi_write_memory(img, &wo, buf, n, &n, &err) == VDI_OK);
        FUZZ_CHECK(!wo.format_1_0 || (buf[18] == 0 && buf[19] == 0));
        FUZZ_CHECK(vdi_validate_memory(buf, n, NULL, &err) == VDI_OK);
        FUZZ_CHECK(vdi_read_memory(buf, n, NULL, &back, &err) == VDI_OK);
        FUZZ_CHECK(back->count == img->count);
        FUZZ_CHECK(memcmp(back->offsets, img->offsets, (size_t)(pixels + 1) * 8) == 0);
        FUZZ_CHECK(total == 0 ||
                   memcmp(back->qseg, img->qseg, (size_t)total * sizeof *img->qseg) == 0);
        vdi_image_destroy(back);
        free(buf);
    }
    vdi_image_destroy(img);
    return 0;
}
