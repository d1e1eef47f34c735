#!/bin/sh
# The test hook of ../shared/CLI.md ("The web page") on an encoded phantom,
# in headless chromium on ANGLE over SwiftShader and over Mesa llvmpipe:
# every report has ok, path, frame_ms, load_ms, width, height and a PNG
# that matches `vdi render --backend cpu` (runtime-cpu, the exact
# reference) of the same orbit within PSNR >= 45 dB (the bound of
# test_gles2_render and test_viewer.sh) and a worst pixel <= 8/255.
# Configurations (GL:path): WEB_HOOK_CONFIGS; the box path on SwiftShader
# passes since its fix for 4 sub-pixel bits (docs/runtime-gles2.md,
# "Sub-pixel snapping"): 69.6 dB, worst pixel 1/255.
# Each run also loses and restores the WebGL context after its frame
# (lose=1, beyond the contract: WEBGL_lose_context, as a phone's browser
# does to a page in the background): web_draw draws nothing while it is
# lost, and the same view drawn after the restore is the same image, drawn
# with the same target (RGBA16F or not).
set -eu
BUILD=${BUILD:-build}
. tests/web/lib.sh
web_need
CONFIGS=${WEB_HOOK_CONFIGS:-"swiftshader:walk swiftshader:boxes llvmpipe:walk llvmpipe:boxes"}
t=$WEB_TMP
web_phantom 48 96x80 "$t/p.vdi"
"$VDI" render "$t/p.vdi" -o "$t/cpu30.png" --orbit 30 --backend cpu >/dev/null || fail "vdi render"
"$VDI" render "$t/p.vdi" -o "$t/cpu0.png" --backend cpu >/dev/null || fail "vdi render"
web_site "$t/site" "$t/p.vdi"
web_serve "$t/site"
for c in $CONFIGS; do
    gl=${c%%:*} path=${c#*:}
    web_hook "$gl" "vdi=p.vdi&orbit=30&path=$path&lose=1" "$t/r.json"
    [ "$(web_field "$t/r.json" ok)" = true ] || fail "$c: $(cat "$t/r.json")"
    [ "$(web_field "$t/r.json" path)" = "$path" ] || fail "$c: path $(web_field "$t/r.json" path)"
    [ "$(web_field "$t/r.json" width)x$(web_field "$t/r.json" height)" = 96x80 ] ||
        fail "$c: not the file's size"
    for k in frame_ms load_ms; do
        at_least "$(web_field "$t/r.json" $k)" 0 || fail "$c: $k missing"
    done
    web_png "$t/r.json" "$t/$gl-$path.png"
    d=$("$VDI" diff "$t/cpu30.png" "$t/$gl-$path.png" --json) || fail "$c: vdi diff: $d"
    p=$(echo "$d" | sed -n 's/.*"psnr":\([-0-9.eE+]*\).*/\1/p')
    m=$(echo "$d" | sed -n 's/.*"max_abs":\([0-9]*\).*/\1/p')
    echo "$c: $p dB, worst pixel $m/255 against vdi render --backend cpu --orbit 30"
    at_least "$p" 45 || fail "$c: $p dB against vdi render --orbit 30"
    [ "$m" -le 8 ] || fail "$c: worst pixel $m/255 against vdi render --orbit 30"
    # the orbit turned the camera: far from the generating view's image
    at_least "$(psnr "$t/cpu0.png" "$t/$gl-$path.png")" 35 && fail "$c: orbit=30 shows the view of 0"
    [ "$(web_field "$t/r.json" draw_while_lost)" = 0 ] ||
        fail "$c: web_draw with the context lost gave $(web_field "$t/r.json" draw_while_lost)"
    web_png "$t/r.json" "$t/$gl-$path-restored.png" png_restored
    d=$("$VDI" diff "$t/$gl-$path.png" "$t/$gl-$path-restored.png" --json) || fail "$c: vdi diff: $d"
    m=$(echo "$d" | sed -n 's/.*"max_abs":\([0-9]*\).*/\1/p')
    echo "$c: after a lost and restored context, worst pixel $m/255 against the frame before"
    [ "$m" -eq 0 ] || fail "$c: the frame after a lost and restored context differs ($m/255)"
    h0=$(web_field "$t/r.json" half_float) h1=$(web_field "$t/r.json" half_float_restored)
    [ "$h0" = "$h1" ] || fail "$c: the RGBA16F target was $h0 before the loss, $h1 after it"
done
echo "test hook: $CONFIGS"
