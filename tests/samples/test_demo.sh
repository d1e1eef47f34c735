#!/bin/sh
# test_demo.sh — samples/demo/demo.sh (`make demo`):
#   - not root and a package missing: it prints the exact apt-get line for
#     the missing packages only, exits 1 and builds nothing;
#   - a small run (32^3 phantom, 64x64, the build already done, output in a
#     temporary folder): exit 0, a table of the four views whose fields are
#     numbers, at the generating view PSNR >= 40 dB between the GLES2 render
#     and the raycast, and a contact sheet of 4 x 2 cells with its rows
#     (VDI, raycast) and columns (the orbit angles) labelled.
set -eu
BUILD=${BUILD:-build}
. tests/samples/lib.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if command -v dpkg-query >/dev/null 2>&1; then
    mkdir "$tmp/bin"
    printf '#!/bin/sh\necho 1000\n' > "$tmp/bin/id"
    chmod +x "$tmp/bin/id"
    echo "zlib1g-dev vdi-no-such-package" > "$tmp/packages"
    rc=0
    PATH="$tmp/bin:$PATH" DEMO_PACKAGES="$tmp/packages" DEMO_OUT="$tmp/never" \
        sh samples/demo/demo.sh > "$tmp/pk.out" 2>&1 || rc=$?
    cat "$tmp/pk.out"
    [ "$rc" = 1 ] || fail "missing package as non-root: exit $rc, want 1"
    grep -qx 'apt-get install -y --no-install-recommends vdi-no-such-package' "$tmp/pk.out" ||
        fail "no exact apt-get line for the missing package"
    [ ! -e "$tmp/never" ] || fail "it went on after the missing package"
else
    echo "no dpkg-query: the package check is not tested here"
fi

: > "$tmp/none"
rc=0
gl_run "$tmp/demo.err" env DEMO_PACKAGES="$tmp/none" DEMO_SKIP_BUILD=1 DEMO_N=32 \
    DEMO_SIZE=64x64 DEMO_OUT="$tmp/out" BUILD="$BUILD" sh samples/demo/demo.sh \
    > "$tmp/demo.out" || rc=$?
cat "$tmp/demo.out" "$tmp/demo.err"
[ "$rc" = 0 ] || fail "demo exited $rc"
# the demo keeps its programs' stderr in its log
check_leaks "$tmp/out/demo.log" "the demo's programs"
rows=$(awk '/^[0-9]+deg / && NF == 7 && $2 ~ /^[0-9]+$/ && $3 ~ /^[0-9]+$/ &&
            $4 ~ /^[0-9.]+$/ && $5 ~ /^[0-9.]+$/ && $6 ~ /^[0-9.]+$/ && $7 ~ /^[0-9.]+$/' \
       "$tmp/demo.out" | wc -l)
[ "$rows" -eq 4 ] || fail "$rows complete table rows, want 4"
p0=$(awk '$1 == "0deg" { print $6 }' "$tmp/demo.out")
at_least "$p0" 40 || fail "generating view: PSNR $p0 dB between render and raycast"
# 4 x 2 cells of 64x64 with 4 px gaps (276 x 140), a label column of the
# longest row label ("raycast", 7 x 6 px + gap: 46) and a label row (10 + 4)
[ "$("$PROBE" "$tmp/out/contact.png")" = "322 154" ] ||
    fail "contact sheet is not 4x2 cells of 64x64 with a label column and row"
# the labels are drawn: the label column and row hold the ink colour, and the
# cells' corner (the gap colour) does not
if command -v convert >/dev/null 2>&1; then
    ink() { convert "$tmp/out/contact.png" -crop "$1" +repage -format '%[fx:int(maxima.r*255)]' info:; }
    [ "$(ink 46x154+0+0)" -ge 200 ] || fail "no row labels"
    [ "$(ink 322x14+0+0)" -ge 200 ] || fail "no column labels"
    [ "$(ink 4x4+46+14)" -lt 200 ] || fail "ink where no label is"
fi
for d in 0 10 45 90; do
    [ -f "$tmp/out/vdi_$d.png" ] && [ -f "$tmp/out/raycast_$d.png" ] || fail "images of view $d"
done
echo "demo: package line, table, contact sheet"
