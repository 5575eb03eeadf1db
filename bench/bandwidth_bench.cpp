// One bandwidth fit (Sec. 3.3) at the size of the paper's batch experiment: n = 550, d = 151.
#include <benchmark/benchmark.h>

#include "bench_data.hpp"
#include "smoothbeta/bandwidth.hpp"

namespace smoothbeta::bench {
namespace {

void BM_LooLossAndGradient(benchmark::State& state) {
  const SmoothedBeta model = grasp_like_model(state.range(0), state.range(1), 12, 3);
  const VectorXd w = VectorXd::Constant(state.range(1), 1.0 / static_cast<double>(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(loo_loss(model, w).value);
}
BENCHMARK(BM_LooLossAndGradient)->Args({550, 151})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BandwidthFit(benchmark::State& state) {
  const SmoothedBeta data = grasp_like_model(state.range(0), state.range(1), 12, 3);
  BandwidthSummary summary;
  for (auto _ : state) {
    SmoothedBeta model = data;
    summary = learn_precision(model);
  }
  state.counters["evaluations"] = summary.evaluations;
  state.counters["active"] = static_cast<double>(summary.active.size());
  state.counters["loss"] = summary.loss;
}
BENCHMARK(BM_BandwidthFit)->Args({550, 151})->Unit(benchmark::kMillisecond)->UseRealTime();

// The search with each prior option (issue 15): fixed (as BM_BandwidthFit), learned, adaptive
// (its regression fitted twice, then the strength learned again); the issue asks the adaptive
// one at most twice the fixed one's time.
void BM_BandwidthFitPrior(benchmark::State& state) {
  const SmoothedBeta data = grasp_like_model(550, 151, 12, 3);
  BandwidthOptions options;
  options.prior = static_cast<PriorMode>(state.range(0));
  BandwidthSummary summary;
  for (auto _ : state) {
    SmoothedBeta model = data;
    summary = learn_precision(model, options);
  }
  state.SetLabel(to_string(options.prior));
  state.counters["evaluations"] = summary.evaluations;
  state.counters["active"] = static_cast<double>(summary.active.size());
  state.counters["loss"] = summary.loss;
}
BENCHMARK(BM_BandwidthFitPrior)
    ->Arg(static_cast<int>(PriorMode::kFixed))
    ->Arg(static_cast<int>(PriorMode::kLearned))
    ->Arg(static_cast<int>(PriorMode::kAdaptive))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The staged search for many trials (issue 14; docs/SCALING.md has the exact search beside it,
// from bench/scaling.sh: 6 minutes at n = 10,000 would make `make bench` too long).
void BM_BandwidthFitStaged(benchmark::State& state) {
  const SmoothedBeta data = grasp_like_model(state.range(0), state.range(1), 12, 3);
  BandwidthOptions options;
  options.method = SearchMethod::kStaged;
  BandwidthSummary summary;
  for (auto _ : state) {
    SmoothedBeta model = data;
    summary = learn_precision(model, options);
  }
  state.counters["evaluations"] = summary.evaluations;
  state.counters["active"] = static_cast<double>(summary.active.size());
  state.counters["loss"] = summary.loss;
  state.counters["loss_rows"] = static_cast<double>(summary.loss_rows);
}
BENCHMARK(BM_BandwidthFitStaged)
    ->Args({10000, 151})
    ->Args({100000, 151})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace smoothbeta::bench
