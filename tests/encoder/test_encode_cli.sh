#!/bin/sh
# tests/encoder/test_encode_cli.sh — `vdi encode` and `vdi raycast` end to
# end (../shared/CLI.md): the JSON fields, the file they write (valid, the
# counts `vdi info` reports), --image equal to `vdi raycast` of the same
# flags, --max-per-list and --budget, a TF file, and the exit codes and
# messages of bad input.
set -eu
VDI="${BUILD:-build}/bin/vdi"
[ -x "$VDI" ] || { echo "no $VDI (run make first)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
fail() { echo "FAIL: $*"; exit 1; }
field() { printf '%s\n' "$1" | sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p"; }

# encode: every JSON field of CLI.md, and the one-line summary on stderr.
json=$("$VDI" encode phantom:shepp-logan:40 -o "$tmp/a.vdi" --size 48x40 \
       --image "$tmp/gt.png" --json 2>"$tmp/err")
for k in width height lists nonempty_lists supersegments bytes ms write_ms; do
    [ -n "$(field "$json" $k)" ] || fail "encode JSON lacks $k: $json"
done
[ "$(field "$json" width)" = 48 ] && [ "$(field "$json" lists)" = 1920 ] ||
    fail "size: $json"
grep -q "supersegments in" "$tmp/err" || fail "no summary line on stderr"
[ "$("$VDI" validate "$tmp/a.vdi")" = valid ] || fail "the VDI does not validate"
info=$("$VDI" info "$tmp/a.vdi" --json)
[ "$(field "$info" supersegments)" = "$(field "$json" supersegments)" ] ||
    fail "info disagrees: $info vs $json"
[ "$(field "$info" bytes)" = "$(field "$json" bytes)" ] || fail "bytes: $info vs $json"
[ "$(wc -c <"$tmp/a.vdi" | tr -d ' ')" = "$(field "$json" bytes)" ] || fail "file size"

# raycast: the same image as encode --image (one raycaster, two modes).
rj=$("$VDI" raycast phantom:shepp-logan:40 -o "$tmp/rc.png" --size 48x40 --json 2>/dev/null)
[ -n "$(field "$rj" ms)" ] || fail "raycast JSON lacks ms: $rj"
d=$("$VDI" diff "$tmp/gt.png" "$tmp/rc.png" --json)
[ "$(field "$d" max_abs)" = 0 ] || fail "encode --image differs from raycast: $d"
# --orbit gives another image.
"$VDI" raycast phantom:shepp-logan:40 -o "$tmp/rc30.png" --size 48x40 --orbit 30 >/dev/null
d=$("$VDI" diff "$tmp/rc.png" "$tmp/rc30.png" --json)
[ "$(field "$d" max_abs)" != 0 ] || fail "--orbit 30 changed nothing"

# The cap and the budget.
json=$("$VDI" encode phantom:marschner-lobb:24 -o "$tmp/k.vdi" --size 32x32 \
       --max-per-list 2 --json 2>/dev/null)
info=$("$VDI" info "$tmp/k.vdi" --json)
[ "$(field "$info" max_per_list)" -le 2 ] || fail "cap 2: $info"
for mode in global per-ray; do
    json=$("$VDI" encode phantom:marschner-lobb:24 -o "$tmp/b.vdi" --size 32x32 \
           --budget 3 --budget-mode $mode --json 2>/dev/null)
    s=$(field "$json" supersegments); n=$(field "$json" nonempty_lists)
    awk -v s="$s" -v n="$n" 'BEGIN { exit !(s / n <= 3.6 && s / n >= 1) }' ||
        fail "budget 3 ($mode): $s in $n lists"
done

# A transfer-function file in data units.
printf '# test\nunits data\n0 0 0 0 0\n0.5 1 0.5 0.2 0.1\n1 1 1 1 0.3\n' >"$tmp/tf.txt"
"$VDI" encode phantom:marschner-lobb:24 -o "$tmp/t.vdi" --size 32x32 --tf "$tmp/tf.txt" \
    --step 1 >/dev/null 2>&1 || fail "encode with a TF file"

# Bad input: exit 2 naming the file and the field; usage errors exit 1.
printf 'NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n\n' >"$tmp/bad.nrrd"
set +e
"$VDI" encode "$tmp/bad.nrrd" -o "$tmp/x.vdi" 2>"$tmp/err"; rc=$?
set -e
[ $rc = 2 ] || fail "bad header: exit $rc"
grep -q "bad.nrrd" "$tmp/err" && grep -q "sizes" "$tmp/err" ||
    fail "message does not name the file and field: $(cat "$tmp/err")"
set +e
"$VDI" raycast "$tmp/missing.nii" -o "$tmp/x.png" 2>/dev/null; rc1=$?
"$VDI" encode phantom:shepp-logan:8 2>/dev/null; rc2=$?
"$VDI" encode phantom:shepp-logan:8 -o "$tmp/x.vdi" --gamma -1 2>/dev/null; rc3=$?
"$VDI" raycast phantom:shepp-logan:8 -o "$tmp/x.png" --budget 2 2>/dev/null; rc4=$?
"$VDI" encode phantom:shepp-logan:8 -o "$tmp/x.vdi" --tf "$tmp/none.txt" 2>/dev/null; rc5=$?
set -e
[ $rc1 = 2 ] || fail "missing file: exit $rc1"
[ $rc2 = 1 ] || fail "no -o: exit $rc2"
[ $rc3 = 1 ] || fail "negative gamma: exit $rc3"
[ $rc4 = 1 ] || fail "raycast --budget: exit $rc4"
[ $rc5 = 2 ] || fail "missing TF file: exit $rc5"
"$VDI" encode --help | grep -q -- "--max-per-list" || fail "encode --help"
"$VDI" raycast --help | grep -q -- "--step" || fail "raycast --help"
echo "encode/raycast CLI: all checks passed"
