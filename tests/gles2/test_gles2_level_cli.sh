#!/bin/sh
# tests/gles2/test_gles2_level_cli.sh — VDI_GLES2_LEVEL in `vdi render`'s GL
# backends (samples/vdi/render_gl.c, what bench/level_study.py measures
# with): 1 draws the coarse level (more GPU bytes, a coarser image of the
# same view, still close to the raycast), 0 the VDI itself, 2 is refused.
set -eu
VDI="${BUILD:-build}/bin/vdi"
[ -x "$VDI" ] || { echo "no $VDI (run make first)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
fail() { echo "FAIL: $*"; exit 1; }
field() { printf '%s\n' "$1" | sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p"; }
# between VALUE MIN MAX
between() { awk -v v="$1" -v a="$2" -v b="$3" 'BEGIN { exit !(v + 0 >= a + 0 && v + 0 <= b + 0) }'; }

"$VDI" encode phantom:shepp-logan:48 -o "$tmp/p.vdi" --size 64x64 --tf phantom >/dev/null 2>&1 ||
    fail "vdi encode"
"$VDI" raycast phantom:shepp-logan:48 -o "$tmp/gt.png" --size 64x64 --tf phantom --orbit 10 \
    >/dev/null 2>&1 || fail "vdi raycast"
if ! full=$("$VDI" render "$tmp/p.vdi" -o "$tmp/full.png" --orbit 10 --json 2>"$tmp/err"); then
    cat "$tmp/err"
    echo "skip: the gles2 backend cannot start here"
    exit 77
fi
zero=$(VDI_GLES2_LEVEL=0 "$VDI" render "$tmp/p.vdi" -o "$tmp/zero.png" --orbit 10 --json) ||
    fail "VDI_GLES2_LEVEL=0"
coarse=$(VDI_GLES2_LEVEL=1 "$VDI" render "$tmp/p.vdi" -o "$tmp/coarse.png" --orbit 10 --json) ||
    fail "VDI_GLES2_LEVEL=1"
cmp -s "$tmp/full.png" "$tmp/zero.png" || fail "level 0 is not the VDI's image"
[ "$(field "$coarse" gpu_bytes)" -gt "$(field "$full" gpu_bytes)" ] ||
    fail "the coarse level adds no GPU bytes: $coarse / $full"
df=$("$VDI" diff "$tmp/full.png" "$tmp/gt.png" --json)
dc=$("$VDI" diff "$tmp/coarse.png" "$tmp/gt.png" --json)
dfc=$("$VDI" diff "$tmp/coarse.png" "$tmp/full.png" --json)
echo "at 10 degrees vs raycast: full $df, coarse level $dc"
# a different, coarser image of the same view: below the full one, but
# within the error a 2x coarser sampling gives (a few dB)
between "$(field "$dfc" psnr)" 15 60 || fail "coarse vs full: $dfc"
between "$(field "$dc" psnr)" "$(awk -v p="$(field "$df" psnr)" 'BEGIN { print p - 10 }')" \
    "$(field "$df" psnr)" || fail "coarse level vs raycast: $dc (full: $df)"
if VDI_GLES2_LEVEL=2 "$VDI" render "$tmp/p.vdi" -o "$tmp/bad.png" >"$tmp/out" 2>&1; then
    fail "VDI_GLES2_LEVEL=2 accepted"
fi
grep -q "VDI_GLES2_LEVEL" "$tmp/out" || fail "VDI_GLES2_LEVEL=2: $(cat "$tmp/out")"
echo "PASS"
