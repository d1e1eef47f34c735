/* main.c — `vdi`, the command-line tool (contract: ../shared/CLI.md). */
#include "cli.h"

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
    { "validate", cmd_validate, "check a .vdi file against spec/vdi-format.md" },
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

int main(int argc, char **argv)
{
    size_t i;
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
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
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "vdi: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return CLI_USAGE;
}
