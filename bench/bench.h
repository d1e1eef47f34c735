/* bench.h — what the files of `vdi bench` share (private): the plan, the
 * rows it measures, the scene and the GL context, and one function per
 * stage of the report.
 *
 *   bench.c      the command: flags, the plans (full, --quick), the loop
 *   timing.c     the clocks, how many runs a timing gets, the GL context
 *   sweep.c      one scene (the ground truth of every angle) and one VDI:
 *                encode, write, load, draw and compare every view
 *   footprint.c  the file's and the GPU's bytes, each saving measured
 *   metrics.c    labels and the aggregates over a VDI's views
 *   csv.c        points.csv, configs.csv, footprint.csv
 *   plots.c      the *.dat files, plots.gp and gnuplot's PNG plots
 *   summary.c    summary.md
 *   out.c        what the writers share: an output file under DIR */
#ifndef VDI_BENCH_H
#define VDI_BENCH_H

#include "cli.h"
#include "vdi_cpu.h"
#include "vdi_encoder.h"
#include "vdi_gles2.h"
#include "vdi_image.h"

#include "egl_surfaceless.h"
#include <GLES2/gl2.h>
#include <stdio.h>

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

/* ---- the GL context ---------------------------------------------------- */

typedef struct gl_env {
    egl_surfaceless egl;
    GLuint fbo, tex;
    uint32_t width, height;
    unsigned char *px;
    char renderer[160], version[160];
} gl_env;

typedef struct scene {
    vdi_volume *vol;
    vdi_tf tf;
    double bmin[3], bmax[3];
    vdi_header cam;              /* the generating camera */
    vdi_rgb8 gt[BENCH_MAX_ANGLES];
    double gt_ms[BENCH_MAX_ANGLES];
    double gt_proc[BENCH_MAX_ANGLES];  /* process CPU time of the same runs */
} scene;

typedef struct agg {
    double frame_ms, order_ms, cpu_ms, gt_ms, speed_gl, speed_cpu, speed_gl_proc;
    double psnr_gl, ssim_gl, rmse_gl, psnr_cpu, psnr_flt, rmse_cpu, rmse_flt;
    int n;
} agg;

typedef struct run_info {
    char date[64], cpu[256], load0[128], load1[128], command[512];
    long cores;
    double wall_s;
    const gl_env *gl;
    char plot_note[1400];
    int plots;
} run_info;

/* timing.c */
int bench_gl_up(gl_env *g, uint32_t width, uint32_t height);
void bench_gl_down(gl_env *g);
int bench_gl_draw(gl_env *g, vdi_gles2 *r);
void bench_gl_read(gl_env *g, vdi_rgb8 *out);
double bench_proc_ms(void);
int bench_reps_for(double first_ms);

/* sweep.c */
int bench_scene_open(scene *s, const plan *p, const dataset *d);
void bench_scene_free(scene *s);
int bench_run_vdi(const plan *p, int set, const config *cfg, scene *s, gl_env *g,
                  results *res, int want_views, int want_footprint, const char *fp_name);

/* footprint.c */
uint64_t bench_tile_cost(const plan *p);
int bench_measure_footprint(const char *scene_name, const unsigned char *bytes, size_t size,
                            const vdi_gles2_stats *st, uint64_t per_tile, footprint *f);

/* metrics.c */
void bench_cfg_label(const config *c, char *buf, size_t n);
void bench_aggregate(const results *res, size_t vi, agg *g);
const view_row *bench_view_at(const results *res, size_t vi, double angle);

/* csv.c, plots.c, summary.c */
int bench_write_csvs(const plan *p, const results *res, const char *dir);
int bench_present_sets(const plan *p, const results *res, int *ids);
int bench_draw_plots(const plan *p, const results *res, const char *dir, const int *ids,
                     int nids, char *note, size_t notelen);
int bench_write_summary(const plan *p, const results *res, const char *dir, const run_info *ri,
                        const int *ids, int nids);

/* out.c */
FILE *bench_open_out(const char *dir, const char *name);

#endif
