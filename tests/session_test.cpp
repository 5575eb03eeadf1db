// Session: an ActiveLearner over an SQLite file. A reopened session holds the model of a model
// built independently from its exported trials; relearning happens in ask, never in tell, and
// gives the precisions of learn_precision on the same trials; refused calls change nothing.
#include "smoothbeta/session.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <set>

#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/csv.hpp"
#include "smoothbeta/error.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

const std::vector<std::string> kNames = {"u", "v"};

// A deterministic outcome of a candidate: success in a disc, as a robot's world would decide.
std::pair<double, double> outcome_at(const VectorXd& x) {
  const bool ok = (x(0) - 0.3) * (x(0) - 0.3) + (x(1) - 0.6) * (x(1) - 0.6) < 0.08;
  return {ok ? 1.0 : 0.0, ok ? 0.0 : 1.0};
}

std::string fresh(const std::string& name) { return testing::temp_dir("session") + "/" + name; }

// The model built from the exported CSV alone, at the session's precisions and prior.
SmoothedBeta model_from_csv(const std::string& path, const SmoothedBeta& like) {
  const testing::Table t = testing::read_table(path);
  const Index d = like.dims();
  EXPECT_EQ(t.header.size(), static_cast<std::size_t>(d + 2));
  EXPECT_EQ(t.header[static_cast<std::size_t>(d)], "successes");
  return SmoothedBeta(t.values.leftCols(d), t.values.col(d), t.values.col(d + 1),
                      like.precision(), like.alpha0(), like.beta0());
}

// Runs `asks` ask/tell steps on a pool.
void run_loop(Session& s, const RowMatrix& pool, int asks) {
  for (int i = 0; i < asks; ++i) {
    const std::vector<Choice> next = s.ask(pool, 1);
    ASSERT_EQ(next.size(), 1u);
    const auto [ok, fail] = outcome_at(pool.row(next[0].index).transpose());
    EXPECT_EQ(s.tell(next[0].trial, ok, fail).status, RecordStatus::kRecorded);
  }
}

TEST(Session, ReopenedModelEqualsTheModelOfTheExportedTrials) {
  const RowMatrix pool = testing::random_matrix(60, 2, 7);
  const RowMatrix queries = testing::random_matrix(25, 2, 8);
  const std::string path = fresh("loop.db");
  SessionOptions options;
  options.relearn_every = 4;
  options.seed = 11;
  {
    Session s = Session::create(path, kNames, options);
    run_loop(s, pool, 9);
  }
  Session s = Session::open(path);
  const SmoothedBeta& model = s.model();
  ASSERT_EQ(model.size(), 9);
  EXPECT_EQ(model.feature_names(), kNames);
  const std::string csv = fresh("trials.csv");
  s.export_trials(csv);
  const SmoothedBeta rebuilt = model_from_csv(csv, model);
  const BetaPosterior a = model.posterior(queries);
  const BetaPosterior b = rebuilt.posterior(queries);
  EXPECT_EQ(a.alpha, b.alpha);
  EXPECT_EQ(a.beta, b.beta);
  // Searches at 4 and 8 trials have run (at the asks that found them due) and were stored.
  EXPECT_TRUE(s.status().learned);
  EXPECT_EQ(s.status().searched_at, 8);
}

TEST(Session, RelearnsInAskNotInTellWithTheSearchOfTheSameTrials) {
  const std::string path = fresh("relearn.db");
  SessionOptions options;
  options.relearn_every = 5;
  Session s = Session::create(path, kNames, options);
  const VectorXd start = s.model().precision();
  EXPECT_EQ(start, default_precision(2));
  const RowMatrix x = testing::random_matrix(5, 2, 3);
  for (Index i = 0; i < 5; ++i) {
    const auto [ok, fail] = outcome_at(x.row(i).transpose());
    s.tell(x.row(i).transpose(), ok, fail, "free");
  }
  SessionStatus st = s.status();
  EXPECT_TRUE(st.relearn_due);
  EXPECT_FALSE(st.learned);
  EXPECT_EQ(st.precision, start) << "a tell relearned";
  // The search the ask runs is learn_precision on the same trials (no restarts: no seed).
  SmoothedBeta independent = model_from_csv([&] {
    const std::string csv = fresh("five.csv");
    s.export_trials(csv);
    return csv;
  }(), s.model());
  BandwidthOptions search;
  search.loss = options.loss;
  learn_precision(independent, search);
  const RowMatrix pool = testing::random_matrix(30, 2, 4);
  s.ask(pool, 2);
  st = s.status();
  EXPECT_TRUE(st.learned);
  EXPECT_FALSE(st.relearn_due);
  EXPECT_EQ(st.pending, 2);
  EXPECT_LT(testing::max_relative_error(st.precision, independent.precision()), 1e-12);
  // Stored: a reopened session has the learned precisions.
  EXPECT_EQ(Session::open(path).model().precision(), st.precision);
}

TEST(Session, KeepsTheModelItWasCreatedWith) {
  RowMatrix x(3, 2);
  x << 0.1, 0.2, 0.5, 0.5, 0.9, 0.1;
  VectorXd s(3), f(3), w(2);
  s << 1, 0, 2;
  f << 0, 1, 1;
  w << 4, 0;
  SmoothedBeta model(x, s, f, w, 2.0, 3.0);
  model.set_feature_names({"a", "b"});
  const std::string path = fresh("model.db");
  Session::create(path, model);
  Session again = Session::open(path);
  const SmoothedBeta& m = again.model();
  EXPECT_EQ(m.feature_names(), model.feature_names());
  EXPECT_EQ(m.alpha0(), 2.0);
  EXPECT_EQ(m.beta0(), 3.0);
  EXPECT_EQ(m.precision(), w);
  EXPECT_EQ(RowMatrix(m.trials()), x);
  EXPECT_EQ(m.successes(), s);
  const ModelMetadata meta = again.metadata();
  EXPECT_FALSE(meta.learned);
  EXPECT_FALSE(std::isnan(meta.loss));
}

TEST(Session, RefusedCallsChangeNothing) {
  const std::string path = fresh("refuse.db");
  Session s = Session::create(path, kNames);
  const RowMatrix pool = testing::random_matrix(10, 2, 5);
  const TrialId id = s.ask(pool, 1)[0].trial;
  s.tell(id, 1, 0);
  EXPECT_EQ(s.tell(id, 1, 0).status, RecordStatus::kAlreadyRecorded);
  EXPECT_THROW(s.tell(id, 0, 1), std::invalid_argument);
  EXPECT_THROW(s.tell(id + 99, 0, 1), std::invalid_argument);
  EXPECT_THROW(s.tell(VectorXd::Zero(3), 1, 0), std::invalid_argument);
  EXPECT_THROW(s.ask(pool, 11), std::invalid_argument);
  EXPECT_THROW(s.ask(testing::random_matrix(10, 3, 5), 1), std::invalid_argument);
  EXPECT_EQ(s.status().trials, 1);
  EXPECT_EQ(s.status().pending, 0);
  EXPECT_THROW(Session::create(path, kNames), FileError) << "overwrote a session";
  EXPECT_THROW(Session::create(fresh("bad.db"), {"u", "successes"}), std::invalid_argument);
  EXPECT_THROW(Session::create(fresh("bad.db"), {"u", "u"}), std::invalid_argument);
  SessionOptions bad;
  bad.criterion = "best";
  EXPECT_THROW(Session::create(fresh("bad.db"), kNames, bad), std::invalid_argument);
  struct stat st {};
  EXPECT_NE(::stat(fresh("bad.db").c_str(), &st), 0) << "a refused create left a file";
}

TEST(Session, ReadOnlySessionAnswersButDoesNotWrite) {
  const std::string path = fresh("ro.db");
  {
    Session s = Session::create(path, kNames);
    s.tell(VectorXd::Constant(2, 0.5), 1, 0);
  }
  SqliteStoreOptions reading;
  reading.read_only = true;
  Session s = Session::open(path, reading);
  EXPECT_EQ(s.status().trials, 1);
  EXPECT_THROW(s.tell(VectorXd::Constant(2, 0.1), 1, 0), FileError);
  EXPECT_THROW(s.ask(testing::random_matrix(4, 2, 1), 1), FileError);
  EXPECT_EQ(Session::open(path).status().trials, 1);
}

Standardization standardization_of(std::vector<double> mean, std::vector<double> sd) {
  Standardization z;
  z.mean = Eigen::Map<const VectorXd>(mean.data(), static_cast<Index>(mean.size()));
  z.sd = Eigen::Map<const VectorXd>(sd.data(), static_cast<Index>(sd.size()));
  return z;
}

// A standardisation set once is kept across reopening, bit for bit, and goes into the model
// file's metadata; a malformed one, or a second different one, is refused and changes nothing.
TEST(Session, StoresAStandardization) {
  const std::string path = fresh("z.db");
  Session s = Session::create(path, kNames);
  EXPECT_FALSE(s.standardization().has_value());
  EXPECT_TRUE(s.metadata().standardization.empty());
  EXPECT_THROW(s.set_standardization(standardization_of({0, 0, 0}, {1, 1, 1})),
               std::invalid_argument);
  EXPECT_THROW(s.set_standardization(standardization_of({0, 0}, {1, -1})), std::invalid_argument);
  EXPECT_FALSE(Session::open(path).standardization().has_value());
  const Standardization z = standardization_of({0.1, -2.5}, {1.0 / 3.0, 0.0});
  s.set_standardization(z);
  s.set_standardization(z);  // the same again: a no-op
  EXPECT_THROW(s.set_standardization(standardization_of({0.1, -2.5}, {1.0, 0.0})),
               std::invalid_argument);
  Session again = Session::open(path);
  const std::optional<Standardization> back = again.standardization();
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->mean, z.mean);
  EXPECT_EQ(back->sd, z.sd);
  EXPECT_EQ(again.metadata().standardization.mean, z.mean);
  EXPECT_EQ(again.metadata().standardization.sd, z.sd);
}

// A session started from a model with a standardisation keeps it from the first transaction;
// one of the wrong size leaves no file.
TEST(Session, CreatedWithTheModelsStandardization) {
  SmoothedBeta model(VectorXd::Constant(2, 1.5));
  model.set_feature_names(kNames);
  const Standardization z = standardization_of({3.0, 4.0}, {0.5, 2.0});
  const std::string path = fresh("zm.db");
  Session::create(path, model, {}, z);
  const std::optional<Standardization> back = Session::open(path).standardization();
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->mean, z.mean);
  EXPECT_EQ(back->sd, z.sd);
  const std::string bad = fresh("zbad.db");
  EXPECT_THROW(Session::create(bad, model, {}, standardization_of({1.0}, {1.0})),
               std::invalid_argument);
  struct stat st;
  EXPECT_NE(::stat(bad.c_str(), &st), 0);
}

// ask_built_pool relearns before building the pool, so the pool is made for the precisions the
// choice uses; the reservation records what the hooks say.
TEST(Session, AskOnABuiltPool) {
  SessionOptions options;
  options.relearn_every = 4;
  Session s = Session::create(fresh("built.db"), kNames, options);
  const RowMatrix pool = testing::random_matrix(30, 2, 4);
  for (Index i = 0; i < 4; ++i) {
    const auto [succ, fail] = outcome_at(pool.row(i).transpose());
    s.tell(pool.row(i).transpose(), succ, fail);
  }
  ASSERT_TRUE(s.status().relearn_due);
  VectorXd seen_precision;
  AskHooks hooks;
  hooks.where = [](Index i) { return "{\"cell\":" + std::to_string(i) + "}"; };
  hooks.features = [&](Index i) { return VectorXd(pool.row(i).transpose() * 2.0); };
  const std::vector<Choice> chosen = s.ask_built_pool(
      [&](const SmoothedBeta& model) -> const RowMatrix& {
        seen_precision = model.precision();
        return pool;
      },
      2, std::nullopt, hooks);
  ASSERT_EQ(chosen.size(), 2u);
  const SessionStatus st = s.status();
  EXPECT_TRUE(st.learned);
  EXPECT_EQ(seen_precision, st.precision);  // built after the relearning
  const std::vector<Reservation> pending = s.store().pending(store_clock_now());
  ASSERT_EQ(pending.size(), 2u);
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_EQ(pending[j].where, "{\"cell\":" + std::to_string(chosen[j].index) + "}");
    EXPECT_EQ(pending[j].x, VectorXd(pool.row(chosen[j].index).transpose() * 2.0));
  }
}

TEST(Session, ALongerLeaseForOneAsk) {
  Session s = Session::create(fresh("lease.db"), kNames);
  const RowMatrix pool = testing::random_matrix(10, 2, 9);
  const double before = store_clock_now();
  const TrialId id = s.ask(pool, 1, 1e6)[0].trial;
  const auto pending = s.store().pending(before + 1e5);
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].id, id);
}

constexpr int kAsksEach = 1000;
constexpr const char* kAskerJob = "SMOOTHBETA_SESSION_TEST_ASKER";

RowMatrix shared_pool() { return testing::random_matrix(2 * kAsksEach + 10, 2, 12); }

// One asker of the test below, in a process of its own: a forked child of a process that has
// run OpenMP regions (earlier tests) may hang in its next one, so the children exec this test
// binary afresh and run only this test. The job is "<session>|<output file>|<go file>".
TEST(SessionChild, Asker) {
  const char* job = std::getenv(kAskerJob);
  if (job == nullptr) GTEST_SKIP() << "runs only as a child of TwoProcessesAskingAtOnce...";
  const std::string text = job;
  const std::size_t a = text.find('|'), b = text.rfind('|');
  const std::string path = text.substr(0, a), out_path = text.substr(a + 1, b - a - 1);
  struct stat st {};
  while (::stat(text.substr(b + 1).c_str(), &st) != 0) ::usleep(1000);  // start together
  const RowMatrix pool = shared_pool();
  Session s = Session::open(path);
  std::ofstream out(out_path);
  for (int i = 0; i < kAsksEach; ++i) {
    const Choice choice = s.ask(pool, 1).at(0);
    out << choice.trial << " " << choice.index << "\n";
  }
  ASSERT_TRUE(out.flush());
}

// Two processes ask 1,000 times each, at once, on one session: never the same id, and never a
// candidate that the other holds reserved.
TEST(Session, TwoProcessesAskingAtOnceNeverShareAnIdOrACandidate) {
  const std::string dir = testing::temp_dir("session_fork");
  const std::string path = dir + "/shared.db";
  SessionOptions options;
  options.lease_seconds = 1e6;
  Session::create(path, kNames, options);
  std::vector<pid_t> children;
  for (int c = 0; c < 2; ++c) {
    const std::string job = path + "|" + dir + "/asked" + std::to_string(c) + "|" + dir + "/go";
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::setenv(kAskerJob, job.c_str(), 1);
      ::execl("/proc/self/exe", "session_test", "--gtest_filter=SessionChild.Asker",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    children.push_back(pid);
  }
  std::ofstream(dir + "/go") << "go\n";
  for (const pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0);
  }
  std::set<TrialId> ids;
  std::set<Index> rows;
  int count = 0;
  for (int c = 0; c < 2; ++c) {
    std::ifstream in(dir + "/asked" + std::to_string(c));
    TrialId id = 0;
    Index row = 0;
    while (in >> id >> row) {
      ids.insert(id);
      rows.insert(row);
      ++count;
    }
  }
  EXPECT_EQ(count, 2 * kAsksEach);
  EXPECT_EQ(ids.size(), 2u * kAsksEach) << "an id was handed out twice";
  EXPECT_EQ(rows.size(), 2u * kAsksEach) << "a reserved candidate was handed out again";
  EXPECT_EQ(Session::open(path).status().pending, 2 * kAsksEach);
}

}  // namespace
}  // namespace smoothbeta
