#include "smoothbeta/store.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "smoothbeta/model.hpp"

namespace smoothbeta {

double store_clock_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

namespace {

void check_counts(const char* what, double successes, double failures) {
  if (!(std::isfinite(successes) && std::isfinite(failures) && successes >= 0.0 &&
        failures >= 0.0 && successes + failures > 0.0 && successes <= kMaxCount &&
        failures <= kMaxCount))
    throw std::invalid_argument(std::string(what) +
                                ": the counts must be >= 0, at most 2^53 (model.hpp: "
                                "kMaxCount) and sum to > 0");
}

void check_features(const char* what, const VectorXd& x, Index dims) {
  if (x.size() != dims)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(x.size()) +
                                " features, the store holds " + std::to_string(dims));
  for (Index k = 0; k < dims; ++k)
    if (!std::isfinite(x(k)))
      throw std::invalid_argument(std::string(what) + ": feature " + std::to_string(k) +
                                  " is NaN or infinite");
}

}  // namespace

struct MemoryTrialStore::State {
  TrialId next_id = 1;
  std::map<TrialId, Reservation> open;  // reserved and not told, expired ones included
  std::vector<Trial> told;              // in the order told
  std::unordered_map<TrialId, std::size_t> told_at;
  std::map<std::string, std::string> settings;
};

MemoryTrialStore::MemoryTrialStore(Index dims) : state_(std::make_unique<State>()), dims_(dims) {
  if (dims < 1) throw std::invalid_argument("MemoryTrialStore: dims must be >= 1");
}

MemoryTrialStore::MemoryTrialStore(const MemoryTrialStore& other) : dims_(other.dims_) {
  const std::lock_guard<std::recursive_mutex> lock(other.mutex_);
  state_ = std::make_unique<State>(*other.state_);
}

MemoryTrialStore::~MemoryTrialStore() = default;

std::vector<Reservation> MemoryTrialStore::reserve(const std::vector<Reservation>& candidates,
                                                   double lease_seconds) {
  if (!(std::isfinite(lease_seconds) && lease_seconds > 0.0))
    throw std::invalid_argument("reserve: the lease must be finite and > 0 seconds");
  for (const Reservation& c : candidates) check_features("reserve", c.x, dims_);
  const std::lock_guard<std::recursive_mutex> lock(mutex_);
  const double expires = store_clock_now() + lease_seconds;
  std::vector<Reservation> out;
  out.reserve(candidates.size());
  for (const Reservation& c : candidates) {
    Reservation r = c;
    r.id = state_->next_id++;
    r.expires = expires;
    state_->open.emplace(r.id, r);
    out.push_back(std::move(r));
  }
  return out;
}

RecordStatus MemoryTrialStore::record(TrialId id, double successes, double failures) {
  check_counts("record", successes, failures);
  const std::lock_guard<std::recursive_mutex> lock(mutex_);
  State& s = *state_;
  if (const auto told = s.told_at.find(id); told != s.told_at.end()) {
    const Trial& t = s.told[told->second];
    if (t.successes == successes && t.failures == failures) return RecordStatus::kAlreadyRecorded;
    throw std::invalid_argument("trial " + std::to_string(id) + " was told another outcome (" +
                                std::to_string(t.successes) + " successes, " +
                                std::to_string(t.failures) + " failures)");
  }
  const auto open = s.open.find(id);
  if (open == s.open.end())
    throw std::invalid_argument("trial " + std::to_string(id) + " was never handed out");
  s.told.push_back(Trial{id, open->second.x, successes, failures, open->second.where});
  s.told_at.emplace(id, s.told.size() - 1);
  s.open.erase(open);
  return RecordStatus::kRecorded;
}

TrialId MemoryTrialStore::append(const Trial& trial) {
  check_features("append", trial.x, dims_);
  check_counts("append", trial.successes, trial.failures);
  const std::lock_guard<std::recursive_mutex> lock(mutex_);
  State& s = *state_;
  Trial t = trial;
  t.id = s.next_id++;
  s.told.push_back(t);
  s.told_at.emplace(t.id, s.told.size() - 1);
  return t.id;
}

Index MemoryTrialStore::told_count() const {
  const std::lock_guard<std::recursive_mutex> lock(mutex_);
  return static_cast<Index>(state_->told.size());
}

std::vector<Trial> MemoryTrialStore::told(Index first) const {
  if (first < 0) throw std::invalid_argument("told: first must be >= 0");
  const std::lock_guard<std::recursive_mutex> lock(mutex_);
  const auto& all = state_->told;
  if (first >= static_cast<Index>(all.size())) return {};
  return std::vector<Trial>(all.begin() + first, all.end());
}

std::vector<Reservation> MemoryTrialStore::pending(double now) const {
  const std::lock_guard<std::recursive_mutex> lock(mutex_);
  std::vector<Reservation> out;
  for (const auto& [id, r] : state_->open)
    if (r.expires > now) out.push_back(r);
  return out;
}

std::optional<std::string> MemoryTrialStore::setting(const std::string& key) const {
  const std::lock_guard<std::recursive_mutex> lock(mutex_);
  const auto it = state_->settings.find(key);
  if (it == state_->settings.end()) return std::nullopt;
  return it->second;
}

void MemoryTrialStore::set_setting(const std::string& key, const std::string& value) {
  const std::lock_guard<std::recursive_mutex> lock(mutex_);
  state_->settings[key] = value;
}

void MemoryTrialStore::exclusive(const std::function<void()>& body) {
  const std::lock_guard<std::recursive_mutex> lock(mutex_);
  // What body may change, to put back if it throws: told trials are only ever appended, so
  // their count suffices; the open reservations and the settings are small. The id counter is
  // not put back, so that an id handed out inside a failed body is still never handed out again.
  const std::size_t told = state_->told.size();
  const std::map<TrialId, Reservation> open = state_->open;
  const std::map<std::string, std::string> settings = state_->settings;
  try {
    body();
  } catch (...) {
    State& s = *state_;
    for (std::size_t i = told; i < s.told.size(); ++i) s.told_at.erase(s.told[i].id);
    s.told.resize(told);
    s.open = open;
    s.settings = settings;
    throw;
  }
}

}  // namespace smoothbeta
