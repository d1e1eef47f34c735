/* render_gl.c — the gles2 and osmesa backends of `vdi render`: the
 * runtime-gles2 library on a headless context, drawing into an RGBA8
 * framebuffer object that is read back.
 *
 *   gles2   EGL on Mesa's surfaceless platform (EGL_MESA_platform_surfaceless),
 *           an OpenGL ES 2 context (Mesa reports ES 3.2; the runtime keeps
 *           to ES 2.0 itself), entry points from eglGetProcAddress.
 *   osmesa  libOSMesa.so.8 opened at run time with RTLD_LOCAL, so that its
 *           copy of Mesa's GL symbols never interposes on the EGL/GLES
 *           libraries linked into this program; entry points from
 *           OSMesaGetProcAddress. A desktop compatibility context runs the
 *           GLSL ES 1.00 shaders through GL_ARB_ES2_compatibility.
 *
 * VDI_GLES2_IGNORE in the environment is passed as the runtime's
 * ignore_extensions (e.g. "GL_OES_element_index_uint" for the 16-bit
 * index path); VDI_GLES2_PATH ("boxes" or "walk") and VDI_GLES2_TILE (lists
 * per tile side) set options.path and options.tile, VDI_GLES2_SCALE
 * calls vdi_gles2_set_scale, and VDI_GLES2_LEVEL=1 builds the coarse level
 * (options.coarse_level) and draws it (vdi_gles2_set_level), for
 * measurements of one path or level against the other. The first frame also counts fragments (a second, counting
 * draw after the timed one) for the fragments/covered_pixels report. */
#include "render_backend.h"
#include "cli.h"
#include "vdi_gles2.h"

#include "egl_surfaceless.h"
#include <GLES2/gl2.h>
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

/* OSMesa's interface, declared here: the program never links libOSMesa. */
#define VDI_OSMESA_RGBA 0x1908
typedef void *vdi_osmesa_ctx;
typedef vdi_osmesa_ctx (*osmesa_create_fn)(unsigned format, int depth, int stencil,
                                           int accum, vdi_osmesa_ctx share);
typedef unsigned char (*osmesa_make_current_fn)(vdi_osmesa_ctx c, void *buf, unsigned type,
                                                int w, int h);
typedef vdi_gles2_proc (*osmesa_get_proc_fn)(const char *name);
typedef void (*osmesa_destroy_fn)(vdi_osmesa_ctx c);

typedef struct gl_fns {
    PFNGLGENFRAMEBUFFERSPROC GenFramebuffers;
    PFNGLBINDFRAMEBUFFERPROC BindFramebuffer;
    PFNGLFRAMEBUFFERTEXTURE2DPROC FramebufferTexture2D;
    PFNGLCHECKFRAMEBUFFERSTATUSPROC CheckFramebufferStatus;
    PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers;
    PFNGLGENTEXTURESPROC GenTextures;
    PFNGLBINDTEXTUREPROC BindTexture;
    PFNGLTEXIMAGE2DPROC TexImage2D;
    PFNGLDELETETEXTURESPROC DeleteTextures;
    PFNGLVIEWPORTPROC Viewport;
    PFNGLCLEARCOLORPROC ClearColor;
    PFNGLCLEARPROC Clear;
    PFNGLREADPIXELSPROC ReadPixels;
    PFNGLPIXELSTOREIPROC PixelStorei;
    PFNGLFINISHPROC Finish;
} gl_fns;

typedef struct gl_ctx {
    int osmesa;
    egl_surfaceless egl;
    void *lib;
    vdi_osmesa_ctx osm;
    osmesa_make_current_fn osm_make_current;
    osmesa_get_proc_fn osm_get_proc;
    osmesa_destroy_fn osm_destroy;
    unsigned char osm_buf[4];
    gl_fns gl;
    GLuint fbo, tex;
    uint32_t width, height;
    unsigned char *px;
    vdi_gles2 *r;
    int frames;
} gl_ctx;

static vdi_gles2_proc osmesa_proc(void *user, const char *name)
{
    gl_ctx *c = (gl_ctx *)user;
    return c->osm_get_proc(name);
}

/* dlsym gives an object pointer; POSIX guarantees function pointers share
 * its representation, and memcpy keeps ISO C's conversion rules. */
static int sym(void *lib, const char *name, void *fn_out, size_t fn_size)
{
    void *p = dlsym(lib, name);
    if (!p || fn_size != sizeof p)
        return 0;
    memcpy(fn_out, &p, sizeof p);
    return 1;
}

static int load_fns(gl_ctx *c)
{
    vdi_gles2_get_proc_fn gp = c->osmesa ? osmesa_proc : egl_surfaceless_proc;
    int ok = 1;
#define GET(name)                                                              \
    do {                                                                       \
        vdi_gles2_proc p_ = gp(c, "gl" #name);                                 \
        if (!p_)                                                               \
            ok = 0;                                                            \
        memcpy(&c->gl.name, &p_, sizeof p_);                                   \
    } while (0)
    GET(GenFramebuffers);
    GET(BindFramebuffer);
    GET(FramebufferTexture2D);
    GET(CheckFramebufferStatus);
    GET(DeleteFramebuffers);
    GET(GenTextures);
    GET(BindTexture);
    GET(TexImage2D);
    GET(DeleteTextures);
    GET(Viewport);
    GET(ClearColor);
    GET(Clear);
    GET(ReadPixels);
    GET(PixelStorei);
    GET(Finish);
#undef GET
    return ok;
}

static int osmesa_up(gl_ctx *c, char *err, size_t errlen)
{
    osmesa_create_fn create;
    c->lib = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
    if (!c->lib) {
        snprintf(err, errlen, "cannot open libOSMesa.so.8 (install libosmesa6)");
        return -1;
    }
    if (!sym(c->lib, "OSMesaCreateContextExt", &create, sizeof create) ||
        !sym(c->lib, "OSMesaMakeCurrent", &c->osm_make_current, sizeof c->osm_make_current) ||
        !sym(c->lib, "OSMesaGetProcAddress", &c->osm_get_proc, sizeof c->osm_get_proc) ||
        !sym(c->lib, "OSMesaDestroyContext", &c->osm_destroy, sizeof c->osm_destroy)) {
        snprintf(err, errlen, "libOSMesa.so.8 lacks the OSMesa entry points");
        return -1;
    }
    c->osm = create(VDI_OSMESA_RGBA, 0, 0, 0, NULL);
    /* The default framebuffer is a 1x1 dummy: drawing goes to our FBO. */
    if (!c->osm || !c->osm_make_current(c->osm, c->osm_buf, GL_UNSIGNED_BYTE, 1, 1)) {
        snprintf(err, errlen, "cannot create or bind an OSMesa context");
        return -1;
    }
    return 0;
}

static void gl_close(void *p)
{
    gl_ctx *c = (gl_ctx *)p;
    if (!c)
        return;
    if (c->r)
        vdi_gles2_destroy(c->r);
    if (c->fbo)
        c->gl.DeleteFramebuffers(1, &c->fbo);
    if (c->tex)
        c->gl.DeleteTextures(1, &c->tex);
    if (c->osm)
        c->osm_destroy(c->osm);
    if (c->lib)
        dlclose(c->lib);
    egl_surfaceless_close(&c->egl);
    free(c->px);
    free(c);
}

/* llvmpipe mallocs its binned scene (tens of MB at a million boxes) and
 * frees it after every draw; glibc gives the top of the heap back to the
 * kernel (brk) past a 128 KiB trim threshold and maps big blocks afresh, so
 * each frame page-faults and zeroes that memory again: 2600 brk calls in 5
 * frames of the lidc2 VDI, a fifth of the application thread in the
 * kernel. Keeping freed memory in the process (the process's policy, hence
 * here and not in the library) roughly halved the frame time there
 * (docs/runtime-gles2.md). Other C libraries keep their own policy. */
static void keep_freed_memory(void)
{
#ifdef __GLIBC__
    static int done;
    if (done)
        return;
    done = 1;
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);   /* glibc's upper limit */
    mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
    mallopt(M_TOP_PAD, 64 * 1024 * 1024);
#endif
}

static int gl_open_common(int osmesa, void **ctx, const unsigned char *data, size_t size,
                          uint32_t width, uint32_t height, render_load_info *info, char *err,
                          size_t errlen)
{
    gl_ctx *c = (gl_ctx *)calloc(1, sizeof *c);
    vdi_gles2_options opt;
    const char *env;
    vdi_gles2_stats st;
    vdi_gles2_result gr;
    uint32_t level;
    vdi_error e;
    double t0 = cli_now_ms();
    *ctx = NULL;
    keep_freed_memory();
    if (!c) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    c->osmesa = osmesa;
    c->egl.dpy = EGL_NO_DISPLAY;
    c->egl.ctx = EGL_NO_CONTEXT;
    c->width = width;
    c->height = height;
    if ((osmesa ? osmesa_up(c, err, errlen) : egl_surfaceless_open(&c->egl, err, errlen)) != 0 ||
        !load_fns(c)) {
        if (!err[0])
            snprintf(err, errlen, "GL entry points missing");
        gl_close(c);
        return -1;
    }
    c->px = (unsigned char *)malloc((size_t)width * height * 4);
    if (!c->px) {
        snprintf(err, errlen, "out of memory");
        gl_close(c);
        return -1;
    }
    c->gl.GenTextures(1, &c->tex);
    c->gl.BindTexture(GL_TEXTURE_2D, c->tex);
    c->gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, (GLsizei)width, (GLsizei)height, 0, GL_RGBA,
                     GL_UNSIGNED_BYTE, NULL);
    c->gl.GenFramebuffers(1, &c->fbo);
    c->gl.BindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    c->gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, c->tex, 0);
    if (c->gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        snprintf(err, errlen, "the RGBA8 framebuffer object is incomplete");
        gl_close(c);
        return -1;
    }
    memset(&opt, 0, sizeof opt);
    opt.get_proc_address = osmesa ? osmesa_proc : egl_surfaceless_proc;
    opt.get_proc_user = c;
    opt.ignore_extensions = getenv("VDI_GLES2_IGNORE");
    if ((env = getenv("VDI_GLES2_PATH")) != NULL)
        opt.path = strcmp(env, "boxes") == 0 ? VDI_GLES2_PATH_BOXES
                 : strcmp(env, "walk") == 0 ? VDI_GLES2_PATH_WALK : -1;
    if ((env = getenv("VDI_GLES2_TILE")) != NULL)
        opt.tile = (uint32_t)strtoul(env, NULL, 10);
    if ((env = getenv("VDI_GLES2_SNAP")) != NULL)
        opt.snap_bits = (uint32_t)strtoul(env, NULL, 10);
    level = (env = getenv("VDI_GLES2_LEVEL")) != NULL ? (uint32_t)strtoul(env, NULL, 10) : 0;
    opt.coarse_level = level > 0;
    memset(&e, 0, sizeof e);
    gr = vdi_gles2_create_from_memory(data, size, NULL, &opt, &c->r, &e);
    if (gr != VDI_GLES2_OK) {
        if (gr == VDI_GLES2_ERR_FORMAT)
            snprintf(err, errlen, "%s%s%s", e.rule, e.rule[0] ? " " : "",
                     e.message[0] ? e.message : vdi_gles2_result_string(gr));
        else
            snprintf(err, errlen, "%s", vdi_gles2_result_string(gr));
        gl_close(c);
        return -1;
    }
    if ((env = getenv("VDI_GLES2_SCALE")) != NULL &&
        (gr = vdi_gles2_set_scale(c->r, (uint32_t)strtoul(env, NULL, 10))) != VDI_GLES2_OK) {
        snprintf(err, errlen, "VDI_GLES2_SCALE: %s", vdi_gles2_result_string(gr));
        gl_close(c);
        return -1;
    }
    if (level && (gr = vdi_gles2_set_level(c->r, level)) != VDI_GLES2_OK) {
        snprintf(err, errlen, "VDI_GLES2_LEVEL: %s", vdi_gles2_result_string(gr));
        gl_close(c);
        return -1;
    }
    vdi_gles2_get_stats(c->r, &st);
    info->load_ms = cli_now_ms() - t0;
    info->gpu_bytes = st.gpu_bytes;
    info->supersegments = st.supersegments;
    *ctx = c;
    return 0;
}

static int gles2_open(void **ctx, const unsigned char *data, size_t size, uint32_t width,
                      uint32_t height, render_load_info *info, char *err, size_t errlen)
{
    return gl_open_common(0, ctx, data, size, width, height, info, err, errlen);
}

static int osmesa_open(void **ctx, const unsigned char *data, size_t size, uint32_t width,
                       uint32_t height, render_load_info *info, char *err, size_t errlen)
{
    return gl_open_common(1, ctx, data, size, width, height, info, err, errlen);
}

static int gl_frame(void *p, const double view[16], const double proj[16], float *rgba,
                    render_frame_info *info, char *err, size_t errlen)
{
    gl_ctx *c = (gl_ctx *)p;
    vdi_gles2_result gr;
    vdi_gles2_stats st;
    double t0;
    uint32_t x, y;
    gr = vdi_gles2_set_view(c->r, view, proj, 0, 0, c->width, c->height);
    if (gr != VDI_GLES2_OK) {
        snprintf(err, errlen, "set_view: %s", vdi_gles2_result_string(gr));
        return -1;
    }
    t0 = cli_now_ms();
    c->gl.BindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    c->gl.Viewport(0, 0, (GLsizei)c->width, (GLsizei)c->height);
    c->gl.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    c->gl.Clear(GL_COLOR_BUFFER_BIT);
    gr = vdi_gles2_draw(c->r);
    if (gr != VDI_GLES2_OK) {
        snprintf(err, errlen, "draw: %s", vdi_gles2_result_string(gr));
        return -1;
    }
    c->gl.Finish();
    info->draw_ms = cli_now_ms() - t0;
    vdi_gles2_get_stats(c->r, &st);
    info->order_ms = st.order_ms + st.upload_ms;
    c->gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    c->gl.ReadPixels(0, 0, (GLsizei)c->width, (GLsizei)c->height, GL_RGBA, GL_UNSIGNED_BYTE,
                     c->px);
    /* GL rows run bottom-up; the backend contract is row 0 at the top. */
    for (y = 0; y < c->height; y++) {
        const unsigned char *src = c->px + (size_t)(c->height - 1 - y) * c->width * 4;
        float *dst = rgba + (size_t)y * c->width * 4;
        for (x = 0; x < c->width * 4; x++)
            dst[x] = (float)src[x] / 255.0f;
    }
    if (c->frames++ == 0) {
        uint64_t f = 0, cov = 0;
        if (vdi_gles2_count_fragments(c->r, &f, &cov) == VDI_GLES2_OK) {
            info->fragments = f;
            info->covered_pixels = cov;
        }
    }
    return 0;
}

const render_backend render_backend_gles2 = { "gles2", gles2_open, gl_frame, gl_close };
const render_backend render_backend_osmesa = { "osmesa", osmesa_open, gl_frame, gl_close };
