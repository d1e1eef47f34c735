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
 * (when gnuplot is on the PATH), summary.md.
 *
 * This file is the command: its flags, the plans and the loop over the
 * datasets and configs; bench.h lists the file of each stage. */
#include "bench.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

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

static int file_readable(const char *path)
{
    return access(path, R_OK) == 0;
}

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
            usage(stderr);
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
    if (bench_gl_up(&g, p.width, p.height) != 0)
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
        if (bench_scene_open(&s, &p, &d) != 0) {
            bench_scene_free(&s);
            goto out;
        }
        printf("vdi bench: %s: raycast %.1f ms at the generating view\n", d.name, s.gt_ms[0]);
        fflush(stdout);
        for (c = 0; c < p.ncfgs; c++) {
            const config *cfg = &p.cfgs[c];
            char l[64];
            int fp = cfg->kind == KIND_GAMMA && cfg->gamma == p.ref_gamma;
            if (bench_run_vdi(&p, i, cfg, &s, &g, &res, 1, fp, d.name) != 0) {
                bench_scene_free(&s);
                goto out;
            }
            bench_cfg_label(cfg, l, sizeof l);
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
                bench_run_vdi(&p, i, &gc, &s, &g, &res, 0, 1, name) != 0) {
                bench_scene_free(&s);
                goto out;
            }
            fp_done = 1;
        }
        bench_scene_free(&s);
    }
    if (cli_stderr_is_tty())
        fprintf(stderr, "\n");
    nids = bench_present_sets(&p, &res, ids);
    if (bench_write_csvs(&p, &res, out) != 0)
        goto out;
    ri.plots = bench_draw_plots(&p, &res, out, ids, nids, ri.plot_note, sizeof ri.plot_note);
    if (ri.plots < 0)
        goto out;
    if (ri.plots == 0)
        printf("vdi bench: %s\n", ri.plot_note);
    loadavg(ri.load1, sizeof ri.load1);
    ri.wall_s = (cli_now_ms() - t_start) / 1000.0;
    if (bench_write_summary(&p, &res, out, &ri, ids, nids) != 0)
        goto out;
    printf("vdi bench: wrote %s/summary.md (%.0f s)\n", out, ri.wall_s);
    rc = CLI_OK;
out:
    bench_gl_down(&g);
    free(res.v);
    free(res.w);
    free(res.f);
    return rc;
}
