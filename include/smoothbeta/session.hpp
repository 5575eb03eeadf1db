// A durable ask/tell session (issue 10, item 3): an ActiveLearner (learner.hpp) whose trials and
// settings live in an SQLite file (store_sqlite.hpp) or, for a fleet of robots, on a PostgreSQL
// server (store_postgres.hpp: `path` is then a postgresql:// or postgres:// URL), so that a
// robot's run survives a crash and several processes can work on one run.
//
//   Session s = Session::create("grasps.db", {"f0", "f1"});     // or from a model
//   for (const Choice& c : s.ask(pool, 1)) s.tell(c.trial, 1, 0);  // durable on return
//   ...
//   Session again = Session::open("grasps.db");   // the same model, rebuilt from the log
//
// Everything needed to go on is in the file: the features' names, the prior, the starting
// precisions, the criterion, the relearning schedule, the seed and the lease (settings
// "session.*"), the precisions learned so far (the learner's settings "learner.*") and the
// trials in the order they were told. Reopening builds the model from that log, so its
// posterior equals that of a model built from the exported trials at the same precisions.
//
// Relearning (Eq. 10) happens in ask(), when relearn_every trials have arrived since the last
// search, and its result is stored; tell() only writes the trial, so a tell costs one fsync.
//
// A session may also keep the standardisation of its features (model_file.hpp's
// Standardization, one mean and sd per session feature, in order): how raw features, such as the
// descriptor bank's responses on an image, are scaled before the model sees them. It comes with
// the model a session starts from, or is set once (by `session ask --image` from the first
// image it sees), and goes into the model file of metadata().
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "smoothbeta/learner.hpp"
#include "smoothbeta/loo_loss.hpp"
#include "smoothbeta/model_file.hpp"
#include "smoothbeta/store_postgres.hpp"
#include "smoothbeta/store_sqlite.hpp"

namespace smoothbeta {

class ProcessGroup;
namespace internal {
class RankMirrorStore;
}

struct SessionOptions {
  // The criterion by name, as parse_criterion reads it (acquisition.hpp); ei is Eq. 12.
  std::string criterion = "ei";
  // Learn the precisions again once this many trials have arrived since the last search
  // (0: never).
  Index relearn_every = 10;
  // How long an asked candidate stays reserved for the asker, seconds (> 0).
  double lease_seconds = LearnerOptions{}.lease_seconds;
  // How a batch of several candidates is chosen (as select's --batch).
  BatchMode batch = LearnerOptions{}.batch;
  // The loss the precision search minimises.
  Loss loss = BandwidthOptions{}.loss;
  std::uint64_t seed = 0;
  // How the file is opened (busy timeout) while the session is created.
  SqliteStoreOptions store;
  // How the server is reached (lock timeout, reconnecting) when the session is at a URL.
  PostgresStoreOptions postgres;

  void validate() const;  // std::invalid_argument naming the bad option
};

struct SessionStatus {
  Index trials = 0;          // told, in the log
  double successes = 0.0;    // summed over the trials
  double failures = 0.0;
  Index pending = 0;         // reservations not told whose lease has not run out
  std::vector<std::string> features;
  VectorXd precision;        // the model's precisions now
  std::vector<Index> active;  // features with precision > 0
  // Leave-one-out loss of the trials at `precision` (NaN with fewer than 2 trials).
  double loss = 0.0;
  std::string loss_name;
  bool learned = false;     // the precisions come from a search (not the starting ones)
  Index searched_at = 0;    // trials in the model when the precisions were last learned
  bool relearn_due = false;  // the next ask will relearn
  std::string criterion;
  Index relearn_every = 0;
  std::uint64_t seed = 0;
  double lease_seconds = 0.0;
};

class Session {
 public:
  // A new session file (FileError if `path` exists) for `model`: its features' names, prior and
  // precisions; its trials, if any, become the log's first trials.
  // `standardization`, if not empty, is stored in the same transaction (its sizes must be the
  // model's dims: std::invalid_argument otherwise, and no file is left).
  static Session create(const std::string& path, SmoothedBeta model,
                        const SessionOptions& options = {},
                        const Standardization& standardization = {});
  // A new session over features of these names (unique, non-empty, not "successes" or
  // "failures"), prior Be(1, 1), precisions default_precision(d).
  static Session create(const std::string& path, const std::vector<std::string>& feature_names,
                        const SessionOptions& options = {});
  // An existing session (FileError for the cases SqliteTrialStore::open refuses, and for a
  // session whose settings are missing or damaged). Read-only sessions answer everything but
  // ask and tell. At a postgresql:// URL: as the overload below with PostgresStoreOptions'
  // defaults, read-only as `options` says (its other fields are the file's).
  static Session open(const std::string& path, const SqliteStoreOptions& options = {});
  // An existing session on a PostgreSQL server (FileError for the cases
  // PostgresTrialStore::open refuses, and as above).
  static Session open(const std::string& url, const PostgresStoreOptions& options);

  Session(Session&&) noexcept;
  Session& operator=(Session&&) noexcept;
  ~Session();

  // Chooses, reserves and returns `count` candidates of `pool` (rows: the model's features in
  // order), relearning first if due (ActiveLearner::ask). The lease is the session's unless
  // given (> 0). std::invalid_argument if count is not in [1, pool rows].
  // Under a process group of several ranks (parallel.hpp; mpirun of the command line) the ask
  // is collective: every rank opens the session (after the group is set) and calls ask with the
  // same pool; rank 0 holds the write lock while the ranks read the log, the relearning and the
  // posterior split their work across the ranks, rank 0 alone writes (its reservations, a
  // relearning's precisions), and every rank returns the single-process choices, with rank 0's
  // ids. Trials are told, and ask_built_pool run, on one process only (std::logic_error on
  // ranks other than 0, and for ask_built_pool under a group of several ranks).
  std::vector<Choice> ask(const RowMatrix& pool, Index count = 1,
                          std::optional<double> lease_seconds = std::nullopt,
                          const AskHooks& hooks = {});
  // An ask whose pool depends on the session's state (an image pool computes only the features
  // of non-zero precision, which a relearning changes, and is standardised as the session
  // says). Under the session's write lock, so that no other process changes the model
  // meanwhile: others' trials are taken in, a due relearning is done, then build(model) makes
  // the pool for the model as it is now (it may set the standardisation: that lands in the same
  // transaction as the reservations, and is undone with them if the ask fails). The pool must
  // live until the call returns; it is not cached (every call builds its own).
  using PoolBuilder = std::function<const RowMatrix&(const SmoothedBeta& model)>;
  std::vector<Choice> ask_built_pool(const PoolBuilder& build, Index count = 1,
                                     std::optional<double> lease_seconds = std::nullopt,
                                     const AskHooks& hooks = {});
  // The outcome of an asked trial; the same again is a no-op, another or an unknown id is
  // std::invalid_argument (nothing changes). Durable on return.
  TellResult tell(TrialId trial, double successes, double failures);
  // A trial made without asking (the model's features, in order).
  TellResult tell(const Eigen::Ref<const VectorXd>& x, double successes, double failures,
                  const std::string& where = {});

  // What the session holds now (trials told by other processes included).
  SessionStatus status();
  // The trials as the CSV that `smoothbeta fit` reads: the feature columns by name, then
  // successes and failures, one row per trial in the order told (written atomically).
  void export_trials(const std::string& csv_path);
  // The model now (trials, precisions, prior, names), and its metadata for a model file.
  const SmoothedBeta& model();
  ModelMetadata metadata();

  // The features' standardisation (none until one is given). FileError if the stored one is
  // damaged.
  std::optional<Standardization> standardization() const;
  // Stored durably. std::invalid_argument unless it has a valid mean and sd per feature, or if
  // another one is stored already (the trials told were scaled with that one); the same again
  // is a no-op. Not for a session opened read-only.
  void set_standardization(const Standardization& standardization);

  // Runs `body` holding the session's write lock (TrialStore::exclusive), so that an ask and
  // what the caller does with its choices (writing them out) land together or not at all. On a
  // rank other than 0 of a process group, body runs without the lock: rank 0 holds it.
  void exclusive(const std::function<void()>& body);

  const SessionOptions& options() const noexcept { return options_; }
  // The file, or the server's URL without its password.
  const std::string& path() const noexcept { return path_; }
  TrialStore& store() const noexcept { return *store_; }
  ActiveLearner& learner() noexcept { return *learner_; }

 private:
  Session(std::string path, std::shared_ptr<TrialStore> store, SessionOptions options,
          SmoothedBeta start, bool read_only);
  // The session in an opened store (`path` as messages name it), its settings read and checked.
  static Session open_store(const std::string& path, std::shared_ptr<TrialStore> store,
                            SessionOptions options, bool read_only);
  std::vector<Choice> ask_in_group(ProcessGroup& group, const RowMatrix& pool, Index count,
                                   const AskHooks& hooks);  // session_group.cpp
  void require_rank_zero(const char* what) const;           // std::logic_error on other ranks
  LearnerOptions learner_options(double lease_seconds) const;
  void require_writable(const char* what) const;  // FileError if opened read-only

  std::string path_;
  std::shared_ptr<TrialStore> store_;
  SessionOptions options_;
  std::unique_ptr<SmoothedBeta> start_;  // the model without trials, to rebuild the learner
  std::unique_ptr<ActiveLearner> learner_;
  // The store the learner runs over: store_, a copy in memory (read-only sessions), or on a
  // rank other than 0 of a process group a mirror that keeps its writes (session_group.hpp).
  std::shared_ptr<TrialStore> learner_store_;
  std::shared_ptr<internal::RankMirrorStore> mirror_;
  int rank_ = 0;  // in the process group when the session was opened
  bool read_only_ = false;
};

}  // namespace smoothbeta
