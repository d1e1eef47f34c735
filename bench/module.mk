# bench/ — rules added by its owner.
# ---- make bench (issue 7): the error-against-run-time report ----------------
# `vdi bench` drives the libraries in-process (samples/vdi/cmd_bench.c) and
# writes CSV files, gnuplot PNG plots and summary.md into BENCH_OUT. The full
# run takes tens of minutes on 2 cores; BENCH_FLAGS=--quick for a short one.
BENCH_OUT ?= bench/results
BENCH_FLAGS ?=

bench: $(BIN)/vdi
	$(BIN)/vdi bench --out $(BENCH_OUT) $(BENCH_FLAGS)
