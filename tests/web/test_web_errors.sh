#!/bin/sh
# The test hook's failures, one sentence each in {"ok":false,"error":…}: a
# file with one flipped byte names the rule `vdi validate` names; a URL
# that does not exist names the server's answer; a file wider than the
# GL's limits (16384 columns, the largest the reader accepts, over
# SwiftShader's) says so; a browser with no WebGL says so. Nothing is drawn in any of them (no PNG).
set -eu
BUILD=${BUILD:-build}
. tests/web/lib.sh
web_need
t=$WEB_TMP
web_phantom 32 48x40 "$t/p.vdi"
# one byte in the middle of the last chunk before the end (a tile's payload)
n=$(wc -c <"$t/p.vdi")
python3 -c 'import sys
p, n = sys.argv[1], int(sys.argv[2])
b = bytearray(open(p, "rb").read()); b[n - 40] ^= 0x5a
open(sys.argv[3], "wb").write(b)' "$t/p.vdi" "$n" "$t/bad.vdi"
rule=$("$VDI" validate "$t/bad.vdi" | sed -n 's/^invalid: \(R-[0-9]*\) .*/\1/p')
[ -n "$rule" ] || fail "vdi validate did not reject the flipped byte"
"$VDI" encode phantom:shepp-logan:32 -o "$t/wide.vdi" --size 16384x8 >/dev/null ||
    fail "cannot encode the 16384x8 file"
web_site "$t/site" "$t/bad.vdi" "$t/wide.vdi"
web_serve "$t/site"

expect() {   # expect JSON WHAT TEXT: ok false and TEXT in the error
    [ "$(web_field "$1" ok)" = false ] || fail "$2: not ok:false: $(cat "$1")"
    e=$(web_field "$1" error)
    echo "$2: $e"
    case $e in *"$3"*) ;; *) fail "$2: the error does not name $3" ;; esac
    case $e in *data:image*) fail "$2: an image with the error" ;; esac
}
web_hook swiftshader "vdi=bad.vdi&path=walk" "$t/r.json"
expect "$t/r.json" "corrupt file" "$rule"
web_hook swiftshader "vdi=missing.vdi" "$t/r.json"
expect "$t/r.json" "missing URL" "404"
web_hook swiftshader "vdi=wide.vdi" "$t/r.json"
expect "$t/r.json" "over the device's limits" "larger than this device can draw"
web_dom swiftshader "$WEB_URL/index.html?vdi=bad.vdi&report=1" "$t/dom.html" --disable-3d-apis
web_report "$t/dom.html" "$t/r.json"
expect "$t/r.json" "no WebGL" "no WebGL"
