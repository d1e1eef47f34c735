/* headless.c — the shortest complete embedding of the vdi GLES2 runtime:
 * an EGL surfaceless context, a .vdi file, one frame, a PNG.
 *
 *   vdi-headless IN.vdi OUT.png [ORBIT_DEG]
 *
 * Draws the generating view rotated by ORBIT_DEG (default 0) about the
 * file's up axis, at the file's size, over black: the same image as
 * `vdi render IN.vdi -o OUT.png --orbit ORBIT_DEG`. Build it against an
 * installed vdi with
 *   cc headless.c $(pkg-config --cflags --libs vdi-gles2 egl glesv2 libpng) */
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES2/gl2.h>
#include <GLES2/gl2ext.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>

#include "vdi_gles2.h"

static vdi_gles2_proc get_proc(void *user, const char *name)
{
    (void)user;
    return (vdi_gles2_proc)eglGetProcAddress(name);
}

static int fail(const char *what, const char *why)
{
    fprintf(stderr, "vdi-headless: %s: %s\n", what, why);
    return 1;
}

int main(int argc, char **argv)
{
    static const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_ES2_BIT, EGL_NONE};
    static const EGLint ctx_attr[] = {EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE};
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display;
    EGLDisplay dpy;
    EGLContext ctx;
    EGLConfig cfg;
    EGLint n;
    vdi_gles2_options opt = {0};
    vdi_gles2 *r;
    vdi_reader *rd;
    vdi_header h;
    vdi_error err;
    vdi_gles2_result gr;
    png_image png = {0};
    GLuint fbo, rb;
    double view[16];
    unsigned char *data, *pixels;
    long size, i;
    FILE *f;

    if (argc < 3)
        return fprintf(stderr, "usage: vdi-headless IN.vdi OUT.png [ORBIT_DEG]\n"), 1;

    /* 1. the file's bytes, and its header for the generating camera */
    if (!(f = fopen(argv[1], "rb")) || fseek(f, 0, SEEK_END) || (size = ftell(f)) < 0 ||
        fseek(f, 0, SEEK_SET) || !(data = malloc((size_t)size + 1)) ||
        fread(data, 1, (size_t)size, f) != (size_t)size)
        return fail(argv[1], "cannot read");
    fclose(f);
    if (vdi_reader_open(data, (size_t)size, NULL, &rd, &err) != VDI_OK)
        return fail(argv[1], err.message);
    h = *vdi_reader_header(rd);
    vdi_reader_close(rd);

    /* 2. a GLES2 context with no window (EGL_MESA_platform_surfaceless) */
    get_display = (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!get_display ||
        (dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL)) ==
            EGL_NO_DISPLAY ||
        !eglInitialize(dpy, NULL, NULL) || !eglChooseConfig(dpy, cfg_attr, &cfg, 1, &n) ||
        n < 1 || !eglBindAPI(EGL_OPENGL_ES_API) ||
        (ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attr)) == EGL_NO_CONTEXT ||
        !eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx))
        return fail("EGL", "no surfaceless GLES2 context");

    /* 3. the runtime: load, then the view (the generating one, turned) */
    opt.get_proc_address = get_proc;
    gr = vdi_gles2_create_from_memory(data, (size_t)size, NULL, &opt, &r, &err);
    free(data);
    if (gr != VDI_GLES2_OK)
        return fail(argv[1], gr == VDI_GLES2_ERR_FORMAT ? err.message
                                                        : vdi_gles2_result_string(gr));
    vdi_camera_rotate(h.view, h.up, h.bounds_min, h.bounds_max,
                      argc > 3 ? atof(argv[3]) : 0.0, view);

    /* 4. an RGBA8 framebuffer of the file's size; draw over transparent black */
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8_OES, (GLsizei)h.width, (GLsizei)h.height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        return fail("GL", "incomplete framebuffer");
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    if ((gr = vdi_gles2_set_view(r, view, h.proj, 0, 0, h.width, h.height)) != VDI_GLES2_OK ||
        (gr = vdi_gles2_draw(r)) != VDI_GLES2_OK)
        return fail("draw", vdi_gles2_result_string(gr));

    /* 5. read back; premultiplied RGBA over black is its RGB. GL's row 0
     * is the bottom one, so the PNG is written with a negative stride. */
    pixels = malloc((size_t)h.width * h.height * 4);
    if (!pixels)
        return fail("memory", "out of memory");
    glReadPixels(0, 0, (GLsizei)h.width, (GLsizei)h.height, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
    for (i = 0; i < (long)h.width * (long)h.height; i++) {
        pixels[3 * i + 0] = pixels[4 * i + 0];
        pixels[3 * i + 1] = pixels[4 * i + 1];
        pixels[3 * i + 2] = pixels[4 * i + 2];
    }
    png.version = PNG_IMAGE_VERSION;
    png.width = h.width;
    png.height = h.height;
    png.format = PNG_FORMAT_RGB;
    if (!png_image_write_to_file(&png, argv[2], 0, pixels, -(png_int_32)(3 * h.width), NULL))
        return fail(argv[2], png.message);

    free(pixels);
    vdi_gles2_destroy(r);
    eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglTerminate(dpy);
    return 0;
}
