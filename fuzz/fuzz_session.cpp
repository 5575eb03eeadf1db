// Opening a session database (SQLite, session.hpp) from bytes that may be anything: writable
// and read-only, then what a user runs first on it, `session status` and `session export`.
#include <unistd.h>

#include "fuzz_util.hpp"
#include "smoothbeta/session.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace smoothbeta;
  static const bool limited = (fuzz::use_small_limits(), true);
  (void)limited;
  for (const bool read_only : {true, false}) {
    // A fresh file each time: a journal left by the previous input must not be replayed.
    const std::string path = fuzz::scratch_dir() + "/session.db";
    for (const char* suffix : {"-wal", "-shm", "-journal"}) ::unlink((path + suffix).c_str());
    fuzz::write_input("session.db", data, size);
    fuzz::expect_own_errors([&] {
      SqliteStoreOptions options;
      options.read_only = read_only;
      options.busy_timeout_seconds = 1.0;
      Session session = Session::open(path, options);
      session.status();
      session.export_trials(fuzz::scratch_dir() + "/trials.csv");
    });
  }
  return 0;
}
