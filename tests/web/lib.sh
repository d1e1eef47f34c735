# lib.sh — shared by the browser tests of tests/web (sourced; POSIX sh).
# Needs BUILD set. Defines VDI, the helpers of tests/samples/lib.sh (fail,
# skip, psnr, at_least) and:
#   web_need                   skip (77) unless chromium, emcc and build/web exist
#   web_serve DIR              serve DIR on 127.0.0.1, a free port: WEB_URL
#   web_dom GL URL OUT [ARG…]  headless chromium --dump-dom of URL into OUT,
#                              GL = swiftshader | llvmpipe (ANGLE over which)
#   web_report DOM OUT.json    the JSON of <pre id="report"> in a dumped DOM
#   web_field JSON KEY         one field of that JSON (strings bare)
#   web_png JSON OUT.png [KEY] its "png" (or KEY's) data URL as a file
#   web_site DIR FILE…         the page, tests/web/*.html and FILE… in DIR
#   web_hook GL QUERY OUT.json the test hook's report for index.html?QUERY
#   web_phantom N WxH OUT.vdi  an encoded Shepp–Logan phantom
# Every temporary thing is under $WEB_TMP, removed (and the server killed)
# on exit. The browser runs with a fresh profile each time.
. tests/samples/lib.sh

WEB_DIR=${WEB_DIR:-$BUILD/web}
WEB_TMP=$(mktemp -d)
WEB_PID=
web_cleanup() {
    [ -n "$WEB_PID" ] && kill "$WEB_PID" 2>/dev/null
    rm -rf "$WEB_TMP"
}
trap web_cleanup EXIT
trap 'exit 2' INT TERM

web_need() {
    # the page is built by emscripten into build/web (make web); the test
    # runs in the normal pass only, as tests/reliability/m32.sh
    [ "$BUILD" = build ] || skip "runs in the normal pass only (the page is one build: build/web)"
    command -v chromium >/dev/null 2>&1 || skip "chromium not installed (Debian: chromium)"
    command -v emcc >/dev/null 2>&1 || skip "emcc not installed (Debian: emscripten)"
    command -v python3 >/dev/null 2>&1 || skip "python3 not installed"
    [ -f "$WEB_DIR/index.html" ] && [ -f "$WEB_DIR/vdi.wasm" ] ||
        fail "$WEB_DIR/index.html or vdi.wasm missing (make web)"
}

# Serves DIR (python's http.server on port 0, which picks a free port and
# names it on its first line); sets WEB_URL to http://127.0.0.1:PORT.
web_serve() {
    log=$WEB_TMP/server.log
    python3 -u -m http.server --bind 127.0.0.1 --directory "$1" 0 >"$log" 2>&1 &
    WEB_PID=$!
    i=0
    while [ $i -lt 100 ]; do
        port=$(sed -n 's/^Serving HTTP on [0-9.]* port \([0-9]*\).*/\1/p' "$log")
        [ -n "$port" ] && break
        kill -0 "$WEB_PID" 2>/dev/null || { cat "$log"; fail "http.server did not start"; }
        sleep 0.1
        i=$((i + 1))
    done
    [ -n "$port" ] || fail "http.server named no port"
    WEB_URL=http://127.0.0.1:$port
}

# web_flags GL: chromium's flags for ANGLE over SwiftShader or over Mesa
# (llvmpipe here, through EGL; chromium blocklists WebGL 1 on it unless told).
web_flags() {
    case $1 in
        swiftshader) echo "--use-angle=swiftshader --enable-unsafe-swiftshader" ;;
        llvmpipe) echo "--use-gl=angle --use-angle=gl-egl --ignore-gpu-blocklist" ;;
        *) fail "web_flags: unknown GL $1" ;;
    esac
}

WEB_RUNS=0
web_dom() {
    gl=$1 url=$2 out=$3
    shift 3
    WEB_RUNS=$((WEB_RUNS + 1))
    profile=$WEB_TMP/profile$WEB_RUNS
    mkdir -p "$profile"
    # shellcheck disable=SC2046
    timeout 180 chromium --headless --no-sandbox --user-data-dir="$profile" \
        $(web_flags "$gl") --virtual-time-budget=30000 "$@" --dump-dom "$url" \
        >"$out" 2>"$WEB_TMP/chromium$WEB_RUNS.log" ||
        { tail -n 20 "$WEB_TMP/chromium$WEB_RUNS.log"; fail "chromium ($gl) on $url"; }
}

web_report() {
    python3 - "$1" "$2" <<'EOF' || fail "no report in $1"
import html, re, sys
dom = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r'<pre id="report"[^>]*>(.*?)</pre>', dom, re.S)
if not m or not m.group(1).strip():
    sys.exit(1)
open(sys.argv[2], "w").write(html.unescape(m.group(1)))
EOF
}

web_field() {
    python3 -c 'import json, sys
v = json.load(open(sys.argv[1])).get(sys.argv[2])
print("" if v is None else (str(v).lower() if isinstance(v, bool) else v))' "$1" "$2"
}

web_png() {
    python3 -c 'import base64, json, sys
u = json.load(open(sys.argv[1]))[sys.argv[3]]
p = "data:image/png;base64,"
assert u.startswith(p)
open(sys.argv[2], "wb").write(base64.b64decode(u[len(p):]))' "$1" "$2" "${3:-png}" ||
        fail "no ${3:-png} in $1"
}

# web_site DIR FILE…: DIR holds the page (links to $WEB_DIR's files), the
# test pages of tests/web and copies of FILE…, ready for web_serve.
web_site() {
    site=$1
    shift
    mkdir -p "$site"
    for f in "$WEB_DIR"/* tests/web/*.html; do
        ln -sf "$(cd "$(dirname "$f")" && pwd)/$(basename "$f")" "$site/"
    done
    [ $# -gt 0 ] && cp "$@" "$site/"
    return 0
}

# web_hook GL QUERY OUT.json: the test hook index.html?QUERY&report=1 under
# GL, its JSON in OUT.json.
web_hook() {
    web_dom "$1" "$WEB_URL/index.html?$2&report=1" "$WEB_TMP/dom.html"
    web_report "$WEB_TMP/dom.html" "$3"
}

# web_phantom N WxH OUT.vdi: the Shepp–Logan phantom of N³ voxels encoded
# at WxH with the encoder's defaults.
web_phantom() {
    "$VDI" encode "phantom:shepp-logan:$1" --size "$2" -o "$3" >/dev/null || fail "vdi encode"
}
