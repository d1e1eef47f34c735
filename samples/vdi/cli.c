/* cli.c — shared flag parsing, errors and JSON output of the vdi tool. */
#include "cli.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

const char *cli_command = "";

char **cli_split_flags(int argc, char **argv, int *out_argc)
{
    char **out = (char **)malloc(((size_t)argc * 2 + 1) * sizeof *out);
    int i, n = 0;
    if (!out)
        return NULL;
    for (i = 0; i < argc; i++) {
        char *eq = strncmp(argv[i], "--", 2) == 0 ? strchr(argv[i], '=') : NULL;
        if (eq && eq > argv[i] + 2) {
            /* The name is cut off in place; the value follows it. */
            *eq = '\0';
            out[n++] = argv[i];
            out[n++] = eq + 1;
        } else {
            out[n++] = argv[i];
        }
    }
    out[n] = NULL;
    *out_argc = n;
    return out;
}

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
        cli_error(CLI_USAGE, cli_command, "%s needs a value", argv[*i]);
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
            cli_error(CLI_USAGE, cli_command, "--size wants WxH (1..65536 each), got '%s'", v);
            return -1;
        }
        c->size_given = 1;
        return 1;
    }
    if (strcmp(f, "--up") == 0) {
        if (!parse_axis(v, &c->orbit.up)) {
            cli_error(CLI_USAGE, cli_command, "--up wants x, y, z, -x, -y or -z, got '%s'", v);
            return -1;
        }
        return 1;
    }
    if (!cli_parse_double(v, target)) {
        cli_error(CLI_USAGE, cli_command, "%s wants a number, got '%s'", f, v);
        return -1;
    }
    if (target == &c->orbit.orbit_deg)
        c->orbit_given = 1;
    if (target == &c->orbit.distance && !(c->orbit.distance > 0.0)) {
        cli_error(CLI_USAGE, cli_command, "--distance must be > 0");
        return -1;
    }
    if (target == &c->orbit.fov_deg && !(c->orbit.fov_deg > 0.0 && c->orbit.fov_deg < 180.0)) {
        cli_error(CLI_USAGE, cli_command, "--fov must be in (0, 180)");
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
    if (code == CLI_USAGE)
        fprintf(stderr, "; see vdi %s --help", cmd);
    fputc('\n', stderr);
    return code;
}

int cli_io_error(const char *cmd, const char *path)
{
    return cli_error(CLI_FAIL, cmd, "%s: %s", path, strerror(errno));
}

int cli_check_input(const char *cmd, const char *path)
{
    struct stat st;
    int fd, e;
    if (strcmp(path, "-") == 0)
        return 0;
    fd = open(path, O_RDONLY);
    if (fd < 0)
        return cli_io_error(cmd, path);
    e = fstat(fd, &st) != 0 ? errno : S_ISDIR(st.st_mode) ? EISDIR : 0;
    close(fd);
    errno = e;
    return e ? cli_io_error(cmd, path) : 0;
}

/* ---- reader limits ----------------------------------------------------- */

const char cli_limit_usage[] =
    "reader limits (spec section 12; N is a number or 'max'):\n"
    "  --max-width N  --max-height N  --max-pixels N  --max-per-list N\n"
    "  --max-supersegments N  --max-unpacked-bytes N  --max-meta-bytes N\n"
    "  --max-inflate-ratio N  --max-chunks N\n"
    "  --max-all        every limit at its largest value\n";

int cli_limit_flag(vdi_limits *lim, int argc, char **argv, int *i)
{
    static const struct { const char *flag; int wide; size_t off; } flags[] = {
        { "--max-width", 0, offsetof(vdi_limits, max_width) },
        { "--max-height", 0, offsetof(vdi_limits, max_height) },
        { "--max-per-list", 0, offsetof(vdi_limits, max_per_list) },
        { "--max-supersegments", 1, offsetof(vdi_limits, max_supersegments) },
        { "--max-unpacked-bytes", 1, offsetof(vdi_limits, max_unpacked_bytes) },
        { "--max-meta-bytes", 0, offsetof(vdi_limits, max_meta_bytes) },
        { "--max-pixels", 1, offsetof(vdi_limits, max_pixels) },
        { "--max-inflate-ratio", 0, offsetof(vdi_limits, max_inflate_ratio) },
        { "--max-chunks", 0, offsetof(vdi_limits, max_chunks) },
    };
    const char *v;
    size_t k;
    if (strcmp(argv[*i], "--max-all") == 0) {
        for (k = 0; k < sizeof flags / sizeof flags[0]; k++) {
            char *field = (char *)lim + flags[k].off;
            if (flags[k].wide)
                *(uint64_t *)(void *)field = UINT64_MAX;
            else
                *(uint32_t *)(void *)field = UINT32_MAX;
        }
        return 1;
    }
    for (k = 0; k < sizeof flags / sizeof flags[0]; k++)
        if (strcmp(argv[*i], flags[k].flag) == 0)
            break;
    if (k == sizeof flags / sizeof flags[0])
        return 0;
    if (!(v = cli_value(argc, argv, i)))
        return -1;
    {
        char *field = (char *)lim + flags[k].off, *end;
        uint64_t top = flags[k].wide ? UINT64_MAX : UINT32_MAX;
        unsigned long long n;
        errno = 0;
        n = strcmp(v, "max") == 0 ? top : strtoull(v, &end, 10);
        if (strcmp(v, "max") != 0 && (v[0] < '0' || v[0] > '9' || *end || errno == ERANGE ||
                                      n == 0 || n > top)) {
            cli_error(CLI_USAGE, cli_command, "%s wants 1..%llu or max, got '%s'",
                      flags[k].flag, (unsigned long long)top, v);
            return -1;
        }
        if (flags[k].wide)
            *(uint64_t *)(void *)field = (uint64_t)n;
        else
            *(uint32_t *)(void *)field = (uint32_t)n;
    }
    return 1;
}

/* ---- progress ---------------------------------------------------------- */

void cli_progress_show(void *user, double fraction)
{
    cli_progress *p = (cli_progress *)user;
    int pct = (int)(fraction * 100.0), bars, i;
    char bar[26];
    pct = pct < 0 ? 0 : pct > 100 ? 100 : pct;
    if (pct == p->last)
        return;
    p->last = pct;
    bars = pct / 4;
    for (i = 0; i < 25; i++)
        bar[i] = i < bars ? '#' : ' ';
    bar[25] = '\0';
    fprintf(stderr, "\rvdi %s: [%s] %3d%%", p->cmd, bar, pct);
    fflush(stderr);
}

void cli_progress_end(cli_progress *p)
{
    if (p->last >= 0)
        fputc('\n', stderr);
    p->last = -1;
}

int cli_read_file(const char *path, unsigned char **data, size_t *size)
{
    int is_stdin = strcmp(path, "-") == 0, e;
    FILE *f = is_stdin ? stdin : fopen(path, "rb");
    unsigned char *buf = NULL;
    size_t cap = 0, len = 0;
    struct stat st;
    if (!f)
        return -1;
    if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
        if (!is_stdin)
            fclose(f);
        errno = EISDIR;
        return -1;
    }
    errno = 0;
    for (;;) {
        size_t n;
        if (len == cap) {
            size_t ncap = cap ? cap * 2 : 65536;
            unsigned char *nb;
            if (ncap < cap || !(nb = (unsigned char *)realloc(buf, ncap))) {
                free(buf);
                if (!is_stdin)
                    fclose(f);
                errno = ENOMEM;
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
    e = errno;
    if (ferror(f)) {
        free(buf);
        if (!is_stdin)
            fclose(f);
        errno = e ? e : EIO;
        return -1;
    }
    if (!is_stdin)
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

static void json_key(cli_json *j, const char *key)
{
    if (!j->first)
        fputc(',', j->f);
    j->first = 0;
    if (key) {
        json_string(j->f, key);
        fputc(':', j->f);
    }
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

void cli_json_object_key(cli_json *j, const char *key)
{
    json_key(j, key);
    fputc('{', j->f);
    j->first = 1;
    j->depth++;
}

void cli_json_num_array(cli_json *j, const char *key, const double *v, int n)
{
    int k;
    cli_json_array_begin(j, key);
    for (k = 0; k < n; k++)
        cli_json_exact(j, NULL, v[k]);
    cli_json_array_end(j);
}

void cli_json_exact(cli_json *j, const char *key, double v)
{
    /* %.17g: a value read back from the JSON is the file's to the last bit. */
    json_key(j, key);
    if (isfinite(v))
        fprintf(j->f, "%.17g", v);
    else
        fputs("null", j->f);
}

void cli_json_end(cli_json *j)
{
    fputs("}\n", j->f);
    fflush(j->f);
}
