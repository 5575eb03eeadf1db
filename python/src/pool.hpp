// A pool of candidates owned on the C++ side, for the calls that keep a pointer to their pool
// between calls (PoolCache, and the learner's and session's asks, which cache a pool's
// posterior by its address): smoothbeta.Pool. Its rows are copied once from the array it is
// made from and never change, so a cache of it stays right for the pool's life.
#pragma once

#include <memory>

#include "common.hpp"
#include "smoothbeta/active.hpp"

namespace smoothbeta::python {

struct Pool {
  explicit Pool(const Rows& rows) : rows(std::make_shared<const RowMatrix>(rows.view())) {}
  std::shared_ptr<const RowMatrix> rows;
};

// A PoolCache with its own reference to its pool, so that the pool outlives it.
struct OwnedPoolCache {
  OwnedPoolCache(const SmoothedBeta& model, std::shared_ptr<const RowMatrix> p)
      : pool(std::move(p)), cache(model, *pool) {}
  std::shared_ptr<const RowMatrix> pool;
  PoolCache cache;
};

// "greedy" or "top" (ValueError otherwise): how a batch of several candidates is chosen.
BatchMode batch_arg(const std::string& name);

}  // namespace smoothbeta::python
