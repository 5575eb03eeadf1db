// The kernel's exponential (src/fast_exp.hpp) against the C library's, on one thread: the part
// of a posterior that is not the distance. Values per second over a buffer in L1 cache.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "fast_exp.hpp"

namespace smoothbeta::bench {
namespace {

constexpr int kValues = 256;

std::vector<double> exponents() {
  std::vector<double> x(kValues);
  for (int i = 0; i < kValues; ++i) x[static_cast<std::size_t>(i)] = -0.1 * i;
  return x;
}

void BM_FastExp(benchmark::State& state) {
  const std::vector<double> in = exponents();
  std::vector<double> out(kValues);
  for (auto _ : state) {
    for (int i = 0; i < kValues; i += internal::kVecWidth)
      internal::store_vec(
          &out[static_cast<std::size_t>(i)],
          internal::exp_nonpositive(internal::load_vec(&in[static_cast<std::size_t>(i)])));
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["values_per_s"] =
      benchmark::Counter(kValues, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_FastExp);

void BM_StdExp(benchmark::State& state) {
  const std::vector<double> in = exponents();
  std::vector<double> out(kValues);
  for (auto _ : state) {
    for (int i = 0; i < kValues; ++i)
      out[static_cast<std::size_t>(i)] = std::exp(in[static_cast<std::size_t>(i)]);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["values_per_s"] =
      benchmark::Counter(kValues, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StdExp);

}  // namespace
}  // namespace smoothbeta::bench
