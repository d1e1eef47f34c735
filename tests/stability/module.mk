# tests/stability/ — the stiff and extreme cases suite (issue 8): segmenter,
# quantizer, raycaster and CPU reference against long-double models, with
# flush-to-zero on and off and the _Float16 model of the fragment math.
STAB_OBJ := $(OBJ)/tests/stability/test_stability.o $(OBJ)/tests/stability/model.o \
            $(OBJ)/tests/stability/half.o

# model.c switches MXCSR through <pmmintrin.h>: SSE3 is part of every
# x86-64 this runs on (elsewhere the FTZ runs are skipped, not faked). The
# compiler's target decides, not the build machine (make cross).
ifneq ($(filter x86_64-%,$(CC_TARGET)),)
$(OBJ)/tests/stability/model.o: CFLAGS += -msse3
endif

$(TBIN)/test_stability: $(STAB_OBJ) $(CPU_LIB) $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(CPU_LDLIBS) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_stability

# The GLES2 stage: the gles2 backend of `vdi render` (samples/vdi/
# render_gl.c, EGL surfaceless) against the same long-double model.
$(OBJ)/tests/stability/test_stability_gl.o: CPPFLAGS += -Isamples/vdi
$(TBIN)/test_stability_gl: $(OBJ)/tests/stability/test_stability_gl.o \
        $(OBJ)/tests/stability/model.o $(OBJ)/samples/vdi/render_gl.o \
        $(OBJ)/samples/vdi/egl_surfaceless.o \
        $(OBJ)/samples/vdi/cli.o $(GLES2_LIB) $(CPU_LIB) $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(GLES2_LDLIBS) -lEGL -ldl $(CPU_LDLIBS) $(ENCODER_LDLIBS) \
	    $(FORMAT_LDLIBS) -lm

UNIT_TESTS += $(TBIN)/test_stability_gl
