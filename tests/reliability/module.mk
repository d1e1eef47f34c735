# tests/reliability/ — the format library's reliability tests: allocation
# failures, the 32-bit build under qemu-i386, and the fuzz targets' plain
# replay builds over the conformance files and tests/crashers.
$(TBIN)/test_alloc_fail: $(OBJ)/tests/reliability/test_alloc_fail.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

$(TBIN)/fuzz_read: $(OBJ)/fuzz/fuzz_read.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)
$(TBIN)/fuzz_roundtrip: $(OBJ)/fuzz/fuzz_roundtrip.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(FORMAT_LIB) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_alloc_fail $(TBIN)/fuzz_read $(TBIN)/fuzz_roundtrip \
              tests/crashers/replay.sh tests/reliability/m32.sh
