/* test_filter2.c — filter 2 and the file format version it needs (spec
 * §4.2, §10.4; issue 19 item 3) on real VDIs: the Shepp-Logan phantom and,
 * when ../shared/data has them, lidc2 and headsq, each raycast as `vdi
 * encode` does by default (512 x 512, the default transfer function, gamma
 * 0.05, transparent supersegments dropped).
 *
 * Each VDI is written twice, by default (filter 2 where smaller: a 1.1
 * file) and with format_1_0 (filters 0 and 1: a 1.0 file). Both files must
 * read back to exactly the codes written, so the image error is the same
 * by construction; the 1.1 file must use filter 2, say version 1.1 and be
 * smaller, the 1.0 file must not use it and say 1.0; both must validate;
 * rewriting gives the same bytes. The 1.1 file must take at most 4.0 bytes
 * per supersegment (the goal of the issue, set on lidc2; the 1.0 writer
 * took 5.05 there, 4.80 on headsq, 4.31 on the phantom). Sizes are exact,
 * so they are asserted; no time is. */
#define MAX_BPSS 4.0
#include "vdi.h"
#include "vdi_encoder.h"
#include "check.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SIZE 512
#define GAMMA 0.05 /* the CLI's default (samples/vdi/cmd_encode.c) */

static vdi_image *encode(const char *input, const char *tfname)
{
    vdi_volume *vol = NULL;
    vdi_tf tf;
    vdi_header hdr;
    vdi_orbit o;
    vdi_raycast_options ro;
    vdi_raycast_output out;
    vdi_enc_error ee;
    double bmin[3], bmax[3];
    uint64_t dropped;
    if (vdi_volume_load(input, NULL, &vol, &ee) != VDI_ENC_OK ||
        vdi_tf_resolve(tfname, &tf, &ee) != VDI_ENC_OK) {
        fprintf(stderr, "%s: %s\n", input, ee.message);
        vdi_volume_destroy(vol);
        return NULL;
    }
    vdi_orbit_defaults(&o);
    vdi_volume_bounds(vol, bmin, bmax);
    memset(&hdr, 0, sizeof hdr);
    memset(&ro, 0, sizeof ro);
    memset(&out, 0, sizeof out);
    ro.want_vdi = 1;
    ro.no_image = 1;
    ro.seg.gamma = GAMMA;
    if (vdi_camera_orbit(&o, bmin, bmax, SIZE, SIZE, &hdr) != VDI_OK) {
        vdi_volume_destroy(vol);
        return NULL;
    }
    hdr.width = hdr.height = SIZE;
    if (vdi_raycast(vol, &tf, &hdr, &ro, &out, &ee) != VDI_ENC_OK) {
        fprintf(stderr, "%s: %s\n", input, ee.message);
        vdi_volume_destroy(vol);
        return NULL;
    }
    vdi_volume_destroy(vol);
    if (vdi_image_quantize(out.vdi) != VDI_OK ||
        vdi_image_drop_transparent(out.vdi, &dropped) != VDI_OK) {
        vdi_raycast_output_free(&out);
        return NULL;
    }
    {
        vdi_image *img = out.vdi;
        out.vdi = NULL;
        vdi_raycast_output_free(&out);
        return img;
    }
}

static unsigned char *write_mem(const vdi_image *img, int format_1_0, size_t *size)
{
    vdi_write_options wo;
    vdi_error err;
    unsigned char *buf;
    memset(&wo, 0, sizeof wo);
    wo.format_1_0 = format_1_0;
    if (vdi_write_size(img, &wo, size, &err) != VDI_OK || !(buf = malloc(*size)))
        return NULL;
    if (vdi_write_memory(img, &wo, buf, *size, size, &err) != VDI_OK) {
        free(buf);
        return NULL;
    }
    return buf;
}

/* The file's HEAD version_minor (spec §4.1: HEAD is the first chunk) and
 * how many of its tiles use each filter. */
static unsigned file_minor(const unsigned char *f)
{
    return (unsigned)(f[8 + 8 + 2] | f[8 + 8 + 3] << 8);
}

static void filters_of(const unsigned char *f, size_t size, unsigned used[3])
{
    vdi_reader *rd;
    vdi_error err;
    size_t i;
    used[0] = used[1] = used[2] = 0;
    if (vdi_reader_open(f, size, NULL, &rd, &err) != VDI_OK)
        return;
    for (i = 0; i < vdi_reader_chunk_count(rd); i++) {
        const vdi_chunk_info *c = vdi_reader_chunk(rd, i);
        if (strcmp(c->type, "TILE") == 0 && f[c->offset + 8 + 5] < 3)
            used[f[c->offset + 8 + 5]]++;
    }
    vdi_reader_close(rd);
}

/* The codes read back from f must be img's, list for list. */
static int same_codes(const vdi_image *img, const unsigned char *f, size_t size)
{
    vdi_image *back = NULL;
    vdi_error err;
    uint64_t p, pixels = (uint64_t)img->h.width * img->h.height;
    int same;
    if (vdi_read_memory(f, size, NULL, &back, &err) != VDI_OK) {
        fprintf(stderr, "read: %s %s\n", err.rule, err.message);
        return 0;
    }
    same = back->count == img->count;
    for (p = 0; same && p <= pixels; p++)
        same = back->offsets[p] == img->offsets[p];
    same = same && memcmp(back->qseg, img->qseg, (size_t)img->count * sizeof *img->qseg) == 0;
    vdi_image_destroy(back);
    return same;
}

static void scene(const char *name, const char *input, const char *tf)
{
    vdi_image *img = encode(input, tf);
    unsigned char *f11, *f10, *again;
    size_t n11, n10, nagain;
    unsigned u11[3], u10[3];
    vdi_error err;
    CHECK(img != NULL, "%s: encode", name);
    if (!img)
        return;
    f11 = write_mem(img, 0, &n11);
    f10 = write_mem(img, 1, &n10);
    again = write_mem(img, 0, &nagain);
    CHECK(f11 && f10 && again, "%s: write", name);
    if (f11 && f10 && again) {
        double bpss = (double)n11 / (double)img->count;
        filters_of(f11, n11, u11);
        filters_of(f10, n10, u10);
        CHECK(same_codes(img, f11, n11), "%s: the 1.1 file reads back other codes", name);
        CHECK(same_codes(img, f10, n10), "%s: the 1.0 file reads back other codes", name);
        CHECK(vdi_validate_memory(f11, n11, NULL, &err) == VDI_OK, "%s: 1.1 invalid: %s %s",
              name, err.rule, err.message);
        CHECK(vdi_validate_memory(f10, n10, NULL, &err) == VDI_OK, "%s: 1.0 invalid: %s %s",
              name, err.rule, err.message);
        CHECK(file_minor(f11) == 1 && u11[2] > 0, "%s: version 1.%u, %u filter-2 tiles", name,
              file_minor(f11), u11[2]);
        CHECK(file_minor(f10) == 0 && u10[2] == 0, "%s: format_1_0 wrote 1.%u, %u filter-2 tiles",
              name, file_minor(f10), u10[2]);
        CHECK(n11 < n10, "%s: filter 2 gives %zu bytes, the 1.0 writer %zu", name, n11, n10);
        CHECK(nagain == n11 && memcmp(again, f11, n11) == 0, "%s: rewriting changes bytes", name);
        CHECK(bpss <= MAX_BPSS, "%s: %.3f bytes per supersegment, want <= %.2f", name, bpss,
              MAX_BPSS);
        printf("%s: %llu supersegments: 1.0 file %zu bytes (%.3f B/ss, tiles f0/f1 %u/%u), "
               "1.1 file %zu bytes (%.3f B/ss, tiles f0/f1/f2 %u/%u/%u)\n", name,
               (unsigned long long)img->count, n10, (double)n10 / (double)img->count, u10[0],
               u10[1], n11, bpss, u11[0], u11[1], u11[2]);
    }
    free(f11);
    free(f10);
    free(again);
    vdi_image_destroy(img);
}

int main(void)
{
    static const struct { const char *name, *path; } shared[] = {
        { "lidc2", "../shared/data/lidc2.nrrd" },
        { "headsq", "../shared/data/headsq.nrrd" },
    };
    size_t i;
    scene("shepp-logan", "phantom:shepp-logan", "phantom");
    for (i = 0; i < sizeof shared / sizeof shared[0]; i++) {
        if (access(shared[i].path, R_OK) != 0) {
            printf("%s absent: skipped\n", shared[i].path);
            continue;
        }
        scene(shared[i].name, shared[i].path, "ct-bone");
    }
    if (failures)
        fprintf(stderr, "test_filter2: %d failure(s)\n", failures);
    else
        printf("filter2 ok\n");
    return failures != 0;
}
