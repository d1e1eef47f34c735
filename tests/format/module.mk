# tests/format/ — the format library's tests and the conformance runner.
FORMAT_TEST_CFLAGS := -Itests/format

$(TBIN)/test_roundtrip: $(OBJ)/tests/format/test_roundtrip.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_roundtrip
