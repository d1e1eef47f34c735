# encoder/ — libvdi_encoder: volume readers, phantoms, transfer functions,
# the streaming segmenter and the CPU raycaster (C99 + pthreads + zlib).
ENCODER_SRC := $(wildcard encoder/*.c)
ENCODER_OBJ := $(ENCODER_SRC:%.c=$(OBJ)/%.o)
ENCODER_LIB := $(LIB)/libvdi_encoder.a
ENCODER_LDLIBS := -lz -lpthread -lm

$(ENCODER_LIB): $(ENCODER_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

ALL_TARGETS += $(ENCODER_LIB)
INSTALL_LIBS += encoder
