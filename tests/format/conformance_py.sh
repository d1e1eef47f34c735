#!/bin/sh
# An independent reader written from spec/vdi-format.md alone
# (spec/conformance/decode.py) decodes every valid conformance file to the
# MANIFEST's dump digest and rejects every invalid one with its rule.
set -eu
if ! command -v python3 >/dev/null 2>&1; then
    echo "python3 not found: the independent decoder cannot run"
    exit 77
fi
python3 spec/conformance/decode.py --check spec/conformance/files
