/* cmd_encode.c — PLACEHOLDER until its owner lands it (must not ship). */
#include "cli.h"
int cmd_encode(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_error(CLI_FAIL, "encode", "not built yet");
}
