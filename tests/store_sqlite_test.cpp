// SqliteTrialStore: the contract every store keeps (store_contract.hpp), and what only a file
// promises: the trials survive the process, other processes share the file without ever getting
// the same id, a failed step is undone, and a file that is not a usable session is refused with
// a message that says why.
#include "smoothbeta/store_sqlite.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"
#include "store_contract.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing_contract::candidate;
using testing_contract::trial_at;

struct SqliteFactory {
  std::string dir = testing::temp_dir("store_sqlite_contract");
  int made = 0;
  std::shared_ptr<TrialStore> make(Index dims) {
    return SqliteTrialStore::create(dir + "/s" + std::to_string(made++) + ".db", dims);
  }
};

}  // namespace
}  // namespace smoothbeta

// clang warns where the macro's optional last argument is left out, as GoogleTest shows it.
#if defined(__clang__)
#pragma clang diagnostic ignored "-Wgnu-zero-variadic-macro-arguments"
#endif
INSTANTIATE_TYPED_TEST_SUITE_P(Sqlite, StoreContract, ::testing::Types<smoothbeta::SqliteFactory>);

namespace smoothbeta {
namespace {

// Runs raw SQL on a file through SQLite itself, as another program would.
void run_sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  const std::string text = message != nullptr ? message : "";
  sqlite3_free(message);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << text;
}

// The FileError message that opening `path` gives (empty if it opens).
std::string open_error(const std::string& path, const SqliteStoreOptions& options = {}) {
  try {
    SqliteTrialStore::open(path, options);
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    return e.what();
  }
  return "";
}

// A closed session of 2 features holding `trials` told trials.
std::string session_with(const std::string& name, int trials) {
  const std::string path = testing::temp_dir("store_sqlite") + "/" + name;
  auto store = SqliteTrialStore::create(path, 2);
  for (int i = 0; i < trials; ++i) store->append(trial_at(i, -i, i % 2, 1 - i % 2));
  return path;
}

TEST(SqliteTrialStore, ReopenedHoldsTrialsReservationsAndSettings) {
  const std::string path = testing::temp_dir("store_sqlite") + "/reopen.db";
  TrialId reserved = 0;
  TrialId appended = 0;
  {
    auto store = SqliteTrialStore::create(path, 2);
    reserved = store->reserve({candidate(1, 2, "r", 0.75)}, 1000.0)[0].id;
    appended = store->append(trial_at(0.1, 0.2, 1, 0, "free"));
    store->set_setting("key", "value");
  }
  auto store = SqliteTrialStore::open(path);
  EXPECT_EQ(store->dims(), 2);
  ASSERT_EQ(store->told_count(), 1);
  EXPECT_EQ(store->told()[0].id, appended);
  EXPECT_EQ(store->told()[0].x(1), 0.2);
  EXPECT_EQ(store->setting("key").value(), "value");
  const auto pending = store->pending(store_clock_now());
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].id, reserved);
  EXPECT_EQ(pending[0].score, 0.75);
  EXPECT_EQ(store->record(reserved, 0, 1), RecordStatus::kRecorded);
  // New ids follow every id ever handed out.
  EXPECT_GT(store->reserve({candidate(0, 0, "", 0)}, 1.0)[0].id, std::max(reserved, appended));
}

TEST(SqliteTrialStore, CreateNeverOverwritesAndOpenNeedsAFile) {
  const std::string dir = testing::temp_dir("store_sqlite");
  write_file_atomic(dir + "/precious", "keep me");
  EXPECT_THROW(SqliteTrialStore::create(dir + "/precious", 2), FileError);
  EXPECT_EQ(read_file(dir + "/precious"), "keep me");
  EXPECT_NE(open_error(dir + "/missing.db").find("no such session database"), std::string::npos);
  EXPECT_THROW(SqliteTrialStore::create(dir + "/x.db", 0), std::invalid_argument);
}

TEST(SqliteTrialStore, RefusesAFileThatIsNotSqlite) {
  const std::string dir = testing::temp_dir("store_sqlite");
  write_file_atomic(dir + "/text.db", "successes,failures\n1,0\n");
  EXPECT_NE(open_error(dir + "/text.db").find("not an SQLite database"), std::string::npos);
  write_file_atomic(dir + "/empty.db", "");
  EXPECT_NE(open_error(dir + "/empty.db").find("empty file"), std::string::npos);
}

TEST(SqliteTrialStore, RefusesAForeignSqliteDatabase) {
  const std::string path = testing::temp_dir("store_sqlite") + "/foreign.db";
  run_sql(path, "CREATE TABLE trials(id INTEGER); INSERT INTO trials VALUES (1);");
  const std::string message = open_error(path);
  EXPECT_NE(message.find("not a smoothbeta session"), std::string::npos) << message;
}

TEST(SqliteTrialStore, RefusesANewerSchema) {
  const std::string path = session_with("newer.db", 3);
  run_sql(path, "PRAGMA user_version = " + std::to_string(kSqliteSchemaVersion + 1));
  const std::string message = open_error(path);
  EXPECT_NE(message.find("newer smoothbeta"), std::string::npos) << message;
  EXPECT_NE(message.find("schema version " + std::to_string(kSqliteSchemaVersion + 1)),
            std::string::npos)
      << message;
}

TEST(SqliteTrialStore, RefusesCorruptBytes) {
  // Enough trials to fill several pages, then every page but the first (the schema) gets an
  // invalid b-tree page type: the quick check at opening must notice.
  const std::string path = session_with("corrupt.db", 400);
  std::string bytes = read_file(path);
  const std::size_t page = 4096;
  ASSERT_GT(bytes.size(), 3 * page);
  for (std::size_t at = page; at < bytes.size(); at += page) bytes[at] = '\x42';
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  const std::string message = open_error(path);
  EXPECT_NE(message.find("corrupt"), std::string::npos) << message;
}

TEST(SqliteTrialStore, ReadOnlyFileRefusedForWritingEvenForRoot) {
  const std::string path = session_with("readonly.db", 2);
  ASSERT_EQ(::chmod(path.c_str(), 0444), 0);
  EXPECT_NE(open_error(path).find("read-only"), std::string::npos);
  SqliteStoreOptions reading;
  reading.read_only = true;
  auto store = SqliteTrialStore::open(path, reading);
  EXPECT_EQ(store->told_count(), 2);
  EXPECT_THROW(store->append(trial_at(0, 0, 1, 0)), FileError);
  EXPECT_THROW(store->set_setting("k", "v"), FileError);
  EXPECT_EQ(store->told_count(), 2);
}

TEST(SqliteTrialStore, AFailedExclusiveBodyIsUndone) {
  auto store = SqliteTrialStore::create(testing::temp_dir("store_sqlite") + "/undo.db", 2);
  store->append(trial_at(0, 0, 1, 0));
  EXPECT_THROW(store->exclusive([&] {
    store->append(trial_at(1, 1, 1, 0));
    store->reserve({candidate(2, 2, "", 0)}, 10.0);
    store->set_setting("k", "v");
    throw std::runtime_error("robot fell over");
  }),
               std::runtime_error);
  EXPECT_EQ(store->told_count(), 1);
  EXPECT_TRUE(store->pending(0.0).empty());
  EXPECT_FALSE(store->setting("k").has_value());
  // A nested body that throws undoes only its own writes.
  store->exclusive([&] {
    store->append(trial_at(1, 1, 1, 0));
    EXPECT_THROW(store->exclusive([&] {
      store->append(trial_at(2, 2, 1, 0));
      throw std::runtime_error("inner");
    }),
                 std::runtime_error);
  });
  ASSERT_EQ(store->told_count(), 2);
  EXPECT_EQ(store->told()[1].x(0), 1.0);
}

// Two processes reserve 1,000 times each, at the same time, on one file: no id twice.
TEST(SqliteTrialStore, TwoProcessesNeverGetTheSameId) {
  const std::string dir = testing::temp_dir("store_sqlite");
  const std::string path = dir + "/shared.db";
  SqliteTrialStore::create(path, 2);
  constexpr int kEach = 1000;
  int go[2];
  ASSERT_EQ(::pipe(go), 0);
  std::vector<pid_t> children;
  for (int c = 0; c < 2; ++c) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int status = 0;
      try {
        char byte = 0;
        ::close(go[1]);
        if (::read(go[0], &byte, 1) != 1) ::_exit(3);  // wait until both exist
        auto store = SqliteTrialStore::open(path);
        std::ofstream ids(dir + "/ids" + std::to_string(c));
        for (int i = 0; i < kEach; ++i)
          ids << store->reserve({candidate(c, i, "", 0)}, 100.0)[0].id << "\n";
        if (!ids.flush()) status = 4;
      } catch (...) {
        status = 5;
      }
      ::_exit(status);
    }
    children.push_back(pid);
  }
  ::close(go[0]);
  const char bytes[2] = {1, 1};
  ASSERT_EQ(::write(go[1], bytes, 2), 2);  // both start at once
  ::close(go[1]);
  for (const pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0);
  }
  std::set<TrialId> all;
  for (int c = 0; c < 2; ++c) {
    std::ifstream in(dir + "/ids" + std::to_string(c));
    TrialId id = 0;
    int count = 0;
    while (in >> id) {
      all.insert(id);
      ++count;
    }
    EXPECT_EQ(count, kEach);
  }
  EXPECT_EQ(all.size(), 2u * kEach) << "an id was handed out twice";
  EXPECT_EQ(SqliteTrialStore::open(path)->pending(0.0).size(), 2u * kEach);
}

TEST(SqliteTrialStore, AnotherConnectionSeesEveryCommittedTrial) {
  const std::string path = testing::temp_dir("store_sqlite") + "/two.db";
  auto writer = SqliteTrialStore::create(path, 2);
  auto reader = SqliteTrialStore::open(path);
  const auto id = writer->reserve({candidate(1, 2, "x", 0)}, 10.0)[0].id;
  EXPECT_EQ(reader->pending(0.0).size(), 1u);
  // The reader may tell what the writer handed out; the writer sees it.
  EXPECT_EQ(reader->record(id, 1, 0), RecordStatus::kRecorded);
  EXPECT_EQ(writer->record(id, 1, 0), RecordStatus::kAlreadyRecorded);
  EXPECT_THROW(writer->record(id, 0, 1), std::invalid_argument);
  EXPECT_EQ(writer->told_count(), 1);
}

// A connection that has just written lets one that was already waiting go first, instead of
// taking the lock straight back (the starvation write_turns.hpp describes). The first writer's
// bound is long, so the order does not depend on timing: without the turn-taking its second step
// would begin at once and come first.
TEST(SqliteTrialStore, AWriterLetsAWaitingWriterGoFirst) {
  const std::string path = testing::temp_dir("store_sqlite") + "/turns.db";
  SqliteStoreOptions patient;
  patient.yield_seconds = 600.0;
  auto first = SqliteTrialStore::create(path, 2, patient);
  auto second = SqliteTrialStore::open(path);
  std::mutex mutex;
  std::vector<std::string> order;
  const auto note = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex);
    order.push_back(what);
  };
  std::atomic<bool> first_inside{false};
  std::thread other([&] {
    while (!first_inside) std::this_thread::yield();
    second->exclusive([&] { note("second"); });
  });
  first->exclusive([&] {
    first_inside = true;
    while (!first->others_waiting()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    note("first");
  });
  first->exclusive([&] { note("first again"); });
  other.join();
  EXPECT_EQ(order, (std::vector<std::string>{"first", "second", "first again"}));
  EXPECT_FALSE(first->others_waiting());
}

// The waiting file is shared by every connection and removed by the last one to close; a
// process that dies while waiting (its locks go with it) holds nobody up.
TEST(SqliteTrialStore, TheWaitingFileGoesWithTheLastConnection) {
  const std::string path = testing::temp_dir("store_sqlite") + "/wait.db";
  struct stat st {};
  {
    auto a = SqliteTrialStore::create(path, 2);
    auto b = SqliteTrialStore::open(path);
    ASSERT_EQ(::stat((path + "-wait").c_str(), &st), 0);
    a.reset();
    EXPECT_EQ(::stat((path + "-wait").c_str(), &st), 0) << "removed while b has it open";
    auto reader = SqliteTrialStore::open(path, [] {
      SqliteStoreOptions o;
      o.read_only = true;
      return o;
    }());
    EXPECT_FALSE(reader->others_waiting());
  }
  EXPECT_NE(::stat((path + "-wait").c_str(), &st), 0) << "left behind by the last connection";

  // A child takes the waiting lock as a waiter would and is killed; nobody waits afterwards.
  auto store = SqliteTrialStore::open(path);
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open((path + "-wait").c_str(), O_RDWR);
    struct flock lock {};
    lock.l_type = F_RDLCK;
    lock.l_whence = SEEK_SET;
    lock.l_start = 0;
    lock.l_len = 1;
    const char ok = (fd >= 0 && ::fcntl(fd, F_OFD_SETLK, &lock) == 0) ? 'y' : 'n';
    if (::write(ready[1], &ok, 1) != 1) ::_exit(1);
    ::pause();
    ::_exit(0);
  }
  char ok = 0;
  ASSERT_EQ(::read(ready[0], &ok, 1), 1);
  ASSERT_EQ(ok, 'y');
  EXPECT_TRUE(store->others_waiting());
  ::kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_FALSE(store->others_waiting());
  ::close(ready[0]);
  ::close(ready[1]);
}

}  // namespace
}  // namespace smoothbeta
