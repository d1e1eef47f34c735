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

# A virtual X server for one command: xvfb_run WxH COMMAND...
xvfb_run() {
    size=$1
    shift
    command -v xvfb-run >/dev/null 2>&1 || skip "xvfb-run not installed (Debian: xvfb xauth)"
    xvfb-run -a -s "-screen 0 ${size}x24 -nolisten tcp" "$@"
}
