# samples/web/ — the libraries in WebAssembly for the browser (WebGL 1 is
# OpenGL ES 2.0), built with Debian's emscripten. `make wasm-libs` compiles
# zlib (Debian's source package: samples/web/zlib-source.sh) and
# libvdi_format, libvdi_gles2 and libvdi_cpu, unchanged, into their own
# build folder WASM_BUILD by the same rules as the native build. `make web`
# links them with the page's C front (web.c, and scene.c and orbit.c of
# samples/viewer) into WEB_DIR: index.html, viewer.js, viewer.css (plain
# HTML/CSS/JS) and vdi.js + vdi.wasm (emscripten's loader and the code).
EMCC ?= emcc
EMAR ?= emar
WASM_BUILD ?= build/wasm
# Debian's emscripten finds its node modules (acorn, …) only through NODE_PATH.
WASM_ENV := NODE_PATH=/usr/share/nodejs
WASM_ZLIB := $(WASM_BUILD)/deps/zlib
WASM_ZLIB_SRC := adler32 crc32 deflate inflate inffast inftrees trees zutil compress uncompr
WASM_LIBS := $(WASM_BUILD)/lib/libvdi_gles2.a $(WASM_BUILD)/lib/libvdi_cpu.a \
             $(WASM_BUILD)/lib/libvdi_format.a $(WASM_BUILD)/lib/libz.a

$(WASM_ZLIB)/inflate.c:
	sh samples/web/zlib-source.sh $(WASM_BUILD)/deps

$(WASM_BUILD)/lib/libz.a: $(WASM_ZLIB)/inflate.c
	@mkdir -p $(WASM_BUILD)/obj/zlib $(dir $@)
	for f in $(WASM_ZLIB_SRC); do \
	    $(WASM_ENV) $(EMCC) -O2 -c $(WASM_ZLIB)/$$f.c -o $(WASM_BUILD)/obj/zlib/$$f.o || exit 1; \
	done
	rm -f $@ && $(WASM_ENV) $(EMAR) rcs $@ $(WASM_ZLIB_SRC:%=$(WASM_BUILD)/obj/zlib/%.o)

# The same rules, in the WebAssembly build folder (the encoder of
# tests/web's golden page without NRRD's bzip2: there is no libbz2 here).
WASM_MAKE = $(WASM_ENV) $(MAKE) --no-print-directory BUILD=$(WASM_BUILD) OPT=-O2 \
    CC="$(EMCC) -I$(WASM_ZLIB) -DVDI_NO_BZIP2" AR=$(EMAR)

# `web` and `web-golden` build the libraries they share through this one
# target first, so that under make -j their sub-makes never write the same
# archive at once.
.PHONY: wasm-libs web
wasm-libs: $(WASM_BUILD)/lib/libz.a
	$(WASM_MAKE) $(filter-out %/libz.a,$(WASM_LIBS))

# ---- make web ---------------------------------------------------------------
# The link runs in the sub-make above, where $(OBJ) and $(LIB) are those of
# WASM_BUILD. Flags (emscripten 3.1.6): WASM_ASYNC_COMPILATION=0 so that
# main has run before chromium --dump-dom reads the page (the test hook);
# FILESYSTEM=0 (the bytes come from JS); memory grows up to 2 GiB for
# large files; the wasm stays a file of its own (served, not file://).
WEB_DIR ?= build/web
WEB_OBJ = $(OBJ)/samples/web/web.o $(OBJ)/samples/viewer/scene.o $(OBJ)/samples/viewer/orbit.o
WEB_STATIC := index.html viewer.js viewer.css
WEB_LDFLAGS := -O2 -sENVIRONMENT=web -sWASM_ASYNC_COMPILATION=0 -sFILESYSTEM=0 \
    -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=2147483648 -sINITIAL_MEMORY=33554432 \
    -sEXPORTED_FUNCTIONS=_main,_malloc,_free \
    -sEXPORTED_RUNTIME_METHODS=UTF8ToString,stringToUTF8,lengthBytesUTF8

$(OBJ)/samples/web/web.o: CPPFLAGS += -Isamples/viewer

$(WEB_DIR)/vdi.js: $(WEB_OBJ) $(GLES2_LIB) $(FORMAT_LIB) $(LIB)/libz.a
	@mkdir -p $(dir $@)
	$(CC) $(WEB_LDFLAGS) -o $@ $^

$(WEB_DIR)/%: samples/web/%
	@mkdir -p $(dir $@)
	cp $< $@

web: wasm-libs
	$(WASM_MAKE) $(WEB_DIR)/vdi.js $(WEB_STATIC:%=$(WEB_DIR)/%)
	@cd $(WEB_DIR) && total=$$(for f in $(WEB_STATIC) vdi.js vdi.wasm; do gzip -9c $$f; done | wc -c) && \
	    echo "make web: $(WEB_DIR)/index.html, $$total bytes gzip -9 in all (without the .vdi)"
