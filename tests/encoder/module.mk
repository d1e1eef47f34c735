# tests/encoder/ — the encoder's tests: segmenter on synthetic rays, the
# raycaster (divisibility, threads, skipping, caps, budgets), the readers (and
# their oracle, Teem and nifti_clib: test_volume_oracle), the HU presets,
# and `vdi encode` / `vdi raycast` end to end.
ENCODER_TESTS := test_segmenter test_raycast test_readers test_work_limits test_shade test_volume_files \
                 test_volume_oracle test_preint test_record

$(foreach t,$(ENCODER_TESTS),$(eval $(TBIN)/$(t): $(OBJ)/tests/encoder/$(t).o \
    $(ENCODER_LIB) $(FORMAT_LIB)))
$(addprefix $(TBIN)/,$(ENCODER_TESTS)):
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(ENCODER_LIB) $(FORMAT_LIB) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(addprefix $(TBIN)/,$(ENCODER_TESTS)) tests/encoder/test_encode_cli.sh \
              tests/encoder/test_hu_cli.sh

# The benchmark numbers of the issue (not a test; nothing asserted):
#   make build/tests/measure_encoder && build/tests/measure_encoder INPUT TF [WxH] [tgcb]
$(TBIN)/measure_encoder: $(OBJ)/tests/encoder/measure_encoder.o $(CPU_LIB) $(ENCODER_LIB) \
                         $(IMAGE_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(CPU_LDLIBS) $(ENCODER_LDLIBS) $(IMAGE_LDLIBS) $(FORMAT_LDLIBS)
