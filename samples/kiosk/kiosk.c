/* kiosk.c — `vdi-kiosk`: a fullscreen show of the .vdi files of a folder.
 *
 *   vdi-kiosk DIR [--dwell S] [--idle S] [--windowed WxH]
 *                 [--frames N --screenshot-dir OUT]
 *
 * It shows the files of DIR in name order, each for --dwell seconds
 * (default 20) while the view swings gently about its generating view;
 * mouse or touch takes over (left drag orbits, the wheel zooms, right drag
 * pans; a key holds the view) and --idle seconds (default 8) after the
 * last input it returns to the swing (kiosk_state.h). The folder is read again at every change of
 * file, so files can be added or removed while it runs. A file that cannot
 * be read, is not a valid .vdi, or that the GPU cannot draw shows an error
 * card (red, with a white cross; the reason goes to stderr) for 4 seconds,
 * and the show goes on: content never ends it. It ends when its window is
 * closed, or on SIGINT/SIGTERM.
 *
 * For tests: --frames N draws N frames on a clock that advances exactly
 * 1/30 s per frame, writes each to OUT/frame_NNNN.png (glReadPixels) and
 * exits 0. --windowed WxH opens a window instead of the fullscreen one.
 * --help (-h) prints the options to stdout and exits 0. */
#include <GLES2/gl2.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kiosk_state.h"
#include "scene.h"

#define KIOSK_MAX_FILES 10000
#define KIOSK_TEST_DT (1.0 / 30.0)

typedef struct kiosk {
    GLFWwindow *win;
    const char *dir;
    scene sc;
    kiosk_state st;
    char current[256];       /* name of the file shown ("" for none) */
    GLuint card_prog, card_buf;
    GLint card_pos, card_colour;
    int button;              /* mouse button held, or -1 */
    double mx, my;
    int test;                /* --frames: the made-up clock */
    long frame;
} kiosk;

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static double kiosk_now(const kiosk *k)
{
    return k->test ? (double)k->frame * KIOSK_TEST_DT : glfwGetTime();
}

static vdi_gles2_proc get_proc(void *user, const char *name)
{
    (void)user;
    return (vdi_gles2_proc)glfwGetProcAddress(name);
}

/* ---- the error card: a red screen with a white cross, in plain GLES2 ---- */

static GLuint compile(GLenum type, const char *src)
{
    GLuint s = glCreateShader(type);
    GLint ok = 0;
    glShaderSource(s, 1, &src, NULL);
    glCompileShader(s);
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        glDeleteShader(s);
        return 0;
    }
    return s;
}

static void card_init(kiosk *k)
{
    static const char *vs = "#version 100\n"
                            "attribute vec2 pos;\n"
                            "void main() { gl_Position = vec4(pos, 0.0, 1.0); }\n";
    static const char *fs = "#version 100\n"
                            "precision mediump float;\n"
                            "uniform vec4 colour;\n"
                            "void main() { gl_FragColor = colour; }\n";
    GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
    GLint ok = 0;
    if (v && f) {
        k->card_prog = glCreateProgram();
        glAttachShader(k->card_prog, v);
        glAttachShader(k->card_prog, f);
        glBindAttribLocation(k->card_prog, 0, "pos");
        glLinkProgram(k->card_prog);
        glGetProgramiv(k->card_prog, GL_LINK_STATUS, &ok);
        if (!ok) {
            glDeleteProgram(k->card_prog);
            k->card_prog = 0;
        }
    }
    if (v) glDeleteShader(v);
    if (f) glDeleteShader(f);
    if (k->card_prog) {
        k->card_colour = glGetUniformLocation(k->card_prog, "colour");
        glGenBuffers(1, &k->card_buf);
    } else {
        fprintf(stderr, "vdi-kiosk: the error card's shader failed; cards are plain red\n");
    }
}

/* The cross: two bars through the centre, 60 % of the shorter side long,
 * 6 % thick, square whatever the aspect. Without its shader the card is
 * the red screen alone. */
static void card_draw(kiosk *k, uint32_t w, uint32_t h)
{
    float v[24], sx, sy, c = 0.7071068f, half = 0.3f, th = 0.03f;
    int i, bar;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, (GLsizei)w, (GLsizei)h);
    glClearColor(0.6f, 0.05f, 0.05f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    if (!k->card_prog || w == 0 || h == 0)
        return;
    /* NDC per unit of the shorter side */
    sx = w > h ? 2.0f * h / w : 2.0f;
    sy = h > w ? 2.0f * w / h : 2.0f;
    for (bar = 0; bar < 2; bar++) {
        float dx = c * (bar ? -1.0f : 1.0f), dy = c;   /* bar direction */
        float nx = -dy, ny = dx;                        /* its normal */
        float q[4][2];
        q[0][0] = -half * dx - th * nx, q[0][1] = -half * dy - th * ny;
        q[1][0] = half * dx - th * nx, q[1][1] = half * dy - th * ny;
        q[2][0] = half * dx + th * nx, q[2][1] = half * dy + th * ny;
        q[3][0] = -half * dx + th * nx, q[3][1] = -half * dy + th * ny;
        {
            static const int tri[6] = {0, 1, 2, 0, 2, 3};
            for (i = 0; i < 6; i++) {
                v[bar * 12 + i * 2] = q[tri[i]][0] * sx;
                v[bar * 12 + i * 2 + 1] = q[tri[i]][1] * sy;
            }
        }
    }
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(k->card_prog);
    glUniform4f(k->card_colour, 1, 1, 1, 1);
    glBindBuffer(GL_ARRAY_BUFFER, k->card_buf);
    glBufferData(GL_ARRAY_BUFFER, sizeof v, v, GL_STREAM_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, NULL);
    glDrawArrays(GL_TRIANGLES, 0, 12);
    glDisableVertexAttribArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
}

/* ---- the folder ---------------------------------------------------------- */

static int name_cmp(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* The sorted .vdi names of dir (malloc'd); *n = 0 when none or unreadable. */
static char **scan(const char *dir, size_t *n)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    char **names = NULL, **grown;
    size_t cap = 0, len;
    *n = 0;
    if (!d)
        return NULL;
    while ((e = readdir(d)) != NULL && *n < KIOSK_MAX_FILES) {
        len = strlen(e->d_name);
        if (len < 5 || len >= 256 || strcmp(e->d_name + len - 4, ".vdi") != 0)
            continue;
        if (*n == cap) {
            cap = cap ? 2 * cap : 16;
            if (!(grown = realloc(names, cap * sizeof *names)))
                break;
            names = grown;
        }
        if (!(names[*n] = strdup(e->d_name)))
            break;
        (*n)++;
    }
    closedir(d);
    if (*n)
        qsort(names, *n, sizeof *names, name_cmp);
    return names;
}

/* The next file after the current one, or an error card. */
static void advance(kiosk *k, double now)
{
    size_t n = 0, i;
    char **names = scan(k->dir, &n);
    char path[4096], err[640];
    int idx = kiosk_next_index((const char *const *)names, n,
                               k->current[0] ? k->current : NULL);
    int error = 1;

    scene_free(&k->sc);
    if (idx < 0) {
        fprintf(stderr, "vdi-kiosk: %s: no .vdi files\n", k->dir);
        k->current[0] = '\0';
    } else {
        snprintf(k->current, sizeof k->current, "%s", names[idx]);
        snprintf(path, sizeof path, "%s/%s", k->dir, names[idx]);
        if (scene_load(&k->sc, path, get_proc, NULL, err, sizeof err) == 0)
            error = 0;
        else
            fprintf(stderr, "vdi-kiosk: %s\n", err);
    }
    for (i = 0; i < n; i++)
        free(names[i]);
    free(names);
    kiosk_new_file(&k->st, error, now);
}

/* ---- input: any of it hands the view to the person ----------------------- */

static void on_button(GLFWwindow *w, int button, int action, int mods)
{
    kiosk *k = glfwGetWindowUserPointer(w);
    (void)mods;
    kiosk_input(&k->st, kiosk_now(k));
    if (action == GLFW_PRESS) {
        k->button = button;
        glfwGetCursorPos(w, &k->mx, &k->my);
    } else if (button == k->button) {
        k->button = -1;
    }
}

static void on_cursor(GLFWwindow *w, double x, double y)
{
    kiosk *k = glfwGetWindowUserPointer(w);
    int fw, fh;
    double dx = x - k->mx, dy = y - k->my;
    k->mx = x;
    k->my = y;
    if (k->button < 0)
        return;
    kiosk_input(&k->st, kiosk_now(k));
    if (k->button == GLFW_MOUSE_BUTTON_LEFT) {
        orbit_drag(&k->st.manual_view, dx, dy);
    } else if (k->sc.r) {
        glfwGetFramebufferSize(w, &fw, &fh);
        orbit_pan(&k->st.manual_view, &k->sc.h, (uint32_t)fh, dx, dy);
    }
}

static void on_scroll(GLFWwindow *w, double xoff, double yoff)
{
    kiosk *k = glfwGetWindowUserPointer(w);
    (void)xoff;
    kiosk_input(&k->st, kiosk_now(k));
    orbit_wheel(&k->st.manual_view, yoff);
}

static void on_key(GLFWwindow *w, int key, int scancode, int action, int mods)
{
    kiosk *k = glfwGetWindowUserPointer(w);
    (void)key;
    (void)scancode;
    (void)action;
    (void)mods;
    /* a key holds the file and the view like a touch does; it steers nothing */
    kiosk_input(&k->st, kiosk_now(k));
}

static int parse_size(const char *s, int *w, int *h)
{
    char tail;
    return sscanf(s, "%dx%d%c", w, h, &tail) == 2 && *w > 0 && *h > 0 && *w <= 16384 &&
           *h <= 16384;
}

/* The usage line to f; --help asks for it on stdout and exits 0. */
static int usage_to(FILE *f, int rc)
{
    fprintf(f, "usage: vdi-kiosk DIR [--dwell S] [--idle S] [--windowed WxH] "
               "[--frames N --screenshot-dir OUT]\n");
    if (f == stdout)
        fprintf(f, "  DIR               the .vdi files shown, in name order (re-read between files)\n"
                   "  --dwell S         seconds per file (default 20)\n"
                   "  --idle S          seconds without input before the show resumes (default 8)\n"
                   "  --windowed WxH    a window of that size, not fullscreen\n"
                   "  --frames N        for tests: N frames, 1/30 s apart on the clock, then exit 0\n"
                   "  --screenshot-dir OUT  with --frames: each frame as OUT/frame_NNNN.png\n");
    return rc;
}

static int usage(void)
{
    return usage_to(stderr, 1);
}

int main(int argc, char **argv)
{
    kiosk k;
    kiosk_options opt;
    orbit_view view;
    GLFWmonitor *mon = NULL;
    const GLFWvidmode *mode = NULL;
    const char *shots = NULL;
    char err[640], path[4096];
    long frames = 0;
    int i, w = 0, h = 0, fw, fh;
    double now;

    memset(&k, 0, sizeof k);
    memset(&opt, 0, sizeof opt);
    k.button = -1;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0)
            return usage_to(stdout, 0);
        if (strcmp(argv[i], "--dwell") == 0 && i + 1 < argc)
            opt.dwell_s = atof(argv[++i]);
        else if (strcmp(argv[i], "--idle") == 0 && i + 1 < argc)
            opt.idle_s = atof(argv[++i]);
        else if (strcmp(argv[i], "--windowed") == 0 && i + 1 < argc) {
            if (!parse_size(argv[++i], &w, &h))
                return usage();
        } else if (strcmp(argv[i], "--frames") == 0 && i + 1 < argc)
            frames = atol(argv[++i]);
        else if (strcmp(argv[i], "--screenshot-dir") == 0 && i + 1 < argc)
            shots = argv[++i];
        else if (argv[i][0] != '-' && !k.dir)
            k.dir = argv[i];
        else
            return usage();
    }
    if (!k.dir || frames < 0 || (shots && frames == 0))
        return usage();
    /* the error card's short dwell scales with a short test dwell */
    if (opt.dwell_s > 0 && opt.dwell_s < 4)
        opt.error_dwell_s = opt.dwell_s;
    k.test = frames > 0;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);

    if (!glfwInit()) {
        fprintf(stderr, "vdi-kiosk: no display (GLFW could not start)\n");
        return 2;
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_ES_API);
    glfwWindowHint(GLFW_CONTEXT_CREATION_API, GLFW_EGL_CONTEXT_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
    if (!w) {
        mon = glfwGetPrimaryMonitor();
        mode = mon ? glfwGetVideoMode(mon) : NULL;
        if (!mode) {
            fprintf(stderr, "vdi-kiosk: no monitor for fullscreen (try --windowed WxH)\n");
            glfwTerminate();
            return 2;
        }
        w = mode->width;
        h = mode->height;
    }
    k.win = glfwCreateWindow(w, h, "vdi-kiosk", mon, NULL);
    if (!k.win) {
        const char *why = NULL;
        glfwGetError(&why);
        fprintf(stderr, "vdi-kiosk: no GLES2 window: %s\n", why ? why : "unknown");
        glfwTerminate();
        return 2;
    }
    glfwSetWindowUserPointer(k.win, &k);
    glfwMakeContextCurrent(k.win);
    glfwSwapInterval(1);
    glfwSetInputMode(k.win, GLFW_CURSOR, GLFW_CURSOR_HIDDEN);
    glfwSetMouseButtonCallback(k.win, on_button);
    glfwSetCursorPosCallback(k.win, on_cursor);
    glfwSetScrollCallback(k.win, on_scroll);
    glfwSetKeyCallback(k.win, on_key);
    card_init(&k);

    now = kiosk_now(&k);
    kiosk_init(&k.st, &opt, now);
    advance(&k, now);
    while (!glfwWindowShouldClose(k.win) && !stop_requested &&
           (!k.test || k.frame < frames)) {
        glfwPollEvents();
        now = kiosk_now(&k);
        if (kiosk_update(&k.st, now, &view)) {
            advance(&k, now);
            kiosk_update(&k.st, now, &view);
        }
        glfwGetFramebufferSize(k.win, &fw, &fh);
        if (!k.st.error &&
            scene_draw(&k.sc, &view, (uint32_t)fw, (uint32_t)fh, err, sizeof err) != 0) {
            fprintf(stderr, "vdi-kiosk: %s: %s\n", k.current, err);
            scene_free(&k.sc);
            kiosk_new_file(&k.st, 1, now);
        }
        if (k.st.error)
            card_draw(&k, (uint32_t)fw, (uint32_t)fh);
        if (shots) {
            snprintf(path, sizeof path, "%s/frame_%04ld.png", shots, k.frame);
            if (scene_screenshot(path, (uint32_t)fw, (uint32_t)fh, err, sizeof err) != 0)
                fprintf(stderr, "vdi-kiosk: %s\n", err);
        }
        glfwSwapBuffers(k.win);
        k.frame++;
    }
    scene_free(&k.sc);
    if (k.card_prog) {
        glDeleteProgram(k.card_prog);
        glDeleteBuffers(1, &k.card_buf);
    }
    glfwDestroyWindow(k.win);
    glfwTerminate();
    return 0;
}
