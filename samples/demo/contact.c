/* contact.c — `vdi-contact`: lays PNG images out on a grid, row by row, for
 * the contact sheet of `make demo` (VDI renders in the top row, raycasts of
 * the same views below).
 *
 *   vdi-contact -o SHEET.png --cols N [--gap PX] [--background R,G,B]
 *               [--row-labels A,B,...] [--col-labels A,B,...] IMG.png...
 *
 * Every cell is as large as the largest input; an image smaller than its
 * cell sits in the cell's top-left corner. Row labels go in a column on the
 * left, column labels in a row on top (image/font.c's 6x10 font). Exit 0,
 * 1 on a usage error, 2 when an image cannot be read or written. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vdi_image.h"

static int usage(void)
{
    fprintf(stderr, "usage: vdi-contact -o SHEET.png --cols N [--gap PX] "
                    "[--background R,G,B] [--row-labels A,B,...] [--col-labels A,B,...] "
                    "IMG.png...\n");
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

/* Label k (from 0) of the comma-separated list, into buf; "" past its end. */
static const char *label(const char *list, long k, char *buf, size_t cap)
{
    size_t n;
    buf[0] = '\0';
    for (; list && k > 0; k--) {
        list = strchr(list, ',');
        list = list ? list + 1 : NULL;
    }
    if (!list)
        return buf;
    n = strcspn(list, ",");
    n = n < cap - 1 ? n : cap - 1;
    memcpy(buf, list, n);
    buf[n] = '\0';
    return buf;
}

/* The longest label of a list, in characters. */
static size_t longest(const char *list)
{
    size_t m = 0;
    while (list && *list) {
        size_t n = strcspn(list, ",");
        m = n > m ? n : m;
        list += n + (list[n] == ',');
    }
    return m;
}

int main(int argc, char **argv)
{
    const char *out = NULL, *row_labels = NULL, *col_labels = NULL;
    static const uint8_t ink[3] = {230, 230, 230};
    char buf[128];
    long cols = 0, gap = 4;
    uint8_t bg[3] = {32, 32, 32};
    int first = 0, n, i, rc = 0;
    vdi_rgb8 *img, sheet = {0, 0, NULL};
    uint32_t cw = 0, ch = 0, rows, lx = 0, ly = 0;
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
        } else if (strcmp(argv[i], "--row-labels") == 0 && i + 1 < argc) {
            row_labels = argv[++i];
        } else if (strcmp(argv[i], "--col-labels") == 0 && i + 1 < argc) {
            col_labels = argv[++i];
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
    /* The label column and row: the longest label, one line of text. */
    if (longest(row_labels) > 100 || longest(col_labels) > 100)
        return usage();
    if (row_labels)
        lx = (uint32_t)(longest(row_labels) * VDI_FONT_W + (size_t)gap);
    if (col_labels)
        ly = VDI_FONT_H + (uint32_t)gap;
    /* Inputs are PNGs that libpng accepted, at most 2^31 pixels a side; the
     * sheet of at most 64 columns of them can still overflow 32 bits, so the
     * size is checked in 64 bits before it is allocated. */
    {
        uint64_t sw = lx + (uint64_t)cols * cw + (uint64_t)(cols + 1) * (uint64_t)gap;
        uint64_t sh = ly + (uint64_t)rows * ch + (uint64_t)(rows + 1) * (uint64_t)gap;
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
        uint32_t x0 = lx + (uint32_t)gap + (uint32_t)(i % cols) * (cw + (uint32_t)gap);
        uint32_t y0 = ly + (uint32_t)gap + (uint32_t)(i / cols) * (ch + (uint32_t)gap);
        uint32_t y;
        for (y = 0; y < img[i].height; y++)
            memcpy(sheet.pixels + ((size_t)(y0 + y) * sheet.width + x0) * 3,
                   img[i].pixels + (size_t)y * img[i].width * 3,
                   (size_t)img[i].width * 3);
    }
    for (i = 0; row_labels && i < (int)rows; i++)
        vdi_rgb8_text(&sheet, (int)gap, (int)(ly + (uint32_t)gap + (uint32_t)i * (ch + (uint32_t)gap) +
                                            (ch > VDI_FONT_H ? (ch - VDI_FONT_H) / 2 : 0)),
                      1, ink, label(row_labels, i, buf, sizeof buf));
    for (i = 0; col_labels && i < cols; i++)
        vdi_rgb8_text(&sheet, (int)(lx + (uint32_t)gap + (uint32_t)i * (cw + (uint32_t)gap)),
                      (int)gap, 1, ink, label(col_labels, i, buf, sizeof buf));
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
