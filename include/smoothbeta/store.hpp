// Where trials are kept (paper Sec. 4 and 6: a trial is costly, so none may be lost). The
// ActiveLearner (learner.hpp) writes every trial to a TrialStore before tell() returns, and
// rebuilds its model from the store when it is reopened.
//
// Ids, reservations, leases and outcomes are the store's business: the learner asks the store
// for ids and hands it outcomes, and never numbers trials itself, so the same learner runs on
// memory (MemoryTrialStore, below), a file (SqliteTrialStore, store_sqlite.hpp) or a database
// server shared by several robots.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "smoothbeta/kernel.hpp"

namespace smoothbeta {

using TrialId = std::int64_t;

// A trial whose outcome is known: features x, success and failure counts (>= 0, sum > 0; a
// single grasp is (1, 0) or (0, 1)) and where it was made, as the caller described it (for
// example a pool row, or an image and a pixel; JSON text by convention, may be empty).
struct Trial {
  TrialId id = 0;
  VectorXd x;
  double successes = 0.0;
  double failures = 0.0;
  std::string where;
};

// A candidate handed out by an ask and not yet told: it may be tried until `expires` (seconds
// since the Unix epoch, system clock); after that its candidate may be handed out again, under a
// new id. A tell after the expiry is still recorded.
struct Reservation {
  TrialId id = 0;
  VectorXd x;
  std::string where;
  double score = 0.0;
  double expires = 0.0;
};

enum class RecordStatus {
  kRecorded,         // the outcome is new and now durable
  kAlreadyRecorded,  // the same outcome had been recorded for this id: nothing changed
};

// The interface every store implements. Methods throw std::invalid_argument for a bad request
// (unknown id, conflicting outcome, wrong number of features) and a std::runtime_error (FileError
// for files) when the storage fails; in both cases nothing is changed.
class TrialStore {
 public:
  virtual ~TrialStore() = default;

  // The number of features of every trial; fixed when the store is created.
  virtual Index dims() const = 0;

  // New reservations for the candidates (their x, where and score; id and expires are ignored),
  // each held for lease_seconds (> 0) from now. Returns them with their ids and expiries, in the
  // order given. An id is never handed out twice, also to several processes at once.
  virtual std::vector<Reservation> reserve(const std::vector<Reservation>& candidates,
                                           double lease_seconds) = 0;

  // The outcome of reserved trial `id`, durable when this returns. The same outcome again is a
  // no-op (kAlreadyRecorded); another outcome for a told id, or an id never handed out, is
  // std::invalid_argument. An expired reservation is still recorded.
  virtual RecordStatus record(TrialId id, double successes, double failures) = 0;

  // A trial made without a reservation (trial.id is ignored): recorded and durable when this
  // returns, under a new id, which is returned.
  virtual TrialId append(const Trial& trial) = 0;

  // The number of trials told (recorded or appended), and those from position `first` on, in
  // the order they were told. A model built from them in this order is the store's model.
  virtual Index told_count() const = 0;
  virtual std::vector<Trial> told(Index first = 0) const = 0;

  // Reservations not yet told whose lease runs past `now` (seconds since the Unix epoch).
  virtual std::vector<Reservation> pending(double now) const = 0;

  // Small named values kept beside the trials (the learner's state: the precisions and when
  // they were learned, the criterion, a standardisation). Setting one is durable on return.
  virtual std::optional<std::string> setting(const std::string& key) const = 0;
  virtual void set_setting(const std::string& key, const std::string& value) = 0;

  // Runs `body` holding the store's write lock, so that what it reads and writes is one atomic
  // step for every process using the store (an ask reads the pending reservations, chooses and
  // reserves inside it). Calls to the store from inside `body` are allowed; if `body` throws,
  // what it wrote is undone where the store can (SQLite, a server) and the exception passes on.
  virtual void exclusive(const std::function<void()>& body) = 0;
};

// Seconds since the Unix epoch now, on the system clock: what leases are measured against.
double store_clock_now();

// Trials in memory: lost when the process ends, for experiments, tests and benchmarks. Safe to
// share between threads.
class MemoryTrialStore : public TrialStore {
 public:
  explicit MemoryTrialStore(Index dims);  // dims >= 1
  // A snapshot of `other`: the same trials, reservations, settings and next id, independent
  // from then on (to restore a run's state, as a benchmark does).
  MemoryTrialStore(const MemoryTrialStore& other);
  MemoryTrialStore& operator=(const MemoryTrialStore&) = delete;
  ~MemoryTrialStore() override;

  Index dims() const override { return dims_; }
  std::vector<Reservation> reserve(const std::vector<Reservation>& candidates,
                                   double lease_seconds) override;
  RecordStatus record(TrialId id, double successes, double failures) override;
  TrialId append(const Trial& trial) override;
  Index told_count() const override;
  std::vector<Trial> told(Index first = 0) const override;
  std::vector<Reservation> pending(double now) const override;
  std::optional<std::string> setting(const std::string& key) const override;
  void set_setting(const std::string& key, const std::string& value) override;
  void exclusive(const std::function<void()>& body) override;

 private:
  struct State;
  std::unique_ptr<State> state_;
  Index dims_;
  mutable std::recursive_mutex mutex_;
};

}  // namespace smoothbeta
