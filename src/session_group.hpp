// Private to the library: what a session's learner runs over on a rank other than 0 of a
// process group (parallel.hpp; issue 14, item 4), so that every rank can compute the same ask
// while rank 0 alone writes.
//
// Reads go to the session's store, which rank 0 holds under its write lock while the ranks
// read it (Session::ask), so every rank sees the same trials, reservations and settings. Writes
// stay in this rank: the settings a relearning stores (rank 0 stores the same values) until the
// next ask, reservations as numbers of its own (rank 0's are the ones kept). Trials are told to
// rank 0 alone: record and append are a std::logic_error.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "smoothbeta/store.hpp"

namespace smoothbeta::internal {

class RankMirrorStore : public TrialStore {
 public:
  explicit RankMirrorStore(std::shared_ptr<TrialStore> base);

  // Forgets what this rank wrote: rank 0 has written the same into the store since.
  void start_ask();

  Index dims() const override;
  std::vector<Reservation> reserve(const std::vector<Reservation>& candidates,
                                   double lease_seconds) override;
  RecordStatus record(TrialId id, double successes, double failures) override;
  TrialId append(const Trial& trial) override;
  Index told_count() const override;
  std::vector<Trial> told(Index first = 0) const override;
  std::vector<Reservation> pending(double now) const override;
  std::optional<std::string> setting(const std::string& key) const override;
  void set_setting(const std::string& key, const std::string& value) override;
  // Runs body: the lock is rank 0's.
  void exclusive(const std::function<void()>& body) override;

 private:
  std::shared_ptr<TrialStore> base_;
  std::map<std::string, std::string> written_;
  TrialId next_id_ = -1;  // ids of this rank's reservations: negative, never the store's
};

}  // namespace smoothbeta::internal
