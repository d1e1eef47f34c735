/* screenshot.c — scene_screenshot (scene.h): the framebuffer as a PNG,
 * apart from scene.c so that a program without libpng (the web page) can
 * link the rest. */
#include <GLES2/gl2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"
#include "vdi_image.h"

int scene_screenshot(const char *path, uint32_t width, uint32_t height, char *err,
                     size_t errlen)
{
    vdi_rgb8 img = {0, 0, NULL};
    unsigned char *rgba;
    vdi_img_result ir;
    uint32_t x, y;

    if (vdi_rgb8_alloc(&img, width, height) != VDI_IMG_OK ||
        !(rgba = malloc((size_t)width * height * 4))) {
        vdi_rgb8_free(&img);
        snprintf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, (GLsizei)width, (GLsizei)height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    /* GL's row 0 is the bottom one */
    for (y = 0; y < height; y++)
        for (x = 0; x < width; x++)
            memcpy(img.pixels + ((size_t)y * width + x) * 3,
                   rgba + ((size_t)(height - 1 - y) * width + x) * 4, 3);
    free(rgba);
    ir = vdi_png_write(path, &img);
    vdi_rgb8_free(&img);
    if (ir != VDI_IMG_OK) {
        snprintf(err, errlen, "%s: %s", path, vdi_img_result_string(ir));
        return -1;
    }
    return 0;
}
