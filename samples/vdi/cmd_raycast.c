/* cmd_raycast.c — PLACEHOLDER until its owner lands it (must not ship). */
#include "cli.h"
int cmd_raycast(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_error(CLI_FAIL, "raycast", "not built yet");
}
