/* cmd_diff.c — PLACEHOLDER until its owner lands it (must not ship). */
#include "cli.h"
int cmd_diff(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_error(CLI_FAIL, "diff", "not built yet");
}
