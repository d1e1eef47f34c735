#!/bin/sh
# demo.sh — `make demo`: from a fresh clone to a table of measured numbers.
#   1. the Debian packages of .ci/packages: installed when run as root,
#      otherwise the exact apt-get line is printed and the demo stops;
#   2. builds;
#   3. encodes the Shepp-Logan phantom into out/phantom.vdi;
#   4. renders the generating view and the views rotated by 10, 45 and 90
#      degrees with the GLES2 runtime (`vdi render --backend gles2`);
#   5. raycasts the same views (`vdi raycast ... --orbit D`), the ground truth;
#   6. writes out/*.png, out/contact.png (VDI row over raycast row) and
#      prints view, supersegments, file bytes, render ms, raycast ms, PSNR
#      and SSIM (from `vdi diff --json`).
# Environment: MAKE (default make), BUILD (default build), DEMO_N (phantom
# voxels per side, default 128), DEMO_SIZE (default 256x256: with the build
# from a fresh clone the demo stays under a minute on 2 cores), DEMO_OUT
# (default out). For tests/samples/test_demo.sh: DEMO_PACKAGES (the package
# list file, default .ci/packages) and DEMO_SKIP_BUILD=1 (BUILD is built).
set -eu
cd "$(dirname "$0")/../.."

MAKE=${MAKE:-make}
BUILD=${BUILD:-build}
N=${DEMO_N:-128}
SIZE=${DEMO_SIZE:-256x256}
VIEWS="0 10 45 90"
OUT=${DEMO_OUT:-out}

# ---- 1. packages ------------------------------------------------------------
# NAME:ARCH entries are the target libraries of `make cross`, not the demo's.
PKGS=$(tr -s ' ' '\n' < "${DEMO_PACKAGES:-.ci/packages}" | sed /:/d)
if command -v dpkg-query >/dev/null 2>&1; then
    missing=""
    for p in $PKGS; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' ||
            missing="$missing $p"
    done
    if [ -n "$missing" ]; then
        if [ "$(id -u)" = 0 ]; then
            echo "demo: installing$missing"
            apt-get update -qq
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing
        else
            echo "demo: missing Debian packages; install them as root with:"
            echo "apt-get install -y --no-install-recommends$missing"
            exit 1
        fi
    fi
else
    echo "demo: no dpkg-query (not Debian?): make sure these are installed: $PKGS"
fi

# ---- 2. build ---------------------------------------------------------------
if [ "${DEMO_SKIP_BUILD:-0}" != 1 ]; then
    "$MAKE" --no-print-directory -j2 BUILD="$BUILD" all >/dev/null
fi
VDI=$BUILD/bin/vdi
mkdir -p "$OUT"

# The value of a numeric field of the one-line JSON object in file $2.
json() {
    sed -n "s/.*\"$1\": *\(-\{0,1\}[0-9][0-9.eE+-]*\).*/\1/p" "$2"
}

# Runs a command with its stderr in $OUT/demo.log; on failure shows the
# log and stops.
run() {
    if ! "$@" 2>>"$OUT/demo.log"; then
        echo "demo: failed: $*" >&2
        cat "$OUT/demo.log" >&2
        exit 2
    fi
}

# A number printed with format $1, or "-" when the field was absent or null.
num() {
    if [ -n "$2" ]; then printf "$1" "$2"; else printf '%s' -; fi
}

# ---- 3. encode --------------------------------------------------------------
IN="phantom:shepp-logan:$N"
rm -f "$OUT/demo.log"
run "$VDI" encode "$IN" -o "$OUT/phantom.vdi" --size "$SIZE" --json > "$OUT/encode.json"
segs=$(json supersegments "$OUT/encode.json")
bytes=$(json bytes "$OUT/encode.json")
enc_ms=$(json ms "$OUT/encode.json")

# ---- 4-5. render and raycast every view -------------------------------------
row_vdi=""
row_ray=""
# render ms: the median frame of --repeat 5 (the first frame also compiles the
# shaders and counts fragments; the PNG is that first frame, at exactly d).
for d in $VIEWS; do
    run "$VDI" render "$OUT/phantom.vdi" -o "$OUT/vdi_$d.png" --backend gles2 \
        --orbit "$d" --repeat 5 --json > "$OUT/render_$d.json"
    run "$VDI" raycast "$IN" -o "$OUT/raycast_$d.png" --size "$SIZE" --orbit "$d" \
        --json > "$OUT/raycast_$d.json"
    run "$VDI" diff "$OUT/vdi_$d.png" "$OUT/raycast_$d.png" --json > "$OUT/diff_$d.json"
    row_vdi="$row_vdi $OUT/vdi_$d.png"
    row_ray="$row_ray $OUT/raycast_$d.png"
done

# ---- 6. contact sheet and table ---------------------------------------------
# shellcheck disable=SC2086 # the rows are lists of paths without spaces
run "$BUILD/bin/vdi-contact" -o "$OUT/contact.png" --cols 4 $row_vdi $row_ray

echo "demo: $IN at $SIZE -> $OUT/phantom.vdi ($bytes bytes, $segs supersegments, encode $enc_ms ms)"
printf '%-6s %14s %12s %10s %11s %9s %7s\n' view supersegments "file bytes" \
    "render ms" "raycast ms" "PSNR dB" SSIM
for d in $VIEWS; do
    printf '%-6s %14s %12s %10s %11s %9s %7s\n' "${d}deg" "$segs" "$bytes" \
        "$(num %.1f "$(json frame_ms "$OUT/render_$d.json")")" \
        "$(num %.1f "$(json ms "$OUT/raycast_$d.json")")" \
        "$(num %.2f "$(json psnr "$OUT/diff_$d.json")")" \
        "$(num %.4f "$(json ssim "$OUT/diff_$d.json")")"
done
echo "demo: images in $OUT/ (vdi_D.png, raycast_D.png); side by side: $OUT/contact.png"
