#!/bin/sh
# tests/image/test_diff_skimage.sh — `vdi diff` against scikit-image, an
# independent implementation: structural_similarity(gaussian_weights=True,
# sigma=1.5, use_sample_covariance=False, data_range=255, channel_axis=-1)
# (Wang et al. 2004), peak_signal_noise_ratio and the RMSE, on image pairs
# made here (smooth, noisy, blurred, random, one pixel off, odd sizes).
# Uses Debian's own interpreter (/usr/bin/python3, package python3-skimage);
# skips when it is absent.
set -eu
VDI="${BUILD:-build}/bin/vdi"
PY=/usr/bin/python3
if [ ! -x "$PY" ] || ! "$PY" -c 'import numpy, skimage.metrics' 2>/dev/null; then
    echo "skip: /usr/bin/python3 with python3-skimage is not installed"
    exit 77
fi
[ -x "$VDI" ] || { echo "no $VDI (run make first)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

# The PNGs are written with zlib and struct alone, so that neither our
# writer nor another image library is in the loop.
"$PY" - "$tmp" <<'PYEOF'
import struct, sys, zlib
import numpy as np
from skimage.metrics import structural_similarity, peak_signal_noise_ratio

out = sys.argv[1]

def png(path, img):
    h, w, _ = img.shape
    raw = b"".join(b"\0" + img[y].astype(np.uint8).tobytes() for y in range(h))
    def chunk(t, d):
        c = struct.pack(">I", len(d)) + t + d
        return c + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 6)))
        f.write(chunk(b"IEND", b""))

rng = np.random.default_rng(20131)
def smooth(h, w):
    y, x = np.mgrid[0:h, 0:w]
    r = 128 + 100 * np.sin(x / 7.0) * np.cos(y / 11.0)
    g = 60 + 150 * (x + y) / (w + h)
    b = 255 * ((x // 8 + y // 8) % 2) * 0.6 + 40
    return np.clip(np.stack([r, g, b], -1), 0, 255).round()

pairs = []
a = smooth(64, 80)
pairs.append(("noise", a, np.clip(a + rng.normal(0, 12, a.shape), 0, 255).round()))
blur = a.copy()
blur[1:-1, 1:-1] = (a[:-2, 1:-1] + a[2:, 1:-1] + a[1:-1, :-2] + a[1:-1, 2:] + 4 * a[1:-1, 1:-1]) / 8
pairs.append(("blur", a, blur.round()))
pairs.append(("random", rng.integers(0, 256, (40, 52, 3)).astype(float),
              rng.integers(0, 256, (40, 52, 3)).astype(float)))
one = a.copy()
one[30, 40, 1] = 255 - one[30, 40, 1]
pairs.append(("onepixel", a, one))
b = smooth(23, 37)
pairs.append(("odd", b, np.clip(b * 0.9 + 20, 0, 255).round()))
pairs.append(("dark", np.zeros((16, 16, 3)), np.clip(rng.normal(3, 2, (16, 16, 3)), 0, 255).round()))

with open(out + "/expected.txt", "w") as f:
    for name, x, y in pairs:
        png(out + "/" + name + "-a.png", x)
        png(out + "/" + name + "-b.png", y)
        xi, yi = x.astype(np.uint8), y.astype(np.uint8)
        ssim = structural_similarity(xi, yi, gaussian_weights=True, sigma=1.5,
                                     use_sample_covariance=False, data_range=255,
                                     channel_axis=-1)
        rmse = float(np.sqrt(np.mean((x - y) ** 2)))
        psnr = peak_signal_noise_ratio(xi, yi, data_range=255) if rmse > 0 else 100.0
        mx = float(np.max(np.abs(x - y)))
        f.write("%s %.12g %.12g %.12g %.12g\n" % (name, ssim, min(psnr, 100.0), rmse, mx))
PYEOF

fails=0
while read -r name ssim psnr rmse mx; do
    json=$("$VDI" diff "$tmp/$name-a.png" "$tmp/$name-b.png" --json)
    get() { printf '%s\n' "$json" | sed -n "s/.*\"$1\":\([^,}]*\).*/\1/p"; }
    line=$(awk -v n="$name" -v es="$ssim" -v ep="$psnr" -v er="$rmse" -v em="$mx" \
        -v s="$(get ssim)" -v p="$(get psnr)" -v r="$(get rmse)" -v m="$(get max_abs)" 'BEGIN {
        d = s - es; if (d < 0) d = -d
        q = p - ep; if (q < 0) q = -q
        e = r - er; if (e < 0) e = -e
        ok = (d < 2e-6 && q < 1e-4 * (ep > 1 ? ep : 1) && e < 1e-5 * (er > 1 ? er : 1) && m == em)
        printf "%s %s: ssim %s (skimage %s) psnr %s (%s) rmse %s (%s) max %s (%s)\n", \
            ok ? "ok  " : "FAIL", n, s, es, p, ep, r, er, m, em
    }')
    echo "$line"
    case "$line" in FAIL*) fails=$((fails + 1)) ;; esac
done < "$tmp/expected.txt"
[ "$fails" -eq 0 ]
