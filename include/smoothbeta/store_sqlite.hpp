// Trials in an SQLite file (Debian's libsqlite3): a TrialStore (store.hpp) that survives the
// process, a power cut and other processes using the same file at once. Paper Sec. 6: a real
// grasp costs minutes of a robot's time, so a trial acknowledged once is never lost.
//
// Durability and sharing: the file runs in WAL journal mode with synchronous=FULL, so every
// write is on disk (fsync) before the call returns; every write is one transaction begun with
// BEGIN IMMEDIATE (the database's write lock), and a process that finds the lock held waits up
// to SqliteStoreOptions::busy_timeout_seconds. Processes take turns: one that has just written
// lets a process already waiting go first (through locks on a small file "<path>-wait" beside
// the database, removed when the last connection closes), so a process writing in a tight loop
// cannot starve the others. Ids come from an AUTOINCREMENT key, so an id is
// never handed out twice, whichever process asks and whatever was rolled back.
//
// The file is recognised before use: PRAGMA application_id says it is a smoothbeta session,
// PRAGMA user_version holds the schema version, and a quick check looks for damage. Opening
// refuses, with a FileError that names the file and says which, a missing file, a file that is
// not SQLite, an SQLite database that is not a session, one of a newer schema, a corrupt one,
// and a read-only file when writes are wanted (a file with no write permission bit counts as
// read-only also for root, who could otherwise write it).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "smoothbeta/store.hpp"

namespace smoothbeta {

namespace detail {
struct SqliteConnection;  // the open sqlite3 handle (store_sqlite.cpp)
}  // namespace detail

// 'SMBS' as a big-endian word: what PRAGMA application_id holds in every session file.
inline constexpr std::int32_t kSqliteApplicationId = 0x534D4253;
// The schema this version writes and the newest it reads (PRAGMA user_version).
inline constexpr int kSqliteSchemaVersion = 1;

struct SqliteStoreOptions {
  // How long a write waits for another process's transaction to end before it fails (> 0).
  double busy_timeout_seconds = 60.0;
  // After each write, how long at most to wait for a process that was waiting for the lock to
  // take it, before this one goes on (>= 0; 0 switches the turn-taking off for this process).
  double yield_seconds = 0.1;
  // Opened for reading only: every write throws FileError (for status and export).
  bool read_only = false;

  void validate() const;  // std::invalid_argument naming the bad option
};

class SqliteTrialStore : public TrialStore {
 public:
  // A new store of `dims` features (>= 1) in a new file; refuses (FileError) if `path` exists.
  static std::unique_ptr<SqliteTrialStore> create(const std::string& path, Index dims,
                                                  const SqliteStoreOptions& options = {});
  // An existing store; refuses a missing file and the cases above (FileError).
  static std::unique_ptr<SqliteTrialStore> open(const std::string& path,
                                                const SqliteStoreOptions& options = {});
  ~SqliteTrialStore() override;
  SqliteTrialStore(const SqliteTrialStore&) = delete;
  SqliteTrialStore& operator=(const SqliteTrialStore&) = delete;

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
  // One BEGIN IMMEDIATE transaction; calls inside it, and nested exclusive() calls, join it (a
  // nested call that throws undoes only its own part, through a savepoint).
  void exclusive(const std::function<void()>& body) override;

  const std::string& path() const noexcept { return path_; }
  // Whether another connection waits for the database's write lock right now.
  bool others_waiting() const;

 private:
  using Db = detail::SqliteConnection;
  SqliteTrialStore(std::string path, std::unique_ptr<Db> db, Index dims,
                   const SqliteStoreOptions& options);
  // Runs `body` as one atomic write: a transaction, or a savepoint inside the current one.
  void write(const char* what, const std::function<void()>& body);

  std::string path_;
  std::unique_ptr<Db> db_;
  Index dims_;
  double yield_seconds_;
  int depth_ = 0;  // transactions and savepoints open
  mutable std::recursive_mutex mutex_;
};

}  // namespace smoothbeta
