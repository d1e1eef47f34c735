#!/bin/sh
# bench/web/native.sh [OUT_DIR] — the page in the browser beside the native
# runtime (issue 14 item 7): `make bench-web` writes OUT_DIR/web.md and
# web.csv (default bench/results).
#
# For each VDI (phantom:shepp-logan:128 and, where ../shared/data has it,
# lidc2.nrrd with ct-bone, both encoded at WEB_BENCH_SIZE, default 512x512)
# and each view (WEB_BENCH_VIEWS, degrees of --orbit), both paths:
#   - browser: headless chromium, ANGLE over SwiftShader, the test hook
#     (index.html?vdi=…&orbit=D&path=P&report=1). Error: the hook's PNG
#     (one --dump-dom run) against `vdi raycast` of the view (PSNR, SSIM of
#     `vdi diff`). Times: WEB_BENCH_RUNS page loads without virtual time
#     (real clocks; the report's console line), frame_ms (the view's second
#     draw, to a one-pixel read-back) and load_ms (fetch to renderer).
#   - native: `vdi render --backend gles2` on Mesa llvmpipe (EGL) with
#     VDI_GLES2_PATH=P: the PNG of --orbit D against the same raycast;
#     frame_ms of --repeat 5 (median of 5 frames moving 1 degree from D;
#     the first one includes llvmpipe's shader compilation) and load_ms,
#     WEB_BENCH_RUNS runs.
# Every time is the median of its runs ± their sample standard deviation.
set -eu
OUT=${1:-bench/results}
BUILD=${BUILD:-build}
SIZE=${WEB_BENCH_SIZE:-512x512}
VIEWS=${WEB_BENCH_VIEWS:-"10 45"}
RUNS=${WEB_BENCH_RUNS:-3}
DATA=${WEB_BENCH_DATA:-../shared/data}
. tests/web/lib.sh
web_need
t=$WEB_TMP
csv=$t/web.csv
echo "vdi,view_deg,renderer,path,frame_ms,frame_ms_sd,order_ms,load_ms,load_ms_sd,psnr_db,ssim,runs" >"$csv"

# stats V…: "median sd" of the numbers
stats() {
    printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1; s += $1; q += $1 * $1 }
        END { m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2;
              sd = NR > 1 ? sqrt((q - s * s / NR) / (NR - 1)) : 0;
              printf "%.4g %.2g\n", m, sd }'
}
json() { sed -n "s/.*\"$2\":\([-0-9.eE+]*\).*/\1/p" "$1"; }

# real_report URL OUT: the hook's console line in a run without virtual time
# (chromium in a session of its own, so that all its processes end with it)
REAL_PID=
trap '[ -n "$REAL_PID" ] && kill -KILL -"$REAL_PID" 2>/dev/null; web_cleanup' EXIT
REAL_RUNS=0
real_report() {
    REAL_RUNS=$((REAL_RUNS + 1))
    log=$t/real$REAL_RUNS.log   # one per run: the child opens it after we first look
    setsid chromium --headless --no-sandbox --user-data-dir="$t/real$REAL_RUNS" \
        $(web_flags swiftshader) --enable-logging=stderr --log-level=0 "$1" >/dev/null 2>"$log" &
    pid=$!
    REAL_PID=$pid
    i=0
    while [ $i -lt 1200 ] && ! grep -q 'vdi-report' "$log" 2>/dev/null; do
        sleep 0.1
        i=$((i + 1))
    done
    # SIGTERM first; chromium's orderly shutdown can hang headless, then KILL
    kill -TERM -"$pid" 2>/dev/null || true
    sleep 1
    kill -KILL -"$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    REAL_PID=
    sed -n 's/.*"vdi-report \(.*\)", source: .*/\1/p' "$log" | head -n 1 >"$2"
    grep -q '"ok":true' "$2" || { tail -n 5 "$log"; fail "no report from $1"; }
}

set -- "shepp-logan phantom:shepp-logan:128 phantom"
[ -f "$DATA/lidc2.nrrd" ] && set -- "$@" "lidc2 $DATA/lidc2.nrrd ct-bone"
web_site "$t/site"
web_serve "$t/site"
start=$(date +%s)
for d in "$@"; do
    # shellcheck disable=SC2086
    set -- $d
    name=$1 input=$2 tf=$3
    "$VDI" encode "$input" --tf "$tf" --size "$SIZE" -o "$t/site/$name.vdi" >"$t/enc.txt"
    cat "$t/enc.txt"
    for v in $VIEWS; do
        "$VDI" raycast "$input" --tf "$tf" --size "$SIZE" --orbit "$v" -o "$t/truth.png" >/dev/null
        for path in walk boxes; do
            # browser
            web_hook swiftshader "vdi=$name.vdi&orbit=$v&path=$path" "$t/r.json"
            web_png "$t/r.json" "$t/web.png"
            "$VDI" diff "$t/truth.png" "$t/web.png" --json >"$t/d.json"
            f="" l=""
            for r in $(seq "$RUNS"); do
                real_report "$WEB_URL/index.html?vdi=$name.vdi&orbit=$v&path=$path&report=1" "$t/rr.json"
                f="$f $(json "$t/rr.json" frame_ms)" l="$l $(json "$t/rr.json" load_ms)"
            done
            # shellcheck disable=SC2086
            set -- $(stats $f) $(stats $l)
            echo "$name,$v,browser-swiftshader,$path,$1,$2,0,$3,$4,$(json "$t/d.json" psnr),$(json "$t/d.json" ssim),$RUNS" >>"$csv"
            # native
            f="" l="" o=""
            for r in $(seq "$RUNS"); do
                VDI_GLES2_PATH=$path "$VDI" render "$t/site/$name.vdi" --orbit "$v" --repeat 5 \
                    -o "$t/native.png" --json >"$t/n.json"
                f="$f $(json "$t/n.json" frame_ms)" l="$l $(json "$t/n.json" load_ms)"
                o="$o $(json "$t/n.json" order_ms)"
            done
            o=$(stats $o | cut -d' ' -f1)
            VDI_GLES2_PATH=$path "$VDI" render "$t/site/$name.vdi" --orbit "$v" -o "$t/native.png" >/dev/null
            "$VDI" diff "$t/truth.png" "$t/native.png" --json >"$t/d.json"
            # shellcheck disable=SC2086
            set -- $(stats $f) $(stats $l)
            echo "$name,$v,native-llvmpipe,$path,$1,$2,$o,$3,$4,$(json "$t/d.json" psnr),$(json "$t/d.json" ssim),$RUNS" >>"$csv"
            tail -n 2 "$csv"
        done
    done
done
secs=$(( $(date +%s) - start ))
page=$(cd "$WEB_DIR" && for f in index.html viewer.js viewer.css vdi.js vdi.wasm; do gzip -9c "$f"; done | wc -c)
raw=$(cd "$WEB_DIR" && cat index.html viewer.js viewer.css vdi.js vdi.wasm | wc -c)

mkdir -p "$OUT"
cp "$csv" "$OUT/web.csv"
{
    echo "# The page in the browser beside the native runtime"
    echo
    echo "Written by \`make bench-web-native\` (bench/web/native.sh) on $(date -u +%Y-%m-%d) in ${secs} s, on $(nproc) cores"
    echo "shared with other work (timings under contention), $(chromium --version 2>/dev/null | head -n 1),"
    echo "ANGLE over SwiftShader in the browser, Mesa llvmpipe (EGL) natively. VDIs encoded at"
    echo "$SIZE with the encoder's defaults; error against \`vdi raycast\` of the same view."
    echo "Times: median of $RUNS runs ± their sample standard deviation. Browser frame: the view's"
    echo "second draw to a one-pixel read-back (the test hook's frame_ms, real clocks); native"
    echo "frame: \`vdi render --repeat 5\` frame_ms (median of 5 frames, 1° apart). load: the"
    echo "page's fetch + decode + upload; native: read + decode + upload. The browser's frame"
    echo "redraws an unchanged view, so the box path orders nothing in it; the native frames"
    echo "move, and the box path re-orders each one (order ms, the native median, is part of"
    echo "its frame ms: frame − order is the like-for-like draw). The walk orders nothing. The"
    echo "native frame also reads the whole image back; the browser's reads one pixel."
    echo
    echo "Page: $page bytes gzip -9 in all (index.html, viewer.js, viewer.css, vdi.js, vdi.wasm;"
    echo "$raw bytes uncompressed), without the .vdi."
    echo
    echo "| VDI | view | renderer | path | frame ms | of it, order ms | load ms | PSNR dB | SSIM |"
    echo "|---|---:|---|---|---:|---:|---:|---:|---:|"
    tail -n +2 "$csv" | awk -F, '{ printf "| %s | %s° | %s | %s | %s ± %s | %s | %s ± %s | %.2f | %.4f |\n",
        $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11 }'
    echo
    echo "The box path runs with the fix for sub-pixel snapping (docs/runtime-gles2.md, \"Sub-pixel"
    echo "snapping\"); without it SwiftShader's box path had isolated pixels wrong by 255/255."
} >"$OUT/web.md"
cat "$OUT/web.md"
