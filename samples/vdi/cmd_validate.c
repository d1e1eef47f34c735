/* cmd_validate.c — `vdi validate FILE.vdi` (../shared/CLI.md): parse and
 * check every rule of spec/vdi-format.md; prints `valid`, or
 * `invalid: RULE-ID message` and exits 2. */
#include "cli.h"

#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vdi validate FILE.vdi\n\n"
            "Checks a .vdi file against every rule of spec/vdi-format.md (framing,\n"
            "CRCs, header, tiles, compression, supersegment lists, metadata) under\n"
            "the default reader limits. Prints 'valid' and exits 0, or prints\n"
            "'invalid: R-xxxx message' naming the first rule broken and exits 2.\n");
}

int cmd_validate(int argc, char **argv)
{
    const char *path = NULL;
    unsigned char *data;
    size_t size;
    vdi_error err;
    vdi_result r;
    int i;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return CLI_OK;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            cli_error(CLI_USAGE, "validate", "unknown flag '%s'", argv[i]);
            usage(stderr);
            return CLI_USAGE;
        } else if (!path) {
            path = argv[i];
        } else {
            cli_error(CLI_USAGE, "validate", "too many arguments ('%s')", argv[i]);
            usage(stderr);
            return CLI_USAGE;
        }
    }
    if (!path) {
        cli_error(CLI_USAGE, "validate", "needs a .vdi file");
        usage(stderr);
        return CLI_USAGE;
    }
    if (cli_read_file(path, &data, &size) != 0)
        return cli_error(CLI_FAIL, "validate", "%s: cannot read the file", path);
    r = vdi_validate_memory(data, size, NULL, &err);
    free(data);
    if (r == VDI_OK) {
        printf("valid\n");
        return CLI_OK;
    }
    if (err.rule[0]) {
        printf("invalid: %s %s\n", err.rule, err.message);
        return cli_error(CLI_FAIL, "validate", "%s: %s %s", path, err.rule, err.message);
    }
    /* No rule: the file could not be checked (out of memory, I/O). */
    printf("invalid: %s %s\n", vdi_result_string(r), err.message);
    return cli_error(CLI_FAIL, "validate", "%s: %s: %s", path, vdi_result_string(r),
                     err.message);
}
