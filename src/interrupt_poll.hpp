// Polling interrupt.hpp's check from inside an OpenMP loop, where no exception may escape: the
// team's thread 0 (the thread that entered the loop, which holds the check) polls, and every
// thread skips its remaining iterations once it has said stop; the caller throws after the loop.
#pragma once

#include <omp.h>

#include <atomic>

#include "smoothbeta/interrupt.hpp"

namespace smoothbeta::internal {

class ParallelStop {
 public:
  // At the top of each iteration: true to skip it.
  bool skip() noexcept {
    if (omp_get_thread_num() == 0 && interrupt_requested())
      stop_.store(true, std::memory_order_relaxed);
    return stop_.load(std::memory_order_relaxed);
  }
  // After the loop, outside the parallel region.
  void throw_if_stopped() const {
    if (stop_.load(std::memory_order_relaxed)) throw Interrupted();
  }

 private:
  std::atomic<bool> stop_{false};
};

}  // namespace smoothbeta::internal
