/* scene.h — what the viewer and the kiosk share: one .vdi file loaded into
 * the GLES2 runtime on the current context, drawn for an orbit_view into the
 * default framebuffer, and a screenshot of that framebuffer. */
#ifndef VDI_SAMPLES_SCENE_H
#define VDI_SAMPLES_SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "orbit.h"
#include "vdi_gles2.h"

typedef struct scene {
    vdi_gles2 *r;             /* NULL: nothing loaded */
    vdi_header h;             /* the file's header: generating camera, box */
    uint64_t supersegments;
    double load_ms;
    vdi_gles2_result result;  /* of the renderer's creation or of the
                                 last scene_draw, when it failed */
} scene;

/* Reads the file, takes its header and creates the renderer (decoding tile
 * by tile). On failure the scene is empty and err holds "path: reason"
 * (for a .vdi the broken spec rule); returns 0 on success. */
int scene_load(scene *s, const char *path, vdi_gles2_get_proc_fn get_proc,
               void *get_proc_user, char *err, size_t errlen);

/* The same from file bytes already in memory (not kept), with the
 * runtime's options; `name` prefixes the error. */
int scene_load_memory(scene *s, const char *name, const void *data, size_t size,
                      const vdi_gles2_options *opt, char *err, size_t errlen);

/* Clears the default framebuffer (width x height pixels) to black and
 * draws the scene for view o; 0 on success, else err names the reason. */
int scene_draw(scene *s, const orbit_view *o, uint32_t width, uint32_t height,
               char *err, size_t errlen);

void scene_free(scene *s);

/* Writes the bound framebuffer's width x height pixels as an RGB PNG (row 0
 * at the top); 0 on success. */
int scene_screenshot(const char *path, uint32_t width, uint32_t height, char *err,
                     size_t errlen);

#endif
