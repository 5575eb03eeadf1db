// Posterior over every pixel of a 640 x 480 image (m = 307,200 queries) from n = 550 trials in
// d = 151 features of which 12 have non-zero precision, as after the paper's bandwidth search.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "bench_data.hpp"

namespace smoothbeta::bench {
namespace {

void BM_Posterior(benchmark::State& state) {
  const Index m = state.range(0), n = state.range(1), active = state.range(2);
  const Index d = state.range(3);
  SmoothedBeta model = grasp_like_model(n, d, std::min<Index>(12, d), 1);
  VectorXd w = VectorXd::Zero(d);
  for (Index k = 0; k < active; ++k) w(k * (d / active)) = 20.0;  // spread over the bank
  model.set_precision(w);
  const RowMatrix queries = uniform_matrix(m, d, 2);
  for (auto _ : state) {
    BetaPosterior p = model.posterior(queries);
    benchmark::DoNotOptimize(p.alpha.data());
  }
  state.counters["queries"] = static_cast<double>(m);
  state.counters["pairs_per_s"] =
      benchmark::Counter(static_cast<double>(m) * static_cast<double>(n),
                         benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Posterior)
    ->ArgNames({"m", "n", "active", "d"})
    ->Args({307200, 550, 12, 151})
    ->Args({307200, 550, 12, 12})
    ->Args({307200, 550, 151, 151})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace smoothbeta::bench
