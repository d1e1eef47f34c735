# tests/gles2 — the GLES2 runtime: order, geometry and fragment math on the
# CPU; images on Mesa (EGL surfaceless, OSMesa, softpipe) against the CPU
# reference renderer; the shaders through glslangValidator.
GLES2_TEST_CPPFLAGS := -Iruntime-gles2

$(TBIN)/test_gles2_order: $(OBJ)/tests/gles2/test_gles2_order.o $(GLES2_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_gles2_order
