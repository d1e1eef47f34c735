# lib.sh — shared by the shell tests of tests/samples (sourced; POSIX sh).
# Needs BUILD set; defines VDI, PROBE and the helpers below.
VDI=$BUILD/bin/vdi
PROBE=$BUILD/tests/png_probe

# Mesa's eglTerminate (also called by glfwTerminate) dlclose()s its driver,
# and two 56-byte blocks the driver still pointed to are then reported by
# LeakSanitizer from an "<unknown module>" that no suppression can name
# (a process that skips eglTerminate reports no leak at all). So the GL
# programs of these tests run without leak detection; every other ASan
# and UBSan check stays on, and the samples' own code is leak-checked by
# test_orbit and test_kiosk_state.
ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
export ASAN_OPTIONS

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

# A virtual X server for one command: xvfb_run WxH COMMAND...
xvfb_run() {
    size=$1
    shift
    command -v xvfb-run >/dev/null 2>&1 || skip "xvfb-run not installed (Debian: xvfb xauth)"
    xvfb-run -a -s "-screen 0 ${size}x24 -nolisten tcp" "$@"
}
