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
tests/web/test_web_golden.sh: web-golden
endif
endif
$(WEB_TESTS): $(BIN)/vdi $(TBIN)/png_probe

UNIT_TESTS += $(WEB_TESTS) tests/web/test_web_golden.sh

# The runtime's golden images and shader variants in WebGL:
# `make web-golden` builds the page of tests/web/golden.c with emscripten
# (samples/web/module.mk: WASM_BUILD, the wasm libraries), one file that
# chromium opens as file:// (-sSINGLE_FILE) and whose main runs before
# --dump-dom (-sWASM_ASYNC_COMPILATION=0); test_web_golden.sh runs it.
WEB_GOLDEN := $(WASM_BUILD)/tests/web_golden.html
WEB_GOLDEN_LDFLAGS := -sSINGLE_FILE=1 -sWASM_ASYNC_COMPILATION=0 -sMINIFY_HTML=0 \
                      -sALLOW_MEMORY_GROWTH=1 -sENVIRONMENT=web \
                      --shell-file tests/web/golden_shell.html

# Built by a sub-make with BUILD=$(WASM_BUILD) and CC=emcc, so that the
# object rule and the libraries are those of the wasm build.
$(OBJ)/tests/web/golden.o: CPPFLAGS += -Isamples/vdi -Itests/gles2
$(TBIN)/web_golden.html: $(OBJ)/tests/web/golden.o $(GLES2_LIB) $(CPU_LIB) $(ENCODER_LIB) \
                         $(FORMAT_LIB) tests/web/golden_shell.html
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) $(WEB_GOLDEN_LDFLAGS) -o $@ $(filter %.o %.a,$^) $(LIB)/libz.a -lm

.PHONY: web-golden
web-golden: wasm-libs
	$(WASM_MAKE) $(WEB_GOLDEN)
