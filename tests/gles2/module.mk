# tests/gles2 — the GLES2 runtime: order, geometry and fragment math on the
# CPU; images on Mesa (EGL surfaceless, OSMesa, softpipe) against the CPU
# reference renderer; the shaders through glslangValidator.
GLES2_TEST_CPPFLAGS := -Iruntime-gles2

$(TBIN)/test_gles2_order: $(OBJ)/tests/gles2/test_gles2_order.o $(GLES2_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_gles2_order

# The walk path's depth index (slabs.h), on the CPU.
$(TBIN)/test_gles2_slabs: $(OBJ)/tests/gles2/test_gles2_slabs.o $(GLES2_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(FORMAT_LDLIBS) -lm

UNIT_TESTS += $(TBIN)/test_gles2_slabs

# Golden images through the backends of `vdi render` (EGL and OSMesa).
GLES2_TEST_GL_OBJ := $(OBJ)/samples/vdi/render_gl.o $(OBJ)/samples/vdi/egl_surfaceless.o \
                     $(OBJ)/samples/vdi/cli.o
GLES2_TEST_GL_LIBS := $(GLES2_LIB) $(CPU_LIB) $(ENCODER_LIB) $(FORMAT_LIB)
GLES2_TEST_GL_LDLIBS := $(GLES2_LDLIBS) -lEGL -ldl $(CPU_LDLIBS) $(ENCODER_LDLIBS) \
                        $(FORMAT_LDLIBS) -lm

$(OBJ)/tests/gles2/test_gles2_render.o: CPPFLAGS += -Isamples/vdi
$(TBIN)/test_gles2_render: $(OBJ)/tests/gles2/test_gles2_render.o $(GLES2_TEST_GL_OBJ) \
                           $(GLES2_TEST_GL_LIBS)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(GLES2_TEST_GL_LDLIBS)

UNIT_TESTS += $(TBIN)/test_gles2_render

# Every shader variant through glslangValidator (GLSL ES 1.00).
$(OBJ)/tests/gles2/dump_shaders.o: CPPFLAGS += -Iruntime-gles2
$(TBIN)/dump_shaders: $(OBJ)/tests/gles2/dump_shaders.o $(GLES2_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(GLES2_LDLIBS)

test-programs: $(TBIN)/dump_shaders
UNIT_TESTS += tests/gles2/test_gles2_shaders.sh

# The API on EGL: create paths, 16-bit batches, context loss, errors.
$(TBIN)/test_gles2_api: $(OBJ)/tests/gles2/test_gles2_api.o $(GLES2_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(GLES2_LDLIBS) -lEGL $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_gles2_api

# A small case on softpipe (uses test_gles2_render).
test-programs: $(TBIN)/test_gles2_render
UNIT_TESTS += tests/gles2/test_gles2_softpipe.sh

# The fragment math in float and _Float16 (a GCC extension: no -pedantic).
$(OBJ)/tests/gles2/test_gles2_f16.o: CFLAGS := $(filter-out -pedantic,$(CFLAGS))
$(TBIN)/test_gles2_f16: $(OBJ)/tests/gles2/test_gles2_f16.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_gles2_f16

# The walk path's fragment math on the CPU, in float, against the exact
# composite (test_gles2_walk.c).
$(TBIN)/test_gles2_walk: $(OBJ)/tests/gles2/test_gles2_walk.o $(GLES2_LIB) $(CPU_LIB) \
                         $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(CPU_LDLIBS) $(FORMAT_LDLIBS) -lm

UNIT_TESTS += $(TBIN)/test_gles2_walk

# The coarse level (options.coarse_level, vdi_gles2_set_level) on EGL
# against the CPU reference of the coarse VDI.
$(TBIN)/test_gles2_level: $(OBJ)/tests/gles2/test_gles2_level.o $(GLES2_LIB) $(CPU_LIB) \
                          $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(GLES2_LDLIBS) -lEGL $(CPU_LDLIBS) $(FORMAT_LDLIBS) -lm

UNIT_TESTS += $(TBIN)/test_gles2_level
# VDI_GLES2_LEVEL in `vdi render` (what bench/level_study.py measures with).
UNIT_TESTS += tests/gles2/test_gles2_level_cli.sh
