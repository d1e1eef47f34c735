#!/bin/sh
# tests/reliability/valgrind_headless.sh — the headless render sample
# (samples/headless) under valgrind memcheck: load a phantom VDI, draw one
# frame on EGL surfaceless Mesa, write a PNG; any memcheck error (invalid
# access, uninitialised value used, a definite leak not suppressed) fails.
#
# The driver: softpipe (GALLIUM_DRIVER=softpipe), not llvmpipe. memcheck
# works with llvmpipe (it reports the same single Mesa leak), but running
# LLVM's JIT compiler of every shader under memcheck takes about 5 times
# as long (measured: 79 s against 15 s for this frame), and memcheck
# cannot see into the JIT-generated code anyway. The runtime's own code
# paths are the same with either driver.
# Suppressions: tests/reliability/valgrind-mesa.supp (each entry explained
# there).
# Usage: sh tests/reliability/valgrind_headless.sh [BUILD]   (default build)
set -eu
build=${1:-${BUILD:-build}}
tool=$build/bin/vdi
headless=$build/bin/vdi-headless
supp=tests/reliability/valgrind-mesa.supp
if ! command -v valgrind >/dev/null 2>&1; then
    echo "valgrind not installed"; exit 77
fi
if [ ! -x "$headless" ] || [ ! -x "$tool" ]; then
    echo "$headless or $tool not built"; exit 77
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$tool" encode phantom:shepp-logan:32 -o "$dir/in.vdi" --size 32x32 >/dev/null
rc=0
GALLIUM_DRIVER=softpipe valgrind --error-exitcode=99 --leak-check=full \
    --errors-for-leak-kinds=definite --show-leak-kinds=definite \
    --suppressions="$supp" --num-callers=40 --keep-debuginfo=yes \
    "$headless" "$dir/in.vdi" "$dir/out.png" 30 >"$dir/log" 2>&1 || rc=$?
if [ "$rc" -eq 99 ]; then
    cat "$dir/log"; echo "memcheck found errors"; exit 1
fi
if [ "$rc" -ne 0 ]; then
    tail -n 20 "$dir/log"
    if grep -q "vdi-headless: EGL" "$dir/log"; then
        echo "no EGL display here: skipped"; exit 77
    fi
    echo "vdi-headless failed (exit $rc)"; exit 1
fi
[ -s "$dir/out.png" ] || { echo "no PNG written"; exit 1; }
grep "ERROR SUMMARY" "$dir/log" | tail -n 1
