/* volume_readers.c — the measurement behind "Volume readers" in
 * spec/rationale.md (#17 item 9): each FILE read by vdi's reader and by the
 * field's library (Teem's nrrdLoad for .nrrd/.nhdr, nifti_clib's
 * nifti_image_read for NIfTI), each in a child process of its own, so that
 * its peak resident memory (wait4's ru_maxrss) and a hang (killed after
 * TIMEOUT s) are its alone; the time is the fastest of REPEAT reads. One markdown row per file: what each reader
 * gave (sizes, value range or the error), its time and its peak memory.
 * Not a test: nothing is asserted. bench/volume_readers.sh writes the files
 * and runs it. */
#define _DEFAULT_SOURCE 1 /* wait4 */
#include "vdi_encoder.h"

#include <nifti2_io.h>
#include <teem/nrrd.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

enum { TIMEOUT = 10, REPEAT = 3 };

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

/* One-line cell text without '|' (markdown). */
static void clean(char *s)
{
    for (; *s; s++)
        if (*s == '|' || *s == '\n')
            *s = *s == '|' ? '/' : ' ';
}

static void read_ours(const char *path, char *out, size_t cap)
{
    vdi_volume *v = NULL;
    vdi_enc_error e;
    if (vdi_volume_load(path, NULL, &v, &e) != VDI_ENC_OK) {
        const char *m = strstr(e.message, ": ");
        snprintf(out, cap, "refused: %s", m ? m + 2 : e.message);
        return;
    }
    snprintf(out, cap, "%ux%ux%u, %g..%g%s", v->dim[0], v->dim[1], v->dim[2], v->vmin, v->vmax,
             v->hu ? ", HU" : "");
    vdi_volume_destroy(v);
}

static void read_teem(const char *path, char *out, size_t cap)
{
    Nrrd *n = nrrdNew();
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    size_t i, count;
    unsigned a;
    int len;
    if (nrrdLoad(n, path, NULL) != 0) {
        char *err = biffGetDone(NRRD);
        char *last = err, *p;
        /* the innermost of biff's lines says what went wrong */
        for (p = err; (p = strchr(p, '\n')) != NULL && p[1]; p++)
            last = p + 1;
        snprintf(out, cap, "refused: %s", last);
        free(err);
        nrrdNuke(n);
        return;
    }
    count = nrrdElementNumber(n);
    for (i = 0; i < count; i++) {
        double d = nrrdDLookup[n->type](n->data, i);
        if (d < lo) lo = d;
        if (d > hi) hi = d;
    }
    len = snprintf(out, cap, "%s ", airEnumStr(nrrdType, n->type));
    for (a = 0; a < n->dim && len > 0 && (size_t)len < cap; a++)
        len += snprintf(out + len, cap - (size_t)len, "%s%zu", a ? "x" : "", n->axis[a].size);
    if (len > 0 && (size_t)len < cap)
        snprintf(out + len, cap - (size_t)len, ", %g..%g (stored order)", lo, hi);
    nrrdNuke(n);
}

static void read_nifti(const char *path, char *out, size_t cap)
{
    nifti_image *im;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    size_t i;
    nifti_set_debug_level(0);
    im = nifti_image_read(path, 1);
    if (!im || !im->data) {
        snprintf(out, cap, "refused (NULL image)");
        if (im)
            nifti_image_free(im);
        return;
    }
    for (i = 0; i < (size_t)im->nvox; i++) {
        double d;
        switch (im->datatype) {
        case DT_UINT8: d = ((unsigned char *)im->data)[i]; break;
        case DT_INT16: d = ((short *)im->data)[i]; break;
        case DT_UINT16: d = ((unsigned short *)im->data)[i]; break;
        case DT_INT32: d = ((int *)im->data)[i]; break;
        case DT_FLOAT32: d = ((float *)im->data)[i]; break;
        case DT_FLOAT64: d = ((double *)im->data)[i]; break;
        default: d = NAN; break;
        }
        if (d < lo) lo = d;
        if (d > hi) hi = d;
    }
    snprintf(out, cap, "%s %lldx%lldx%lld, %g..%g (stored, unscaled), %s", nifti_datatype_string(im->datatype),
             (long long)im->nx, (long long)im->ny, (long long)im->nz, lo, hi,
             im->sform_code > 0 ? "sform" : im->qform_code > 0 ? "qform" : "no orientation");
    nifti_image_free(im);
}

/* Runs one reader in a child; fills cell with "result; ms; peak KiB". */
static void measure(const char *path, int which, char *cell, size_t cap)
{
    int fd[2];
    pid_t pid;
    struct rusage ru;
    int status = 0;
    char res[600] = "";
    ssize_t got;
    double t0 = now_ms(), ms;
    if (pipe(fd) != 0) {
        snprintf(cell, cap, "pipe failed");
        return;
    }
    pid = fork();
    if (pid == 0) {
        char out[600];
        double best = HUGE_VAL;
        int rep;
        close(fd[0]);
        alarm(TIMEOUT);
        for (rep = 0; rep < REPEAT; rep++) {   /* the fastest of REPEAT reads */
            double c0 = now_ms();
            if (which == 0)
                read_ours(path, out, sizeof out);
            else if (which == 1)
                read_teem(path, out, sizeof out);
            else
                read_nifti(path, out, sizeof out);
            if (now_ms() - c0 < best)
                best = now_ms() - c0;
        }
        clean(out);
        dprintf(fd[1], "%s; %.1f ms", out, best);
        _exit(0);
    }
    close(fd[1]);
    got = read(fd[0], res, sizeof res - 1);
    res[got > 0 ? got : 0] = '\0';
    close(fd[0]);
    wait4(pid, &status, 0, &ru);
    ms = now_ms() - t0;
    if (WIFSIGNALED(status))
        snprintf(cell, cap, "%s after %.0f ms (%s); %ld KiB",
                 WTERMSIG(status) == SIGALRM ? "hangs: killed" : "crashed", ms,
                 strsignal(WTERMSIG(status)), ru.ru_maxrss);
    else
        snprintf(cell, cap, "%s; %ld KiB", res, ru.ru_maxrss);
}

static void row(const char *label, const char *path)
{
    char a[800], b[800];
    int nrrd = ends_with(path, ".nrrd") || ends_with(path, ".nhdr");
    measure(path, 0, a, sizeof a);
    measure(path, nrrd ? 1 : 2, b, sizeof b);
    printf("| %s | %s | %s: %s |\n", label, a, nrrd ? "Teem" : "nifti_clib", b);
    fflush(stdout);
}

/* volume_readers FILE...: one row each; volume_readers -: rows of
 * "LABEL<tab>FILE" from stdin. */
int main(int argc, char **argv)
{
    int i;
    if (argc < 2) {
        fprintf(stderr, "usage: volume_readers FILE... | volume_readers - <LABEL-TAB-FILE lines\n");
        return 2;
    }
    printf("| file | vdi's reader: result; time; peak RSS | the field's library: result; time; "
           "peak RSS |\n| --- | --- | --- |\n");
    if (strcmp(argv[1], "-") == 0) {
        char line[2048];
        while (fgets(line, sizeof line, stdin)) {
            char *tab = strchr(line, '\t'), *nl = strchr(line, '\n');
            if (nl)
                *nl = '\0';
            if (!tab)
                continue;
            *tab = '\0';
            row(line, tab + 1);
        }
        return 0;
    }
    for (i = 1; i < argc; i++)
        row(argv[i], argv[i]);
    return 0;
}
