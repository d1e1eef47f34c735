#!/bin/sh
# Every file in tests/crashers/ is an input that once crashed or hung a
# fuzz target (or a damaged file that did); each must now fail with the
# rule its MANIFEST line names, through the library (test_conformance) and
# through both fuzz targets' replay builds, without a crash.
set -eu
B=${BUILD:-build}
if [ ! -s tests/crashers/MANIFEST ]; then
    echo "no crashers recorded (tests/crashers/MANIFEST is empty)"
    exit 0
fi
"$B/tests/test_conformance" tests/crashers 1
"$B/tests/fuzz_read" tests/crashers/*.vdi
"$B/tests/fuzz_roundtrip" tests/crashers/*.vdi
