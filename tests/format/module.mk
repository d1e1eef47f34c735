# tests/format/ — the format library's tests and the conformance runner.
FORMAT_TEST_CFLAGS := -Itests/format

$(TBIN)/test_roundtrip: $(OBJ)/tests/format/test_roundtrip.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

$(TBIN)/test_api: $(OBJ)/tests/format/test_api.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

$(TBIN)/test_hostile: $(OBJ)/tests/format/test_hostile.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

$(TBIN)/test_camera: $(OBJ)/tests/format/test_camera.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_roundtrip $(TBIN)/test_api $(TBIN)/test_hostile $(TBIN)/test_camera

# Filter 2 on real VDIs (spec §10.4): raycasts them, so it links the encoder.
$(TBIN)/test_filter2: $(OBJ)/tests/format/test_filter2.o $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(ENCODER_LIB) $(FORMAT_LIB) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_filter2

# The conformance generator (spec/conformance/gen.c) uses the library's
# internal unchecked writer to make files that break semantic rules.
$(TBIN)/conformance_gen: $(OBJ)/spec/conformance/gen.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)
$(OBJ)/spec/conformance/gen.o: CPPFLAGS += -Itests/format

$(OBJ)/tests/format/test_conformance.o: CPPFLAGS += -Ispec/conformance
$(TBIN)/test_conformance: $(OBJ)/tests/format/test_conformance.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_conformance

test-programs: $(TBIN)/conformance_gen
UNIT_TESTS += tests/format/conformance_regen.sh tests/format/conformance_cli.sh \
              tests/format/conformance_py.sh tests/format/cli_hostile.sh

# cli_hostile.sh kills a write at its rename through this LD_PRELOAD shim.
$(TBIN)/kill_at_rename.so: tests/format/kill_at_rename.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -shared -o $@ $< -ldl
test-unit: $(TBIN)/kill_at_rename.so

# Not a test: the measurements quoted in spec/rationale.md.
$(TBIN)/bench_format: $(OBJ)/tests/format/bench_format.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

$(TBIN)/spec_tables: $(OBJ)/tests/format/spec_tables.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

test-programs: $(TBIN)/spec_tables
UNIT_TESTS += tests/format/spec_tables.sh

# The coarse level (format/level.c) against the CPU reference renderer.
$(TBIN)/test_level: $(OBJ)/tests/format/test_level.o $(CPU_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(CPU_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_level

# Not a test: the worst-case files of worst.h, for the timings of
# spec/rationale.md ("Hostile input").
$(TBIN)/worst_gen: $(OBJ)/tests/format/worst_gen.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

test-programs: $(TBIN)/worst_gen   # built with the tests, so it keeps compiling
