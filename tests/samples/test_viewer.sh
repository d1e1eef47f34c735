#!/bin/sh
# test_viewer.sh — vdi-viewer under Xvfb (GLFW, GLES2 API, EGL context on
# Mesa): the first frame's pixels (--screenshot) equal `vdi render` of the
# same view within the runtime tests' tolerance, PSNR >= 45 dB, at the
# generating view and at --orbit 30; and the two views differ (PSNR < 35),
# so that a blank window cannot pass.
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

# a file that is not a .vdi: exit 2 with a message, no crash
echo "not a vdi" > "$tmp/bad.vdi"
rc=0
gl_run "$tmp/bad.err" xvfb_run 320x240 "$BUILD/bin/vdi-viewer" "$tmp/bad.vdi" \
    --screenshot "$tmp/bad.png" || rc=$?
[ "$rc" = 2 ] || fail "bad file: exit $rc, want 2"
grep -q 'bad.vdi' "$tmp/bad.err" || fail "bad file: no message naming it"
echo "viewer: screenshots match vdi render"
