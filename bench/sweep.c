/* sweep.c — the sweep of `vdi bench`: a scene (its volume, its
 * transfer function and the timed ground-truth raycast of every angle) and
 * one VDI of it (encode, write, load on the GLES2 runtime and the CPU
 * reference, then draw, time and compare every view of its config). */
#include "bench.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int grow(void **p, size_t *cap, size_t n, size_t elem)
{
    void *q;
    size_t nc;
    if (n < *cap)
        return 1;
    nc = *cap ? *cap * 2 : 64;
    q = realloc(*p, nc * elem);
    if (!q)
        return 0;
    *p = q;
    *cap = nc;
    return 1;
}

static void rgba_to_rgb(const float *rgba, uint32_t w, uint32_t h, vdi_rgb8 *out)
{
    vdi_rgba_to_rgb8(rgba, w, h, NULL, out);
}

/* ---- encoder runs ------------------------------------------------------ */

void bench_scene_free(scene *s)
{
    int i;
    for (i = 0; i < BENCH_MAX_ANGLES; i++)
        vdi_rgb8_free(&s->gt[i]);
    vdi_volume_destroy(s->vol);
    memset(s, 0, sizeof *s);
}

static int orbit_camera(const scene *s, const plan *p, double angle, vdi_header *h)
{
    vdi_orbit o;
    vdi_orbit_defaults(&o);
    o.orbit_deg = angle;
    memset(h, 0, sizeof *h);
    if (vdi_camera_orbit(&o, s->bmin, s->bmax, p->width, p->height, h) != VDI_OK)
        return -1;
    h->width = p->width;
    h->height = p->height;
    return 0;
}

/* The ground truth of every angle: the plain raycast (want_vdi = 0), with
 * its time as the median of repeated runs (reps_for). */
int bench_scene_open(scene *s, const plan *p, const dataset *d)
{
    vdi_enc_error ee;
    vdi_enc_result er;
    int a;
    memset(s, 0, sizeof *s);
    er = vdi_volume_load(d->input, NULL, &s->vol, &ee);
    if (er == VDI_ENC_OK)
        er = vdi_tf_resolve(d->tf, &s->tf, &ee);
    if (er != VDI_ENC_OK) {
        cli_error(-1, CMD, "%s: %s", d->input, ee.message[0] ? ee.message : vdi_enc_result_string(er));
        return -1;
    }
    vdi_volume_bounds(s->vol, s->bmin, s->bmax);
    if (orbit_camera(s, p, 0.0, &s->cam) != 0)
        return cli_error(-1, CMD, "%s: no camera for its bounds", d->name);
    for (a = 0; a < p->nangles; a++) {
        vdi_header h;
        vdi_raycast_options ro;
        double t[BENCH_MAX_REPS], tc[BENCH_MAX_REPS];
        int r, m = BENCH_MAX_REPS;
        if (orbit_camera(s, p, p->angles[a], &h) != 0)
            return -1;
        memset(&ro, 0, sizeof ro);
        for (r = 0; r < m; r++) {
            vdi_raycast_output out;
            double t0 = cli_now_ms(), c0 = bench_proc_ms();
            memset(&out, 0, sizeof out);
            er = vdi_raycast(s->vol, &s->tf, &h, &ro, &out, &ee);
            t[r] = cli_now_ms() - t0;
            tc[r] = bench_proc_ms() - c0;
            if (er != VDI_ENC_OK) {
                vdi_raycast_output_free(&out);
                return cli_error(-1, CMD, "%s: raycast: %s", d->name, ee.message);
            }
            if (r == 0) {
                if (vdi_rgb8_alloc(&s->gt[a], p->width, p->height) != VDI_IMG_OK) {
                    vdi_raycast_output_free(&out);
                    return cli_error(-1, CMD, "out of memory");
                }
                rgba_to_rgb(out.rgba, p->width, p->height, &s->gt[a]);
            }
            vdi_raycast_output_free(&out);
            if (r == 0)
                m = bench_reps_for(t[0]);
        }
        s->gt_ms[a] = cli_median(t, m);
        s->gt_proc[a] = cli_median(tc, m);
    }
    return 0;
}

static void raycast_opts(const config *c, vdi_raycast_options *ro)
{
    memset(ro, 0, sizeof *ro);
    ro->want_vdi = 1;
    ro->seg.gamma = c->gamma;
    ro->seg.max_per_list = c->K;
    ro->budget = c->budget;
}

/* Encodes (median time of the repeated runs; the last output is kept). */
static int encode(const scene *s, const config *c, vdi_raycast_output *out, double *ms,
                  double *proc, int *reps)
{
    vdi_raycast_options ro;
    vdi_enc_error ee;
    double t[BENCH_MAX_REPS], tc[BENCH_MAX_REPS];
    int r, n = 0, m = BENCH_MAX_REPS;
    raycast_opts(c, &ro);
    memset(out, 0, sizeof *out);
    for (r = 0; r < m; r++) {
        double t0, c0;
        vdi_enc_result er;
        vdi_raycast_output_free(out);
        t0 = cli_now_ms();
        c0 = bench_proc_ms();
        er = vdi_raycast(s->vol, &s->tf, &s->cam, &ro, out, &ee);
        tc[n] = bench_proc_ms() - c0;
        t[n++] = cli_now_ms() - t0;
        if (er != VDI_ENC_OK)
            return cli_error(-1, CMD, "encode: %s", ee.message);
        if (r == 0)
            m = bench_reps_for(t[0]);
    }
    *ms = cli_median(t, n);
    *proc = cli_median(tc, n);
    *reps = n;
    return 0;
}

static int write_bytes(const vdi_image *img, const vdi_write_options *wo, unsigned char **buf,
                       size_t *size)
{
    vdi_error e;
    size_t n = 0, w = 0;
    if (vdi_write_size(img, wo, &n, &e) != VDI_OK)
        return cli_error(-1, CMD, "write: %s", e.message);
    *buf = (unsigned char *)malloc(n ? n : 1);
    if (!*buf)
        return cli_error(-1, CMD, "out of memory");
    if (vdi_write_memory(img, wo, *buf, n, &w, &e) != VDI_OK) {
        free(*buf);
        *buf = NULL;
        return cli_error(-1, CMD, "write: %s", e.message);
    }
    *size = w;
    return 0;
}

/* ---- one VDI ----------------------------------------------------------- */

static int angle_index(const plan *p, double a)
{
    int i;
    for (i = 0; i < p->nangles; i++)
        if (p->angles[i] == a)
            return i;
    return -1;
}

/* A view whose list order differs from every orbit view's: the eye at the
 * centre of the box projects to the middle cell of the generating grid,
 * while orbit eyes project to its edges or behind its eye plane. Setting it
 * before each timed frame makes that frame rebuild its order. */
static void prime_view(const scene *s, double view[16])
{
    double c[3], t[3];
    int i;
    for (i = 0; i < 3; i++)
        c[i] = t[i] = 0.5 * (s->bmin[i] + s->bmax[i]);
    t[0] += 1.0;
    if (fabs(s->cam.up[0]) > 0.9) {
        t[0] -= 1.0;
        t[1] += 1.0;
    }
    vdi_mat4_lookat(c, t, s->cam.up, view);
}

/* Encodes, writes and loads one VDI, then draws every view of its config
 * (want_views = 0: only the footprint, for a scene outside the sweep). */
int bench_run_vdi(const plan *p, int set, const config *cfg, scene *s, gl_env *g,
                  results *res, int want_views, int want_footprint, const char *fp_name)
{
    const dataset *d = &p->sets[set];
    vdi_raycast_output enc;
    vdi_row vr;
    unsigned char *bytes = NULL;
    size_t size = 0;
    vdi_image *qimg = NULL;
    vdi_cpu_renderer *cq = NULL, *cf = NULL;
    vdi_gles2 *r = NULL;
    vdi_gles2_options go;
    vdi_gles2_stats st;
    vdi_cpu_options co;
    vdi_error e;
    vdi_rgb8 img = { 0, 0, NULL };
    float *rgba = NULL;
    double t[BENCH_MAX_REPS], t2[BENCH_MAX_REPS], t0;
    const double *ang = cfg->all_angles ? p->angles : p->subset;
    int nang = cfg->all_angles ? p->nangles : p->nsubset, a, k, n, m, rc = -1;
    uint64_t px;

    memset(&vr, 0, sizeof vr);
    memset(&st, 0, sizeof st);
    vr.set = set;
    vr.cfg = *cfg;
    if (encode(s, cfg, &enc, &vr.enc_ms, &vr.enc_proc, &vr.enc_reps) != 0)
        goto done;
    vr.gamma_used = enc.gamma;
    vr.ss = enc.vdi->count;
    vr.nonempty = enc.nonempty_lists;
    vr.ray_ms = s->gt_ms[0];
    vr.ray_proc = s->gt_proc[0];
    for (px = 0; px < (uint64_t)p->width * p->height; px++) {
        uint64_t len = enc.vdi->offsets[px + 1] - enc.vdi->offsets[px];
        if (len > vr.max_list)
            vr.max_list = len;
    }
    t0 = cli_now_ms();
    if (write_bytes(enc.vdi, NULL, &bytes, &size) != 0)
        goto done;
    vr.write_ms = cli_now_ms() - t0;
    vr.bytes = size;

    /* GLES2 load: file bytes -> GPU buffers (create_from_memory). The first
     * renderer of the process also pays for once-per-process costs (the
     * driver's shader compiler starting up): one untimed load first. */
    memset(&go, 0, sizeof go);
    go.get_proc_address = egl_surfaceless_proc;
    if (!res->gl_warm) {
        if (vdi_gles2_create_from_memory(bytes, size, NULL, &go, &r, &e) != VDI_GLES2_OK) {
            cli_error(-1, CMD, "%s: gles2 load failed", d->name);
            goto done;
        }
        vdi_gles2_destroy(r);
        r = NULL;
        res->gl_warm = 1;
    }
    for (k = 0, n = 0, m = BENCH_MAX_REPS; k < m; k++) {
        vdi_gles2_result gr;
        if (r)
            vdi_gles2_destroy(r);
        r = NULL;
        t0 = cli_now_ms();
        gr = vdi_gles2_create_from_memory(bytes, size, NULL, &go, &r, &e);
        t[n] = cli_now_ms() - t0;
        if (gr != VDI_GLES2_OK) {
            cli_error(-1, CMD, "%s: gles2 load: %s", d->name, vdi_gles2_result_string(gr));
            goto done;
        }
        vdi_gles2_get_stats(r, &st);
        t2[n++] = st.load_ms;
        if (k == 0)
            m = bench_reps_for(t[0]);
    }
    vr.load_gl_ms = cli_median(t, n);
    vr.load_gl_lib_ms = cli_median(t2, n);
    vr.load_reps = n;
    vr.gpu_bytes = st.gpu_bytes;
    vr.gpu_per_ss = st.gpu_bytes_per_supersegment;

    /* CPU load: file bytes -> codes -> renderer. */
    memset(&co, 0, sizeof co);
    co.use_quantized = 1;
    for (k = 0, n = 0, m = BENCH_MAX_REPS; k < m; k++) {
        if (cq)
            vdi_cpu_destroy(cq);
        vdi_image_destroy(qimg);
        cq = NULL;
        qimg = NULL;
        t0 = cli_now_ms();
        if (vdi_read_memory(bytes, size, NULL, &qimg, &e) != VDI_OK ||
            vdi_cpu_create(qimg, &co, &cq) != VDI_CPU_OK) {
            cli_error(-1, CMD, "%s: cpu load failed", d->name);
            goto done;
        }
        t[n++] = cli_now_ms() - t0;
        if (k == 0)
            m = bench_reps_for(t[0]);
    }
    vr.load_cpu_ms = cli_median(t, n);
    co.use_quantized = 0;
    if (vdi_cpu_create(enc.vdi, &co, &cf) != VDI_CPU_OK) {
        cli_error(-1, CMD, "%s: cpu (float) create failed", d->name);
        goto done;
    }
    if (vdi_rgb8_alloc(&img, p->width, p->height) != VDI_IMG_OK ||
        !(rgba = (float *)malloc((size_t)p->width * p->height * 4 * sizeof *rgba))) {
        cli_error(-1, CMD, "out of memory");
        goto done;
    }
    /* One untimed warm-up frame: the first draw of a renderer compiles
     * llvmpipe's shader variants. */
    if (vdi_gles2_set_view(r, s->cam.view, s->cam.proj, 0, 0, p->width, p->height) !=
            VDI_GLES2_OK || bench_gl_draw(g, r) != 0) {
        cli_error(-1, CMD, "%s: gles2 warm-up draw failed", d->name);
        goto done;
    }
    /* GPU bytes after a draw, so that the accumulation target exists. */
    vdi_gles2_get_stats(r, &st);
    vr.gpu_bytes = st.gpu_bytes;
    if (want_footprint) {
        footprint f;
        if (!grow((void **)&res->f, &res->capf, res->nf, sizeof *res->f))
            goto done;
        if (bench_measure_footprint(fp_name, bytes, size, &st, bench_tile_cost(p), &f) != 0)
            goto done;
        res->f[res->nf++] = f;
    }
    if (!want_views)
        goto keep;
    for (a = 0; a < nang; a++) {
        view_row w;
        double view[16], prime[16], to[BENCH_MAX_REPS], td[BENCH_MAX_REPS], tf_[BENCH_MAX_REPS];
        double tc[BENCH_MAX_REPS];
        int ai = angle_index(p, ang[a]);
        vdi_cpu_stats cs;
        memset(&w, 0, sizeof w);
        w.vdi = (int)res->nv;
        w.angle = ang[a];
        w.gt_ms = s->gt_ms[ai];
        w.gt_proc = s->gt_proc[ai];
        vdi_camera_rotate(s->cam.view, s->cam.up, s->bmin, s->bmax, ang[a], view);
        prime_view(s, prime);
        /* GLES2: each timed frame starts from another view, so that the
         * frame pays for its list order (a moving camera's frame). */
        for (k = 0, n = 0, m = BENCH_MAX_REPS; k < m; k++) {
            double t1, t2_, c0;
            if (vdi_gles2_set_view(r, prime, s->cam.proj, 0, 0, p->width, p->height) !=
                VDI_GLES2_OK)
                goto gl_fail;
            t0 = cli_now_ms();
            c0 = bench_proc_ms();
            if (vdi_gles2_set_view(r, view, s->cam.proj, 0, 0, p->width, p->height) !=
                VDI_GLES2_OK)
                goto gl_fail;
            t1 = cli_now_ms();
            if (bench_gl_draw(g, r) != 0)
                goto gl_fail;
            t2_ = cli_now_ms();
            tc[n] = bench_proc_ms() - c0;
            vdi_gles2_get_stats(r, &st);
            w.reordered += st.reordered;
            to[n] = t1 - t0;
            td[n] = t2_ - t1;
            tf_[n++] = t2_ - t0;
            if (k == 0)
                m = bench_reps_for(tf_[0]);
        }
        w.order_ms = cli_median(to, n);
        w.draw_ms = cli_median(td, n);
        w.frame_ms = cli_median(tf_, n);
        w.frame_proc = cli_median(tc, n);
        vr.draw_calls = st.draw_calls;
        vr.index_bits = st.index_bits;
        vr.half_float = st.half_float_target;
        w.gl_reps = n;
        bench_gl_read(g, &img);
        vdi_metrics_compute(&img, &s->gt[ai], &w.gl);
        /* CPU reference on the codes (timed) and on the float form. */
        for (k = 0, n = 0, m = BENCH_MAX_REPS; k < m; k++) {
            double c0;
            t0 = cli_now_ms();
            c0 = bench_proc_ms();
            if (vdi_cpu_set_view(cq, view, s->cam.proj, p->width, p->height) != VDI_CPU_OK ||
                vdi_cpu_render(cq, rgba, &cs) != VDI_CPU_OK) {
                cli_error(-1, CMD, "%s: cpu render failed", d->name);
                goto done;
            }
            tc[n] = bench_proc_ms() - c0;
            td[n++] = cli_now_ms() - t0;
            if (k == 0)
                m = bench_reps_for(td[0]);
        }
        w.cpu_ms = cli_median(td, n);
        w.cpu_proc = cli_median(tc, n);
        w.cpu_reps = n;
        rgba_to_rgb(rgba, p->width, p->height, &img);
        vdi_metrics_compute(&img, &s->gt[ai], &w.cpu);
        if (vdi_cpu_set_view(cf, view, s->cam.proj, p->width, p->height) != VDI_CPU_OK ||
            vdi_cpu_render(cf, rgba, &cs) != VDI_CPU_OK) {
            cli_error(-1, CMD, "%s: cpu (float) render failed", d->name);
            goto done;
        }
        rgba_to_rgb(rgba, p->width, p->height, &img);
        vdi_metrics_compute(&img, &s->gt[ai], &w.flt);
        if (!grow((void **)&res->w, &res->capw, res->nw, sizeof *res->w))
            goto done;
        res->w[res->nw++] = w;
        if (cli_stderr_is_tty())
            fprintf(stderr, "\rvdi bench: %s %s angle %g    ", d->name, kind_names[cfg->kind],
                    ang[a]);
        continue;
    gl_fail:
        cli_error(-1, CMD, "%s: gles2 frame failed", d->name);
        goto done;
    }
keep:
    if (want_views) {
        if (!grow((void **)&res->v, &res->capv, res->nv, sizeof *res->v))
            goto done;
        res->v[res->nv++] = vr;
    }
    rc = 0;
done:
    if (r)
        vdi_gles2_destroy(r);
    if (cq)
        vdi_cpu_destroy(cq);
    if (cf)
        vdi_cpu_destroy(cf);
    vdi_image_destroy(qimg);
    vdi_rgb8_free(&img);
    free(rgba);
    free(bytes);
    vdi_raycast_output_free(&enc);
    return rc;
}
