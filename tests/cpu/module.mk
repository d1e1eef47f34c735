# tests/cpu — the exactness properties of the CPU reference renderer.
$(TBIN)/test_cpu: $(OBJ)/tests/cpu/test_cpu.o $(CPU_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(CPU_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_cpu

# Against the raycast the supersegments were made from (needs the encoder).
$(TBIN)/test_cpu_encoder: $(OBJ)/tests/cpu/test_cpu_encoder.o $(CPU_LIB) $(ENCODER_LIB) \
                          $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(CPU_LDLIBS) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_cpu_encoder

# `vdi render --backend cpu` and `vdi diff` end to end.
UNIT_TESTS += tests/cpu/test_render_cli.sh
UNIT_TESTS += tests/cpu/test_render_conformance.sh
