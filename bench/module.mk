# bench/ — the benchmarks: `make bench` (bench.c, the `vdi bench` subcommand
# linked into the tool by samples/module.mk) and `make encoding-study`.

# ---- encoding-study (issue 3 §2; the encoding helper's rule) ----------------
# The measurement behind spec §6-7 and the table in spec/rationale.md: PSNR
# and SSIM of each candidate 8-bit opacity/colour encoding and depth rounding
# rule against the float VDI, through the CPU reference renderer. Built with
# everything (so it keeps compiling); run by `make encoding-study`, which
# prints the markdown tables and writes $(BUILD)/encoding_study.csv.
# ENCODING_STUDY_FLAGS: e.g. --quick, or --size 256.
ENCODING_STUDY := $(BUILD)/bench/encoding_study

$(ENCODING_STUDY): $(OBJ)/bench/encoding_study.o $(CPU_LIB) $(ENCODER_LIB) $(IMAGE_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(CPU_LIB) $(ENCODER_LIB) $(IMAGE_LIB) $(FORMAT_LIB) \
	    $(CPU_LDLIBS) $(ENCODER_LDLIBS) $(IMAGE_LDLIBS) $(FORMAT_LDLIBS)

ALL_TARGETS += $(ENCODING_STUDY)

.PHONY: encoding-study
encoding-study: $(ENCODING_STUDY)
	$(ENCODING_STUDY) --csv $(BUILD)/encoding_study.csv $(ENCODING_STUDY_FLAGS)

# ---- make bench (issue 7): the error-against-run-time report ----------------
# `vdi bench` drives the libraries in-process (bench/bench.c, linked into the tool) and
# writes CSV files, gnuplot PNG plots and summary.md into BENCH_OUT. The full
# run takes tens of minutes on 2 cores; BENCH_FLAGS=--quick for a short one.
BENCH_OUT ?= bench/results
BENCH_FLAGS ?=

bench: $(BIN)/vdi
	$(BIN)/vdi bench --out $(BENCH_OUT) $(BENCH_FLAGS)

# ---- make bench-mpi (issue 15): vdi-mpi against the number of ranks ---------
# bench/mpi.py: lidc2 tiled 2x2x2 as raw, np 1..8 (oversubscribed beyond the
# cores), time, bytes sent and peak memory per rank -> bench/results/mpi.*
.PHONY: bench-mpi
bench-mpi: all
	python3 bench/mpi.py --build $(BUILD) --out $(BENCH_OUT)

# ---- make bench-web (issue 14 item 7): the page beside the native runtime ---
# bench/web.sh: frame and load times and errors of both paths in headless
# chromium (ANGLE over SwiftShader) and of `vdi render` on llvmpipe, on the
# same VDIs; writes BENCH_OUT/web.md and web.csv. WEB_BENCH_SIZE, _VIEWS,
# _RUNS change the plan (bench/web.sh).
.PHONY: bench-web
bench-web: web $(BIN)/vdi
	BUILD=$(BUILD) sh bench/web.sh $(BENCH_OUT)
