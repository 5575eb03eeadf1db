// smoothbeta.Session from C++: the Session with the pools its asks cached, and a close() that
// ends it before the Python object goes (a with-block, or another process waiting for the
// file). Binding files that take a session (vision's ask_image) take a SessionHandle& and use
// get().
#pragma once

#include <optional>

#include "asked_pools.hpp"
#include "smoothbeta/session.hpp"

namespace smoothbeta::python {

// The SQLite options the store and session bindings take as keywords (validated).
inline SqliteStoreOptions sqlite_options(bool read_only, double busy_timeout_seconds,
                                         double yield_seconds) {
  SqliteStoreOptions o;
  o.read_only = read_only;
  o.busy_timeout_seconds = busy_timeout_seconds;
  o.yield_seconds = yield_seconds;
  o.validate();
  return o;
}

// Their keyword arguments, with SqliteStoreOptions' defaults.
#define SMOOTHBETA_SQLITE_ARGS                                                     \
  py::arg("busy_timeout_seconds") = SqliteStoreOptions{}.busy_timeout_seconds, \
      py::arg("yield_seconds") = SqliteStoreOptions{}.yield_seconds

struct SessionHandle {
  explicit SessionHandle(Session s) : session(std::move(s)) {}
  Session& get() {
    if (!session) throw std::invalid_argument("the session is closed");
    return *session;
  }
  std::optional<Session> session;
  AskedPools pools;
};

}  // namespace smoothbeta::python
