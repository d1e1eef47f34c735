# tests/stability/ — the stiff and extreme cases suite (issue 8): segmenter,
# quantizer, raycaster and CPU reference against long-double models, with
# flush-to-zero on and off and the _Float16 model of the fragment math.
STAB_OBJ := $(OBJ)/tests/stability/test_stability.o $(OBJ)/tests/stability/model.o \
            $(OBJ)/tests/stability/half.o

# model.c switches MXCSR through <pmmintrin.h>: SSE3 is part of every
# x86-64 this runs on (elsewhere the FTZ runs are skipped, not faked).
ifeq ($(shell uname -m),x86_64)
$(OBJ)/tests/stability/model.o: CFLAGS += -msse3
endif

$(TBIN)/test_stability: $(STAB_OBJ) $(CPU_LIB) $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(CPU_LDLIBS) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_stability
