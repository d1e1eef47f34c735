#!/bin/sh
# test_web_golden.sh — tests/web/golden.c in headless Chromium (Debian's
# chromium package): every shader variant compiled and linked by ANGLE, and
# the golden images of test_gles2_render at its bounds on both paths and
# both targets, on ANGLE over SwiftShader and on ANGLE over Mesa (llvmpipe
# here). The page is built with emscripten (make web-golden) and opened as
# file:// (one file). GOLDEN_GL=swiftshader|mesa runs one GL only.
# Normal pass only: it builds its own wasm tree.
set -eu
if [ "${BUILD:-build}" != build ]; then
    echo "runs in the normal pass only (it builds its own build/wasm)"
    exit 77
fi
for c in chromium emcc; do
    command -v $c >/dev/null 2>&1 || { echo "$c not installed (Debian: chromium, emscripten)"; exit 77; }
done
make --no-print-directory -s web-golden >/dev/null
page="$(pwd)/build/wasm/tests/web_golden.html"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
for gl in ${GOLDEN_GL:-swiftshader mesa}; do
    case $gl in
        swiftshader) flags="--use-angle=swiftshader --enable-unsafe-swiftshader"; want=SwiftShader ;;
        mesa) flags="--use-gl=angle --use-angle=gl-egl --ignore-gpu-blocklist"; want="llvmpipe|softpipe|Mesa" ;;
        *) echo "GOLDEN_GL: swiftshader or mesa"; exit 2 ;;
    esac
    rm -rf "$tmp/profile"
    # shellcheck disable=SC2086
    timeout 300 chromium --headless --no-sandbox --user-data-dir="$tmp/profile" $flags \
        --virtual-time-budget=600000 --dump-dom "file://$page${GOLDEN_QUERY:-}" \
        >"$tmp/dom" 2>"$tmp/err" || true
    sed -n '/<pre id="report">/,/<\/pre>/p' "$tmp/dom" | sed 's/<[^>]*>//g' |
        grep -v '^GL_EXTENSIONS' >"$tmp/report" || true
    echo "== ANGLE on $gl"
    cat "$tmp/report"
    if ! grep -Eq "^GL_RENDERER .*($want)" "$tmp/report"; then
        echo "FAIL: ANGLE on $gl did not run (renderer: $(grep '^GL_RENDERER' "$tmp/report" || echo none))"
        tail -n 5 "$tmp/err"
        fail=1
    elif ! grep -qx 'golden: PASS' "$tmp/report"; then
        fail=1
    fi
done
[ $fail -eq 0 ] || { echo "golden images in WebGL: FAIL"; exit 1; }
echo "golden images in WebGL: PASS"
