// The mean and the standard deviation (over n, not n - 1) of one column of a matrix of trials,
// in a fixed order of additions: the leave-one-out loss (loo_loss.cpp) and the adaptive prior's
// regression (prior_mean.cpp) both standardise their features this way, so their results do not
// depend on how a library would block the sums.
#pragma once

#include <cmath>

#include "smoothbeta/kernel.hpp"

namespace smoothbeta::internal {

struct ColumnSpread {
  double mean = 0.0;
  double sd = 0.0;  // 0 for a constant column
};

inline ColumnSpread column_spread(const Eigen::Ref<const RowMatrix>& x, Index column) {
  const Index n = x.rows();
  double sum = 0.0;
  for (Index i = 0; i < n; ++i) sum += x(i, column);
  ColumnSpread s;
  s.mean = sum / static_cast<double>(n);
  double square = 0.0;
  for (Index i = 0; i < n; ++i) square += (x(i, column) - s.mean) * (x(i, column) - s.mean);
  s.sd = std::sqrt(square / static_cast<double>(n));
  return s;
}

}  // namespace smoothbeta::internal
