#!/bin/sh
# test_kiosk.sh — vdi-kiosk fullscreen under Xvfb on a folder holding a
# good file, a corrupt one, a second good file, a missing one (a dangling
# link) and a file that is not *.vdi. With --dwell 0.09 on its test clock
# (1/30 s per frame) each file shows for 3 frames: frames 0 and 12 (after
# the wrap-around) equal `vdi render a.vdi`, frame 6 `vdi render c.vdi`
# (PSNR >= 45 dB), frames 3 and 9 are error cards (red, white centre), and
# the kiosk exits 0 after its 13 frames: content never ends it. --help
# prints the options and exits 0.
set -eu
BUILD=${BUILD:-build}
. tests/samples/lib.sh
# --help: the options on stdout, exit 0, no display needed; a bad option:
# the usage line on stderr, exit 1
"$BUILD/bin/vdi-kiosk" --help > "${TMPDIR:-/tmp}/kiosk-help.$$" ||
    fail "vdi-kiosk --help exited $?"
grep -q -- '--dwell S' "${TMPDIR:-/tmp}/kiosk-help.$$" || fail "vdi-kiosk --help: no options"
rm -f "${TMPDIR:-/tmp}/kiosk-help.$$"
rc=0
"$BUILD/bin/vdi-kiosk" --no-such-option 2>/dev/null || rc=$?
[ "$rc" = 1 ] || fail "vdi-kiosk --no-such-option exited $rc, not 1"
need_xvfb
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/show" "$tmp/shots"

# the screen is the files' size, so the fullscreen frame is the file's view
"$VDI" encode phantom:shepp-logan:48 -o "$tmp/show/a.vdi" --size 96x72 >/dev/null ||
    fail "vdi encode a"
"$VDI" encode phantom:shepp-logan:48 -o "$tmp/show/c.vdi" --size 96x72 --azimuth 120 \
    --elevation -10 >/dev/null || fail "vdi encode c"
# b: a's bytes with the second half cut off and one byte changed
size=$(wc -c < "$tmp/show/a.vdi")
head -c $((size / 2)) "$tmp/show/a.vdi" > "$tmp/show/b.vdi"
printf 'X' | dd of="$tmp/show/b.vdi" bs=1 seek=20 conv=notrunc 2>/dev/null
ln -s "$tmp/nowhere.vdi" "$tmp/show/d.vdi"
echo "not shown" > "$tmp/show/e.txt"
for f in a c; do
    gl_run "$tmp/render.err" "$VDI" render "$tmp/show/$f.vdi" -o "$tmp/ref_$f.png" >/dev/null ||
        { cat "$tmp/render.err"; fail "vdi render $f"; }
done

rc=0
gl_run "$tmp/kiosk.err" xvfb_run 96x72 "$BUILD/bin/vdi-kiosk" "$tmp/show" --dwell 0.09 \
    --frames 13 --screenshot-dir "$tmp/shots" || rc=$?
cat "$tmp/kiosk.err"
[ "$rc" = 0 ] || fail "vdi-kiosk exited $rc"
for f in 0000 0003 0006 0009 0012; do
    [ -f "$tmp/shots/frame_$f.png" ] || fail "no frame $f"
done
[ ! -f "$tmp/shots/frame_0013.png" ] || fail "more than 13 frames"
[ "$("$PROBE" "$tmp/shots/frame_0000.png")" = "96 72" ] || fail "frame is not 96x72"

for x in "0000 a" "0006 c" "0012 a"; do
    set -- $x
    p=$(psnr "$tmp/shots/frame_$1.png" "$tmp/ref_$2.png")
    echo "kiosk frame $1 vs vdi render $2.vdi: PSNR $p dB"
    at_least "$p" 45 || fail "frame $1 is not $2.vdi ($p dB)"
done
p=$(psnr "$tmp/ref_a.png" "$tmp/ref_c.png")
at_least "$p" 35 && fail "a.vdi and c.vdi look alike (PSNR $p dB): blank images?"

for f in 0003 0009; do
    set -- $("$PROBE" "$tmp/shots/frame_$f.png" 48 36)
    [ "$1" -gt 200 ] && [ "$2" -gt 200 ] && [ "$3" -gt 200 ] ||
        fail "frame $f: centre ($1 $2 $3) is not the card's white cross"
    set -- $("$PROBE" "$tmp/shots/frame_$f.png" 2 2)
    [ "$1" -gt 120 ] && [ "$2" -lt 40 ] && [ "$3" -lt 40 ] ||
        fail "frame $f: corner ($1 $2 $3) is not the card's red"
done
grep -q 'b.vdi' "$tmp/kiosk.err" || fail "no message for the corrupt b.vdi"
grep -q 'd.vdi' "$tmp/kiosk.err" || fail "no message for the missing d.vdi"
echo "kiosk: 13 frames, a, card, c, card, a"
