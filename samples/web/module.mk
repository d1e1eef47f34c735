# samples/web/ — the libraries in WebAssembly for the browser (WebGL 1 is
# OpenGL ES 2.0), built with Debian's emscripten. `make wasm-libs` compiles
# zlib (Debian's source package: samples/web/zlib-source.sh) and
# libvdi_format, libvdi_gles2 and libvdi_cpu, unchanged, into their own
# build folder WASM_BUILD by the same rules as the native build.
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

.PHONY: wasm-libs
wasm-libs: $(WASM_BUILD)/lib/libz.a
	$(WASM_ENV) $(MAKE) --no-print-directory BUILD=$(WASM_BUILD) OPT=-O2 \
	    CC="$(EMCC) -I$(WASM_ZLIB)" AR=$(EMAR) $(filter-out %/libz.a,$(WASM_LIBS))
