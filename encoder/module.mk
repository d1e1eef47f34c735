# encoder/ — libvdi_encoder: volume readers, phantoms, transfer functions,
# the streaming segmenter and the CPU raycaster (C99 + pthreads + zlib, and
# libbz2 for the bzip2 encoding of NRRD).
ENCODER_SRC := $(wildcard encoder/*.c)
ENCODER_OBJ := $(ENCODER_SRC:%.c=$(OBJ)/%.o)
ENCODER_LIB := $(LIB)/libvdi_encoder.a
ENCODER_LDLIBS := -lz -lbz2 -lpthread -lm

$(ENCODER_LIB): $(ENCODER_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

ALL_TARGETS += $(ENCODER_LIB)
INSTALL_LIBS += encoder
