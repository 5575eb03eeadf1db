#include "smoothbeta/interrupt.hpp"

#include <chrono>

namespace smoothbeta {
namespace {

using Clock = std::chrono::steady_clock;

// The check of this thread's innermost scope, its last poll, and whether it has said stop.
struct ThreadState {
  const InterruptCheck* check = nullptr;
  Clock::time_point last_poll{};
  bool stopped = false;
};
thread_local ThreadState state;

}  // namespace

InterruptScope::InterruptScope(InterruptCheck check)
    : check_(std::move(check)), previous_(state.check) {
  state.check = check_ ? &check_ : nullptr;
  state.last_poll = Clock::time_point{};
  state.stopped = false;
}

InterruptScope::~InterruptScope() {
  state.check = previous_;
  // The enclosing scope polls afresh; a stop said to the inner one was its own.
  state.last_poll = Clock::time_point{};
  state.stopped = false;
}

bool interrupt_requested() noexcept {
  if (state.check == nullptr) return false;
  if (state.stopped) return true;
  const Clock::time_point now = Clock::now();
  if (now - state.last_poll < std::chrono::duration<double>(kInterruptPollSeconds)) return false;
  state.last_poll = now;
  try {
    state.stopped = (*state.check)();
  } catch (...) {
    state.stopped = true;
  }
  return state.stopped;
}

void throw_if_interrupted() {
  if (interrupt_requested()) throw Interrupted();
}

}  // namespace smoothbeta
