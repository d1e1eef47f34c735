/* gencost.c — the generation overhead (issue 19 item 4; spec/rationale.md,
 * "Generation overhead"): what an encode costs over a plain raycast of the
 * same view, as `vdi encode` and `vdi raycast` run them at their defaults
 * (512 x 512, the default orbit camera, step 0.5, gamma 0.05, all cores).
 *
 * One process loads each volume once, then runs the plain raycast (image,
 * no VDI: `vdi raycast`'s call) and the encode (VDI, no image: `vdi
 * encode`'s call without --image) alternately, so that both see the same
 * load. "fresh": each run in a child process of its own, whose heap has
 * never held the buffers of a raycast, as each `vdi` command is (the fresh
 * rows run before any warm run in this process); "warm": the runs one after
 * the other in this process, reusing freed memory. Each run is timed by the
 * wall clock and by the process CPU clock (every thread: the work done,
 * which other load on a shared machine disturbs far less). The table gives
 * the medians of the times and, for the overhead, the median (and the
 * quartiles) of encode / raycast - 1 over the pairs of runs taken one after
 * the other (a pair shares the machine's load, which drifts over a run),
 * with the load average before and after.
 *
 * Usage: gencost [--reps N] [--size N] [--threads N] [--only raycast|encode]
 *                [--scene lidc2|shepp-logan] [--budget B] [--data DIR]
 *   --reps N    pairs of runs per scene (default 15)
 *   --size N    N x N images (default 512)
 *   --threads N worker threads (default 0: all online cores)
 *   --only M    run only one of the two, N times (for `perf record`)
 *   --scene S   only that scene
 *   --budget B  encode with a global budget of B supersegments per list
 *               (`vdi encode --budget B`) instead of gamma 0.05
 *   --data DIR  folder of lidc2.nrrd (default ../shared/data, relative to
 *               the repository root); absent, lidc2 is skipped with a line
 * The markdown table goes to stdout. Exit 0, or 1 on a usage or library
 * error. */
#include "vdi.h"
#include "vdi_encoder.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define MAX_REPS 201

static double wall_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static double proc_ms(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static void loadavg(char *buf, size_t n)
{
    FILE *f = fopen("/proc/loadavg", "r");
    buf[0] = '\0';
    if (f) {
        if (fgets(buf, (int)n, f)) {
            char *sp = strchr(buf, ' ');
            if (sp && (sp = strchr(sp + 1, ' ')) && (sp = strchr(sp + 1, ' ')))
                *sp = '\0';
        }
        fclose(f);
    }
    if (!buf[0])
        snprintf(buf, n, "n/a");
}

/* The overhead of the pairs (encode / raycast - 1 of the two runs taken one
 * after the other, which share the machine's load): median and quartiles. */
static void print_overhead(double *ratio, int n)
{
    double med;
    qsort(ratio, (size_t)n, sizeof *ratio, cmp_double);
    med = n % 2 ? ratio[n / 2] : 0.5 * (ratio[n / 2 - 1] + ratio[n / 2]);
    printf("%+.1f %% (%+.1f..%+.1f) | ", 100.0 * (med - 1.0), 100.0 * (ratio[n / 4] - 1.0),
           100.0 * (ratio[(3 * n) / 4] - 1.0));
}

typedef struct plan {
    int reps, size, threads;
    int only;   /* 0 both, 1 raycast, 2 encode */
    int fresh;  /* each run in a child process of its own */
    double budget;  /* > 0: the encode with a global budget (--budget) */
} plan;

/* One run: the encode's call when want_vdi, else the plain raycast's. */
static int run_here(const vdi_volume *vol, const vdi_tf *tf, const vdi_header *cam,
                   const plan *p, int want_vdi, double *wall, double *cpu, uint64_t *nseg)
{
    vdi_raycast_options ro;
    vdi_raycast_output out;
    vdi_enc_error ee;
    vdi_enc_result er;
    double t0, c0;
    memset(&ro, 0, sizeof ro);
    memset(&out, 0, sizeof out);
    ro.threads = p->threads;
    ro.want_vdi = want_vdi;
    ro.no_image = want_vdi;
    ro.seg.gamma = 0.05;   /* `vdi encode`'s default */
    ro.budget = want_vdi ? p->budget : 0.0;
    t0 = wall_ms();
    c0 = proc_ms();
    er = vdi_raycast(vol, tf, cam, &ro, &out, &ee);
    *cpu = proc_ms() - c0;
    *wall = wall_ms() - t0;
    if (er != VDI_ENC_OK) {
        fprintf(stderr, "gencost: raycast: %s\n", ee.message);
        return -1;
    }
    *nseg = out.vdi ? out.vdi->count : 0;
    vdi_raycast_output_free(&out);
    return 0;
}

/* A run in a fresh child process when p->fresh: its heap has never held a
 * raycast's buffers, so their first touch is paid as in one `vdi encode` or
 * `vdi raycast` (the volume is shared with the parent, already loaded). */
static int run_one(const vdi_volume *vol, const vdi_tf *tf, const vdi_header *cam,
                   const plan *p, int want_vdi, double *wall, double *cpu, uint64_t *nseg)
{
    int fd[2], st;
    double res[3];
    pid_t pid;
    ssize_t got;
    if (!p->fresh)
        return run_here(vol, tf, cam, p, want_vdi, wall, cpu, nseg);
    fflush(stdout);
    if (pipe(fd) != 0 || (pid = fork()) < 0) {
        fprintf(stderr, "gencost: cannot fork\n");
        return -1;
    }
    if (pid == 0) {
        uint64_t n = 0;
        int ok;
        close(fd[0]);
        ok = run_here(vol, tf, cam, p, want_vdi, &res[0], &res[1], &n) == 0;
        res[2] = (double)n;
        ok = ok && write(fd[1], res, sizeof res) == (ssize_t)sizeof res;
        _exit(ok ? 0 : 1);
    }
    close(fd[1]);
    got = read(fd[0], res, sizeof res);
    close(fd[0]);
    if (waitpid(pid, &st, 0) != pid || !WIFEXITED(st) || WEXITSTATUS(st) != 0 ||
        got != (ssize_t)sizeof res)
        return -1;
    *wall = res[0];
    *cpu = res[1];
    *nseg = (uint64_t)res[2];
    return 0;
}

static int scene(const char *name, const char *input, const char *tfname, const plan *p)
{
    vdi_volume *vol = NULL;
    vdi_tf tf;
    vdi_enc_error ee;
    vdi_header cam;
    vdi_orbit orb;
    double bmin[3], bmax[3];
    double rw[MAX_REPS], rc[MAX_REPS], ew[MAX_REPS], ec[MAX_REPS], ow[MAX_REPS], oc[MAX_REPS];
    double mrw = 0, mrc = 0, mew = 0, mec = 0;
    uint64_t nseg = 0, n0;
    char la0[64], la1[64], enc[32];
    int r, ret = -1;
    if (vdi_volume_load(input, NULL, &vol, &ee) != VDI_ENC_OK ||
        vdi_tf_resolve(tfname, &tf, &ee) != VDI_ENC_OK) {
        fprintf(stderr, "gencost: %s: %s\n", input, ee.message);
        vdi_volume_destroy(vol);
        return -1;
    }
    vdi_volume_bounds(vol, bmin, bmax);
    vdi_orbit_defaults(&orb);
    memset(&cam, 0, sizeof cam);
    if (vdi_camera_orbit(&orb, bmin, bmax, (uint32_t)p->size, (uint32_t)p->size, &cam) != VDI_OK) {
        fprintf(stderr, "gencost: %s: no camera for its bounds\n", name);
        goto done;
    }
    cam.width = cam.height = (uint32_t)p->size;
    /* One warm-up of each (page faults of the first allocations, caches). */
    if ((p->only != 2 && run_one(vol, &tf, &cam, p, 0, &rw[0], &rc[0], &n0) != 0) ||
        (p->only != 1 && run_one(vol, &tf, &cam, p, 1, &ew[0], &ec[0], &nseg) != 0))
        goto done;
    loadavg(la0, sizeof la0);
    for (r = 0; r < p->reps; r++) {
        /* Alternate which goes first, so neither always follows the other. */
        int k;
        for (k = 0; k < 2; k++) {
            int enc = (k + r) % 2;
            if ((enc && p->only == 1) || (!enc && p->only == 2))
                continue;
            if (run_one(vol, &tf, &cam, p, enc, enc ? &ew[r] : &rw[r], enc ? &ec[r] : &rc[r],
                        &n0) != 0)
                goto done;
        }
    }
    loadavg(la1, sizeof la1);
    if (p->only == 0)
        for (r = 0; r < p->reps; r++) {
            ow[r] = ew[r] / rw[r];
            oc[r] = ec[r] / rc[r];
        }
    if (p->only != 2) {
        mrw = median(rw, p->reps);
        mrc = median(rc, p->reps);
    }
    if (p->only != 1) {
        mew = median(ew, p->reps);
        mec = median(ec, p->reps);
    }
    if (p->budget > 0.0)
        snprintf(enc, sizeof enc, "budget %g", p->budget);
    else
        snprintf(enc, sizeof enc, "gamma 0.05");
    printf("| %s | %s | %s | %dx%d | %d | %llu | %.1f | %.1f | %.1f | %.1f | ",
           name, enc, p->fresh ? "fresh" : "warm", p->size, p->size, p->reps,
           (unsigned long long)nseg, mrw, mew, mrc, mec);
    if (p->only == 0) {
        print_overhead(ow, p->reps);
        print_overhead(oc, p->reps);
    } else {
        printf("| | ");
    }
    printf("%s | %s |\n", la0, la1);
    fflush(stdout);
    ret = 0;
done:
    vdi_volume_destroy(vol);
    return ret;
}

int main(int argc, char **argv)
{
    plan p = { 15, 512, 0, 0, 0, 0.0 };
    const char *data = "../shared/data", *only_scene = NULL;
    char path[4096];
    FILE *f;
    int i, rc = 0;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--reps") == 0 && v) {
            p.reps = atoi(v);
        } else if (strcmp(a, "--size") == 0 && v) {
            p.size = atoi(v);
        } else if (strcmp(a, "--threads") == 0 && v) {
            p.threads = atoi(v);
        } else if (strcmp(a, "--data") == 0 && v) {
            data = v;
        } else if (strcmp(a, "--budget") == 0 && v) {
            p.budget = atof(v);
        } else if (strcmp(a, "--scene") == 0 && v) {
            only_scene = v;
        } else if (strcmp(a, "--only") == 0 && v) {
            p.only = strcmp(v, "raycast") == 0 ? 1 : strcmp(v, "encode") == 0 ? 2 : -1;
        } else {
            fprintf(stderr, "usage: gencost [--reps N] [--size N] [--threads N] "
                            "[--only raycast|encode] [--scene lidc2|shepp-logan] "
                            "[--budget B] [--data DIR]\n");
            return 1;
        }
        i++;
    }
    if (p.reps < 1 || p.reps > MAX_REPS - 1 || p.size < 1 || p.size > 8192 || p.threads < 0 ||
        p.threads > 256 || p.only < 0 || !(p.budget >= 0.0 && p.budget <= 65535.0)) {
        fprintf(stderr, "gencost: --reps 1..%d, --size 1..8192, --threads 0..256, "
                        "--only raycast or encode, --budget 0..65535\n", MAX_REPS - 1);
        return 1;
    }
    printf("| scene | encode | process | size | pairs | supersegments | raycast wall ms | "
           "encode wall ms | "
           "raycast CPU ms | encode CPU ms | overhead wall (quartiles) | "
           "overhead CPU (quartiles) | load before | "
           "load after |\n");
    printf("| --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- "
           "| --- |\n");
    snprintf(path, sizeof path, "%s/lidc2.nrrd", data);
    if (only_scene && strcmp(only_scene, "lidc2") != 0) {
        /* not asked for */
    } else if ((f = fopen(path, "rb")) != NULL) {
        fclose(f);
        for (p.fresh = 1; p.fresh >= 0; p.fresh--)
            if (scene("lidc2", path, "ct-bone", &p) != 0)
                rc = 1;
    } else {
        fprintf(stderr, "gencost: %s absent, lidc2 skipped\n", path);
    }
    for (p.fresh = 1; p.fresh >= 0 && (!only_scene || strcmp(only_scene, "shepp-logan") == 0);
         p.fresh--)
        if (scene("shepp-logan", "phantom:shepp-logan", "phantom", &p) != 0)
            rc = 1;
    return rc;
}
