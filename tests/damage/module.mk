# tests/damage/ — damaged real VDIs (truncation, overwritten windows, bit
# flips, with and without repaired CRCs) through both read paths, under
# tight limits and a counting allocator (issue 8).
$(TBIN)/test_damage: $(OBJ)/tests/damage/test_damage.o $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_damage

# The ASan+UBSan pass's dlclose shim (tests/reliability/keep_dso.c, run by
# the `test` recipe of tests/module.mk): built without the sanitizer
# flags, because it is preloaded into every program of that pass.
KEEPDSO := $(LIB)/libvdi_keepdso.so
$(KEEPDSO): tests/reliability/keep_dso.c
	@mkdir -p $(dir $@)
	$(CC) $(WARN) -O2 -shared -fPIC -o $@ $<

# Damaged files through the GLES2 runtime's tile-by-tile loader and draw.
$(TBIN)/test_damage_gl: $(OBJ)/tests/damage/test_damage_gl.o $(GLES2_LIB) $(ENCODER_LIB) \
        $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ -lEGL $(GLES2_LDLIBS) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_damage_gl
