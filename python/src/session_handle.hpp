// smoothbeta.Session from C++: the Session with the pools its asks cached, and a close() that
// ends it before the Python object goes (a with-block, or another process waiting for the
// file). Binding files that take a session (vision's ask_image) take a SessionHandle& and use
// get().
#pragma once

#include <optional>

#include "asked_pools.hpp"
#include "smoothbeta/session.hpp"

namespace smoothbeta::python {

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
