#!/bin/sh
# The generator (spec/conformance/gen.c) reproduces the committed suite byte
# for byte: the files are current and the writer is deterministic.
set -eu
B=${BUILD:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$B/tests/conformance_gen" "$tmp" >/dev/null
diff -r spec/conformance/files "$tmp"
echo "conformance suite reproduced: $(ls "$tmp" | wc -l) files"
