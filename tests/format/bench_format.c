/* bench_format.c — measurements for spec/rationale.md (not a test): bytes
 * per supersegment, which filter the writer keeps, and encode/decode speed.
 *   bench_format [FILE.vdi ...]   with no files: synthesised VDIs
 * Speeds are medians of 5 runs on this machine, in MB/s of unpacked tile
 * data (the 16-bit counts, depths and 8-bit colours as stored), and in
 * million supersegments per second. */
#include "testutil.h"
#include "internal.h"

#include <time.h>

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Walks the TILE chunks: filter and compression choices, unpacked bytes. */
static void tile_stats(const unsigned char *b, size_t n, int counts[2][3],
                       uint64_t *unpacked)
{
    size_t pos = 8;
    *unpacked = 0;
    while (pos + 12 <= n) {
        uint32_t len = vdi__rd32(b + pos);
        if (memcmp(b + pos + 4, "TILE", 4) == 0) {
            counts[b[pos + 12] & 1][b[pos + 13] % 3]++;
            *unpacked += vdi__rd64(b + pos + 16);
        }
        pos += (size_t)len + 12;
    }
}

static void bench(const char *name, const vdi_image *img)
{
    vdi_error err;
    size_t n, i;
    unsigned char *b;
    double dec[5], enc[5];
    int counts[2][3] = { { 0, 0, 0 }, { 0, 0, 0 } };
    uint64_t unpacked;
    TU_CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_OK);
    b = (unsigned char *)malloc(n);
    for (i = 0; i < 5; i++) {
        double t0 = now_ms();
        TU_CHECK(vdi_write_memory(img, NULL, b, n, &n, &err) == VDI_OK);
        enc[i] = now_ms() - t0;
    }
    for (i = 0; i < 5; i++) {
        vdi_image *back;
        double t0 = now_ms();
        TU_CHECK(vdi_read_memory(b, n, NULL, &back, &err) == VDI_OK);
        dec[i] = now_ms() - t0;
        vdi_image_destroy(back);
    }
    qsort(enc, 5, sizeof enc[0], cmp_d);
    qsort(dec, 5, sizeof dec[0], cmp_d);
    tile_stats(b, n, counts, &unpacked);
    printf("%-28s %9llu ssegs %9zu B %6.3f B/sseg  unpacked %6.3f B/sseg  "
           "tiles: stored %d, zlib f0 %d, f1 %d, f2 %d  encode %6.1f MB/s  "
           "decode %6.1f MB/s (%5.1f Mssegs/s)\n",
           name, (unsigned long long)img->count, n,
           img->count ? (double)n / (double)img->count : 0.0,
           img->count ? (double)unpacked / (double)img->count : 0.0,
           counts[0][0] + counts[0][1] + counts[0][2], counts[1][0], counts[1][1],
           counts[1][2],
           unpacked / 1e3 / enc[2], unpacked / 1e3 / dec[2],
           img->count / 1e3 / dec[2]);
    free(b);
}

/* A smooth synthetic VDI: 512 x 512, a sphere-like blob whose lists hold
 * 1..8 supersegments with depths and colours varying slowly across pixels
 * (what a raycast of a smooth volume gives). */
static vdi_image *blob(int grey, int contiguous)
{
    vdi_header h;
    vdi_image *img;
    uint32_t x, y, W = 512, H = 512;
    uint64_t p = 0, n = 0;
    tu_camera(&h, W, H, 0);
    TU_CHECK(vdi_image_create(&h, NULL, &img) == VDI_OK);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++, p++) {
            double dx = (x - 256.0) / 200.0, dy = (y - 256.0) / 200.0, r2 = dx * dx + dy * dy;
            uint32_t c = r2 < 1.0 ? 1 + (uint32_t)((1.0 - r2) * 8.0) % 8 : 0;
            n += c;
            img->offsets[p + 1] = n;
        }
    TU_CHECK(vdi_image_alloc(img, n, 0, 1) == VDI_OK);
    for (p = 0; p < (uint64_t)W * H; p++) {
        uint64_t e, a = img->offsets[p];
        double dx = ((double)(p % W) - 256.0) / 200.0, dy = ((double)(p / W) - 256.0) / 200.0;
        uint32_t d = 20000 + (uint32_t)(8000.0 * (dx * dx + dy * dy));
        for (e = a; e < img->offsets[p + 1]; e++) {
            vdi_qsegment *q = &img->qseg[e];
            q->front = (uint16_t)(contiguous && e > a ? img->qseg[e - 1].back : d);
            q->back = (uint16_t)(q->front + 300 + 40 * (e - a));
            d = q->back + (contiguous ? 0 : 150);
            q->r = (uint8_t)(128 + 100 * dx);
            q->g = grey ? q->r : (uint8_t)(128 + 100 * dy);
            q->b = grey ? q->r : (uint8_t)(60 + 20 * (e - a));
            q->a = (uint8_t)(40 + 25 * (e - a));
        }
    }
    return img;
}

int main(int argc, char **argv)
{
    int i;
    if (argc > 1) {
        for (i = 1; i < argc; i++) {
            vdi_image *img;
            vdi_error err;
            if (vdi_read_path(argv[i], NULL, &img, &err) != VDI_OK) {
                fprintf(stderr, "%s: %s %s\n", argv[i], err.rule, err.message);
                return 1;
            }
            bench(argv[i], img);
            vdi_image_destroy(img);
        }
        return 0;
    }
    {
        vdi_image *img = tu_random(512, 512, 32, 32, TU_RGBA, 8, 1);
        bench("random rgba 512^2", img);
        vdi_image_destroy(img);
        img = blob(0, 0);
        bench("smooth rgba 512^2", img);
        vdi_image_destroy(img);
        img = blob(1, 0);
        bench("smooth grey 512^2", img);
        vdi_image_destroy(img);
        img = blob(0, 1);
        bench("smooth rgba+contiguous 512^2", img);
        vdi_image_destroy(img);
    }
    return 0;
}
