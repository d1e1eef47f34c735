/* test_gles2_render.c — golden images of the GLES2 runtime against the CPU
 * reference renderer (runtime-cpu on the same quantized codes), through the
 * gles2 (EGL surfaceless) and osmesa backends of `vdi render`
 * (samples/vdi/render_gl.c), at 22 poses per VDI (scenes.h: orbits, a
 * sphere of eyes, behind the generating eye, in its eye plane, inside the
 * volume, orthographic, grazing, far), the VDIs and bounds of golden.h, on
 * both targets (RGBA16F, and RGBA8 by ignoring
 * GL_EXT_color_buffer_half_float), on the default walk path (and its tiles
 * of 5 and 1 lists, VDI_GLES2_TILE) and on the box path
 * (VDI_GLES2_PATH=boxes) with both index paths (32-bit, and 16-bit batches
 * by ignoring GL_OES_element_index_uint), and on the box path with corners
 * snapped to 1/16 pixel as a rasterizer of 4 sub-pixel bits does
 * (VDI_GLES2_SNAP=4: docs/runtime-gles2.md, "Sub-pixel snapping"); then
 * the coarse levels of the synthetic RGBA VDI and the phantom in every
 * configuration (golden_coarse_run). tests/web/golden.c runs the same in
 * WebGL.
 *
 * Argument "softpipe": one small case only (run by test_gles2_softpipe.sh
 * with GALLIUM_DRIVER=softpipe, Mesa's second, independent rasterizer). */
#include "check.h"
#include "golden.h"

int main(int argc, char **argv)
{
    static const config all[] = {
        /* the default walk (no index buffer: the index width is the boxes') */
        { &render_backend_gles2, NULL, "gles2 walk RGBA16F", 0, NULL, NULL, 1, 1, NULL },
        { &render_backend_gles2, "GL_EXT_color_buffer_half_float", "gles2 walk RGBA8", 1, NULL,
          NULL, 1, 2, NULL },
        { &render_backend_osmesa, NULL, "osmesa walk RGBA16F", 0, NULL, NULL, 0, 0, NULL },
        { &render_backend_osmesa, "GL_EXT_color_buffer_half_float", "osmesa walk RGBA8", 1, NULL,
          NULL, 0, 0, NULL },
        { &render_backend_gles2, NULL, "gles2 boxes 32-bit RGBA16F", 0, "boxes", NULL, 1, 1, NULL },
        { &render_backend_gles2, "GL_OES_element_index_uint GL_EXT_color_buffer_half_float",
          "gles2 boxes 16-bit RGBA8", 1, "boxes", NULL, 1, 0, NULL },
        { &render_backend_osmesa, NULL, "osmesa boxes 32-bit RGBA16F", 0, "boxes", NULL, 0, 0,
          NULL },
        /* the boxes on a rasterizer with 4 sub-pixel bits (ES 2.0's least,
         * SwiftShader's), emulated by snapping the corners in box.vert */
        { &render_backend_gles2, NULL, "gles2 boxes snap 4 RGBA16F", 0, "boxes", NULL, 1, 0, "4" },
        /* walk tiles other than the default: partial tiles (5), one list (1) */
        { &render_backend_gles2, NULL, "gles2 tile 5 RGBA16F", 0, NULL, "5", 1, 0, NULL },
        { &render_backend_gles2, NULL, "gles2 tile 1 RGBA16F", 0, NULL, "1", 1, 0, NULL },
    };
    config use[sizeof all / sizeof all[0]];
    size_t c, n = 0;
    int softpipe = argc > 1 && strcmp(argv[1], "softpipe") == 0, ran;
    /* softpipe: the EGL backend with RGBA16F (walk, its tiles, boxes); the
     * grey VDI runs on the EGL paths only (time goes to the 2 shared cores) */
    for (c = 0; c < sizeof all / sizeof all[0]; c++)
        if (!softpipe || (all[c].be == &render_backend_gles2 && !all[c].rgba8))
            use[n++] = all[c];
    ran = golden_run(use, n, softpipe);
    if (ran > 0 && !softpipe && golden_coarse_run(use, n) < 0)
        ran = -1;
    if (ran < 0)
        return 1;
    if (!ran) {
        printf("no GL backend could start here (Mesa EGL surfaceless / OSMesa needed)\n");
        return 77;
    }
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("gles2 render: all checks passed\n");
    return 0;
}
