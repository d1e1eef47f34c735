/* cmd_render.c — PLACEHOLDER until its owner lands it (must not ship). */
#include "cli.h"
int cmd_render(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_error(CLI_FAIL, "render", "not built yet");
}
