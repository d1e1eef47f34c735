/* viewer.c — `vdi-viewer`: a GLFW window with a GLES2 context (EGL) and the
 * vdi runtime.
 *
 *   vdi-viewer [FILE.vdi] [--size WxH] [--orbit DEG] [--screenshot OUT.png]
 *
 * Left drag orbits, the wheel zooms, right drag pans, R resets to the
 * generating view, F toggles fullscreen, Esc or Q quits. While a button is
 * held it draws at half size (vdi_gles2_set_scale(2), the coarser level),
 * and at full size again on release. A file comes from
 * the argument or by drag and drop. The title shows the file, its
 * supersegments and the last frame's time (set_view + draw to glFinish).
 * It draws only when something changed (input, resize, a new file, an
 * expose), and waits for events otherwise.
 *
 * --size sets the window (default: the file's size, else 768x768); --orbit
 * starts at the generating view turned by DEG, as `vdi render --orbit`.
 * --screenshot writes the first frame's pixels (glReadPixels of the back
 * buffer) as an RGB PNG and exits: 0 on success, 2 when the file could not
 * be shown. That is how tests/samples compares it with `vdi render`.
 * With no file (or one that could not be shown) the window says how to
 * open one, in image/font.c's font; --help lists the controls. */
#include <GLES2/gl2.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "orbit.h"
#include "scene.h"
#include "vdi_image.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vdi-viewer [FILE.vdi] [--size WxH] [--orbit DEG] [--screenshot OUT.png]\n\n"
            "Shows a VDI in a window (GLES2 through EGL) and lets you move around it.\n"
            "A file comes from the argument or by dropping it on the window.\n\n"
            "controls:\n"
            "  left drag       orbit about the file's up axis\n"
            "  right drag      pan\n"
            "  wheel           zoom\n"
            "  R               back to the generating view\n"
            "  F               fullscreen on/off\n"
            "  Esc, Q          quit\n\n"
            "  --size WxH          window size (default: the file's, else 768x768)\n"
            "  --orbit DEG         start at the generating view turned by DEG\n"
            "  --screenshot OUT    write the first frame as PNG and exit\n");
}

/* Text lines centred in the window, each font pixel a scissored clear
 * (gl2.h only, no shader and no texture): the hint of a window with
 * nothing to show. */
static void draw_text(const char *const *lines, int n, int fw, int fh)
{
    int scale = fw >= 640 && fh >= 320 ? 2 : 1, i, r, c;
    int y0 = fh / 2 - n * (VDI_FONT_H + 4) * scale / 2;
    glEnable(GL_SCISSOR_TEST);
    glClearColor(0.85f, 0.85f, 0.85f, 1.0f);
    for (i = 0; i < n; i++) {
        const char *t = lines[i];
        int len = (int)strlen(t), x0 = (fw - len * VDI_FONT_W * scale) / 2, k;
        int top = y0 + i * (VDI_FONT_H + 4) * scale;
        for (k = 0; k < len; k++) {
            uint8_t rows[VDI_FONT_H];
            vdi_font_glyph((unsigned char)t[k], rows);
            for (r = 0; r < VDI_FONT_H; r++)
                for (c = 0; c < VDI_FONT_W; c++)
                    if (rows[r] >> (VDI_FONT_W - 1 - c) & 1) {
                        /* GL's y runs up from the bottom row */
                        glScissor(x0 + (k * VDI_FONT_W + c) * scale,
                                  fh - top - (r + 1) * scale, scale, scale);
                        glClear(GL_COLOR_BUFFER_BIT);
                    }
        }
    }
    glDisable(GL_SCISSOR_TEST);
    glClearColor(0, 0, 0, 1);
}

typedef struct viewer {
    GLFWwindow *win;
    scene sc;
    orbit_view view;
    double start_yaw;          /* --orbit: the first view of a file */
    char name[256];            /* file shown, for the title */
    char err[512];
    int dirty;
    int button;                /* GLFW_MOUSE_BUTTON_LEFT/RIGHT held, or -1 */
    double mx, my;             /* cursor at the last motion event */
    double last_ms;
    int wx, wy, ww, wh;        /* windowed placement, restored after fullscreen */
} viewer;

static vdi_gles2_proc get_proc(void *user, const char *name)
{
    (void)user;
    return (vdi_gles2_proc)glfwGetProcAddress(name);
}

static void set_title(viewer *v)
{
    char t[640];
    if (v->sc.r)
        snprintf(t, sizeof t, "vdi-viewer: %s, %llu supersegments, %.1f ms", v->name,
                 (unsigned long long)v->sc.supersegments, v->last_ms);
    else
        snprintf(t, sizeof t, "vdi-viewer: %s", v->err[0] ? v->err : "drop a .vdi file here");
    glfwSetWindowTitle(v->win, t);
}

/* The generating view turned by yaw_deg about the file's up axis. */
static void reset_view(viewer *v, double yaw_deg)
{
    orbit_reset(&v->view);
    v->view.yaw_deg = yaw_deg;
    v->dirty = 1;
}

static int load(viewer *v, const char *path)
{
    const char *base = strrchr(path, '/');
    scene_free(&v->sc);
    v->err[0] = '\0';
    snprintf(v->name, sizeof v->name, "%s", base ? base + 1 : path);
    if (scene_load(&v->sc, path, get_proc, NULL, v->err, sizeof v->err) != 0)
        fprintf(stderr, "vdi-viewer: %s\n", v->err);
    reset_view(v, v->start_yaw);
    set_title(v);
    return v->sc.r ? 0 : -1;
}

static void on_drop(GLFWwindow *w, int n, const char **paths)
{
    if (n > 0)
        load(glfwGetWindowUserPointer(w), paths[0]);
}

static void on_key(GLFWwindow *w, int key, int scancode, int action, int mods)
{
    viewer *v = glfwGetWindowUserPointer(w);
    (void)scancode;
    (void)mods;
    if (action != GLFW_PRESS)
        return;
    if (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q) {
        glfwSetWindowShouldClose(w, 1);
    } else if (key == GLFW_KEY_R) {
        reset_view(v, 0.0);
    } else if (key == GLFW_KEY_F) {
        GLFWmonitor *m = glfwGetWindowMonitor(w);
        if (m) {
            glfwSetWindowMonitor(w, NULL, v->wx, v->wy, v->ww, v->wh, 0);
        } else if ((m = glfwGetPrimaryMonitor()) != NULL) {
            const GLFWvidmode *mode = glfwGetVideoMode(m);
            glfwGetWindowPos(w, &v->wx, &v->wy);
            glfwGetWindowSize(w, &v->ww, &v->wh);
            if (mode)
                glfwSetWindowMonitor(w, m, 0, 0, mode->width, mode->height,
                                     mode->refreshRate);
        }
        v->dirty = 1;
    }
}

static void on_button(GLFWwindow *w, int button, int action, int mods)
{
    viewer *v = glfwGetWindowUserPointer(w);
    (void)mods;
    if (action == GLFW_PRESS && (button == GLFW_MOUSE_BUTTON_LEFT ||
                                 button == GLFW_MOUSE_BUTTON_RIGHT)) {
        v->button = button;
        glfwGetCursorPos(w, &v->mx, &v->my);
        /* the coarser level while dragging: a quarter of the fragments */
        if (v->sc.r)
            vdi_gles2_set_scale(v->sc.r, 2);
    } else if (action == GLFW_RELEASE && button == v->button) {
        v->button = -1;
        if (v->sc.r)
            vdi_gles2_set_scale(v->sc.r, 1);
        v->dirty = 1;   /* the full-size image of where the drag ended */
    }
}

static void on_cursor(GLFWwindow *w, double x, double y)
{
    viewer *v = glfwGetWindowUserPointer(w);
    int ww, wh, fw, fh;
    double dx = x - v->mx, dy = y - v->my;
    v->mx = x;
    v->my = y;
    if (v->button < 0 || !v->sc.r)
        return;
    if (v->button == GLFW_MOUSE_BUTTON_LEFT) {
        orbit_drag(&v->view, dx, dy);
    } else {
        /* cursor motion is in screen units, panning in framebuffer pixels */
        glfwGetWindowSize(w, &ww, &wh);
        glfwGetFramebufferSize(w, &fw, &fh);
        if (ww > 0 && wh > 0)
            orbit_pan(&v->view, &v->sc.h, (uint32_t)fh, dx * fw / ww, dy * fh / wh);
    }
    v->dirty = 1;
}

static void on_scroll(GLFWwindow *w, double xoff, double yoff)
{
    viewer *v = glfwGetWindowUserPointer(w);
    (void)xoff;
    orbit_wheel(&v->view, yoff);
    v->dirty = 1;
}

static void on_redraw(GLFWwindow *w)
{
    ((viewer *)glfwGetWindowUserPointer(w))->dirty = 1;
}

static void on_resize(GLFWwindow *w, int width, int height)
{
    (void)width;
    (void)height;
    on_redraw(w);
}

static int parse_size(const char *s, int *w, int *h)
{
    char tail;
    return sscanf(s, "%dx%d%c", w, h, &tail) == 2 && *w > 0 && *h > 0 && *w <= 16384 &&
           *h <= 16384;
}

int main(int argc, char **argv)
{
    viewer v;
    const char *file = NULL, *shot = NULL;
    int i, w = 0, h = 0, fw, fh, rc = 0;

    memset(&v, 0, sizeof v);
    v.button = -1;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (strcmp(argv[i], "--size") == 0 && i + 1 < argc && parse_size(argv[i + 1], &w, &h))
            i++;
        else if (strcmp(argv[i], "--orbit") == 0 && i + 1 < argc)
            v.start_yaw = atof(argv[++i]);
        else if (strcmp(argv[i], "--screenshot") == 0 && i + 1 < argc)
            shot = argv[++i];
        else if (argv[i][0] != '-' && !file)
            file = argv[i];
        else {
            fprintf(stderr, "vdi-viewer: bad argument '%s'; see vdi-viewer --help\n", argv[i]);
            return 1;
        }
    }
    if (!glfwInit()) {
        fprintf(stderr, "vdi-viewer: no display (GLFW could not start)\n");
        return 2;
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_ES_API);
    glfwWindowHint(GLFW_CONTEXT_CREATION_API, GLFW_EGL_CONTEXT_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
    /* the window's size is only known after the file's header is read,
     * and the header only after a context exists: open hidden, then size */
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    v.win = glfwCreateWindow(w ? w : 768, h ? h : 768, "vdi-viewer", NULL, NULL);
    if (!v.win) {
        const char *why = NULL;
        glfwGetError(&why);
        fprintf(stderr, "vdi-viewer: no GLES2 window: %s\n", why ? why : "unknown");
        glfwTerminate();
        return 2;
    }
    glfwSetWindowUserPointer(v.win, &v);
    glfwMakeContextCurrent(v.win);
    glfwSwapInterval(1);
    glfwSetDropCallback(v.win, on_drop);
    glfwSetKeyCallback(v.win, on_key);
    glfwSetMouseButtonCallback(v.win, on_button);
    glfwSetCursorPosCallback(v.win, on_cursor);
    glfwSetScrollCallback(v.win, on_scroll);
    glfwSetFramebufferSizeCallback(v.win, on_resize);
    glfwSetWindowRefreshCallback(v.win, on_redraw);

    if (file && load(&v, file) == 0 && !w)
        glfwSetWindowSize(v.win, (int)v.sc.h.width, (int)v.sc.h.height);
    if (file && !v.sc.r && shot) {
        rc = 2;
        goto done;
    }
    set_title(&v);
    glfwShowWindow(v.win);
    v.dirty = 1;

    while (!glfwWindowShouldClose(v.win)) {
        if (v.dirty) {
            double t0 = glfwGetTime();
            glfwGetFramebufferSize(v.win, &fw, &fh);
            if (scene_draw(&v.sc, &v.view, (uint32_t)fw, (uint32_t)fh, v.err,
                           sizeof v.err) != 0) {
                fprintf(stderr, "vdi-viewer: %s\n", v.err);
                scene_free(&v.sc);
                if (shot) {
                    rc = 2;
                    break;
                }
            }
            if (!v.sc.r) {
                const char *hint[3] = { "Drop a .vdi file on this window",
                                        "or run: vdi-viewer FILE.vdi", v.err };
                draw_text(hint, v.err[0] ? 3 : 2, fw, fh);
            }
            glFinish();
            v.last_ms = (glfwGetTime() - t0) * 1e3;
            v.dirty = 0;
            if (shot) {
                if (scene_screenshot(shot, (uint32_t)fw, (uint32_t)fh, v.err,
                                     sizeof v.err) != 0) {
                    fprintf(stderr, "vdi-viewer: %s\n", v.err);
                    rc = 2;
                }
                printf("vdi-viewer: %dx%d, %llu supersegments, %.1f ms\n", fw, fh,
                       (unsigned long long)v.sc.supersegments, v.last_ms);
                break;
            }
            set_title(&v);
            glfwSwapBuffers(v.win);
        }
        glfwWaitEvents();
    }
done:
    scene_free(&v.sc);
    glfwDestroyWindow(v.win);
    glfwTerminate();
    return rc;
}
