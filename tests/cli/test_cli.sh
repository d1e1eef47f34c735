#!/bin/sh
# test_cli.sh — the conventions of ../shared/CLI.md, checked on the built
# tool as a user calls it (issue #17 items 1-7). Tiny volumes: a few seconds.
set -eu
BUILD=${BUILD:-build}
VDI=$BUILD/bin/vdi
C=spec/conformance/files
fail() { echo "FAIL: $*"; exit 1; }
tmp=$(mktemp -d)
trap 'chmod -R u+w "$tmp"; rm -rf "$tmp"' EXIT
out=$tmp/out
err=$tmp/err

# run EXPECTED_RC COMMAND...: stdout in $out, stderr in $err.
run() {
    want=$1
    shift
    rc=0
    "$@" >"$out" 2>"$err" || rc=$?
    [ "$rc" -eq "$want" ] || { cat "$err"; fail "exit $rc, expected $want: $*"; }
}
# usage_error COMMAND...: exit 1, nothing on stdout, at most two lines on
# stderr, the last one pointing at --help.
usage_error() {
    run 1 "$@"
    [ ! -s "$out" ] || fail "a usage error wrote to stdout: $*"
    [ "$(wc -l <"$err")" -le 2 ] || { cat "$err"; fail "more than two lines: $*"; }
    grep -q -- '--help' "$err" || fail "no pointer to --help: $*"
}
has() { grep -q -- "$1" "$err" || { cat "$err"; fail "stderr lacks '$1'"; }; }

# ---- 1. usage errors ----------------------------------------------------------
usage_error "$VDI"
usage_error "$VDI" nosuch
usage_error "$VDI" encode phantom:shepp-logan:16 -o "$tmp/x.vdi" --gamma -1
has "vdi encode: --gamma"
usage_error "$VDI" encode phantom:shepp-logan:16 -o "$tmp/x.vdi" --size
usage_error "$VDI" encode phantom:shepp-logan:16 -o "$tmp/x.vdi" --azimuth north
usage_error "$VDI" raycast phantom:shepp-logan:16
for c in encode raycast render info validate dump diff bench; do
    usage_error "$VDI" $c --no-such-flag
    has "vdi $c: unknown"
    run 0 "$VDI" $c --help
    [ -s "$out" ] && [ ! -s "$err" ] || fail "vdi $c --help: usage on stdout only"
done
usage_error "$VDI" render "$tmp/x.vdi" -o "$tmp/x.png" --backend vulkan
usage_error "$VDI" validate --max-width 0 "$C/valid_rgba.vdi"
[ ! -e "$tmp/x.vdi" ] || fail "a usage error wrote an output"

# ---- 2. I/O errors in errno's words ----------------------------------------------
run 2 "$VDI" info "$tmp/missing.vdi"
has "$tmp/missing.vdi: No such file or directory"
mkdir "$tmp/d.nrrd" "$tmp/d.vdi"
run 2 "$VDI" encode "$tmp/d.nrrd" -o "$tmp/x.vdi"
has "$tmp/d.nrrd: Is a directory"
run 2 "$VDI" info "$tmp/d.vdi"
has "$tmp/d.vdi: Is a directory"
run 2 "$VDI" encode "raw:$tmp/missing.raw:4x4x4:u8" -o "$tmp/x.vdi"
has "$tmp/missing.raw: No such file or directory"
usage_error "$VDI" encode phantom:shepp-logan:16 -o "$tmp/x.vdi" --tf bogus
has "ct-bone"
run 0 "$VDI" encode phantom:shepp-logan:16 --size 24x20 -o "$tmp/a.vdi"
run 2 "$VDI" render "$tmp/a.vdi" --backend cpu -o "$tmp/nodir/x.png"
has "$tmp/nodir/x.png: No such file or directory"
run 2 "$VDI" encode phantom:shepp-logan:16 --size 24x20 -o "$tmp/nodir/x.vdi"
has "No such file or directory"
if [ -w /dev/full ]; then
    run 2 sh -c "\"$VDI\" render \"$tmp/a.vdi\" --backend cpu -o - >/dev/full"
    has "No space left on device"
    run 2 sh -c "\"$VDI\" info \"$tmp/a.vdi\" >/dev/full"
    has "stdout: No space left on device"
fi
if [ "$(id -u)" -ne 0 ]; then
    mkdir "$tmp/ro" && chmod a-w "$tmp/ro"
    run 2 "$VDI" render "$tmp/a.vdi" --backend cpu -o "$tmp/ro/x.png"
    has "$tmp/ro/x.png: Permission denied"
fi

# ---- 3. --flag=value, "-" as output and input ------------------------------------
run 0 "$VDI" encode phantom:shepp-logan:16 --size=24x20 --gamma=0.1 --azimuth=45 -o "$tmp/eq.vdi"
run 0 "$VDI" encode phantom:shepp-logan:16 --size 24x20 --gamma 0.1 --azimuth 45 -o "$tmp/sp.vdi"
cmp -s "$tmp/eq.vdi" "$tmp/sp.vdi" || fail "--flag=value and --flag value differ"
run 0 "$VDI" encode phantom:shepp-logan:16 --size 24x20 --gamma 0.1 --azimuth 45 -o -
# the summary moves to stderr; stdout holds the file, the same bytes
cmp -s "$out" "$tmp/sp.vdi" || fail "encode -o - differs from encode -o FILE"
grep -q supersegments "$err" || fail "encode -o -: no summary on stderr"
run 0 "$VDI" render "$tmp/sp.vdi" --backend cpu -o "$tmp/sp.png"
run 0 sh -c "\"$VDI\" render - --backend=cpu -o - <\"$tmp/sp.vdi\""
cmp -s "$out" "$tmp/sp.png" || fail "render - -o - differs from render FILE -o FILE"
run 0 sh -c "\"$VDI\" info --json - <\"$tmp/sp.vdi\""
grep -q '"width":24' "$out" || fail "info - (stdin)"
run 0 sh -c "\"$VDI\" render \"$tmp/sp.vdi\" --backend cpu --orbit 5 -o - |
             \"$VDI\" diff - \"$tmp/sp.png\" --json"
grep -q '"psnr"' "$out" || fail "diff - (stdin)"
grep -q '"psnr":100' "$out" && fail "diff -: the piped image is not the --orbit 5 one"
run 2 "$VDI" diff "$tmp/d.vdi" "$tmp/sp.png"
has "$tmp/d.vdi: Is a directory"
usage_error "$VDI" diff - -
usage_error "$VDI" render "$tmp/sp.vdi" -o - --json
usage_error "$VDI" encode - -o "$tmp/x.vdi"

# ---- 4. validate FILE... ---------------------------------------------------------
run 0 "$VDI" validate "$C/valid_rgba.vdi" "$C/valid_grey.vdi"
[ "$(cat "$out")" = "$C/valid_rgba.vdi: valid
$C/valid_grey.vdi: valid" ] || { cat "$out"; fail "validate of two valid files"; }
run 2 "$VDI" validate "$C/valid_rgba.vdi" "$C/R-0101_bad_signature.vdi" "$tmp/missing.vdi"
grep -q "^$C/valid_rgba.vdi: valid$" "$out" || fail "validate: the valid file"
grep -q "^$C/R-0101_bad_signature.vdi: invalid: R-0101 " "$out" || fail "validate: the bad file"
grep -q "^$tmp/missing.vdi: invalid: No such file or directory" "$out" || fail "validate: missing"
[ "$(wc -l <"$err")" -eq 2 ] || fail "validate: one stderr line per bad file"
run 2 "$VDI" validate --json "$C/valid_rgba.vdi" "$C/R-0101_bad_signature.vdi"
python3 - "$out" <<'PY' || fail "validate --json"
import json, sys
d = json.load(open(sys.argv[1]))
f = d["files"]
assert d["valid"] is False and len(f) == 2, d
assert f[0]["valid"] is True and f[1]["valid"] is False and f[1]["rule"] == "R-0101", f
PY
# the MANIFEST's raised-limit case: R-0701 by default, R-0702 with --max-all
big=$C/R-0701_offsets_overflow_64_bits.vdi
run 2 "$VDI" validate "$big"
grep -q "^invalid: R-0701 " "$out" || fail "default limits"
run 2 "$VDI" validate --max-all "$big"
grep -q "^invalid: R-0702 " "$out" || fail "--max-all"
run 2 "$VDI" validate --max-width=max --max-height=max --max-pixels=max "$big"
grep -q "^invalid: R-0702 " "$out" || fail "--max-width=max ..."
run 2 "$VDI" validate --max-width 16 "$C/valid_rgba.vdi"
grep -q "^invalid: R-0701 " "$out" || fail "a lowered limit"

# ---- 5. info --json --------------------------------------------------------------
run 0 "$VDI" info --json "$tmp/sp.vdi"
run 0 "$VDI" dump "$tmp/sp.vdi"
mv "$out" "$tmp/sp.dump"
"$VDI" info --json "$tmp/sp.vdi" >"$out"
python3 - "$out" "$tmp/sp.dump" "$tmp/sp.vdi" <<'PY' || fail "info --json fields"
import json, sys
d = json.load(open(sys.argv[1]))
dump = dict(l.split(" ", 1) for l in open(sys.argv[2]).read().splitlines() if " " in l)
head = open(sys.argv[3], "rb").read()[16:20]  # HEAD version_major, version_minor
assert d["version"] == "%d.%d" % (head[0] | head[1] << 8, head[2] | head[3] << 8), d["version"]
assert d["meta"]["source"] == "phantom:shepp-logan:16", d["meta"]
assert d["meta"]["gamma"] == "0.1", d["meta"]
cam = d["camera"]
for k in ("view", "proj", "bounds_min", "bounds_max", "up"):
    want = [float(x) for x in dump[k].split()]
    assert cam[k] == want, (k, cam[k], want)
assert d["depth_near"] == float(dump["depth_near"]) < d["depth_far"] == float(dump["depth_far"])
PY

# ---- 6. dump: the committed canonical dumps --------------------------------------
n=0
for t in "$C"/valid_*.txt; do
    run 0 "$VDI" dump "${t%.txt}.vdi"
    cmp -s "$out" "$t" || fail "vdi dump ${t%.txt}.vdi differs from $t"
    n=$((n + 1))
done
[ $n -gt 0 ] || fail "no committed dumps"
run 2 "$VDI" dump "$C/R-0101_bad_signature.vdi"
[ ! -s "$out" ] || fail "dump of an invalid file printed"
has "R-0101"

# ---- 7. bench --only NOSUCH --------------------------------------------------------
usage_error "$VDI" bench --quick --only NOSUCH --out "$tmp/bench"
has "NOSUCH"
[ ! -e "$tmp/bench" ] || fail "bench --only NOSUCH wrote $tmp/bench"
echo "vdi CLI conventions: ok ($n dumps)"
