#!/bin/sh
# tests/cpu/test_render_conformance.sh — `vdi render --backend cpu` over the
# conformance suite (spec/conformance/files/MANIFEST): every valid file
# renders (exit 0, a PNG); every invalid one is refused with exit 2 and a
# message that names the file and the rule the MANIFEST gives. Never a crash.
set -eu
VDI="${BUILD:-build}/bin/vdi"
DIR=spec/conformance/files
[ -x "$VDI" ] || { echo "no $VDI (run make first)"; exit 1; }
[ -f "$DIR/MANIFEST" ] || { echo "no $DIR/MANIFEST"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
fails=0 n=0
while read -r name rule rest; do
    n=$((n + 1))
    set +e
    "$VDI" render "$DIR/$name" -o "$tmp/out.png" --backend cpu --size 24x20 \
        >/dev/null 2>"$tmp/err"
    rc=$?
    set -e
    if [ "$rule" = valid ]; then
        if [ $rc -ne 0 ] || [ ! -s "$tmp/out.png" ]; then
            echo "FAIL $name: exit $rc: $(cat "$tmp/err")"
            fails=$((fails + 1))
        fi
    elif [ $rc -ne 2 ] || ! grep -q "$name" "$tmp/err" || ! grep -q "$rule" "$tmp/err"; then
        echo "FAIL $name (want $rule): exit $rc: $(cat "$tmp/err")"
        fails=$((fails + 1))
    fi
    rm -f "$tmp/out.png"
done < "$DIR/MANIFEST"
echo "$n files, $fails failures"
[ "$fails" -eq 0 ]
