# vdi — top-level Makefile. One explicit, non-recursive build: each folder
# adds its own rules in its module.mk. Targets:
#   make            libraries, the vdi tool and the samples
#   make test       every test, then the sanitizer, 32-bit and valgrind passes
#   make demo       install missing packages (as root), encode, render, compare
#   make bench      the error-against-run-time report (bench/results/)
#   make fuzz       libFuzzer targets for FUZZ_SECONDS each (default 60)
#   make install    PREFIX=/usr/local
#   make cross      aarch64 and 32-bit ARM builds, their tests under qemu-user
# Sanitizer builds are a build folder, not an edit: make BUILD=build/asan SAN=1

CC      ?= cc
BUILD   ?= build
PREFIX  ?= /usr/local
SAN     ?= 0
OPT     ?= -O2
# What the compiler builds for (e.g. aarch64-linux-gnu under make cross).
CC_TARGET := $(shell $(CC) -dumpmachine)

WARN     := -std=c99 -Wall -Wextra -pedantic -Werror
CPPFLAGS := -D_POSIX_C_SOURCE=200809L -Iformat -Iencoder -Iruntime-cpu \
            -Iruntime-gles2 -Iimage -Itests
CFLAGS   := $(WARN) $(OPT) -g -fPIC
LDFLAGS  :=
# 32-bit ARM GCC has _Float16 (the tests' mediump models) only in the IEEE
# half format, which it does not select by default.
ifneq ($(filter arm-%,$(CC_TARGET)),)
CFLAGS   += -mfp16-format=ieee
endif
ifeq ($(SAN),1)
# float-cast-overflow is not part of gcc's "undefined": a double converted to
# an integer type it does not fit is undefined behaviour all the same.
CFLAGS   += -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all \
            -fno-omit-frame-pointer
LDFLAGS  += -fsanitize=address,undefined,float-cast-overflow
endif

LIB  := $(BUILD)/lib
BIN  := $(BUILD)/bin
OBJ  := $(BUILD)/obj
TBIN := $(BUILD)/tests

# Filled by the module files.
ALL_TARGETS :=
UNIT_TESTS  :=   # programs or scripts run by tests/run.sh, in order
INSTALL_LIBS :=

.PHONY: all test test-programs test-unit cross demo bench fuzz install clean
all:

include format/module.mk
include image/module.mk
include encoder/module.mk
include runtime-cpu/module.mk
include runtime-gles2/module.mk
include samples/module.mk
include samples/web/module.mk
include tests/module.mk
include bench/module.mk
include fuzz/module.mk

all: $(ALL_TARGETS)

$(OBJ)/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -MMD -MP -c $< -o $@

-include $(shell find $(OBJ) -name '*.d' 2>/dev/null)

# Every program the tests of this build folder run (`make cross` builds
# them for other architectures), then the tests themselves.
test-programs: all $(UNIT_TESTS)
test-unit: test-programs
	@BUILD=$(BUILD) sh tests/run.sh $(UNIT_TESTS)

clean:
	rm -rf build out
