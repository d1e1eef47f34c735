# samples/ — the vdi tool (samples/vdi), the viewer, the kiosk and the
# headless example. The tool links every library; each library's module.mk
# sets its *_LIB and *_LDLIBS.
# `vdi bench` (bench/bench.c and one file per stage, bench/bench.h) is a
# subcommand like the others in samples/vdi.
VDI_BENCH_SRC := bench/bench.c bench/timing.c bench/sweep.c bench/footprint.c \
                 bench/metrics.c bench/csv.c bench/plots.c bench/summary.c bench/out.c
VDI_TOOL_SRC := $(wildcard samples/vdi/*.c) $(VDI_BENCH_SRC)
VDI_TOOL_OBJ := $(VDI_TOOL_SRC:%.c=$(OBJ)/%.o)
$(VDI_BENCH_SRC:%.c=$(OBJ)/%.o): CPPFLAGS += -Isamples/vdi
VDI_TOOL_LIBS := $(GLES2_LIB) $(CPU_LIB) $(ENCODER_LIB) $(IMAGE_LIB) $(FORMAT_LIB)
VDI_TOOL_LDLIBS := $(GLES2_LDLIBS) -lEGL -ldl $(CPU_LDLIBS) $(ENCODER_LDLIBS) $(IMAGE_LDLIBS) \
                   $(FORMAT_LDLIBS) -lpthread -lm

$(BIN)/vdi: $(VDI_TOOL_OBJ) $(VDI_TOOL_LIBS)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $(VDI_TOOL_OBJ) $(VDI_TOOL_LIBS) $(VDI_TOOL_LDLIBS)

ALL_TARGETS += $(BIN)/vdi

# ---- installation: make install PREFIX=/usr/local [DESTDIR=...] ------------
# For every short name N in INSTALL_LIBS (each library's module.mk adds its
# own): lib/libvdi_N.a, lib/libvdi_N.so.VERSION with the links .so.MAJOR and
# .so, include/vdi/<its header>, lib/pkgconfig/vdi-N.pc from
# samples/install/vdi-N.pc.in; and bin/vdi. Headers go to include/vdi/ so
# that the generic name vdi.h cannot collide; the .pc files' Cflags point
# there, so the same #include "vdi_gles2.h" builds in and out of the tree.
VDI_VERSION := $(shell sed -n 's/^\#define VDI_VERSION_STRING "\(.*\)"$$/\1/p' format/vdi.h)
VDI_SOMAJOR := $(firstword $(subst ., ,$(VDI_VERSION)))

# The public header and the link flags of each installed library.
VDI_HEADER_format  := format/vdi.h
VDI_HEADER_encoder := encoder/vdi_encoder.h
VDI_HEADER_cpu     := runtime-cpu/vdi_cpu.h
VDI_HEADER_gles2   := runtime-gles2/vdi_gles2.h
VDI_LDLIBS_format   = $(FORMAT_LDLIBS)
VDI_LDLIBS_encoder  = $(ENCODER_LDLIBS)
VDI_LDLIBS_cpu      = $(CPU_LDLIBS)
VDI_LDLIBS_gles2    = $(GLES2_LDLIBS)

# Shared libraries are linked from the whole static archive (its objects are
# -fPIC), with --no-undefined so that a missing dependency fails here and not
# in an application; every library but format links libvdi_format.so.
# vdi.map exports the vdi_* names only.
VDI_SO = $(LIB)/libvdi_$(1).so.$(VDI_VERSION)
define vdi_shared_rule
$(call VDI_SO,$(1)): $(LIB)/libvdi_$(1).a samples/install/vdi.map $(if $(filter-out format,$(1)),$(call VDI_SO,format))
	$$(CC) -shared $$(LDFLAGS) -Wl,-soname,libvdi_$(1).so.$(VDI_SOMAJOR) \
	    -Wl,--no-undefined -Wl,--as-needed -Wl,--version-script=samples/install/vdi.map \
	    -o $$@ -Wl,--whole-archive $(LIB)/libvdi_$(1).a -Wl,--no-whole-archive \
	    $(if $(filter-out format,$(1)),$(call VDI_SO,format)) $$(VDI_LDLIBS_$(1))
endef
$(foreach n,$(INSTALL_LIBS),$(eval $(call vdi_shared_rule,$(n))))
VDI_SHARED_LIBS := $(foreach n,$(INSTALL_LIBS),$(call VDI_SO,$(n)))

# One library's files under the directory $(2), for the prefix $(3) that
# its .pc file names ($(2) is $(3) unless DESTDIR stages it elsewhere).
define vdi_install_lib
	install -m 644 $(LIB)/libvdi_$(1).a $(2)/lib/
	install -m 755 $(call VDI_SO,$(1)) $(2)/lib/
	ln -sf libvdi_$(1).so.$(VDI_VERSION) $(2)/lib/libvdi_$(1).so.$(VDI_SOMAJOR)
	ln -sf libvdi_$(1).so.$(VDI_SOMAJOR) $(2)/lib/libvdi_$(1).so
	install -m 644 $(VDI_HEADER_$(1)) $(2)/include/vdi/
	sed -e 's|@PREFIX@|$(3)|' -e 's|@VERSION@|$(VDI_VERSION)|' \
	    -e 's|@LIBS_PRIVATE@|$(strip $(VDI_LDLIBS_$(1)))|' \
	    samples/install/vdi-$(1).pc.in > $(2)/lib/pkgconfig/vdi-$(1).pc

endef

# Everything under the directory $(1) for the prefix $(2).
define vdi_install_all
	install -d $(1)/lib/pkgconfig $(1)/include/vdi $(1)/bin
	$(foreach n,$(INSTALL_LIBS),$(call vdi_install_lib,$(n),$(1),$(2)))
	install -m 755 $(BIN)/vdi $(1)/bin/
endef

VDI_INSTALL_INPUTS = $(foreach n,$(INSTALL_LIBS),$(LIB)/libvdi_$(n).a \
    $(VDI_HEADER_$(n)) samples/install/vdi-$(n).pc.in) $(VDI_SHARED_LIBS) $(BIN)/vdi

install: $(VDI_INSTALL_INPUTS)
	$(call vdi_install_all,$(DESTDIR)$(PREFIX),$(PREFIX))

# ---- the samples ------------------------------------------------------------
# vdi-contact: the contact sheet of `make demo` (image/ only).
$(BIN)/vdi-contact: $(OBJ)/samples/demo/contact.o $(IMAGE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(IMAGE_LDLIBS)

ALL_TARGETS += $(BIN)/vdi-contact

# make demo: packages first (they may be what the build needs), so the
# script builds, not a prerequisite.
demo:
	MAKE="$(MAKE)" BUILD="$(BUILD)" sh samples/demo/demo.sh

# vdi-headless: EGL surfaceless -> load -> draw -> PNG, libpng directly (it
# is also built out of the tree, by tests/samples/test_install.sh, against
# the installed libraries through pkg-config alone).
SAMPLES_EGL_LDLIBS := $(shell pkg-config --libs egl 2>/dev/null || echo -lEGL)
SAMPLES_GLFW_LDLIBS := $(shell pkg-config --libs glfw3 2>/dev/null || echo -lglfw)
SAMPLES_PNG_LDLIBS := $(shell pkg-config --libs libpng 2>/dev/null || echo -lpng)

$(BIN)/vdi-headless: $(OBJ)/samples/headless/headless.o $(GLES2_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(SAMPLES_EGL_LDLIBS) $(SAMPLES_PNG_LDLIBS) \
	    $(GLES2_LDLIBS) $(FORMAT_LDLIBS)

# vdi-viewer and vdi-kiosk: GLFW (GLES2 API, EGL context creation); the
# camera (orbit.c) and the file-in-runtime code (scene.c) are shared.
SAMPLES_SCENE_OBJ := $(OBJ)/samples/viewer/scene.o $(OBJ)/samples/viewer/screenshot.o \
                     $(OBJ)/samples/viewer/orbit.o
SAMPLES_SCENE_LIBS := $(GLES2_LIB) $(IMAGE_LIB) $(FORMAT_LIB)
SAMPLES_SCENE_LDLIBS = $(SAMPLES_GLFW_LDLIBS) $(GLES2_LDLIBS) $(IMAGE_LDLIBS) $(FORMAT_LDLIBS)

$(BIN)/vdi-viewer: $(OBJ)/samples/viewer/viewer.o $(SAMPLES_SCENE_OBJ) $(SAMPLES_SCENE_LIBS)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(SAMPLES_SCENE_LDLIBS)

$(BIN)/vdi-kiosk: $(OBJ)/samples/kiosk/kiosk.o $(OBJ)/samples/kiosk/kiosk_state.o \
        $(SAMPLES_SCENE_OBJ) $(SAMPLES_SCENE_LIBS)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(SAMPLES_SCENE_LDLIBS)

$(OBJ)/samples/kiosk/%.o: CPPFLAGS += -Isamples/viewer

ALL_TARGETS += $(BIN)/vdi-headless $(BIN)/vdi-viewer $(BIN)/vdi-kiosk
