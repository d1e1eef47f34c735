# tests/ — `make test` runs the unit/integration tests of the normal build,
# then the same suite under ASan+UBSan, then the reliability passes.
# Each area's test rules live in tests/<area>/module.mk.
include $(wildcard tests/*/module.mk)

# Debian bookworm's aarch64 GCC 12.2 stops with an internal compiler error
# (vect_transform_reduction) on a loop that reduces fmax over floats
# widened to double with a constant trip count, as three tests do to find
# their largest error. The tests' own loops are not vectorized there; the
# libraries keep the flags every other build has.
ifneq ($(filter aarch64-%,$(CC_TARGET)),)
ifeq ($(shell $(CC) -dumpfullversion 2>/dev/null),12.2.0)
$(OBJ)/tests/%.o: CFLAGS += -fno-tree-loop-vectorize
endif
endif

test: all
	$(MAKE) --no-print-directory test-unit
	$(MAKE) --no-print-directory BUILD=build/asan SAN=1 OPT=-O1 build/asan/lib/libvdi_keepdso.so
	LD_PRELOAD=$(CURDIR)/build/asan/lib/libvdi_keepdso.so ASAN_OPTIONS=verify_asan_link_order=0 \
	    LSAN_OPTIONS=suppressions=$(CURDIR)/tests/reliability/lsan-mesa.supp \
	    $(MAKE) --no-print-directory BUILD=build/asan SAN=1 OPT=-O1 test-unit
	BUILD=$(BUILD) sh tests/run.sh tests/reliability/valgrind_headless.sh
