# tests/damage/ — damaged real VDIs (truncation, overwritten windows, bit
# flips, with and without repaired CRCs) through both read paths, under
# tight limits and a counting allocator (issue 8).
$(TBIN)/test_damage: $(OBJ)/tests/damage/test_damage.o $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_damage
