/* fuzz_read.c — libFuzzer target for the reader: parse, validate (also in
 * the loaders' one pass, vdi_validate_decode, which must give the same
 * verdict), decode tile by tile, and re-write whatever loads, which must
 * read back to the same codes. Limits are lowered so that no input can ask for more memory
 * than a fuzzing job has. */
#include "vdi.h"
#include "replay.h"

static void limits(vdi_read_options *o)
{
    memset(o, 0, sizeof *o);
    o->limits.max_pixels = 1u << 20;
    o->limits.max_supersegments = 1u << 20;
    o->limits.max_unpacked_bytes = 64u << 20;
}

/* A failed check is a finding: abort so that libFuzzer (or make test)
 * reports it. Only for the fuzzer's own invariants, never in the library. */
#define FUZZ_CHECK(c) do { if (!(c)) { fprintf(stderr, "check failed: %s\n", #c); abort(); } } while (0)

/* vdi_validate_decode's callback: the tile it hands is whole. */
static vdi_result whole(void *user, const vdi_tile *t)
{
    uint64_t k, n = 0;
    for (k = 0; k < (uint64_t)t->info.w * t->info.h; k++)
        n += t->counts[k];
    FUZZ_CHECK(n == t->info.supersegments);
    ++*(uint32_t *)user;
    return VDI_OK;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vdi_read_options o;
    vdi_error err;
    vdi_reader *rd;
    vdi_image *img, *back;
    vdi_result r;

    limits(&o);
    r = vdi_validate_memory(data, size, &o, &err);
    FUZZ_CHECK(r == VDI_OK || err.code == r);
    FUZZ_CHECK(r == VDI_OK || err.message[0] != '\0');
    {
        vdi_error e3;
        uint32_t handed = 0;
        if (vdi_reader_open(data, size, &o, &rd, &e3) == VDI_OK) {
            vdi_result r3 = vdi_validate_decode(rd, whole, &handed, &e3);
            FUZZ_CHECK(r3 == r && (r == VDI_OK || strcmp(e3.rule, err.rule) == 0));
            FUZZ_CHECK(r != VDI_OK || handed == vdi_reader_tile_count(rd));
            vdi_reader_close(rd);
        }
    }

    if (vdi_reader_open(data, size, &o, &rd, &err) == VDI_OK) {
        uint32_t t;
        size_t c;
        for (t = 0; t < vdi_reader_tile_count(rd); t++) {
            /* checking in place (vdi validate, vdi info) gives decoding's
             * verdict and counts */
            vdi_tile tile;
            vdi_tile_info ti;
            vdi_error e2;
            uint64_t k, nonempty = 0, checked;
            vdi_result rc = vdi_reader_check_tile(rd, t, &ti, &checked, &e2);
            r = vdi_reader_decode_tile(rd, t, &tile, &err);
            FUZZ_CHECK(rc == r && strcmp(e2.rule, err.rule) == 0);
            if (r != VDI_OK)
                break;
            for (k = 0; k < (uint64_t)tile.info.w * tile.info.h; k++)
                nonempty += tile.counts[k] != 0;
            FUZZ_CHECK(nonempty == checked && ti.index == tile.info.index);
        }
        for (c = 0; c < vdi_reader_chunk_count(rd); c++)
            FUZZ_CHECK(vdi_reader_chunk(rd, c) != NULL);
        vdi_reader_close(rd);
    }

    o.want_float = 1;
    if (vdi_read_memory(data, size, &o, &img, &err) != VDI_OK)
        return 0;
    if (vdi_validate(img, &err) == VDI_OK) {
        size_t n;
        unsigned char *buf;
        FUZZ_CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_OK);
        buf = (unsigned char *)malloc(n);
        FUZZ_CHECK(buf && vdi_write_memory(img, NULL, buf, n, &n, &err) == VDI_OK);
        o.want_float = 0;
        FUZZ_CHECK(vdi_read_memory(buf, n, &o, &back, &err) == VDI_OK);
        FUZZ_CHECK(back->count == img->count);
        FUZZ_CHECK(img->count == 0 ||
                   memcmp(back->qseg, img->qseg, (size_t)img->count * sizeof *img->qseg) == 0);
        vdi_image_destroy(back);
        free(buf);
    }
    vdi_image_destroy(img);
    return 0;
}
