// Turn-taking for a session database's write lock between processes (internal to
// store_sqlite.cpp).
//
// Why: SQLite's own busy handler polls, sleeping up to 100 ms between tries. A process that
// commits and begins its next transaction at once (a robot loop asking again, a script telling
// many trials) takes the lock back within microseconds, so a second process that only looks
// every 100 ms may never find it free and gives up after the busy timeout. Measured: under the
// sanitizer build, two processes asking in a loop starved one of them for over 60 s.
//
// How: a small file beside the database, "<database>-wait", carries Linux open-file-description
// locks (F_OFD_SETLK), which the kernel drops when a process dies, so a crash never leaves a
// turn held. A connection that finds the database locked takes a shared lock on byte 0 while it
// waits; a connection that has just committed looks for such a lock and, if it finds one, waits
// (up to a bound) until the waiter has begun its transaction before it goes on. The database's
// own lock still decides who writes: these locks only order the attempts, so a missing or
// unusable file (a read-only folder, a filesystem without OFD locks) costs fairness, never
// correctness. Every open connection also holds a shared lock on byte 1, so the last one to
// close can tell it is the last and remove the file.
#pragma once

#include <string>

namespace smoothbeta::internal {

class WriteTurns {
 public:
  // Opens (creating if needed) "<database_path>-wait"; without it every call does nothing.
  explicit WriteTurns(const std::string& database_path);
  ~WriteTurns();  // leaves, and removes the file if no other connection has it open
  WriteTurns(const WriteTurns&) = delete;
  WriteTurns& operator=(const WriteTurns&) = delete;

  bool usable() const noexcept { return fd_ >= 0; }
  // This connection waits for the database lock from now on / no longer waits (both repeatable).
  void start_waiting() noexcept;
  void stop_waiting() noexcept;
  // Whether another connection waits for the lock now.
  bool others_waiting() const noexcept;
  // After a commit: while another connection waits, sleep in short steps, for at most
  // `max_seconds` in all (a waiter that stopped or died holds nobody up for longer).
  void let_waiters_in(double max_seconds) const noexcept;

 private:
  std::string path_;
  int fd_ = -1;
  bool waiting_ = false;
};

}  // namespace smoothbeta::internal
