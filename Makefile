# The two commands: `make demo` and `make test` do all the set-up on a fresh Debian bookworm
# machine (install missing packages, configure, build in Release) and then run.
BUILD_DIR ?= build
MAKEFLAGS += --no-print-directory
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# Build for this machine (AVX2/AVX-512 where present). Tests compare with tolerances, so results
# do not depend on the instruction set; set NATIVE=OFF for a portable binary.
NATIVE ?= ON
CMAKE_FLAGS ?=

.PHONY: all deps configure build test demo bench clean

all: build

deps:
	@scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release -DSMOOTHBETA_NATIVE=$(NATIVE) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

demo: build
	@scripts/demo.sh $(BUILD_DIR)/bin/smoothbeta

bench: build
	@$(BUILD_DIR)/bin/smoothbeta_bench --benchmark_counters_tabular=true $(BENCH_FLAGS)

clean:
	@rm -rf $(BUILD_DIR)
