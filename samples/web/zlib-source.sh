#!/bin/sh
# samples/web/zlib-source.sh DIR — puts zlib's C sources in DIR/zlib for the
# WebAssembly build (make web). Emscripten's own zlib port (-sUSE_ZLIB=1)
# downloads from outside Debian, so the source comes from Debian's zlib
# source package, fetched with apt from a private sources list (deb-src of
# the release this machine runs) and checked by apt against the signed index.
# ZLIB_SRC=PATH uses an unpacked zlib tree instead (no network).
set -eu
mkdir -p "$1"
dir=$(cd "$1" && pwd)
[ -f "$dir/zlib/inflate.c" ] && exit 0
if [ -n "${ZLIB_SRC:-}" ]; then
    rm -rf "$dir/zlib" && cp -r "$ZLIB_SRC" "$dir/zlib"
    exit 0
fi
. /etc/os-release
apt="$dir/apt"
mkdir -p "$apt/lists/partial" "$apt/src"
echo "deb-src http://deb.debian.org/debian ${VERSION_CODENAME:-bookworm} main" >"$apt/sources.list"
o="-q -o Dir::Etc::SourceList=$apt/sources.list -o Dir::Etc::SourceParts=/dev/null -o Dir::State::Lists=$apt/lists"
# shellcheck disable=SC2086
apt-get $o update >"$apt/log" 2>&1 || { cat "$apt/log" >&2; echo "zlib-source.sh: apt-get update of deb-src failed" >&2; exit 1; }
# shellcheck disable=SC2086
(cd "$apt/src" && apt-get $o source --download-only zlib) >>"$apt/log" 2>&1 ||
    { cat "$apt/log" >&2; echo "zlib-source.sh: apt-get source zlib failed" >&2; exit 1; }
tarball=$(ls "$apt"/src/zlib_*.orig.tar.* | head -n 1)
rm -rf "$dir/zlib.tmp" && mkdir -p "$dir/zlib.tmp"
tar -xf "$tarball" -C "$dir/zlib.tmp"
mv "$dir"/zlib.tmp/zlib-* "$dir/zlib" && rmdir "$dir/zlib.tmp"
