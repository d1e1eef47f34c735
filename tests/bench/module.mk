# tests/bench — `vdi bench --quick` once, every output checked for form (no
# timing assertions). Runs in both passes of make test (normal and ASan).
UNIT_TESTS += tests/bench/test_bench.sh
