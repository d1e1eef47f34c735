#!/bin/sh
# bench/volume_readers.sh — `make volume-readers`: writes every NRRD variant
# with Teem's unu (types, encodings, byte order, detached headers, a LIST,
# skips, 4-D, flips, permutations, an oblique orientation), NIfTI variants
# with nifti_tool, hostile files of the kinds tests/encoder/test_readers.c
# builds (#16), a 256^3 volume for time and memory, then runs
# build/bench/volume_readers on them and on ../shared/data/*.nrrd and the
# mricron templates. Prints the markdown table of spec/rationale.md.
set -eu
BIN=${1:-build/bench/volume_readers}
U=$(command -v unu || command -v teem-unu || true)
if [ -z "$U" ] || ! command -v nifti_tool >/dev/null 2>&1; then
    echo "needs unu (teem-apps) and nifti_tool (nifti-bin)"; exit 77
fi
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
python3 -c "
import struct, sys
sys.stdout.buffer.write(struct.pack('<%dh' % (64*64*64), *[(i * 7) % 3000 - 1000 for i in range(64*64*64)]))" >"$T/src.raw"
"$U" make -i "$T/src.raw" -t short -s 64 64 64 -e raw -en little -spc LPS \
    -dirs "(1,0,0) (0,1,0) (0,0,1)" -o "$T/base.nrrd"
row() { printf '%s\t%s\n' "$1" "$2" >>"$T/rows"; }
for t in "signed char" uchar short ushort int uint longlong ulonglong float double; do
    f="$T/type_$(echo "$t" | tr ' ' _).nrrd"
    "$U" convert -t "$t" -i "$T/base.nrrd" -o "$f"
    row "type $t, raw" "$f"
done
for e in gzip bzip2 ascii hex; do
    "$U" save -f nrrd -e $e -i "$T/base.nrrd" -o "$T/enc_$e.nrrd"
    row "short, $e" "$T/enc_$e.nrrd"
done
"$U" save -f nrrd -e raw -en big -i "$T/base.nrrd" -o "$T/big.nrrd"; row "short, raw, big endian" "$T/big.nrrd"
"$U" save -f nrrd -e gzip -i "$T/base.nrrd" -o "$T/det.nhdr"; row "detached .nhdr + .raw.gz" "$T/det.nhdr"
for k in $(seq 0 63); do
    "$U" slice -a 2 -p $k -i "$T/base.nrrd" | "$U" save -f nrrd -e raw -o "$T/sl.nhdr" >/dev/null 2>&1
    mv "$T/sl.raw" "$T/slice$k.raw"
done
( cd "$T" && "$U" make -h -i $(for k in $(seq 0 63); do printf 'slice%d.raw ' $k; done) \
    -t short -s 64 64 64 -e raw -en little -o list.nhdr )
row "detached LIST of 64 slices" "$T/list.nhdr"
{ printf 'line one\nline two\nXYZ'; cat "$T/src.raw"; } >"$T/skip.raw"
( cd "$T" && "$U" make -h -i skip.raw -t short -s 64 64 64 -e raw -en little -ls 2 -bs 3 -o skip.nhdr )
row "line skip 2, byte skip 3" "$T/skip.nhdr"
"$U" axinsert -a 0 -i "$T/base.nrrd" -o "$T/ax0.nrrd"; row "4-D, singleton axis 0" "$T/ax0.nrrd"
"$U" join -a 0 -incr -i "$T/base.nrrd" "$T/base.nrrd" "$T/base.nrrd" -o "$T/vec.nrrd"; row "4-D, 3-sample vector axis" "$T/vec.nrrd"
"$U" flip -a 1 -i "$T/base.nrrd" -o "$T/flip.nrrd"; row "space directions, y flipped" "$T/flip.nrrd"
"$U" permute -p 2 0 1 -i "$T/base.nrrd" -o "$T/perm.nrrd"; row "space directions, permuted" "$T/perm.nrrd"
"$U" make -i "$T/src.raw" -t short -s 64 64 64 -e raw -en little -spc RAS \
    -dirs "(1,0,0) (0,0.8,0.6) (0,0,1)" -o "$T/obl.nrrd"; row "space directions, oblique" "$T/obl.nrrd"
python3 -c "
import struct, sys
sys.stdout.buffer.write(struct.pack('<%dh' % (256**3), *([0, 100, 200, 300] * (256**3 // 4))))" >"$T/big.raw"
"$U" make -i "$T/big.raw" -t short -s 256 256 256 -e raw -en little -o "$T/b256.nrrd"
"$U" save -f nrrd -e gzip -i "$T/b256.nrrd" -o "$T/b256gz.nrrd"
row "256^3 short, raw (32 MiB)" "$T/b256.nrrd"
row "256^3 short, gzip" "$T/b256gz.nrrd"
for f in ../shared/data/*.nrrd; do [ -r "$f" ] && row "$(basename "$f") (real CT)" "$f"; done
# hostile (#16)
mkdir -p "$T/h"
printf 'NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: raw\ndata file: ../skip.raw\n' >"$T/h/outside.nhdr"
row "hostile: data file ../ (outside)" "$T/h/outside.nhdr"
printf 'NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: raw\ndata file: /etc/hostname\n' >"$T/h/abs.nhdr"
row "hostile: absolute data file" "$T/h/abs.nhdr"
mkfifo "$T/h/fifo.raw"
printf 'NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: raw\ndata file: fifo.raw\n' >"$T/h/fifo.nhdr"
row "hostile: data file a FIFO" "$T/h/fifo.nhdr"
printf 'NRRD0004\ntype: uchar\0\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n012345678901234567890123' >"$T/h/nul.nrrd"
row "hostile: NUL byte in the header" "$T/h/nul.nrrd"
printf 'NRRD0004\ntype: float\ndimension: 3\nsizes: 4096 4096 4096\nendian: little\nencoding: gzip\n\n' >"$T/h/claim.nrrd"
printf 'x' | gzip >>"$T/h/claim.nrrd"
row "hostile: sizes claim 256 GiB, 1 byte of gzip" "$T/h/claim.nrrd"
printf 'NRRD0004\ntype: float\ndimension: 3\nsizes: 1024 1024 100\nendian: little\nencoding: raw\n\n' >"$T/h/short.nrrd"
row "hostile: sizes claim 400 MiB raw, no data" "$T/h/short.nrrd"
# NIfTI
for f in /usr/share/mricron/templates/ch2bet.nii.gz /usr/share/mricron/templates/inia19-t1-brain.nii.gz \
         /usr/share/mricron/templates/inia19-NeuroMaps.nii.gz; do
    [ -r "$f" ] && row "$(basename "$f") (mricron-data)" "$f"
done
if [ -r /usr/share/mricron/templates/ch2bet.nii.gz ]; then
    ( cd "$T" && nifti_tool -copy_im -prefix ch2.nii -infiles /usr/share/mricron/templates/ch2bet.nii.gz >/dev/null &&
      nifti_tool -mod_nim -mod_field nifti_type 2 -prefix ch2pair.hdr -infiles ch2.nii >/dev/null &&
      nifti_tool -mod_hdr -mod_field srow_x '-1 0 0 90' -prefix ch2flip.nii -infiles ch2.nii >/dev/null &&
      nifti_tool -mod_hdr -mod_field srow_x '1 0.1 0 -90' -prefix ch2obl.nii -infiles ch2.nii >/dev/null &&
      nifti_tool -mod_hdr -mod_field scl_slope 1 -mod_field scl_inter -1024 -prefix ch2hu.nii -infiles ch2.nii >/dev/null )
    row "ch2bet as .nii (nifti_tool)" "$T/ch2.nii"
    row "ch2bet as .hdr/.img pair" "$T/ch2pair.hdr"
    row "ch2bet, sform x flipped" "$T/ch2flip.nii"
    row "ch2bet, sform oblique" "$T/ch2obl.nii"
    row "ch2bet, scl_inter -1024" "$T/ch2hu.nii"
fi
echo "load average: $(cat /proc/loadavg)"
"$BIN" - <"$T/rows"
