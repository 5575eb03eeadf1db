// Private to the library: the leave-one-out objective of Sec. 3.3 on standardised features,
// shared by loo_loss() (feature units, for users and tests) and the bandwidth search.
//
// Features are standardised (z = (x - mean) / sd) so that one precision scale suits every
// feature; a precision v in standardised units is w = v / sd^2 in feature units. Features with
// zero spread never change a kernel, so their gradient is exactly 0.
#pragma once

#include <vector>

#include "kernel_internal.hpp"
#include "smoothbeta/loo_loss.hpp"

namespace smoothbeta::internal {

struct TrialLanes;

class LooProblem {
 public:
  // binary: the engine is a beta model, whose least-squares loss is Eq. 10 on the success
  // class only (half the class-summed loss of the two-class Dirichlet model).
  LooProblem(const SmoothedDirichlet& engine, Loss loss, bool binary);

  Index dims() const noexcept { return spread_.size(); }
  Index size() const noexcept { return counts_.rows(); }
  const VectorXd& spread() const noexcept { return spread_; }

  // Mean loss at standardised precisions v (>= 0); if gradient != nullptr, also d loss / d v.
  double evaluate(const VectorXd& v, VectorXd* gradient) const;

  // Conversions between feature units (w) and standardised units (v = w * sd^2).
  VectorXd to_standard(const VectorXd& w) const;
  VectorXd to_feature_units(const VectorXd& v) const;

 private:
  struct TileResult;
  void evaluate_tile(Index r0, Index rn, const TrialLanes& lanes, bool with_gradient,
                     TileResult& out) const;
  // Loss of row i given its leave-one-out parameters a (size M); fills d loss / d a.
  double row_loss(Index i, const double* a, double* partial) const;

  Loss loss_;
  bool binary_;
  RowMatrix counts_;  // n x M
  VectorXd prior_;
  VectorXd spread_;           // sd of each feature over the trials
  VectorXd log_coefficient_;  // per row: log of the multinomial coefficient (pseudo-likelihood)
  // The same in the padded layouts of the fixed-order sums (loo_loss.cpp): n_padded_ and
  // d_padded_ are n and d rounded up to a whole number of lanes, the padding zeros.
  Index n_padded_ = 0, d_padded_ = 0;
  std::vector<double> xs_padded_;  // standardised trials, n x d_padded_ (0 in zero-spread
                                   // columns and in the padding)
  std::vector<double> counts_t_;   // M x n_padded_
};

}  // namespace smoothbeta::internal
