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

.PHONY: deps configure build test test-unit test-integration test-container test-stress image package install demo bench clean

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
