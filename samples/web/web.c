/* web.c — the C side of the web viewer (samples/web/index.html): a WebGL 1
 * context through emscripten's html5 API, one .vdi in the GLES2 runtime
 * (scene.c, shared with vdi-viewer and vdi-kiosk), and the camera of
 * orbit.c, so that the page's view of `orbit=D` is exactly what
 * `vdi render FILE --orbit D` shows.
 *
 * viewer.js calls the web_* functions below; it owns the events, this file
 * owns GL. Nothing here allocates per frame: web_draw reads one pixel back
 * into a static buffer to time the frame to completion, and web_read_rgb
 * (the test hook's one frame) keeps its buffer for the next call of the
 * same size. Errors are one sentence for the page (web_error). */
#include <GLES2/gl2.h>
#include <emscripten/emscripten.h>
#include <emscripten/html5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "orbit.h"
#include "scene.h"

#define WEB_CANVAS "#canvas"

/* What the page reads after each call (web_info): one array of doubles so
 * that JS needs no struct layout. The indices are those of viewer.js's
 * INFO table. */
enum {
    INFO_WIDTH, INFO_HEIGHT, INFO_SUPERSEGMENTS, INFO_PATH, INFO_SCALE,
    INFO_FRAME_MS, INFO_LOAD_MS, INFO_YAW, INFO_PITCH, INFO_ZOOM, INFO_PAN_X,
    INFO_PAN_Y, INFO_HIGHP, INFO_HALF_FLOAT, INFO_LOADED, INFO_COUNT
};

static struct web {
    EMSCRIPTEN_WEBGL_CONTEXT_HANDLE ctx;
    scene sc;
    orbit_view view;
    vdi_gles2_options opt;
    char name[128];
    char err[640];
    double info[INFO_COUNT];
    unsigned char *rgb;        /* web_read_rgb's buffer */
    size_t rgb_size;
    double frame_ms;           /* of the last web_draw */
    int lost;                  /* the context is lost: draw nothing */
    vdi_gles2_result restore_result; /* of a failed restore, for web_draw */
} W;

static vdi_gles2_proc get_proc(void *user, const char *name)
{
    (void)user;
    return (vdi_gles2_proc)emscripten_webgl1_get_proc_address(name);
}

static void update_info(void)
{
    vdi_gles2_stats st;
    memset(W.info, 0, sizeof W.info);
    W.info[INFO_FRAME_MS] = W.frame_ms;
    W.info[INFO_YAW] = W.view.yaw_deg;
    W.info[INFO_PITCH] = W.view.pitch_deg;
    W.info[INFO_ZOOM] = W.view.zoom;
    W.info[INFO_PAN_X] = W.view.pan[0];
    W.info[INFO_PAN_Y] = W.view.pan[1];
    if (!W.sc.r || vdi_gles2_get_stats(W.sc.r, &st) != VDI_GLES2_OK)
        return;
    W.info[INFO_LOADED] = 1;
    W.info[INFO_WIDTH] = W.sc.h.width;
    W.info[INFO_HEIGHT] = W.sc.h.height;
    W.info[INFO_SUPERSEGMENTS] = (double)st.supersegments;
    W.info[INFO_PATH] = st.path;
    W.info[INFO_SCALE] = st.scale;
    W.info[INFO_LOAD_MS] = W.sc.load_ms;
    W.info[INFO_HIGHP] = st.highp_fragment;
    W.info[INFO_HALF_FLOAT] = st.half_float_target;
}

/* One sentence for a failure of the runtime on `what` ("NAME" or "drawing
 * NAME"); detail is scene.c's "NAME: reason". */
static void runtime_error(vdi_gles2_result gr, const char *detail)
{
    switch (gr) {
    case VDI_GLES2_ERR_FORMAT:
        snprintf(W.err, sizeof W.err, "The file fails validation, so nothing is drawn: %s.",
                 detail);
        break;
    case VDI_GLES2_ERR_LIMIT:
    case VDI_GLES2_ERR_GL_OUT_OF_MEMORY:
    case VDI_GLES2_ERR_NOMEM:
        snprintf(W.err, sizeof W.err,
                 "The file is larger than this device can draw (%s), so nothing is drawn.",
                 detail);
        break;
    case VDI_GLES2_ERR_UNSUPPORTED:
        snprintf(W.err, sizeof W.err,
                 "This device's WebGL lacks a feature that this drawing path needs and has "
                 "no fallback for (%s); try path=auto or path=boxes.",
                 detail);
        break;
    case VDI_GLES2_ERR_SHADER:
        snprintf(W.err, sizeof W.err,
                 "This device's WebGL could not compile the viewer's shaders (%s).", detail);
        break;
    default:
        snprintf(W.err, sizeof W.err, "The file could not be drawn (%s).", detail);
        break;
    }
}

static EM_BOOL on_context_lost(int type, const void *reserved, void *user)
{
    (void)type;
    (void)reserved;
    (void)user;
    W.lost = 1;
    if (W.sc.r)
        vdi_gles2_release(W.sc.r, 1);
    return EM_TRUE;
}

/* Whether the n bytes at s hold part: in place of strstr, whose libc code
 * adds 974 bytes (gzip -9) to vdi.wasm. */
static int has_part(const char *s, size_t n, const char *part)
{
    size_t i, k = strlen(part);
    for (i = 0; i + k <= n; i++)
        if (memcmp(s + i, part, k) == 0)
            return 1;
    return 0;
}

/* A restored WebGL context has none of the extensions enabled that were
 * enabled on it before the loss (each needs getExtension again), and
 * emscripten enables them once, at creation (enableExtensionsByDefault).
 * The runtime takes GL_EXTENSIONS as what it may use, so each is enabled
 * again here as at creation: all but WEBGL_lose_context and the debug
 * ones. Without this, the box path's draw with 32-bit indices failed
 * with a GL error after a restore, and the walk lost its RGBA16F target
 * (an image 1/255 off on SwiftShader; tests/web/test_web_hook.sh, lose=1). */
static void enable_extensions(void)
{
    char *list = emscripten_webgl_get_supported_extensions(), *p = list;
    while (p && *p) {
        size_t n = strcspn(p, " ");
        char c = p[n];
        if (n && !has_part(p, n, "lose_context") && !has_part(p, n, "debug")) {
            p[n] = '\0';   /* the name alone */
            emscripten_webgl_enable_extension(W.ctx, p);
            p[n] = c;
        }
        p += n + (c == ' ');
    }
    free(list);
}

static EM_BOOL on_context_restored(int type, const void *reserved, void *user)
{
    vdi_gles2_result gr;
    (void)type;
    (void)reserved;
    (void)user;
    W.lost = 0;
    emscripten_webgl_make_context_current(W.ctx);
    enable_extensions();
    if (W.sc.r && (gr = vdi_gles2_restore(W.sc.r)) != VDI_GLES2_OK) {
        /* the page learns it at its next web_draw */
        scene_free(&W.sc);
        W.restore_result = gr;
    }
    return EM_TRUE;
}

/* Creates the WebGL 1 context on #canvas: 0, or -1 with web_error set. */
EMSCRIPTEN_KEEPALIVE int web_init(void)
{
    EmscriptenWebGLContextAttributes a;
    emscripten_webgl_init_context_attributes(&a);
    a.alpha = EM_FALSE;        /* the image is over black, as vdi render writes it */
    a.depth = EM_FALSE;
    a.stencil = EM_FALSE;
    a.antialias = EM_FALSE;
    a.premultipliedAlpha = EM_TRUE;
    a.majorVersion = 1;
    a.minorVersion = 0;
    a.enableExtensionsByDefault = EM_TRUE;
    W.ctx = emscripten_webgl_create_context(WEB_CANVAS, &a);
    if (W.ctx <= 0) {
        snprintf(W.err, sizeof W.err,
                 "This browser gives no WebGL 1 context (WebGL is turned off or not "
                 "supported here), and the viewer needs one.");
        return -1;
    }
    emscripten_webgl_make_context_current(W.ctx);
    emscripten_set_webglcontextlost_callback(WEB_CANVAS, NULL, EM_FALSE, on_context_lost);
    emscripten_set_webglcontextrestored_callback(WEB_CANVAS, NULL, EM_FALSE,
                                                 on_context_restored);
    orbit_reset(&W.view);
    update_info();
    return 0;
}

EMSCRIPTEN_KEEPALIVE const char *web_error(void)
{
    return W.err;
}

EMSCRIPTEN_KEEPALIVE double *web_info(void)
{
    update_info();
    return W.info;
}

/* Loads size bytes of a .vdi named name (for messages) with path 0 (auto),
 * 1 (boxes) or 2 (walk); the bytes are not kept. 0, or -1 with web_error
 * set and nothing loaded. */
EMSCRIPTEN_KEEPALIVE int web_load(const char *name, const unsigned char *data, size_t size,
                                  int path)
{
    char detail[sizeof W.err - 160];
    const char *base = strrchr(name, '/');
    scene_free(&W.sc);
    W.err[0] = '\0';
    snprintf(W.name, sizeof W.name, "%s", base ? base + 1 : name);
    memset(&W.opt, 0, sizeof W.opt);
    W.opt.get_proc_address = get_proc;
    W.opt.path = path;
    if (scene_load_memory(&W.sc, W.name, data, size, &W.opt, detail, sizeof detail) != 0) {
        /* the reader's rejection comes before the renderer: a format error */
        runtime_error(W.sc.result != VDI_GLES2_OK ? W.sc.result : VDI_GLES2_ERR_FORMAT,
                      detail);
        scene_free(&W.sc);
        return -1;
    }
    orbit_reset(&W.view);
    return 0;
}

/* Closes the file (the renderer and its GPU objects). */
EMSCRIPTEN_KEEPALIVE void web_close(void)
{
    scene_free(&W.sc);
}

/* Draws the current view into the canvas's width x height drawing buffer
 * and waits for it (a one-pixel read-back): the frame time is set_view +
 * draw to completion. 0, or -1 with web_error set and the file closed (the
 * canvas is left cleared, never half-drawn). */
EMSCRIPTEN_KEEPALIVE int web_draw(int width, int height)
{
    static unsigned char px[4];
    char detail[256];
    double t0;
    if (W.restore_result != VDI_GLES2_OK) {
        snprintf(detail, sizeof detail, "restore after a lost context: %s",
                 vdi_gles2_result_string(W.restore_result));
        runtime_error(W.restore_result, detail);
        W.restore_result = VDI_GLES2_OK;
        return -1;
    }
    if (W.lost || width <= 0 || height <= 0)
        return 0;
    t0 = emscripten_get_now();
    if (scene_draw(&W.sc, &W.view, (uint32_t)width, (uint32_t)height, detail,
                   sizeof detail) != 0) {
        vdi_gles2_result gr = W.sc.result;
        scene_free(&W.sc);
        glClear(GL_COLOR_BUFFER_BIT);
        runtime_error(gr, detail);
        return -1;
    }
    glReadPixels(0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, px);
    W.frame_ms = emscripten_get_now() - t0;
    return 0;
}

/* The camera (orbit.h): the generating view turned by yaw_deg. */
EMSCRIPTEN_KEEPALIVE void web_reset(double yaw_deg)
{
    orbit_reset(&W.view);
    W.view.yaw_deg = yaw_deg;
}

EMSCRIPTEN_KEEPALIVE void web_drag(double dx, double dy)
{
    orbit_drag(&W.view, dx, dy);
}

EMSCRIPTEN_KEEPALIVE void web_zoom(double notches)
{
    orbit_wheel(&W.view, notches);
}

/* dx, dy in drawing-buffer pixels of a buffer `height` pixels high. */
EMSCRIPTEN_KEEPALIVE void web_pan(double dx, double dy, int height)
{
    if (W.sc.r && height > 0)
        orbit_pan(&W.view, &W.sc.h, (uint32_t)height, dx, dy);
}

/* The coarse level while moving (vdi_gles2_set_scale): 2 while a gesture
 * lasts, 1 after. */
EMSCRIPTEN_KEEPALIVE void web_set_scale(int divisor)
{
    if (W.sc.r && !W.lost && divisor >= 1)
        vdi_gles2_set_scale(W.sc.r, (uint32_t)divisor);
}

/* The drawing buffer's pixels as 8-bit RGB, row 0 at the top, in a buffer
 * kept for the next call (NULL when out of memory). */
EMSCRIPTEN_KEEPALIVE unsigned char *web_read_rgba(int width, int height)
{
    size_t n = (size_t)width * (size_t)height * 4, row = (size_t)width * 4;
    int y;
    if (width <= 0 || height <= 0)
        return NULL;
    if (n > W.rgb_size) {
        free(W.rgb);
        W.rgb_size = 0;
        if (!(W.rgb = malloc(n + row)))
            return NULL;
        W.rgb_size = n;
    }
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, W.rgb);
    /* GL's row 0 is the bottom one; the spare row at the end is the swap
     * space. Alpha is 255: the context has none (over black). */
    for (y = 0; y < height / 2; y++) {
        unsigned char *a = W.rgb + (size_t)y * row, *b = W.rgb + (size_t)(height - 1 - y) * row;
        memcpy(W.rgb + n, a, row);
        memcpy(a, b, row);
        memcpy(b, W.rgb + n, row);
    }
    return W.rgb;
}

int main(void)
{
    /* viewer.js starts everything once the runtime is ready */
    return 0;
}
