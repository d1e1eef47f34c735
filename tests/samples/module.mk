# tests/samples/ — the samples' tests: the interactive camera of the viewer
# and the kiosk, the contact sheet, installation, and the viewer, kiosk and
# headless screenshots against `vdi render`.
$(TBIN)/test_orbit: $(OBJ)/tests/samples/test_orbit.o $(OBJ)/samples/viewer/orbit.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(FORMAT_LDLIBS)
$(OBJ)/tests/samples/test_orbit.o: CPPFLAGS += -Isamples/viewer

UNIT_TESTS += $(TBIN)/test_orbit

$(TBIN)/test_kiosk_state: $(OBJ)/tests/samples/test_kiosk_state.o \
        $(OBJ)/samples/kiosk/kiosk_state.o $(OBJ)/samples/viewer/orbit.o $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(FORMAT_LDLIBS)
$(OBJ)/tests/samples/test_kiosk_state.o $(OBJ)/samples/kiosk/kiosk_state.o: \
    CPPFLAGS += -Isamples/viewer -Isamples/kiosk

UNIT_TESTS += $(TBIN)/test_kiosk_state

# test_install.sh checks a staged `make install` (same recipe, prefix
# $(BUILD)/stage): the copy of the script that run.sh runs is made right
# after staging, so the stage is never older than what it was made from.
# install.env hands the script the stage and this build's LDFLAGS (the
# sanitizer build's libraries need them in the programs they link into).
VDI_STAGE = $(abspath $(BUILD))/stage
$(TBIN)/test_install.sh: tests/samples/test_install.sh $(VDI_INSTALL_INPUTS) \
        samples/headless/headless.c
	rm -rf $(VDI_STAGE)
	$(call vdi_install_all,$(VDI_STAGE),$(VDI_STAGE),$(VDI_STAGE)/etc/magic)
	@mkdir -p $(dir $@)
	printf 'STAGE=%s\nSTAGE_LDFLAGS="%s"\n' '$(VDI_STAGE)' '$(strip $(LDFLAGS))' \
	    > $(TBIN)/install.env
	cp tests/samples/test_install.sh $@

UNIT_TESTS += $(TBIN)/test_install.sh

# png_probe: pixel values for the shell tests.
$(TBIN)/png_probe: $(OBJ)/tests/samples/png_probe.o $(IMAGE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(IMAGE_LDLIBS)

# The screenshot tests (Xvfb): their programs are prerequisites of the
# scripts, so `make test-unit UNIT_TESTS=tests/samples/test_kiosk.sh` builds them.
tests/samples/test_viewer.sh: $(TBIN)/png_probe $(BIN)/vdi-viewer $(BIN)/vdi
tests/samples/test_kiosk.sh: $(TBIN)/png_probe $(BIN)/vdi-kiosk $(BIN)/vdi
tests/samples/test_demo.sh: $(TBIN)/png_probe $(BIN)/vdi-contact $(BIN)/vdi

UNIT_TESTS += tests/samples/test_viewer.sh tests/samples/test_kiosk.sh \
              tests/samples/test_demo.sh

# the demo's packages: .ci/packages-run covers the headers of its build
UNIT_TESTS += tests/samples/test_packages.sh
