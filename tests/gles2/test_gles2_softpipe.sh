#!/bin/sh
# test_gles2_softpipe.sh — one small golden-image case (a 24x20 synthetic
# VDI, 6 poses, the walk at three tile sides and the boxes) on Mesa's softpipe, a rasterizer
# independent of llvmpipe, against the CPU reference.
set -eu
: "${BUILD:=build}"
GALLIUM_DRIVER=softpipe "$BUILD/tests/test_gles2_render" softpipe
