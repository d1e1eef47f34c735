#!/bin/sh
# tests/bricks/test_brick_cli.sh — `vdi encode --brick` and `vdi merge`
# (spec §15, ../shared/CLI.md): four bricks of a phantom merge, in any
# order, to the same bytes; the result validates, has the single-process
# encode's supersegment count within 5 %, and its runtime-cpu images are
# within 50 dB of the single-process encode's at the generating view and
# 45 dB at 10°; with --shade, bricks of an x/y split seen down z merge to
# the codes of the single-process shaded encode bit for bit, and from the
# default camera within the tolerances above; raw and uncompressed NRRD
# bricks read only their bytes and ghost layer (two voxels more with
# --shade); every bad input is refused naming both files (shaded and
# unshaded bricks too), and nothing is written.
set -eu
VDI="${BUILD:-build}/bin/vdi"
[ -x "$VDI" ] || { echo "no $VDI (run make first)"; exit 1; }
VDI="$(cd "$(dirname "$VDI")" && pwd)/vdi"   # the test works in $tmp
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
fail() { echo "FAIL: $*"; exit 1; }
field() { printf '%s\n' "$1" | sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p"; }
psnr() { "$VDI" diff "$1" "$2" --json | sed -n 's/.*"psnr":\([^,}]*\).*/\1/p'; }
atleast() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a >= b) }'; }

P=phantom:shepp-logan:40
S="--size 48x48"
"$VDI" encode $P -o "$tmp/full.vdi" $S >/dev/null
# Four bricks: x halves, the upper half cut in y, one of those in z.
set -- 0,0,0,20,40,40 20,0,0,40,24,40 20,24,0,40,40,17 20,24,17,40,40,40
i=0
for b in "$@"; do
    "$VDI" encode $P -o "$tmp/b$i.vdi" $S --brick "$b" >/dev/null
    i=$((i + 1))
done
"$VDI" info "$tmp/b1.vdi" | grep -q "brick = 20,0,0,40,24,40" || fail "no brick in the meta"
"$VDI" info "$tmp/b1.vdi" | grep -q "volume = 40,40,40" || fail "no volume in the meta"
cd "$tmp"
"$VDI" merge b0.vdi b1.vdi b2.vdi b3.vdi -o m1.vdi >/dev/null
"$VDI" merge b3.vdi b2.vdi b1.vdi b0.vdi -o m2.vdi >/dev/null
json=$("$VDI" merge b1.vdi b3.vdi b0.vdi b2.vdi -o m3.vdi --json 2>/dev/null)
cmp -s m1.vdi m2.vdi && cmp -s m1.vdi m3.vdi || fail "the input order changed the bytes"
[ "$(field "$json" bricks)" = 4 ] || fail "merge JSON: $json"
[ "$("$VDI" validate m1.vdi)" = valid ] || fail "the merged VDI does not validate"
"$VDI" info m1.vdi | grep -q "brick =" && fail "the merged VDI is still marked partial"
a=$(field "$("$VDI" info full.vdi --json)" supersegments)
b=$(field "$json" supersegments)
awk -v a="$a" -v b="$b" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 0.05 * a) }' ||
    fail "supersegments $b against $a single-process"
for o in 0 10; do
    "$VDI" render full.vdi --backend cpu --orbit $o -o f$o.png >/dev/null
    "$VDI" render m1.vdi --backend cpu --orbit $o -o m$o.png >/dev/null
done
p0=$(psnr f0.png m0.png); p10=$(psnr f10.png m10.png)
atleast "$p0" 50 || fail "generating view: $p0 dB"
atleast "$p10" 45 || fail "10 degrees: $p10 dB"
echo "4 bricks: $b supersegments against $a; $p0 dB at 0, $p10 dB at 10 degrees"

# --shade. Down z (--ortho --elevation 90) each ray stays in one brick of an
# x/y split, so each list is one brick's and the merge keeps its codes: the
# dump is the single-process one but for the partial meta. A brick's
# gradient reads past its faces (one-sided only at the volume's faces).
Z="$S --ortho --elevation 90 --shade"
"$VDI" encode $P -o sz.vdi $Z >/dev/null
i=0
for b in 0,0,0,13,40,40 13,0,0,40,24,40 13,24,0,27,40,40 27,24,0,40,40,40; do
    "$VDI" encode $P -o sz$i.vdi $Z --brick "$b" >/dev/null 2>&1 || fail "--shade --brick $b"
    i=$((i + 1))
done
"$VDI" merge sz2.vdi sz0.vdi sz3.vdi sz1.vdi -o szm.vdi >/dev/null
"$VDI" dump sz.vdi >sz.txt
"$VDI" dump szm.vdi | grep -v -E '^meta (volume|range|sample-length|ert|max-per-list|bricks)=' \
    >szm.txt
grep -q '^meta shade=lambert, headlight$' szm.txt || fail "the merged VDI has no shade key"
cmp -s sz.txt szm.txt || fail "shaded bricks down z: not the single-process codes" \
    "($(diff sz.txt szm.txt | grep -c '^>') lines differ)"
# From the default camera: the tolerances of the unshaded bricks.
"$VDI" encode $P -o sfull.vdi $S --shade >/dev/null
i=0
for b in 0,0,0,20,40,40 20,0,0,40,24,40 20,24,0,40,40,17 20,24,17,40,40,40; do
    "$VDI" encode $P -o s$i.vdi $S --shade --brick "$b" >/dev/null 2>&1
    i=$((i + 1))
done
json=$("$VDI" merge s0.vdi s1.vdi s2.vdi s3.vdi -o sm.vdi --json 2>/dev/null)
[ "$("$VDI" validate sm.vdi)" = valid ] || fail "the merged shaded VDI does not validate"
a=$(field "$("$VDI" info sfull.vdi --json)" supersegments)
b=$(field "$json" supersegments)
awk -v a="$a" -v b="$b" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 0.05 * a) }' ||
    fail "shaded: supersegments $b against $a single-process"
for o in 0 10; do
    "$VDI" render sfull.vdi --backend cpu --orbit $o -o f$o.png >/dev/null
    "$VDI" render sm.vdi --backend cpu --orbit $o -o m$o.png >/dev/null
done
p0=$(psnr f0.png m0.png); p10=$(psnr f10.png m10.png)
atleast "$p0" 50 || fail "shaded, generating view: $p0 dB"
atleast "$p10" 45 || fail "shaded, 10 degrees: $p10 dB"
echo "shaded bricks: the single-process codes down z; 4 bricks: $b supersegments" \
    "against $a, $p0 dB at 0, $p10 dB at 10 degrees"

# Bad inputs: exit 2, one line naming both files, OUT untouched.
"$VDI" encode $P -o cam.vdi $S --brick 20,24,17,40,40,40 --azimuth 31 >/dev/null
"$VDI" encode $P -o size.vdi --size 48x40 --brick 20,24,17,40,40,40 >/dev/null
"$VDI" encode phantom:marschner-lobb:40 -o vol.vdi $S --tf phantom \
    --brick 20,24,17,40,40,40 >/dev/null
"$VDI" encode $P -o tf.vdi $S --tf ct-bone --brick 20,24,17,40,40,40 >/dev/null
"$VDI" encode $P -o over.vdi $S --brick 10,0,0,40,24,40 >/dev/null
head -c 300 b3.vdi >cut.vdi
echo keep >out.vdi
refuse() {   # WANT-IN-MESSAGE FILE... : merge must fail naming them
    want=$1; shift
    if "$VDI" merge "$@" -o out.vdi >/dev/null 2>err; then fail "merged: $*"; fi
    [ $(wc -l <err) -eq 1 ] || fail "not one line: $(cat err)"
    grep -q "$want" err || fail "'$want' not in: $(cat err)"
    [ "$(cat out.vdi)" = keep ] || fail "out.vdi changed by: $*"
}
refuse "b0.vdi and cam.vdi: different cameras" b0.vdi b1.vdi b2.vdi cam.vdi
refuse "b0.vdi and size.vdi: different sizes" size.vdi b0.vdi b1.vdi b2.vdi
refuse "b0.vdi and vol.vdi: different volumes" b0.vdi vol.vdi b1.vdi b2.vdi
refuse "b0.vdi and tf.vdi: different transfer functions" b0.vdi b1.vdi b2.vdi tf.vdi
refuse "b0.vdi and s1.vdi: different shading" b0.vdi s1.vdi b2.vdi b3.vdi
refuse "b0.vdi and over.vdi: bricks overlap" b0.vdi over.vdi b2.vdi b3.vdi
refuse "b0.vdi and b2.vdi: a brick is missing (no input covers voxel 20,24,17" \
    b2.vdi b0.vdi b1.vdi
refuse "b0.vdi and b0.vdi: bricks overlap" b0.vdi b0.vdi b1.vdi b2.vdi b3.vdi
refuse "full.vdi: not a partial VDI" b0.vdi full.vdi
refuse "cut.vdi: " b0.vdi b1.vdi b2.vdi cut.vdi
refuse "nosuch.vdi" b0.vdi nosuch.vdi
rc=0; "$VDI" merge b0.vdi >/dev/null 2>&1 || rc=$?
[ "$rc" = 1 ] || fail "merge without -o: exit $rc, not 1"

# --brick usage errors exit 1 (a box outside the volume, empty, malformed;
# --budget, which would choose one gamma per brick).
for bad in 0,0,0,41,40,40 5,0,0,5,40,40 1,2,3 a,b,c,d,e,f; do
    rc=0; "$VDI" encode $P -o x.vdi $S --brick "$bad" >/dev/null 2>&1 || rc=$?
    [ "$rc" = 1 ] || fail "--brick $bad: exit $rc, not 1"
done
rc=0; "$VDI" encode $P -o x.vdi $S --brick 0,0,0,20,40,40 --budget 3 >/dev/null 2>&1 || rc=$?
[ "$rc" = 1 ] || fail "--brick with --budget: exit $rc, not 1"
[ ! -e x.vdi ] || fail "x.vdi written by a refused encode"

# Raw and uncompressed NRRD bricks read only their bytes: voxels x >= 14
# (past brick [0, 12) and its ghost layer up to voxel 13, which a step's
# neighbours one step either side reach) are poisoned in a second copy,
# x >= 15 (past the ghost layer of --shade) in a third, and the brick
# encodes to the same bytes (same relative paths).
python3 - <<'PY'
n = 24
clean = bytearray(); poison = bytearray(); shade = bytearray()
for z in range(n):
    for y in range(n):
        for x in range(n):
            r = ((x - 11.5) ** 2 + (y - 11.5) ** 2 + (z - 11.5) ** 2) ** 0.5
            v = 200 if r < 6 else 90 if r < 10 else 0
            clean.append(v); poison.append(255 if x >= 14 else v)
            shade.append(255 if x >= 15 else v)
hdr = b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 24 24 24\nencoding: raw\n\n"
nhdr = b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 24 24 24\nencoding: raw\ndata file: v.raw\n"
for d, data in (("c", clean), ("p", poison), ("s", shade)):
    import os
    os.mkdir(d)
    open(d + "/v.raw", "wb").write(data)
    open(d + "/v.nrrd", "wb").write(hdr + data)
    open(d + "/v.nhdr", "wb").write(nhdr)
PY
for input in raw:v.raw:24x24x24:u8 v.nrrd v.nhdr; do
    for d in c p; do
        (cd $d && "$VDI" encode "$input" -o brick.vdi --size 32x32 --tf ct-soft \
            --brick 0,0,0,12,24,24 --range 0,255 >/dev/null) || fail "$input brick in $d"
    done
    cmp -s c/brick.vdi p/brick.vdi || fail "$input: the brick read voxels outside its ghost layer"
    for d in c s; do
        (cd $d && "$VDI" encode "$input" -o shaded.vdi --size 32x32 --tf ct-soft --shade \
            --brick 0,0,0,12,24,24 --range 0,255 >/dev/null) || fail "$input shaded brick in $d"
    done
    cmp -s c/shaded.vdi s/shaded.vdi ||
        fail "$input: the shaded brick read voxels outside its ghost layer"
    # The streamed range reads the whole file: without --range they differ.
    (cd c && "$VDI" encode "$input" -o r.vdi --size 32x32 --tf ct-soft --brick 0,0,0,12,24,24 \
        >/dev/null && "$VDI" info r.vdi | grep -q "range = 0,200") || fail "$input: streamed range"
done
# A truncated raw input fails naming the file.
head -c 5000 c/v.raw >c/short.raw
if (cd c && "$VDI" encode raw:short.raw:24x24x24:u8 -o s.vdi --size 32x32 \
        --brick 0,0,12,24,24,24 --range 0,255 >/dev/null 2>../err); then
    fail "truncated raw brick accepted"
fi
grep -q "short.raw" err || fail "truncated: $(cat err)"
echo "bad inputs refused; bricks of raw, .nrrd and .nhdr read only their bytes (shaded too)"
