# samples/ — the vdi tool (samples/vdi), the viewer, the kiosk and the
# headless example. The tool links every library; each library's module.mk
# sets its *_LIB and *_LDLIBS.
VDI_TOOL_SRC := $(wildcard samples/vdi/*.c)
VDI_TOOL_OBJ := $(VDI_TOOL_SRC:%.c=$(OBJ)/%.o)
VDI_TOOL_LIBS := $(GLES2_LIB) $(CPU_LIB) $(ENCODER_LIB) $(IMAGE_LIB) $(FORMAT_LIB)
VDI_TOOL_LDLIBS := $(GLES2_LDLIBS) $(CPU_LDLIBS) $(ENCODER_LDLIBS) $(IMAGE_LDLIBS) \
                   $(FORMAT_LDLIBS) -lpthread -lm

$(BIN)/vdi: $(VDI_TOOL_OBJ) $(VDI_TOOL_LIBS)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $(VDI_TOOL_OBJ) $(VDI_TOOL_LIBS) $(VDI_TOOL_LDLIBS)

ALL_TARGETS += $(BIN)/vdi
