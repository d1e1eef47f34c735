#!/bin/sh
# test_install.sh — the staged `make install` (tests/samples/module.mk puts
# it in $BUILD/stage before this runs) is complete and usable through
# pkg-config alone:
#   - every library as .a, .so.VERSION, .so.MAJOR and .so, its header, its
#     .pc; bin/vdi, bin/vdi-viewer and bin/vdi-kiosk run;
#   - man finds share/man/man1/vdi.1, which renders without warnings and
#     describes every command that `vdi --help` lists;
#   - file(1) with the installed magic names a .vdi file's format, version
#     and size (and not a truncated signature);
#   - a C++ program that includes every public header, zero-initialises
#     vdi_error and vdi_enc_error with `= {0}` and calls into every library
#     links (a header without extern "C" would leave C++-mangled names
#     unresolved) and runs;
#   - samples/headless builds with `pkg-config --cflags --libs vdi-gles2 egl
#     glesv2 libpng`, once against the shared libraries (with an rpath from
#     pkg-config's libdir, run without LD_LIBRARY_PATH) and once, from a copy of
#     the prefix without them, with `pkg-config --static`, and both images
#     equal `vdi render --backend gles2` of the same view (PSNR >= 45 dB,
#     the runtime tests' tolerance; the same code on the same context
#     should give 100), while another view differs (so blank images fail).
set -eu
BUILD=${BUILD:-build}
. "$BUILD/tests/install.env"
. tests/samples/lib.sh
LIBS="format encoder cpu gles2"
CC=${CC:-cc}
CXX=${CXX:-c++}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export PKG_CONFIG_PATH="$STAGE/lib/pkgconfig"

# ---- the files ----------------------------------------------------------
for n in $LIBS; do
    for f in lib/libvdi_$n.a lib/libvdi_$n.so lib/libvdi_$n.so.1 lib/pkgconfig/vdi-$n.pc; do
        [ -e "$STAGE/$f" ] || fail "missing $f"
    done
    ls "$STAGE"/lib/libvdi_$n.so.1.*.* >/dev/null 2>&1 || fail "missing libvdi_$n.so.VERSION"
    pkg-config --exists --print-errors "vdi-$n" || fail "pkg-config vdi-$n"
done
for h in vdi.h vdi_encoder.h vdi_cpu.h vdi_gles2.h; do
    [ -f "$STAGE/include/vdi/$h" ] || fail "missing include/vdi/$h"
done
"$STAGE/bin/vdi" --version >/dev/null || fail "bin/vdi --version"
for p in vdi-viewer vdi-kiosk; do
    [ -x "$STAGE/bin/$p" ] || fail "missing bin/$p"
done
"$STAGE/bin/vdi-viewer" --help >/dev/null || fail "bin/vdi-viewer --help"

# ---- man page: found by man(1) under the prefix, clean, every command -------
if command -v man >/dev/null 2>&1; then
    [ "$(MANPATH="$STAGE/share/man" man -w vdi)" = "$STAGE/share/man/man1/vdi.1" ] ||
        fail "man -w vdi does not find share/man/man1/vdi.1"
    MANWIDTH=80 man -l "$STAGE/share/man/man1/vdi.1" >"$tmp/man.txt" 2>"$tmp/man.err" ||
        fail "man -l vdi.1"
    [ ! -s "$tmp/man.err" ] || { cat "$tmp/man.err"; fail "vdi.1 has troff warnings"; }
    grep -q "vdi $("$STAGE/bin/vdi" --version | sed 's/^vdi \([^ ]*\).*/\1/')" "$tmp/man.txt" ||
        fail "vdi.1 does not carry the version"
    for c in $("$STAGE/bin/vdi" --help | awk '/^  [a-z]/ { print $1 }'); do
        grep -Eq "^       $c( |\$)" "$tmp/man.txt" || fail "vdi.1 does not describe 'vdi $c'"
    done
fi

# ---- file(1): the magic entry names the format, its version and size --------
if command -v file >/dev/null 2>&1; then
    # a 1.1 file: its tiles use filter 2 (spec §4.2)
    "$STAGE/bin/vdi" encode phantom:shepp-logan:16 --size 24x20 -o "$tmp/m.vdi" >/dev/null
    [ "$(grep -c '^# >>> vdi$' "$STAGE/etc/magic")" = 1 ] || fail "etc/magic: one vdi block"
    [ "$(file -b -m "$STAGE/etc/magic" "$tmp/m.vdi")" = \
      "Volumetric Depth Image, version 1.1, 24x20" ] ||
        fail "file(1) with the installed magic: $(file -b -m "$STAGE/etc/magic" "$tmp/m.vdi")"
    [ "$(file -b --mime-type -m "$STAGE/etc/magic" "$tmp/m.vdi")" = application/x-vdi ] ||
        fail "file --mime-type"
    printf '\211VDI\r\n\032' > "$tmp/short.vdi"   # the signature cut short
    case "$(file -b -m "$STAGE/etc/magic" "$tmp/short.vdi")" in
        *Volumetric*) fail "file(1) names a truncated signature a VDI" ;;
    esac
fi
# the private vdi__ names stay private
if nm -D --defined-only "$STAGE"/lib/libvdi_*.so.1 | grep -q ' vdi__'; then
    fail "a shared library exports vdi__ names"
fi

# ---- C++: every header, every library ---------------------------------------
cat > "$tmp/cxx.cpp" <<'EOF'
#include "vdi.h"
#include "vdi_encoder.h"
#include "vdi_cpu.h"
#include "vdi_gles2.h"
#include <cstdio>
int main()
{
    /* zero-initialisation as in C: `= {0}` (the first member is an int) */
    vdi_error err = {0};
    vdi_enc_error eerr = {0};
    if (err.code != VDI_OK || err.rule[0] || eerr.code != VDI_ENC_OK || eerr.message[0])
        return 1;
    std::printf("%s|%s|%s|%s\n", vdi_result_string(VDI_OK),
                vdi_enc_result_string(VDI_ENC_OK), vdi_cpu_result_string(VDI_CPU_OK),
                vdi_gles2_result_string(VDI_GLES2_OK));
    return 0;
}
EOF
# shellcheck disable=SC2046,SC2086 # pkg-config output is a list of flags
# (-Wextra's -Wmissing-field-initializers warns on `{0}` in C++ for any
# struct of more than one member, where C exempts it: that one is off.)
$CXX -Wall -Wextra -Wno-missing-field-initializers -Werror $(pkg-config --cflags vdi-format vdi-encoder vdi-cpu vdi-gles2) \
    "$tmp/cxx.cpp" -o "$tmp/cxx" \
    $(pkg-config --libs vdi-format vdi-encoder vdi-cpu vdi-gles2) $STAGE_LDFLAGS ||
    fail "C++ program against the installed headers and libraries"
LD_LIBRARY_PATH="$STAGE/lib" "$tmp/cxx" > "$tmp/cxx.out" || fail "C++ program did not run"

# ---- headless, shared and static ---------------------------------------------
PKGS="vdi-gles2 egl glesv2 libpng"
# shellcheck disable=SC2046,SC2086
$CC -std=c99 -Wall -Wextra -pedantic -Werror $(pkg-config --cflags $PKGS) \
    samples/headless/headless.c -o "$tmp/headless_shared" $(pkg-config --libs $PKGS) \
    -Wl,-rpath,"$(pkg-config --variable=libdir vdi-gles2)" \
    $STAGE_LDFLAGS || fail "headless against the shared libraries"
readelf -d "$tmp/headless_shared" | grep -q 'NEEDED.*libvdi_gles2\.so\.1' ||
    fail "headless_shared does not use libvdi_gles2.so.1"

mkdir -p "$tmp/static/lib"
cp -R "$STAGE/include" "$tmp/static/"
cp -R "$STAGE/lib/pkgconfig" "$STAGE"/lib/*.a "$tmp/static/lib/"
# shellcheck disable=SC2046,SC2086
$CC -std=c99 -Wall -Wextra -pedantic -Werror \
    $(pkg-config --define-variable=prefix="$tmp/static" --cflags $PKGS) \
    samples/headless/headless.c -o "$tmp/headless_static" \
    $(pkg-config --define-variable=prefix="$tmp/static" --static --libs $PKGS) \
    $STAGE_LDFLAGS || fail "headless against the static libraries (pkg-config --static)"
if readelf -d "$tmp/headless_static" | grep -q 'NEEDED.*libvdi_'; then
    fail "headless_static needs a shared libvdi"
fi

"$STAGE/bin/vdi" encode phantom:shepp-logan:48 -o "$tmp/p.vdi" --size 96x80 >/dev/null
gl_run "$tmp/err" "$STAGE/bin/vdi" render "$tmp/p.vdi" -o "$tmp/ref.png" --backend gles2 \
    --orbit 30 >/dev/null || { cat "$tmp/err"; fail "vdi render"; }
# the README's way for a prefix the loader does not search: an rpath from
# pkg-config's libdir (no LD_LIBRARY_PATH)
gl_run "$tmp/err" env -u LD_LIBRARY_PATH "$tmp/headless_shared" "$tmp/p.vdi" \
    "$tmp/shared.png" 30 || { cat "$tmp/err"; fail "headless_shared (rpath) did not run"; }
gl_run "$tmp/err" "$tmp/headless_static" "$tmp/p.vdi" "$tmp/static.png" 30 ||
    { cat "$tmp/err"; fail "headless_static did not run"; }
# the reference is not blank: another view differs from it
gl_run "$tmp/err" "$STAGE/bin/vdi" render "$tmp/p.vdi" -o "$tmp/other.png" --backend gles2 \
    --orbit 120 >/dev/null || { cat "$tmp/err"; fail "vdi render --orbit 120"; }
psnr=$("$STAGE/bin/vdi" diff "$tmp/other.png" "$tmp/ref.png" --json |
       sed -n 's/.*"psnr":\([-0-9.eE+]*\).*/\1/p')
awk -v p="$psnr" 'BEGIN { exit !(p != "" && p < 35) }' ||
    fail "vdi render --orbit 30 and --orbit 120 look alike (PSNR $psnr dB): blank images?"
for v in shared static; do
    psnr=$("$STAGE/bin/vdi" diff "$tmp/$v.png" "$tmp/ref.png" --json |
           sed -n 's/.*"psnr":\([-0-9.eE+]*\).*/\1/p')
    echo "headless ($v) vs vdi render --orbit 30: PSNR $psnr dB"
    awk -v p="$psnr" 'BEGIN { exit !(p != "" && p >= 45) }' ||
        fail "headless ($v) differs from vdi render: PSNR $psnr dB"
done
echo "install: $(ls "$STAGE/lib" | wc -l) files in lib/, C++ link, headless shared and static"
