#!/bin/sh
# tests/run.sh — runs each test given (a program or a .sh script) and counts.
# Exit status of a test: 0 passed, 77 skipped (with a reason on its output),
# anything else failed. Ends with the line "N passed, N failed, N skipped".
# TEST_RUNNER, if set, is put before each program, e.g. "qemu-aarch64 -L /"
# (tests/cross/cross.sh); a script that starts a program of $BUILD puts it
# there itself (tests/gles2/test_gles2_softpipe.sh).
pass=0; fail=0; skip=0; failed=""
for t in "$@"; do
    case "$t" in
        *.sh) cmd="sh $t" ;;
        *) cmd="${TEST_RUNNER:+$TEST_RUNNER }$t" ;;
    esac
    start=$(date +%s)
    out=$($cmd 2>&1); rc=$?
    secs=$(( $(date +%s) - start ))
    case $rc in
        0) pass=$((pass + 1)); echo "PASS $t (${secs}s)" ;;
        77) skip=$((skip + 1)); echo "SKIP $t: $(printf '%s\n' "$out" | tail -n 1)" ;;
        *) fail=$((fail + 1)); failed="$failed $t"
           echo "FAIL $t (exit $rc)"; printf '%s\n' "$out" | tail -n 40 | sed 's/^/    /' ;;
    esac
done
[ -n "$failed" ] && echo "failed:$failed"
echo "$pass passed, $fail failed, $skip skipped"
[ $fail -eq 0 ]
