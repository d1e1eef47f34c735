# format/ — libvdi_format: the .vdi container (depends on zlib only).
FORMAT_SRC := $(wildcard format/*.c)
FORMAT_OBJ := $(FORMAT_SRC:%.c=$(OBJ)/%.o)
FORMAT_LIB := $(LIB)/libvdi_format.a
FORMAT_LDLIBS := -lz -lm

$(FORMAT_LIB): $(FORMAT_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

ALL_TARGETS += $(FORMAT_LIB)
INSTALL_LIBS += format
