# The two commands: `make demo` and `make test` do all the set-up on a fresh Debian bookworm
# machine (install missing packages, configure, build in Release) and then run.
BUILD_DIR ?= build
MAKEFLAGS += --no-print-directory
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# Build for this machine (AVX2/AVX-512 where present). Tests compare with tolerances, so results
# do not depend on the instruction set; set NATIVE=OFF for a portable binary.
NATIVE ?= ON
CMAKE_FLAGS ?=

.PHONY: all deps configure build test demo bench bench-fleet sanitize fuzz sanitize-deps clean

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

# The sanitizer builds and the fuzzers (docs/RELIABILITY.md), each in a build folder of its own,
# all compiled by clang: its UndefinedBehaviorSanitizer checks more than GCC's (an offset applied
# to a null pointer, found this way), libFuzzer comes with it, and ThreadSanitizer needs an OpenMP
# runtime that reports its synchronisation (LLVM's libomp with its archer tool; GCC's libgomp does
# not, and every OpenMP barrier would look like a race). Any report fails the run.
#
# make sanitize: the whole suite with AddressSanitizer and UndefinedBehaviorSanitizer, then the
# tests of the OpenMP paths with ThreadSanitizer on 2 threads. The address build also carries the
# coverage instrumentation the fuzz targets need (-fsanitize=fuzzer-no-link), so that `make fuzz`
# reuses it instead of compiling the libraries a third time (CI runs both).
SANITIZE_DIR ?= build-sanitize
TSAN_DIR ?= build-tsan
CLANG_CMAKE = -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release -DSMOOTHBETA_NATIVE=$(NATIVE) \
  -DSMOOTHBETA_BUILD_BENCHMARKS=OFF -DSMOOTHBETA_BUILD_PYTHON=OFF $(CMAKE_FLAGS)
SANITIZE_ENV = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  SMOOTHBETA_CRASH_KILLS=$(SANITIZE_CRASH_KILLS)
# The reproduction check (reproduce_small: tiny runs of every experiment against committed CSVs)
# tests numbers, which the sanitizers do not change, and takes ten times longer under them: it
# runs in `make test` only. So does mpi_test: Open MPI's runtime keeps allocations to the end
# of the process, which LeakSanitizer reports as leaks of mpirun's ranks; the splitting code
# itself runs under the sanitizers in parallel_test (ranks as threads of one process).
# The Cornell benchmark's short runs (cornell_experiment_test) test numbers and files too, and
# filter five full photographs several times; their code (the bank's channels, depth, the
# segmentation, best_point) runs under the sanitizers in its unit tests: make test only.
# The crash-safety test's SIGKILLs test atomic renames, not memory: under the sanitizers a tenth
# of them, which saves about 7 minutes of CI (`make test` runs all 100 of each).
SANITIZE_CRASH_KILLS ?= 10
# The tests whose code runs OpenMP loops: kernel sums, losses, the search, criteria and the pool
# cache, the controller, the filter bank (both paths, and its channels), standardisation, image
# pools, ground truth, the interrupt check polled inside those loops, the kernel tree and the
# staged search, and the searches with a learned and an adaptive prior.
TSAN_TESTS = kernel_test loo_loss_test bandwidth_test acquisition_test active_test control_test \
  filter_bank_test recursive_gaussian_test feature_scaler_test image_pool_test ground_truth_test \
  interrupt_test kernel_tree_test bandwidth_staged_test learned_prior_test adaptive_prior_test \
  filter_bank_channels_test
sanitize: sanitize-deps
	@cmake -S . -B $(SANITIZE_DIR) $(CLANG_CMAKE) -DSMOOTHBETA_SANITIZE=address,undefined \
	  -DSMOOTHBETA_FUZZ=ON >/dev/null
	@cmake --build $(SANITIZE_DIR) -j $(JOBS)
	@cd $(SANITIZE_DIR) && $(SANITIZE_ENV) ctest --output-on-failure -j $(JOBS) -E '^(reproduce_small|mpi_test|cornell_experiment_test)$$'
	@cmake -S . -B $(TSAN_DIR) $(CLANG_CMAKE) -DSMOOTHBETA_SANITIZE=thread -DSMOOTHBETA_BUILD_APPS=OFF \
	  >/dev/null
	@cmake --build $(TSAN_DIR) -j $(JOBS) --target $(TSAN_TESTS)
	@scripts/run-tsan-tests.sh $(TSAN_DIR) $(TSAN_TESTS)

# make fuzz SECONDS=N: each libFuzzer target of fuzz/ for N seconds (default 60), two at a time,
# from its committed seed corpus; what they find goes to $(SANITIZE_DIR)/fuzz/.
SECONDS ?= 60
fuzz: sanitize-deps
	@cmake -S . -B $(SANITIZE_DIR) $(CLANG_CMAKE) -DSMOOTHBETA_SANITIZE=address,undefined \
	  -DSMOOTHBETA_FUZZ=ON >/dev/null
	@cmake --build $(SANITIZE_DIR) -j $(JOBS) --target fuzzers
	@fuzz/run.sh $(SANITIZE_DIR) $(SECONDS) $(JOBS)

sanitize-deps: deps
	@scripts/install-deps.sh --sanitizers

bench: build
	@$(BUILD_DIR)/bin/smoothbeta_bench --benchmark_counters_tabular=true $(BENCH_FLAGS)
	@if [ -d $(BUILD_DIR)/python/smoothbeta ]; then \
	  PYTHONPATH=$(BUILD_DIR)/python /usr/bin/python3 bench/python_overhead.py; fi

# The fleet figure (docs/SCALING.md): 8 simulated robots, 10,000 ask/tell rounds, on a PostgreSQL
# server it starts and on an SQLite file (bench/fleet.sh).
bench-fleet: build
	@bench/fleet.sh $(BUILD_DIR)

clean:
	@rm -rf $(BUILD_DIR)
