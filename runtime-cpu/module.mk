# runtime-cpu/ — libvdi_cpu: the exact reference renderer (pthreads, libm).
CPU_SRC := $(wildcard runtime-cpu/*.c)
CPU_OBJ := $(CPU_SRC:%.c=$(OBJ)/%.o)
CPU_LIB := $(LIB)/libvdi_cpu.a
CPU_LDLIBS := -lpthread -lm

$(CPU_LIB): $(CPU_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

ALL_TARGETS += $(CPU_LIB)
INSTALL_LIBS += cpu
