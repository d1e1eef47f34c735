#!/bin/sh
# test_web_golden.sh — tests/web/golden.c in headless Chromium (Debian's
# chromium package): every shader variant compiled and linked by ANGLE, and
# the golden images of test_gles2_render at its bounds on both paths and
# both targets, and those of the coarse level (vdi_gles2_set_level), on
# ANGLE over SwiftShader and on ANGLE over Mesa (llvmpipe
# here). The page is one file (make web-golden, a prerequisite of this
# test in make test), opened as file://. GOLDEN_GL=swiftshader|llvmpipe
# runs one GL only; GOLDEN_QUERY (e.g. "?only=boxes&shaders=0") is passed
# to the page. Normal pass only (the page is one build: build/wasm).
set -eu
BUILD=${BUILD:-build}
. tests/web/lib.sh
[ "$BUILD" = build ] || skip "runs in the normal pass only (the page is one build: build/wasm)"
for c in chromium emcc python3; do
    command -v $c >/dev/null 2>&1 || skip "$c not installed (Debian: chromium, emscripten, python3)"
done
page="$(pwd)/build/wasm/tests/web_golden.html"
[ -f "$page" ] || fail "$page missing (make web-golden)"
bad=0
for gl in ${GOLDEN_GL:-swiftshader llvmpipe}; do
    case $gl in
        swiftshader) want=SwiftShader ;;
        *) want="llvmpipe|softpipe|Mesa" ;;
    esac
    web_dom "$gl" "file://$page${GOLDEN_QUERY:-}" "$WEB_TMP/dom.html"
    web_report "$WEB_TMP/dom.html" "$WEB_TMP/report"
    echo "== ANGLE over $gl"
    grep -v '^GL_EXTENSIONS' "$WEB_TMP/report"
    # the GL asked for, not a fallback
    grep -Eq "^GL_RENDERER .*($want)" "$WEB_TMP/report" ||
        fail "ANGLE over $gl did not run ($(grep '^GL_RENDERER' "$WEB_TMP/report" || echo no renderer))"
    grep -qx 'golden: PASS' "$WEB_TMP/report" || bad=1
done
[ $bad -eq 0 ] || fail "golden images or shader variants in WebGL"
echo "golden images and shader variants in WebGL: PASS"
