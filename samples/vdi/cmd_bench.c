/* cmd_bench.c — PLACEHOLDER until its owner lands it (must not ship). */
#include "cli.h"
int cmd_bench(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_error(CLI_FAIL, "bench", "not built yet");
}
