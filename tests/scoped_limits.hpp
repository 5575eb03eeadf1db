// For the tests that lower the input limits (limits.hpp): the process-wide limits are put back
// to their defaults at the end of the scope, also when an assertion leaves the test early, so
// that no later test runs under them.
#pragma once

#include "smoothbeta/limits.hpp"

namespace smoothbeta::testing {

struct ScopedInputLimits {
  explicit ScopedInputLimits(const InputLimits& limits) { set_input_limits(limits); }
  ~ScopedInputLimits() { set_input_limits(InputLimits{}); }
  ScopedInputLimits(const ScopedInputLimits&) = delete;
  ScopedInputLimits& operator=(const ScopedInputLimits&) = delete;
};

}  // namespace smoothbeta::testing
