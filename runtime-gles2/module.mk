# runtime-gles2/ — libvdi_gles2: the OpenGL ES 2.0 runtime. The shader
# texts of runtime-gles2/shaders/ are embedded line by line at build time
# (one C string per line: no literal exceeds C99's 4095-character bound),
# so glShaderSource and glslangValidator (make test) see the same text.
GLES2_LIB := $(LIB)/libvdi_gles2.a
GLES2_LDLIBS := -lGLESv2 -lm
GLES2_SRC := runtime-gles2/slabs.c runtime-gles2/gl.c runtime-gles2/order.c runtime-gles2/shaders.c \
             runtime-gles2/program.c runtime-gles2/boxes.c runtime-gles2/walk.c \
             runtime-gles2/target.c runtime-gles2/runtime.c
GLES2_OBJ := $(GLES2_SRC:%.c=$(OBJ)/%.o)
GLES2_SHADERS := $(sort $(wildcard runtime-gles2/shaders/*.vert runtime-gles2/shaders/*.frag))
GLES2_GEN := $(OBJ)/runtime-gles2/gen/shaders_gen.h

$(GLES2_GEN): $(GLES2_SHADERS) runtime-gles2/module.mk
	@mkdir -p $(dir $@)
	@{ for f in $(GLES2_SHADERS); do \
	     n=$$(basename $$f | tr . _); \
	     printf 'static const char *const vdi__src_%s[] = {\n' $$n; \
	     sed -e 's/\\/\\\\/g' -e 's/"/\\"/g' -e 's/^/    "/' -e 's/$$/\\n",/' $$f; \
	     printf '    0\n};\n'; \
	   done; } > $@.$$$$.tmp && mv $@.$$$$.tmp $@

$(OBJ)/runtime-gles2/shaders.o: $(GLES2_GEN)
$(OBJ)/runtime-gles2/shaders.o: CPPFLAGS += -I$(OBJ)/runtime-gles2/gen

$(GLES2_LIB): $(GLES2_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && $(AR) rcs $@ $^

ALL_TARGETS += $(GLES2_LIB)
INSTALL_LIBS += gles2
