# lib.sh — shared by the shell tests of tests/samples (sourced; POSIX sh).
# Needs BUILD set; defines VDI, PROBE and the helpers below.
VDI=$BUILD/bin/vdi
PROBE=$BUILD/tests/png_probe

fail() { echo "FAIL: $*"; exit 1; }
skip() { echo "$*"; exit 77; }

# PSNR in dB of two PNGs (vdi diff --json).
psnr() {
    "$VDI" diff "$1" "$2" --json | sed -n 's/.*"psnr":\([-0-9.eE+]*\).*/\1/p'
}

# at_least VALUE MIN: true when the number VALUE >= MIN.
at_least() {
    awk -v v="$1" -v m="$2" 'BEGIN { exit !(v != "" && v + 0 >= m + 0) }'
}

# A virtual X server for one command: xvfb_run WxH COMMAND... (need_xvfb
# first, in the test's own shell, so that its skip ends the test)
need_xvfb() {
    command -v xvfb-run >/dev/null 2>&1 || skip "xvfb-run not installed (Debian: xvfb xauth)"
}
xvfb_run() {
    size=$1
    shift
    xvfb-run -a -s "-screen 0 ${size}x24 -nolisten tcp" "$@"
}

# gl_run LOG COMMAND...: runs a program that uses Mesa's GL (or a script
# that runs such programs) with its stderr in LOG and returns its exit
# status. Under ASan, LeakSanitizer reports leaks that are not ours and
# cannot be suppressed by name: Mesa's eglTerminate (glfwTerminate calls
# it too) dlclose()s the driver, and GLFW dlclose()s the X11 libraries it
# dlopen()ed, before the leak check; what they still pointed to is then
# reported with unsymbolized frames ("<unknown module>", or an address
# attributed to the executable that addr2line cannot place). A process
# that skips eglTerminate reports no leak at all. So here a leak report
# does not change the exit status (LSAN_OPTIONS exitcode=0), and
# check_leaks fails the test when a reported leak has a symbolized frame
# ("#N 0x... in FUNCTION"): every allocation of ours, and of the libraries
# we call directly, has one.
gl_run() {
    log=$1
    shift
    rc=0
    (
        LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}exitcode=0"
        export LSAN_OPTIONS
        "$@"
    ) 2>"$log" || rc=$?
    check_leaks "$log" "$*"
    return $rc
}

# check_leaks LOG WHAT: fails when LOG holds a leak with a symbolized frame.
check_leaks() {
    if grep -q 'ERROR: LeakSanitizer' "$1" &&
        awk '/^ *#[1-9][0-9]* 0x[0-9a-f]+ in / { named = 1 } END { exit !named }' "$1"
    then
        cat "$1"
        fail "a leak outside the GL driver and GLFW's unloaded libraries: $2"
    fi
}
