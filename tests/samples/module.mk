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
