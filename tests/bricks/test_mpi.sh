#!/bin/sh
# tests/bricks/test_mpi.sh — vdi-mpi under mpirun (../shared/CLI.md): with
# 1, 2, 3, 4 and 8 ranks (--oversubscribe: this machine has 2 cores) on a
# phantom and on the shared CT (skipped when ../shared/data is absent), the
# file validates, its supersegment count is within 5 % of the
# single-process encode's and its runtime-cpu images are within 50 dB of
# that encode's at the generating view and 45 dB at 10°; it has the bytes
# of `vdi merge` over `vdi encode --brick` of the same bricks; the same
# with --shade on the phantom (the merged file says `shade`); a rank that
# fails ends every rank non-zero with its message and no output.
# Normal pass only (an MPI job under ASan is slow and Open MPI leaks by
# design); about 60 s on 2 shared cores.
set -eu
if [ "${BUILD:-build}" != build ]; then
    echo "runs in the normal pass only (Open MPI under ASan/valgrind reports its own leaks)"
    exit 77
fi
MPI="$(pwd)/build/bin/vdi-mpi"
VDI="$(pwd)/build/bin/vdi"
[ -x "$VDI" ] || { echo "no $VDI (run make first)"; exit 1; }
[ -x "$MPI" ] || { echo "no build/bin/vdi-mpi (mpicc absent: packages openmpi-bin libopenmpi-dev)"; exit 77; }
command -v mpirun >/dev/null 2>&1 || { echo "no mpirun (package openmpi-bin)"; exit 77; }
CT="$(pwd)/../shared/data/headsq.nrrd"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
cd "$tmp"
fail() { echo "FAIL: $*"; exit 1; }
# The top-level field (per_rank repeats some names).
field() { printf '%s\n' "$1" | sed 's/,"per_rank".*//' | sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p"; }
psnr() { "$VDI" diff "$1" "$2" --json | sed -n 's/.*"psnr":\([^,}]*\).*/\1/p'; }
atleast() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a >= b) }'; }
# The rank-count is the test's, not the machine's.
RUN="mpirun --allow-run-as-root --oversubscribe"

check() {   # INPUT TF [FLAG]: every rank count against the single-process encode
    input=$1; tf=$2; extra=${3:-}
    F="--size 64x64 --tf $tf --threads 1 $extra"
    "$VDI" encode "$input" -o single.vdi $F >/dev/null
    n0=$(field "$("$VDI" info single.vdi --json)" supersegments)
    for o in 0 10; do "$VDI" render single.vdi --backend cpu --orbit $o -o s$o.png >/dev/null; done
    for np in 1 2 3 4 8; do
        json=$($RUN -np $np "$MPI" encode "$input" -o m.vdi $F --json 2>err) ||
            fail "np $np: $(cat err)"
        [ "$("$VDI" validate m.vdi)" = valid ] || fail "np $np: invalid"
        if [ -n "$extra" ]; then
            "$VDI" info m.vdi | grep -q "shade = lambert, headlight" || fail "np $np: no shade key"
        fi
        n=$(field "$json" supersegments)
        awk -v a="$n0" -v b="$n" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 0.05 * a) }' ||
            fail "np $np: $n supersegments against $n0"
        for o in 0 10; do "$VDI" render m.vdi --backend cpu --orbit $o -o m$o.png >/dev/null; done
        p0=$(psnr s0.png m0.png); p10=$(psnr s10.png m10.png)
        atleast "$p0" 50 || fail "np $np: $p0 dB at the generating view"
        atleast "$p10" 45 || fail "np $np: $p10 dB at 10 degrees"
        echo "$input${extra:+ $extra} np $np: $n supersegments (single $n0), $p0 dB, $p10 dB at 10 degrees"
        if [ $np = 3 ]; then
            # The same bytes as vdi merge of vdi encode --brick of its bricks.
            list=""; i=0
            for b in $(printf '%s\n' "$json" | grep -o '"brick":"[0-9,]*"' | cut -d'"' -f4); do
                "$VDI" encode "$input" -o p$i.vdi $F --brick "$b" >/dev/null
                list="p$i.vdi $list"; i=$((i + 1))
            done
            [ $i = 3 ] || fail "np 3: $i bricks in $json"
            "$VDI" merge $list -o pm.vdi >/dev/null
            cmp -s pm.vdi m.vdi || fail "np 3: not the bytes of vdi merge"
        fi
    done
}

check phantom:shepp-logan:48 phantom
check phantom:shepp-logan:48 phantom --shade
if [ -r "$CT" ]; then
    check "$CT" ct-bone
else
    echo "note: $CT absent, the CT part skipped"
fi

# A failing rank: the raw file ends in the middle of the volume, so the
# ranks whose slabs lie past it fail; every rank exits non-zero, the
# message names the rank and the file, and nothing is written.
python3 -c "open('short.raw', 'wb').write(bytes(40 * 40 * 25))"
echo keep >out.vdi
rc=0
$RUN -np 4 "$MPI" encode raw:short.raw:40x40x40:u8 -o out.vdi --size 32x32 --threads 1 \
    >/dev/null 2>err || rc=$?
[ $rc -ne 0 ] || fail "a truncated input encoded"
grep -q "vdi-mpi: rank [0-9] of 4: short.raw: data: " err || fail "message: $(cat err)"
[ "$(cat out.vdi)" = keep ] || fail "out.vdi changed"
[ -z "$(ls | grep -v -e '^short.raw$' -e '^out.vdi$' -e '^err$' -e '\.png$' -e '\.vdi$')" ] ||
    fail "left behind: $(ls)"
ls .out.vdi* >/dev/null 2>&1 && fail "a temporary file is left"
echo "a failing rank: exit $rc, $(grep -m1 'vdi-mpi: rank' err)"
