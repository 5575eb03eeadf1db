// Private to the library: the last step of a start of the precision search (bandwidth.cpp),
// on its own so that it is tested on its own (tests/bandwidth_test.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "smoothbeta/kernel.hpp"

namespace smoothbeta::internal {

// A precision that L-BFGS left at a tiny positive value, where the best is the bound 0, is set
// to exactly 0 if that does not raise the loss: Sec. 3.3's positivity constraint is then active,
// the feature is switched off, and prediction skips it. "Tiny" is at most this fraction of the
// largest precision, far below any precision that changes a prediction.
inline constexpr double kSnapFraction = 1e-6;

// Snaps the free precisions of `v` (indices `free`) whose lower bound is 0 and that are
// positive and at most kSnapFraction of v's largest, if `loss` of the snapped vector is no
// more than `value` (+1e-12 relative); then updates v and value. Returns the number of loss
// evaluations (0 or 1).
inline int snap_to_zero(VectorXd& v, double& value, const VectorXd& lower,
                        const std::vector<Index>& free,
                        const std::function<double(const VectorXd&)>& loss) {
  const double vmax = v.maxCoeff();
  VectorXd snapped = v;
  bool changed = false;
  for (const Index k : free) {
    if (lower(k) == 0.0 && snapped(k) > 0.0 && snapped(k) <= kSnapFraction * vmax) {
      snapped(k) = 0.0;
      changed = true;
    }
  }
  if (!changed) return 0;
  const double snapped_value = loss(snapped);
  if (snapped_value <= value + 1e-12 * std::abs(value)) {
    v = snapped;
    value = std::min(value, snapped_value);
  }
  return 1;
}

}  // namespace smoothbeta::internal
