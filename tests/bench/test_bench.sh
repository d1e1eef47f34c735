#!/bin/sh
# tests/bench/test_bench.sh — `vdi bench --quick` runs once into a temporary
# folder and writes every output, each well-formed: the CSV files have their
# header and rows of the header's width with numeric fields where numbers
# belong, the summary names the machine and has its tables, the PNG plots
# are PNG files (when gnuplot is on the PATH). No timing is asserted.
set -eu
BUILD=${BUILD:-build}
VDI=$BUILD/bin/vdi
# Under ASan: LeakSanitizer without its TLS scan, whose tracer dies on a
# garbage DTLS entry at exit of this command (tests/reliability/lsan-mesa.supp).
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}use_tls=0"
[ -x "$VDI" ] || { echo "FAIL: $VDI not built"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
out=$tmp/results

# driver_leaks_only: the run finished (summary.md written) and its one
# failure is a LeakSanitizer report whose every stack runs only through
# code with no symbols, "<unknown module>": Mesa's driver, unloaded by
# eglTerminate before the leak check (`vdi render --backend gles2` reports
# the same 112 bytes). A leak of ours shows frames of the vdi binary.
driver_leaks_only() {
    [ -s "$out/summary.md" ] || return 1
    grep -q "ERROR: LeakSanitizer" "$tmp/log" || return 1
    grep -q "ERROR: AddressSanitizer\|runtime error:" "$tmp/log" && return 1
    awk '/^ *#[1-9][0-9]* / && !/<unknown module>/ { ours = 1 } END { exit ours }' "$tmp/log"
}

if ! "$VDI" bench --quick --out "$out" >"$tmp/log" 2>&1; then
    if grep -q "no EGL surfaceless display\|cannot create or bind an OpenGL ES 2" "$tmp/log"; then
        cat "$tmp/log"
        echo "no EGL surfaceless OpenGL ES 2 context on this machine"
        exit 77
    fi
    if driver_leaks_only; then
        echo "note: LeakSanitizer reported only leaks inside the GL driver (no vdi frames)"
    else
        cat "$tmp/log"
        echo "FAIL: vdi bench --quick exited non-zero"
        exit 1
    fi
fi

fail() { echo "FAIL: $*"; exit 1; }

# csv FILE MIN_ROWS TEXT_COLUMNS: same field count on every row, at least
# MIN_ROWS data rows, every column but the listed (1-based) ones a finite
# number.
csv() {
    f=$out/$1
    [ -s "$f" ] || fail "$1 missing or empty"
    awk -F, -v min="$2" -v text="$3" -v name="$1" '
        BEGIN { k = split(text, t, " "); for (i = 1; i <= k; i++) istext[t[i]] = 1 }
        NR == 1 { n = NF; next }
        {
            if (NF != n) { printf "%s line %d: %d fields, header has %d\n", name, NR, NF, n; bad = 1 }
            for (i = 1; i <= NF; i++)
                if (!(i in istext) && $i !~ /^-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?$/) {
                    printf "%s line %d column %d: \"%s\" is not a number\n", name, NR, i, $i; bad = 1
                }
            rows++
        }
        END {
            if (rows < min) { printf "%s: %d rows, expected at least %d\n", name, rows, min; bad = 1 }
            exit bad
        }' "$f" || fail "$1 is malformed"
}

# points.csv: 2 gamma configs x 3 angles + K and budget x 2 angles = 10 rows;
# footprint.csv: the phantom and its grey-TF scene.
csv points.csv 10 "1 2"
csv configs.csv 4 "1 2"
csv footprint.csv 2 "1 5"

# The headers carry the names the issue asks for.
for col in supersegments bytes gles2_frame_ms cpu_ms order_ms raycast_ms speedup_gles2 \
           gles2_rmse gles2_psnr gles2_ssim cpuf_psnr cpuq_psnr angle; do
    head -n 1 "$out/points.csv" | tr , '\n' | grep -qx "$col" || fail "points.csv lacks $col"
done
for col in encode_ms overhead gles2_load_ms gpu_bytes; do
    head -n 1 "$out/configs.csv" | tr , '\n' | grep -qx "$col" || fail "configs.csv lacks $col"
done

# Every view has a real error: PSNR in (0, 100], SSIM in [-1, 1].
awk -F, 'NR > 1 && ($22 <= 0 || $22 > 100 || $23 < -1 || $23 > 1) { print "bad metric on line " NR; bad = 1 }
         END { exit bad }' "$out/points.csv" || fail "points.csv has an impossible metric"

s=$out/summary.md
[ -s "$s" ] || fail "summary.md missing"
for want in "## Machine" "GL_RENDERER" "GL_VERSION" "| CPU |" "## Design" "## Results" \
            "## Footprint" "Best γ and K" "vdi bench --quick"; do
    grep -qF "$want" "$s" || fail "summary.md lacks '$want'"
done
grep -q "^| shepp-logan-64 | gamma 0.03 |" "$s" || fail "summary.md lacks the results table"
if grep -qiE "(^|[^a-z])(nan|inf)([^a-z]|$)" "$out/points.csv" "$out/configs.csv" "$out/footprint.csv"; then
    fail "a CSV file holds NaN or Inf"
fi

if command -v gnuplot >/dev/null 2>&1; then
    for p in error_vs_time gamma error_vs_angle k_budget; do
        f=$out/$p.png
        [ -s "$f" ] || fail "$p.png missing"
        sig=$(od -An -tx1 -N8 "$f" | tr -d ' \n')
        [ "$sig" = "89504e470d0a1a0a" ] || fail "$p.png is not a PNG file"
        grep -qF "($p.png)" "$s" || fail "summary.md does not show $p.png"
    done
else
    grep -q "gnuplot is not on the PATH" "$s" || fail "no plots and no note why"
fi
echo "vdi bench --quick: every output present and well-formed"
