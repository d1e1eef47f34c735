#!/bin/sh
# Every conformance file through `vdi validate` (and `vdi info`): valid files
# print "valid" and exit 0; invalid ones exit 2, print "invalid: RULE ..."
# with the rule of their MANIFEST line and one stderr line naming the file.
# Under a sanitizer build (BUILD other than build) each start of the tool
# costs much, and the library is checked file by file by test_conformance,
# so that pass takes the valid files and the first file of each rule only.
set -eu
B=${BUILD:-build}
VDI="$B/bin/vdi"
D=spec/conformance/files
n=0
fail=0
prev=
err=$(mktemp)
trap 'rm -f "$err"' EXIT
while read -r name expect rest; do
    if [ "$B" != build ] && [ "$expect" != valid ] && [ "$expect" = "$prev" ]; then
        continue
    fi
    prev=$expect
    n=$((n + 1))
    set +e
    out=$("$VDI" validate "$D/$name" 2>"$err")
    rc=$?
    set -e
    if [ "$expect" = valid ]; then
        if [ $rc -ne 0 ] || [ "$out" != valid ]; then
            echo "FAIL $name: expected valid, got rc $rc: $out"; fail=$((fail + 1))
        fi
        if ! "$VDI" info --json "$D/$name" >/dev/null 2>"$err"; then
            echo "FAIL $name: vdi info failed: $(cat "$err")"; fail=$((fail + 1))
        fi
    else
        case "$out" in
            "invalid: $expect "*) ;;
            *) echo "FAIL $name: expected $expect, got rc $rc: $out"; fail=$((fail + 1)) ;;
        esac
        if [ $rc -ne 2 ] || [ "$(wc -l <"$err")" -ne 1 ] || ! grep -q "$name: $expect" "$err"; then
            echo "FAIL $name: rc $rc, stderr: $(cat "$err")"; fail=$((fail + 1))
        fi
        set +e
        "$VDI" info "$D/$name" >/dev/null 2>&1
        rc=$?
        set -e
        if [ $rc -ne 2 ]; then
            echo "FAIL $name: vdi info exit $rc on an invalid file"; fail=$((fail + 1))
        fi
    fi
done <"$D/MANIFEST"
echo "vdi validate: $n files, $fail failures"
[ $fail -eq 0 ]
