#!/bin/sh
# test_gles2_softpipe.sh — one small golden-image case (a 24x20 synthetic
# VDI, 6 poses, the walk at three tile sides and the boxes) on Mesa's softpipe, a rasterizer
# independent of llvmpipe, against the CPU reference.
set -eu
: "${BUILD:=build}"
# TEST_RUNNER: e.g. qemu-aarch64 -L / (tests/cross/cross.sh, tests/run.sh).
GALLIUM_DRIVER=softpipe ${TEST_RUNNER:-} "$BUILD/tests/test_gles2_render" softpipe
