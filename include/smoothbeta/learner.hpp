// The active-learning loop as one object (paper Sec. 4 and 6): ask where to try next, tell what
// happened, relearn the precisions on a schedule, and never lose a trial.
//
//   ActiveLearner learner(SmoothedBeta(default_precision(d)), Criterion::expected_improvement());
//   for (;;) {
//     const std::vector<Choice> next = learner.ask(pool);        // Eq. 11 over the pool
//     const bool ok = robot.grasp(pixel_of(next[0].index));
//     learner.tell(next[0].trial, ok ? 1.0 : 0.0, ok ? 0.0 : 1.0);  // durable on return
//   }
//
// Every trial goes to the learner's TrialStore (store.hpp) before tell() returns; a learner
// built on a store that already holds trials rebuilds its model from them (a resumed run).
// Every random choice comes from the seed streams of seeds.hpp, so a run is reproduced exactly
// from the same seed, outcomes and pools:
//   the ask made when the model holds n trials selects with seed
//     stream_seed(stream_seed(options.seed, kLearnerSelectStream), n)     (SelectOptions::seed)
//   a relearning search with seed stream_seed(stream_seed(options.seed, kLearnerSearchStream), n)
//     when options.bandwidth.restarts > 0.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "smoothbeta/acquisition.hpp"
#include "smoothbeta/active.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/store.hpp"

namespace smoothbeta {

inline constexpr std::uint64_t kLearnerSelectStream = 1;
inline constexpr std::uint64_t kLearnerSearchStream = 5;

// The store settings the learner keeps its state in (TrialStore::setting): the precisions
// (d numbers separated by spaces, 17 significant digits, so they read back exactly), the
// number of trials the model held when they were set, and the loss of the last search.
inline constexpr const char* kLearnerPrecisionKey = "learner.precision";
inline constexpr const char* kLearnerSearchedAtKey = "learner.searched_at";
inline constexpr const char* kLearnerLossKey = "learner.loss";
// Written by a relearning that learns the prior (bandwidth.prior learned or adaptive), so that
// a learner reopened on the store, or another process's on the same store, predicts with the
// prior the search chose, not with its model's own: "alpha0 beta0 count_weight", then for an
// adaptive prior "adaptive r lambda F", its F features, their F centres and F scales and the
// regression's F + 1 coefficients (intercept first), and where the regression is trusted
// (PriorMean::reference): "trust reach R", the 2 base rates and R x F reference values (row by
// row), or nothing for a regression trusted everywhere; numbers as the precisions'. Without the
// setting (the paper's fixed prior) the model keeps the prior it was built with.
inline constexpr const char* kLearnerPriorKey = "learner.prior";

struct LearnerOptions {
  // Learn the precisions again (Eq. 10) once this many trials have been told since the last
  // search (or since the learner was built); 0 never relearns.
  Index relearn_every = 0;
  // Where a due relearning happens: at the end of the tell that makes it due (true), or at the
  // start of the next ask (false: a tell then only writes the trial, as a session's does).
  bool relearn_in_tell = true;
  // The precision search's options; its seed is replaced by the learner's stream (above).
  BandwidthOptions bandwidth;
  // How an ask of several candidates is chosen (SelectOptions::batch).
  BatchMode batch = BatchMode::kGreedy;
  // How long a candidate handed out by ask() stays reserved, seconds (> 0).
  double lease_seconds = 3600.0;
  // Pool caches kept (one per distinct pool asked about; the least recently used goes first).
  std::size_t max_cached_pools = 64;
  std::uint64_t seed = 0;

  void validate() const;  // std::invalid_argument naming the bad option
};

// One candidate handed out by ask().
struct Choice {
  TrialId trial = 0;  // the reservation's id, to pass to tell()
  Index index = 0;    // the pool row
  double score = 0.0;  // the criterion's value when it was chosen
};

// How an ask records the candidates it chooses, for pools whose rows are not the candidates
// themselves: an image pool (vision/image_pool.hpp) fills only the columns of the features with
// non-zero precision, and its candidates are pixels.
struct AskHooks {
  // The reservation's `where` for pool row i (JSON text); empty: {"pool_row":i}.
  std::function<std::string(Index)> where;
  // The features reserved (and so told) for pool row i, all of the model's; empty: the row.
  // When given, a pending reservation is matched to the pool's rows on the columns of non-zero
  // precision only (the only ones the pool is sure to hold).
  std::function<VectorXd(Index)> features;
  // The time (seconds since the Unix epoch) against which the pending reservations' leases are
  // judged; empty: store_clock_now() when the ask runs. Several ranks that compute one ask
  // (Session::ask under a process group) judge them at the same instant.
  std::optional<double> now;
};

struct TellResult {
  TrialId trial = 0;
  RecordStatus status = RecordStatus::kRecorded;
  // Set when this tell relearned the precisions.
  std::optional<BandwidthSummary> search;
};

class ActiveLearner {
 public:
  // `model` gives the features (its dimension and names), the prior and the starting
  // precisions. `store` (null: a MemoryTrialStore) keeps the trials:
  //  - if it is empty, the model's own trials (if any) are written to it first, in order, as
  //    the log's first trials; the relearning schedule counts from after them;
  //  - if it holds trials, the model must hold none: the model is rebuilt from the store's log,
  //    with the precisions and schedule state the learner saved there (store settings
  //    "learner.precision", "learner.searched_at"), so a resumed run goes on as if uninterrupted.
  // std::invalid_argument if the store's dims differ from the model's, or both hold trials.
  ActiveLearner(SmoothedBeta model, Criterion criterion, LearnerOptions options = {},
                std::shared_ptr<TrialStore> store = nullptr);
  // A copy of `other` (model, schedule, pool caches) over `store`, which must hold what
  // other's store holds (for example a MemoryTrialStore copied from it): to restore a run's
  // state, as a benchmark does. The pools other has cached must still be alive.
  ActiveLearner(const ActiveLearner& other, std::shared_ptr<TrialStore> store);
  ActiveLearner(const ActiveLearner&) = delete;
  ActiveLearner& operator=(const ActiveLearner&) = delete;
  ActiveLearner(ActiveLearner&&) noexcept;
  ActiveLearner& operator=(ActiveLearner&&) noexcept;
  ~ActiveLearner();

  // Chooses `count` candidates of `pool` (rows: the model's features, finite in every feature
  // the model uses) by the criterion (Eq. 11; batches as options.batch), reserves them in the
  // store and returns them in the order chosen. Before choosing: trials told to the store by
  // others are taken into the model, a due relearning (relearn_in_tell false) is done, and
  // candidates whose features equal those of a pending reservation are left out.
  // The learner keeps a PoolCache for the pool, found again by the pool's address and shape:
  // `pool` must stay alive and unchanged between the asks that pass it (call forget_pool()
  // before changing or freeing it). std::invalid_argument if count exceeds the candidates left.
  // `hooks` say what the reservations record (AskHooks); they are called for the chosen rows.
  std::vector<Choice> ask(const RowMatrix& pool, Index count = 1, const AskHooks& hooks = {});

  // The outcome of a trial handed out by ask() (also after its lease ran out): durable in the
  // store when this returns; the same outcome again is a no-op; another, or an unknown id, is
  // std::invalid_argument and changes nothing.
  TellResult tell(TrialId trial, double successes, double failures);
  // A trial made without asking (x: the model's features, finite).
  TellResult tell(const Eigen::Ref<const VectorXd>& x, double successes, double failures,
                  const std::string& where = {});

  // Whether the schedule calls for a search now, and the search itself (stored in the store and
  // set on the model; the schedule counts again from here). relearn() needs >= 2 trials.
  bool relearn_due() const;
  BandwidthSummary relearn();
  // Takes into the model the trials told to the store by others since the last look.
  void sync();
  void forget_pool(const RowMatrix& pool);
  // The learner's cache of `pool` (built at the first use, as by an ask), brought up to date
  // with the store and the model: its posterior is what the next ask of this pool scores.
  const PoolCache& pool_cache(const RowMatrix& pool);

  const SmoothedBeta& model() const noexcept { return model_; }
  const Criterion& criterion() const noexcept { return criterion_; }
  const LearnerOptions& options() const noexcept { return options_; }
  TrialStore& store() const noexcept { return *store_; }
  // The last search's summary (none before the first).
  const std::optional<BandwidthSummary>& last_search() const noexcept { return last_search_; }
  // Trials in the model when the precisions were last learned (or when the learner was built).
  Index searched_at() const noexcept { return searched_at_; }

 private:
  struct CachedPool;
  PoolCache& cache_for(const RowMatrix& pool);
  void after_tell(TellResult& result);
  void sync_prior();  // the store's kLearnerPriorKey onto the model, if it changed

  SmoothedBeta model_;
  Criterion criterion_;
  LearnerOptions options_;
  std::shared_ptr<TrialStore> store_;
  std::vector<std::unique_ptr<CachedPool>> caches_;  // most recently used last
  std::optional<BandwidthSummary> last_search_;
  Index searched_at_ = 0;
  std::string prior_text_;  // the kLearnerPriorKey text the model's prior was last set from
};

}  // namespace smoothbeta
