/* test_stability_gl.c — the GLES2 stage of the stiff and extreme cases
 * suite (README): the cases that the GLES2 runtime applies to, written to
 * .vdi bytes, drawn through the gles2 and osmesa backends of `vdi render`
 * (EGL surfaceless Mesa, and OSMesa's desktop GL with ES2 compatibility:
 * samples/vdi/render_gl.c) on the default walk path, and through gles2 on
 * the box path (VDI_GLES2_PATH=boxes), and compared per pixel with
 * the long-double model on the same quantized codes (stab_model_ray_n).
 * Bound per pixel: the accumulation target rounds each blend (RGBA16F:
 * 2^-11 relative to a value <= 1; RGBA8, the fallback: 1/510 absolute),
 * and an error made blending fragment k reaches the pixel scaled by the
 * transmittance T_k in front of it (back to front, every later blend
 * multiplies it by 1 - kappa); the 8-bit readback rounds once more
 * (1/510); the float32 fragment math adds 1e-6 per fragment, more than
 * ten times the largest float32 error of half.c's model (9.3e-8 over
 * 160000 fragments, 1 in 8 grazing: a measured margin), also scaled by T_k:
 *     bound = 1/510 + (1/510 + 1e-6) sum_k T_k  (+ the model's own bound)
 * which covers both targets. Rays lying in an outer face of the data are
 * allowed 0 too (rasterisation rules, like rounding, put them in or out).
 * A backend that cannot start here is skipped with a table line; exit 77
 * when neither can. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render_backend.h"
#include "stab.h"
#include "vdi_encoder.h"

static const float RGB[3] = { 0.8f, 0.5f, 0.2f };
static const double ORIGIN[3] = { 0.0, 0.0, 0.0 };
static const double AHEAD[3] = { 0.0, 0.0, -1.0 };
static const double UPY[3] = { 0.0, 1.0, 0.0 };
static const double PERSP_CENTRE[3] = { 0.0, 0.0, -4.0 };

static int no_gl;
/* The backend of this pass: gles2 (EGL surfaceless), then osmesa (desktop
 * GL with ES2 compatibility, Mesa's other front end), then gles2 on the box
 * path; NAME names the pass in the table. */
static const render_backend *BE;
static const char *NAME;

static void die(const char *what)
{
    fprintf(stderr, "test_stability_gl: %s\n", what);
    exit(1);
}

/* img (float form) -> file bytes -> the image the runtime sees (codes). */
static unsigned char *to_bytes(const vdi_image *img, size_t *size, vdi_image **codes)
{
    vdi_error err;
    unsigned char *buf = NULL;
    if (vdi_write_size(img, NULL, size, &err) != VDI_OK || !(buf = malloc(*size)) ||
        vdi_write_memory(img, NULL, buf, *size, size, &err) != VDI_OK ||
        vdi_read_memory(buf, *size, NULL, codes, &err) != VDI_OK)
        die(err.message);
    return buf;
}

static void gl_vs_model_edge(const char *name, const vdi_image *img, const double view[16],
                             const double proj[16], uint32_t w, uint32_t h, uint32_t cols,
                             uint32_t rows)
{
    const render_backend *be = BE;
    const char *be_name = NAME;
    char stage[64];
    vdi_image *codes = NULL;
    size_t size;
    unsigned char *bytes = to_bytes(img, &size, &codes);
    void *ctx = NULL;
    render_load_info li;
    render_frame_info fi;
    char err[256];
    float *out = malloc((size_t)w * h * 4 * sizeof *out);
    double werr = 0.0, wbound = 1.0, worst = -1.0;
    uint32_t x, y;
    if (!out)
        die("out of memory");
    if (be->open(&ctx, bytes, size, w, h, &li, err, sizeof err) != 0) {
        if (!ctx && (strstr(err, "EGL") || strstr(err, "OSMesa"))) {
            no_gl = 1;
            printf("| %-30s | %-22s | %10s | %10s | skipped |\n", name, be_name, err, "");
        } else {
            stab_check(name, be_name, 0, err);
        }
        goto done;
    }
    if (be->frame(ctx, view, proj, out, &fi, err, sizeof err) != 0) {
        stab_check(name, be_name, 0, err);
        be->close(ctx);
        goto done;
    }
    be->close(ctx);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            stab_ray ray;
            ld m[4] = { 0.0L, 0.0L, 0.0L, 0.0L };
            double b = 0.0, e = 0.0, bound, st = 0.0;
            const float *o = out + 4 * ((size_t)y * w + x);
            int c;
            if (stab_pixel_ray(view, proj, w, h, x, y, &ray))
                stab_model_ray_n(codes, 1, &ray, m, &b, &st);
            for (c = 0; c < 4; c++) {
                double d = fabs((double)o[c] - (double)m[c]);
                if (!(d <= e))
                    e = d;
            }
            if ((x < 32 && (cols >> x & 1u)) || (y < 32 && (rows >> y & 1u))) {
                double z = 0.0;
                for (c = 0; c < 4; c++)
                    if (!(fabs((double)o[c]) <= z))
                        z = fabs((double)o[c]);
                if (z < e)
                    e = z;
            }
            bound = 1.0 / 510.0 + (1.0 / 510.0 + 1e-6) * st + b;
            if (!(e <= bound) && worst <= 1.0)
                fprintf(stderr, "%s: pixel (%u, %u): gl %.6g %.6g %.6g %.6g, model %.6Lg %.6Lg "
                        "%.6Lg %.6Lg, sum T %.3g\n", name, x, y, o[0], o[1], o[2], o[3],
                        m[0], m[1], m[2], m[3], st);
            if (!(e / bound <= worst)) {
                worst = e / bound;
                werr = e;
                wbound = bound;
            }
        }
    snprintf(stage, sizeof stage, "%s vs model (codes)", be_name);
    stab_row(name, stage, werr, wbound,
             stab_nonfinite(out, (uint64_t)w * h * 4));
done:
    free(out);
    free(bytes);
    vdi_image_destroy(codes);
}

static void gl_vs_model(const char *name, const vdi_image *img, const double view[16],
                        const double proj[16], uint32_t w, uint32_t h)
{
    gl_vs_model_edge(name, img, view, proj, w, h, 0, 0);
}

static void gen(const char *name, const vdi_image *img)
{
    gl_vs_model(name, img, img->h.view, img->h.proj, img->h.width, img->h.height);
}

static void case_opacity(void)
{
    vdi_segment s = { 1.0f, 2.0f, 0.8f, 0.5f, 0.2f, 0.00995f };
    vdi_image *img;
    double v[16], p[16], c[3] = { 0.0, 0.0, -1.5 };
    img = stab_one_pixel(&s, 1, 0.5, 2.5);
    gen("alpha 1e-7 x 1e5 samples", img);
    stab_oblique(c, 30.0, 1.0, 8, 8, v, p);
    gl_vs_model("alpha 1e-7 x 1e5 samples", img, v, p, 8, 8);
    vdi_image_destroy(img);
    s.a = 1.0f;
    img = stab_one_pixel(&s, 1, 0.5, 2.5);
    gen("alpha = 1 exactly", img);
    stab_oblique(c, 45.0, 1.0, 16, 16, v, p);
    gl_vs_model("alpha = 1 exactly", img, v, p, 16, 16);
    stab_oblique(c, 80.0, 1.0, 16, 16, v, p);
    gl_vs_model("alpha = 1 exactly", img, v, p, 16, 16);
    vdi_image_destroy(img);
    s.a = 1.0f - 1e-7f;   /* code 255: the same as 1 after quantization */
    img = stab_one_pixel(&s, 1, 0.5, 2.5);
    stab_oblique(c, 30.0, 1.0, 16, 16, v, p);
    gl_vs_model("alpha = 1 - 1e-7", img, v, p, 16, 16);
    vdi_image_destroy(img);
    /* Empty: a VDI without supersegments draws nothing. */
    {
        vdi_header h;
        stab_header(&h, 8, 8, 0, ORIGIN, PERSP_CENTRE, 40.0, 0.0, 0.5, 10.0);
        if (vdi_image_create(&h, NULL, &img) != VDI_OK || vdi_image_alloc(img, 0, 1, 0) != VDI_OK)
            die("empty");
        gen("empty volume", img);
        vdi_image_destroy(img);
    }
}

static void case_thin_grazing(void)
{
    vdi_header h;
    vdi_image *img;
    double v[16], p[16], eye[3] = { 1.5, 0.8, 1.0 }, step, d0;
    double c[3] = { 0.0, 0.0, -1.0 };
    vdi_segment s = { 1.0f, 1.0f + 1e-6f, 0.8f, 0.5f, 0.2f, 0.5f };
    static const double th[3] = { 60.0, 89.9, 89.9999 };
    int i;
    char name[64];
    stab_header(&h, 8, 8, 0, ORIGIN, PERSP_CENTRE, 40.0, 0.0, 0.5, 10.0);
    step = (h.depth_far - h.depth_near) / 65535.0;
    d0 = vdi_depth_decode(&h, 10000);
    img = stab_block(&h, 0, 8, 0, 8, d0 + 0.1 * step, d0 + 0.3 * step, -0.3, RGB);
    gen("thin: front == back codes", img);
    stab_camera(eye, PERSP_CENTRE, UPY, 0, 30.0, 0.0, 1.0, 0.1, 20.0, v, p);
    gl_vs_model("thin: front == back codes", img, v, p, 16, 16);
    vdi_image_destroy(img);
    /* mu = 1e-6 of the pixel: after quantization a thin box, seen edge-on. */
    img = stab_one_pixel(&s, 1, 0.5, 2.5);
    for (i = 0; i < 3; i++) {
        snprintf(name, sizeof name, "grazing thin box th=%g", th[i]);
        stab_oblique(c, th[i], 0.6, 1, 8, v, p);
        gl_vs_model(name, img, v, p, 1, 8);
    }
    vdi_image_destroy(img);
    /* l -> 0: rays clipping the edge x = 0.5, d = 1 of a [1, 2] box. */
    s.back = 2.0f;
    s.a = 0.6f;
    img = stab_one_pixel(&s, 1, 0.5, 2.5);
    c[0] = 0.5;
    stab_oblique(c, 45.0, 1e-3, 8, 1, v, p);
    gl_vs_model("l -> 0 (corner clips)", img, v, p, 8, 1);
    vdi_image_destroy(img);
}

static void case_geometry(void)
{
    vdi_header h;
    vdi_image *img;
    double v[16], p[16], eye[3], ctr[3];
    static const double inside[3] = { 0.1, -0.05, -4.0 }, back_at[3] = { 0.5, 0.3, -1.0 };
    static const double plane[3] = { 2.0, 0.0, 0.0 };
    static const double behind[3] = { 0.2, 0.1, 3.0 }, away[3] = { 0.0, 0.0, 10.0 };
    stab_header(&h, 4, 4, 1, ORIGIN, AHEAD, 0.0, 2.0, 0.5, 4.0);
    img = stab_block(&h, 0, 4, 0, 4, 1.0, 3.0, -0.4, RGB);
    eye[0] = 0.5; eye[1] = 0.5; eye[2] = 0.0;
    ctr[0] = 0.5; ctr[1] = 0.5; ctr[2] = -1.0;
    stab_camera(eye, ctr, UPY, 1, 0.0, 2.0, 1.0, 0.5, 4.0, v, p);
    /* centres on x = -1 .. 2 and y = 2 .. -1: row 0 and column 3 lie in
     * the outer faces y = 2 and x = 2 */
    gl_vs_model_edge("rays along faces/edges", img, v, p, 4, 4, 1u << 3, 1u);
    /* tilted 30 degrees in y, rays lying in the planes x = -2 .. 2 */
    ctr[0] = 0.0; ctr[1] = 0.0; ctr[2] = -2.0;
    eye[0] = 0.0; eye[1] = 3.0 * sin(0.5235987755982988);
    eye[2] = -2.0 + 3.0 * cos(0.5235987755982988);
    stab_camera(eye, ctr, UPY, 1, 0.0, 0.5, 5.0, 0.1, 10.0, v, p);
    gl_vs_model_edge("rays in face planes, tilted", img, v, p, 5, 1, 1u | 1u << 4, 0);
    ctr[0] = 0.0; ctr[1] = 0.0; ctr[2] = -1.0;
    eye[0] = 1.3; eye[1] = 0.7; eye[2] = 0.5;
    stab_camera(eye, ctr, UPY, 0, 20.0, 0.0, 1.0, 0.1, 10.0, v, p);
    gl_vs_model("ray through frustum corner", img, v, p, 5, 5);
    vdi_image_destroy(img);

    stab_header(&h, 8, 8, 0, ORIGIN, PERSP_CENTRE, 40.0, 0.0, 0.5, 10.0);
    img = stab_block(&h, 0, 8, 0, 8, 2.0, 6.0, 0.3, RGB);
    stab_camera(inside, back_at, UPY, 0, 60.0, 0.0, 1.0, 1e-3, 20.0, v, p);
    gl_vs_model("camera inside a frustum", img, v, p, 16, 16);
    stab_camera(plane, PERSP_CENTRE, UPY, 0, 60.0, 0.0, 1.0, 1e-2, 20.0, v, p);
    gl_vs_model("camera on eye plane (w = 0)", img, v, p, 16, 16);
    stab_camera(behind, PERSP_CENTRE, UPY, 0, 60.0, 0.0, 1.0, 1e-2, 20.0, v, p);
    gl_vs_model("camera behind, looking on", img, v, p, 16, 16);
    stab_camera(behind, away, UPY, 0, 60.0, 0.0, 1.0, 1e-2, 20.0, v, p);
    gl_vs_model("camera behind, looking away", img, v, p, 16, 16);
    stab_camera(plane, PERSP_CENTRE, UPY, 1, 0.0, 3.0, 1.0, 0.1, 20.0, v, p);
    gl_vs_model("ortho view of perspective VDI", img, v, p, 16, 16);
    vdi_image_destroy(img);
}

static void case_ranges(void)
{
    static const double ratio[2] = { 1e-6, 1.0 - 1e-6 };
    static const double fov[2] = { 1e-4, 179.9 };
    char name[64];
    int i;
    for (i = 0; i < 2; i++) {
        vdi_header h;
        vdi_image *img;
        double n = 10.0 * ratio[i], f = 10.0;
        snprintf(name, sizeof name, "near/far = %g", ratio[i]);
        stab_header(&h, 8, 8, 0, ORIGIN, PERSP_CENTRE, 40.0, 0.0, n, f);
        img = stab_block(&h, 0, 8, 0, 8, n + 0.2 * (f - n), n + 0.7 * (f - n), -0.5, RGB);
        gen(name, img);
        vdi_image_destroy(img);
    }
    for (i = 0; i < 2; i++) {
        vdi_header h;
        vdi_image *img;
        double v[16], p[16], eye[3] = { 0.5, 0.3, 1.0 };
        snprintf(name, sizeof name, "fov = %g deg", fov[i]);
        stab_header(&h, 8, 8, 0, ORIGIN, PERSP_CENTRE, fov[i], 0.0, 0.5, 10.0);
        img = stab_block(&h, 0, 8, 0, 8, 2.0, 6.0, 0.3, RGB);
        gen(name, img);
        stab_camera(eye, PERSP_CENTRE, UPY, 0, fov[i], 0.0, 1.0, 0.1, 20.0, v, p);
        gl_vs_model(name, img, v, p, 8, 8);
        vdi_image_destroy(img);
    }
}

static void case_sizes(void)
{
    const uint32_t n = 65535;
    vdi_segment *l = malloc((size_t)n * sizeof *l);
    vdi_image *img;
    vdi_header h;
    uint32_t k;
    double v[16], p[16], eye[3] = { 0.5, 0.5, 1.0 };
    if (!l)
        die("out of memory");
    for (k = 0; k < n; k++) {
        l[k].front = (float)(1.0 + (double)k / 65535.0);
        l[k].back = (float)(1.0 + (double)(k + 1) / 65535.0);
        l[k].r = (float)(k % 7) / 6.0f;
        l[k].g = 0.5f;
        l[k].b = (float)(k % 3) / 2.0f;
        l[k].a = 0.02f;
    }
    img = stab_one_pixel(l, n, 1.0, 2.0);
    gen("longest list (65535)", img);
    vdi_image_destroy(img);
    free(l);
    stab_header(&h, 8, 8, 0, ORIGIN, PERSP_CENTRE, 40.0, 0.0, 0.5, 10.0);
    img = stab_block(&h, 0, 8, 0, 8, 2.0, 6.0, 0.3, RGB);
    stab_camera(eye, PERSP_CENTRE, UPY, 0, 30.0, 0.0, 1.0, 0.1, 20.0, v, p);
    gl_vs_model("image 1x1 (new view)", img, v, p, 1, 1);
    vdi_image_destroy(img);
}

/* Encoder VDIs (16^3 Shepp-Logan, 16 x 16): gamma 0 and 1e300, the
 * alternating-slab volume, and the scene scaled by 2^-17 and 2^10. */
static void case_encoded(void)
{
    static const double gam[2] = { 0.0, 1e300 }, sp[2] = { 1.0 / 131072.0, 1024.0 };
    vdi_volume *vol = NULL;
    vdi_enc_error err;
    vdi_tf tf;
    vdi_orbit o;
    vdi_header cam;
    vdi_raycast_options ro;
    vdi_raycast_output out;
    double bmin[3], bmax[3], v[16];
    char name[64];
    int i;
    if (vdi_tf_preset("phantom", &tf) != VDI_ENC_OK)
        die("tf");
    for (i = 0; i < 6; i++) {
        if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 16, &vol, &err) != VDI_ENC_OK)
            die(err.message);
        if (i >= 4)
            vol->spacing[0] = vol->spacing[1] = vol->spacing[2] = sp[i - 4];
        if (i == 2 || i == 3) {
            /* z-slabs alternating 0 and 1, one voxel each */
            uint32_t x, y, z;
            for (z = 0; z < 16; z++)
                for (y = 0; y < 16; y++)
                    for (x = 0; x < 16; x++)
                        vol->data[(z * 16 + y) * 16 + x] = (float)(z % 2);
            vdi_volume_update_range(vol);
        }
        vdi_orbit_defaults(&o);
        o.ortho = i == 3;
        vdi_volume_bounds(vol, bmin, bmax);
        memset(&cam, 0, sizeof cam);
        if (vdi_camera_orbit(&o, bmin, bmax, 16, 16, &cam) != VDI_OK)
            die("camera");
        cam.width = cam.height = 16;
        memset(&ro, 0, sizeof ro);
        ro.want_vdi = 1;
        ro.no_image = 1;
        ro.threads = 1;
        ro.seg.gamma = i < 2 ? gam[i] : 0.02;
        if (vdi_raycast(vol, &tf, &cam, &ro, &out, &err) != VDI_ENC_OK)
            die(err.message);
        if (i < 2)
            snprintf(name, sizeof name, "gamma = %g (phantom)", gam[i]);
        else if (i < 4)
            snprintf(name, sizeof name, "%s", i == 2 ? "alternating slabs" : "alternating slabs, ortho");
        else
            snprintf(name, sizeof name, "scene %s units (phantom)", i == 4 ? "1e-4" : "1e4");
        gen(name, out.vdi);
        vdi_camera_rotate(cam.view, cam.up, cam.bounds_min, cam.bounds_max, 40.0, v);
        gl_vs_model(name, out.vdi, v, cam.proj, 16, 16);
        vdi_raycast_output_free(&out);
        vdi_volume_destroy(vol);
    }
}

/* 4096 x 4096: a 64 x 64 patch and a sparse grid, drawn through a crop
 * whose pixel centres are the generating ones: each pixel must be its
 * supersegment's code composited once (kappa = alpha at l = mu). */
static void case_4096(void)
{
    const char *name = "image 4096x4096";
    vdi_header g;
    vdi_image *img = NULL, *codes = NULL;
    uint32_t x, y;
    size_t size;
    unsigned char *bytes;
    void *ctx = NULL;
    render_load_info li;
    render_frame_info fi;
    char err[256];
    double p[16], e = 0.0;
    float *out = malloc(64 * 64 * 4 * sizeof *out);
    if (!out)
        die("4096");
    img = stab_big_image(&g);
    bytes = to_bytes(img, &size, &codes);
    vdi_mat4_ortho(-32.0, 32.0, -32.0, 32.0, 0.5, 4.0, p);
    if (BE->open(&ctx, bytes, size, 64, 64, &li, err, sizeof err) != 0 ||
        BE->frame(ctx, g.view, p, out, &fi, err, sizeof err) != 0) {
        stab_check(name, NAME, 0, err);
    } else {
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++) {
                uint64_t q = (uint64_t)(2016 + y) * 4096 + 2016 + x;
                const vdi_qsegment *s = &codes->qseg[codes->offsets[q]];
                const float *o = out + 4 * (y * 64 + x);
                double a = vdi_alpha_decode(s->a), want[4];
                int c;
                want[0] = a * vdi_colour_decode(s->r);
                want[1] = a * vdi_colour_decode(s->g);
                want[2] = a * vdi_colour_decode(s->b);
                want[3] = a;
                for (c = 0; c < 4; c++)
                    if (!(fabs(o[c] - want[c]) <= e))
                        e = fabs(o[c] - want[c]);
            }
        /* B8 with one fragment: 1/510 (blend) + 1/510 (readback) + 1e-6 */
        char stage[64];
        snprintf(stage, sizeof stage, "%s crop (gen rays)", NAME);
        stab_row(name, stage, e, 2.0 / 510.0 + 1e-6,
                 stab_nonfinite(out, 64 * 64 * 4));
    }
    if (ctx)
        BE->close(ctx);
    free(out);
    free(bytes);
    vdi_image_destroy(codes);
    vdi_image_destroy(img);
}

int main(void)
{
    static const struct {
        const render_backend *be;
        const char *path, *name;   /* VDI_GLES2_PATH (NULL: the default) */
    } passes[3] = {
        { &render_backend_gles2, NULL, "gles2" },
        { &render_backend_osmesa, NULL, "osmesa" },
        { &render_backend_gles2, "boxes", "gles2 boxes" },
    };
    int b, ran = 0;
    printf("| case | stage | error | bound | |\n|---|---|---|---|---|\n");
    for (b = 0; b < 3; b++) {
        BE = passes[b].be;
        NAME = passes[b].name;
        if (passes[b].path)
            setenv("VDI_GLES2_PATH", passes[b].path, 1);
        else
            unsetenv("VDI_GLES2_PATH");
        no_gl = 0;
        case_opacity();
        if (no_gl) {
            printf("| %s: no context here | skipped | | | |\n", NAME);
            continue;
        }
        ran++;
        case_thin_grazing();
        case_geometry();
        case_ranges();
        case_sizes();
        case_4096();
        case_encoded();
    }
    if (!ran) {
        printf("no GL context (Mesa EGL surfaceless or OSMesa needed)\n");
        return 77;
    }
    if (stab_failures()) {
        fprintf(stderr, "%d row(s) failed\n", stab_failures());
        return 1;
    }
    return 0;
}
