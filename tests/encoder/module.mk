# tests/encoder/ — the encoder's tests: segmenter on synthetic rays, the
# raycaster (divisibility, threads, skipping, caps, budgets), the readers.
ENCODER_TESTS := test_segmenter test_raycast test_readers

$(foreach t,$(ENCODER_TESTS),$(eval $(TBIN)/$(t): $(OBJ)/tests/encoder/$(t).o \
    $(ENCODER_LIB) $(FORMAT_LIB)))
$(addprefix $(TBIN)/,$(ENCODER_TESTS)):
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(ENCODER_LIB) $(FORMAT_LIB) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(addprefix $(TBIN)/,$(ENCODER_TESTS))
