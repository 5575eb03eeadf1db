#include "session_group.hpp"

#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "smoothbeta/parallel.hpp"
#include "smoothbeta/session.hpp"

namespace smoothbeta {
namespace internal {

RankMirrorStore::RankMirrorStore(std::shared_ptr<TrialStore> base) : base_(std::move(base)) {}

void RankMirrorStore::start_ask() { written_.clear(); }

Index RankMirrorStore::dims() const { return base_->dims(); }

std::vector<Reservation> RankMirrorStore::reserve(const std::vector<Reservation>& candidates,
                                                  double lease_seconds) {
  std::vector<Reservation> out = candidates;
  const double expires = store_clock_now() + lease_seconds;
  for (Reservation& r : out) {
    r.id = next_id_--;
    r.expires = expires;
  }
  return out;
}

RecordStatus RankMirrorStore::record(TrialId, double, double) {
  throw std::logic_error("under a process group, trials are told on rank 0 only");
}

TrialId RankMirrorStore::append(const Trial&) {
  throw std::logic_error("under a process group, trials are told on rank 0 only");
}

Index RankMirrorStore::told_count() const { return base_->told_count(); }

std::vector<Trial> RankMirrorStore::told(Index first) const { return base_->told(first); }

std::vector<Reservation> RankMirrorStore::pending(double now) const { return base_->pending(now); }

std::optional<std::string> RankMirrorStore::setting(const std::string& key) const {
  const auto it = written_.find(key);
  if (it != written_.end()) return it->second;
  return base_->setting(key);
}

void RankMirrorStore::set_setting(const std::string& key, const std::string& value) {
  written_[key] = value;
}

void RankMirrorStore::exclusive(const std::function<void()>& body) { body(); }

}  // namespace internal

namespace {

// A rank's word to rank 0 that it has read all it needs from the store: 1, or 0 if its ask failed.
constexpr double kRead = 1.0;

}  // namespace

// The protocol (Session::ask in session.hpp): rank 0 takes the write lock and broadcasts the
// instant the leases are judged at (NaN: it failed before, and every rank throws); every rank
// then computes the ask, whose relearning and posterior split their work across the ranks;
// ranks other than 0 tell rank 0 when they are done, so that nothing rank 0 commits can change
// what another rank still reads; rank 0 broadcasts the ids it reserved (NaN if it failed).
std::vector<Choice> Session::ask_in_group(ProcessGroup& group, const RowMatrix& pool, Index count,
                                          const AskHooks& hooks) {
  const int ranks = group.size();
  AskHooks timed = hooks;
  std::vector<Choice> out;
  std::vector<double> ids(static_cast<std::size_t>(count),
                          std::numeric_limits<double>::quiet_NaN());
  if (group.rank() == 0) {
    bool started = false;
    try {
      store_->exclusive([&] {
        double now = hooks.now.value_or(store_clock_now());
        group.broadcast(0, &now, 1);
        started = true;
        timed.now = now;
        std::exception_ptr failure;
        try {
          out = learner_->ask(pool, count, timed);
        } catch (...) {
          failure = std::current_exception();
        }
        bool others = true;
        for (int r = 1; r < ranks; ++r) {
          double read = 0.0;
          group.receive(r, &read, 1);
          others = others && read == kRead;
        }
        if (failure) std::rethrow_exception(failure);
        if (!others) throw std::runtime_error("another rank's ask failed: nothing was reserved");
      });
    } catch (...) {
      double failed = std::numeric_limits<double>::quiet_NaN();
      if (!started)
        group.broadcast(0, &failed, 1);
      else
        group.broadcast(0, ids.data(), ids.size());
      throw;
    }
    for (std::size_t j = 0; j < out.size(); ++j) ids[j] = static_cast<double>(out[j].trial);
    group.broadcast(0, ids.data(), ids.size());
    return out;
  }
  double now = 0.0;
  group.broadcast(0, &now, 1);
  if (std::isnan(now)) throw std::runtime_error("rank 0 could not start the ask");
  mirror_->start_ask();
  timed.now = now;
  double read = kRead;
  try {
    out = learner_->ask(pool, count, timed);
  } catch (...) {
    read = 0.0;
    group.send(0, &read, 1);
    group.broadcast(0, ids.data(), ids.size());
    throw;
  }
  group.send(0, &read, 1);
  group.broadcast(0, ids.data(), ids.size());
  if (std::isnan(ids.front()))
    throw std::runtime_error("rank 0's ask failed: nothing was reserved");
  for (std::size_t j = 0; j < out.size(); ++j) out[j].trial = static_cast<TrialId>(ids[j]);
  return out;
}

}  // namespace smoothbeta
