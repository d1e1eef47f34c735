# tests/web/ — the page of samples/web in headless chromium (ANGLE over
# SwiftShader and over Mesa llvmpipe), in the normal pass only: the test
# hook against `vdi render`, its errors, the gestures and the phone
# screenshot. lib.sh is their shared shell code. The page is built first
# where emscripten is installed; without it (or chromium) they skip.
WEB_TESTS := tests/web/test_web_hook.sh tests/web/test_web_errors.sh \
             tests/web/test_web_gestures.sh
ifeq ($(BUILD),build)
ifneq ($(shell command -v $(EMCC) 2>/dev/null),)
$(WEB_TESTS): web
endif
endif
$(WEB_TESTS): $(BIN)/vdi $(TBIN)/png_probe

UNIT_TESTS += $(WEB_TESTS)
