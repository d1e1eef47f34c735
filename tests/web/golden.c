/* golden.c — the GLES2 runtime in WebGL 1 (headless Chromium, ANGLE),
 * compiled with emscripten (tests/web/module.mk) and run by
 * tests/web/test_web_golden.sh on ANGLE over SwiftShader and over Mesa:
 *   1. every shader variant (shaders.h: 8 shaders x 16 variants, the walk's
 *      at 4 sets of tile, column and list bounds, the largest ones
 *      included), as the runtime composes it, compiled by ANGLE, and each
 *      program the runtime builds linked (its attribute bindings);
 *   2. the golden images of test_gles2_render (golden.h: 22 poses x 3 VDIs
 *      against runtime-cpu, compiled to wasm too, at the native bounds) on
 *      both paths, the box path with 32-bit indices and with 16-bit batches
 *      (by ignoring GL_OES_element_index_uint), and both targets (RGBA16F,
 *      and RGBA8 by ignoring GL_EXT_color_buffer_half_float);
 *   3. the coarse level (options.coarse_level, vdi_gles2_set_level) in the
 *      same configurations, against runtime-cpu's image of the coarse VDI
 *      that format/level.c builds from the same codes, at the same poses
 *      and bounds (test_gles2_level on Mesa).
 * Every line goes into <pre id="report"> (golden_shell.html); the last is
 * "golden: PASS", "golden: FAIL ..." or "golden: SKIP ...". The page's
 * query string becomes the environment: only=TEXT keeps the configurations
 * whose name contains TEXT, shaders=0 skips step 1 (for debugging). */
#include "check.h"
#include "golden.h"
#include "shaders.h"
#include "vdi_gles2.h"

#include <GLES2/gl2.h>
#include <emscripten.h>
#include <emscripten/html5.h>

/* The WebGL backend: the runtime draws into an RGBA8 framebuffer object
 * that is read back, as render_gl.c does on EGL. */
typedef struct web_ctx {
    EMSCRIPTEN_WEBGL_CONTEXT_HANDLE gl;
    uint32_t width, height;
    GLuint tex, fbo;
    unsigned char *px;
    vdi_gles2 *r;
    int frames;
} web_ctx;

/* A WebGL 1 context on the canvas of that selector, current; <= 0 if none. */
static EMSCRIPTEN_WEBGL_CONTEXT_HANDLE new_context(const char *canvas)
{
    EmscriptenWebGLContextAttributes attr;
    EMSCRIPTEN_WEBGL_CONTEXT_HANDLE gl;
    emscripten_webgl_init_context_attributes(&attr);
    attr.alpha = 1;
    attr.depth = 0;
    attr.stencil = 0;
    attr.antialias = 0;
    attr.premultipliedAlpha = 1;
    attr.majorVersion = 1;
    attr.minorVersion = 0;
    attr.enableExtensionsByDefault = 1;
    gl = emscripten_webgl_create_context(canvas, &attr);
    if (gl > 0 && emscripten_webgl_make_context_current(gl) != EMSCRIPTEN_RESULT_SUCCESS) {
        emscripten_webgl_destroy_context(gl);
        return 0;
    }
    return gl;
}

static void web_close(void *p)
{
    web_ctx *c = (web_ctx *)p;
    if (!c)
        return;
    if (c->gl > 0) {
        vdi_gles2_destroy(c->r);
        glDeleteFramebuffers(1, &c->fbo);
        glDeleteTextures(1, &c->tex);
        emscripten_webgl_make_context_current(0);
        emscripten_webgl_destroy_context(c->gl);
        emscripten_run_script("document.body.removeChild(document.body.lastChild);");
    }
    free(c->px);
    free(c);
}

static int web_open(void **ctx, const unsigned char *data, size_t size, uint32_t width,
                    uint32_t height, render_load_info *info, char *err, size_t errlen)
{
    web_ctx *c = (web_ctx *)calloc(1, sizeof *c);
    vdi_gles2_options opt;
    vdi_gles2_stats st;
    vdi_error e;
    vdi_gles2_result gr;
    const char *env;
    char sel[32], js[160];
    uint32_t level;
    static int canvases;
    *ctx = NULL;
    if (!c || !(c->px = (unsigned char *)malloc((size_t)width * height * 4))) {
        snprintf(err, errlen, "out of memory");
        web_close(c);
        return -1;
    }
    c->width = width;
    c->height = height;
    /* a context of its own, as the native test opens one per configuration
     * (a canvas keeps its context: a new canvas each time) */
    snprintf(sel, sizeof sel, "#config%d", ++canvases);
    snprintf(js, sizeof js, "var c = document.createElement('canvas'); c.id = '%s'; "
             "document.body.appendChild(c);", sel + 1);
    emscripten_run_script(js);
    if ((c->gl = new_context(sel)) <= 0) {
        snprintf(err, errlen, "no WebGL 1 context");
        web_close(c);
        return -1;
    }
    glGenTextures(1, &c->tex);
    glBindTexture(GL_TEXTURE_2D, c->tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, (GLsizei)width, (GLsizei)height, 0, GL_RGBA,
                 GL_UNSIGNED_BYTE, NULL);
    glGenFramebuffers(1, &c->fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, c->tex, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        snprintf(err, errlen, "the RGBA8 framebuffer object is incomplete");
        web_close(c);
        return -1;
    }
    memset(&opt, 0, sizeof opt);
    opt.ignore_extensions = getenv("VDI_GLES2_IGNORE");
    /* VDI_GLES2_LEVEL=1: the coarse level, as `vdi render` reads it */
    level = (env = getenv("VDI_GLES2_LEVEL")) != NULL ? (uint32_t)strtoul(env, NULL, 10) : 0;
    opt.coarse_level = level > 0;
    if ((env = getenv("VDI_GLES2_PATH")) != NULL)
        opt.path = strcmp(env, "boxes") == 0 ? VDI_GLES2_PATH_BOXES
                 : strcmp(env, "walk") == 0 ? VDI_GLES2_PATH_WALK : -1;
    memset(&e, 0, sizeof e);
    gr = vdi_gles2_create_from_memory(data, size, NULL, &opt, &c->r, &e);
    if (gr != VDI_GLES2_OK) {
        snprintf(err, errlen, "%s %s", vdi_gles2_result_string(gr), e.message);
        web_close(c);
        return -1;
    }
    if (level && (gr = vdi_gles2_set_level(c->r, level)) != VDI_GLES2_OK) {
        snprintf(err, errlen, "VDI_GLES2_LEVEL: %s", vdi_gles2_result_string(gr));
        web_close(c);
        return -1;
    }
    vdi_gles2_get_stats(c->r, &st);
    info->gpu_bytes = st.gpu_bytes;
    info->supersegments = st.supersegments;
    *ctx = c;
    return 0;
}

static int web_frame(void *p, const double view[16], const double proj[16], float *rgba,
                     render_frame_info *info, char *err, size_t errlen)
{
    web_ctx *c = (web_ctx *)p;
    vdi_gles2_result gr;
    uint32_t x, y;
    (void)info;
    if ((gr = vdi_gles2_set_view(c->r, view, proj, 0, 0, c->width, c->height)) != VDI_GLES2_OK ||
        (glBindFramebuffer(GL_FRAMEBUFFER, c->fbo), glViewport(0, 0, (GLsizei)c->width,
                                                                (GLsizei)c->height),
         glClearColor(0.0f, 0.0f, 0.0f, 0.0f), glClear(GL_COLOR_BUFFER_BIT),
         (gr = vdi_gles2_draw(c->r)) != VDI_GLES2_OK)) {
        snprintf(err, errlen, "%s", vdi_gles2_result_string(gr));
        return -1;
    }
    if (c->frames++ == 0) {
        /* what ran: a silent fallback would test another configuration */
        vdi_gles2_stats st;
        vdi_gles2_get_stats(c->r, &st);
        printf("  (path %s, %d-bit indices, %s target, level %u)\n",
               st.path == VDI_GLES2_PATH_WALK ? "walk" : "boxes", st.index_bits,
               st.half_float_target ? "RGBA16F" : "RGBA8", st.level);
    }
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, (GLsizei)c->width, (GLsizei)c->height, GL_RGBA, GL_UNSIGNED_BYTE, c->px);
    /* GL rows run bottom-up; the backend contract is row 0 at the top. */
    for (y = 0; y < c->height; y++) {
        const unsigned char *src = c->px + (size_t)(c->height - 1 - y) * c->width * 4;
        float *dst = rgba + (size_t)y * c->width * 4;
        for (x = 0; x < c->width * 4; x++)
            dst[x] = (float)src[x] / 255.0f;
    }
    return 0;
}

static const render_backend render_backend_webgl = { "webgl", web_open, web_frame, web_close };

/* ---- 1. the shader variants ------------------------------------------------ */

static GLuint compile(vdi__shader_id id, unsigned variant, vdi__shader_defs *defs)
{
    const char *strs[VDI__SH_MAX_STRINGS];
    GLsizei n = (GLsizei)vdi__shader_strings(id, variant, defs, strs);
    GLuint s = glCreateShader(vdi__shader_is_vertex(id) ? GL_VERTEX_SHADER : GL_FRAGMENT_SHADER);
    GLint ok = 0;
    char log[512] = "";
    glShaderSource(s, n, strs, NULL);
    glCompileShader(s);
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok)
        glGetShaderInfoLog(s, sizeof log, NULL, log);
    CHECK(ok, "%s variant %u (tile %u, columns %u, list %u): %s", vdi__shader_name(id), variant,
          defs->tile, defs->maxcells, defs->maxlist, log);
    return s;
}

/* The programs of runtime.c's build_gl: box.vert with box.frag and
 * count.frag, walk.vert with walk.frag, resolve.vert with resolve.frag
 * and countres.frag; attributes bound as the runtime binds them. */
static int link_pair(GLuint vs, GLuint fs, int box)
{
    GLuint p = glCreateProgram();
    GLint ok = 0;
    char log[512] = "";
    glAttachShader(p, vs);
    glAttachShader(p, fs);
    if (box) {
        glBindAttribLocation(p, 0, "a_pix");
        glBindAttribLocation(p, 1, "a_depth");
        glBindAttribLocation(p, 2, "a_col");
    } else {
        glBindAttribLocation(p, 0, "a_pos");
    }
    glLinkProgram(p);
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok)
        glGetProgramInfoLog(p, sizeof log, NULL, log);
    CHECK(ok, "link: %s", log);
    glDeleteProgram(p);
    return 1;
}

static void shader_variants(void)
{
    /* tile side, columns (W + H + 2) and list length: the dump_shaders set,
     * the smallest, a large one, and the largest the walk accepts (lists of
     * 65535 and W + H = 65536) */
    static const unsigned sets[4][3] = {
        { 8u, 1026u, 65u }, { 1u, 3u, 1u }, { 16u, 8194u, 4096u }, { 64u, 65538u, 65535u }
    };
    int compiles = 0, links = 0, s, id;
    unsigned v;
    for (s = 0; s < 4; s++)
        for (v = 0; v < VDI__SH_VARIANTS; v++) {
            GLuint sh[VDI__SH_COUNT];
            vdi__shader_defs defs[VDI__SH_COUNT];
            for (id = 0; id < VDI__SH_COUNT; id++) {
                defs[id].tile = sets[s][0];
                defs[id].maxcells = sets[s][1];
                defs[id].maxlist = sets[s][2];
                defs[id].snap = 0;
                sh[id] = compile((vdi__shader_id)id, v, &defs[id]);
                compiles++;
            }
            links += link_pair(sh[VDI__SH_BOX_VERT], sh[VDI__SH_BOX_FRAG], 1);
            links += link_pair(sh[VDI__SH_BOX_VERT], sh[VDI__SH_COUNT_FRAG], 1);
            links += link_pair(sh[VDI__SH_WALK_VERT], sh[VDI__SH_WALK_FRAG], 0);
            links += link_pair(sh[VDI__SH_RESOLVE_VERT], sh[VDI__SH_RESOLVE_FRAG], 0);
            links += link_pair(sh[VDI__SH_RESOLVE_VERT], sh[VDI__SH_COUNTRES_FRAG], 0);
            for (id = 0; id < VDI__SH_COUNT; id++)
                glDeleteShader(sh[id]);
        }
    printf("shaders: %d compiles, %d links by ANGLE (%d failed checks so far)\n", compiles,
           links, failures);
}

int main(void)
{
    static const config all[] = {
        { &render_backend_webgl, NULL, "webgl walk RGBA16F", 0, "walk", NULL, 1, 1, NULL },
        { &render_backend_webgl, "GL_EXT_color_buffer_half_float", "webgl walk RGBA8", 1, "walk",
          NULL, 1, 2, NULL },
        { &render_backend_webgl, NULL, "webgl boxes 32-bit RGBA16F", 0, "boxes", NULL, 1, 1, NULL },
        { &render_backend_webgl, "GL_OES_element_index_uint GL_EXT_color_buffer_half_float",
          "webgl boxes 16-bit RGBA8", 1, "boxes", NULL, 1, 0, NULL },
    };
    config use[sizeof all / sizeof all[0]];
    EMSCRIPTEN_WEBGL_CONTEXT_HANDLE gl;
    const char *only = getenv("only"), *shaders = getenv("shaders"), *renderer;
    size_t c, n = 0;
    int ran;
    if ((gl = new_context("#canvas")) <= 0) {
        printf("golden: SKIP no WebGL 1 context in this browser\n");
        return 0;
    }
    emscripten_webgl_enable_extension(gl, "WEBGL_debug_renderer_info");
    renderer = (const char *)glGetString(0x9246);   /* UNMASKED_RENDERER_WEBGL */
    printf("GL_RENDERER %s\nGL_VERSION %s\nGL_EXTENSIONS %s\n", renderer ? renderer : "?",
           (const char *)glGetString(GL_VERSION), (const char *)glGetString(GL_EXTENSIONS));
    if (!shaders || strcmp(shaders, "0") != 0)
        shader_variants();
    for (c = 0; c < sizeof all / sizeof all[0]; c++)
        if (!only || strstr(all[c].name, only))
            use[n++] = all[c];
    emscripten_webgl_destroy_context(gl);
    ran = golden_run(use, n, 0);
    if (ran > 0) {
        int rc = golden_coarse_run(use, n);
        ran = rc < 0 ? rc : rc == 0 ? 0 : ran;
    }
    if (ran <= 0)
        printf("golden: FAIL %s\n", ran < 0 ? "cannot build a VDI" : "no configuration ran");
    else if (failures)
        printf("golden: FAIL %d checks failed\n", failures);
    else
        printf("golden: PASS\n");
    return 0;
}
