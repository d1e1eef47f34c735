# image/ — libvdi_image: PNG through libpng, compositing, the metrics of
# `vdi diff` (internal to the project, not installed).
IMAGE_SRC := $(wildcard image/*.c)
IMAGE_OBJ := $(IMAGE_SRC:%.c=$(OBJ)/%.o)
IMAGE_LIB := $(LIB)/libvdi_image.a
IMAGE_LDLIBS := $(shell pkg-config --libs libpng 2>/dev/null || echo -lpng) -lz -lm

$(IMAGE_LIB): $(IMAGE_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

ALL_TARGETS += $(IMAGE_LIB)
