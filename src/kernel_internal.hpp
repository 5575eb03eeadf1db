// Private to the library: the trial set in the scaled, centred coordinates the tiled kernel
// arithmetic works in, shared by the posterior sums (kernel.cpp) and the leave-one-out losses
// (loo_loss.cpp).
#pragma once

#include <vector>

#include "fast_exp.hpp"
#include "smoothbeta/kernel.hpp"

namespace smoothbeta::internal {

struct ScaledTrials {
  // Only the active features (w_k > 0) are kept: z_ij = sqrt(w_k) (x_ik - c_k), k = active[j].
  ScaledTrials(const Eigen::Ref<const RowMatrix>& trials, const VectorXd& precision);

  // Projects rows [first, first + count) of `points` into zq (count x active) and fills
  // half_norm_q = |zq_r|^2 / 2. Returns the first row index with a non-finite value in an active
  // feature, or -1 if all are finite.
  Index project(const Eigen::Ref<const RowMatrix>& points, Index first, Index count, RowMatrix& zq,
                VectorXd& half_norm_q) const;

  std::vector<Index> active;
  VectorXd scale;      // sqrt(w_k) of the active features
  VectorXd center;     // mean of each active feature over the trials
  RowMatrix z;         // n x active
  VectorXd half_norm;  // |z_i|^2 / 2
};

// Where weighted_sums writes: the value of query r, column j goes to column[j][r * stride],
// plus offset[j] if offsets are given (the prior, so that a posterior needs no second pass).
struct OutputColumns {
  std::vector<double*> column;
  Index stride = 1;
  std::vector<double> offset;
};

// kernel_weighted_sums (kernel.hpp) into caller-provided storage: a posterior is written
// straight into the arrays it is returned in, without a temporary m x M matrix.
void weighted_sums(const Eigen::Ref<const RowMatrix>& queries,
                   const Eigen::Ref<const RowMatrix>& trials,
                   const Eigen::Ref<const RowMatrix>& weights, const VectorXd& precision,
                   const KernelSumOptions& options, const OutputColumns& out);

}  // namespace smoothbeta::internal
