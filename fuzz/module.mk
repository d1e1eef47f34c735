# fuzz/ — libFuzzer targets. `make fuzz` builds each with clang
# -fsanitize=fuzzer,address,undefined (the format library compiled in) and
# runs it for FUZZ_SECONDS (default 60) over a corpus seeded with
# spec/conformance/files and fuzz/seeds (NRRD and NIfTI volumes for
# fuzz_volume). Findings land in $(FUZZ_OUT)/crash-*; each one
# becomes a file in tests/crashers/ (see tests/crashers/README.md).
# The plain-main replay builds of the same targets run in `make test`
# (tests/reliability/module.mk).
FUZZ_SECONDS ?= 60
FUZZ_CC ?= clang
FUZZ_OUT := $(BUILD)/fuzz
FUZZ_FLAGS := -std=c99 -g -O1 -fsanitize=fuzzer,address,undefined \
              -fno-sanitize-recover=undefined -DVDI_LIBFUZZER $(CPPFLAGS) -Ifuzz
FUZZ_TARGETS := fuzz_read fuzz_roundtrip fuzz_volume

$(FUZZ_OUT)/%: fuzz/%.c fuzz/replay.h $(FORMAT_SRC) format/vdi.h format/internal.h
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_FLAGS) -o $@ $< $(FORMAT_SRC) -lz -lm
# The volume readers (NRRD, NIfTI-1 and -2) with the encoder compiled in.
$(FUZZ_OUT)/fuzz_volume: fuzz/fuzz_volume.c fuzz/replay.h $(ENCODER_SRC) $(FORMAT_SRC)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_FLAGS) -o $@ $< $(ENCODER_SRC) $(FORMAT_SRC) -lz -lbz2 -lm -lpthread

# The plain replay build of fuzz_volume runs in `make test` over fuzz/seeds
# and tests/crashers (fuzz_read and fuzz_roundtrip: tests/reliability/).
$(TBIN)/fuzz_volume: $(OBJ)/fuzz/fuzz_volume.o $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(ENCODER_LIB) $(FORMAT_LIB) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)
UNIT_TESTS += $(TBIN)/fuzz_volume

fuzz: $(FUZZ_TARGETS:%=$(FUZZ_OUT)/%)
	@for t in $(FUZZ_TARGETS); do \
	    mkdir -p $(FUZZ_OUT)/corpus_$$t; \
	    echo "fuzz: $$t for $(FUZZ_SECONDS) s"; \
	    $(FUZZ_OUT)/$$t -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=2048 \
	        -max_len=16384 -artifact_prefix=$(FUZZ_OUT)/$$t- -print_final_stats=1 \
	        $(FUZZ_OUT)/corpus_$$t spec/conformance/files fuzz/seeds tests/crashers || exit 1; \
	done
