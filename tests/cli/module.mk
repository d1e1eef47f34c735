# tests/cli/ — the `vdi` tool as people call it (../shared/CLI.md): usage
# errors, errno's words, --flag=value, "-" for stdin and stdout, validate of
# several files, info --json, dump, bench --only, progress on a terminal.
tests/cli/test_cli.sh tests/cli/test_progress.sh tests/cli/test_shade_cli.sh: $(BIN)/vdi

UNIT_TESTS += tests/cli/test_cli.sh tests/cli/test_progress.sh tests/cli/test_shade_cli.sh
