# tests/cross/ — `make cross`: the libraries and test programs built for
# aarch64 and 32-bit ARM (build/aarch64, build/armhf), the format, encoder
# and runtime-cpu tests run under qemu-user (tests/cross/cross.sh). In
# `make test` it runs in the normal pass only, and skips where the cross
# toolchains are not installed.
cross:
	MAKE="$(MAKE)" sh tests/cross/cross.sh

UNIT_TESTS += tests/cross/cross.sh
