#!/bin/sh
# test_progress.sh — progress on stderr only when stderr is a terminal
# (../shared/CLI.md), with --json too, and during render --repeat; the
# terminal is a pseudo-terminal from script(1) (util-linux).
set -eu
BUILD=${BUILD:-build}
VDI=$BUILD/bin/vdi
fail() { echo "FAIL: $*"; exit 1; }
command -v script >/dev/null 2>&1 || { echo "script(1) not installed (Debian: util-linux)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$VDI" encode phantom:shepp-logan:16 --size 32x32 -o "$tmp/a.vdi" 2>"$tmp/err" >/dev/null
! grep -q '%' "$tmp/err" || fail "a progress bar on a stderr that is not a terminal"
script -qec "\"$VDI\" encode phantom:shepp-logan:16 --size 32x32 -o \"$tmp/b.vdi\" --json" \
    /dev/null >"$tmp/tty" </dev/null
grep -q 'vdi encode: \[#*  *\] *[0-9]*%' "$tmp/tty" || { cat "$tmp/tty"; fail "no bar with --json"; }
grep -q '"supersegments"' "$tmp/tty" || fail "no JSON"
script -qec "\"$VDI\" render \"$tmp/a.vdi\" --backend cpu --repeat 4 -o \"$tmp/a.png\" --json" \
    /dev/null >"$tmp/tty" </dev/null
grep -q 'vdi render: \[#* *\]  50%' "$tmp/tty" || { cat "$tmp/tty"; fail "no bar during --repeat"; }
echo "progress: ok"
