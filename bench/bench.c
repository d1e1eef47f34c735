/* bench.c — `vdi bench [--quick] [--out DIR] [--data DIR]`: error
 * against run time (issue 7). It drives the libraries in-process through
 * their public headers: the encoder makes each VDI and the ground-truth
 * raycast of every view, the format library writes and reads the file, the
 * GLES2 runtime draws on an EGL surfaceless context (llvmpipe here), and the
 * CPU reference draws the codes and the float form. Every image is compared
 * with the raycast of the same view (image/vdi_image.h metrics, the ones of
 * `vdi diff`).
 *
 * Design of the sweep (stated again in summary.md, which this writes):
 *   - gamma sweep (K unlimited) x every orbit angle;
 *   - K in {4, 8, 16, 32} (cap: merge, the encoder's default) and budget
 *     mode (global gamma, the default) at one gamma, over a subset of angles;
 *   - quantized against float: the CPU reference draws both forms of every
 *     VDI (the GLES2 runtime only ever sees the 8/16-bit codes).
 * Timings are medians of 3 to 7 runs (more when a run is short and so
 * noisier; one when a single run already takes longer than BENCH_SLOW_MS:
 * the CSV files say how many). The
 * raycast baseline is the encoder's raycaster with everything on (all
 * cores, empty-space skipping, early ray termination) and no VDI output.
 * Orbit angles rotate the generating camera about its up axis
 * (vdi_camera_rotate, as `vdi render --orbit`); the ground truth is the
 * raycast of the orbit camera with orbit_deg set (as `vdi raycast --orbit`).
 *
 * Outputs under DIR: points.csv (one row per VDI and view), configs.csv (one
 * per VDI), footprint.csv, *.dat (plot data), plots.gp and the PNG plots
 * (when gnuplot is on the PATH), summary.md. */
#include "cli.h"
#include "vdi_cpu.h"
#include "vdi_encoder.h"
#include "vdi_gles2.h"
#include "vdi_image.h"

#include "egl_surfaceless.h"
#include <GLES2/gl2.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define BENCH_REPS 3        /* runs per timing, at least (see reps_for) */
#define BENCH_MAX_REPS 7
#define BENCH_SLOW_MS 2500.0
#define BENCH_MAX_ANGLES 8

static const char *const CMD = "bench";

/* ---- what is measured -------------------------------------------------- */

typedef enum cfg_kind { KIND_GAMMA = 0, KIND_CAP, KIND_BUDGET } cfg_kind;
static const char *const kind_names[] = { "gamma", "K", "budget" };

typedef struct config {
    cfg_kind kind;
    double gamma;        /* the gamma asked for (budget: ignored) */
    uint32_t K;          /* 0: unlimited */
    double budget;       /* 0: off */
    int all_angles;      /* 1: every angle, 0: the subset */
} config;

typedef struct dataset {
    const char *name;
    const char *input;   /* as vdi_volume_load spells it */
    const char *tf;
    int is_file;         /* skipped with a line when absent */
} dataset;

typedef struct plan {
    int quick;
    uint32_t width, height;
    const dataset *sets;
    int nsets;
    const config *cfgs;
    int ncfgs;
    const double *angles;
    int nangles;
    const double *subset;
    int nsubset;
    double ref_gamma;    /* the footprint scene and the error-vs-angle curve */
} plan;

/* One VDI (dataset x config). */
typedef struct vdi_row {
    int set;             /* index into plan.sets */
    config cfg;
    double gamma_used;
    uint64_t ss, nonempty, max_list;
    uint64_t bytes;
    double enc_ms, ray_ms, write_ms;
    double enc_proc, ray_proc;   /* process CPU time of the same runs */
    double load_gl_ms, load_gl_lib_ms, load_cpu_ms;
    int enc_reps, load_reps;
    uint64_t gpu_bytes;
    double gpu_per_ss;
    uint32_t draw_calls;         /* of the last frame */
    int index_bits, half_float;  /* the paths the runtime chose */
} vdi_row;

/* One view of one VDI. */
typedef struct view_row {
    int vdi;             /* index into the vdi_row array */
    double angle;
    double order_ms, draw_ms, frame_ms;
    int gl_reps, reordered;
    double cpu_ms;
    int cpu_reps;
    double gt_ms;
    double frame_proc, cpu_proc, gt_proc;  /* process CPU time */
    vdi_metrics gl, cpu, flt;
} view_row;

typedef struct footprint {
    char scene[64];
    uint64_t ss, nonempty, pixels, max_list;
    uint32_t layout;
    uint64_t file_bytes, tiles_total, tiles_present;
    uint64_t tile_packed, tile_unpacked, head_bytes, meta_bytes, tidx_bytes;
    uint64_t stored_bytes;      /* level STORE: no compression */
    uint64_t no_meta_bytes;
    int64_t grey_saved;         /* -1: does not apply (colours differ) */
    int64_t contig_saved;       /* -1: does not apply (gaps or steps) */
    uint64_t empty_tile_cost;   /* per absent tile, measured */
    uint64_t dense_bytes;       /* fixed max_list slots per pixel, 8 B each */
    uint64_t float_bytes;       /* the in-memory float form */
    uint64_t gpu_bytes, gpu_geom_bytes;
    uint32_t vertex_bytes;
    int index_bits, half_float;
} footprint;

typedef struct results {
    vdi_row *v;
    size_t nv, capv;
    view_row *w;
    size_t nw, capw;
    footprint *f;
    size_t nf, capf;
    char skipped[4][1200];
    int nskipped;
    int gl_warm;   /* a first, untimed GLES2 load was made */
    const double *subset;   /* the angles every config has (aggregate) */
    int nsubset;
} results;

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

/* ---- the GL context ---------------------------------------------------- */

typedef struct gl_env {
    egl_surfaceless egl;
    GLuint fbo, tex;
    uint32_t width, height;
    unsigned char *px;
    char renderer[160], version[160];
} gl_env;

static void gl_down(gl_env *g)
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
static int gl_up(gl_env *g, uint32_t width, uint32_t height)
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
        gl_down(g);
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
        gl_down(g);
        return cli_error(-1, CMD, "the RGBA8 framebuffer object is incomplete");
    }
    return 0;
}

/* One frame of the current view: clear, draw, glFinish (so the time is the
 * rasteriser's, not only the submission). */
static int gl_draw(gl_env *g, vdi_gles2 *r)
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
static void gl_read(gl_env *g, vdi_rgb8 *out)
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

/* ---- small helpers ----------------------------------------------------- */

static int mkdir_p(const char *path)
{
    char buf[1024];
    size_t i, n = strlen(path);
    if (n == 0 || n >= sizeof buf)
        return -1;
    memcpy(buf, path, n + 1);
    for (i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == '\0') {
            char c = buf[i];
            buf[i] = '\0';
            if (mkdir(buf, 0755) != 0 && errno != EEXIST)
                return -1;
            buf[i] = c;
        }
    }
    return 0;
}

static FILE *open_out(const char *dir, const char *name)
{
    char path[1200];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "w");
    if (!f)
        cli_error(-1, CMD, "%s: %s", path, strerror(errno));
    return f;
}

/* CPU time of the whole process (every thread: the raycaster's, the CPU
 * reference's and llvmpipe's), in ms: the work done, which other load on a
 * shared machine disturbs far less than the wall clock. */
static double proc_ms(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static int file_readable(const char *path)
{
    return access(path, R_OK) == 0;
}

/* A finite number for CSV and markdown (PSNR is capped at 100 by the
 * metrics; nothing here should be NaN, but a file must never say so). */
static double fin(double v)
{
    return isfinite(v) ? v : -1.0;
}

static void rgba_to_rgb(const float *rgba, uint32_t w, uint32_t h, vdi_rgb8 *out)
{
    vdi_rgba_to_rgb8(rgba, w, h, NULL, out);
}

/* How many runs a timing gets after a first one of `first_ms`: more when
 * runs are short (cheap, and the shared machine makes them noisy), one when
 * a run is already slow. */
static int reps_for(double first_ms)
{
    if (first_ms > BENCH_SLOW_MS)
        return 1;
    if (first_ms > 300.0)
        return BENCH_REPS;
    return first_ms > 50.0 ? 5 : BENCH_MAX_REPS;
}

/* ---- encoder runs ------------------------------------------------------ */

typedef struct scene {
    vdi_volume *vol;
    vdi_tf tf;
    double bmin[3], bmax[3];
    vdi_header cam;              /* the generating camera */
    vdi_rgb8 gt[BENCH_MAX_ANGLES];
    double gt_ms[BENCH_MAX_ANGLES];
    double gt_proc[BENCH_MAX_ANGLES];  /* process CPU time of the same runs */
} scene;

static void scene_free(scene *s)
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
static int scene_open(scene *s, const plan *p, const dataset *d)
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
            double t0 = cli_now_ms(), c0 = proc_ms();
            memset(&out, 0, sizeof out);
            er = vdi_raycast(s->vol, &s->tf, &h, &ro, &out, &ee);
            t[r] = cli_now_ms() - t0;
            tc[r] = proc_ms() - c0;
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
                m = reps_for(t[0]);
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
        c0 = proc_ms();
        er = vdi_raycast(s->vol, &s->tf, &s->cam, &ro, out, &ee);
        tc[n] = proc_ms() - c0;
        t[n++] = cli_now_ms() - t0;
        if (er != VDI_ENC_OK)
            return cli_error(-1, CMD, "encode: %s", ee.message);
        if (r == 0)
            m = reps_for(t[0]);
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

static uint64_t size_of(const vdi_image *img, const vdi_write_options *wo)
{
    vdi_error e;
    size_t n = 0;
    return vdi_write_size(img, wo, &n, &e) == VDI_OK ? (uint64_t)n : 0;
}

/* ---- the footprint ----------------------------------------------------- */

/* What one present tile costs in a file, measured with the format library:
 * an image of two tiles with one supersegment each against the same image
 * with one of them empty (so absent). The codes of a lone supersegment add
 * a few bytes, so this is a slight over-estimate of an empty tile's cost. */
static uint64_t tile_cost(const plan *p)
{
    static const double bmin[3] = { -1, -1, -1 }, bmax[3] = { 1, 1, 1 };
    vdi_orbit o;
    vdi_header h;
    vdi_image *a = NULL, *b = NULL;
    vdi_write_options wo;
    uint64_t sa, sb, p1, cost = 0;
    uint32_t tw = VDI_DEFAULT_TILE;
    (void)p;
    vdi_orbit_defaults(&o);
    memset(&h, 0, sizeof h);
    if (vdi_camera_orbit(&o, bmin, bmax, 2 * tw, tw, &h) != VDI_OK)
        return 0;
    h.width = 2 * tw;
    h.height = tw;
    memset(&wo, 0, sizeof wo);
    wo.no_meta = 1;
    p1 = tw; /* pixel (tw, 0): the first of tile 1 */
    if (vdi_image_create(&h, NULL, &a) == VDI_OK && vdi_image_create(&h, NULL, &b) == VDI_OK &&
        vdi_image_alloc(a, 1, 1, 0) == VDI_OK && vdi_image_alloc(b, 2, 1, 0) == VDI_OK) {
        uint64_t i, n = (uint64_t)h.width * h.height;
        vdi_segment sg;
        double d0 = h.depth_near + 0.4 * (h.depth_far - h.depth_near);
        sg.front = (float)d0;
        sg.back = (float)(d0 + 0.1 * (h.depth_far - h.depth_near));
        sg.r = 0.5f;
        sg.g = 0.25f;
        sg.b = 0.75f;
        sg.a = 0.5f;
        for (i = 0; i <= n; i++) {
            a->offsets[i] = i >= 1 ? 1 : 0;
            b->offsets[i] = (i >= 1 ? 1 : 0) + (i > p1 ? 1 : 0);
        }
        a->seg[0] = sg;
        b->seg[0] = sg;
        b->seg[1] = sg;
        sa = size_of(a, &wo);
        sb = size_of(b, &wo);
        if (sa && sb > sa)
            cost = sb - sa;
    }
    vdi_image_destroy(a);
    vdi_image_destroy(b);
    return cost;
}

/* The file's savings, each measured by writing the same codes without it
 * (spec §5.4 layouts, §8 compression, metadata) and the runtime's bytes. */
static int measure_footprint(const char *scene_name, const unsigned char *bytes, size_t size,
                             const vdi_gles2_stats *st, uint64_t per_tile, footprint *f)
{
    vdi_reader *rd = NULL;
    vdi_image *img = NULL, *alt = NULL;
    vdi_error e;
    vdi_write_options wo;
    const vdi_header *h;
    size_t i;
    uint64_t tx, ty, s0, p;
    memset(f, 0, sizeof *f);
    snprintf(f->scene, sizeof f->scene, "%s", scene_name);
    if (vdi_reader_open(bytes, size, NULL, &rd, &e) != VDI_OK)
        return cli_error(-1, CMD, "%s: reader: %s", scene_name, e.message);
    h = vdi_reader_header(rd);
    f->layout = h->layout;
    f->pixels = (uint64_t)h->width * h->height;
    tx = (h->width + h->tile_width - 1) / h->tile_width;
    ty = (h->height + h->tile_height - 1) / h->tile_height;
    f->tiles_total = tx * ty;
    f->tiles_present = vdi_reader_tile_count(rd);
    f->ss = vdi_reader_supersegments(rd);
    f->max_list = vdi_reader_max_per_list(rd);
    f->file_bytes = size;
    for (i = 0; i < vdi_reader_chunk_count(rd); i++) {
        const vdi_chunk_info *c = vdi_reader_chunk(rd, i);
        if (strcmp(c->type, "TILE") == 0) {
            f->tile_packed += c->packed;
            f->tile_unpacked += c->unpacked;
        } else if (strcmp(c->type, "HEAD") == 0) {
            f->head_bytes += c->packed;
        } else if (strcmp(c->type, "meta") == 0) {
            f->meta_bytes += c->packed;
        } else if (strcmp(c->type, "TIDX") == 0) {
            f->tidx_bytes += c->packed;
        }
    }
    vdi_reader_close(rd);
    if (vdi_read_memory(bytes, size, NULL, &img, &e) != VDI_OK)
        return cli_error(-1, CMD, "%s: read: %s", scene_name, e.message);
    for (p = 0; p < f->pixels; p++)
        if (img->offsets[p + 1] > img->offsets[p])
            f->nonempty++;
    memset(&wo, 0, sizeof wo);
    s0 = size_of(img, &wo);
    wo.level = VDI_LEVEL_STORE;
    f->stored_bytes = size_of(img, &wo);
    wo.level = 0;
    wo.no_meta = 1;
    f->no_meta_bytes = size_of(img, &wo);
    wo.no_meta = 0;
    f->grey_saved = -1;
    f->contig_saved = -1;
    /* Each layout's saving: the same codes with one supersegment changed so
     * that the layout no longer holds (one code off by one). */
    if (img->count > 0 && (f->layout & VDI_LAYOUT_GREY) && vdi_image_clone(img, &alt) == VDI_OK) {
        alt->qseg[0].r = (uint8_t)(alt->qseg[0].r ^ 1u);
        f->grey_saved = (int64_t)size_of(alt, &wo) - (int64_t)s0;
        vdi_image_destroy(alt);
        alt = NULL;
    }
    if (img->count > 0 && (f->layout & VDI_LAYOUT_CONTIGUOUS) &&
        vdi_image_clone(img, &alt) == VDI_OK) {
        uint64_t k;
        for (k = 0; k < alt->count; k++)
            if (alt->qseg[k].back > alt->qseg[k].front) {
                alt->qseg[k].back--;
                break;
            }
        f->contig_saved = (int64_t)size_of(alt, &wo) - (int64_t)s0;
        vdi_image_destroy(alt);
    }
    vdi_image_destroy(img);
    f->empty_tile_cost = per_tile;
    f->dense_bytes = f->pixels * f->max_list * 8u;
    f->float_bytes = f->ss * sizeof(vdi_segment) + (f->pixels + 1) * 8u;
    f->gpu_bytes = st->gpu_bytes;
    f->gpu_geom_bytes = (uint64_t)(st->gpu_bytes_per_supersegment * (double)st->supersegments + 0.5);
    f->vertex_bytes = st->vertex_bytes;
    f->index_bits = st->index_bits;
    f->half_float = st->half_float_target;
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
static int run_vdi(const plan *p, int set, const config *cfg, scene *s, gl_env *g,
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
            m = reps_for(t[0]);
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
            m = reps_for(t[0]);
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
            VDI_GLES2_OK || gl_draw(g, r) != 0) {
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
        if (measure_footprint(fp_name, bytes, size, &st, tile_cost(p), &f) != 0)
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
            c0 = proc_ms();
            if (vdi_gles2_set_view(r, view, s->cam.proj, 0, 0, p->width, p->height) !=
                VDI_GLES2_OK)
                goto gl_fail;
            t1 = cli_now_ms();
            if (gl_draw(g, r) != 0)
                goto gl_fail;
            t2_ = cli_now_ms();
            tc[n] = proc_ms() - c0;
            vdi_gles2_get_stats(r, &st);
            w.reordered += st.reordered;
            to[n] = t1 - t0;
            td[n] = t2_ - t1;
            tf_[n++] = t2_ - t0;
            if (k == 0)
                m = reps_for(tf_[0]);
        }
        w.order_ms = cli_median(to, n);
        w.draw_ms = cli_median(td, n);
        w.frame_ms = cli_median(tf_, n);
        w.frame_proc = cli_median(tc, n);
        vr.draw_calls = st.draw_calls;
        vr.index_bits = st.index_bits;
        vr.half_float = st.half_float_target;
        w.gl_reps = n;
        gl_read(g, &img);
        vdi_metrics_compute(&img, &s->gt[ai], &w.gl);
        /* CPU reference on the codes (timed) and on the float form. */
        for (k = 0, n = 0, m = BENCH_MAX_REPS; k < m; k++) {
            double c0;
            t0 = cli_now_ms();
            c0 = proc_ms();
            if (vdi_cpu_set_view(cq, view, s->cam.proj, p->width, p->height) != VDI_CPU_OK ||
                vdi_cpu_render(cq, rgba, &cs) != VDI_CPU_OK) {
                cli_error(-1, CMD, "%s: cpu render failed", d->name);
                goto done;
            }
            tc[n] = proc_ms() - c0;
            td[n++] = cli_now_ms() - t0;
            if (k == 0)
                m = reps_for(td[0]);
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

/* ---- labels and aggregates --------------------------------------------- */

static void cfg_label(const config *c, char *buf, size_t n)
{
    switch (c->kind) {
    case KIND_CAP:
        snprintf(buf, n, "K=%u, gamma %g", (unsigned)c->K, c->gamma);
        break;
    case KIND_BUDGET:
        snprintf(buf, n, "budget %g", c->budget);
        break;
    default:
        snprintf(buf, n, "gamma %g", c->gamma);
        break;
    }
}

/* The view rows of one VDI: [first, first + count). */
static size_t views_of(const results *res, size_t vi, size_t *first)
{
    size_t i, n = 0;
    *first = 0;
    for (i = 0; i < res->nw; i++)
        if (res->w[i].vdi == (int)vi) {
            if (n == 0)
                *first = i;
            n++;
        }
    return n;
}

typedef struct agg {
    double frame_ms, order_ms, cpu_ms, gt_ms, speed_gl, speed_cpu, speed_gl_proc;
    double psnr_gl, ssim_gl, rmse_gl, psnr_cpu, psnr_flt, rmse_cpu, rmse_flt;
    int n;
} agg;

/* Over the views of one VDI at the angles every config has (the subset:
 * so that the gamma sweep, K and budget compare alike): medians of the
 * times, means of the errors. */
static void aggregate(const results *res, size_t vi, agg *g)
{
    double fr[BENCH_MAX_ANGLES], or_[BENCH_MAX_ANGLES], cp[BENCH_MAX_ANGLES];
    double gt[BENCH_MAX_ANGLES], sg[BENCH_MAX_ANGLES], sc[BENCH_MAX_ANGLES];
    double sp[BENCH_MAX_ANGLES];
    size_t first, m = views_of(res, vi, &first), i;
    int n = 0, j;
    memset(g, 0, sizeof *g);
    for (i = 0; i < m && n < BENCH_MAX_ANGLES; i++) {
        const view_row *w = &res->w[first + i];
        int in = 0;
        for (j = 0; j < res->nsubset; j++)
            in |= w->angle == res->subset[j];
        if (!in)
            continue;
        fr[n] = w->frame_ms;
        or_[n] = w->order_ms;
        cp[n] = w->cpu_ms;
        gt[n] = w->gt_ms;
        sg[n] = w->frame_ms > 0 ? w->gt_ms / w->frame_ms : 0;
        sc[n] = w->cpu_ms > 0 ? w->gt_ms / w->cpu_ms : 0;
        sp[n] = w->frame_proc > 0 ? w->gt_proc / w->frame_proc : 0;
        g->psnr_gl += w->gl.psnr;
        g->ssim_gl += w->gl.ssim;
        g->rmse_gl += w->gl.rmse;
        g->psnr_cpu += w->cpu.psnr;
        g->rmse_cpu += w->cpu.rmse;
        g->psnr_flt += w->flt.psnr;
        g->rmse_flt += w->flt.rmse;
        n++;
    }
    g->n = n;
    if (n == 0)
        return;
    g->psnr_gl /= n;
    g->ssim_gl /= n;
    g->rmse_gl /= n;
    g->psnr_cpu /= n;
    g->rmse_cpu /= n;
    g->psnr_flt /= n;
    g->rmse_flt /= n;
    g->frame_ms = cli_median(fr, n);
    g->order_ms = cli_median(or_, n);
    g->cpu_ms = cli_median(cp, n);
    g->gt_ms = cli_median(gt, n);
    g->speed_gl = cli_median(sg, n);
    g->speed_cpu = cli_median(sc, n);
    g->speed_gl_proc = cli_median(sp, n);
}

static const view_row *view_at(const results *res, size_t vi, double angle)
{
    size_t i;
    for (i = 0; i < res->nw; i++)
        if (res->w[i].vdi == (int)vi && res->w[i].angle == angle)
            return &res->w[i];
    return NULL;
}

/* ---- CSV --------------------------------------------------------------- */

static int write_csvs(const plan *p, const results *res, const char *dir)
{
    FILE *f;
    size_t i;
    if (!(f = open_out(dir, "configs.csv")))
        return -1;
    fprintf(f, "dataset,kind,gamma_set,K,budget,gamma_used,supersegments,nonempty_lists,"
               "per_list,max_per_list,bytes,bytes_per_ss,encode_ms,raycast_ms,overhead,"
               "encode_reps,write_ms,gles2_load_ms,gles2_load_lib_ms,cpu_load_ms,load_reps,"
               "gpu_bytes,gpu_bytes_per_ss,encode_proc_ms,raycast_proc_ms,overhead_proc,"
               "draw_calls,index_bits,half_float_target\n");
    for (i = 0; i < res->nv; i++) {
        const vdi_row *v = &res->v[i];
        fprintf(f, "%s,%s,%g,%u,%g,%.6g,%llu,%llu,%.3f,%llu,%llu,%.3f,%.2f,%.2f,%.3f,%d,%.2f,"
                   "%.2f,%.2f,%.2f,%d,%llu,%.2f,%.2f,%.2f,%.3f,%u,%d,%d\n",
                p->sets[v->set].name, kind_names[v->cfg.kind], v->cfg.gamma, (unsigned)v->cfg.K,
                v->cfg.budget, v->gamma_used, (unsigned long long)v->ss,
                (unsigned long long)v->nonempty,
                v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
                (unsigned long long)v->max_list, (unsigned long long)v->bytes,
                v->ss ? (double)v->bytes / (double)v->ss : 0.0, v->enc_ms, v->ray_ms,
                v->ray_ms > 0 ? v->enc_ms / v->ray_ms : 0.0, v->enc_reps, v->write_ms,
                v->load_gl_ms, v->load_gl_lib_ms, v->load_cpu_ms, v->load_reps,
                (unsigned long long)v->gpu_bytes, v->gpu_per_ss, v->enc_proc, v->ray_proc,
                v->ray_proc > 0 ? v->enc_proc / v->ray_proc : 0.0, (unsigned)v->draw_calls,
                v->index_bits, v->half_float);
    }
    fclose(f);

    if (!(f = open_out(dir, "points.csv")))
        return -1;
    fprintf(f, "dataset,kind,gamma_set,K,budget,gamma_used,angle,supersegments,per_list,bytes,"
               "order_ms,gles2_draw_ms,gles2_frame_ms,gles2_reps,reordered,cpu_ms,cpu_reps,"
               "raycast_ms,speedup_gles2,speedup_cpu,gles2_rmse,gles2_psnr,gles2_ssim,"
               "cpuq_rmse,cpuq_psnr,cpuq_ssim,cpuf_rmse,cpuf_psnr,cpuf_ssim,gles2_frame_proc_ms,"
               "cpu_proc_ms,raycast_proc_ms,speedup_gles2_proc,speedup_cpu_proc\n");
    for (i = 0; i < res->nw; i++) {
        const view_row *w = &res->w[i];
        const vdi_row *v = &res->v[w->vdi];
        fprintf(f, "%s,%s,%g,%u,%g,%.6g,%g,%llu,%.3f,%llu,%.3f,%.3f,%.3f,%d,%d,%.3f,%d,%.3f,"
                   "%.4f,%.4f,%.4f,%.3f,%.5f,%.4f,%.3f,%.5f,%.4f,%.3f,%.5f,%.3f,%.3f,%.3f,%.4f,%.4f\n",
                p->sets[v->set].name, kind_names[v->cfg.kind], v->cfg.gamma, (unsigned)v->cfg.K,
                v->cfg.budget, v->gamma_used, w->angle, (unsigned long long)v->ss,
                v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
                (unsigned long long)v->bytes, w->order_ms, w->draw_ms, w->frame_ms, w->gl_reps,
                w->reordered > 0, w->cpu_ms, w->cpu_reps, w->gt_ms,
                w->frame_ms > 0 ? w->gt_ms / w->frame_ms : 0.0,
                w->cpu_ms > 0 ? w->gt_ms / w->cpu_ms : 0.0, fin(w->gl.rmse), fin(w->gl.psnr),
                fin(w->gl.ssim), fin(w->cpu.rmse), fin(w->cpu.psnr), fin(w->cpu.ssim),
                fin(w->flt.rmse), fin(w->flt.psnr), fin(w->flt.ssim), w->frame_proc, w->cpu_proc,
                w->gt_proc, w->frame_proc > 0 ? w->gt_proc / w->frame_proc : 0.0,
                w->cpu_proc > 0 ? w->gt_proc / w->cpu_proc : 0.0);
    }
    fclose(f);

    if (!(f = open_out(dir, "footprint.csv")))
        return -1;
    fprintf(f, "scene,supersegments,nonempty_lists,pixels,layout,file_bytes,head_bytes,"
               "meta_bytes,tidx_bytes,tile_packed,tile_unpacked,uncompressed_file_bytes,"
               "compression_saved,metadata_saved,tiles_total,tiles_present,tiles_absent,"
               "empty_tile_cost,empty_tiles_saved,grey_saved,contiguous_saved,"
               "dense_slot_bytes,float_form_bytes,gpu_bytes,gpu_geometry_bytes,"
               "gpu_target_bytes,gpu_geometry_per_ss,vertex_bytes,index_bits,"
               "paper_gpu_bytes,grey_saved_unpacked,contiguous_saved_unpacked\n");
    for (i = 0; i < res->nf; i++) {
        const footprint *t = &res->f[i];
        uint64_t absent = t->tiles_total - t->tiles_present;
        fprintf(f, "%s,%llu,%llu,%llu,%s%s%s,%llu,%llu,%llu,%llu,%llu,%llu,%llu,%lld,%lld,"
                   "%llu,%llu,%llu,%llu,%llu,%lld,%lld,%llu,%llu,%llu,%llu,%llu,%.2f,%u,%d,"
                   "%llu,%lld,%lld\n",
                t->scene, (unsigned long long)t->ss, (unsigned long long)t->nonempty,
                (unsigned long long)t->pixels, (t->layout & VDI_LAYOUT_GREY) ? "grey" : "rgba",
                (t->layout & VDI_LAYOUT_CONTIGUOUS) ? "+contiguous" : "", "",
                (unsigned long long)t->file_bytes, (unsigned long long)t->head_bytes,
                (unsigned long long)t->meta_bytes, (unsigned long long)t->tidx_bytes,
                (unsigned long long)t->tile_packed, (unsigned long long)t->tile_unpacked,
                (unsigned long long)t->stored_bytes,
                (long long)t->stored_bytes - (long long)t->file_bytes,
                (long long)t->file_bytes - (long long)t->no_meta_bytes,
                (unsigned long long)t->tiles_total, (unsigned long long)t->tiles_present,
                (unsigned long long)absent, (unsigned long long)t->empty_tile_cost,
                (unsigned long long)(absent * t->empty_tile_cost), (long long)t->grey_saved,
                (long long)t->contig_saved, (unsigned long long)t->dense_bytes,
                (unsigned long long)t->float_bytes, (unsigned long long)t->gpu_bytes,
                (unsigned long long)t->gpu_geom_bytes,
                (unsigned long long)(t->gpu_bytes - t->gpu_geom_bytes),
                t->ss ? (double)t->gpu_geom_bytes / (double)t->ss : 0.0, t->vertex_bytes,
                t->index_bits, (unsigned long long)(182u * t->ss),
                t->grey_saved >= 0 ? (long long)(2u * t->ss) : -1LL,
                t->contig_saved >= 0 ? (long long)(2u * (t->ss - t->nonempty)) : -1LL);
    }
    fclose(f);
    return 0;
}

/* ---- plots (gnuplot) --------------------------------------------------- */

/* gamma = 0 has no place on a log axis: it is drawn at 1e-3, labelled 0. */
static double gamma_x(double g)
{
    return g > 0 ? g : 1e-3;
}

static int present_sets(const plan *p, const results *res, int *ids)
{
    int s, n = 0;
    size_t i;
    for (s = 0; s < p->nsets; s++)
        for (i = 0; i < res->nv; i++)
            if (res->v[i].set == s) {
                ids[n++] = s;
                break;
            }
    return n;
}

static int write_plot_data(const plan *p, const results *res, const char *dir, const int *ids,
                           int nids)
{
    FILE *f;
    int si, a;
    size_t i;
    /* et.dat: block (set, angle): frame ms, RMSE, PSNR, gamma — the gamma
     * sweep, fine to coarse. */
    if (!(f = open_out(dir, "et.dat")))
        return -1;
    for (si = 0; si < nids; si++)
        for (a = 0; a < p->nangles; a++) {
            fprintf(f, "# %s angle %g: gles2_frame_ms gles2_rmse gles2_psnr gamma\n",
                    p->sets[ids[si]].name, p->angles[a]);
            for (i = 0; i < res->nv; i++) {
                const view_row *w;
                if (res->v[i].set != ids[si] || res->v[i].cfg.kind != KIND_GAMMA)
                    continue;
                if ((w = view_at(res, i, p->angles[a])))
                    fprintf(f, "%.3f %.4f %.4f %g\n", w->frame_ms, w->gl.rmse, w->gl.psnr,
                            res->v[i].cfg.gamma);
            }
            fprintf(f, "\n\n");
        }
    fclose(f);
    /* gamma.dat: block set: gamma_x, per list, bytes, supersegments. */
    if (!(f = open_out(dir, "gamma.dat")))
        return -1;
    for (si = 0; si < nids; si++) {
        fprintf(f, "# %s: gamma_x per_list bytes supersegments gamma\n", p->sets[ids[si]].name);
        for (i = 0; i < res->nv; i++) {
            const vdi_row *v = &res->v[i];
            if (v->set != ids[si] || v->cfg.kind != KIND_GAMMA)
                continue;
            fprintf(f, "%g %.4f %llu %llu %g\n", gamma_x(v->cfg.gamma),
                    v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
                    (unsigned long long)v->bytes, (unsigned long long)v->ss, v->cfg.gamma);
        }
        fprintf(f, "\n\n");
    }
    fclose(f);
    /* angle.dat: block set: angle, RMSE of gles2 / cpu codes / cpu float at
     * the reference gamma. */
    if (!(f = open_out(dir, "angle.dat")))
        return -1;
    for (si = 0; si < nids; si++) {
        fprintf(f, "# %s gamma %g: angle gles2_rmse cpuq_rmse cpuf_rmse\n",
                p->sets[ids[si]].name, p->ref_gamma);
        for (i = 0; i < res->nv; i++) {
            const vdi_row *v = &res->v[i];
            if (v->set != ids[si] || v->cfg.kind != KIND_GAMMA || v->cfg.gamma != p->ref_gamma)
                continue;
            for (a = 0; a < p->nangles; a++) {
                const view_row *w = view_at(res, i, p->angles[a]);
                if (w)
                    fprintf(f, "%g %.4f %.4f %.4f\n", w->angle, w->gl.rmse, w->cpu.rmse,
                            w->flt.rmse);
            }
        }
        fprintf(f, "\n\n");
    }
    fclose(f);
    /* kb.dat: block (set, kind): supersegments, mean GLES2 RMSE over the
     * subset angles (gamma sweep included for reference). */
    if (!(f = open_out(dir, "kb.dat")))
        return -1;
    for (si = 0; si < nids; si++) {
        int k;
        for (k = 0; k < 3; k++) {
            fprintf(f, "# %s %s: supersegments mean_rmse mean_psnr (angles of the subset)\n",
                    p->sets[ids[si]].name, kind_names[k]);
            for (i = 0; i < res->nv; i++) {
                const vdi_row *v = &res->v[i];
                double rm = 0, ps = 0;
                int j, m = 0;
                if (v->set != ids[si] || (int)v->cfg.kind != k)
                    continue;
                for (j = 0; j < p->nsubset; j++) {
                    const view_row *w = view_at(res, i, p->subset[j]);
                    if (w) {
                        rm += w->gl.rmse;
                        ps += w->gl.psnr;
                        m++;
                    }
                }
                if (m)
                    fprintf(f, "%llu %.4f %.4f\n", (unsigned long long)v->ss, rm / m, ps / m);
            }
            fprintf(f, "\n\n");
        }
    }
    fclose(f);
    return 0;
}

static void layout_of(int n, int *rows, int *cols)
{
    *cols = n > 1 ? 2 : 1;
    *rows = (n + *cols - 1) / *cols;
}

/* Writes plots.gp and runs gnuplot in DIR. Returns 1 if plots were drawn,
 * 0 if gnuplot is absent, -1 on failure. */
static int draw_plots(const plan *p, const results *res, const char *dir, const int *ids,
                      int nids, char *note, size_t notelen)
{
    FILE *f;
    int si, a, rows, cols, k, rc;
    char cmd[1400];
    if (write_plot_data(p, res, dir, ids, nids) != 0)
        return -1;
    if (!(f = open_out(dir, "plots.gp")))
        return -1;
    layout_of(nids, &rows, &cols);
    fprintf(f, "# plots.gp: written by vdi bench; run in this folder with gnuplot.\n"
               "set encoding utf8\nset grid\nset key top right font ',8'\n");
    fprintf(f, "set terminal pngcairo size %d,%d font ',9'\n", 560 * cols, 420 * rows);
    fprintf(f, "set output 'error_vs_time.png'\n"
               "set multiplot layout %d,%d title \"Error against GLES2 frame time "
               "(llvmpipe, %ux%u)\\npoints: the γ sweep, right (fine) to left (coarse)\"\n"
               "set logscale x\nset xlabel 'GLES2 frame ms (order + draw + finish)'\n"
               "set ylabel 'RMSE against the raycast (8-bit)'\n",
            rows, cols, p->width, p->height);
    for (si = 0; si < nids; si++) {
        fprintf(f, "set title '%s'\nplot ", p->sets[ids[si]].name);
        for (a = 0; a < p->nangles; a++)
            fprintf(f, "%s'et.dat' index %d using 1:2 with linespoints title '%g°'",
                    a ? ", " : "", si * p->nangles + a, p->angles[a]);
        fprintf(f, "\n");
    }
    fprintf(f, "unset multiplot\nunset logscale x\n");
    fprintf(f, "set terminal pngcairo size 1120,420 font ',9'\n"
               "set output 'gamma.png'\nset multiplot layout 1,2 title "
               "'Supersegments and file bytes against γ (K unlimited)'\n"
               "set logscale x\nset xtics ('0' 0.001, '0.01' 0.01, '0.03' 0.03, '0.1' 0.1, "
               "'0.3' 0.3, '1' 1)\nset xlabel 'γ (Eq. 5)'\n"
               "set ylabel 'supersegments per non-empty list'\nset logscale y\nset title ''\n"
               "plot ");
    for (si = 0; si < nids; si++)
        fprintf(f, "%s'gamma.dat' index %d using 1:2 with linespoints title '%s'",
                si ? ", " : "", si, p->sets[ids[si]].name);
    fprintf(f, "\nset ylabel 'file bytes'\nplot ");
    for (si = 0; si < nids; si++)
        fprintf(f, "%s'gamma.dat' index %d using 1:3 with linespoints title '%s'",
                si ? ", " : "", si, p->sets[ids[si]].name);
    fprintf(f, "\nunset multiplot\nunset logscale\nset xtics autofreq\n");
    fprintf(f, "set terminal pngcairo size 720,480 font ',9'\n"
               "set output 'error_vs_angle.png'\n"
               "set title \"Error against orbit angle (γ %g, K unlimited)\\n"
               "solid: GLES2; dashed: CPU reference on the codes; dotted: CPU on floats\"\n"
               "set xlabel 'orbit angle from the generating view (degrees)'\n"
               "set ylabel 'RMSE against the raycast (8-bit)'\nset xtics 0,45,180\nplot ",
            p->ref_gamma);
    for (si = 0; si < nids; si++)
        fprintf(f, "%s'angle.dat' index %d using 1:2 with linespoints lc %d title '%s', "
                   "'' index %d using 1:3 with lines dt 2 lc %d notitle, "
                   "'' index %d using 1:4 with lines dt 3 lc %d notitle",
                si ? ", " : "", si, si + 1, p->sets[ids[si]].name, si, si + 1, si, si + 1);
    fprintf(f, "\nset xtics autofreq\n");
    fprintf(f, "set terminal pngcairo size %d,%d font ',9'\n"
               "set output 'k_budget.png'\n"
               "set multiplot layout %d,%d title \"Error against supersegments: γ sweep, cap K "
               "(merge), budget mode\\n(mean RMSE over the angles of the K/budget subset)\"\n"
               "set logscale x\nset xlabel 'supersegments'\n"
               "set ylabel 'mean RMSE (8-bit)'\n",
            560 * cols, 420 * rows, rows, cols);
    for (si = 0; si < nids; si++) {
        fprintf(f, "set title '%s'\nplot ", p->sets[ids[si]].name);
        for (k = 0; k < 3; k++)
            fprintf(f, "%s'kb.dat' index %d using 1:2 with linespoints title '%s'",
                    k ? ", " : "", si * 3 + k, kind_names[k]);
        fprintf(f, "\n");
    }
    fprintf(f, "unset multiplot\n");
    fclose(f);
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) {
        snprintf(note, notelen, "gnuplot is not on the PATH: no plots were drawn "
                                "(plots.gp and the .dat files are written; run gnuplot "
                                "plots.gp in %s)", dir);
        return 0;
    }
    snprintf(cmd, sizeof cmd, "cd '%s' && gnuplot plots.gp", dir);
    rc = system(cmd);
    if (rc != 0) {
        snprintf(note, notelen, "gnuplot failed (status %d) on %s/plots.gp", rc, dir);
        return -1;
    }
    return 1;
}

/* ---- the summary ------------------------------------------------------- */

static void cpu_model(char *buf, size_t n)
{
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[512];
    snprintf(buf, n, "unknown");
    if (!f)
        return;
    while (fgets(line, sizeof line, f))
        if (strncmp(line, "model name", 10) == 0) {
            char *c = strchr(line, ':');
            if (c) {
                c++;
                while (*c == ' ' || *c == '\t')
                    c++;
                c[strcspn(c, "\n")] = '\0';
                snprintf(buf, n, "%s", c);
            }
            break;
        }
    fclose(f);
}

static void loadavg(char *buf, size_t n)
{
    FILE *f = fopen("/proc/loadavg", "r");
    snprintf(buf, n, "unknown");
    if (!f)
        return;
    if (fgets(buf, (int)n, f))
        buf[strcspn(buf, "\n")] = '\0';
    fclose(f);
}

typedef struct run_info {
    char date[64], cpu[256], load0[128], load1[128], command[512];
    long cores;
    double wall_s;
    const gl_env *gl;
    char plot_note[1400];
    int plots;
} run_info;

static void psnr_cell(FILE *f, const results *res, size_t vi, double angle)
{
    const view_row *w = view_at(res, vi, angle);
    if (w)
        fprintf(f, " %.2f |", w->gl.psnr);
    else
        fprintf(f, " – |");
}

/* The config of set s and kind k with the best mean GLES2 PSNR, and the
 * one with the fewest supersegments within 1 dB of it (a count, not a
 * time: deterministic, and what the GLES2 frame and the file grow with). */
static void best_of(const results *res, int s, cfg_kind k, long *best, long *knee)
{
    size_t i;
    double bp = -1e9;
    uint64_t kt = UINT64_MAX;
    agg g;
    *best = *knee = -1;
    for (i = 0; i < res->nv; i++) {
        if (res->v[i].set != s || res->v[i].cfg.kind != k)
            continue;
        aggregate(res, i, &g);
        if (g.n && g.psnr_gl > bp) {
            bp = g.psnr_gl;
            *best = (long)i;
        }
    }
    for (i = 0; i < res->nv && *best >= 0; i++) {
        if (res->v[i].set != s || res->v[i].cfg.kind != k)
            continue;
        aggregate(res, i, &g);
        if (g.n && g.psnr_gl >= bp - 1.0 && res->v[i].ss < kt) {
            kt = res->v[i].ss;
            *knee = (long)i;
        }
    }
}

static void describe(FILE *f, const results *res, long vi)
{
    agg g;
    char l[64];
    const vdi_row *v = &res->v[vi];
    aggregate(res, (size_t)vi, &g);
    cfg_label(&v->cfg, l, sizeof l);
    fprintf(f, "%s (%.1f supersegments per list, %llu bytes, mean PSNR %.2f dB, "
               "median frame %.1f ms, raycast/frame %.2f)",
            l, v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
            (unsigned long long)v->bytes, g.psnr_gl, g.frame_ms, g.speed_gl);
}

static int write_summary(const plan *p, const results *res, const char *dir, const run_info *ri,
                         const int *ids, int nids)
{
    FILE *f = open_out(dir, "summary.md");
    size_t i;
    int si, a;
    if (!f)
        return -1;
    fprintf(f, "# vdi bench: error against run time%s\n\n", p->quick ? " (--quick)" : "");
    fprintf(f, "Written by `%s` on %s (%.0f s).\n\n", ri->command, ri->date, ri->wall_s);
    fprintf(f, "## Machine\n\n"
               "| | |\n| --- | --- |\n| CPU | %s |\n| cores online | %ld |\n"
               "| GL_RENDERER | %s |\n| GL_VERSION | %s |\n"
               "| load average at start | %s |\n| load average at end | %s |\n\n",
            ri->cpu, ri->cores, ri->gl->renderer, ri->gl->version, ri->load0, ri->load1);
    fprintf(f, "The load averages are there because this machine is shared: the timings "
               "are medians, but other work on the same cores slows every column alike "
               "only on average.\n\n");
    fprintf(f, "## Design\n\n"
               "- Image %ux%u, the CLI's default orbit camera (azimuth 30°, elevation 20°, "
               "distance 2.5 r, fov 40°, up z), step 0.5 voxel, early ray termination at "
               "0.999, all cores.\n"
               "- **gamma sweep** (K unlimited) over every orbit angle:",
            p->width, p->height);
    for (i = 0; i < (size_t)p->ncfgs; i++)
        if (p->cfgs[i].kind == KIND_GAMMA)
            fprintf(f, " %g", p->cfgs[i].gamma);
    fprintf(f, "; angles");
    for (a = 0; a < p->nangles; a++)
        fprintf(f, " %g°", p->angles[a]);
    fprintf(f, ".\n- **cap K** (merge of the most similar neighbours, the encoder's default) "
               "and **budget mode** (one global gamma for a target mean per non-empty list, "
               "the default) over the angles");
    for (a = 0; a < p->nsubset; a++)
        fprintf(f, " %g°", p->subset[a]);
    fprintf(f, ":");
    for (i = 0; i < (size_t)p->ncfgs; i++) {
        char l[64];
        if (p->cfgs[i].kind == KIND_GAMMA)
            continue;
        cfg_label(&p->cfgs[i], l, sizeof l);
        fprintf(f, " %s;", l);
    }
    fprintf(f, " (not the full cross product: it would not fit in the time this report "
               "may take on 2 shared cores).\n"
               "- **quantized against float**: every VDI of the sweep is drawn by the CPU "
               "reference twice, from the file's 8/16-bit codes and from the encoder's float "
               "form (the GLES2 runtime only ever sees the codes). GLES2 − CPU(codes) is "
               "the runtime's own error, CPU(codes) − CPU(float) what quantization costs, "
               "CPU(float) what the VDI approximation costs.\n"
               "- **Ground truth**: the encoder's raycaster with every optimisation on "
               "(all cores, empty-space skipping, early ray termination, no VDI output) at "
               "the orbit camera of each angle, as `vdi raycast --orbit`. Its time is the "
               "*raycast ms* column and the overhead baseline.\n"
               "- **Times** are medians of %d runs (5 when a run takes under 300 ms, %d "
               "under 50 ms; a step that took over %.1f s once is run once; points.csv and "
               "configs.csv give the counts). *encode* is one "
               "raycast pass making the image and the VDI (`vdi encode`'s ms), *overhead* "
               "encode / plain raycast at the generating view. *load* is file bytes to a "
               "drawable renderer (GLES2: vdi_gles2_create_from_memory, decode + geometry "
               "+ upload; CPU: read + create). A GLES2 *frame* is set_view from another "
               "view (the eye at the box centre, whose list order differs from every orbit "
               "view's, so each timed frame pays for rebuilding its O(L) list order, "
               "*order ms*: the worst case of a moving camera) + "
               "clear + draw + glFinish, into an RGBA8 FBO on EGL surfaceless. The first "
               "draw of each renderer is a warm-up and not timed. *CPU ms* is the "
               "reference renderer (double precision, all cores) on the codes.\n"
               "- **Errors**: RMSE (8-bit), PSNR and SSIM as `vdi diff` computes them, of "
               "each image over black against the raycast of the same view.\n\n",
            BENCH_REPS, BENCH_MAX_REPS, BENCH_SLOW_MS / 1000.0);
    if (p->quick)
        fprintf(f, "`--quick` is the check `make test` runs in both of its passes (once "
                   "under ASan+UBSan, several times slower), so it is kept small: one 64³ "
                   "phantom at 128², two γ over three angles and one K and one budget over "
                   "two. Its numbers show that the pipeline works, not what it costs: run "
                   "`make bench` for those.\n\n");
    for (i = 0; i < (size_t)res->nskipped; i++)
        fprintf(f, "Skipped: %s\n\n", res->skipped[i]);

    fprintf(f, "## Results\n\nTimes are medians and *mean PSNR* / *mean SSIM* means over the "
               "angles every config has,");
    for (a = 0; a < p->nsubset; a++)
        fprintf(f, " %g°", p->subset[a]);
    fprintf(f, " (so that the γ sweep, K and budget compare alike; every angle of the γ "
               "sweep is in points.csv and the plots). PSNR: GLES2 against the raycast "
               "(dB); speed-up: raycast ms / "
               "GLES2 frame ms. *overhead* and *speed-up* are given twice: wall clock / "
               "process CPU time (all threads; the work done, which the other load on a "
               "shared machine disturbs far less).\n\n"
               "| dataset | config | γ used | supersegments | per list | bytes | overhead | "
               "GLES2 load ms | order ms | GLES2 frame ms | CPU ms | raycast ms | speed-up | "
               "PSNR 0° | PSNR 10° | PSNR 45° | PSNR 90° | mean PSNR | mean SSIM |\n"
               "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | "
               "---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for (i = 0; i < res->nv; i++) {
        const vdi_row *v = &res->v[i];
        agg g;
        char l[64];
        aggregate(res, i, &g);
        cfg_label(&v->cfg, l, sizeof l);
        fprintf(f, "| %s | %s | %.4g | %llu | %.2f | %llu | %.2f / %.2f | %.0f | %.1f | %.1f | "
                   "%.1f | %.1f | %.2f / %.2f |",
                p->sets[v->set].name, l, v->gamma_used, (unsigned long long)v->ss,
                v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
                (unsigned long long)v->bytes, v->ray_ms > 0 ? v->enc_ms / v->ray_ms : 0.0,
                v->ray_proc > 0 ? v->enc_proc / v->ray_proc : 0.0, v->load_gl_ms, g.order_ms,
                g.frame_ms, g.cpu_ms, g.gt_ms, g.speed_gl, g.speed_gl_proc);
        psnr_cell(f, res, i, 0);
        psnr_cell(f, res, i, 10);
        psnr_cell(f, res, i, 45);
        psnr_cell(f, res, i, 90);
        fprintf(f, " %.2f | %.4f |\n", g.psnr_gl, g.ssim_gl);
    }
    fprintf(f, "\n### Where the error comes from (γ sweep, mean RMSE over the same angles)\n\n"
               "| dataset | γ | CPU on floats | CPU on codes | GLES2 |\n"
               "| --- | ---: | ---: | ---: | ---: |\n");
    for (i = 0; i < res->nv; i++) {
        agg g;
        if (res->v[i].cfg.kind != KIND_GAMMA)
            continue;
        aggregate(res, i, &g);
        fprintf(f, "| %s | %g | %.3f | %.3f | %.3f |\n", p->sets[res->v[i].set].name,
                res->v[i].cfg.gamma, g.rmse_flt, g.rmse_cpu, g.rmse_gl);
    }
    fprintf(f, "\n### Best γ and K per dataset\n\n"
               "*best*: the highest mean GLES2 PSNR of its kind; *fewest supersegments "
               "within 1 dB*: the smallest VDI whose mean PSNR is within 1 dB of that (a "
               "count rather than a time, since counts are exact and the frame time and "
               "the file grow with them). Means over the angles above.\n\n");
    for (si = 0; si < nids; si++) {
        int k;
        fprintf(f, "- **%s**\n", p->sets[ids[si]].name);
        for (k = 0; k < 3; k++) {
            long best, knee;
            best_of(res, ids[si], (cfg_kind)k, &best, &knee);
            if (best < 0)
                continue;
            fprintf(f, "  - %s sweep: best ", kind_names[k]);
            describe(f, res, best);
            fprintf(f, "; fewest supersegments within 1 dB ");
            describe(f, res, knee);
            fprintf(f, "\n");
        }
    }
    fprintf(f, "\n## Footprint\n\nPer scene (the reference γ %g, K unlimited; the last row, "
               "when present, is the first dataset with a grey transfer function, the scene "
               "the grey layout is for), bytes. *saved* = what the file would cost without "
               "that saving minus what it costs (compressed, as the file stores it; the "
               "layouts' savings before compression are given too: spec §9.2, 2 bytes "
               "per supersegment for grey, 2 per supersegment past the first of a list "
               "for contiguous), measured by writing the same codes with "
               "the format library: uncompressed (zlib level store), with the metadata "
               "chunk, with one code changed so that the grey or contiguous layout no "
               "longer holds (n/a: the scene needs RGBA, or its lists have gaps), and each "
               "absent empty tile at the measured cost of a present one. *dense slots*: a "
               "fixed max-list-length slots of 8 B per pixel (the paper's layout, no "
               "compression). GPU: what the GLES2 runtime holds after its first draw, on "
               "its default path (the walk where fragments have highp): vertex + index "
               "buffers of the tile boxes and the list and supersegment textures "
               "(*geometry*, built on the device from the codes; the file carries no "
               "vertices) and the half-float accumulation target when it uses one (8 B "
               "per pixel); the paper's prototype needed about 182 B per supersegment. "
               "Empty tiles make no boxes at all; an empty list costs its 4 bytes of the "
               "list texture.\n\n"
               "| scene | supersegments | layout | file | uncompressed (saved) | metadata "
               "(saved) | empty tiles absent × cost (saved) | grey saved | contiguous saved | "
               "dense slots | float form | GPU total | GPU geometry (B/ss) | target | paper "
               "182 B/ss |\n"
               "| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | "
               "---: | ---: | ---: | ---: |\n",
            p->ref_gamma);
    for (i = 0; i < res->nf; i++) {
        const footprint *t = &res->f[i];
        uint64_t absent = t->tiles_total - t->tiles_present;
        fprintf(f, "| %s | %llu | %s%s | %llu | %llu (%lld) | %llu (%lld) | %llu × %llu (%llu) "
                   "|",
                t->scene, (unsigned long long)t->ss,
                (t->layout & VDI_LAYOUT_GREY) ? "grey" : "rgba",
                (t->layout & VDI_LAYOUT_CONTIGUOUS) ? "+contiguous" : "",
                (unsigned long long)t->file_bytes, (unsigned long long)t->stored_bytes,
                (long long)t->stored_bytes - (long long)t->file_bytes,
                (unsigned long long)t->meta_bytes,
                (long long)t->file_bytes - (long long)t->no_meta_bytes,
                (unsigned long long)absent, (unsigned long long)t->empty_tile_cost,
                (unsigned long long)(absent * t->empty_tile_cost));
        if (t->grey_saved >= 0)
            fprintf(f, " %lld (%llu unpacked) |", (long long)t->grey_saved,
                    (unsigned long long)(2u * t->ss));
        else
            fprintf(f, " n/a |");
        if (t->contig_saved >= 0)
            fprintf(f, " %lld (%llu unpacked) |", (long long)t->contig_saved,
                    (unsigned long long)(2u * (t->ss - t->nonempty)));
        else
            fprintf(f, " n/a |");
        fprintf(f, " %llu | %llu | %llu | %llu (%.1f) | %llu | %llu |\n",
                (unsigned long long)t->dense_bytes, (unsigned long long)t->float_bytes,
                (unsigned long long)t->gpu_bytes, (unsigned long long)t->gpu_geom_bytes,
                t->ss ? (double)t->gpu_geom_bytes / (double)t->ss : 0.0,
                (unsigned long long)(t->gpu_bytes - t->gpu_geom_bytes),
                (unsigned long long)(182u * t->ss));
    }
    fprintf(f, "\n## Plots\n\n");
    if (ri->plots > 0)
        fprintf(f, "![error against GLES2 frame time](error_vs_time.png)\n\n"
                   "![supersegments and bytes against gamma](gamma.png)\n\n"
                   "![error against angle](error_vs_angle.png)\n\n"
                   "![K and budget](k_budget.png)\n\n");
    else
        fprintf(f, "%s\n\n", ri->plot_note);
    fprintf(f, "## Files\n\n"
               "- `points.csv`: one row per VDI and view (times, errors of GLES2, of the "
               "CPU reference on the codes and on floats).\n"
               "- `configs.csv`: one row per VDI (supersegments, bytes, encode and load "
               "times, GPU bytes).\n"
               "- `footprint.csv`: the table above, with every byte count.\n"
               "- `plots.gp` and `*.dat`: the plots' script and data.\n");
    fclose(f);
    return 0;
}

/* ---- the plans --------------------------------------------------------- */

static const dataset full_sets[] = {
    { "shepp-logan", "phantom:shepp-logan:128", "phantom", 0 },
    { "marschner-lobb", "phantom:marschner-lobb:64", "ml", 0 },
    { "lidc2", "lidc2.nrrd", "ct-bone", 1 },
    { "headsq", "headsq.nrrd", "ct-bone", 1 },
};
static const config full_cfgs[] = {
    { KIND_GAMMA, 0.0, 0, 0, 1 },    { KIND_GAMMA, 0.01, 0, 0, 1 },
    { KIND_GAMMA, 0.03, 0, 0, 1 },   { KIND_GAMMA, 0.1, 0, 0, 1 },
    { KIND_GAMMA, 0.3, 0, 0, 1 },    { KIND_GAMMA, 1.0, 0, 0, 1 },
    { KIND_CAP, 0.01, 4, 0, 0 },     { KIND_CAP, 0.01, 8, 0, 0 },
    { KIND_CAP, 0.01, 16, 0, 0 },    { KIND_CAP, 0.01, 32, 0, 0 },
    { KIND_BUDGET, 0.0, 0, 2, 0 },   { KIND_BUDGET, 0.0, 0, 4, 0 },
    { KIND_BUDGET, 0.0, 0, 8, 0 },   { KIND_BUDGET, 0.0, 0, 16, 0 },
};
static const double full_angles[] = { 0, 5, 10, 22.5, 45, 90, 135, 180 };
static const double full_subset[] = { 0, 10, 45, 90 };

/* --quick: a 64^3 phantom at 128x128, few points (make test runs it twice,
 * once under ASan, so it must stay short). */
static const dataset quick_sets[] = {
    { "shepp-logan-64", "phantom:shepp-logan:64", "phantom", 0 },
};
static const config quick_cfgs[] = {
    { KIND_GAMMA, 0.03, 0, 0, 1 },
    { KIND_GAMMA, 0.3, 0, 0, 1 },
    { KIND_CAP, 0.03, 4, 0, 0 },
    { KIND_BUDGET, 0.0, 0, 2, 0 },
};
static const double quick_angles[] = { 0, 22.5, 90 };
static const double quick_subset[] = { 0, 90 };

/* A grey ramp (r == g == b at every point) for the footprint's grey scene. */
static const char *const grey_tf_text = "0.00 0 0 0 0\n"
                                        "0.40 0.5 0.5 0.5 0\n"
                                        "0.60 0.8 0.8 0.8 0.2\n"
                                        "1.00 1 1 1 0.6\n";

/* Whether `name` is one of the comma-separated items of `list`. */
static int in_list(const char *list, const char *name)
{
    size_t n = strlen(name);
    const char *c = list;
    while (*c) {
        size_t k = strcspn(c, ",");
        if (k == n && strncmp(c, name, n) == 0)
            return 1;
        c += k;
        if (*c == ',')
            c++;
    }
    return 0;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vdi bench [--quick] [--out DIR] [--data DIR] [--only LIST]\n\n"
            "The error-against-run-time report: encodes the built-in phantoms and, when\n"
            "present, DIR/lidc2.nrrd and DIR/headsq.nrrd over a sweep of gamma, the cap K\n"
            "and budget mode at orbit angles 0..180 degrees, draws each view with the GLES2\n"
            "runtime (EGL surfaceless) and the CPU reference, and compares every image with\n"
            "the raycast of the same view.\n"
            "  --quick     a 64^3 phantom at 128x128 and few points (about a minute)\n"
            "  --out DIR   where the CSV files, plots and summary.md go\n"
            "              (default bench/results)\n"
            "  --data DIR  where the CT volumes are (default ../shared/data)\n"
            "  --only LIST only these datasets (comma-separated names: shepp-logan,\n"
            "              marschner-lobb, lidc2, headsq; with --quick: shepp-logan-64)\n");
}

int cmd_bench(int argc, char **argv)
{
    const char *out = "bench/results", *data = "../shared/data", *only = NULL;
    plan p;
    results res;
    run_info ri;
    gl_env g;
    int i, quick = 0, rc = CLI_FAIL, ids[8], nids, fp_done;
    double t_start = cli_now_ms();
    time_t now;
    size_t len = 0;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return CLI_OK;
        } else if (strcmp(argv[i], "--quick") == 0) {
            quick = 1;
        } else if (strcmp(argv[i], "--out") == 0) {
            if (!(out = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(argv[i], "--data") == 0) {
            if (!(data = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(argv[i], "--only") == 0) {
            if (!(only = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else {
            cli_error(CLI_USAGE, CMD, "unknown argument '%s'", argv[i]);
            return CLI_USAGE;
        }
    }
    memset(&p, 0, sizeof p);
    p.quick = quick;
    if (quick) {
        p.width = p.height = 128;
        p.sets = quick_sets;
        p.nsets = (int)(sizeof quick_sets / sizeof quick_sets[0]);
        p.cfgs = quick_cfgs;
        p.ncfgs = (int)(sizeof quick_cfgs / sizeof quick_cfgs[0]);
        p.angles = quick_angles;
        p.nangles = (int)(sizeof quick_angles / sizeof quick_angles[0]);
        p.subset = quick_subset;
        p.nsubset = (int)(sizeof quick_subset / sizeof quick_subset[0]);
        p.ref_gamma = 0.03;
    } else {
        p.width = p.height = 256;
        p.sets = full_sets;
        p.nsets = (int)(sizeof full_sets / sizeof full_sets[0]);
        p.cfgs = full_cfgs;
        p.ncfgs = (int)(sizeof full_cfgs / sizeof full_cfgs[0]);
        p.angles = full_angles;
        p.nangles = (int)(sizeof full_angles / sizeof full_angles[0]);
        p.subset = full_subset;
        p.nsubset = (int)(sizeof full_subset / sizeof full_subset[0]);
        p.ref_gamma = 0.03;
    }
    /* Every name of --only must be a dataset of this plan: an unknown one
     * is a usage error, before anything is written. */
    for (i = 0; only && only[i];) {
        size_t k = strcspn(only + i, ","), m;
        int known = 0;
        for (m = 0; m < (size_t)p.nsets; m++)
            known |= strlen(p.sets[m].name) == k && strncmp(only + i, p.sets[m].name, k) == 0;
        if (!known)
            return cli_error(CLI_USAGE, CMD, "--only: unknown dataset '%.*s' (%s)", (int)k,
                             only + i, quick ? "with --quick: shepp-logan-64"
                                             : "shepp-logan, marschner-lobb, lidc2, headsq");
        i += (int)k + (only[i + k] == ',');
    }
    memset(&res, 0, sizeof res);
    res.subset = p.subset;
    res.nsubset = p.nsubset;
    memset(&ri, 0, sizeof ri);
    if (mkdir_p(out) != 0)
        return cli_error(CLI_FAIL, CMD, "%s: cannot create: %s", out, strerror(errno));
    for (i = 0; i < argc; i++) {
        int n = snprintf(ri.command + len, sizeof ri.command - len, "%s%s", i ? " " : "vdi ",
                         argv[i]);
        if (n < 0 || (size_t)n >= sizeof ri.command - len)
            break;
        len += (size_t)n;
    }
    now = time(NULL);
    strftime(ri.date, sizeof ri.date, "%Y-%m-%d %H:%M UTC", gmtime(&now));
    cpu_model(ri.cpu, sizeof ri.cpu);
    ri.cores = sysconf(_SC_NPROCESSORS_ONLN);
    loadavg(ri.load0, sizeof ri.load0);
    if (gl_up(&g, p.width, p.height) != 0)
        return CLI_FAIL;
    ri.gl = &g;

    fp_done = 0;
    for (i = 0; i < p.nsets; i++) {
        dataset d = p.sets[i];
        char path[1024];
        scene s;
        int c;
        if (only && !in_list(only, d.name))
            continue;
        if (d.is_file) {
            snprintf(path, sizeof path, "%s/%s", data, d.input);
            if (!file_readable(path)) {
                snprintf(res.skipped[res.nskipped], sizeof res.skipped[0],
                         "%s (%s not found)", d.name, path);
                printf("vdi bench: skipping %s: %s not found\n", d.name, path);
                res.nskipped++;
                continue;
            }
        }
        if (d.is_file)
            d.input = path; /* only scene_open reads the input */
        if (scene_open(&s, &p, &d) != 0) {
            scene_free(&s);
            goto out;
        }
        printf("vdi bench: %s: raycast %.1f ms at the generating view\n", d.name, s.gt_ms[0]);
        fflush(stdout);
        for (c = 0; c < p.ncfgs; c++) {
            const config *cfg = &p.cfgs[c];
            char l[64];
            int fp = cfg->kind == KIND_GAMMA && cfg->gamma == p.ref_gamma;
            if (run_vdi(&p, i, cfg, &s, &g, &res, 1, fp, d.name) != 0) {
                scene_free(&s);
                goto out;
            }
            cfg_label(cfg, l, sizeof l);
            printf("vdi bench: %s %s: %llu supersegments, %llu bytes\n", d.name, l,
                   (unsigned long long)res.v[res.nv - 1].ss,
                   (unsigned long long)res.v[res.nv - 1].bytes);
            fflush(stdout);
        }
        if (!fp_done) {
            /* The grey scene of the footprint: the same volume, a grey TF. */
            config gc = { KIND_GAMMA, 0, 0, 0, 1 };
            char name[64];
            vdi_enc_error ee;
            gc.gamma = p.ref_gamma;
            snprintf(name, sizeof name, "%s (grey TF)", d.name);
            if (vdi_tf_parse(grey_tf_text, "grey", &s.tf, &ee) != VDI_ENC_OK ||
                run_vdi(&p, i, &gc, &s, &g, &res, 0, 1, name) != 0) {
                scene_free(&s);
                goto out;
            }
            fp_done = 1;
        }
        scene_free(&s);
    }
    if (cli_stderr_is_tty())
        fprintf(stderr, "\n");
    nids = present_sets(&p, &res, ids);
    if (write_csvs(&p, &res, out) != 0)
        goto out;
    ri.plots = draw_plots(&p, &res, out, ids, nids, ri.plot_note, sizeof ri.plot_note);
    if (ri.plots < 0)
        goto out;
    if (ri.plots == 0)
        printf("vdi bench: %s\n", ri.plot_note);
    loadavg(ri.load1, sizeof ri.load1);
    ri.wall_s = (cli_now_ms() - t_start) / 1000.0;
    if (write_summary(&p, &res, out, &ri, ids, nids) != 0)
        goto out;
    printf("vdi bench: wrote %s/summary.md (%.0f s)\n", out, ri.wall_s);
    rc = CLI_OK;
out:
    gl_down(&g);
    free(res.v);
    free(res.w);
    free(res.f);
    return rc;
}
