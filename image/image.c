/* image.c — result strings, allocation and compositing of libvdi_image. */
#include "vdi_image.h"

#include <math.h>
#include <stdlib.h>

static const char *const result_strings[] = {
    "ok",
    "invalid argument",
    "out of memory",
    "input/output error",
    "not a PNG file or a damaged one",
    "the images differ in size",
};
typedef char vdi__img_result_strings_match
    [(sizeof result_strings / sizeof result_strings[0]) == VDI_IMG_RESULT_COUNT ? 1 : -1];

const char *vdi_img_result_string(vdi_img_result r)
{
    if ((int)r < 0 || (int)r >= VDI_IMG_RESULT_COUNT)
        return "unknown result code";
    return result_strings[r];
}

vdi_img_result vdi_rgb8_alloc(vdi_rgb8 *img, uint32_t width, uint32_t height)
{
    size_t n;
    if (!img)
        return VDI_IMG_ERR_ARG;
    img->width = img->height = 0;
    img->pixels = NULL;
    if (width == 0 || height == 0 || width > VDI_IMG_MAX_DIM || height > VDI_IMG_MAX_DIM)
        return VDI_IMG_ERR_ARG;
    /* width, height <= 2^16: the product times 4 fits 64 bits; it must also
     * fit size_t (32-bit builds), with room for png.c's RGBA rows. */
    if ((uint64_t)width * height * 4 > (uint64_t)SIZE_MAX)
        return VDI_IMG_ERR_NOMEM;
    n = (size_t)width * height;
    img->pixels = malloc(n * 3);
    if (!img->pixels)
        return VDI_IMG_ERR_NOMEM;
    img->width = width;
    img->height = height;
    return VDI_IMG_OK;
}

void vdi_rgb8_free(vdi_rgb8 *img)
{
    if (!img)
        return;
    free(img->pixels);
    img->pixels = NULL;
    img->width = img->height = 0;
}

/* A value in 8-bit units to a code: round to nearest, clamp to 0..255.
 * NaN (never produced by our renderers, but this is the last line before a
 * file) maps to 0 rather than to an undefined conversion. */
static uint8_t to_code(double v)
{
    if (!(v > 0.0))
        return 0;
    if (v >= 255.0)
        return 255;
    return (uint8_t)(v + 0.5);
}

vdi_img_result vdi_rgba_to_rgb8(const float *rgba, uint32_t width,
                                uint32_t height, const uint8_t background[3],
                                vdi_rgb8 *out)
{
    static const uint8_t black[3] = { 0, 0, 0 };
    size_t i, n;
    if (!rgba || !out || !out->pixels || out->width != width || out->height != height)
        return VDI_IMG_ERR_ARG;
    if (!background)
        background = black;
    n = (size_t)width * height;
    for (i = 0; i < n; i++) {
        const float *p = rgba + 4 * i;
        double t = 1.0 - (double)p[3];
        int c;
        /* out = c + (1 - a) bg, premultiplied "over" (CLI.md, Images). */
        for (c = 0; c < 3; c++)
            out->pixels[3 * i + c] =
                to_code(255.0 * (double)p[c] + t * (double)background[c]);
    }
    return VDI_IMG_OK;
}
