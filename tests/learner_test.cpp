// The active learner against the loop it replaces, written out here with select, model.add and
// learn_precision and the seed streams learner.hpp documents; resuming from a store; pending
// reservations; trials told by another learner on the same store.
#include "smoothbeta/learner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "smoothbeta/seeds.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing::random_matrix;

constexpr std::uint64_t kSeed = 42;
constexpr std::uint64_t kOutcomeSeed = 77;

// The true success probability of a candidate: smooth in features 0 and 1, feature 2 noise.
double truth(const Eigen::Ref<const VectorXd>& x) {
  return 0.5 * (1.0 + std::sin(5.0 * x(0))) * (0.3 + 0.7 * x(1));
}
// The outcome of step `step` at pool row k: the same for every loop that makes that step there.
double outcome(const RowMatrix& pool, Index k, int step) {
  return uniform01(kOutcomeSeed, static_cast<std::uint64_t>(step)) < truth(pool.row(k).transpose())
             ? 1.0
             : 0.0;
}

struct Data {
  std::vector<RowMatrix> pools{random_matrix(150, 3, 1), random_matrix(120, 3, 2)};
  // A model with four bootstrap trials (its trials at construction).
  SmoothedBeta bootstrapped() const {
    SmoothedBeta model(default_precision(3));
    model.set_feature_names({"a", "b", "c"});
    for (Index i = 0; i < 4; ++i)
      model.add(pools[0].row(10 * i).transpose(), i % 2 == 0 ? 1.0 : 0.0, i % 2 == 0 ? 0.0 : 1.0);
    return model;
  }
};

BandwidthOptions search_options() {
  BandwidthOptions b;
  b.max_evaluations = 40;
  b.restarts = 1;  // so that the search's seed stream matters
  return b;
}

LearnerOptions learner_options(Index relearn_every, bool in_tell) {
  LearnerOptions o;
  o.relearn_every = relearn_every;
  o.relearn_in_tell = in_tell;
  o.bandwidth = search_options();
  o.seed = kSeed;
  return o;
}

struct LoopRun {
  std::vector<Index> picks;
  std::vector<double> scores;
  int searches = 0;
};

// The loop by hand: step s asks pool s % 2, tries the pick, adds the outcome; the precisions
// are learned once relearn_every trials have come since the last search, at the end of the
// step (in_tell) or at the start of the next.
LoopRun hand_loop(const Data& data, SmoothedBeta& model, const Criterion& criterion, int steps,
              Index relearn_every, bool in_tell) {
  LoopRun run;
  Index searched_at = model.size();
  const auto search_if_due = [&] {
    if (relearn_every == 0 || model.size() - searched_at < relearn_every) return;
    BandwidthOptions b = search_options();
    b.seed = stream_seed(stream_seed(kSeed, kLearnerSearchStream), model.size());
    learn_precision(model, b);
    searched_at = model.size();
    ++run.searches;
  };
  std::vector<std::unique_ptr<PoolCache>> caches(data.pools.size());
  for (int step = 0; step < steps; ++step) {
    if (!in_tell) search_if_due();
    const std::size_t v = static_cast<std::size_t>(step) % data.pools.size();
    if (!caches[v]) caches[v] = std::make_unique<PoolCache>(model, data.pools[v]);
    caches[v]->sync(model);
    SelectOptions so;
    so.seed = stream_seed(stream_seed(kSeed, kLearnerSelectStream), model.size());
    const Selection s = select(*caches[v], criterion, so);
    const Index k = s.indices[0];
    const double y = outcome(data.pools[v], k, step);
    model.add(data.pools[v].row(k).transpose(), y, 1.0 - y);
    run.picks.push_back(k);
    run.scores.push_back(s.scores[0]);
    if (in_tell) search_if_due();
  }
  return run;
}

// The same through the learner, steps [first, last).
LoopRun learner_loop(const Data& data, ActiveLearner& learner, int first, int last) {
  LoopRun run;
  for (int step = first; step < last; ++step) {
    const RowMatrix& pool = data.pools[static_cast<std::size_t>(step) % data.pools.size()];
    const std::vector<Choice> c = learner.ask(pool);
    EXPECT_EQ(c.size(), 1u);
    const double y = outcome(pool, c[0].index, step);
    const TellResult told = learner.tell(c[0].trial, y, 1.0 - y);
    EXPECT_EQ(told.status, RecordStatus::kRecorded);
    run.searches += told.search.has_value();
    run.picks.push_back(c[0].index);
    run.scores.push_back(c[0].score);
  }
  return run;
}

void expect_same_model(const SmoothedBeta& a, const SmoothedBeta& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a.trials() == b.trials());
  EXPECT_TRUE(a.successes() == b.successes());
  EXPECT_TRUE(a.failures() == b.failures());
  EXPECT_TRUE(a.precision() == b.precision()) << a.precision().transpose() << "\n"
                                              << b.precision().transpose();
}

class LearnerReproducesTheLoop : public ::testing::TestWithParam<bool> {};

TEST_P(LearnerReproducesTheLoop, BitForBit) {
  const bool in_tell = GetParam();
  const Data data;
  const Criterion ei = Criterion::expected_improvement();
  SmoothedBeta by_hand = data.bootstrapped();
  const LoopRun expected = hand_loop(data, by_hand, ei, 37, 8, in_tell);
  ASSERT_GE(expected.searches, 4);

  ActiveLearner learner(data.bootstrapped(), ei, learner_options(8, in_tell));
  EXPECT_EQ(learner.searched_at(), 4);  // the schedule counts from after the bootstrap
  const LoopRun got = learner_loop(data, learner, 0, 37);
  EXPECT_EQ(got.picks, expected.picks);
  EXPECT_EQ(got.scores, expected.scores);  // exactly, not within a tolerance
  if (in_tell) {
    EXPECT_EQ(got.searches, expected.searches);
  }
  expect_same_model(learner.model(), by_hand);
  EXPECT_EQ(learner.model().feature_names(), by_hand.feature_names());
  // The store holds the bootstrap and every trial, in the model's order.
  EXPECT_EQ(learner.store().told_count(), by_hand.size());
  ASSERT_TRUE(learner.last_search().has_value());
  EXPECT_TRUE(learner.last_search()->precision == by_hand.precision());
}

INSTANTIATE_TEST_SUITE_P(InTellAndInAsk, LearnerReproducesTheLoop, ::testing::Values(true, false));

TEST(ActiveLearner, BatchesAreThoseOfSelect) {
  const Data data;
  for (const BatchMode mode : {BatchMode::kGreedy, BatchMode::kTop}) {
    LearnerOptions o = learner_options(0, true);
    o.batch = mode;
    ActiveLearner learner(data.bootstrapped(), Criterion::variance(), o);
    const std::vector<Choice> got = learner.ask(data.pools[1], 4);
    SelectOptions so;
    so.count = 4;
    so.batch = mode;
    so.seed = stream_seed(stream_seed(kSeed, kLearnerSelectStream), 4);
    const Selection expected = select(data.bootstrapped(), data.pools[1], Criterion::variance(), so);
    ASSERT_EQ(got.size(), 4u);
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].index, expected.indices[i]);
      EXPECT_EQ(got[i].score, expected.scores[i]);
    }
    EXPECT_EQ(learner.store().pending(store_clock_now()).size(), 4u);
  }
}

TEST(ActiveLearner, AResumedRunEndsWithTheModelOfAnUninterruptedOne) {
  const Data data;
  const Criterion ei = Criterion::expected_improvement();
  ActiveLearner whole(data.bootstrapped(), ei, learner_options(10, true));
  const LoopRun all = learner_loop(data, whole, 0, 35);

  auto store = std::make_shared<MemoryTrialStore>(3);
  LoopRun first, second;
  {
    ActiveLearner before(data.bootstrapped(), ei, learner_options(10, true), store);
    first = learner_loop(data, before, 0, 20);  // the 20th tell relearned: caches rebuild next
  }
  // A new process: the model without trials, the store with the log and the learner's state.
  SmoothedBeta empty(default_precision(3));
  empty.set_feature_names({"a", "b", "c"});
  ActiveLearner after(empty, ei, learner_options(10, true), store);
  EXPECT_EQ(after.model().size(), 24);
  EXPECT_EQ(after.searched_at(), 24);
  second = learner_loop(data, after, 20, 35);
  expect_same_model(after.model(), whole.model());
  EXPECT_EQ(after.searched_at(), whole.searched_at());
  first.picks.insert(first.picks.end(), second.picks.begin(), second.picks.end());
  EXPECT_EQ(first.picks, all.picks);
}

TEST(ActiveLearner, PendingReservationsAreLeftOutUntilTheirLeaseRunsOut) {
  const Data data;
  auto store = std::make_shared<MemoryTrialStore>(3);
  ActiveLearner a(data.bootstrapped(), Criterion::mean(), learner_options(0, true), store);
  const RowMatrix& pool = data.pools[0];
  const Choice c1 = a.ask(pool)[0];
  const Choice c2 = a.ask(pool)[0];  // the model is unchanged: without the rule, c1 again
  SelectOptions so;
  so.seed = stream_seed(stream_seed(kSeed, kLearnerSelectStream), 4);
  so.count = 2;
  const Selection top2 = select(data.bootstrapped(), pool, Criterion::mean(), so);
  EXPECT_EQ(c1.index, top2.indices[0]);
  so.count = 1;
  so.exclude = {c1.index};
  EXPECT_EQ(c2.index, select(data.bootstrapped(), pool, Criterion::mean(), so).indices[0]);
  EXPECT_NE(c1.index, c2.index);
  EXPECT_NE(c1.trial, c2.trial);

  // Another learner on the same store leaves them out too; once told, c1 is no longer pending.
  SmoothedBeta empty(default_precision(3));
  ActiveLearner b(empty, Criterion::mean(), learner_options(0, true), store);
  const Choice c3 = b.ask(pool)[0];
  EXPECT_NE(c3.index, c1.index);
  EXPECT_NE(c3.index, c2.index);
  EXPECT_THROW(b.ask(pool, pool.rows() - 2), std::invalid_argument);  // 3 of them are pending

  // A lease too short to be seen: the candidate is handed out again, under a new id, and both
  // tells are kept.
  LearnerOptions brief = learner_options(0, true);
  brief.lease_seconds = 1e-12;
  ActiveLearner c(data.bootstrapped(), Criterion::mean(), brief);
  const Choice d1 = c.ask(pool)[0];
  const Choice d2 = c.ask(pool)[0];
  EXPECT_EQ(d1.index, d2.index);
  EXPECT_NE(d1.trial, d2.trial);
  EXPECT_EQ(c.tell(d1.trial, 1.0, 0.0).status, RecordStatus::kRecorded);
  EXPECT_EQ(c.tell(d2.trial, 1.0, 0.0).status, RecordStatus::kRecorded);
  EXPECT_EQ(c.model().size(), 6);
}

TEST(ActiveLearner, TrialsToldByOthersAreSynced) {
  const Data data;
  auto store = std::make_shared<MemoryTrialStore>(3);
  const Criterion ei = Criterion::expected_improvement();
  ActiveLearner a(data.bootstrapped(), ei, learner_options(5, true), store);
  learner_loop(data, a, 0, 3);
  SmoothedBeta empty(default_precision(3));
  ActiveLearner b(empty, ei, learner_options(5, true), store);
  expect_same_model(b.model(), a.model());
  learner_loop(data, a, 3, 9);  // a relearns at its 5th tell
  EXPECT_EQ(b.model().size(), 7);
  b.sync();
  expect_same_model(b.model(), a.model());  // the trials and the precisions a learned
  EXPECT_EQ(b.searched_at(), a.searched_at());

  // An ask syncs first: b chooses what a would, from a's trials told since.
  a.tell(data.pools[1].row(3).transpose(), 1.0, 0.0, "{\"by\":\"hand\"}");
  const Choice got = b.ask(data.pools[0])[0];
  EXPECT_EQ(b.model().size(), a.model().size());
  SelectOptions so;
  so.seed = stream_seed(stream_seed(kSeed, kLearnerSelectStream), a.model().size());
  EXPECT_EQ(got.index, select(a.model(), data.pools[0], ei, so).indices[0]);
  EXPECT_EQ(store->told().back().where, "{\"by\":\"hand\"}");
}

// A learned or adaptive prior (issue 15) lives in the store beside the precisions: a learner
// reopened on it, or another one on the same store, predicts with the prior the search chose,
// to the bit; the same resumed run asks for the same candidates.
class LearnedPriorInTheStore : public ::testing::TestWithParam<PriorMode> {};

TEST_P(LearnedPriorInTheStore, IsTheReopenedLearnersPrior) {
  const Data data;
  const Criterion ei = Criterion::expected_improvement();
  LearnerOptions o = learner_options(10, true);
  o.bandwidth.prior = GetParam();
  ActiveLearner whole(data.bootstrapped(), ei, o);
  const LoopRun all = learner_loop(data, whole, 0, 35);

  auto store = std::make_shared<MemoryTrialStore>(3);
  LoopRun first;
  SmoothedBeta learned(default_precision(3));
  {
    ActiveLearner before(data.bootstrapped(), ei, o, store);
    first = learner_loop(data, before, 0, 20);
    learned = before.model();
  }
  // The search learned a prior other than Be(1, 1), so that reopening has something to keep.
  if (GetParam() == PriorMode::kLearned) {
    EXPECT_NE(learned.alpha0(), 1.0);
    EXPECT_FALSE(learned.adaptive_prior());
  } else {
    ASSERT_TRUE(learned.adaptive_prior());
  }
  SmoothedBeta empty(default_precision(3));
  ActiveLearner after(empty, ei, o, store);
  EXPECT_EQ(after.model().alpha0(), learned.alpha0());
  EXPECT_EQ(after.model().beta0(), learned.beta0());
  EXPECT_EQ(after.model().count_weight(), learned.count_weight());
  ASSERT_EQ(after.model().adaptive_prior() != nullptr, learned.adaptive_prior() != nullptr);
  if (learned.adaptive_prior()) {
    EXPECT_TRUE(*after.model().adaptive_prior() == *learned.adaptive_prior());
  }
  const BetaPosterior a = after.model().posterior(data.pools[1]);
  const BetaPosterior b = learned.posterior(data.pools[1]);
  EXPECT_TRUE(a.alpha == b.alpha && a.beta == b.beta);

  const LoopRun second = learner_loop(data, after, 20, 35);
  first.picks.insert(first.picks.end(), second.picks.begin(), second.picks.end());
  EXPECT_EQ(first.picks, all.picks);
  expect_same_model(after.model(), whole.model());
  EXPECT_EQ(after.model().alpha0(), whole.model().alpha0());
}

INSTANTIATE_TEST_SUITE_P(Modes, LearnedPriorInTheStore,
                         ::testing::Values(PriorMode::kLearned, PriorMode::kAdaptive),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(ActiveLearner, AStoredPriorThatIsNotOneIsRefusedNamingTheSetting) {
  const Data data;
  for (const char* text : {"1 2", "1 2 1 x", "0 1 1", "1 1 1 adaptive 2 0.1 1 7 0 1 0 0",
                           "1 1 1 adaptive 2 0.1 1 0 0 1 0 0 5",
                           "1 1 1 adaptive 2 0.1 1 0 0 1 0 0 trust 0 1 0.5 0.5 1",
                           "1 1 1 adaptive 2 0.1 1 0 0 1 0 0 trust 0.5 0 0.5 0.5",
                           "1 1 1 adaptive 2 0.1 1 0 0 1 0 0 trust 0.5 2 0.5 0.5 1",
                           "1 1 1 adaptive 2 0.1 1 0 0 1 0 0 trust 0.5 1 1.5 0.5 1"}) {
    auto store = std::make_shared<MemoryTrialStore>(3);
    store->set_setting(kLearnerPriorKey, text);
    try {
      ActiveLearner learner(data.bootstrapped(), Criterion::mean(), learner_options(0, true),
                            store);
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(kLearnerPriorKey), std::string::npos) << e.what();
    }
  }
  // A valid one is taken, to the bit, a subnormal coefficient too.
  auto store = std::make_shared<MemoryTrialStore>(3);
  store->set_setting(kLearnerPriorKey,
                     "0.25 3.5 1.5 adaptive 2 0.125 1 1 0.5 2 -1 4.9406564584124654e-324 "
                     "trust 0.75 2 0.25 0.75 -1 3");
  ActiveLearner learner(data.bootstrapped(), Criterion::mean(), learner_options(0, true), store);
  const SmoothedBeta& m = learner.model();
  EXPECT_EQ(m.alpha0(), 0.25);
  EXPECT_EQ(m.beta0(), 3.5);
  EXPECT_EQ(m.count_weight(), 1.5);
  ASSERT_TRUE(m.adaptive_prior());
  EXPECT_EQ(m.adaptive_prior()->strength, 2.0);
  EXPECT_EQ(m.adaptive_prior()->mean.lambda, 0.125);
  EXPECT_EQ(m.adaptive_prior()->mean.features, std::vector<Index>{1});
  EXPECT_EQ(m.adaptive_prior()->mean.center(0), 0.5);
  EXPECT_EQ(m.adaptive_prior()->mean.scale(0), 2.0);
  EXPECT_EQ(m.adaptive_prior()->mean.coefficients(0, 0), -1.0);
  EXPECT_EQ(m.adaptive_prior()->mean.coefficients(0, 1), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(m.adaptive_prior()->mean.reach, 0.75);
  EXPECT_EQ(m.adaptive_prior()->mean.base, (VectorXd(2) << 0.25, 0.75).finished());
  EXPECT_EQ(m.adaptive_prior()->mean.reference, (RowMatrix(2, 1) << -1.0, 3.0).finished());
}

TEST(ActiveLearner, BadRequestsChangeNothing) {
  const Data data;
  ActiveLearner learner(data.bootstrapped(), Criterion::variance(), learner_options(3, true));
  const Choice c = learner.ask(data.pools[0])[0];
  EXPECT_THROW(learner.tell(c.trial + 1000, 1.0, 0.0), std::invalid_argument);  // unknown
  EXPECT_EQ(learner.tell(c.trial, 0.0, 1.0).status, RecordStatus::kRecorded);
  EXPECT_EQ(learner.tell(c.trial, 0.0, 1.0).status, RecordStatus::kAlreadyRecorded);
  EXPECT_THROW(learner.tell(c.trial, 1.0, 0.0), std::invalid_argument);  // conflicting
  EXPECT_THROW(learner.tell(VectorXd::Zero(2), 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(learner.ask(RowMatrix::Zero(5, 2)), std::invalid_argument);
  EXPECT_THROW(learner.ask(data.pools[0], 0), std::invalid_argument);
  EXPECT_EQ(learner.model().size(), 5);
  EXPECT_EQ(learner.store().told_count(), 5);

  // Construction: the store's features must be the model's, and only one may hold trials.
  EXPECT_THROW(ActiveLearner(data.bootstrapped(), Criterion::mean(), {},
                             std::make_shared<MemoryTrialStore>(4)),
               std::invalid_argument);
  auto store = std::make_shared<MemoryTrialStore>(3);
  ActiveLearner first(data.bootstrapped(), Criterion::mean(), {}, store);
  EXPECT_THROW(ActiveLearner(data.bootstrapped(), Criterion::mean(), {}, store),
               std::invalid_argument);
  LearnerOptions bad;
  bad.lease_seconds = 0.0;
  EXPECT_THROW(ActiveLearner(data.bootstrapped(), Criterion::mean(), bad), std::invalid_argument);
  bad = {};
  bad.relearn_every = -1;
  EXPECT_THROW(ActiveLearner(data.bootstrapped(), Criterion::mean(), bad), std::invalid_argument);
}

TEST(ActiveLearner, NeverRelearnsWithoutASchedule) {
  const Data data;
  ActiveLearner learner(data.bootstrapped(), Criterion::variance(), learner_options(0, true));
  learner_loop(data, learner, 0, 12);
  EXPECT_FALSE(learner.relearn_due());
  EXPECT_FALSE(learner.last_search().has_value());
  EXPECT_TRUE(learner.model().precision() == default_precision(3));
  // An explicit search sets the model's precisions and restarts the count.
  const BandwidthSummary s = learner.relearn();
  EXPECT_TRUE(learner.model().precision() == s.precision);
  EXPECT_EQ(learner.searched_at(), 16);
  EXPECT_EQ(learner.store().setting(kLearnerSearchedAtKey), std::optional<std::string>("16"));
}

TEST(ActiveLearner, ACopyOverACopiedStoreGoesOnAsTheOriginal) {
  const Data data;
  const Criterion ei = Criterion::expected_improvement();
  auto store = std::make_shared<MemoryTrialStore>(3);
  ActiveLearner original(data.bootstrapped(), ei, learner_options(6, true), store);
  learner_loop(data, original, 0, 9);
  ActiveLearner copy(original, std::make_shared<MemoryTrialStore>(*store));
  const LoopRun a = learner_loop(data, original, 9, 20);
  const LoopRun b = learner_loop(data, copy, 9, 20);
  EXPECT_EQ(a.picks, b.picks);
  EXPECT_EQ(a.scores, b.scores);
  expect_same_model(original.model(), copy.model());
  EXPECT_THROW(ActiveLearner(original, std::make_shared<MemoryTrialStore>(3)),
               std::invalid_argument);
}

// SelectOptions::exclude, which the learner's pending rule rests on, against the ranking of
// one unrestricted scoring.
TEST(SelectExclude, LeavesTheRowsOutInBothModes) {
  const Data data;
  const SmoothedBeta model = data.bootstrapped();
  const RowMatrix& pool = data.pools[1];
  const Index m = pool.rows();
  SelectOptions all;
  all.batch = BatchMode::kTop;
  all.count = m;
  all.seed = 9;
  const std::vector<Index> order = select(model, pool, Criterion::variance(), all).indices;
  SelectOptions top = all;
  top.count = 2;
  top.exclude = {order[0], order[2], order[0]};
  EXPECT_EQ(select(model, pool, Criterion::variance(), top).indices,
            (std::vector<Index>{order[1], order[3]}));
  SelectOptions greedy;
  greedy.seed = 9;
  greedy.exclude = {order[0]};
  EXPECT_EQ(select(model, pool, Criterion::variance(), greedy).indices[0], order[1]);
  // A repeat counts once: m - 2 rows are left.
  top.count = m - 2;
  EXPECT_EQ(select(model, pool, Criterion::variance(), top).indices.size(),
            static_cast<std::size_t>(m - 2));
  top.count = m - 1;
  EXPECT_THROW(select(model, pool, Criterion::variance(), top), std::invalid_argument);
  greedy.exclude = {m};
  EXPECT_THROW(select(model, pool, Criterion::variance(), greedy), std::invalid_argument);
  greedy.exclude = {-1};
  EXPECT_THROW(select(model, pool, Criterion::variance(), greedy), std::invalid_argument);
}

TEST(DefaultPrecision, IsThreeOverTheDimension) {
  EXPECT_TRUE(default_precision(151) == VectorXd::Constant(151, 3.0 / 151.0));
  EXPECT_TRUE(default_precision(1) == VectorXd::Constant(1, 3.0));
  EXPECT_THROW(default_precision(0), std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta
