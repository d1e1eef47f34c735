#!/bin/sh
# tests/cpu/test_render_cli.sh — `vdi render --backend cpu` and `vdi diff`
# end to end (../shared/CLI.md): a phantom encoded at 64x64 renders at its
# generating view to the encoder's own raycast image up to the 8-bit codes;
# `--orbit` matches `vdi raycast --orbit` roughly (the VDI approximation);
# --size, --repeat (the PNG is the first frame), --background, the JSON
# fields, and the exit codes of broken inputs.
set -eu
VDI="${BUILD:-build}/bin/vdi"
[ -x "$VDI" ] || { echo "no $VDI (run make first)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
fail() { echo "FAIL: $*"; exit 1; }
field() { printf '%s\n' "$1" | sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p"; }
# at_least VALUE MIN
at_least() { awk -v v="$1" -v m="$2" 'BEGIN { exit !(v + 0 >= m + 0) }'; }

if ! "$VDI" encode phantom:shepp-logan:48 -o "$tmp/p.vdi" --size 64x64 --tf phantom \
        --image "$tmp/gt.png" >"$tmp/enc.out" 2>&1; then
    if grep -q "not built yet" "$tmp/enc.out"; then
        echo "skip: vdi encode is not built yet"
        exit 77
    fi
    cat "$tmp/enc.out"
    fail "vdi encode"
fi

# The generating view: the quantized VDI against the raycast of the same pass.
json=$("$VDI" render "$tmp/p.vdi" -o "$tmp/r0.png" --backend cpu --json)
for k in load_ms order_ms draw_ms frame_ms gpu_bytes supersegments fragments; do
    [ -n "$(field "$json" $k)" ] || fail "render JSON lacks $k: $json"
done
[ "$(field "$json" supersegments)" -gt 0 ] || fail "no supersegments: $json"
d=$("$VDI" diff "$tmp/r0.png" "$tmp/gt.png" --json)
at_least "$(field "$d" psnr)" 45 || fail "generating view: $d"
echo "generating view vs raycast: $d"

# Another view against the ground truth of that view.
"$VDI" raycast phantom:shepp-logan:48 -o "$tmp/gt30.png" --size 64x64 --tf phantom \
    --orbit 30 >/dev/null 2>&1 || fail "vdi raycast --orbit 30"
"$VDI" render "$tmp/p.vdi" -o "$tmp/r30.png" --backend cpu --orbit 30 >/dev/null
d=$("$VDI" diff "$tmp/r30.png" "$tmp/gt30.png" --json)
at_least "$(field "$d" ssim)" 0.6 || fail "orbit 30: $d"
echo "orbit 30 vs raycast: $d"

# --repeat writes its first frame; --size; --background shows where empty.
"$VDI" render "$tmp/p.vdi" -o "$tmp/s1.png" --backend cpu --size 80x60 --orbit 5 >/dev/null
json=$("$VDI" render "$tmp/p.vdi" -o "$tmp/s3.png" --backend cpu --size 80x60 --orbit 5 \
    --repeat 3 --json)
[ "$(field "$json" frames)" = 3 ] || fail "--repeat: $json"
d=$("$VDI" diff "$tmp/s1.png" "$tmp/s3.png" --json)
[ "$(field "$d" max_abs)" = 0 ] || fail "--repeat changes the first frame: $d"
"$VDI" render "$tmp/p.vdi" -o "$tmp/bg.png" --backend cpu --size 80x60 --orbit 5 \
    --background 255,255,255 >/dev/null
d=$("$VDI" diff "$tmp/s1.png" "$tmp/bg.png" --json)
[ "$(field "$d" max_abs)" = 255 ] || fail "--background: $d"

# Exit codes: usage 1, bad data 2, with a message.
st() { set +e; "$@" >/dev/null 2>"$tmp/err"; r=$?; set -e; echo $r; }
[ "$(st "$VDI" render "$tmp/p.vdi" --backend cpu)" = 1 ] || fail "missing -o"
[ "$(st "$VDI" render "$tmp/p.vdi" -o "$tmp/x.png" --backend nope)" = 1 ] || fail "bad backend"
[ "$(st "$VDI" render "$tmp/p.vdi" -o "$tmp/x.png" --size 0x4)" = 1 ] || fail "bad size"
[ "$(st "$VDI" render "$tmp/none.vdi" -o "$tmp/x.png" --backend cpu)" = 2 ] || fail "missing file"
head -c 200 "$tmp/p.vdi" > "$tmp/cut.vdi"
[ "$(st "$VDI" render "$tmp/cut.vdi" -o "$tmp/x.png" --backend cpu)" = 2 ] || fail "truncated"
grep -q "cut.vdi" "$tmp/err" || fail "error does not name the file: $(cat "$tmp/err")"
[ ! -e "$tmp/x.png" ] || fail "an output was written for a broken input"
[ "$(st "$VDI" diff "$tmp/r0.png" "$tmp/s1.png")" = 2 ] || fail "diff of different sizes"
[ "$(st "$VDI" diff "$tmp/r0.png")" = 1 ] || fail "diff with one file"
[ "$(st "$VDI" diff "$tmp/r0.png" "$tmp/p.vdi")" = 2 ] || fail "diff of a non-PNG"
echo "render/diff CLI: all checks passed"
