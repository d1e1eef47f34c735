/* cmd_raycast.c — `vdi raycast INPUT -o OUT.png [camera] [volume] [--json]`:
 * the encoder's raycaster with no VDI output, the ground truth and the
 * baseline of the generation overhead (../shared/CLI.md). The front end is
 * encode's (cmd_encode.c), so `ms` is measured the same way. */
#include "cli.h"
#include "encode_cli.h"

int cmd_raycast(int argc, char **argv)
{
    return encode_main(argc, argv, 0);
}
