/* test_image.c — libvdi_image: the metrics on known cases, PNG round trips
 * through every colour type, compositing, and errors. */
#include "vdi_image.h"

#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"

static int near(double a, double b, double tol) { return fabs(a - b) <= tol; }

/* A smooth deterministic test picture. */
static void fill_picture(vdi_rgb8 *img)
{
    uint32_t x, y;
    for (y = 0; y < img->height; y++)
        for (x = 0; x < img->width; x++) {
            uint8_t *p = img->pixels + 3 * ((size_t)y * img->width + x);
            p[0] = (uint8_t)(40 + (x * 150) / img->width);
            p[1] = (uint8_t)(60 + (y * 130) / img->height);
            p[2] = (uint8_t)(((x ^ y) & 15) * 8 + 50);
        }
}

static uint32_t lcg(uint32_t *s) { *s = *s * 1664525u + 1013904223u; return *s >> 8; }

static void test_metrics(void)
{
    vdi_rgb8 a, b;
    vdi_metrics m;
    const uint32_t W = 64, H = 48;
    size_t n = (size_t)W * H * 3, i;
    uint32_t seed = 12345;
    double c1 = (0.01 * 255) * (0.01 * 255), mu, ex;

    CHECK(vdi_rgb8_alloc(&a, W, H) == VDI_IMG_OK, "alloc");
    CHECK(vdi_rgb8_alloc(&b, W, H) == VDI_IMG_OK, "alloc");
    fill_picture(&a);

    /* Identical images. */
    memcpy(b.pixels, a.pixels, n);
    CHECK(vdi_metrics_compute(&a, &b, &m) == VDI_IMG_OK, "compute");
    CHECK(m.rmse == 0.0 && m.max_abs == 0.0, "identical: rmse %g max %g", m.rmse, m.max_abs);
    CHECK(m.psnr == 100.0, "identical: psnr %g", m.psnr);
    CHECK(near(m.ssim, 1.0, 1e-12), "identical: ssim %.17g", m.ssim);

    /* One sample off by 50. */
    b.pixels[3 * (10 * W + 20) + 1] = (uint8_t)(a.pixels[3 * (10 * W + 20) + 1] + 50);
    CHECK(vdi_metrics_compute(&a, &b, &m) == VDI_IMG_OK, "compute");
    CHECK(near(m.rmse, 50.0 / sqrt((double)n), 1e-12), "one off: rmse %g", m.rmse);
    CHECK(near(m.psnr, 10 * log10(255.0 * 255.0 * (double)n / 2500.0), 1e-9),
          "one off: psnr %g", m.psnr);
    CHECK(m.max_abs == 50.0, "one off: max %g", m.max_abs);
    CHECK(m.ssim < 1.0 && m.ssim > 0.99, "one off: ssim %g", m.ssim);

    /* A uniform offset of k on a uniform image: rmse = max = k, and the SSIM
     * has only its luminance term, (2 mu (mu+k) + C1) / (mu^2 + (mu+k)^2 + C1). */
    memset(a.pixels, 100, n);
    memset(b.pixels, 107, n);
    CHECK(vdi_metrics_compute(&a, &b, &m) == VDI_IMG_OK, "compute");
    CHECK(near(m.rmse, 7.0, 1e-12) && m.max_abs == 7.0, "offset: rmse %g", m.rmse);
    CHECK(near(m.psnr, 20 * log10(255.0 / 7.0), 1e-9), "offset: psnr %g", m.psnr);
    mu = 100.0;
    ex = (2 * mu * (mu + 7) + c1) / (mu * mu + (mu + 7) * (mu + 7) + c1);
    CHECK(near(m.ssim, ex, 1e-9), "offset: ssim %.12g want %.12g", m.ssim, ex);

    /* Noise of known variance: +-k with random signs has MSE exactly k^2. */
    fill_picture(&a);
    for (i = 0; i < n; i++)
        b.pixels[i] = (uint8_t)(a.pixels[i] + ((lcg(&seed) & 1) ? 9 : -9));
    CHECK(vdi_metrics_compute(&a, &b, &m) == VDI_IMG_OK, "compute");
    CHECK(near(m.rmse, 9.0, 1e-12), "noise: rmse %g", m.rmse);
    CHECK(near(m.psnr, 20 * log10(255.0 / 9.0), 1e-9), "noise: psnr %g", m.psnr);
    CHECK(m.max_abs == 9.0, "noise: max %g", m.max_abs);
    CHECK(m.ssim < 0.99 && m.ssim > 0.0, "noise: ssim %g", m.ssim);
    /* Symmetric in its arguments. */
    {
        vdi_metrics r;
        CHECK(vdi_metrics_compute(&b, &a, &r) == VDI_IMG_OK, "compute");
        CHECK(near(r.ssim, m.ssim, 1e-14) && r.rmse == m.rmse, "symmetry");
    }
    /* A tiny image (no full 11x11 window) still gives finite numbers. */
    {
        vdi_rgb8 s, t;
        CHECK(vdi_rgb8_alloc(&s, 3, 2) == VDI_IMG_OK, "alloc");
        CHECK(vdi_rgb8_alloc(&t, 3, 2) == VDI_IMG_OK, "alloc");
        memset(s.pixels, 30, 18);
        memset(t.pixels, 30, 18);
        CHECK(vdi_metrics_compute(&s, &t, &m) == VDI_IMG_OK, "tiny");
        CHECK(near(m.ssim, 1.0, 1e-12) && m.psnr == 100.0, "tiny identical %g", m.ssim);
        t.pixels[0] = 200;
        CHECK(vdi_metrics_compute(&s, &t, &m) == VDI_IMG_OK, "tiny");
        CHECK(isfinite(m.ssim) && m.ssim < 1.0, "tiny differs %g", m.ssim);
        vdi_rgb8_free(&s);
        CHECK(vdi_metrics_compute(&t, &a, &m) == VDI_IMG_ERR_SIZE, "size mismatch");
        vdi_rgb8_free(&t);
    }
    CHECK(vdi_metrics_compute(NULL, &a, &m) == VDI_IMG_ERR_ARG, "null");
    vdi_rgb8_free(&a);
    vdi_rgb8_free(&b);
}

static void test_composite(void)
{
    float rgba[2 * 4] = { 0.5f, 0.25f, 0.0f, 0.5f, 1.0f, 1.0f, 1.0f, 1.0f };
    const uint8_t bg[3] = { 200, 100, 0 };
    vdi_rgb8 o;
    CHECK(vdi_rgb8_alloc(&o, 2, 1) == VDI_IMG_OK, "alloc");
    CHECK(vdi_rgba_to_rgb8(rgba, 2, 1, bg, &o) == VDI_IMG_OK, "composite");
    /* 0.5*255 + 0.5*200 = 227.5 -> 228; 63.75 + 50 = 113.75 -> 114; 0. */
    CHECK(o.pixels[0] == 228 && o.pixels[1] == 114 && o.pixels[2] == 0,
          "over: %d %d %d", o.pixels[0], o.pixels[1], o.pixels[2]);
    CHECK(o.pixels[3] == 255 && o.pixels[4] == 255 && o.pixels[5] == 255, "opaque");
    rgba[0] = NAN;
    rgba[1] = 7.0f;
    CHECK(vdi_rgba_to_rgb8(rgba, 2, 1, NULL, &o) == VDI_IMG_OK, "composite");
    CHECK(o.pixels[0] == 0 && o.pixels[1] == 255, "clamps: %d %d", o.pixels[0], o.pixels[1]);
    CHECK(vdi_rgba_to_rgb8(rgba, 1, 1, NULL, &o) == VDI_IMG_ERR_ARG, "size check");
    vdi_rgb8_free(&o);
}

/* Writes a PNG of any colour type straight through libpng. */
static int write_raw_png(const char *path, int w, int h, int depth, int type,
                         const unsigned char *data, size_t rowbytes,
                         const png_color *pal, int npal, const png_byte *trns, int ntrns)
{
    FILE *f = fopen(path, "wb");
    png_structp png;
    png_infop info;
    int y;
    if (!f)
        return 0;
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
        fclose(f);
        return 0;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, depth, type,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (pal)
        png_set_PLTE(png, info, pal, npal);
    if (trns)
        png_set_tRNS(png, info, trns, ntrns, NULL);
    png_write_info(png, info);
    for (y = 0; y < h; y++)
        png_write_row(png, data + (size_t)y * rowbytes);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    fclose(f);
    return 1;
}

static void test_png(const char *dir)
{
    char path[512];
    vdi_rgb8 a, b;
    FILE *f;

    snprintf(path, sizeof path, "%s/rt.png", dir);
    CHECK(vdi_rgb8_alloc(&a, 37, 21) == VDI_IMG_OK, "alloc");
    fill_picture(&a);
    CHECK(vdi_png_write(path, &a) == VDI_IMG_OK, "write");
    CHECK(vdi_png_read(path, &b) == VDI_IMG_OK, "read");
    CHECK(b.width == 37 && b.height == 21 &&
          memcmp(a.pixels, b.pixels, (size_t)37 * 21 * 3) == 0, "round trip");
    vdi_rgb8_free(&b);
    /* Overwriting an existing file works and leaves no temporary behind. */
    a.pixels[0] ^= 0xff;
    CHECK(vdi_png_write(path, &a) == VDI_IMG_OK, "overwrite");
    CHECK(vdi_png_read(path, &b) == VDI_IMG_OK && b.pixels[0] == a.pixels[0], "overwritten");
    vdi_rgb8_free(&b);
    vdi_rgb8_free(&a);

    /* Grey 8-bit. */
    {
        unsigned char g[2] = { 10, 250 };
        snprintf(path, sizeof path, "%s/grey.png", dir);
        CHECK(write_raw_png(path, 2, 1, 8, PNG_COLOR_TYPE_GRAY, g, 2, NULL, 0, NULL, 0), "raw");
        CHECK(vdi_png_read(path, &b) == VDI_IMG_OK, "grey read");
        CHECK(b.pixels[0] == 10 && b.pixels[1] == 10 && b.pixels[2] == 10 &&
              b.pixels[3] == 250, "grey values");
        vdi_rgb8_free(&b);
    }
    /* RGBA 16-bit: scaled with rounding, then alpha over black. */
    {
        unsigned char d[8] = { 0xff, 0xff, 0x80, 0x80, 0x00, 0x00, 0x80, 0x00 };
        snprintf(path, sizeof path, "%s/rgba16.png", dir);
        CHECK(write_raw_png(path, 1, 1, 16, PNG_COLOR_TYPE_RGBA, d, 8, NULL, 0, NULL, 0), "raw");
        CHECK(vdi_png_read(path, &b) == VDI_IMG_OK, "rgba16 read");
        /* 16-bit -> 8: 255, 128, 0, alpha 0x8000 -> 128; 255*128/255 = 128,
         * 128*128/255 = 64.25 -> 64. */
        CHECK(b.pixels[0] == 128 && b.pixels[1] == 64 && b.pixels[2] == 0,
              "rgba16 values %d %d %d", b.pixels[0], b.pixels[1], b.pixels[2]);
        vdi_rgb8_free(&b);
    }
    /* Palette with transparency, 4-bit. */
    {
        png_color pal[2] = { { 255, 0, 0 }, { 0, 0, 255 } };
        png_byte trns[2] = { 255, 0 };
        unsigned char d[1] = { 0x01 };  /* two pixels: index 0, index 1 */
        snprintf(path, sizeof path, "%s/pal.png", dir);
        CHECK(write_raw_png(path, 2, 1, 4, PNG_COLOR_TYPE_PALETTE, d, 1, pal, 2, trns, 2), "raw");
        CHECK(vdi_png_read(path, &b) == VDI_IMG_OK, "palette read");
        CHECK(b.pixels[0] == 255 && b.pixels[1] == 0 && b.pixels[2] == 0 &&
              b.pixels[3] == 0 && b.pixels[5] == 0, "palette values");
        vdi_rgb8_free(&b);
    }
    /* Errors: missing file, not a PNG, a truncated PNG. */
    snprintf(path, sizeof path, "%s/missing.png", dir);
    CHECK(vdi_png_read(path, &b) == VDI_IMG_ERR_IO, "missing");
    snprintf(path, sizeof path, "%s/text.png", dir);
    f = fopen(path, "wb");
    if (f) {
        fputs("this is not a png file at all", f);
        fclose(f);
    }
    CHECK(vdi_png_read(path, &b) == VDI_IMG_ERR_PNG && b.pixels == NULL, "not png");
    {
        unsigned char buf[4096];
        size_t got;
        snprintf(path, sizeof path, "%s/rt.png", dir);
        f = fopen(path, "rb");
        got = f ? fread(buf, 1, sizeof buf, f) : 0;
        if (f)
            fclose(f);
        snprintf(path, sizeof path, "%s/cut.png", dir);
        f = fopen(path, "wb");
        if (f) {
            fwrite(buf, 1, got / 2, f);
            fclose(f);
        }
        CHECK(got > 100 && vdi_png_read(path, &b) == VDI_IMG_ERR_PNG, "truncated");
    }
    snprintf(path, sizeof path, "%s/no/such/dir/x.png", dir);
    CHECK(vdi_rgb8_alloc(&a, 2, 2) == VDI_IMG_OK, "alloc");
    memset(a.pixels, 0, 12);
    CHECK(vdi_png_write(path, &a) == VDI_IMG_ERR_IO, "unwritable");
    vdi_rgb8_free(&a);
    CHECK(vdi_rgb8_alloc(&a, 0, 2) == VDI_IMG_ERR_ARG, "zero size");
}

int main(void)
{
    char dir[] = "/tmp/vdi_test_image.XXXXXX";
    char cmd[600];
    CHECK(strcmp(vdi_img_result_string(VDI_IMG_ERR_SIZE), "unknown result code") != 0, "str");
    CHECK(strcmp(vdi_img_result_string((vdi_img_result)99), "unknown result code") == 0, "str");
    CHECK(strcmp(vdi_img_result_string((vdi_img_result)-1), "unknown result code") == 0, "str");
    test_metrics();
    test_composite();
    if (!mkdtemp(dir)) {
        fprintf(stderr, "mkdtemp failed\n");
        return 1;
    }
    test_png(dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", dir);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("image: all checks passed\n");
    return 0;
}
