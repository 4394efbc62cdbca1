# Thin front end over CMake. `make demo` and `make test` each do all the set-up.
BUILD ?= build
JOBS  ?= $(shell nproc)
CMAKE_FLAGS ?=
OUT ?= results
# ccache when present (deploy/install-deps.sh installs it): paths relative to the checkout,
# so another clone of the same sources (CI's) reuses the objects.
ifneq ($(shell command -v ccache 2> /dev/null),)
  CMAKE_LAUNCHER := -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache
  export CCACHE_BASEDIR := $(CURDIR)
endif

.PHONY: deps configure build test test-unit test-integration test-container test-stress test-sanitize image package install demo bench clean

deps:
	./deploy/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_LAUNCHER) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) --timeout 600

test-unit: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -L unit

test-integration: build
	ctest --test-dir $(BUILD) --output-on-failure -L integration

test-container: build
	ctest --test-dir $(BUILD) --output-on-failure -L container

# The unit tests (label unit: the laws, the follower library, the tracker, the guards, the
# parsers, the writers) under AddressSanitizer and UndefinedBehaviorSanitizer, in their own
# build tree (-O1: quick to compile, fast enough to run; -Wno-maybe-uninitialized: GCC 12
# reports std::regex's std::function as maybe-uninitialized under ASan); any report stops
# the test (-fno-sanitize-recover=all). TSan: SANITIZE=thread (docs/explanation/performance.md).
SANITIZE ?= address,undefined
SAN_BUILD ?= $(BUILD)-sanitize
test-sanitize: deps
	cmake -S . -B $(SAN_BUILD) -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -Wno-maybe-uninitialized" -DCMAKE_C_FLAGS=-O1 \
	  -DCEFC_SANITIZE=$(SANITIZE) $(CMAKE_LAUNCHER) $(CMAKE_FLAGS)
	cmake --build $(SAN_BUILD) -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir $(SAN_BUILD) --output-on-failure -j $(JOBS) --timeout 600 -L unit

# The timing-sensitive tests (tests/stress_tests.txt, or STRESS_TESTS: ctest names), each
# STRESS_RUNS times beside two busy loops (tests/stress.sh; failed runs are kept).
STRESS_RUNS ?= 20
STRESS_TESTS ?=
test-stress: build
	./tests/stress.sh -n $(STRESS_RUNS) $(BUILD) $(STRESS_TESTS)

# The Debian packages cefc and libcefc-dev (CPack, cmake/install.cmake) into $(BUILD)/packages/.
package: build
	cd $(BUILD) && cpack -G DEB -B "$$PWD/packages"

# Installs into PREFIX (default /usr/local): every program, the CMake package, the units.
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# The podman image from the working tree (the package on the local Debian base, cached by its contents).
image: build
	./deploy/container/build-image.sh $(BUILD)

demo: build
	./deploy/demo.sh $(BUILD) $(OUT)

bench: build
	./bench/run.sh $(BUILD)

clean:
	rm -rf $(BUILD)
