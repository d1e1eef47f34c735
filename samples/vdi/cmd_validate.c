/* cmd_validate.c — PLACEHOLDER until its owner lands it (must not ship). */
#include "cli.h"
int cmd_validate(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_error(CLI_FAIL, "validate", "not built yet");
}
