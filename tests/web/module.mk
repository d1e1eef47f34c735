# tests/web — the runtime in WebGL 1 (the GLES2 every phone's browser has),
# in headless Chromium on ANGLE over SwiftShader and over Mesa llvmpipe.
# `make web-golden` builds the page of tests/web/golden.c with emscripten
# (samples/web/module.mk: WASM_BUILD, the wasm libraries), one file that
# chromium opens as file:// (-sSINGLE_FILE) and whose main runs before
# --dump-dom (-sWASM_ASYNC_COMPILATION=0). test_web_golden.sh builds and
# runs it (normal pass only).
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
web-golden: $(WASM_BUILD)/lib/libz.a
	$(WASM_ENV) $(MAKE) --no-print-directory BUILD=$(WASM_BUILD) OPT=-O2 \
	    CC="$(EMCC) -I$(WASM_ZLIB)" AR=$(EMAR) $(WEB_GOLDEN)

UNIT_TESTS += tests/web/test_web_golden.sh
