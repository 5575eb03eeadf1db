// The pools a learner (or a session's learner) has cached a posterior of, kept alive from
// Python. ActiveLearner caches a pool by its address and shape, so a pool freed while cached
// and another allocated at the same address would be taken for it: every Pool asked about is
// held here until the learner is told to forget it, in the learner's own least-recently-used
// order, and an array asked about directly is copied, asked and forgotten at once.
#pragma once

#include <algorithm>
#include <memory>
#include <vector>

#include "common.hpp"
#include "pool.hpp"
#include "smoothbeta/learner.hpp"

namespace smoothbeta::python {

class AskedPools {
 public:
  // The pool to ask with: a Pool's rows (kept), or a copy of an array (`once` set: forget it
  // after the ask).
  std::shared_ptr<const RowMatrix> rows(const py::object& pool, bool& once) {
    once = !py::isinstance<Pool>(pool);
    return once ? Pool(rows_arg(pool, "pool")).rows : pool.cast<const Pool&>().rows;
  }
  // After the learner used `rows`: most recently used last; beyond `limit`, the oldest is
  // forgotten by the learner and released.
  void used(const std::shared_ptr<const RowMatrix>& rows, bool once, ActiveLearner& learner) {
    if (once) {
      learner.forget_pool(*rows);
      return;
    }
    const auto it = std::find(held_.begin(), held_.end(), rows);
    if (it != held_.end()) held_.erase(it);
    held_.push_back(rows);
    while (held_.size() > learner.options().max_cached_pools) {
      learner.forget_pool(*held_.front());
      held_.erase(held_.begin());
    }
  }

 private:
  std::vector<std::shared_ptr<const RowMatrix>> held_;
};

// AskHooks from Python: `where` (a callable of the pool row giving the reservation's JSON
// text, or None).
inline AskHooks ask_hooks(const py::object& where) {
  AskHooks hooks;
  if (!where.is_none()) {
    auto held = std::shared_ptr<py::object>(new py::object(where), [](py::object* p) {
      py::gil_scoped_acquire acquire;
      delete p;
    });
    hooks.where = [held](Index i) {
      py::gil_scoped_acquire acquire;
      return (*held)(i).cast<std::string>();
    };
  }
  return hooks;
}

}  // namespace smoothbeta::python
