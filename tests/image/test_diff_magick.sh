#!/bin/sh
# tests/image/test_diff_magick.sh — the PSNR of `vdi diff` against
# ImageMagick's `compare -metric PSNR` (package imagemagick), an independent
# implementation, on image pairs ImageMagick makes itself. Skips when
# `compare` and `convert` are absent.
set -eu
VDI="${BUILD:-build}/bin/vdi"
if ! command -v compare >/dev/null 2>&1 || ! command -v convert >/dev/null 2>&1; then
    echo "skip: ImageMagick (compare, convert) is not installed"
    exit 77
fi
[ -x "$VDI" ] || { echo "no $VDI (run make first)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

convert -size 96x72 gradient:'#2040c0-#f0a010' -depth 8 -type TrueColor "PNG24:$tmp/a.png"
convert "$tmp/a.png" -seed 7 -attenuate 0.5 +noise Gaussian -depth 8 -type TrueColor \
    "PNG24:$tmp/b.png"
convert "$tmp/a.png" -blur 0x1.5 -depth 8 -type TrueColor "PNG24:$tmp/c.png"
convert -seed 3 -size 31x17 plasma:fractal -depth 8 -type TrueColor "PNG24:$tmp/d.png"
convert "$tmp/d.png" -seed 9 +noise Impulse -depth 8 -type TrueColor "PNG24:$tmp/e.png"

fails=0
for pair in a:b a:c b:c d:e; do
    x="$tmp/${pair%%:*}.png"
    y="$tmp/${pair##*:}.png"
    # compare exits 1 when the images differ; the metric goes to stderr.
    ref=$(compare -metric PSNR "$x" "$y" null: 2>&1 || true)
    got=$("$VDI" diff "$x" "$y" --json | sed -n 's/.*"psnr":\([^,}]*\).*/\1/p')
    if awk -v r="$ref" -v g="$got" 'BEGIN { d = r - g; if (d < 0) d = -d; exit !(r + 0 > 0 && d < 1e-3 * r) }'; then
        echo "ok   $pair: psnr $got (ImageMagick $ref)"
    else
        echo "FAIL $pair: psnr $got (ImageMagick $ref)"
        fails=$((fails + 1))
    fi
done
[ "$fails" -eq 0 ]
