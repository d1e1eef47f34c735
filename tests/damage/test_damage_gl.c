/* test_damage_gl.c — damaged VDIs through the GLES2 runtime's own loader
 * (vdi_gles2_create_from_memory), which decodes tile by tile without
 * vdi_validate: the damage that passes the reader's structural checks
 * (fronts after backs, unsorted or overlapping lists, any codes) reaches
 * the ordering, the geometry and the shaders. Each file that loads is drawn
 * at three views (the generating one, orbited 60 degrees, from behind) and
 * read back: no crash (ASan+UBSan in the second pass), no GL error, and
 * every pixel premultiplied (each colour channel <= its alpha, one code of
 * rounding allowed): a fixed-point readback cannot show a NaN itself, but
 * garbage geometry or opacity breaks this invariant. A refusal must be
 * VDI_GLES2_ERR_FORMAT, VDI_GLES2_ERR_LIMIT or (camera matrices the
 * runtime cannot map) VDI_GLES2_ERR_ARG; the refusals of the
 * loader's own consistency checks (tile rectangles, counts against the
 * header's total), which carry no spec rule, are counted.
 *
 * Files: the 12 x 12 stored (uncompressed) Shepp-Logan VDI of
 * test_damage.c, with the CRC of every damaged chunk recomputed:
 *   - a 4-byte window of 00, FF or the complement at every 5th offset;
 *   - 400 files of 1 to 8 random bit flips (xorshift32, seed 0x5eed).
 * One EGL surfaceless context for all. Exit 77 without EGL. */
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES2/gl2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "damage.h"
#include "vdi.h"
#include "vdi_encoder.h"
#include "vdi_gles2.h"

#define W 32
#define H 32

static vdi_gles2_proc get_proc(void *user, const char *name)
{
    (void)user;
    return (vdi_gles2_proc)eglGetProcAddress(name);
}


static struct {
    uint64_t tried, drawn, refused_format, refused_limit, refused_arg, other, no_rule, gl_errors,
        bad_pixels, views_refused;
} st;

static vdi_read_options RO;
static vdi_gles2_options GO;

static void try_file(const unsigned char *data, size_t size)
{
    vdi_gles2 *r = NULL;
    vdi_error err;
    vdi_gles2_result res;
    memset(&err, 0, sizeof err);
    st.tried++;
    res = vdi_gles2_create_from_memory(data, size, &RO, &GO, &r, &err);
    if (res == VDI_GLES2_ERR_FORMAT) {
        st.refused_format++;
        if (err.rule[0] == '\0') {
            /* The loader's own consistency checks (tile rectangles, counts
             * against the header's total) have no rule of their own. */
            st.no_rule++;
        }
        return;
    }
    if (res == VDI_GLES2_ERR_LIMIT) {
        st.refused_limit++;
        return;
    }
    if (res == VDI_GLES2_ERR_ARG) {
        /* finish_create refuses camera matrices it cannot map (q_maps) with
         * ERR_ARG: a clean refusal, counted apart (FORMAT would name it
         * better: the bytes, not the caller, are at fault). */
        st.refused_arg++;
        return;
    }
    if (res != VDI_GLES2_OK) {
        st.other++;
        fprintf(stderr, "create: %s\n", vdi_gles2_result_string(res));
        return;
    }
    {
        vdi_header h;
        double v[16];
        int k;
        unsigned char px[W * H * 4];
        const vdi_header *hh = NULL;
        vdi_reader *rd = NULL;
        /* The header through the reader again (the renderer keeps none). */
        if (vdi_reader_open(data, size, &RO, &rd, &err) == VDI_OK) {
            hh = vdi_reader_header(rd);
            h = *hh;
            vdi_reader_close(rd);
        } else {
            st.other++;
            vdi_gles2_destroy(r);
            return;
        }
        for (k = 0; k < 3; k++) {
            int i;
            if (k == 0)
                memcpy(v, h.view, sizeof v);
            else
                vdi_camera_rotate(h.view, h.up, h.bounds_min, h.bounds_max, k == 1 ? 60.0 : 180.0,
                                  v);
            glClearColor(0, 0, 0, 0);
            glClear(GL_COLOR_BUFFER_BIT);
            res = vdi_gles2_set_view(r, v, h.proj, 0, 0, W, H);
            if (res == VDI_GLES2_ERR_ARG) {
                /* the orbited camera of a damaged header (its up axis or
                 * bounds) need not be a camera: refused, as it must be */
                st.views_refused++;
                continue;
            }
            if (res != VDI_GLES2_OK || (res = vdi_gles2_draw(r)) != VDI_GLES2_OK) {
                st.other++;
                fprintf(stderr, "view %d: %s\n", k, vdi_gles2_result_string(res));
                break;
            }
            glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, px);
            if (glGetError() != GL_NO_ERROR)
                st.gl_errors++;
            for (i = 0; i < W * H; i++)
                if (px[4 * i] > px[4 * i + 3] + 1 || px[4 * i + 1] > px[4 * i + 3] + 1 ||
                    px[4 * i + 2] > px[4 * i + 3] + 1)
                    st.bad_pixels++;
        }
        if (k == 3)
            st.drawn++;
    }
    vdi_gles2_destroy(r);
}

static unsigned char *encode_stored(size_t *size)
{
    vdi_volume *vol = NULL;
    vdi_enc_error eerr;
    vdi_tf tf;
    vdi_orbit o;
    vdi_header cam;
    vdi_raycast_options ro;
    vdi_raycast_output out;
    vdi_write_options wo;
    vdi_error err;
    unsigned char *buf = NULL;
    double bmin[3], bmax[3];
    if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 32, &vol, &eerr) != VDI_ENC_OK ||
        vdi_tf_preset("phantom", &tf) != VDI_ENC_OK)
        return NULL;
    vdi_orbit_defaults(&o);
    vdi_volume_bounds(vol, bmin, bmax);
    memset(&cam, 0, sizeof cam);
    if (vdi_camera_orbit(&o, bmin, bmax, 12, 12, &cam) != VDI_OK)
        return NULL;
    cam.width = cam.height = 12;
    memset(&ro, 0, sizeof ro);
    ro.want_vdi = 1;
    ro.no_image = 1;
    ro.seg.gamma = 0.05;
    if (vdi_raycast(vol, &tf, &cam, &ro, &out, &eerr) != VDI_ENC_OK)
        return NULL;
    memset(&wo, 0, sizeof wo);
    wo.level = VDI_LEVEL_STORE;
    if (vdi_write_size(out.vdi, &wo, size, &err) == VDI_OK && (buf = malloc(*size)) != NULL &&
        vdi_write_memory(out.vdi, &wo, buf, *size, size, &err) != VDI_OK) {
        free(buf);
        buf = NULL;
    }
    vdi_raycast_output_free(&out);
    vdi_volume_destroy(vol);
    return buf;
}

int main(void)
{
    static const EGLint cfg_attr[] = { EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE,
                                       EGL_OPENGL_ES2_BIT, EGL_NONE };
    static const EGLint ctx_attr[] = { EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE };
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display;
    EGLDisplay dpy = EGL_NO_DISPLAY;
    EGLContext ctx;
    EGLConfig cfg;
    EGLint n;
    GLuint fbo, rb;
    unsigned char *data, *buf;
    size_t size, i;
    int m, failed = 0;

    get_display = (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (get_display)
        dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, NULL, NULL)) {
        printf("no EGL surfaceless display (Mesa EGL needed)\n");
        return 77;
    }
    if (!eglBindAPI(EGL_OPENGL_ES_API) || !eglChooseConfig(dpy, cfg_attr, &cfg, 1, &n) || n < 1 ||
        (ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attr)) == EGL_NO_CONTEXT ||
        !eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
        printf("no OpenGL ES 2 context\n");
        eglTerminate(dpy);
        return 77;
    }
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA4, W, H);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        fprintf(stderr, "incomplete framebuffer\n");
        return 1;
    }
    memset(&GO, 0, sizeof GO);
    GO.get_proc_address = get_proc;
    memset(&RO, 0, sizeof RO);
    vdi_limits_defaults(&RO.limits);
    RO.limits.max_width = RO.limits.max_height = 64;
    RO.limits.max_pixels = 4096;
    RO.limits.max_per_list = 1024;
    RO.limits.max_supersegments = 1u << 16;
    RO.limits.max_unpacked_bytes = 1u << 20;

    data = encode_stored(&size);
    buf = data ? malloc(size) : NULL;
    if (!buf) {
        fprintf(stderr, "encode failed\n");
        return 1;
    }
    try_file(data, size);
    if (st.drawn != 1) {
        fprintf(stderr, "the undamaged file does not draw\n");
        return 1;
    }
    memset(&st, 0, sizeof st);
    for (i = 0; i + 4 <= size; i += 5)
        for (m = 0; m < 3; m++) {
            if (!overwrite_window(buf, data, size, i, m))
                continue;
            fix_crcs(data, buf, size, i, i + 4);
            try_file(buf, size);
        }
    for (i = 0; i < 400; i++) {
        uint32_t flips = 1 + next() % 8, k;
        memcpy(buf, data, size);
        for (k = 0; k < flips; k++) {
            size_t at = next() % size;
            buf[at] ^= (unsigned char)(1u << (next() % 8));
            fix_crcs(data, buf, size, at, at + 1);
        }
        try_file(buf, size);
    }
    printf("| damaged files | drawn (3 views) | refused: format | of which without a rule | "
           "refused: limit | refused: arg | other errors | GL errors | bad pixels |\n"
           "|---|---|---|---|---|---|---|---|---|\n"
           "| %llu | %llu | %llu | %llu | %llu | %llu | %llu | %llu | %llu |\n",
           (unsigned long long)st.tried, (unsigned long long)st.drawn,
           (unsigned long long)st.refused_format, (unsigned long long)st.no_rule,
           (unsigned long long)st.refused_limit, (unsigned long long)st.refused_arg,
           (unsigned long long)st.other,
           (unsigned long long)st.gl_errors, (unsigned long long)st.bad_pixels);
    printf("\n%llu orbited views of damaged headers refused by set_view (ERR_ARG)\n",
           (unsigned long long)st.views_refused);
    if (st.other || st.gl_errors || st.bad_pixels) {
        fprintf(stderr, "FAIL: %llu other errors, %llu GL errors, %llu bad pixels\n",
                (unsigned long long)st.other, (unsigned long long)st.gl_errors,
                (unsigned long long)st.bad_pixels);
        failed = 1;
    }
    free(buf);
    free(data);
    glDeleteFramebuffers(1, &fbo);
    glDeleteRenderbuffers(1, &rb);
    eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy, ctx);
    eglTerminate(dpy);
    return failed;
}
