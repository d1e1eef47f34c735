#!/bin/sh
# Appendix A of spec/vdi-format.md is exactly what the formulas of §7 give
# (tests/format/spec_tables.c, which also checks the library's decoders).
set -eu
B=${BUILD:-build}
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
sed -n '/<!-- table:begin -->/,/<!-- table:end -->/p' spec/vdi-format.md | sed '1d;$d' >"$tmp"
"$B/tests/spec_tables" | diff "$tmp" -
echo "Appendix A matches the formulas and the library (256 codes)"
