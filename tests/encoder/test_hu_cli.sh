#!/bin/sh
# tests/encoder/test_hu_cli.sh — `vdi encode` picks the Hounsfield-unit form
# of ct-bone for a volume whose file says HU (NRRD `sample units: HU`) and
# the normalised form otherwise, and the two views differ (#17 item 9).
set -eu
VDI=${BUILD:-build}/bin/vdi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# 16^3 int16: air (-1000) with a cube of soft tissue (40) and a bone core (700).
python3 - "$tmp/ct.raw" <<'PY'
import struct, sys
v = []
for z in range(16):
    for y in range(16):
        for x in range(16):
            inner = all(3 <= c < 13 for c in (x, y, z))
            core = all(6 <= c < 10 for c in (x, y, z))
            v.append(700 if core else 40 if inner else -1000)
open(sys.argv[1], "wb").write(struct.pack("<%dh" % len(v), *v))
PY
for hu in 0 1; do
    {
        printf 'NRRD0005\ntype: short\ndimension: 3\nsizes: 16 16 16\nendian: little\n'
        [ $hu = 1 ] && printf 'sample units: HU\n'
        printf 'encoding: raw\ndata file: ct.raw\n'
    } >"$tmp/ct$hu.nhdr"
    "$VDI" encode "$tmp/ct$hu.nhdr" --tf ct-bone --size 32x32 -o "$tmp/ct$hu.vdi" \
        --image "$tmp/ct$hu.png" >/dev/null || fail "encode ct$hu"
done
"$VDI" info "$tmp/ct1.vdi" | grep -q 'tf = ct-bone (HU)' || fail "HU volume: not ct-bone (HU)"
"$VDI" info "$tmp/ct0.vdi" | grep -q 'tf = ct-bone$' || fail "volume without HU: not ct-bone"
# 40 HU is clear in ct-bone (HU) but 0.61 of min..max normalised, where the
# normalised ramp is opaque: the images must differ.
"$VDI" diff "$tmp/ct0.png" "$tmp/ct1.png" --json >"$tmp/d.json" 2>/dev/null || true
python3 -c "
import json, sys
d = json.load(open('$tmp/d.json'))
sys.exit(0 if d.get('rmse', 0) > 0 else 1)" || fail "HU and normalised images equal ($(cat "$tmp/d.json"))"
echo "HU presets: ct-bone (HU) for a HU volume, ct-bone otherwise"
