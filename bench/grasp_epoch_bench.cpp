// One epoch of the grasp-active experiment (experiments/grasp_active.cpp, EI criterion) on the
// martini glass, split into its phases: 21 rendered 640 x 480 views, stride 2 (76,800 candidate
// pixels per view, 151 descriptor-bank features each), one selection, one simulated grasp and one
// model update per view and epoch, the precisions relearned by leave-one-out every 2nd epoch.
//
// The state is the one a real `smoothbeta experiment grasp-active --object martini_glass`
// (seed 1, EI) reaches at the start of its epoch 10: the set-up replays the run's epochs 1-9 with
// the same seed streams (5 bootstrap + 189 trials, the precisions of epoch 8's relearning, each
// view's cache last synced at that view's turn in epoch 9). Each benchmark restores that state
// before each iteration (not timed), so every iteration does the same work:
//
//   Features  the descriptor bank on the 21 views (prepare_views); once per run, not per epoch
//   Select    21 x (sync + EI selection) with every cache already current
//   Trial     21 simulated grasps (SimOracle::try_grasp) at the pixels epoch 10 picks
//   Update    21 model.add, then every view's cache synced (21 x 21 incremental trial additions,
//             what one epoch without a precision change costs in the run's syncs)
//   Rebuild   21 caches rebuilt after a precision change (what the epoch after relearning does);
//             RebuildPosterior: of it, the kernel sums alone (model.posterior on the 21 pools)
//   Relearn   learn_precision at 194 trials, max_evaluations = 150 (GraspActiveOptions)
//   Whole     epoch 10 end to end (sync, select, trial, add for each view), without relearning
//   Cycle     epochs 10 and 11 as the run does them: epoch 10, relearning, epoch 11 (rebuilds)
//
// The views are rendered once into a temporary folder (removed at exit) with the ground truth
// from the same cache as the command line's (~/.cache/smoothbeta), featurised once, and shared
// by all the benchmarks (about 2 GB); the set-up takes about half a minute (plus 40 s the first
// time the glass's ground truth is computed) and runs only when one of these benchmarks does.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "grasp_active.hpp"
#include "grasp_common.hpp"
#include "oracle.hpp"
#include "seed_mix.hpp"
#include "smoothbeta/acquisition.hpp"
#include "smoothbeta/active.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/sim/view_set.hpp"

namespace smoothbeta::bench {
namespace {

using experiments::PreparedView;

constexpr int kStride = 2;          // GraspActiveOptions::stride
constexpr int kRelearnEvery = 2;    // GraspActiveOptions::relearn_every
constexpr int kMaxEvaluations = 150;  // GraspActiveOptions::max_evaluations
constexpr int kEpochsBefore = 9;    // the benchmarks start at epoch 10
constexpr std::uint64_t kSeed = 1;  // ExperimentOptions::seed
using experiments::kOutcomeStream;
using experiments::kSelectStream;

// A folder removed when this goes, also when the fixture's construction fails later on.
struct TempDir {
  std::filesystem::path path;
  TempDir()
      : path(std::filesystem::temp_directory_path() /
             ("smoothbeta_grasp_epoch_bench_" + std::to_string(::getpid()))) {}
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

struct Trial {
  std::size_t view;
  Index candidate;
  bool success;
  bool operator==(const Trial& o) const {
    return view == o.view && candidate == o.candidate && success == o.success;
  }
};

// What the experiment's loop carries from one epoch to the next.
struct RunState {
  SmoothedBeta model;
  std::vector<PoolCache> caches;  // built at a view's first visit, as grasp_active.cpp does
};

std::uint64_t run_seed() { return internal::stream_seed(kSeed, 1); }

void relearn(SmoothedBeta& model) {
  BandwidthOptions b;
  b.max_evaluations = kMaxEvaluations;
  learn_precision(model, b);
}

class Fixture {
 public:
  Fixture() : oracle_(render_options()), criterion_(parse_criterion("ei")) {
    const auto start = std::chrono::steady_clock::now();
    const auto say = [](const std::string& line) {
      std::cerr << "grasp-epoch bench: " << line << std::endl;
    };
    set_ = sim::render_view_set("martini_glass", dir_.path.string(), render_options(), say);
    views_ = experiments::prepare_views(set_, kStride, scaler_);
    // The run up to the start of epoch kEpochsBefore + 1 (grasp_active.cpp, criterion "ei").
    const std::vector<std::string> names = experiments::bank_feature_names();
    const Index dims = static_cast<Index>(names.size());
    lagging_ = std::make_unique<RunState>(
        RunState{SmoothedBeta(VectorXd::Constant(dims, 3.0 / static_cast<double>(dims))), {}});
    SmoothedBeta& model = lagging_->model;
    model.set_feature_names(names);
    for (const experiments::BootstrapTrial& b : experiments::bootstrap_trials(views_))
      model.add(views_[b.view].pool.row(b.candidate).transpose(), b.outcome, 1.0 - b.outcome);
    for (int epoch = 1; epoch <= kEpochsBefore; ++epoch) {
      run_epoch(*lagging_, nullptr);
      if (epoch % kRelearnEvery == 0) relearn(model);
    }
    // The same model with every cache current; the trials epoch 10 makes; new precisions.
    current_ = std::make_unique<RunState>(*lagging_);
    for (PoolCache& c : current_->caches) c.sync(current_->model);
    RunState scratch = *lagging_;
    run_epoch(scratch, &next_);
    relearned_ = std::make_unique<SmoothedBeta>(model);
    relearn(*relearned_);
    std::string active;
    for (const Index a : active_features(model.precision())) active += " " + names[a];
    say(std::to_string(views_.size()) + " views of " + std::to_string(views_[0].pool.rows()) +
        " candidates, " + std::to_string(model.size()) + " trials, " +
        std::to_string(active_features(model.precision()).size()) + " active features (" +
        active.substr(1) + "), " +
        std::to_string(active_features(relearned_->precision()).size()) +
        " after relearning; set-up " +
        std::to_string(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) +
        " s");
  }

  // One epoch of grasp-active's loop: for every view, sync its cache, select by EI, try the
  // pixel, add the outcome. The trials are appended to `out` if given.
  void run_epoch(RunState& s, std::vector<Trial>* out) {
    for (std::size_t v = 0; v < views_.size(); ++v) {
      const PreparedView& view = views_[v];
      const std::uint64_t t = static_cast<std::uint64_t>(s.model.size());
      if (s.caches.size() == v) s.caches.emplace_back(s.model, view.pool);
      PoolCache& cache = s.caches[v];
      cache.sync(s.model);
      SelectOptions o;
      o.seed = internal::stream_seed(internal::stream_seed(run_seed(), kSelectStream), t);
      const Index k = select(cache, criterion_, o).indices[0];
      const bool success = try_grasp(v, k, t);
      s.model.add(view.pool.row(k).transpose(), success, !success);
      if (out) out->push_back({v, k, success});
    }
  }

  // The trial of the run's t-th grasp at candidate k of view v.
  bool try_grasp(std::size_t v, Index k, std::uint64_t t) {
    const PreparedView& view = views_[v];
    const experiments::Pixel p = experiments::pixel_of(view, k);
    return oracle_.try_grasp(*view.record, view.data, p.row, p.col,
                             internal::stream_seed(internal::stream_seed(run_seed(), kOutcomeStream), t));
  }

  const vision::ViewSet& set() const { return set_; }
  const std::vector<PreparedView>& views() const { return views_; }
  const Criterion& criterion() const { return criterion_; }
  const RunState& lagging() const { return *lagging_; }  // as the run leaves epoch 9
  RunState& current() { return *current_; }             // the same, every cache synced
  const std::vector<Trial>& next() const { return next_; }  // the trials of epoch 10
  const SmoothedBeta& relearned() const { return *relearned_; }

  void add_counters(benchmark::State& state) const {
    state.counters["views"] = static_cast<double>(views_.size());
    state.counters["trials"] = static_cast<double>(current_->model.size());
    state.counters["active"] =
        static_cast<double>(active_features(current_->model.precision()).size());
  }

 private:
  static sim::RenderViewsOptions render_options() {
    sim::RenderViewsOptions o;  // 21 views (3 hidden), 640 x 480, as the command line
    o.truth.cache_dir = sim::default_cache_dir();
    return o;
  }

  TempDir dir_;  // first: removed last, and also if the construction throws
  experiments::SimOracle oracle_;
  Criterion criterion_;
  vision::ViewSet set_;  // views_ point into it
  vision::FeatureScaler scaler_;
  std::vector<PreparedView> views_;
  std::unique_ptr<RunState> lagging_, current_;
  std::vector<Trial> next_;
  std::unique_ptr<SmoothedBeta> relearned_;
};

// Built at the first use, destroyed (and its folder removed) at exit.
Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_GraspEpochFeatures(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    vision::FeatureScaler scaler;  // fitted on the first view, as a run does
    std::vector<PreparedView> views = experiments::prepare_views(f.set(), kStride, scaler);
    benchmark::DoNotOptimize(views.data());
    state.PauseTiming();
    views = {};  // 1.9 GB freed outside the timing
    state.ResumeTiming();
  }
  f.add_counters(state);
}
BENCHMARK(BM_GraspEpochFeatures)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GraspEpochSelect(benchmark::State& state) {
  Fixture& f = fixture();
  RunState& s = f.current();
  const std::uint64_t t0 = static_cast<std::uint64_t>(s.model.size());
  for (auto _ : state) {
    for (std::size_t v = 0; v < s.caches.size(); ++v) {
      s.caches[v].sync(s.model);  // current: nothing to do
      SelectOptions o;
      o.seed = internal::stream_seed(internal::stream_seed(run_seed(), kSelectStream), t0 + v);
      Selection sel = select(s.caches[v], f.criterion(), o);
      benchmark::DoNotOptimize(sel.indices.data());
    }
  }
  f.add_counters(state);
}
BENCHMARK(BM_GraspEpochSelect)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GraspEpochTrial(benchmark::State& state) {
  Fixture& f = fixture();
  const std::uint64_t t0 = static_cast<std::uint64_t>(f.current().model.size());
  int successes = 0;
  for (auto _ : state) {
    successes = 0;
    for (std::size_t i = 0; i < f.next().size(); ++i) {
      const Trial& trial = f.next()[i];
      successes += f.try_grasp(trial.view, trial.candidate, t0 + i);
    }
    benchmark::DoNotOptimize(successes);
  }
  f.add_counters(state);
  state.counters["successes"] = successes;
}
BENCHMARK(BM_GraspEpochTrial)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GraspEpochUpdate(benchmark::State& state) {
  Fixture& f = fixture();
  RunState s = f.current();
  for (auto _ : state) {
    state.PauseTiming();
    s = f.current();
    state.ResumeTiming();
    for (const Trial& trial : f.next()) {
      const bool ok = trial.success;
      s.model.add(f.views()[trial.view].pool.row(trial.candidate).transpose(), ok, !ok);
    }
    for (PoolCache& c : s.caches) c.sync(s.model);
    benchmark::DoNotOptimize(s.caches.back().alpha().data());
  }
  f.add_counters(state);
}
BENCHMARK(BM_GraspEpochUpdate)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GraspEpochRebuild(benchmark::State& state) {
  Fixture& f = fixture();
  std::vector<PoolCache> caches = f.current().caches;
  for (auto _ : state) {
    state.PauseTiming();
    caches = f.current().caches;
    state.ResumeTiming();
    for (PoolCache& c : caches) c.sync(f.relearned());  // new precisions: a rebuild
    benchmark::DoNotOptimize(caches.back().alpha().data());
  }
  f.add_counters(state);
  state.counters["active_after"] =
      static_cast<double>(active_features(f.relearned().precision()).size());
}
BENCHMARK(BM_GraspEpochRebuild)->Unit(benchmark::kMillisecond)->UseRealTime();

// The part of the rebuild that is the kernel sums: the 21 pools' posteriors at the new
// precisions from all trials (model.posterior, as PoolCache::rebuild calls it).
void BM_GraspEpochRebuildPosterior(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    for (const PreparedView& view : f.views()) {
      BetaPosterior post = f.relearned().posterior(view.pool);
      benchmark::DoNotOptimize(post.alpha.data());
    }
  }
  f.add_counters(state);
  state.counters["active_after"] =
      static_cast<double>(active_features(f.relearned().precision()).size());
}
BENCHMARK(BM_GraspEpochRebuildPosterior)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GraspEpochRelearn(benchmark::State& state) {
  Fixture& f = fixture();
  SmoothedBeta model = f.current().model;
  BandwidthOptions b;
  b.max_evaluations = kMaxEvaluations;
  int evaluations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    model = f.current().model;
    state.ResumeTiming();
    const BandwidthSummary summary = learn_precision(model, b);
    evaluations = summary.evaluations;
    benchmark::DoNotOptimize(model.precision().data());
  }
  f.add_counters(state);
  state.counters["evaluations"] = evaluations;
  state.counters["active_after"] = static_cast<double>(active_features(model.precision()).size());
}
BENCHMARK(BM_GraspEpochRelearn)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GraspEpochWhole(benchmark::State& state) {
  Fixture& f = fixture();
  RunState s = f.lagging();
  std::vector<Trial> trials;
  trials.reserve(f.views().size());
  for (auto _ : state) {
    state.PauseTiming();
    s = f.lagging();
    trials.clear();
    state.ResumeTiming();
    f.run_epoch(s, &trials);
    benchmark::DoNotOptimize(trials.data());
  }
  if (trials != f.next()) state.SkipWithError("the epoch chose other trials than in the set-up");
  f.add_counters(state);
}
BENCHMARK(BM_GraspEpochWhole)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GraspEpochCycle(benchmark::State& state) {
  Fixture& f = fixture();
  RunState s = f.lagging();
  for (auto _ : state) {
    state.PauseTiming();
    s = f.lagging();
    state.ResumeTiming();
    f.run_epoch(s, nullptr);  // epoch 10, then its relearning (10 % 2 == 0)
    relearn(s.model);
    f.run_epoch(s, nullptr);  // epoch 11: each view's sync rebuilds its cache
    benchmark::DoNotOptimize(s.model.precision().data());
  }
  f.add_counters(state);
  state.counters["epochs"] = 2;
}
BENCHMARK(BM_GraspEpochCycle)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace smoothbeta::bench
