#!/bin/sh
# The tools on hostile input (#16): `vdi info` escapes what a file's meta
# could send to a terminal (item 9); the conformance dump escapes '=', '\',
# LF and CR in meta lines (item 14).
set -eu
B=${BUILD:-build}
VDI="$B/bin/vdi"
D=spec/conformance/files
fail=0
ESC=$(printf '\033')
BEL=$(printf '\007')
CR=$(printf '\r')
CSI8=$(printf '\302\233')

# Item 9: valid_meta_escapes.vdi holds ESC [ 2J, an OSC title, BEL, CR LF and
# U+009B in one meta value; none may reach the terminal raw.
out=$("$VDI" info "$D/valid_meta_escapes.vdi")
for c in "$ESC" "$BEL" "$CR" "$CSI8"; do
    if printf '%s' "$out" | LC_ALL=C grep -q "$c"; then
        echo "FAIL vdi info printed a control character raw:"
        printf '%s\n' "$out" | od -c | head -4
        fail=$((fail + 1))
    fi
done
case "$out" in
    *'escape = \x1b[2J\x1b]0;title\x07red\r\nline 2\t\u009b31m'*) ;;
    *) echo "FAIL vdi info: the escaped meta line is not there:"; printf '%s\n' "$out"
       fail=$((fail + 1)) ;;
esac
if [ "$(printf '%s\n' "$out" | grep -c '^  meta ')" -ne 2 ]; then
    echo "FAIL vdi info: a meta value broke its line"; fail=$((fail + 1))
fi
# Item 14: one dump line per pair, '=' only between key and value.
T=$D/valid_meta_escapes.txt
if [ "$(grep -c '^meta ' "$T")" -ne 2 ] ||
   ! grep -qxF 'meta key\=with\\equals=a\=b' "$T"; then
    echo "FAIL $T: meta lines not escaped"; grep -n '' "$T" | sed -n 12,16p
    fail=$((fail + 1))
fi
echo "cli_hostile: $fail failures"
[ $fail -eq 0 ]
