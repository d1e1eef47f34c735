#!/bin/sh
# test_shade_cli.sh — `--shade` of `vdi encode` and `vdi raycast` (issue 19
# §2, ../shared/CLI.md): accepted by both and recorded in the file's meta
# (`vdi info`), a shaded raycast differs from the unshaded one, the shaded
# VDI at its generating view is the shaded raycast within the tolerance of
# tests/cpu/test_render_cli.sh (PSNR 45 dB), `--light generating` is the
# light of the camera without --orbit, and the usage errors of --light
# (--shade with --brick: tests/bricks/test_brick_cli.sh). A 48^3 phantom at
# 64x64: a few seconds.
set -eu
VDI="${BUILD:-build}/bin/vdi"
[ -x "$VDI" ] || { echo "no $VDI (run make first)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
fail() { echo "FAIL: $*"; exit 1; }
field() { printf '%s\n' "$1" | sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p"; }
at_least() { awk -v v="$1" -v m="$2" 'BEGIN { exit !(v + 0 >= m + 0) }'; }
IN=phantom:shepp-logan:48
S="--size 64x64 --tf phantom"

"$VDI" encode $IN -o "$tmp/s.vdi" $S --shade --image "$tmp/gt.png" >/dev/null ||
    fail "encode --shade"
"$VDI" info "$tmp/s.vdi" >"$tmp/info" || fail "info"
grep -q 'shade = lambert, headlight' "$tmp/info" || { cat "$tmp/info"; fail "no shade key"; }
"$VDI" encode $IN -o "$tmp/u.vdi" $S >/dev/null || fail "encode"
"$VDI" info "$tmp/u.vdi" >"$tmp/info" || fail "info"
! grep -q 'shade' "$tmp/info" || fail "an unshaded file says shade"

# The raycast of encode --shade is raycast --shade; it is not the unshaded one.
"$VDI" raycast $IN -o "$tmp/rs.png" $S --shade >/dev/null || fail "raycast --shade"
"$VDI" raycast $IN -o "$tmp/ru.png" $S >/dev/null || fail "raycast"
d=$("$VDI" diff "$tmp/rs.png" "$tmp/gt.png" --json)
[ "$(field "$d" max_abs)" = 0 ] || fail "raycast --shade is not encode --shade's image: $d"
d=$("$VDI" diff "$tmp/rs.png" "$tmp/ru.png" --json)
at_least 30 "$(field "$d" psnr)" || fail "shading changed too little: $d"

# The shaded VDI at its generating view.
"$VDI" render "$tmp/s.vdi" -o "$tmp/r0.png" --backend cpu >/dev/null || fail "render"
d=$("$VDI" diff "$tmp/r0.png" "$tmp/rs.png" --json)
at_least "$(field "$d" psnr)" 45 || fail "generating view: $d"

# --light: at --orbit 0 both lights are the camera's; at --orbit 30 they differ.
"$VDI" raycast $IN -o "$tmp/g0.png" $S --shade --light generating >/dev/null || fail "--light"
d=$("$VDI" diff "$tmp/g0.png" "$tmp/rs.png" --json)
[ "$(field "$d" max_abs)" = 0 ] || fail "--light generating at orbit 0: $d"
"$VDI" raycast $IN -o "$tmp/c30.png" $S --shade --orbit 30 >/dev/null || fail "--orbit 30"
"$VDI" raycast $IN -o "$tmp/g30.png" $S --shade --orbit 30 --light=generating >/dev/null ||
    fail "--light=generating --orbit 30"
d=$("$VDI" diff "$tmp/g30.png" "$tmp/c30.png" --json)
[ "$(field "$d" max_abs)" != 0 ] || fail "--light generating follows the orbit: $d"

# Usage errors: exit 1, no output written.
for args in "raycast $IN -o $tmp/x.png --light generating" \
            "raycast $IN -o $tmp/x.png --shade --light sun" \
            "encode $IN -o $tmp/x.vdi --shade --light camera"; do
    rc=0
    $VDI $args >/dev/null 2>"$tmp/err" || rc=$?
    [ $rc -eq 1 ] || { cat "$tmp/err"; fail "exit $rc, expected 1: vdi $args"; }
    [ "$(wc -l <"$tmp/err")" -le 2 ] || fail "more than two lines: vdi $args"
done
[ ! -e "$tmp/x.png" ] && [ ! -e "$tmp/x.vdi" ] || fail "a usage error wrote an output"
"$VDI" encode --help | grep -q -- '--shade' || fail "encode --help lacks --shade"
"$VDI" raycast --help | grep -q -- '--light' || fail "raycast --help lacks --light"
echo "shade cli: ok"
