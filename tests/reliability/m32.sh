#!/bin/sh
# The format library and its tests built with gcc -m32 (size_t and long of
# 32 bits: catches size truncation) and run under qemu-i386 -L /, because
# this machine's kernel does not run 32-bit binaries directly.
set -eu
if [ "${BUILD:-build}" != build ]; then
    echo "runs in the normal pass only (it builds its own build/m32)"
    exit 77
fi
if ! command -v qemu-i386 >/dev/null 2>&1; then
    echo "qemu-i386 not found (package qemu-user)"
    exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
M=build/m32
# The kernel's <asm/…> headers serve both x86 ABIs; gcc-multilib only adds
# the link /usr/include/asm to the 64-bit ones, and it cannot be installed
# beside the ARM cross compilers (make cross), so the link is made here and
# searched after the system directories, where that one would be.
mkdir -p "$M/include"
[ -e "$M/include/asm" ] || ln -s "/usr/include/$(gcc -print-multiarch)/asm" "$M/include/asm"
CC32="gcc -m32 -D_FILE_OFFSET_BITS=64 -idirafter $M/include"
printf '#include <errno.h>\n#include <zlib.h>\nint main(void){return zlibVersion()[0]==0 || EINVAL==0;}\n' >"$tmp/t.c"
if ! $CC32 "$tmp/t.c" -lz -o "$tmp/t" 2>/dev/null; then
    echo "gcc -m32 cannot link zlib (packages libc6-dev-i386, lib32gcc-12-dev, lib32z1-dev)"
    exit 77
fi
T="$M/tests/test_roundtrip $M/tests/test_conformance $M/tests/test_alloc_fail $M/tests/fuzz_read $M/tests/fuzz_roundtrip"
# Large-file support as 32-bit distributions build: without it readdir()
# fails on this 64-bit file system (EOVERFLOW on inode numbers).
make --no-print-directory -s BUILD=$M CC="$CC32" $T >/dev/null
for t in $T; do
    qemu-i386 -L / "$t" >"$tmp/out" 2>&1 || { cat "$tmp/out"; echo "FAIL (32-bit) $t"; exit 1; }
    tail -n 1 "$tmp/out"
done
file $M/tests/test_roundtrip | grep -q "32-bit" || { echo "not a 32-bit build"; exit 1; }
echo "32-bit: all format tests pass under qemu-i386"
