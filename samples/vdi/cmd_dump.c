/* cmd_dump.c — `vdi dump FILE.vdi [reader-limit flags]` (../shared/CLI.md):
 * the canonical text dump of spec/conformance/README.md on stdout, so that
 * a conformance tester can diff two implementations. The file is validated
 * first: an invalid file exits 2 with its rule, and prints nothing. */
#include "cli.h"
#include "dump.h"

#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vdi dump FILE.vdi [reader limits]\n\n"
            "Prints the canonical text dump of spec/conformance/README.md: the header\n"
            "fields, the metadata and every non-empty list's codes, one line each.\n"
            "Two conforming readers print the same bytes for the same file. FILE '-'\n"
            "reads stdin. A file that breaks a rule prints nothing and exits 2.\n");
    fputs(cli_limit_usage, f);
}

int cmd_dump(int argc, char **argv)
{
    const char *path = NULL;
    vdi_read_options opt;
    unsigned char *data;
    size_t size;
    vdi_image *img = NULL;
    vdi_error err;
    vdi_result r;
    int i, c;

    memset(&opt, 0, sizeof opt);
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return CLI_OK;
        } else if ((c = cli_limit_flag(&opt.limits, argc, argv, &i)) != 0) {
            if (c < 0)
                return CLI_USAGE;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            return cli_error(CLI_USAGE, "dump", "unknown flag '%s'", argv[i]);
        } else if (!path) {
            path = argv[i];
        } else {
            return cli_error(CLI_USAGE, "dump", "too many arguments ('%s')", argv[i]);
        }
    }
    if (!path)
        return cli_error(CLI_USAGE, "dump", "needs a .vdi file");
    if (cli_read_file(path, &data, &size) != 0)
        return cli_io_error("dump", path);
    memset(&err, 0, sizeof err);
    r = vdi_validate_memory(data, size, &opt, &err);
    if (r == VDI_OK)
        r = vdi_read_memory(data, size, &opt, &img, &err);
    free(data);
    if (r != VDI_OK)
        return cli_error(CLI_FAIL, "dump", "%s: %s %s", path,
                         err.rule[0] ? err.rule : vdi_result_string(r), err.message);
    dump_image(img, stdout);
    vdi_image_destroy(img);
    if (fflush(stdout) != 0)
        return cli_io_error("dump", "stdout");
    return CLI_OK;
}
