/* cli.h — what every `vdi` subcommand shares: flag parsing for the camera
 * and volume flags of ../shared/CLI.md, exit codes, and a JSON writer that
 * never prints NaN or Infinity. */
#ifndef VDI_CLI_H
#define VDI_CLI_H

#include <stdint.h>
#include <stdio.h>
#include "vdi.h"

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

/* Value of a flag that takes one: argv[*i + 1], advancing *i. Prints a
 * usage error and returns NULL when missing. */
const char *cli_value(int argc, char **argv, int *i);

int cli_parse_size(const char *s, uint32_t *w, uint32_t *h);
int cli_parse_double(const char *s, double *out);
int cli_parse_int(const char *s, long lo, long hi, long *out);
/* "R,G,B" with components 0..255. */
int cli_parse_rgb(const char *s, uint8_t rgb[3]);

/* Prints "vdi CMD: message" on stderr; returns code. */
int cli_error(int code, const char *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Reads a whole file into memory (malloc'd). 0 on success. */
int cli_read_file(const char *path, unsigned char **data, size_t *size);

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
void cli_json_end(cli_json *j);

/* The subcommands (one file each). */
int cmd_encode(int argc, char **argv);
int cmd_raycast(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_info(int argc, char **argv);
int cmd_validate(int argc, char **argv);
int cmd_diff(int argc, char **argv);
int cmd_bench(int argc, char **argv);

#endif
