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

# ---- coding-study (issue 19 item 3): the tile arrangements behind filter 2 --
# Re-codes the tiles of each VDI by every candidate arrangement (bench/
# coding_study.c) and prints bytes per supersegment and encode/decode times:
# the table in spec/rationale.md, "Compression and the filter". The VDIs are
# `vdi encode` defaults of lidc2 and headsq (skipped when ../shared/data lacks
# them) and of the Shepp-Logan phantom, written into $(BUILD)/coding-study/.
CODING_STUDY := $(BUILD)/bench/coding_study
CODING_STUDY_DIR := $(BUILD)/coding-study
CODING_STUDY_DATA ?= ../shared/data

$(CODING_STUDY): $(OBJ)/bench/coding_study.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

ALL_TARGETS += $(CODING_STUDY)

.PHONY: coding-study
coding-study: $(CODING_STUDY) $(BIN)/vdi
	@mkdir -p $(CODING_STUDY_DIR)
	$(BIN)/vdi encode phantom:shepp-logan -o $(CODING_STUDY_DIR)/phantom.vdi
	for v in lidc2 headsq; do \
	    if [ -f $(CODING_STUDY_DATA)/$$v.nrrd ]; then \
	        $(BIN)/vdi encode $(CODING_STUDY_DATA)/$$v.nrrd -o $(CODING_STUDY_DIR)/$$v.vdi || exit 1; \
	    else echo "coding-study: $(CODING_STUDY_DATA)/$$v.nrrd absent, skipped"; \
	        rm -f $(CODING_STUDY_DIR)/$$v.vdi; fi; \
	done
	$(CODING_STUDY) $(CODING_STUDY_FLAGS) $(CODING_STUDY_DIR)/*.vdi

# ---- make bench (issue 7): the error-against-run-time report ----------------
# `vdi bench` drives the libraries in-process (bench/bench.c, linked into the tool) and
# writes CSV files, gnuplot PNG plots and summary.md into BENCH_OUT. The full
# run takes tens of minutes on 2 cores; BENCH_FLAGS=--quick for a short one.
BENCH_OUT ?= bench/results
BENCH_FLAGS ?=

# Then each study below that adds itself to BENCH_STUDIES (issue 19 item 8:
# the sampling, shading, generation-overhead and level rows), each writing its
# own BENCH_OUT/NAME.md and .csv; the recipe expands BENCH_STUDIES when it
# runs, after this whole file has been read.
bench: $(BIN)/vdi
	$(BIN)/vdi bench --out $(BENCH_OUT) $(BENCH_FLAGS)
	$(MAKE) --no-print-directory $(BENCH_STUDIES)

# ---- make bench-mpi (issue 15): vdi-mpi against the number of ranks ---------
# bench/mpi.py: lidc2 tiled 2x2x2 as raw, np 1..8 (oversubscribed beyond the
# cores), time, bytes sent and peak memory per rank -> bench/results/mpi.*
.PHONY: bench-mpi
bench-mpi: all
	python3 bench/mpi.py --build $(BUILD) --out $(BENCH_OUT)

# ---- make bench-web-native (issue 14 item 7): the page beside the native runtime
# bench/web/native.sh: frame and load times and errors of both paths in headless
# chromium (ANGLE over SwiftShader) and of `vdi render` on llvmpipe, on the
# same VDIs; writes BENCH_OUT/web.md and web.csv. WEB_BENCH_SIZE, _VIEWS,
# _RUNS change the plan (bench/web/native.sh).
.PHONY: bench-web-native
bench-web-native: web $(BIN)/vdi
	BUILD=$(BUILD) sh bench/web/native.sh $(BENCH_OUT)

# ---- make bench-web-peer (issue 20): our web viewer beside vtk.js ----------
# bench/web/README.md. vtk.js and esbuild come from the npm registry at the
# versions of bench/web/package-lock.json (`npm ci`, into bench/web/
# node_modules); the page loads only what this folder serves. Writes
# BENCH_WEB_OUT/web_peer.{md,csv,*.png}. Needs ../shared/data/lidc2.nrrd
# (skipped with a line when it is absent), node, npm, chromium, gnuplot.
# Takes 20-25 minutes on 2 shared cores (SwiftShader draws in software).
BENCH_WEB_OUT ?= bench/results
BENCH_WEB_DIR := $(BUILD)/bench-web
VTK_CAMERA := $(BUILD)/bench/vtk_camera

$(VTK_CAMERA): $(OBJ)/bench/web/vtk_camera.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

ALL_TARGETS += $(VTK_CAMERA)

bench/web/node_modules/.package-lock.json: bench/web/package-lock.json bench/web/package.json
	cd bench/web && npm ci --no-audit --no-fund
	@touch $@

$(BENCH_WEB_DIR)/vtk_bench.js: bench/web/vtk_bench.js bench/web/node_modules/.package-lock.json
	@mkdir -p $(dir $@)
	bench/web/node_modules/.bin/esbuild bench/web/vtk_bench.js --bundle --minify \
	    --format=iife --target=es2020 --log-level=warning \
	    --alias:xmlbuilder2=./bench/web/node_modules/xmlbuilder2/lib/xmlbuilder2.min.js --outfile=$@

.PHONY: bench-web-peer
bench-web-peer: $(BIN)/vdi $(VTK_CAMERA) $(BENCH_WEB_DIR)/vtk_bench.js web
	BIN=$(BIN) BUILD=$(BUILD) VTK_CAMERA=$(VTK_CAMERA) WEB_DIR=$(WEB_DIR) \
	    BENCH_WEB_DIR=$(BENCH_WEB_DIR) sh bench/web/bench_web.sh $(BENCH_WEB_OUT)

# ---- make bench-web: both browser benchmarks, one after the other ----------
.PHONY: bench-web
bench-web: bench-web-native bench-web-peer

# ---- make bench-shade (issue 19 §2, §8): shading baked into a VDI ----------
# bench/shade_study.c: the error of a shaded VDI at 0-90 degrees against the
# shaded raycast with the light following the camera and with it fixed at
# the generating camera's, and the encode time of each model; writes
# BENCH_OUT/shade.md and shade.csv. SHADE_STUDY_FLAGS: e.g. --quick, --size 512.
SHADE_STUDY := $(BUILD)/bench/shade_study

$(SHADE_STUDY): $(OBJ)/bench/shade_study.o $(CPU_LIB) $(ENCODER_LIB) $(IMAGE_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(CPU_LIB) $(ENCODER_LIB) $(IMAGE_LIB) $(FORMAT_LIB) \
	    $(CPU_LDLIBS) $(ENCODER_LDLIBS) $(IMAGE_LDLIBS) $(FORMAT_LDLIBS)

ALL_TARGETS += $(SHADE_STUDY)
BENCH_STUDIES += bench-shade

.PHONY: bench-shade
bench-shade: $(SHADE_STUDY)
	$(SHADE_STUDY) --out $(BENCH_OUT) $(SHADE_STUDY_FLAGS)

# ---- volume-readers (#17 item 9): vdi's readers against Teem and nifti_clib --
# The table "Volume readers" of spec/rationale.md: each variant file read by
# vdi's reader and by the field's library, with time and peak memory.
# Needs libteem-dev, libnifti2-dev, teem-apps and nifti-bin (test packages);
# not part of `all`.
VOLUME_READERS := $(BUILD)/bench/volume_readers
$(VOLUME_READERS): $(OBJ)/bench/volume_readers.o $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(ENCODER_LIB) $(FORMAT_LIB) -lteem -lnifti2 -lznz \
	    $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)
$(OBJ)/bench/volume_readers.o: CPPFLAGS += -I/usr/include/nifti

.PHONY: volume-readers
volume-readers: $(VOLUME_READERS)
	sh bench/volume_readers.sh $(VOLUME_READERS)

# ---- make bench-sampling (issue 19 items 1, 6, 8): sampling error against time
# bench/sampling_study.c: the midpoint rule and the default sampling rule at
# steps 1 .. 1/8 against the default at step 1/16, on the Shepp-Logan and
# Marschner-Lobb phantoms and lidc2 (skipped when absent); writes
# BENCH_OUT/sampling.md and sampling.csv. SAMPLING_STUDY_FLAGS: e.g. --quick.
SAMPLING_STUDY := $(BUILD)/bench/sampling_study

$(SAMPLING_STUDY): $(OBJ)/bench/sampling_study.o $(ENCODER_LIB) $(IMAGE_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(ENCODER_LIB) $(IMAGE_LIB) $(FORMAT_LIB) \
	    $(ENCODER_LDLIBS) $(IMAGE_LDLIBS) $(FORMAT_LDLIBS)

ALL_TARGETS += $(SAMPLING_STUDY)

.PHONY: bench-sampling
bench-sampling: $(SAMPLING_STUDY)
	@mkdir -p $(BENCH_OUT)
	$(SAMPLING_STUDY) --csv $(BENCH_OUT)/sampling.csv $(SAMPLING_STUDY_FLAGS) > $(BENCH_OUT)/sampling.md
	@cat $(BENCH_OUT)/sampling.md

BENCH_STUDIES += bench-sampling

# ---- make bench-level (issue 19 items 5 and 8): the coarse level -------------
# bench/level_study.py: the coarse level (format/level.c, vdi_gles2_set_level)
# against vdi_gles2_set_scale(2) and the full VDI, error (vs `vdi raycast`) against
# frame time at 5, 10 and 45 degrees on lidc2 and an MRI NIfTI (ch2bet of
# Debian's mricron-data); writes BENCH_OUT/level.{md,csv}. LEVEL_ROUNDS rounds
# (default 3), about 10 minutes on 2 shared cores.
LEVEL_ROUNDS ?= 3
.PHONY: bench-level
bench-level: $(BIN)/vdi
	python3 bench/level_study.py --build $(BUILD) --out $(BENCH_OUT) --rounds $(LEVEL_ROUNDS)
BENCH_STUDIES += bench-level

# ---- make bench-gencost (issue 19 item 4): the generation overhead ---------
# bench/gencost.c: the plain raycast and the encode of the same view, run
# alternately in one process on lidc2 and the Shepp-Logan phantom at the CLI's
# defaults; median wall and process CPU ms and the overhead of each, with the
# load average (the table of spec/rationale.md, "Generation overhead").
# GENCOST_FLAGS: e.g. --reps 31, --threads 1.
GENCOST := $(BUILD)/bench/gencost
GENCOST_FLAGS ?=

$(GENCOST): $(OBJ)/bench/gencost.o $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(ENCODER_LIB) $(FORMAT_LIB) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

ALL_TARGETS += $(GENCOST)
BENCH_STUDIES += bench-gencost

.PHONY: bench-gencost
bench-gencost: $(GENCOST)
	$(GENCOST) $(GENCOST_FLAGS)
