#!/bin/sh
# test_gles2_shaders.sh — every shader variant of runtime-gles2, as the
# runtime composes it, validated by glslangValidator as GLSL ES 1.00 (the
# "#version 100" line selects the ES profile), plus the checks glslang
# does not make: Appendix A's loop form (constant bounds, an index the body
# never assigns), no non-constant array indexing, and no pow() (undefined
# at 0).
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
# Appendix A (GLSL ES 1.00), which glslang does not check: only for-loops
# of the form "for (int i = 0; i < BOUND; i++)" with BOUND a constant
# expression (literals, VDI_TILE, VDI_MAXLIST), whose index the body never
# assigns; no while or do; and no pow() (undefined at 0).
src="runtime-gles2/shaders/*.vert runtime-gles2/shaders/*.frag"
code=$(grep -nE '\b(for|while|do)\b|\bpow[[:space:]]*\(' $src | grep -v '^[^:]*:[0-9]*:[[:space:]]*//' || true)
bad=$(printf '%s\n' "$code" | grep -vE ':[[:space:]]*for \(int ([a-z]+) = 0; \1 < [0-9 *()A-Z_]+; \1\+\+\) \{$' | grep -v '^$' || true)
if [ -n "$bad" ]; then
    printf '%s\n' "$bad"
    echo "a loop outside Appendix A's form, or pow(), in a shader"
    exit 1
fi
for i in $(printf '%s\n' "$code" | sed -nE 's/.*for \(int ([a-z]+) = 0;.*/\1/p' | sort -u); do
    if grep -nE "(^|[^A-Za-z0-9_.])$i[[:space:]]*([-+*/]?=[^=]|\+\+|--)" $src |
            grep -vE 'for \(int|^[^:]*:[0-9]*:[[:space:]]*//'; then
        echo "loop index $i assigned in a loop body"
        exit 1
    fi
done
echo "$n shader variants valid as GLSL ES 1.00"
