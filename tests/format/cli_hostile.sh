#!/bin/sh
# The tools on hostile input (#16): `vdi info` escapes what a file's meta
# could send to a terminal (item 9); the conformance dump escapes '=', '\',
# LF and CR in meta lines (item 14); a failed command leaves its outputs as
# they were, and SIGTERM during a write leaves no temporary file (item 6);
# the GLES2 backend refuses what the CPU backend refuses (item 8).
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
# Item 6: a command that fails after its computation changes no output.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$VDI" encode phantom:shepp-logan:16 -o "$tmp/keep.vdi" --image "$tmp/keep.png" >/dev/null
cp "$tmp/keep.vdi" "$tmp/orig.vdi"
cp "$tmp/keep.png" "$tmp/orig.png"
set +e
"$VDI" encode phantom:shepp-logan:16 --orbit 30 -o "$tmp/keep.vdi" \
    --image /nonexistent/gt.png >/dev/null 2>&1
rc=$?
set -e
if [ $rc -ne 2 ] || ! cmp -s "$tmp/keep.vdi" "$tmp/orig.vdi"; then
    echo "FAIL encode with an unwritable --image: rc $rc, and keep.vdi changed"
    fail=$((fail + 1))
fi
left() { ls "$tmp" | grep -v -x -e keep.vdi -e keep.png -e orig.vdi -e orig.png || true; }
if [ -n "$(left)" ]; then
    echo "FAIL files left behind: $(left)"; fail=$((fail + 1))
fi
# SIGTERM at the rename of a complete temporary file: the write finishes
# (the signal is held), then the signal ends the command; nothing is left
# beside the outputs. The shim is a plain build's: the sanitizer pass skips.
if [ "$B" = build ] && [ -f "$B/tests/kill_at_rename.so" ]; then
    for extra in "" "--image $tmp/keep.png"; do
        set +e
        # shellcheck disable=SC2086
        KILL_AT_RENAME=keep LD_PRELOAD="$PWD/$B/tests/kill_at_rename.so" \
            "$VDI" encode phantom:shepp-logan:16 --orbit 60 -o "$tmp/keep.vdi" $extra \
            >/dev/null 2>&1
        rc=$?
        set -e
        if [ $rc -ne 143 ]; then
            echo "FAIL SIGTERM at rename ($extra): rc $rc, want 143"; fail=$((fail + 1))
        fi
        if [ -n "$(left)" ]; then
            echo "FAIL SIGTERM at rename ($extra) left: $(left)"; fail=$((fail + 1))
        fi
        if ! "$VDI" validate "$tmp/keep.vdi" >/dev/null 2>&1 ||
           cmp -s "$tmp/keep.vdi" "$tmp/orig.vdi"; then
            echo "FAIL SIGTERM at rename ($extra): keep.vdi is not the new, valid file"
            fail=$((fail + 1))
        fi
        cp "$tmp/orig.vdi" "$tmp/keep.vdi"
    done
fi
# Item 8: files breaking the header's and the lists' semantic rules are
# refused by `vdi render --backend gles2` with their rule, as by the CPU
# backend (skipped where no GLES2 context opens).
if "$VDI" render "$D/valid_smooth.vdi" --backend gles2 -o "$tmp/v.png" >/dev/null 2>&1; then
    for f in R-0209_projection_row3_not_perspective R-0210_far_not_after_near \
             R-0210_far_minus_near_overflows R-0211_bounds_inf R-0212_up_zero \
             R-0301_front_after_back R-0302_overlapping_supersegments; do
        for be in gles2 cpu; do
            set +e
            "$VDI" render "$D/$f.vdi" --backend $be -o "$tmp/x.png" >/dev/null 2>"$tmp/err"
            rc=$?
            set -e
            if [ $rc -ne 2 ] || ! grep -q "${f%%_*}" "$tmp/err"; then
                echo "FAIL render --backend $be $f: rc $rc: $(cat "$tmp/err")"
                fail=$((fail + 1))
            fi
        done
    done
else
    echo "no GLES2 context: the render checks of item 8 are skipped"
fi
echo "cli_hostile: $fail failures"
[ $fail -eq 0 ]
