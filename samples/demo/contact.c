/* contact.c — `vdi-contact`: lays PNG images out on a grid, row by row, for
 * the contact sheet of `make demo` (VDI renders in the top row, raycasts of
 * the same views below).
 *
 *   vdi-contact -o SHEET.png --cols N [--gap PX] [--background R,G,B] IMG.png...
 *
 * Every cell is as large as the largest input; an image smaller than its
 * cell sits in the cell's top-left corner. Exit 0, 1 on a usage error, 2
 * when an image cannot be read or written. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vdi_image.h"

static int usage(void)
{
    fprintf(stderr, "usage: vdi-contact -o SHEET.png --cols N [--gap PX] "
                    "[--background R,G,B] IMG.png...\n");
    return 1;
}

/* A non-negative decimal integer no larger than max; -1 otherwise. */
static long parse_count(const char *s, long max)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (end == s || *end != '\0' || v < 0 || v > max)
        return -1;
    return v;
}

int main(int argc, char **argv)
{
    const char *out = NULL;
    long cols = 0, gap = 4;
    uint8_t bg[3] = {32, 32, 32};
    int first = 0, n, i, rc = 0;
    vdi_rgb8 *img, sheet = {0, 0, NULL};
    uint32_t cw = 0, ch = 0, rows;
    vdi_img_result r;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc) {
            out = argv[++i];
        } else if (strcmp(argv[i], "--cols") == 0 && i + 1 < argc) {
            if ((cols = parse_count(argv[++i], 64)) < 1)
                return usage();
        } else if (strcmp(argv[i], "--gap") == 0 && i + 1 < argc) {
            if ((gap = parse_count(argv[++i], 256)) < 0)
                return usage();
        } else if (strcmp(argv[i], "--background") == 0 && i + 1 < argc) {
            unsigned c[3];
            char tail;
            if (sscanf(argv[++i], "%u,%u,%u%c", &c[0], &c[1], &c[2], &tail) != 3 ||
                c[0] > 255 || c[1] > 255 || c[2] > 255)
                return usage();
            bg[0] = (uint8_t)c[0], bg[1] = (uint8_t)c[1], bg[2] = (uint8_t)c[2];
        } else if (argv[i][0] == '-') {
            return usage();
        } else {
            first = i;
            break;
        }
    }
    if (!out || cols < 1 || first == 0)
        return usage();
    n = argc - first;
    img = calloc((size_t)n, sizeof *img);
    if (!img) {
        fprintf(stderr, "vdi-contact: out of memory\n");
        return 2;
    }
    for (i = 0; i < n; i++) {
        r = vdi_png_read(argv[first + i], &img[i]);
        if (r != VDI_IMG_OK) {
            fprintf(stderr, "vdi-contact: %s: %s\n", argv[first + i],
                    vdi_img_result_string(r));
            rc = 2;
            goto done;
        }
        if (img[i].width > cw) cw = img[i].width;
        if (img[i].height > ch) ch = img[i].height;
    }
    rows = (uint32_t)((n + cols - 1) / cols);
    /* Inputs are PNGs that libpng accepted, at most 2^31 pixels a side; the
     * sheet of at most 64 columns of them can still overflow 32 bits, so the
     * size is checked in 64 bits before it is allocated. */
    {
        uint64_t sw = (uint64_t)cols * cw + (uint64_t)(cols + 1) * (uint64_t)gap;
        uint64_t sh = (uint64_t)rows * ch + (uint64_t)(rows + 1) * (uint64_t)gap;
        if (sw > 16384 || sh > 16384) {
            fprintf(stderr, "vdi-contact: sheet of %llux%llu pixels is too large\n",
                    (unsigned long long)sw, (unsigned long long)sh);
            rc = 2;
            goto done;
        }
        if (vdi_rgb8_alloc(&sheet, (uint32_t)sw, (uint32_t)sh) != VDI_IMG_OK) {
            fprintf(stderr, "vdi-contact: out of memory\n");
            rc = 2;
            goto done;
        }
    }
    for (i = 0; i < (int)(sheet.width * sheet.height); i++)
        memcpy(sheet.pixels + (size_t)i * 3, bg, 3);
    for (i = 0; i < n; i++) {
        uint32_t x0 = (uint32_t)gap + (uint32_t)(i % cols) * (cw + (uint32_t)gap);
        uint32_t y0 = (uint32_t)gap + (uint32_t)(i / cols) * (ch + (uint32_t)gap);
        uint32_t y;
        for (y = 0; y < img[i].height; y++)
            memcpy(sheet.pixels + ((size_t)(y0 + y) * sheet.width + x0) * 3,
                   img[i].pixels + (size_t)y * img[i].width * 3,
                   (size_t)img[i].width * 3);
    }
    r = vdi_png_write(out, &sheet);
    if (r != VDI_IMG_OK) {
        fprintf(stderr, "vdi-contact: %s: %s\n", out, vdi_img_result_string(r));
        rc = 2;
    }
done:
    for (i = 0; i < n; i++)
        vdi_rgb8_free(&img[i]);
    free(img);
    vdi_rgb8_free(&sheet);
    return rc;
}
