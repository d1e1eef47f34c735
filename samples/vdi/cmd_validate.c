/* cmd_validate.c — `vdi validate FILE.vdi... [--json] [reader-limit flags]`
 * (../shared/CLI.md): parse and check every rule of spec/vdi-format.md in
 * each file; prints `valid`, or `invalid: RULE-ID message` (with `FILE: `
 * first when there are several files); exit 2 when any file is invalid. */
#include "cli.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vdi validate FILE.vdi... [--json] [reader limits]\n\n"
            "Checks each .vdi file against every rule of spec/vdi-format.md (framing,\n"
            "CRCs, header, tiles, compression, supersegment lists, metadata) under\n"
            "the reader limits (default: spec section 12). Prints 'valid', or\n"
            "'invalid: R-xxxx message' naming the first rule broken, for each file\n"
            "('FILE: ' first when there are several); exits 0 when every file is\n"
            "valid, 2 when any is not. FILE '-' reads stdin.\n"
            "  --json   one JSON object: valid (all files), files [{file, valid,\n"
            "           rule, result, message}]\n");
    fputs(cli_limit_usage, f);
}

/* One file: 1 valid, 0 invalid; err and r say why. */
static int check(const char *path, const vdi_read_options *opt, vdi_error *err,
                 vdi_result *r, int *io_errno)
{
    unsigned char *data;
    size_t size;
    memset(err, 0, sizeof *err);
    *io_errno = 0;
    if (cli_read_file(path, &data, &size) != 0) {
        *io_errno = errno;
        *r = VDI_ERR_IO;
        snprintf(err->message, sizeof err->message, "%s", strerror(errno));
        return 0;
    }
    *r = vdi_validate_memory(data, size, opt, err);
    free(data);
    return *r == VDI_OK;
}

int cmd_validate(int argc, char **argv)
{
    vdi_read_options opt;
    int json = 0, i, c, k, nfiles = 0, bad = 0;
    const char **files;
    cli_json j;

    memset(&opt, 0, sizeof opt);
    files = (const char **)malloc((size_t)argc * sizeof *files);
    if (!files)
        return cli_error(CLI_FAIL, "validate", "out of memory");
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            free(files);
            return CLI_OK;
        } else if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if ((c = cli_limit_flag(&opt.limits, argc, argv, &i)) != 0) {
            if (c < 0) {
                free(files);
                return CLI_USAGE;
            }
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            free(files);
            return cli_error(CLI_USAGE, "validate", "unknown flag '%s'", argv[i]);
        } else {
            files[nfiles++] = argv[i];
        }
    }
    if (!nfiles) {
        free(files);
        return cli_error(CLI_USAGE, "validate", "needs a .vdi file");
    }
    if (json) {
        cli_json_begin(&j, stdout);
        cli_json_array_begin(&j, "files");
    }
    for (k = 0; k < nfiles; k++) {
        const char *path = files[k];
        vdi_error err;
        vdi_result r;
        int io, ok;
        ok = check(path, &opt, &err, &r, &io);
        bad += !ok;
        if (json) {
            cli_json_object_begin(&j);
            cli_json_str(&j, "file", path);
            cli_json_bool(&j, "valid", ok);
            if (!ok) {
                cli_json_str(&j, "rule", err.rule);
                cli_json_str(&j, "result", vdi_result_string(r));
                cli_json_str(&j, "message", err.message);
            }
            cli_json_object_end(&j);
        } else if (ok) {
            if (nfiles > 1)
                printf("%s: ", path);
            printf("valid\n");
        } else {
            /* No rule: the file could not be checked (I/O, out of memory). */
            const char *what = err.rule[0] ? err.rule : vdi_result_string(r);
            if (nfiles > 1)
                printf("%s: ", path);
            if (io)
                printf("invalid: %s\n", err.message);
            else
                printf("invalid: %s %s\n", what, err.message);
        }
        if (!ok) {
            if (io)
                cli_error(CLI_FAIL, "validate", "%s: %s", path, err.message);
            else
                cli_error(CLI_FAIL, "validate", "%s: %s %s", path,
                          err.rule[0] ? err.rule : vdi_result_string(r), err.message);
        }
    }
    if (json) {
        cli_json_array_end(&j);
        cli_json_bool(&j, "valid", bad == 0);
        cli_json_int(&j, "invalid_files", bad);
        cli_json_end(&j);
    }
    free(files);
    return bad ? CLI_FAIL : CLI_OK;
}
