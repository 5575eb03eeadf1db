// The pool cache (active.hpp) on every pixel of a 640 x 480 image (m = 307,200 pool points,
// d = 151 features of which 12 are active): adding one trial to the cached posterior, against
// recomputing the pool's posterior from all n = 550 trials, and one greedy batch choice.
#include <benchmark/benchmark.h>

#include <vector>

#include "bench_data.hpp"
#include "smoothbeta/active.hpp"

namespace smoothbeta::bench {
namespace {

constexpr Index kPixels = 307200, kTrials = 550, kDims = 151, kActive = 12;

SmoothedBeta bench_model() {
  SmoothedBeta model = grasp_like_model(kTrials, kDims, kActive, 1);
  VectorXd w = VectorXd::Zero(kDims);
  for (Index k = 0; k < kActive; ++k) w(k * (kDims / kActive)) = 20.0;  // spread over the bank
  model.set_precision(w);
  return model;
}

// cold = 1: before each trial, 256 MB of other memory is written (not timed), so that the cache's
// 34 MB (projected pool, alpha, beta) come from main memory, as when a robot's trial separates
// two updates; cold = 0: back-to-back updates, the working set largely in the L3 cache.
void BM_PoolCacheAddTrial(benchmark::State& state) {
  SmoothedBeta model = bench_model();
  const RowMatrix pool = uniform_matrix(kPixels, kDims, 2);
  PoolCache cache(model, pool);
  const RowMatrix extra = uniform_matrix(1, kDims, 3);
  std::vector<double> other(state.range(0) ? (std::size_t{256} << 20) / sizeof(double) : 0);
  for (auto _ : state) {
    if (!other.empty()) {
      state.PauseTiming();
      for (double& v : other) v += 1.0;
      benchmark::ClobberMemory();
      state.ResumeTiming();
    }
    model.add(extra.row(0).transpose(), 1.0, 0.0);
    cache.sync(model);
    benchmark::DoNotOptimize(cache.alpha().data());
  }
  state.counters["pool"] = static_cast<double>(kPixels);
}
BENCHMARK(BM_PoolCacheAddTrial)->ArgName("cold")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PoolCacheRebuild(benchmark::State& state) {
  SmoothedBeta model = bench_model();
  const RowMatrix pool = uniform_matrix(kPixels, kDims, 2);
  for (auto _ : state) {
    PoolCache cache(model, pool);
    benchmark::DoNotOptimize(cache.alpha().data());
  }
  state.counters["pool"] = static_cast<double>(kPixels);
}
BENCHMARK(BM_PoolCacheRebuild)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SelectGreedyBatch(benchmark::State& state) {
  const SmoothedBeta model = bench_model();
  const RowMatrix pool = uniform_matrix(kPixels, kDims, 2);
  const PoolCache cache(model, pool);
  SelectOptions options;
  options.count = state.range(0);
  for (auto _ : state) {
    Selection s = select(cache, Criterion::expected_improvement(), options);
    benchmark::DoNotOptimize(s.indices.data());
  }
}
BENCHMARK(BM_SelectGreedyBatch)->ArgName("k")->Arg(1)->Arg(10)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace smoothbeta::bench
