/* cli.c — shared flag parsing, errors and JSON output of the vdi tool. */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include <unistd.h>

void cli_camera_defaults(cli_camera *c)
{
    memset(c, 0, sizeof *c);
    c->width = 512;
    c->height = 512;
    vdi_orbit_defaults(&c->orbit);
}

int cli_parse_double(const char *s, double *out)
{
    char *end;
    double v;
    if (!s || !*s)
        return 0;
    errno = 0;
    v = strtod(s, &end);
    if (*end || errno == ERANGE || !isfinite(v))
        return 0;
    *out = v;
    return 1;
}

int cli_parse_int(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v;
    if (!s || !*s)
        return 0;
    errno = 0;
    v = strtol(s, &end, 10);
    if (*end || errno == ERANGE || v < lo || v > hi)
        return 0;
    *out = v;
    return 1;
}

int cli_parse_size(const char *s, uint32_t *w, uint32_t *h)
{
    char buf[64], *x;
    long a, b;
    if (!s || strlen(s) >= sizeof buf)
        return 0;
    strcpy(buf, s);
    x = strchr(buf, 'x');
    if (!x)
        return 0;
    *x = '\0';
    if (!cli_parse_int(buf, 1, 65536, &a) || !cli_parse_int(x + 1, 1, 65536, &b))
        return 0;
    *w = (uint32_t)a;
    *h = (uint32_t)b;
    return 1;
}

int cli_parse_rgb(const char *s, uint8_t rgb[3])
{
    char buf[64], *p, *q;
    long v[3];
    int i;
    if (!s || strlen(s) >= sizeof buf)
        return 0;
    strcpy(buf, s);
    p = buf;
    for (i = 0; i < 3; i++) {
        q = strchr(p, ',');
        if (i < 2) {
            if (!q)
                return 0;
            *q = '\0';
        } else if (q) {
            return 0;
        }
        if (!cli_parse_int(p, 0, 255, &v[i]))
            return 0;
        p = q ? q + 1 : p;
    }
    for (i = 0; i < 3; i++)
        rgb[i] = (uint8_t)v[i];
    return 1;
}

const char *cli_value(int argc, char **argv, int *i)
{
    if (*i + 1 >= argc) {
        fprintf(stderr, "vdi: %s needs a value\n", argv[*i]);
        return NULL;
    }
    (*i)++;
    return argv[*i];
}

static int parse_axis(const char *s, vdi_axis *a)
{
    static const struct { const char *name; vdi_axis axis; } axes[] = {
        { "x", VDI_AXIS_X }, { "y", VDI_AXIS_Y }, { "z", VDI_AXIS_Z },
        { "-x", VDI_AXIS_NEG_X }, { "-y", VDI_AXIS_NEG_Y }, { "-z", VDI_AXIS_NEG_Z },
    };
    size_t k;
    for (k = 0; k < sizeof axes / sizeof axes[0]; k++)
        if (strcmp(s, axes[k].name) == 0) {
            *a = axes[k].axis;
            return 1;
        }
    return 0;
}

int cli_camera_flag(cli_camera *c, int argc, char **argv, int *i)
{
    const char *f = argv[*i], *v;
    double *target = NULL;

    if (strcmp(f, "--ortho") == 0) {
        c->orbit.ortho = 1;
        return 1;
    }
    if (strcmp(f, "--azimuth") == 0) target = &c->orbit.azimuth_deg;
    else if (strcmp(f, "--elevation") == 0) target = &c->orbit.elevation_deg;
    else if (strcmp(f, "--distance") == 0) target = &c->orbit.distance;
    else if (strcmp(f, "--fov") == 0) target = &c->orbit.fov_deg;
    else if (strcmp(f, "--orbit") == 0) target = &c->orbit.orbit_deg;
    else if (strcmp(f, "--size") != 0 && strcmp(f, "--up") != 0)
        return 0;

    v = cli_value(argc, argv, i);
    if (!v)
        return -1;
    if (strcmp(f, "--size") == 0) {
        if (!cli_parse_size(v, &c->width, &c->height)) {
            fprintf(stderr, "vdi: --size wants WxH (1..65536 each), got '%s'\n", v);
            return -1;
        }
        c->size_given = 1;
        return 1;
    }
    if (strcmp(f, "--up") == 0) {
        if (!parse_axis(v, &c->orbit.up)) {
            fprintf(stderr, "vdi: --up wants x, y, z, -x, -y or -z, got '%s'\n", v);
            return -1;
        }
        return 1;
    }
    if (!cli_parse_double(v, target)) {
        fprintf(stderr, "vdi: %s wants a number, got '%s'\n", f, v);
        return -1;
    }
    if (target == &c->orbit.orbit_deg)
        c->orbit_given = 1;
    if (target == &c->orbit.distance && !(c->orbit.distance > 0.0)) {
        fprintf(stderr, "vdi: --distance must be > 0\n");
        return -1;
    }
    if (target == &c->orbit.fov_deg && !(c->orbit.fov_deg > 0.0 && c->orbit.fov_deg < 180.0)) {
        fprintf(stderr, "vdi: --fov must be in (0, 180)\n");
        return -1;
    }
    return 1;
}

int cli_error(int code, const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "vdi %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return code;
}

int cli_read_file(const char *path, unsigned char **data, size_t *size)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf = NULL;
    size_t cap = 0, len = 0;
    if (!f)
        return -1;
    for (;;) {
        size_t n;
        if (len == cap) {
            size_t ncap = cap ? cap * 2 : 65536;
            unsigned char *nb;
            if (ncap < cap) {
                free(buf);
                fclose(f);
                return -1;
            }
            nb = (unsigned char *)realloc(buf, ncap);
            if (!nb) {
                free(buf);
                fclose(f);
                return -1;
            }
            buf = nb;
            cap = ncap;
        }
        n = fread(buf + len, 1, cap - len, f);
        len += n;
        if (n == 0)
            break;
    }
    if (ferror(f)) {
        free(buf);
        fclose(f);
        return -1;
    }
    fclose(f);
    *data = buf;
    *size = len;
    return 0;
}

double cli_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double cli_median(double *v, int n)
{
    if (n <= 0)
        return 0.0;
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int cli_stderr_is_tty(void)
{
    return isatty(2);
}

/* ---- JSON -------------------------------------------------------------- */

static sigset_t commit_old;

void cli_commit_begin(void)
{
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    sigprocmask(SIG_BLOCK, &set, &commit_old);
}

void cli_commit_end(void)
{
    sigprocmask(SIG_SETMASK, &commit_old, NULL);
}

int cli_stage_name(const char *path, char *buf, size_t cap)
{
    int n = snprintf(buf, cap, "%s.stage-%ld", path, (long)getpid());
    return n < 0 || (size_t)n >= cap ? -1 : 0;
}

int cli_stage_commit(const char *stage, const char *path)
{
    struct stat st;
    if (stat(path, &st) == 0 && S_ISREG(st.st_mode))
        (void)chmod(stage, st.st_mode & 07777);
    if (rename(stage, path) != 0) {
        remove(stage);
        return -1;
    }
    return 0;
}

void cli_print_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '\\')
            fputs("\\\\", f);
        else if (ch == '\n')
            fputs("\\n", f);
        else if (ch == '\r')
            fputs("\\r", f);
        else if (ch == '\t')
            fputs("\\t", f);
        else if (ch < 0x20 || ch == 0x7f)
            fprintf(f, "\\x%02x", ch);
        else if (ch == 0xc2 && (unsigned char)s[1] >= 0x80 && (unsigned char)s[1] <= 0x9f)
            fprintf(f, "\\u%04x", (unsigned char)*++s); /* C1 controls, U+0080..U+009F */
        else
            fputc(ch, f);
    }
}

static void json_key(cli_json *j, const char *key)
{
    if (!j->first)
        fputc(',', j->f);
    j->first = 0;
    if (key)
        fprintf(j->f, "\"%s\":", key);
}

static void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

void cli_json_begin(cli_json *j, FILE *f)
{
    j->f = f;
    j->first = 1;
    j->depth = 1;
    fputc('{', f);
}

void cli_json_num(cli_json *j, const char *key, double v)
{
    json_key(j, key);
    if (!isfinite(v))
        fputs("null", j->f);
    else if (v == floor(v) && fabs(v) < 9e15)
        fprintf(j->f, "%.0f", v);
    else
        fprintf(j->f, "%.6g", v);
}

void cli_json_int(cli_json *j, const char *key, long long v)
{
    json_key(j, key);
    fprintf(j->f, "%lld", v);
}

void cli_json_str(cli_json *j, const char *key, const char *v)
{
    json_key(j, key);
    json_string(j->f, v ? v : "");
}

void cli_json_bool(cli_json *j, const char *key, int v)
{
    json_key(j, key);
    fputs(v ? "true" : "false", j->f);
}

void cli_json_array_begin(cli_json *j, const char *key)
{
    json_key(j, key);
    fputc('[', j->f);
    j->first = 1;
    j->depth++;
}

void cli_json_array_end(cli_json *j)
{
    fputc(']', j->f);
    j->first = 0;
    j->depth--;
}

void cli_json_object_begin(cli_json *j)
{
    json_key(j, NULL);
    fputc('{', j->f);
    j->first = 1;
    j->depth++;
}

void cli_json_object_end(cli_json *j)
{
    fputc('}', j->f);
    j->first = 0;
    j->depth--;
}

void cli_json_end(cli_json *j)
{
    fputs("}\n", j->f);
    fflush(j->f);
}
