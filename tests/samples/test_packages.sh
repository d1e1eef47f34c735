#!/bin/sh
# test_packages.sh — `make demo` needs only what it runs (issue #17 item 10):
#   - .ci/packages-run (what the demo installs) and .ci/packages (the test
#     tools, which .ci/run installs with it) do not overlap, and no test
#     tool is a run-time package;
#   - the demo builds only the programs it runs, vdi and vdi-contact;
#   - every system header those programs compile against (make -n of the
#     demo's build, each compile re-run with -M) belongs to a package of
#     .ci/packages-run, to a package one of them depends on, or to the C
#     toolchain of build-essential.
set -eu
BUILD=${BUILD:-build}
fail() { echo "FAIL: $*"; exit 1; }
command -v dpkg-query >/dev/null 2>&1 || { echo "no dpkg-query (not Debian)"; exit 77; }
# the lists and the sources do not change with the build folder
[ "$BUILD" = build ] || { echo "the package check runs in the normal pass only"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run=$(cat .ci/packages-run)
test=$(cat .ci/packages)
for p in $run; do
    for q in $test; do [ "$p" != "$q" ] || fail "$p is in both package lists"; done
done
for t in valgrind clang qemu-user gcc-multilib xvfb imagemagick python3-skimage glslang-tools; do
    for p in $run; do [ "$p" != "$t" ] || fail "the test tool $t is a run-time package"; done
done
grep -q '"\$BUILD/bin/vdi" "\$BUILD/bin/vdi-contact"' samples/demo/demo.sh ||
    fail "demo.sh does not build exactly vdi and vdi-contact"

# the headers of the demo's build
make -n -B BUILD="$tmp/b" "$tmp/b/bin/vdi" "$tmp/b/bin/vdi-contact" 2>/dev/null |
    grep ' -c ' > "$tmp/cc"
[ -s "$tmp/cc" ] || fail "make -n printed no compile"
# (-MG: the generated headers of the build folder do not exist yet)
while read -r line; do
    eval "$(printf '%s' "$line" | sed 's/ -MMD -MP//; s/ -o [^ ]*//') -M -MG" >>"$tmp/deps" ||
        fail "cc -M: $line"
done < "$tmp/cc"
tr ' \\' '\n\n' < "$tmp/deps" | grep '^/usr/include/' | sort -u > "$tmp/headers"
[ -s "$tmp/headers" ] || fail "no system header found"
# shellcheck disable=SC2046
dpkg -S $(cat "$tmp/headers") 2>/dev/null | sed 's/:.*//; s/, /\n/g' | sed 's/:.*//' |
    sort -u > "$tmp/owners"
# allowed: the run-time packages, what they depend on (two levels), the toolchain
deps() { dpkg-query -W -f='${Depends}\n' "$@" 2>/dev/null | tr ',|' '\n\n' |
         sed 's/^ *//; s/[ :(].*//' | grep . | sort -u; }
# shellcheck disable=SC2086
level1=$(deps $run)
# shellcheck disable=SC2086
level2=$(deps $level1)
printf '%s\n' $run $level1 $level2 | sort -u > "$tmp/allowed"
while read -r p; do
    case "$p" in libc6-dev|linux-libc-dev|libgcc-*-dev|libc-dev-bin) continue ;; esac
    grep -qx "$p" "$tmp/allowed" ||
        fail "the demo's build needs $p, which .ci/packages-run does not bring"
done < "$tmp/owners"
echo "packages: $(wc -l <"$tmp/headers") system headers of the demo's build from" \
     "$(wc -l <"$tmp/owners") packages, all from .ci/packages-run"
