/* timing.c — the timing of `vdi bench`: the process CPU clock, how
 * many runs a timing gets, and the GL context every frame is timed on. */
#include "bench.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- the clocks -------------------------------------------------------- */

/* CPU time of the whole process (every thread: the raycaster's, the CPU
 * reference's and llvmpipe's), in ms: the work done, which other load on a
 * shared machine disturbs far less than the wall clock. */
double bench_proc_ms(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* How many runs a timing gets after a first one of `first_ms`: more when
 * runs are short (cheap, and the shared machine makes them noisy), one when
 * a run is already slow. */
int bench_reps_for(double first_ms)
{
    if (first_ms > BENCH_SLOW_MS)
        return 1;
    if (first_ms > 300.0)
        return BENCH_REPS;
    return first_ms > 50.0 ? 5 : BENCH_MAX_REPS;
}

/* ---- the GL context ---------------------------------------------------- */

void bench_gl_down(gl_env *g)
{
    if (g->fbo)
        glDeleteFramebuffers(1, &g->fbo);
    if (g->tex)
        glDeleteTextures(1, &g->tex);
    egl_surfaceless_close(&g->egl);
    free(g->px);
    memset(g, 0, sizeof *g);
    g->egl.dpy = EGL_NO_DISPLAY;
    g->egl.ctx = EGL_NO_CONTEXT;
}

/* EGL on Mesa's surfaceless platform, an ES 2 context, an RGBA8 FBO: the
 * context `vdi render --backend gles2` uses, made once for the whole run. */
int bench_gl_up(gl_env *g, uint32_t width, uint32_t height)
{
    char why[160];
    const char *s;
    memset(g, 0, sizeof *g);
    if (egl_surfaceless_open(&g->egl, why, sizeof why) != 0)
        return cli_error(-1, CMD, "%s", why);
    s = (const char *)glGetString(GL_RENDERER);
    snprintf(g->renderer, sizeof g->renderer, "%s", s ? s : "?");
    s = (const char *)glGetString(GL_VERSION);
    snprintf(g->version, sizeof g->version, "%s", s ? s : "?");
    g->width = width;
    g->height = height;
    g->px = (unsigned char *)malloc((size_t)width * height * 4);
    if (!g->px) {
        bench_gl_down(g);
        return cli_error(-1, CMD, "out of memory");
    }
    glGenTextures(1, &g->tex);
    glBindTexture(GL_TEXTURE_2D, g->tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, (GLsizei)width, (GLsizei)height, 0, GL_RGBA,
                 GL_UNSIGNED_BYTE, NULL);
    glGenFramebuffers(1, &g->fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, g->fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, g->tex, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        bench_gl_down(g);
        return cli_error(-1, CMD, "the RGBA8 framebuffer object is incomplete");
    }
    return 0;
}

/* One frame of the current view: clear, draw, glFinish (so the time is the
 * rasteriser's, not only the submission). */
int bench_gl_draw(gl_env *g, vdi_gles2 *r)
{
    glBindFramebuffer(GL_FRAMEBUFFER, g->fbo);
    glViewport(0, 0, (GLsizei)g->width, (GLsizei)g->height);
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    if (vdi_gles2_draw(r) != VDI_GLES2_OK)
        return -1;
    glFinish();
    return 0;
}

/* The framebuffer as RGB over black: the runtime's premultiplied result
 * over a clear of (0, 0, 0, 0) is its colour over black already. GL rows
 * run bottom-up. */
void bench_gl_read(gl_env *g, vdi_rgb8 *out)
{
    uint32_t x, y;
    glBindFramebuffer(GL_FRAMEBUFFER, g->fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, (GLsizei)g->width, (GLsizei)g->height, GL_RGBA, GL_UNSIGNED_BYTE, g->px);
    for (y = 0; y < g->height; y++) {
        const unsigned char *s = g->px + (size_t)(g->height - 1 - y) * g->width * 4;
        unsigned char *d = out->pixels + (size_t)y * g->width * 3;
        for (x = 0; x < g->width; x++) {
            d[3 * x] = s[4 * x];
            d[3 * x + 1] = s[4 * x + 1];
            d[3 * x + 2] = s[4 * x + 2];
        }
    }
}
