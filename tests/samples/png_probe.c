/* png_probe.c — prints the R G B values of pixel (X, Y) of a PNG (row 0 at
 * the top), or its size with no coordinates: for the shell tests of
 * tests/samples.   png_probe FILE.png [X Y] */
#include <stdio.h>
#include <stdlib.h>

#include "vdi_image.h"

int main(int argc, char **argv)
{
    vdi_rgb8 img;
    vdi_img_result r;
    long x, y;
    const uint8_t *p;

    if (argc != 2 && argc != 4) {
        fprintf(stderr, "usage: png_probe FILE.png [X Y]\n");
        return 1;
    }
    if ((r = vdi_png_read(argv[1], &img)) != VDI_IMG_OK) {
        fprintf(stderr, "png_probe: %s: %s\n", argv[1], vdi_img_result_string(r));
        return 2;
    }
    if (argc == 2) {
        printf("%u %u\n", img.width, img.height);
        vdi_rgb8_free(&img);
        return 0;
    }
    x = atol(argv[2]);
    y = atol(argv[3]);
    if (x < 0 || y < 0 || x >= (long)img.width || y >= (long)img.height) {
        fprintf(stderr, "png_probe: (%ld, %ld) is outside %ux%u\n", x, y, img.width,
                img.height);
        vdi_rgb8_free(&img);
        return 2;
    }
    p = img.pixels + ((size_t)y * img.width + (size_t)x) * 3;
    printf("%u %u %u\n", p[0], p[1], p[2]);
    vdi_rgb8_free(&img);
    return 0;
}
