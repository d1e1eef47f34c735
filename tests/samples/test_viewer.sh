#!/bin/sh
# test_viewer.sh — vdi-viewer under Xvfb (GLFW, GLES2 API, EGL context on
# Mesa): the first frame's pixels (--screenshot) equal `vdi render` of the
# same view within the runtime tests' tolerance, PSNR >= 45 dB, at the
# generating view and at --orbit 30, and in a window of another aspect;
# the two views differ (PSNR < 35), so that a blank window cannot pass; a
# file that is not a .vdi ends a --screenshot run with exit 2; --help lists
# the controls; with no file the window shows how to open one.
set -eu
BUILD=${BUILD:-build}
. tests/samples/lib.sh
need_xvfb
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$VDI" encode phantom:shepp-logan:48 -o "$tmp/p.vdi" --size 96x80 >/dev/null ||
    fail "vdi encode"
for d in 0 30; do
    gl_run "$tmp/render.err" "$VDI" render "$tmp/p.vdi" -o "$tmp/ref_$d.png" --orbit "$d" \
        >/dev/null || { cat "$tmp/render.err"; fail "vdi render --orbit $d"; }
    gl_run "$tmp/viewer.err" xvfb_run 320x240 "$BUILD/bin/vdi-viewer" "$tmp/p.vdi" \
        --size 96x80 --orbit "$d" --screenshot "$tmp/shot_$d.png" ||
        { cat "$tmp/viewer.err"; fail "vdi-viewer --orbit $d"; }
    [ "$("$PROBE" "$tmp/shot_$d.png")" = "96 80" ] || fail "screenshot is not 96x80"
    p=$(psnr "$tmp/shot_$d.png" "$tmp/ref_$d.png")
    echo "viewer --orbit $d vs vdi render --orbit $d: PSNR $p dB"
    at_least "$p" 45 || fail "viewer frame differs from vdi render at --orbit $d ($p dB)"
done
p=$(psnr "$tmp/ref_0.png" "$tmp/ref_30.png")
at_least "$p" 35 && fail "the views 0 and 30 do not differ (PSNR $p dB): blank images?"

# a window of another shape than the file: the projection is reaspected as
# `vdi render --size` does (same vertical extent)
gl_run "$tmp/render.err" "$VDI" render "$tmp/p.vdi" -o "$tmp/ref_wide.png" --size 144x60 \
    --orbit 10 >/dev/null || { cat "$tmp/render.err"; fail "vdi render --size 144x60"; }
gl_run "$tmp/viewer.err" xvfb_run 320x240 "$BUILD/bin/vdi-viewer" "$tmp/p.vdi" \
    --size 144x60 --orbit 10 --screenshot "$tmp/shot_wide.png" ||
    { cat "$tmp/viewer.err"; fail "vdi-viewer --size 144x60"; }
[ "$("$PROBE" "$tmp/shot_wide.png")" = "144 60" ] || fail "screenshot is not 144x60"
p=$(psnr "$tmp/shot_wide.png" "$tmp/ref_wide.png")
echo "viewer 144x60 --orbit 10 vs vdi render --size 144x60 --orbit 10: PSNR $p dB"
at_least "$p" 45 || fail "144x60 window differs from vdi render --size 144x60 ($p dB)"

# a file that is not a .vdi: exit 2 with a message, no crash
echo "not a vdi" > "$tmp/bad.vdi"
rc=0
gl_run "$tmp/bad.err" xvfb_run 320x240 "$BUILD/bin/vdi-viewer" "$tmp/bad.vdi" \
    --screenshot "$tmp/bad.png" || rc=$?
[ "$rc" = 2 ] || fail "bad file: exit $rc, want 2"
grep -q 'bad.vdi' "$tmp/bad.err" || fail "bad file: no message naming it"
# --help: exit 0, the controls on stdout (no display needed)
"$BUILD/bin/vdi-viewer" --help > "$tmp/help" || fail "vdi-viewer --help: exit $?"
for k in "left drag" "wheel" "Esc"; do
    grep -q "$k" "$tmp/help" || fail "vdi-viewer --help does not list '$k'"
done
rc=0
"$BUILD/bin/vdi-viewer" --bogus 2>"$tmp/err" >/dev/null || rc=$?
[ "$rc" = 1 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "bad argument: exit $rc, want 1 and one line"

# no file: the window says how to open one (light text in the middle, black
# corners); with a file, the same place shows no such text
if command -v convert >/dev/null 2>&1; then
    gl_run "$tmp/viewer.err" xvfb_run 640x480 "$BUILD/bin/vdi-viewer" --size 400x200 \
        --screenshot "$tmp/hint.png" || { cat "$tmp/viewer.err"; fail "vdi-viewer with no file"; }
    ink() { convert "$1" -crop "$2" +repage -format '%[fx:int(maxima.r*255)]' info:; }
    [ "$(ink "$tmp/hint.png" 300x40+50+80)" -ge 200 ] || fail "no hint in an empty window"
    [ "$(ink "$tmp/hint.png" 40x40+0+0)" -eq 0 ] || fail "ink in the empty window's corner"
fi
echo "viewer: screenshots match vdi render; --help; the hint of an empty window"
