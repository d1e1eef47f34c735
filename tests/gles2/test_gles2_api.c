/* test_gles2_api.c — the runtime's API on an EGL surfaceless context:
 *   - create from a decoded image == create from the file bytes (tile by
 *     tile), bit for bit;
 *   - 16-bit batches (GL_OES_element_index_uint ignored, 7 boxes per
 *     batch: hundreds of draws) == one 32-bit draw, bit for bit;
 *   - context loss in the middle of a run: release(r, 1), destroy the EGL
 *     context, create a new one, restore(r): the same image, bit for bit;
 *     draw between the two says VDI_GLES2_ERR_RELEASED; release(r, 0) and
 *     restore on a live context likewise;
 *   - GL_OUT_OF_MEMORY (injected through the entry point table: llvmpipe
 *     does not produce it on demand) at load and restore: a result code,
 *     and the renderer recovers;
 *   - fragment count at the generating view: one per box, covering exactly
 *     the non-empty lists (the back depth face only; side faces edge-on);
 *   - errors: bad arguments, hostile bytes, every result string. */
#include "scenes.h"
#include "vdi_gles2.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES2/gl2.h>

#include "check.h"

static EGLDisplay dpy = EGL_NO_DISPLAY;
static EGLContext ctx = EGL_NO_CONTEXT;
static GLuint fbo, tex;
static uint32_t W = 40, H = 32;

static vdi_gles2_proc get_proc(void *user, const char *name)
{
    (void)user;
    return (vdi_gles2_proc)eglGetProcAddress(name);
}

/* Fault injection for GL_OUT_OF_MEMORY, which llvmpipe does not produce
 * on demand: the first glBufferData after arming reports it through the
 * next glGetError (the real call still runs). */
static int oom_armed, oom_pending;
static void GL_APIENTRY oom_buffer_data(GLenum t, GLsizeiptr n, const void *d, GLenum u)
{
    glBufferData(t, n, d, u);
    if (oom_armed) {
        oom_armed = 0;
        oom_pending = 1;
    }
}
static GLenum GL_APIENTRY oom_get_error(void)
{
    if (oom_pending) {
        oom_pending = 0;
        return GL_OUT_OF_MEMORY;
    }
    return glGetError();
}
static vdi_gles2_proc get_proc_oom(void *user, const char *name)
{
    vdi_gles2_proc p;
    (void)user;
    if (strcmp(name, "glBufferData") == 0) {
        void (GL_APIENTRY *f)(GLenum, GLsizeiptr, const void *, GLenum) = oom_buffer_data;
        memcpy(&p, &f, sizeof p);
        return p;
    }
    if (strcmp(name, "glGetError") == 0) {
        GLenum (GL_APIENTRY *f)(void) = oom_get_error;
        memcpy(&p, &f, sizeof p);
        return p;
    }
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

/* The context is lost: nothing of it is deleted by hand. */
static void context_lost(void)
{
    eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy, ctx);
    ctx = EGL_NO_CONTEXT;
}

/* Pose `pose` of a W x H view drawn into a vw x vh viewport (the same
 * rays at another pixel count) and read back, rows from the bottom. */
static vdi_gles2_result draw_at(vdi_gles2 *r, const vdi_header *g, int pose, uint32_t vw,
                                uint32_t vh, unsigned char *px)
{
    double view[16], proj[16];
    vdi_gles2_result res;
    scene_pose(g, pose, W, H, view, proj);
    if ((res = vdi_gles2_set_view(r, view, proj, 0, 0, vw, vh)) != VDI_GLES2_OK)
        return res;
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, (GLsizei)W, (GLsizei)H);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    if ((res = vdi_gles2_draw(r)) != VDI_GLES2_OK)
        return res;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, (GLsizei)vw, (GLsizei)vh, GL_RGBA, GL_UNSIGNED_BYTE, px);
    return VDI_GLES2_OK;
}

static vdi_gles2_result draw(vdi_gles2 *r, const vdi_header *g, int pose, unsigned char *px)
{
    return draw_at(r, g, pose, W, H, px);
}

static size_t nonzero(const unsigned char *px)
{
    size_t i, n = 0;
    for (i = 0; i < (size_t)W * H * 4; i++)
        n += px[i] != 0;
    return n;
}

int main(void)
{
    vdi_image *img = scene_synthetic(W, H, 0, 0);
    vdi_gles2_options opt, o16;
    vdi_gles2 *a = NULL, *b = NULL, *c = NULL;
    vdi_gles2_stats st;
    vdi_gles2_result res;
    unsigned char *bytes, *pa, *pb, *pc;
    size_t size = 0;
    uint64_t frags = 0, covered = 0, nonempty = 0, p;
    int pose, i;

    if (!img || !(bytes = scene_bytes(img, &size)))
        return 1;
    if (!context_up()) {
        printf("no EGL surfaceless OpenGL ES 2 context here (Mesa needed)\n");
        return 77;
    }
    pa = malloc((size_t)W * H * 4);
    pb = malloc((size_t)W * H * 4);
    pc = malloc((size_t)W * H * 4);
    memset(&opt, 0, sizeof opt);
    opt.get_proc_address = get_proc;
    /* the box path, whose boxes, batches and fragments are counted below;
     * the walk, the default here, has its own block */
    opt.path = VDI_GLES2_PATH_BOXES;
    o16 = opt;
    o16.ignore_extensions = "GL_OES_element_index_uint";
    o16.batch_boxes = 7;

    CHECK(vdi_gles2_create(img, &opt, &a) == VDI_GLES2_OK, "create from the image");
    CHECK(vdi_gles2_create_from_memory(bytes, size, NULL, &opt, &b, NULL) == VDI_GLES2_OK,
          "create from the bytes");
    CHECK(vdi_gles2_create(img, &o16, &c) == VDI_GLES2_OK, "create, 16-bit batches");
    if (!a || !b || !c)
        return 1;

    /* statistics and the paths taken */
    vdi_gles2_get_stats(a, &st);
    CHECK(st.index_bits == 32 && st.supersegments == img->count && st.vertex_bytes == 12,
          "32-bit path: %d bits, %llu boxes, %u B/vertex", st.index_bits,
          (unsigned long long)st.supersegments, st.vertex_bytes);
    vdi_gles2_get_stats(c, &st);
    CHECK(st.index_bits == 16, "ignoring GL_OES_element_index_uint: %d-bit", st.index_bits);

    /* the draw needs a view first */
    CHECK(vdi_gles2_draw(a) == VDI_GLES2_ERR_ARG, "draw before set_view");
    for (pose = 0; pose < SCENE_POSES; pose += 3) {
        CHECK(draw(a, &img->h, pose, pa) == VDI_GLES2_OK, "draw a, pose %d", pose);
        CHECK(draw(b, &img->h, pose, pb) == VDI_GLES2_OK, "draw b, pose %d", pose);
        CHECK(draw(c, &img->h, pose, pc) == VDI_GLES2_OK, "draw c, pose %d", pose);
        CHECK(memcmp(pa, pb, (size_t)W * H * 4) == 0, "pose %d: image != bytes", pose);
        CHECK(memcmp(pa, pc, (size_t)W * H * 4) == 0, "pose %d: 16-bit batches differ", pose);
        CHECK(nonzero(pa) > 0, "pose %d: empty image", pose);
    }
    vdi_gles2_get_stats(c, &st);
    CHECK(st.draw_calls > 20, "16-bit batches of 7 boxes: only %u draws", st.draw_calls);
    printf("16-bit path: %u draw calls for %llu boxes, same image as one 32-bit draw\n",
           st.draw_calls, (unsigned long long)img->count);

    /* one fragment per box at the generating view */
    CHECK(draw(a, &img->h, 0, pa) == VDI_GLES2_OK, "generating view");
    res = vdi_gles2_count_fragments(a, &frags, &covered);
    for (p = 0; p < (uint64_t)W * H; p++)
        nonempty += img->offsets[p + 1] > img->offsets[p];
    CHECK(res == VDI_GLES2_OK && frags == img->count && covered == nonempty,
          "generating view: %llu fragments for %llu boxes, %llu of %llu lists covered (%s)",
          (unsigned long long)frags, (unsigned long long)img->count,
          (unsigned long long)covered, (unsigned long long)nonempty,
          vdi_gles2_result_string(res));

    /* context loss in the middle of a run */
    CHECK(draw(a, &img->h, 4, pa) == VDI_GLES2_OK, "before the loss");
    vdi_gles2_release(a, 1);
    vdi_gles2_release(b, 1);
    vdi_gles2_release(c, 1);
    context_lost();
    CHECK(context_up(), "a new context");
    CHECK(vdi_gles2_draw(a) == VDI_GLES2_ERR_RELEASED, "draw after release");
    CHECK(vdi_gles2_restore(a) == VDI_GLES2_OK, "restore");
    CHECK(vdi_gles2_restore(c) == VDI_GLES2_OK, "restore c");
    CHECK(draw(a, &img->h, 4, pb) == VDI_GLES2_OK, "after the loss");
    CHECK(memcmp(pa, pb, (size_t)W * H * 4) == 0, "the restored renderer draws differently");
    CHECK(draw(c, &img->h, 4, pc) == VDI_GLES2_OK && memcmp(pa, pc, (size_t)W * H * 4) == 0,
          "the restored 16-bit renderer draws differently");
    /* a voluntary release on a live context */
    vdi_gles2_release(a, 0);
    CHECK(vdi_gles2_restore(a) == VDI_GLES2_OK, "restore after release(0)");
    CHECK(draw(a, &img->h, 4, pb) == VDI_GLES2_OK && memcmp(pa, pb, (size_t)W * H * 4) == 0,
          "release(0) + restore draws differently");
    printf("context loss: release, new EGL context, restore: same image\n");
    vdi_gles2_destroy(b);   /* released and never restored: frees CPU memory only */

    /* the walk path (options.path): its statistics, the image of the box
     * path at the generating view within 2/255 (both match the CPU
     * reference, test_gles2_render), the same image after a context loss,
     * and bad options */
    {
        vdi_gles2_options ow = opt, bad = opt, od = opt;
        vdi_gles2 *w = NULL, *x = NULL;
        unsigned char *pw = malloc((size_t)W * H * 4);
        size_t i, worst = 0;
        ow.path = VDI_GLES2_PATH_WALK;
        od.path = VDI_GLES2_PATH_AUTO;
        CHECK(vdi_gles2_create(img, &od, &x) == VDI_GLES2_OK && x, "create with the default path");
        if (x) {
            vdi_gles2_get_stats(x, &st);
            CHECK(st.path == VDI_GLES2_PATH_WALK, "the default path on llvmpipe (highp): %d",
                  st.path);
            vdi_gles2_destroy(x);
            x = NULL;
        }
        CHECK(pw && vdi_gles2_create_from_memory(bytes, size, NULL, &ow, &w, NULL) == VDI_GLES2_OK,
              "create the walk");
        if (!w || !pw)
            return 1;
        vdi_gles2_get_stats(w, &st);
        CHECK(st.path == VDI_GLES2_PATH_WALK && st.tile == 8 && st.texture_bytes > 0 &&
                  st.boxes == 0 && st.gpu_bytes_per_supersegment < 32.0,
              "walk stats: path %d, tile %u, %llu boxes, %.1f B/supersegment", st.path,
              st.tile, (unsigned long long)st.boxes, st.gpu_bytes_per_supersegment);
        CHECK(draw(a, &img->h, 0, pa) == VDI_GLES2_OK && draw(w, &img->h, 0, pw) == VDI_GLES2_OK,
              "draw both paths");
        for (i = 0; i < (size_t)W * H * 4; i++) {
            size_t d = pa[i] > pw[i] ? (size_t)(pa[i] - pw[i]) : (size_t)(pw[i] - pa[i]);
            worst = d > worst ? d : worst;
        }
        CHECK(worst <= 2, "walk against boxes at the generating view: %zu/255", worst);
        vdi_gles2_release(w, 1);
        context_lost();
        CHECK(context_up(), "a new context for the walk");
        CHECK(vdi_gles2_restore(w) == VDI_GLES2_OK, "restore the walk");
        CHECK(draw(w, &img->h, 0, pb) == VDI_GLES2_OK && memcmp(pw, pb, (size_t)W * H * 4) == 0,
              "the restored walk draws differently");
        vdi_gles2_destroy(w);
        bad.path = 3;
        CHECK(vdi_gles2_create(img, &bad, &x) == VDI_GLES2_ERR_ARG && !x, "path 3: ERR_ARG");
        bad.path = VDI_GLES2_PATH_WALK;
        bad.tile = 65;
        CHECK(vdi_gles2_create(img, &bad, &x) == VDI_GLES2_ERR_ARG && !x, "tile 65: ERR_ARG");
        free(pw);
        printf("walk path: %.1f GPU B/supersegment, within %zu/255 of the boxes, restored\n",
               st.gpu_bytes_per_supersegment, worst);
        /* vdi_gles2_set_scale(2): the half-size image of the same rays,
         * upsampled as GL_LINEAR does (texel (x + 0.5) / 2 - 0.5, clamped);
         * the 8-bit rounding of the half-size readback is the difference */
        {
            vdi_gles2 *sr = NULL;
            unsigned char *ph = malloc((size_t)W * H * 4), *ps = malloc((size_t)W * H * 4);
            double se = 0.0, mx = 0.0, ps_db;
            uint32_t x, y, k, hw = W / 2, hh = H / 2;
            vdi_gles2_stats ss;
            CHECK(ph && ps && vdi_gles2_create(img, &od, &sr) == VDI_GLES2_OK, "create for scale");
            if (!sr || !ph || !ps)
                return 1;
            CHECK(vdi_gles2_set_scale(sr, 0) == VDI_GLES2_ERR_ARG &&
                      vdi_gles2_set_scale(sr, VDI_GLES2_MAX_SCALE + 1) == VDI_GLES2_ERR_ARG,
                  "set_scale outside 1..%u: ERR_ARG", VDI_GLES2_MAX_SCALE);
            CHECK(draw(sr, &img->h, 4, pa) == VDI_GLES2_OK, "full size");
            CHECK(draw_at(sr, &img->h, 4, hw, hh, ph) == VDI_GLES2_OK, "half size");
            CHECK(vdi_gles2_set_scale(sr, 2) == VDI_GLES2_OK && draw(sr, &img->h, 4, ps) == VDI_GLES2_OK,
                  "scale 2");
            vdi_gles2_get_stats(sr, &ss);
            CHECK(ss.scale == 2, "stats.scale %u", ss.scale);
            for (y = 0; y < H; y++)
                for (x = 0; x < W; x++) {
                    double fx = (x + 0.5) / 2.0 - 0.5, fy = (y + 0.5) / 2.0 - 0.5;
                    int x0 = (int)floor(fx), y0 = (int)floor(fy);
                    double ax = fx - x0, ay = fy - y0;
                    int xa = x0 < 0 ? 0 : x0, xb = x0 + 1 > (int)hw - 1 ? (int)hw - 1 : x0 + 1;
                    int ya = y0 < 0 ? 0 : y0, yb = y0 + 1 > (int)hh - 1 ? (int)hh - 1 : y0 + 1;
                    for (k = 0; k < 4; k++) {
                        double v = (1 - ay) * ((1 - ax) * ph[(ya * hw + xa) * 4 + k] +
                                               ax * ph[(ya * hw + xb) * 4 + k]) +
                                   ay * ((1 - ax) * ph[(yb * hw + xa) * 4 + k] +
                                         ax * ph[(yb * hw + xb) * 4 + k]);
                        double d = v - ps[(y * W + x) * 4 + k];
                        se += d * d;
                        mx = fmax(mx, fabs(d));
                    }
                }
            ps_db = 10.0 * log10(255.0 * 255.0 / fmax(se / (W * H * 4.0), 1e-12));
            CHECK(ps_db >= 45.0, "scale 2 against the upsampled half-size image: %.1f dB, max %.1f",
                  ps_db, mx);
            CHECK(vdi_gles2_set_scale(sr, 1) == VDI_GLES2_OK && draw(sr, &img->h, 4, ps) == VDI_GLES2_OK &&
                      memcmp(pa, ps, (size_t)W * H * 4) == 0,
                  "back to scale 1: not the full-size image");
            printf("set_scale(2): %.1f dB (max %.1f/255) from the half-size image upsampled; "
                   "back to 1: the same image\n", ps_db, mx);
            vdi_gles2_destroy(sr);
            free(ph);
            free(ps);
        }
        /* a and c were made on the first context: rebuild them here */
        vdi_gles2_release(a, 1);
        vdi_gles2_release(c, 1);
        CHECK(vdi_gles2_restore(a) == VDI_GLES2_OK && vdi_gles2_restore(c) == VDI_GLES2_OK,
              "restore a and c on the walk's context");
        CHECK(draw(a, &img->h, 4, pa) == VDI_GLES2_OK, "pose 4 again");
    }

    /* GL_OUT_OF_MEMORY at load and at restore: a result code */
    {
        vdi_gles2_options oo = opt;
        vdi_gles2 *x = NULL;
        oo.get_proc_address = get_proc_oom;
        oom_armed = 1;
        CHECK(vdi_gles2_create(img, &oo, &x) == VDI_GLES2_ERR_GL_OUT_OF_MEMORY && !x,
              "GL_OUT_OF_MEMORY at load");
        oom_armed = 0;
        oom_pending = 0;
        CHECK(vdi_gles2_create(img, &oo, &x) == VDI_GLES2_OK, "create after the OOM");
        if (x) {
            vdi_gles2_release(x, 0);
            oom_armed = 1;
            CHECK(vdi_gles2_restore(x) == VDI_GLES2_ERR_GL_OUT_OF_MEMORY,
                  "GL_OUT_OF_MEMORY at restore");
            CHECK(vdi_gles2_draw(x) == VDI_GLES2_ERR_RELEASED, "still released after it");
            oom_armed = 0;
            oom_pending = 0;
            CHECK(vdi_gles2_restore(x) == VDI_GLES2_OK, "restore after the OOM");
            CHECK(draw(x, &img->h, 4, pb) == VDI_GLES2_OK &&
                      memcmp(pa, pb, (size_t)W * H * 4) == 0, "draw after the OOM");
            vdi_gles2_destroy(x);
        }
        printf("GL_OUT_OF_MEMORY (injected) at load and restore: result codes\n");
    }

    /* an empty VDI (no supersegment at all) draws nothing, without error */
    {
        vdi_image *e = NULL;
        vdi_gles2 *x = NULL;
        uint64_t f = 1, cv = 1;
        if (vdi_image_create(&img->h, NULL, &e) == VDI_OK && vdi_image_alloc(e, 0, 0, 1) == VDI_OK) {
            CHECK(vdi_gles2_create(e, &opt, &x) == VDI_GLES2_OK, "create an empty VDI");
            if (x) {
                CHECK(draw(x, &img->h, 3, pb) == VDI_GLES2_OK && nonzero(pb) == 0,
                      "an empty VDI draws nothing");
                CHECK(vdi_gles2_count_fragments(x, &f, &cv) == VDI_GLES2_OK && f == 0 && cv == 0,
                      "an empty VDI has no fragment");
                vdi_gles2_destroy(x);
            }
        }
        vdi_image_destroy(e);
    }

    /* errors */
    {
        double view[16], proj[16];
        unsigned char junk[64];
        vdi_gles2 *x = NULL;
        scene_pose(&img->h, 0, W, H, view, proj);
        view[5] = NAN;
        CHECK(vdi_gles2_set_view(a, view, proj, 0, 0, W, H) == VDI_GLES2_ERR_ARG, "NaN view");
        CHECK(vdi_gles2_set_view(a, proj, proj, 0, 0, 0, H) == VDI_GLES2_ERR_ARG, "0 width");
        CHECK(vdi_gles2_create(NULL, &opt, &x) == VDI_GLES2_ERR_ARG && !x, "NULL image");
        memset(junk, 0x5a, sizeof junk);
        CHECK(vdi_gles2_create_from_memory(junk, sizeof junk, NULL, &opt, &x, NULL) ==
                  VDI_GLES2_ERR_FORMAT && !x, "junk bytes");
        CHECK(vdi_gles2_create_from_memory(bytes, size / 2, NULL, &opt, &x, NULL) ==
                  VDI_GLES2_ERR_FORMAT && !x, "truncated bytes");
        for (i = 0; i < VDI_GLES2_RESULT_COUNT; i++) {
            int j;
            CHECK(strcmp(vdi_gles2_result_string((vdi_gles2_result)i), "unknown result code"),
                  "code %d has no string", i);
            for (j = 0; j < i; j++)
                CHECK(strcmp(vdi_gles2_result_string((vdi_gles2_result)i),
                             vdi_gles2_result_string((vdi_gles2_result)j)),
                      "codes %d and %d share a string", i, j);
        }
        CHECK(!strcmp(vdi_gles2_result_string(VDI_GLES2_RESULT_COUNT), "unknown result code") &&
                  !strcmp(vdi_gles2_result_string((vdi_gles2_result)-1), "unknown result code"),
              "unknown codes");
    }
    vdi_gles2_destroy(a);
    vdi_gles2_destroy(c);
    context_lost();
    eglTerminate(dpy);
    vdi_image_destroy(img);
    free(bytes);
    free(pa);
    free(pb);
    free(pc);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("gles2 api: all checks passed\n");
    return 0;
}
