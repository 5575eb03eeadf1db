// Work split across ranks (parallel.hpp; issue 14, item 4): ranks run as threads of this
// process, each with its end of an in-memory group, and every rank's results must be the
// single-process ones, to the bit: the leave-one-out loss and its gradient, both searches, the
// posterior on its exact and tree paths, and a session's ask. tests/mpi_test.sh does the same
// through mpirun.
#include "smoothbeta/parallel.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/loo_loss.hpp"
#include "smoothbeta/session.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

// Messages between R threads: one queue per (from, to); a broadcast is the root's send to each.
class Mailboxes {
 public:
  explicit Mailboxes(int ranks) : ranks_(ranks) {}
  int ranks() const { return ranks_; }
  void put(int from, int to, std::vector<double> values) {
    std::lock_guard<std::mutex> lock(mutex_);
    queues_[{from, to}].push_back(std::move(values));
    ready_.notify_all();
  }
  std::vector<double> take(int from, int to) {
    std::unique_lock<std::mutex> lock(mutex_);
    auto& queue = queues_[{from, to}];
    ready_.wait(lock, [&] { return !queue.empty(); });
    std::vector<double> values = std::move(queue.front());
    queue.pop_front();
    return values;
  }

 private:
  int ranks_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::map<std::pair<int, int>, std::deque<std::vector<double>>> queues_;
};

class ThreadGroup : public ProcessGroup {
 public:
  ThreadGroup(Mailboxes& boxes, int rank) : boxes_(boxes), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return boxes_.ranks(); }
  void send(int to, const double* v, std::size_t n) override {
    boxes_.put(rank_, to, std::vector<double>(v, v + n));
  }
  void receive(int from, double* v, std::size_t n) override {
    const std::vector<double> got = boxes_.take(from, rank_);
    ASSERT_EQ(got.size(), n);
    std::copy(got.begin(), got.end(), v);
  }
  void broadcast(int root, double* v, std::size_t n) override {
    if (rank_ == root) {
      for (int r = 0; r < size(); ++r)
        if (r != root) send(r, v, n);
    } else {
      receive(root, v, n);
    }
  }

 private:
  Mailboxes& boxes_;
  int rank_;
};

// Runs `work` on `ranks` threads, each with its group installed; returns each rank's result.
template <class Result>
std::vector<Result> on_ranks(int ranks, const std::function<Result()>& work) {
  Mailboxes boxes(ranks);
  std::vector<Result> results(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r)
    threads.emplace_back([&, r] {
      set_process_group(std::make_shared<ThreadGroup>(boxes, r));
      results[static_cast<std::size_t>(r)] = work();
      set_process_group(nullptr);
    });
  for (std::thread& t : threads) t.join();
  return results;
}

SmoothedBeta sample(Index n, Index d, std::uint64_t seed) {
  const RowMatrix x = testing::random_matrix(n, d, seed, -1.0, 1.0);
  VectorXd s(n), u(n);
  for (Index i = 0; i < n; ++i) {
    s(i) = x(i, 0) + 0.5 * x(i, 1) * x(i, 1) > 0.2 ? 1.0 : 0.0;
    u(i) = 1.0 - s(i);
  }
  return SmoothedBeta(x, s, u, VectorXd::Ones(d));
}

TEST(Parallel, SharesCoverTheTilesInOrder) {
  for (int ranks : {1, 2, 3, 7})
    for (std::ptrdiff_t count : {0, 1, 5, 64}) {
      std::ptrdiff_t next = 0;
      for (int r = 0; r < ranks; ++r) {
        const internal::Share s = internal::share_of(count, r, ranks);
        EXPECT_EQ(s.begin, next);
        EXPECT_GE(s.end, s.begin);
        EXPECT_LE(s.end - s.begin, count / ranks + 1);
        next = s.end;
      }
      EXPECT_EQ(next, count);
    }
}

TEST(Parallel, LeaveOneOutLossIsTheSingleProcessOneToTheBit) {
  const SmoothedBeta model = sample(900, 7, 1);  // 8 row tiles of 128: shares of 4, 3 and 2
  const VectorXd w = VectorXd::Constant(7, 0.8);
  const LossValue alone = loo_loss(model, w);
  for (int ranks : {2, 3, 11})  // 11 ranks: some hold no tile
    for (const LossValue& got : on_ranks<LossValue>(ranks, [&] { return loo_loss(model, w); })) {
      EXPECT_EQ(got.value, alone.value) << ranks << " ranks";
      EXPECT_TRUE(got.gradient == alone.gradient) << ranks << " ranks";
    }
}

TEST(Parallel, BothSearchesLearnTheSingleProcessPrecisions) {
  const SmoothedBeta data = sample(1200, 5, 2);
  for (SearchMethod method : {SearchMethod::kExact, SearchMethod::kStaged}) {
    BandwidthOptions o;
    o.method = method;
    o.warm_start_trials = 300;
    o.held_out = 500;
    SmoothedBeta alone_model = data;
    const BandwidthSummary alone = learn_precision(alone_model, o);
    for (const BandwidthSummary& got : on_ranks<BandwidthSummary>(2, [&] {
           SmoothedBeta m = data;
           return learn_precision(m, o);
         })) {
      EXPECT_TRUE(got.precision == alone.precision) << to_string(method);
      EXPECT_EQ(got.loss, alone.loss) << to_string(method);
      EXPECT_EQ(got.evaluations, alone.evaluations) << to_string(method);
    }
  }
}

TEST(Parallel, PosteriorIsTheSingleProcessOneOnBothPaths) {
  // Narrow kernels (precision 4000 on [-1, 1]^2), so that the tree pays and runs.
  RowMatrix x = testing::random_matrix(3000, 2, 3, -1.0, 1.0);
  VectorXd s = (x.col(0).array() > 0.0).cast<double>(), u = 1.0 - s.array();
  const SmoothedBeta model(x, s, u, VectorXd::Constant(2, 4000.0));
  // Queries in rows of 40, each row a short run across x, like an image's pixels: a tile of 8
  // consecutive queries is small.
  RowMatrix pool(1000, 2);
  for (Index i = 0; i < 1000; ++i) {
    pool(i, 0) = -1.0 + 0.05 * static_cast<double>(i % 40);
    pool(i, 1) = -1.0 + 0.08 * static_cast<double>(i / 40);
  }
  for (double tolerance : {0.0, 1e-9}) {
    KernelSumOptions o;
    o.tolerance = tolerance;
    o.tree_min_trials = 1;
    const BetaPosterior alone = model.posterior(pool, o);
    KernelSumOptions exact;
    exact.tolerance = 0.0;
    if (tolerance > 0.0) {  // the tree ran: another order of summation than the exact path's
      ASSERT_FALSE(alone.alpha == model.posterior(pool, exact).alpha);
    }
    for (const BetaPosterior& got :
         on_ranks<BetaPosterior>(3, [&] { return model.posterior(pool, o); })) {
      EXPECT_TRUE(got.alpha == alone.alpha) << "tolerance " << tolerance;
      EXPECT_TRUE(got.beta == alone.beta) << "tolerance " << tolerance;
    }
  }
}

// A session whose next ask relearns (its relearning schedule is due), with one reservation
// pending: the same file made twice by the same calls.
std::string session_file(const std::string& name, const RowMatrix& pool) {
  const std::string path = testing::temp_dir("parallel") + "/" + name;
  SessionOptions options;
  options.relearn_every = 20;
  options.seed = 4;
  options.lease_seconds = 3600.0;
  Session s = Session::create(path, {"a", "b", "c", "d"}, options);
  const SmoothedBeta data = sample(60, 4, 6);
  for (Index i = 0; i < data.size(); ++i)
    s.tell(data.trials().row(i).transpose(), data.successes()(i), data.failures()(i));
  s.ask(pool, 1);  // relearns at 60 trials; this reservation stays pending
  for (Index i = 0; i < 25; ++i) {
    const VectorXd x = testing::random_matrix(1, 4, 100 + static_cast<std::uint64_t>(i), -1.0, 1.0)
                           .row(0)
                           .transpose();
    s.tell(x, x(0) > 0.0 ? 1.0 : 0.0, x(0) > 0.0 ? 0.0 : 1.0);
  }
  return path;
}

TEST(Parallel, SessionAskIsTheSingleProcessOneAndOnlyRankZeroWrites) {
  const RowMatrix pool = testing::random_matrix(700, 4, 7, -1.0, 1.0);
  const std::string alone_path = session_file("alone.db", pool);
  const std::string group_path = session_file("group.db", pool);
  Session alone = Session::open(alone_path);
  ASSERT_TRUE(alone.status().relearn_due);
  const std::vector<Choice> expected = alone.ask(pool, 3);
  const SessionStatus after = alone.status();
  ASSERT_FALSE(after.relearn_due);  // the ask relearned
  using Result = std::pair<std::vector<Choice>, bool>;
  const std::vector<Result> got = on_ranks<Result>(2, [&] {
    Session s = Session::open(group_path);
    Result r{s.ask(pool, 3), false};
    // Trials are told on rank 0 only.
    if (process_group()->rank() == 1) {
      try {
        s.tell(pool.row(0).transpose(), 1.0, 0.0);
      } catch (const std::logic_error&) {
        r.second = true;
      }
    }
    return r;
  });
  for (int rank = 0; rank < 2; ++rank) {
    const std::vector<Choice>& choices = got[static_cast<std::size_t>(rank)].first;
    ASSERT_EQ(choices.size(), expected.size()) << "rank " << rank;
    for (std::size_t j = 0; j < expected.size(); ++j) {
      EXPECT_EQ(choices[j].index, expected[j].index) << "rank " << rank;
      EXPECT_EQ(choices[j].score, expected[j].score) << "rank " << rank;
      EXPECT_EQ(choices[j].trial, expected[j].trial) << "rank " << rank;  // rank 0's ids
    }
  }
  EXPECT_TRUE(got[1].second) << "a tell on rank 1 was not refused";
  // The file holds what one process's ask wrote: the relearned precisions, 3 reservations more,
  // and no trial from rank 1.
  Session check = Session::open(group_path);
  const SessionStatus s = check.status();
  EXPECT_TRUE(s.precision == after.precision);
  EXPECT_EQ(s.searched_at, after.searched_at);
  EXPECT_EQ(s.pending, after.pending);
  EXPECT_EQ(s.trials, after.trials);
}

}  // namespace
}  // namespace smoothbeta
