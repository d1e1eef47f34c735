/* test_gles2_level.c — the coarse level in the GLES2 runtime
 * (options.coarse_level, vdi_gles2_set_level) on an EGL surfaceless
 * context:
 *   - level 1 draws the coarse VDI of format/level.c: against the CPU
 *     reference renderer of that VDI (vdi_level_build of the same codes)
 *     at the poses of scenes.h, PSNR >= 45 dB on the RGBA16F target (the
 *     bound of test_gles2_render), on the walk and on the box path, and
 *     with set_scale(2) on top;
 *   - level 0 after level 1 (the view set meanwhile) is the image of a
 *     renderer without the coarse level, bit for bit;
 *   - context loss while level 1 is drawn: the same image after restore;
 *   - statistics (its supersegments and GPU bytes, the target of a level-1
 *     frame) and errors. */
#include "references.h"
#include "scenes.h"
#include "vdi_gles2.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES2/gl2.h>

#include "check.h"

#define MIN_PSNR 45.0

static EGLDisplay dpy = EGL_NO_DISPLAY;
static EGLContext ctx = EGL_NO_CONTEXT;
static GLuint fbo, tex;
static const uint32_t W = 48, H = 40;

static vdi_gles2_proc get_proc(void *user, const char *name)
{
    (void)user;
    return (vdi_gles2_proc)eglGetProcAddress(name);
}

static int context_up(void)
{
    static const EGLint cfg_attr[] = { EGL_RENDERABLE_TYPE, EGL_OPENGL_ES2_BIT, EGL_NONE };
    static const EGLint ctx_attr[] = { EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE };
    EGLConfig cfg = NULL;
    EGLint n = 0, major, minor;
    if (dpy == EGL_NO_DISPLAY) {
        PFNEGLGETPLATFORMDISPLAYEXTPROC gd =
            (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
        if (!gd)
            return 0;
        dpy = gd(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
        if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor))
            return 0;
    }
    if (!eglBindAPI(EGL_OPENGL_ES_API) || !eglChooseConfig(dpy, cfg_attr, &cfg, 1, &n))
        return 0;
    ctx = eglCreateContext(dpy, n > 0 ? cfg : (EGLConfig)0, EGL_NO_CONTEXT, ctx_attr);
    if (ctx == EGL_NO_CONTEXT || !eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx))
        return 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, (GLsizei)W, (GLsizei)H, 0, GL_RGBA,
                 GL_UNSIGNED_BYTE, NULL);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
    return glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
}

/* Pose `pose` drawn and read back, rows from the bottom. */
static vdi_gles2_result draw(vdi_gles2 *r, const vdi_header *g, int pose, unsigned char *px)
{
    double view[16], proj[16];
    vdi_gles2_result res;
    scene_pose(g, pose, W, H, view, proj);
    if ((res = vdi_gles2_set_view(r, view, proj, 0, 0, W, H)) != VDI_GLES2_OK)
        return res;
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, (GLsizei)W, (GLsizei)H);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    if ((res = vdi_gles2_draw(r)) != VDI_GLES2_OK)
        return res;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, (GLsizei)W, (GLsizei)H, GL_RGBA, GL_UNSIGNED_BYTE, px);
    return VDI_GLES2_OK;
}

/* PSNR of the GL image (bottom-up bytes) against the nearest of the CPU
 * references (references.h, top-down floats), as tests/gles2/golden.h. */
static double psnr(const unsigned char *px, const float *refs, double *maxabs)
{
    double se = 0.0, m = 0.0;
    size_t n = (size_t)W * H, i;
    uint32_t x, y;
    int k;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double v[4], e;
            const float *b;
            i = (size_t)y * W + x;
            for (k = 0; k < 4; k++)
                v[k] = px[((size_t)(H - 1 - y) * W + x) * 4 + (size_t)k] / 255.0;
            b = scene_ref_nearest(v, refs, n, i, &e);
            for (k = 0; k < 4; k++) {
                double d = 255.0 * (v[k] - b[k]);
                se += d * d;
            }
            m = fmax(m, 255.0 * e);
        }
    *maxabs = m;
    se /= 4.0 * (double)n;
    return se <= 0.0 ? 100.0 : fmin(100.0, 10.0 * log10(255.0 * 255.0 / se));
}

int main(void)
{
    vdi_image *img = scene_synthetic(W, H, 0, 0), *coarse = NULL;
    vdi_gles2_options opt, plain;
    vdi_gles2 *r = NULL, *p = NULL;
    vdi_gles2_stats st;
    vdi_cpu_renderer *cpu = NULL;
    vdi_cpu_options co;
    unsigned char *pa, *pb;
    float *refs;
    int pose, path, l1_half = 0;
    double worst = 100.0;

    if (!img)
        return 1;
    if (vdi_level_build(img, NULL, &coarse) != VDI_OK)
        return 1;
    if (!context_up()) {
        printf("no EGL surfaceless OpenGL ES 2 context here (Mesa needed)\n");
        return 77;
    }
    pa = malloc((size_t)W * H * 4);
    pb = malloc((size_t)W * H * 4);
    refs = malloc((size_t)W * H * 4 * SCENE_REFS * sizeof *refs);
    memset(&co, 0, sizeof co);
    co.use_quantized = 1;
    if (!pa || !pb || !refs || vdi_cpu_create(coarse, &co, &cpu) != VDI_CPU_OK)
        return 1;
    memset(&plain, 0, sizeof plain);
    plain.get_proc_address = get_proc;

    for (path = VDI_GLES2_PATH_BOXES; path <= VDI_GLES2_PATH_WALK; path++) {
        const char *name = path == VDI_GLES2_PATH_WALK ? "walk" : "boxes";
        opt = plain;
        opt.path = path;
        opt.coarse_level = 1;
        CHECK(vdi_gles2_create(img, &opt, &r) == VDI_GLES2_OK && r, "%s: create", name);
        if (!r)
            return 1;
        vdi_gles2_get_stats(r, &st);
        CHECK(st.level == 0 && st.coarse_supersegments == coarse->count && st.coarse_bytes > 0 &&
                  st.coarse_ms > 0.0 && st.coarse_ms <= st.load_ms,
              "%s stats: level %u, %llu coarse supersegments (want %llu), %llu bytes, %.2f of "
              "%.2f ms",
              name, st.level, (unsigned long long)st.coarse_supersegments,
              (unsigned long long)coarse->count, (unsigned long long)st.coarse_bytes,
              st.coarse_ms, st.load_ms);
        printf("%s: %llu -> %llu supersegments, coarse level %llu GPU bytes, built and "
               "uploaded in %.1f ms\n",
               name, (unsigned long long)img->count, (unsigned long long)coarse->count,
               (unsigned long long)st.coarse_bytes, st.coarse_ms);
        CHECK(vdi_gles2_set_level(r, 2) == VDI_GLES2_ERR_ARG, "level 2");
        CHECK(vdi_gles2_set_level(r, 1) == VDI_GLES2_OK, "%s: level 1", name);
        for (pose = 0; pose < SCENE_POSES; pose++) {
            double view[16], proj[16], ps, mx;
            const char *what = scene_pose(&img->h, pose, W, H, view, proj);
            if (scene_references(cpu, view, proj, W, H, refs) != 0)
                return 1;
            CHECK(draw(r, &img->h, pose, pa) == VDI_GLES2_OK, "%s pose %d: draw", name, pose);
            ps = psnr(pa, refs, &mx);
            CHECK(ps >= MIN_PSNR, "%s pose %d (%s): PSNR %.2f dB, max %.1f/255", name, pose,
                  what, ps, mx);
            worst = fmin(worst, ps);
        }
        vdi_gles2_get_stats(r, &st);
        CHECK(st.level == 1, "stats.level %u", st.level);
        l1_half = st.half_float_target;   /* before level 0 ever drew */
        /* set_scale(2) on top: 4 x fewer fragments of the coarse level */
        CHECK(vdi_gles2_set_scale(r, 2) == VDI_GLES2_OK && draw(r, &img->h, 3, pa) == VDI_GLES2_OK,
              "%s: scale 2", name);
        vdi_gles2_get_stats(r, &st);
        CHECK(st.scale == 2, "scale %u", st.scale);
        CHECK(vdi_gles2_set_scale(r, 1) == VDI_GLES2_OK, "scale 1");

        /* context loss while level 1 draws */
        CHECK(draw(r, &img->h, 4, pa) == VDI_GLES2_OK, "before the loss");
        vdi_gles2_release(r, 1);
        eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(dpy, ctx);
        CHECK(context_up(), "a new context");
        CHECK(vdi_gles2_draw(r) == VDI_GLES2_ERR_RELEASED, "draw after release");
        CHECK(vdi_gles2_set_level(r, 0) == VDI_GLES2_ERR_RELEASED, "set_level after release");
        CHECK(vdi_gles2_restore(r) == VDI_GLES2_OK, "restore");
        CHECK(draw(r, &img->h, 4, pb) == VDI_GLES2_OK && memcmp(pa, pb, (size_t)W * H * 4) == 0,
              "%s: level 1 draws differently after restore", name);

        /* back to level 0: the view set while level 1 drew is applied */
        opt.coarse_level = 0;
        CHECK(vdi_gles2_create(img, &opt, &p) == VDI_GLES2_OK && p, "create without");
        if (!p)
            return 1;
        CHECK(vdi_gles2_set_level(p, 1) == VDI_GLES2_ERR_ARG, "level 1 without a coarse level");
        {
            double view[16], proj[16];
            scene_pose(&img->h, 5, W, H, view, proj);
            CHECK(vdi_gles2_set_view(r, view, proj, 0, 0, W, H) == VDI_GLES2_OK &&
                      vdi_gles2_set_level(r, 0) == VDI_GLES2_OK,
                  "level 0");
            glBindFramebuffer(GL_FRAMEBUFFER, fbo);
            glClearColor(0, 0, 0, 0);
            glClear(GL_COLOR_BUFFER_BIT);
            CHECK(vdi_gles2_draw(r) == VDI_GLES2_OK, "draw level 0");
            glReadPixels(0, 0, (GLsizei)W, (GLsizei)H, GL_RGBA, GL_UNSIGNED_BYTE, pa);
            CHECK(draw(p, &img->h, 5, pb) == VDI_GLES2_OK &&
                      memcmp(pa, pb, (size_t)W * H * 4) == 0,
                  "%s: level 0 after level 1 is not the full VDI's image", name);
        }
        {
            /* the statistics of a level-1 frame are its own: its target is
             * the one a renderer of the same options draws into */
            vdi_gles2_stats sp;
            vdi_gles2_get_stats(p, &sp);
            CHECK(l1_half == sp.half_float_target,
                  "%s: level 1 reported the %s target, a renderer without it %s", name,
                  l1_half ? "RGBA16F" : "RGBA8", sp.half_float_target ? "RGBA16F" : "RGBA8");
        }
        vdi_gles2_destroy(p);
        vdi_gles2_destroy(r);
        p = r = NULL;
    }
    printf("coarse level vs the CPU reference of the coarse VDI: worst PSNR %.2f dB over %d "
           "poses, 2 paths\n",
           worst, SCENE_POSES);
    vdi_cpu_destroy(cpu);
    vdi_image_destroy(coarse);
    vdi_image_destroy(img);
    free(pa);
    free(pb);
    free(refs);
    eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy, ctx);
    eglTerminate(dpy);
    return failures != 0;
}
