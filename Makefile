# The two commands: `make demo` and `make test` do all the set-up on a fresh Debian bookworm
# machine (install missing packages, configure, build in Release) and then run.
BUILD_DIR ?= build
MAKEFLAGS += --no-print-directory
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# Build for this machine (AVX2/AVX-512 where present). Tests compare with tolerances, so results
# do not depend on the instruction set; set NATIVE=OFF for a portable binary.
NATIVE ?= ON
CMAKE_FLAGS ?=

.PHONY: all deps configure build test demo bench sanitize clean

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

# The whole suite with AddressSanitizer and UndefinedBehaviorSanitizer, in a build folder of its
# own; any report fails the test that made it (tests/sanitize/: what is suppressed, and why).
SANITIZE_DIR ?= build-sanitize
SANITIZE_ENV = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
sanitize: deps
	@cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=Release -DSMOOTHBETA_NATIVE=$(NATIVE) \
	  -DSMOOTHBETA_SANITIZE=address,undefined -DSMOOTHBETA_BUILD_BENCHMARKS=OFF $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(SANITIZE_DIR) -j $(JOBS)
	@cd $(SANITIZE_DIR) && $(SANITIZE_ENV) ctest --output-on-failure -j $(JOBS)

bench: build
	@$(BUILD_DIR)/bin/smoothbeta_bench --benchmark_counters_tabular=true $(BENCH_FLAGS)

clean:
	@rm -rf $(BUILD_DIR)
