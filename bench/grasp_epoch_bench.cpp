// One epoch of the grasp-active experiment (experiments/grasp_active.cpp, EI criterion) on the
// martini glass, split into its phases: 21 rendered 640 x 480 views, stride 2 (76,800 candidate
// pixels per view, 151 descriptor-bank features each), one selection, one simulated grasp and one
// model update per view and epoch, the precisions relearned by leave-one-out every 2nd epoch.
//
// The state is the one a real `smoothbeta experiment grasp-active --object martini_glass`
// (seed 1, EI) reaches at the start of its epoch 10: the set-up replays the run's epochs 1-9 on
// the experiment's ActiveLearner, with its options (grasp_active_learner_options) and seed
// streams (5 bootstrap + 189 trials, the precisions of epoch 8's relearning, each view's cache
// last synced at that view's turn in epoch 9). The one difference: the learner here relearns at
// the start of the next ask (LearnerOptions::relearn_in_tell false), not at the end of the tell
// that makes it due, so that epoch 10 can be timed without the relearning that follows it; the
// search is the same, on the same trials, before the same selection. Each benchmark restores
// that state before each iteration (not timed: a copy of the learner over a copy of its store),
// so every iteration does the same work:
//
//   Features  the descriptor bank on the 21 views (prepare_views); once per run, not per epoch
//   Select    21 asks (sync, EI selection, reservation) with every cache already current
//   Trial     21 simulated grasps (SimOracle::try_grasp) at the pixels epoch 10 picks
//   Update    21 tells, then every view's cache synced (21 x 21 incremental trial additions,
//             what one epoch without a precision change costs in the run's syncs)
//   Rebuild   21 caches rebuilt after a precision change (what the epoch after relearning does);
//             RebuildPosterior: of it, the kernel sums alone (model.posterior on the 21 pools)
//   Relearn   the learner's search at 194 trials (GraspActiveOptions::max_evaluations)
//   Whole     epoch 10 end to end (ask, trial, tell for each view), without relearning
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
#include "sim_views.hpp"
#include "smoothbeta/acquisition.hpp"
#include "smoothbeta/active.hpp"
#include "smoothbeta/learner.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::bench {
namespace {

using experiments::PreparedView;

const experiments::GraspActiveOptions kGrasp;  // the experiment's defaults
const experiments::ExperimentOptions kRun;     // seed 1, as the command line's default
constexpr int kEpochsBefore = 9;               // the benchmarks start at epoch 10
using experiments::kOutcomeStream;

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

std::uint64_t run_seed() { return stream_seed(kRun.seed, 1); }

// The run's learner over its own store; copies are independent (a copied store under a copied
// learner), so a benchmark can restore a state.
struct RunState {
  std::shared_ptr<MemoryTrialStore> store;
  std::unique_ptr<ActiveLearner> learner;

  RunState(SmoothedBeta model, const Criterion& criterion, const LearnerOptions& options)
      : store(std::make_shared<MemoryTrialStore>(model.dims())),
        learner(std::make_unique<ActiveLearner>(std::move(model), criterion, options, store)) {}
  RunState(const RunState& o)
      : store(std::make_shared<MemoryTrialStore>(*o.store)),
        learner(std::make_unique<ActiveLearner>(*o.learner, store)) {}
  RunState& operator=(const RunState& o) {
    RunState copy(o);
    store = std::move(copy.store);
    learner = std::move(copy.learner);
    return *this;
  }
};

class Fixture {
 public:
  Fixture() : oracle_(render_options()), criterion_(parse_criterion("ei")) {
    const auto start = std::chrono::steady_clock::now();
    const auto say = [](const std::string& line) {
      std::cerr << "grasp-epoch bench: " << line << std::endl;
    };
    set_ = experiments::render_view_set("martini_glass", dir_.path.string(), render_options(), say);
    views_ = experiments::prepare_views(set_, kGrasp.stride, scaler_);
    // The run up to the start of epoch kEpochsBefore + 1 (grasp_active.cpp, criterion "ei").
    const std::vector<std::string> names = experiments::bank_feature_names();
    SmoothedBeta model(default_precision(static_cast<Index>(names.size())));
    model.set_feature_names(names);
    for (const experiments::BootstrapTrial& b : experiments::bootstrap_trials(views_))
      model.add(views_[b.view].pool.row(b.candidate).transpose(), b.outcome, 1.0 - b.outcome);
    LearnerOptions options = experiments::grasp_active_learner_options(kGrasp, views_.size(), run_seed());
    options.relearn_in_tell = false;  // see the top of the file
    lagging_ = std::make_unique<RunState>(std::move(model), criterion_, options);
    for (int epoch = 1; epoch <= kEpochsBefore; ++epoch) run_epoch(*lagging_, nullptr);
    // The same state with every cache current; the trials epoch 10 makes; new precisions.
    current_ = std::make_unique<RunState>(*lagging_);
    for (const PreparedView& view : views_) current_->learner->pool_cache(view.pool);
    RunState scratch = *lagging_;
    run_epoch(scratch, &next_);
    relearned_ = std::make_unique<SmoothedBeta>(lagging_->learner->model());
    relearned_->set_precision(RunState(*current_).learner->relearn().precision);
    const SmoothedBeta& at = lagging_->learner->model();
    std::string active;
    for (const Index a : active_features(at.precision())) active += " " + names[a];
    say(std::to_string(views_.size()) + " views of " + std::to_string(views_[0].pool.rows()) +
        " candidates, " + std::to_string(at.size()) + " trials, " +
        std::to_string(active_features(at.precision()).size()) + " active features (" +
        active.substr(1) + "), " +
        std::to_string(active_features(relearned_->precision()).size()) +
        " after relearning; set-up " +
        std::to_string(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) +
        " s");
  }

  // One epoch of grasp-active's loop: for every view, ask (EI), try the pixel, tell the
  // outcome. The trials are appended to `out` if given.
  void run_epoch(RunState& s, std::vector<Trial>* out) {
    for (std::size_t v = 0; v < views_.size(); ++v) {
      const std::uint64_t t = static_cast<std::uint64_t>(s.learner->model().size());
      const Choice choice = s.learner->ask(views_[v].pool)[0];
      const bool success = try_grasp(v, choice.index, t);
      s.learner->tell(choice.trial, success, !success);
      if (out) out->push_back({v, choice.index, success});
    }
  }

  // The trial of the run's t-th grasp at candidate k of view v.
  bool try_grasp(std::size_t v, Index k, std::uint64_t t) {
    const PreparedView& view = views_[v];
    const experiments::Pixel p = experiments::pixel_of(view, k);
    return oracle_.try_grasp(*view.record, view.data, p.row, p.col,
                             stream_seed(stream_seed(run_seed(), kOutcomeStream), t));
  }

  const experiments::ViewSet& set() const { return set_; }
  const std::vector<PreparedView>& views() const { return views_; }
  const RunState& lagging() const { return *lagging_; }  // as the run leaves epoch 9
  const RunState& current() const { return *current_; }  // the same, every cache synced
  const std::vector<Trial>& next() const { return next_; }  // the trials of epoch 10
  const SmoothedBeta& relearned() const { return *relearned_; }

  void add_counters(benchmark::State& state) const {
    const SmoothedBeta& model = current_->learner->model();
    state.counters["views"] = static_cast<double>(views_.size());
    state.counters["trials"] = static_cast<double>(model.size());
    state.counters["active"] = static_cast<double>(active_features(model.precision()).size());
  }

 private:
  static experiments::RenderViewsOptions render_options() {
    experiments::RenderViewsOptions o;  // 21 views (3 hidden), 640 x 480, as the command line
    o.truth.cache_dir = experiments::default_cache_dir();
    return o;
  }

  TempDir dir_;  // first: removed last, and also if the construction throws
  experiments::SimOracle oracle_;
  Criterion criterion_;
  experiments::ViewSet set_;  // views_ point into it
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
    std::vector<PreparedView> views = experiments::prepare_views(f.set(), kGrasp.stride, scaler);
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
  RunState s = f.current();
  for (auto _ : state) {
    state.PauseTiming();
    s = f.current();
    state.ResumeTiming();
    for (const PreparedView& view : f.views()) {
      std::vector<Choice> choice = s.learner->ask(view.pool);  // current: the sync is a no-op
      benchmark::DoNotOptimize(choice.data());
    }
  }
  f.add_counters(state);
}
BENCHMARK(BM_GraspEpochSelect)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GraspEpochTrial(benchmark::State& state) {
  Fixture& f = fixture();
  const std::uint64_t t0 = static_cast<std::uint64_t>(f.current().learner->model().size());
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
      s.learner->tell(f.views()[trial.view].pool.row(trial.candidate).transpose(), ok, !ok);
    }
    for (const PreparedView& view : f.views())
      benchmark::DoNotOptimize(s.learner->pool_cache(view.pool).alpha().data());
  }
  f.add_counters(state);
}
BENCHMARK(BM_GraspEpochUpdate)->Unit(benchmark::kMillisecond)->UseRealTime();

// The caches of the current state, copied out of its learner.
std::vector<PoolCache> current_caches(Fixture& f) {
  RunState s = f.current();
  std::vector<PoolCache> caches;
  for (const PreparedView& view : f.views()) caches.push_back(s.learner->pool_cache(view.pool));
  return caches;
}

void BM_GraspEpochRebuild(benchmark::State& state) {
  Fixture& f = fixture();
  const std::vector<PoolCache> current = current_caches(f);
  std::vector<PoolCache> caches = current;
  for (auto _ : state) {
    state.PauseTiming();
    caches = current;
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
  RunState s = f.current();
  BandwidthSummary summary;
  for (auto _ : state) {
    state.PauseTiming();
    s = f.current();
    state.ResumeTiming();
    summary = s.learner->relearn();
    benchmark::DoNotOptimize(summary.precision.data());
  }
  f.add_counters(state);
  state.counters["evaluations"] = summary.evaluations;
  state.counters["active_after"] = static_cast<double>(summary.active.size());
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
    f.run_epoch(s, nullptr);  // epoch 10 (10 % 2 == 0: the relearning is due after it)
    f.run_epoch(s, nullptr);  // epoch 11: its first ask relearns, and each view's rebuilds
    benchmark::DoNotOptimize(s.learner->model().precision().data());
  }
  f.add_counters(state);
  state.counters["epochs"] = 2;
}
BENCHMARK(BM_GraspEpochCycle)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace smoothbeta::bench
