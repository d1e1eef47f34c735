# tests/ — `make test` runs the unit/integration tests of the normal build,
# then the same suite under ASan+UBSan, then the reliability passes.
# Each area's test rules live in tests/<area>/module.mk.
include $(wildcard tests/*/module.mk)

test: all
	$(MAKE) --no-print-directory test-unit
	$(MAKE) --no-print-directory BUILD=build/asan SAN=1 OPT=-O1 build/asan/lib/libvdi_keepdso.so
	LD_PRELOAD=$(CURDIR)/build/asan/lib/libvdi_keepdso.so ASAN_OPTIONS=verify_asan_link_order=0 \
	    LSAN_OPTIONS=suppressions=$(CURDIR)/tests/reliability/lsan-mesa.supp \
	    $(MAKE) --no-print-directory BUILD=build/asan SAN=1 OPT=-O1 test-unit
	BUILD=$(BUILD) sh tests/run.sh tests/reliability/valgrind_headless.sh
