/* main.c — `vdi`, the command-line tool (contract: ../shared/CLI.md). */
#include "cli.h"

#include <stdlib.h>
#include <string.h>

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} commands[] = {
    { "encode", cmd_encode, "raycast a volume once and write the VDI of that view" },
    { "raycast", cmd_raycast, "the ground-truth raycast, with no VDI output" },
    { "render", cmd_render, "draw a VDI with the GLES2, OSMesa or CPU backend" },
    { "info", cmd_info, "describe a .vdi file" },
    { "validate", cmd_validate, "check .vdi files against spec/vdi-format.md" },
    { "dump", cmd_dump, "the canonical text dump of a .vdi file (spec/conformance)" },
    { "merge", cmd_merge, "merge partial VDIs of disjoint bricks into one VDI" },
    { "diff", cmd_diff, "RMSE, PSNR, SSIM and max error of two PNG images" },
    { "bench", cmd_bench, "the error-against-run-time report" },
};

static void usage(FILE *f)
{
    size_t i;
    fprintf(f, "usage: vdi COMMAND [ARGS]   (vdi COMMAND --help for each)\n\n");
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-9s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n  vdi --version   prints the version\n");
}

/* A usage error of `vdi` itself: two lines on stderr (CLI.md). */
static int usage_error(const char *what)
{
    size_t i;
    fprintf(stderr, "vdi: %s; commands:", what);
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(stderr, " %s", commands[i].name);
    fprintf(stderr, "\nsee vdi --help\n");
    return CLI_USAGE;
}

int main(int argc, char **argv)
{
    size_t i;
    char **args;
    int rc;
    if (argc < 2)
        return usage_error("no command");
    if (strcmp(argv[1], "--version") == 0) {
        printf("vdi %s (format %d.%d)\n", VDI_VERSION_STRING, VDI_VERSION_MAJOR,
               VDI_VERSION_MINOR);
        return CLI_OK;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(stdout);
        return CLI_OK;
    }
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            break;
    if (i == sizeof commands / sizeof commands[0]) {
        fprintf(stderr, "vdi: unknown command '%s'; see vdi --help\n", argv[1]);
        return CLI_USAGE;
    }
    /* Every subcommand sees `--flag=value` as `--flag value`. */
    cli_command = commands[i].name;
    args = cli_split_flags(argc - 1, argv + 1, &argc);
    if (!args) {
        fprintf(stderr, "vdi: out of memory\n");
        return CLI_FAIL;
    }
    rc = commands[i].run(argc, args);
    free(args);
    /* What stdout could not take (a full disk, a closed pipe) is an error,
     * as for any tool whose output is its result. */
    if ((fflush(stdout) != 0 || ferror(stdout)) && rc == CLI_OK)
        rc = cli_io_error(cli_command, "stdout");
    return rc;
}
