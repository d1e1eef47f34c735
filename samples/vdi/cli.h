/* cli.h — what every `vdi` subcommand shares: flag parsing for the camera
 * and volume flags of ../shared/CLI.md, exit codes, and a JSON writer that
 * never prints NaN or Infinity. */
#ifndef VDI_CLI_H
#define VDI_CLI_H

#include <stdint.h>
#include <stdio.h>
#include "vdi.h"
#include "vdi_image.h"

#define CLI_OK 0
#define CLI_USAGE 1   /* a usage error */
#define CLI_FAIL 2    /* bad input data or a failed operation */

/* The camera flags: --size --azimuth --elevation --distance --fov --ortho
 * --up --orbit. */
typedef struct cli_camera {
    uint32_t width, height;   /* default 512 x 512 */
    vdi_orbit orbit;          /* vdi_orbit_defaults() */
    int size_given;
    int orbit_given;
} cli_camera;

void cli_camera_defaults(cli_camera *c);

/* Tries to consume argv[*i] (and its value) as a camera flag. Returns 1 if
 * consumed, 0 if not a camera flag, -1 on a bad value (message printed). */
int cli_camera_flag(cli_camera *c, int argc, char **argv, int *i);

/* The subcommand being run (main.c sets it): names it in the messages of
 * the shared flag parsers. */
extern const char *cli_command;

/* `--flag=value` as `--flag value`: a new argv (argv[argc] NULL) of every
 * argument with each "--name=value" split at its first '='; *out_argc is
 * its length. NULL when out of memory. Free with free(). */
char **cli_split_flags(int argc, char **argv, int *out_argc);

/* Value of a flag that takes one: argv[*i + 1], advancing *i. Prints a
 * usage error and returns NULL when missing. */
const char *cli_value(int argc, char **argv, int *i);

int cli_parse_size(const char *s, uint32_t *w, uint32_t *h);
int cli_parse_double(const char *s, double *out);
int cli_parse_int(const char *s, long lo, long hi, long *out);
/* "R,G,B" with components 0..255. */
int cli_parse_rgb(const char *s, uint8_t rgb[3]);

/* Prints "vdi CMD: message" on stderr; returns code. A usage error
 * (CLI_USAGE) adds "; see vdi CMD --help" on the same line: it is the
 * whole of a usage error's output (CLI.md: at most two lines, stderr). */
int cli_error(int code, const char *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Reads a whole file into memory (malloc'd); "-" reads stdin. 0 on
 * success; -1 with errno set (EISDIR for a directory) otherwise. */
int cli_read_file(const char *path, unsigned char **data, size_t *size);

/* "vdi CMD: PATH: errno's words" (strerror(errno)); returns CLI_FAIL. */
int cli_io_error(const char *cmd, const char *path);

/* Checks that an input path can be opened for reading and is not a
 * directory, before a slow step starts: 0, or the error printed and
 * CLI_FAIL returned. "-" (stdin) passes. */
int cli_check_input(const char *cmd, const char *path);

/* Writers of the tool's outputs (output.c): "-" writes to stdout, any other path
 * through a temporary file renamed on success (vdi_png_write,
 * vdi_write_path). *bytes (may be NULL) gets the bytes written. */
vdi_img_result cli_png_write(const char *path, const vdi_rgb8 *img);
/* A PNG input: "-" reads stdin; a directory is EISDIR. */
vdi_img_result cli_png_read(const char *path, vdi_rgb8 *img);
vdi_result cli_vdi_write(const vdi_image *img, const char *path, uint64_t *bytes,
                         vdi_error *err);
/* The reason of a failed image call: errno's words for VDI_IMG_ERR_IO. */
const char *cli_img_message(vdi_img_result r);

/* The reader-limit flags (vdi_limits): --max-width N, --max-height N,
 * --max-per-list N, --max-supersegments N, --max-unpacked-bytes N,
 * --max-meta-bytes N, --max-pixels N, --max-inflate-ratio N, --max-chunks N
 * (N a number or "max"), and
 * --max-all (every limit at its largest value). Same returns as
 * cli_camera_flag. */
int cli_limit_flag(vdi_limits *lim, int argc, char **argv, int *i);
/* The lines of usage text that describe them. */
extern const char cli_limit_usage[];

/* A progress bar on stderr (show only when cli_stderr_is_tty()):
 * "vdi CMD: [#####    ]  42%", redrawn when the percentage changes;
 * cli_progress_end ends its line. show has the signature of the
 * encoder's progress callback (user: the cli_progress). */
typedef struct cli_progress {
    int last;            /* the percentage shown; start at -1 */
    const char *cmd;
} cli_progress;
void cli_progress_show(void *user, double fraction);
void cli_progress_end(cli_progress *p);

/* Milliseconds from a monotonic clock. */
double cli_now_ms(void);
/* Median of n values (sorts in place). */
double cli_median(double *v, int n);

/* True when stderr is a terminal (progress is shown only then). */
int cli_stderr_is_tty(void);

/* JSON: one object on stdout. Keys are written in call order. */
/* Writing outputs (#16): a command computes everything first, then commits
 * its outputs between cli_commit_begin() and cli_commit_end(). Begin holds
 * SIGINT, SIGTERM and SIGHUP, so that none of them can leave a temporary
 * or staged file behind; end releases them (a held signal then ends the
 * process, after the outputs are in place). A command with two outputs
 * writes the first to a staged name beside it (cli_stage_name), writes the
 * second, and only then renames the first into place (cli_stage_commit), so
 * a failure leaves every existing output as it was. SIGKILL can leave a
 * complete or partial OUT.xxxxxx, OUT.tmp.xxxxxx or OUT.stage-PID beside
 * the output, never a changed output. */
void cli_commit_begin(void);
void cli_commit_end(void);
/* path + ".stage-PID" into buf; 0 on success. */
int cli_stage_name(const char *path, char *buf, size_t cap);
/* Renames stage over path, with the mode of path when it exists; 0 on
 * success (the stage is removed on failure). */
int cli_stage_commit(const char *stage, const char *path);

/* Prints text from a file for a terminal: every control character (C0, DEL
 * and the C1 range U+0080..U+009F, which holds the 8-bit CSI) and `\` as a
 * backslash escape (\n, \r, \t, \\, \xHH, \u00HH); everything else as is
 * (the text is UTF-8, spec §11.2). */
void cli_print_text(FILE *f, const char *s);

typedef struct cli_json {
    FILE *f;
    int first;
    int depth;
} cli_json;
void cli_json_begin(cli_json *j, FILE *f);
void cli_json_num(cli_json *j, const char *key, double v);   /* NaN/Inf -> null */
void cli_json_int(cli_json *j, const char *key, long long v);
void cli_json_str(cli_json *j, const char *key, const char *v);
void cli_json_bool(cli_json *j, const char *key, int v);
/* Arrays of objects: cli_json_array_begin(j, "chunks"); then for each item
 * cli_json_object_begin(j); ... cli_json_object_end(j); then array_end. */
void cli_json_array_begin(cli_json *j, const char *key);
void cli_json_array_end(cli_json *j);
void cli_json_object_begin(cli_json *j);
void cli_json_object_end(cli_json *j);
/* A member that is an object: "key":{...} (end with cli_json_object_end). */
void cli_json_object_key(cli_json *j, const char *key);
/* A number with every digit a double needs (%.17g; NaN/Inf -> null), and
 * "key":[v0,...] of n such numbers. */
void cli_json_exact(cli_json *j, const char *key, double v);
void cli_json_num_array(cli_json *j, const char *key, const double *v, int n);
void cli_json_end(cli_json *j);

/* The subcommands (one file each). */
int cmd_encode(int argc, char **argv);
int cmd_raycast(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_info(int argc, char **argv);
int cmd_validate(int argc, char **argv);
int cmd_dump(int argc, char **argv);
int cmd_diff(int argc, char **argv);
int cmd_merge(int argc, char **argv);
int cmd_bench(int argc, char **argv);

#endif
