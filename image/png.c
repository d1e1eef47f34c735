/* png.c — PNG reading and writing through libpng. libpng reports errors by
 * longjmp; every object that must be freed after a jump is reachable from a
 * struct that lives outside the setjmp frame, so no local needs `volatile`. */
#include "vdi_image.h"

#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Libraries never print: errors jump back, warnings are dropped. */
static void png_error_fn(png_structp png, png_const_charp msg)
{
    (void)msg;
    png_longjmp(png, 1);
}
static void png_warning_fn(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

typedef struct read_state {
    FILE *f;
    int owned;             /* f was opened here (closed by read_cleanup) */
    png_structp png;
    png_infop info;
    uint8_t *rgba;         /* the decoded RGBA8 image */
    png_bytep *rows;       /* row pointers into rgba */
    vdi_rgb8 img;
} read_state;

static void read_cleanup(read_state *s)
{
    if (s->png)
        png_destroy_read_struct(&s->png, s->info ? &s->info : NULL, NULL);
    if (s->f && s->owned)
        fclose(s->f);
    free(s->rgba);
    free(s->rows);
}

/* Reads from f (path NULL) or from the file at path. */
static vdi_img_result read_png(const char *path, FILE *f, vdi_rgb8 *out)
{
    read_state *s;
    unsigned char sig[8];
    vdi_img_result res = VDI_IMG_ERR_PNG;
    png_uint_32 w, h, y, x;

    if ((!path && !f) || !out)
        return VDI_IMG_ERR_ARG;
    out->width = out->height = 0;
    out->pixels = NULL;
    s = calloc(1, sizeof *s);
    if (!s)
        return VDI_IMG_ERR_NOMEM;
    s->owned = path != NULL;
    s->f = path ? fopen(path, "rb") : f;
    if (!s->f) {
        free(s);
        return VDI_IMG_ERR_IO;
    }
    if (fread(sig, 1, 8, s->f) != 8 || png_sig_cmp(sig, 0, 8) != 0)
        goto done;
    s->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, png_error_fn,
                                    png_warning_fn);
    if (!s->png)
        goto nomem;
    s->info = png_create_info_struct(s->png);
    if (!s->info)
        goto nomem;
    if (setjmp(png_jmpbuf(s->png))) {
        /* res is only ever assigned outside this frame's jumps. */
        vdi_rgb8_free(&s->img);
        goto done;
    }
    /* Refuse huge images before libpng allocates anything for them. */
    png_set_user_limits(s->png, VDI_IMG_MAX_DIM, VDI_IMG_MAX_DIM);
    png_init_io(s->png, s->f);
    png_set_sig_bytes(s->png, 8);
    png_read_info(s->png, s->info);
    w = png_get_image_width(s->png, s->info);
    h = png_get_image_height(s->png, s->info);

    /* Normalise every colour type and depth to RGBA8. */
    png_set_expand(s->png);            /* palette, grey < 8 bit, tRNS -> alpha */
    png_set_scale_16(s->png);          /* 16 -> 8 bit with rounding */
    png_set_gray_to_rgb(s->png);
    png_set_add_alpha(s->png, 0xff, PNG_FILLER_AFTER);
    png_set_interlace_handling(s->png);
    png_read_update_info(s->png, s->info);
    if (png_get_rowbytes(s->png, s->info) != (size_t)w * 4)
        png_error(s->png, "unexpected row size");
    if (vdi_rgb8_alloc(&s->img, w, h) != VDI_IMG_OK)
        goto nomem;
    /* The whole RGBA8 image at once: interlaced files need every pass over
     * the same rows. w, h <= 2^16 (libpng's user limits) and w h 4 fits
     * size_t (vdi_rgb8_alloc checked it). */
    s->rgba = malloc((size_t)w * h * 4);
    s->rows = malloc((size_t)h * sizeof *s->rows);
    if (!s->rgba || !s->rows)
        goto nomem;
    for (y = 0; y < h; y++)
        s->rows[y] = s->rgba + (size_t)y * w * 4;
    png_read_image(s->png, s->rows);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            const uint8_t *p = s->rgba + ((size_t)y * w + x) * 4;
            uint8_t *q = s->img.pixels + ((size_t)y * w + x) * 3;
            int c;
            /* Alpha over black, rounded to nearest. */
            for (c = 0; c < 3; c++)
                q[c] = (uint8_t)((p[c] * p[3] + 127) / 255);
        }
    png_read_end(s->png, NULL);
    *out = s->img;
    s->img.pixels = NULL;
    res = VDI_IMG_OK;
    goto done;
nomem:
    vdi_rgb8_free(&s->img);
    res = VDI_IMG_ERR_NOMEM;
done:
    read_cleanup(s);
    free(s);
    return res;
}

vdi_img_result vdi_png_read(const char *path, vdi_rgb8 *out)
{
    return path ? read_png(path, NULL, out) : VDI_IMG_ERR_ARG;
}

vdi_img_result vdi_png_read_file(FILE *f, vdi_rgb8 *out)
{
    return f ? read_png(NULL, f, out) : VDI_IMG_ERR_ARG;
}

typedef struct write_state {
    FILE *f;
    png_structp png;
    png_infop info;
} write_state;

static vdi_img_result write_stream(write_state *s, const vdi_rgb8 *img)
{
    png_uint_32 y;
    s->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, png_error_fn,
                                     png_warning_fn);
    if (!s->png)
        return VDI_IMG_ERR_NOMEM;
    s->info = png_create_info_struct(s->png);
    if (!s->info)
        return VDI_IMG_ERR_NOMEM;
    if (setjmp(png_jmpbuf(s->png)))
        return VDI_IMG_ERR_IO;
    png_init_io(s->png, s->f);
    png_set_IHDR(s->png, s->info, img->width, img->height, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(s->png, s->info);
    for (y = 0; y < img->height; y++)
        png_write_row(s->png, img->pixels + (size_t)y * img->width * 3);
    png_write_end(s->png, NULL);
    return VDI_IMG_OK;
}

vdi_img_result vdi_png_write_file(FILE *f, const vdi_rgb8 *img)
{
    write_state s;
    vdi_img_result res;
    if (!f || !img || !img->pixels || img->width == 0 || img->height == 0 ||
        img->width > VDI_IMG_MAX_DIM || img->height > VDI_IMG_MAX_DIM)
        return VDI_IMG_ERR_ARG;
    memset(&s, 0, sizeof s);
    s.f = f;
    res = write_stream(&s, img);
    if (s.png)
        png_destroy_write_struct(&s.png, s.info ? &s.info : NULL);
    if (fflush(f) != 0 && res == VDI_IMG_OK)
        res = VDI_IMG_ERR_IO;
    return res;
}

vdi_img_result vdi_png_write(const char *path, const vdi_rgb8 *img)
{
    write_state s;
    vdi_img_result res;
    char *tmp;
    size_t n;
    int fd;

    if (!path || !img || !img->pixels || img->width == 0 || img->height == 0 ||
        img->width > VDI_IMG_MAX_DIM || img->height > VDI_IMG_MAX_DIM)
        return VDI_IMG_ERR_ARG;
    /* A temporary file beside the target, renamed on success: an existing
     * file is never left half-written. */
    n = strlen(path);
    tmp = malloc(n + 16);
    if (!tmp)
        return VDI_IMG_ERR_NOMEM;
    memcpy(tmp, path, n);
    memcpy(tmp + n, ".tmp.XXXXXX", 12);
    fd = mkstemp(tmp);
    if (fd < 0) {
        free(tmp);
        return VDI_IMG_ERR_IO;
    }
    memset(&s, 0, sizeof s);
    s.f = fdopen(fd, "wb");
    if (!s.f) {
        close(fd);
        res = VDI_IMG_ERR_IO;
    } else {
        res = write_stream(&s, img);
        if (s.png)
            png_destroy_write_struct(&s.png, s.info ? &s.info : NULL);
        if (fflush(s.f) != 0 && res == VDI_IMG_OK)
            res = VDI_IMG_ERR_IO;
        if (fclose(s.f) != 0 && res == VDI_IMG_OK)
            res = VDI_IMG_ERR_IO;
    }
    /* mkstemp makes the file 0600; give it the usual mode. */
    if (res == VDI_IMG_OK) {
        mode_t um = umask(0);
        umask(um);
        if (chmod(tmp, 0666 & ~um) != 0 || rename(tmp, path) != 0)
            res = VDI_IMG_ERR_IO;
    }
    if (res != VDI_IMG_OK)
        remove(tmp);
    free(tmp);
    return res;
}
