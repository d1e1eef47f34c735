#!/bin/sh
# tests/cross/cross.sh — `make cross`: every library and test program built
# for 64-bit ARM (aarch64-linux-gnu) and 32-bit ARM (arm-linux-gnueabihf)
# with Debian's cross compilers, each in its own build folder
# (build/aarch64, build/armhf), then the format, encoder and runtime-cpu
# tests run under qemu-user. Exit 0 when all pass, 77 (one line) when a
# toolchain or a foreign-architecture package is missing, else 1.
#
# The programs are run as `qemu-ARCH -L / PROGRAM`: there is no binfmt_misc
# here. -L / (not -L /usr/TRIPLE) because the target libraries (zlib, libpng,
# Mesa) come from the foreign architecture (zlib1g:arm64, ...), which brings
# its own libc6:arm64; under -L /usr/TRIPLE the dynamic loader of the cross
# compiler's libc (2.36-8cross1) is mixed with that libc.so.6
# (2.36-9+deb12u15), and test_raycast spun for 886 s without finishing
# (2.9 s of CPU with one consistent glibc).
set -u
if [ "${BUILD:-build}" != build ]; then
    echo "runs in the normal pass only (it builds its own build/aarch64 and build/armhf)"
    exit 77
fi

# ARCH:TRIPLE:DEBIAN-ARCH:QEMU and the extra compiler flags of each (32-bit:
# large-file support, or readdir() fails with EOVERFLOW on this 64-bit file
# system, as in tests/reliability/m32.sh).
TARGETS="aarch64:aarch64-linux-gnu:arm64:qemu-aarch64 armhf:arm-linux-gnueabihf:armhf:qemu-arm"
flags_armhf="-D_FILE_OFFSET_BITS=64"

# The tests run under qemu: format, encoder, runtime-cpu (their programs;
# the shell tests that drive build/bin/vdi run it as a native program and
# are left to the native passes), and one GL test, the small case of
# test_gles2_render on the target's own Mesa softpipe (EGL surfaceless)
# against runtime-cpu (test_gles2_softpipe.sh).
TESTS="test_roundtrip test_api test_conformance test_alloc_fail fuzz_read fuzz_roundtrip
       test_segmenter test_raycast test_readers test_volume_files test_cpu test_cpu_encoder"
GL_TESTS="tests/gles2/test_gles2_softpipe.sh"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# What is missing, as one line of Debian package names.
missing=""
printf '#include <zlib.h>\n#include <bzlib.h>\n#include <png.h>\n#include <EGL/egl.h>\n#include <GLES2/gl2.h>\n#include <GL/osmesa.h>\n#include <GLFW/glfw3.h>\nint main(void){return zlibVersion()[0]==0 && BZ2_bzlibVersion()[0]==0 && png_access_version_number()==0;}\n' >"$tmp/probe.c"
for t in $TARGETS; do
    IFS=: read -r arch triple deb qemu <<EOF
$t
EOF
    if ! command -v "$triple-gcc" >/dev/null 2>&1; then
        missing="$missing gcc-$triple"
        continue
    fi
    command -v "$qemu" >/dev/null 2>&1 || missing="$missing qemu-user"
    if ! "$triple-gcc" "$tmp/probe.c" -o "$tmp/probe-$arch" \
            -lglfw -lOSMesa -lEGL -lGLESv2 -lpng16 -lbz2 -lz 2>/dev/null; then
        missing="$missing zlib1g-dev:$deb libbz2-dev:$deb libpng-dev:$deb libegl-dev:$deb libgles-dev:$deb libosmesa6-dev:$deb libglfw3-dev:$deb"
    fi
done
if [ -n "$missing" ]; then
    echo "cross toolchains not installed (packages:$(printf '%s\n' $missing | sort -u | tr '\n' ' ' | sed 's/ $//' | sed 's/^/ /'); see .ci/packages)"
    exit 77
fi

fail=0
for t in $TARGETS; do
    IFS=: read -r arch triple deb qemu <<EOF
$t
EOF
    eval "extra=\${flags_$arch:-}"
    B=build/$arch
    start=$(date +%s)
    # CC carries the extra flags: CPPFLAGS or CFLAGS on the command line
    # would replace the Makefile's own (and runtime-gles2's shaders_gen.h).
    if ! ${MAKE:-make} --no-print-directory -s -j2 BUILD="$B" CC="$triple-gcc${extra:+ $extra}" \
            test-programs >"$tmp/build.log" 2>&1; then
        tail -n 40 "$tmp/build.log"
        echo "FAIL $arch: the build (make BUILD=$B CC=$triple-gcc test-programs)"
        fail=1
        continue
    fi
    file "$B/tests/test_roundtrip" >"$tmp/file"
    case $arch in
        aarch64) grep -q "ARM aarch64" "$tmp/file" ;;
        armhf) grep -q "32-bit.*ARM" "$tmp/file" ;;
    esac || { cat "$tmp/file"; echo "FAIL $arch: not an $arch program"; fail=1; continue; }
    echo "$arch: built in $(( $(date +%s) - start )) s ($B)"
    progs=""
    for p in $TESTS; do progs="$progs $B/tests/$p"; done
    TEST_RUNNER="$qemu -L /" BUILD="$B" sh tests/run.sh $progs $GL_TESTS | sed "s/^/$arch: /" >"$tmp/run.log"
    cat "$tmp/run.log"
    tail -n 1 "$tmp/run.log" | grep -q ' 0 failed' || fail=1
done
[ $fail -eq 0 ] && echo "cross: aarch64 and armhf built; their format, encoder, cpu and softpipe tests pass under qemu"
exit $fail
