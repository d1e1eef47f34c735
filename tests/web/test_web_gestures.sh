#!/bin/sh
# The viewer's gestures (tests/web/gestures.html drives index.html with
# synthesized PointerEvents, then with TouchEvents and MouseEvents): orbit
# angle, pinch zoom, two-finger and right-button pan, double-tap and R
# reset, the wheel, the coarse scale while moving and the full-size frame
# after, and the canvas sized by devicePixelRatio and following a resize.
# Then the page in a phone-sized window (390x844 CSS pixels at 3 device
# pixels each): $BUILD/web-phone.png, which docs/web-phone.png is a copy of.
set -eu
BUILD=${BUILD:-build}
. tests/web/lib.sh
web_need
t=$WEB_TMP
web_phantom 64 160x160 "$t/p.vdi"
web_site "$t/site" "$t/p.vdi"
web_serve "$t/site"
for input in pointer touch; do
    web_dom swiftshader "$WEB_URL/gestures.html?vdi=p.vdi&input=$input" "$t/dom.html"
    web_report "$t/dom.html" "$t/g.json"
    python3 - "$t/g.json" "$input" <<'PY' || fail "gestures ($input events)"
import json, sys
r = json.load(open(sys.argv[1]))
for c in r["checks"]:
    print("%-5s %s: %s" % ("ok" if c["ok"] else "FAIL", sys.argv[2], c["name"]),
          "" if c["ok"] else json.dumps(c["got"]))
if r.get("error"):
    print(r["error"])
sys.exit(0 if r["ok"] else 1)
PY
done

shot=$BUILD/web-phone.png
rm -f "$shot"
timeout 180 chromium --headless --no-sandbox --user-data-dir="$t/phone" $(web_flags swiftshader) \
    --window-size=390,844 --force-device-scale-factor=3 --hide-scrollbars \
    --virtual-time-budget=30000 --screenshot="$shot" "$WEB_URL/index.html?vdi=p.vdi" \
    >"$t/phone.log" 2>&1 || { tail "$t/phone.log"; fail "chromium --screenshot"; }
# the phantom drawn in the middle of a portrait frame, the status line below
"$PROBE" "$shot" >"$t/probe" || fail "$shot unreadable"
cat "$t/probe"
[ "$(cat "$t/probe")" = "1170 2532" ] || fail "$shot is not 1170x2532"
# the middle of the frame (above the status line) is lit: its mean over
# the three channels, 0..1 (ImageMagick)
command -v convert >/dev/null 2>&1 || skip "convert not installed (Debian: imagemagick)"
m=$(convert "$shot" -crop 1170x1300+0+600 -colorspace gray -format '%[fx:mean]' info:)
echo "phone screenshot: mean $m of the middle"
at_least "$m" 0.05 || fail "$shot shows no phantom (mean $m)"
