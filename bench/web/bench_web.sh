#!/bin/sh
# bench_web.sh OUT_DIR — `make bench-web` (bench/web/README.md): our web
# viewer (build/web, the test hook with &frames=N) and vtk.js (vtk.html)
# on the same volume, camera, transfer function and canvas, one page load
# after the other in the same headless Chromium build on ANGLE over
# SwiftShader, each in a fresh profile; then `vdi diff` of every image
# against `vdi raycast --orbit D`, and report.py's table and plots.
# Environment (set by bench/module.mk): BIN, VTK_CAMERA, WEB_DIR,
# BENCH_WEB_DIR; BENCH_WEB_FRAMES (default 10), BENCH_WEB_FINE (vtk.js's
# finer sample distance in voxels, default 0.25), BENCH_WEB_ANGLES.
set -eu
OUT=${1:-bench/results}
VOL=${BENCH_WEB_VOLUME:-../shared/data/lidc2.nrrd}
FRAMES=${BENCH_WEB_FRAMES:-10}
STEP=0.5            # our encoder's default sample distance, in voxels
FINE=${BENCH_WEB_FINE:-0.25}
ANGLES=${BENCH_WEB_ANGLES:-0 5 10 45 90}
TF=ct-bone
W=$BENCH_WEB_DIR
HERE=$(dirname "$0")

if [ ! -f "$VOL" ]; then
    echo "bench-web: skipped: $VOL is absent"
    exit 0
fi
for tool in node chromium gnuplot python3; do
    command -v $tool >/dev/null 2>&1 || { echo "bench-web: $tool is not installed" >&2; exit 2; }
done
mkdir -p "$W" "$OUT"

echo "bench-web: encoding, ground truths, the volume for vtk.js"
"$BIN/vdi" encode "$VOL" --tf $TF --step $STEP -o "$W/lidc2.vdi" --json > "$W/encode.json"
for d in $ANGLES; do
    "$BIN/vdi" raycast "$VOL" --tf $TF --step $STEP --orbit "$d" -o "$W/raycast_$d.png" --json \
        > "$W/raycast_$d.json"
    # the same raycaster at vtk.js's finer step: what the step alone changes
    "$BIN/vdi" raycast "$VOL" --tf $TF --step $FINE --orbit "$d" -o "$W/raycast_fine_$d.png" \
        --json > "$W/raycast_fine_$d.json"
done
python3 "$HERE/nrrd2vti.py" "$VOL" "$W/lidc2.vti" > "$W/volume.json"
# shellcheck disable=SC2086
"$VTK_CAMERA" "$W/lidc2.vdi" "$FRAMES" $ANGLES > "$W/cameras.json"
cp "$HERE/vtk.html" "$W/vtk.html"
python3 "$HERE/report.py" config "$W" $TF $STEP $FINE

# Both pages from one server on 127.0.0.1: build/ holds web/ and bench-web/.
ROOT=$(dirname "$WEB_DIR")
PORT=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
python3 -m http.server --bind 127.0.0.1 --directory "$ROOT" "$PORT" > "$W/server.log" 2>&1 &
SERVER=$!
trap 'kill $SERVER 2>/dev/null' EXIT INT TERM
i=0
until python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$PORT/')" 2>/dev/null; do
    i=$((i + 1)); [ $i -lt 50 ] || { echo "bench-web: the server did not start" >&2; exit 2; }
    sleep 0.1
done
BASE=http://127.0.0.1:$PORT
WEBREL=$(basename "$WEB_DIR")
BWREL=$(basename "$W")

uptime > "$W/load_before.txt"
for d in $ANGLES; do
    echo "bench-web: VDI viewer, orbit $d"
    cut -d' ' -f1 /proc/loadavg > "$W/load_vdi_$d.txt"
    node "$HERE/run_page.js" \
        "$BASE/$WEBREL/index.html?vdi=../$BWREL/lidc2.vdi&orbit=$d&path=auto&report=1&frames=$FRAMES" \
        "$W/page_vdi_$d.json" 600
done
for sd in $STEP $FINE; do
    echo "bench-web: vtk.js, sample distance $sd voxels"
    cut -d' ' -f1 /proc/loadavg > "$W/load_vtk_$sd.txt"
    node "$HERE/run_page.js" "$BASE/$BWREL/vtk.html?cfg=vtk_$sd.json" "$W/page_vtk_$sd.json" 1800
done
uptime > "$W/load_after.txt"

python3 "$HERE/report.py" report "$W" "$BIN/vdi" "$OUT" $STEP $FINE $ANGLES
