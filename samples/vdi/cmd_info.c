/* cmd_info.c — PLACEHOLDER until its owner lands it (must not ship). */
#include "cli.h"
int cmd_info(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_error(CLI_FAIL, "info", "not built yet");
}
