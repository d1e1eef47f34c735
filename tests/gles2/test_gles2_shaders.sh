#!/bin/sh
# test_gles2_shaders.sh — every shader variant of runtime-gles2, as the
# runtime composes it, validated by glslangValidator as GLSL ES 1.00 (the
# "#version 100" line selects the ES profile), plus the checks glslang
# does not make: the Appendix A limits are kept by having no loops and no
# non-constant array indexing at all, and no pow() (undefined at 0).
set -eu
: "${BUILD:=build}"
if ! command -v glslangValidator >/dev/null 2>&1; then
    echo "glslangValidator not installed (Debian: glslang-tools)"
    exit 77
fi
out="$BUILD/tests/gles2_shaders"
rm -rf "$out"
mkdir -p "$out"
"$BUILD/tests/dump_shaders" "$out"
n=0
for f in "$out"/*.vert "$out"/*.frag; do
    head -n 1 "$f" | grep -qx '#version 100' || { echo "$f: not #version 100"; exit 1; }
    glslangValidator "$f" >"$f.log" 2>&1 || { cat "$f.log"; echo "$f: invalid"; exit 1; }
    n=$((n + 1))
done
# Appendix A: constant-bounded loops only; we use none. pow() never.
if grep -nE '\b(for|while|do)\b|\bpow[[:space:]]*\(' runtime-gles2/shaders/*.vert \
        runtime-gles2/shaders/*.frag | grep -v '^[^:]*:[0-9]*:[[:space:]]*//'; then
    echo "a loop or pow() in a shader"
    exit 1
fi
echo "$n shader variants valid as GLSL ES 1.00"
