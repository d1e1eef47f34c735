/* vdi_image.h — RGB images for the tools and tests: PNG I/O through libpng,
 * compositing a float RGBA image over a background, and the image metrics of
 * ../shared/CLI.md (`vdi diff`). Internal to the project (not installed).
 *
 * How to use it
 *   vdi_rgb8_alloc(&img, w, h);                      an 8-bit RGB image
 *   vdi_rgba_to_rgb8(rgba, w, h, NULL, &img);        a renderer's output, over black
 *   vdi_png_write("out.png", &img);                  or vdi_png_read()
 *   vdi_metrics_compute(&a, &b, &m);                 rmse, psnr, ssim, max_abs
 *   vdi_rgb8_free(&img);
 *
 * Every call returns a vdi_img_result (vdi_img_result_string() names it);
 * the library never prints, exits or asserts, and PNG sizes are checked
 * against VDI_IMG_MAX_DIM and size_t before anything is allocated. */
#ifndef VDI_IMAGE_H
#define VDI_IMAGE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum vdi_img_result {
    VDI_IMG_OK = 0,
    VDI_IMG_ERR_ARG,
    VDI_IMG_ERR_NOMEM,
    VDI_IMG_ERR_IO,
    VDI_IMG_ERR_PNG,       /* libpng rejected the file */
    VDI_IMG_ERR_SIZE,      /* the two images differ in size */
    VDI_IMG_RESULT_COUNT
} vdi_img_result;
const char *vdi_img_result_string(vdi_img_result r);

/* Largest width or height this library allocates or reads (PNG files
 * claiming more are rejected before any allocation). */
#define VDI_IMG_MAX_DIM 65536u

/* 8-bit RGB, row-major, row 0 at the top. */
typedef struct vdi_rgb8 {
    uint32_t width, height;
    uint8_t *pixels;       /* width*height*3 */
} vdi_rgb8;

vdi_img_result vdi_rgb8_alloc(vdi_rgb8 *img, uint32_t width, uint32_t height);
void vdi_rgb8_free(vdi_rgb8 *img);

/* Reads any PNG (converted to 8-bit RGB: palette and grey expanded, 16-bit
 * scaled with rounding, alpha composited over black). libpng's warnings are
 * swallowed; errors come back as VDI_IMG_ERR_PNG. `out` is overwritten
 * (free it with vdi_rgb8_free). */
vdi_img_result vdi_png_read(const char *path, vdi_rgb8 *out);
/* The same from an open stream (stdin for `-`); the stream stays open. */
vdi_img_result vdi_png_read_file(FILE *f, vdi_rgb8 *out);
/* Writes 8-bit RGB through a temporary file renamed on success. */
vdi_img_result vdi_png_write(const char *path, const vdi_rgb8 *img);
/* Writes 8-bit RGB to an open stream (stdout for `-o -`), then flushes it. */
vdi_img_result vdi_png_write_file(FILE *f, const vdi_rgb8 *img);

/* Premultiplied float RGBA (row 0 at the top) composited over an 8-bit
 * background: out = c + (1 - a) bg, rounded to nearest, clamped (NaN -> 0).
 * `out` must already be allocated at width x height (vdi_rgb8_alloc);
 * otherwise VDI_IMG_ERR_ARG and nothing is written. background NULL: black. */
vdi_img_result vdi_rgba_to_rgb8(const float *rgba, uint32_t width,
                                uint32_t height, const uint8_t background[3],
                                vdi_rgb8 *out);

/* Text in a 6x10 bitmap font (printable ASCII; anything else draws '?'):
 * vdi_rgb8_text draws `text` with its top-left corner at (x, y), each font
 * pixel a scale x scale square of colour rgb, clipped to the image. */
#define VDI_FONT_W 6
#define VDI_FONT_H 10
void vdi_font_glyph(int c, uint8_t rows[VDI_FONT_H]);
void vdi_rgb8_text(vdi_rgb8 *img, int x, int y, int scale, const uint8_t rgb[3],
                   const char *text);

typedef struct vdi_metrics {
    double rmse;     /* 8-bit units, over all R, G, B samples */
    double psnr;     /* dB, peak 255, capped at 100 (identical images: 100) */
    double ssim;     /* Wang et al. 2004, 11x11 Gaussian sigma 1.5, K1 0.01,
                        K2 0.03, mean of the per-channel mean SSIM */
    double max_abs;  /* largest absolute difference of one sample */
} vdi_metrics;

vdi_img_result vdi_metrics_compute(const vdi_rgb8 *a, const vdi_rgb8 *b,
                                   vdi_metrics *m);

#ifdef __cplusplus
}
#endif
#endif
