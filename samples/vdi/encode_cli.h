/* encode_cli.h — what `vdi encode` and `vdi raycast` share: one front end
 * (cmd_encode.c) run with or without VDI output, so that the two measure
 * `ms` in exactly the same way (../shared/CLI.md). */
#ifndef VDI_ENCODE_CLI_H
#define VDI_ENCODE_CLI_H

/* argv[0] is the subcommand name; want_vdi 1 for encode, 0 for raycast. */
int encode_main(int argc, char **argv, int want_vdi);

#endif
