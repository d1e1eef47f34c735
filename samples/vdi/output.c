/* output.c — where the vdi tool writes its results ("-" is stdout, any
 * other path goes through a temporary file renamed on success) and reads
 * its PNG inputs ("-" is stdin) (cli.h). */
#include "cli.h"

#include <errno.h>
#include <string.h>
#include <sys/stat.h>

vdi_img_result cli_png_read(const char *path, vdi_rgb8 *img)
{
    struct stat st;
    if (strcmp(path, "-") == 0)
        return vdi_png_read_file(stdin, img);
    /* a directory opens for reading; say what it is */
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        errno = EISDIR;
        return VDI_IMG_ERR_IO;
    }
    return vdi_png_read(path, img);
}

vdi_img_result cli_png_write(const char *path, const vdi_rgb8 *img)
{
    if (strcmp(path, "-") == 0)
        return vdi_png_write_file(stdout, img);
    return vdi_png_write(path, img);
}

vdi_result cli_vdi_write(const vdi_image *img, const char *path, uint64_t *bytes,
                         vdi_error *err)
{
    vdi_result r;
    struct stat st;
    size_t size = 0;
    if (strcmp(path, "-") != 0) {
        r = vdi_write_path(img, NULL, path, err);
        if (r == VDI_OK && bytes)
            *bytes = stat(path, &st) == 0 ? (uint64_t)st.st_size : 0;
        return r;
    }
    r = vdi_write_size(img, NULL, &size, err);
    if (r == VDI_OK)
        r = vdi_write_file(img, NULL, stdout, err);
    if (r == VDI_OK && fflush(stdout) != 0) {
        snprintf(err->message, sizeof err->message, "%s", strerror(errno));
        err->rule[0] = '\0';
        r = VDI_ERR_IO;
    }
    if (r == VDI_OK && bytes)
        *bytes = (uint64_t)size;
    return r;
}

const char *cli_img_message(vdi_img_result r)
{
    return r == VDI_IMG_ERR_IO && errno ? strerror(errno) : vdi_img_result_string(r);
}
