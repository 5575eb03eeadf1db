// Stopping a long computation from outside: Ctrl-C in Python (python/), a robot's supervisor, a
// user interface's cancel button. The caller installs a check for its thread; the long
// computations poll it at safe points and, when it says stop, throw Interrupted.
//
// Where the check is polled (at most every kInterruptPollSeconds, from the calling thread, also
// while OpenMP threads work for it): before every loss evaluation of the precision search and
// between the row tiles of each evaluation (bandwidth.hpp, loo_loss.hpp), between query tiles of
// the kernel sums (a posterior, kernel.hpp), between image rows of the descriptor bank's passes
// (vision/filter_bank.hpp), between the steps of an experiment, between the grid points of a
// ground truth and the views of a view set (sim/). An interrupted call changes nothing it was
// given: learn_precision sets a model's precisions only once its search is done, a session's ask
// rolls back its transaction, and an interrupted ground truth is not cached.
//
// Without a check installed (the command line, most C++ programs) polling costs one
// thread-local read.
#pragma once

#include <functional>
#include <stdexcept>

namespace smoothbeta {

// What an interrupted computation throws.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

// Returns true to stop. Called on the thread that installed it, never concurrently with itself.
// If it throws, the computation stops as if it had returned true.
using InterruptCheck = std::function<bool()>;

// The check is called at most this often (seconds), however often the computations poll.
inline constexpr double kInterruptPollSeconds = 0.01;

// Installs `check` for the calling thread for the scope's life; an enclosing scope's check comes
// back when it ends. Not movable: it belongs to one thread's stack.
class InterruptScope {
 public:
  explicit InterruptScope(InterruptCheck check);
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  InterruptCheck check_;
  const InterruptCheck* previous_;
};

// Whether the calling thread's check says stop (false without one). Rate-limited as said above;
// once it has said stop, it says so on every later poll within the same scope. Never throws.
bool interrupt_requested() noexcept;
// Throws Interrupted if interrupt_requested().
void throw_if_interrupted();

}  // namespace smoothbeta
