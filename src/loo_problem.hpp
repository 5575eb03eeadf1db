// Private to the library: the leave-one-out objective of Sec. 3.3 on standardised features,
// shared by loo_loss() (feature units, for users and tests) and the bandwidth search.
//
// Features are standardised (z = (x - mean) / sd) so that one precision scale suits every
// feature; a precision v in standardised units is w = v / sd^2 in feature units. Features with
// zero spread never change a kernel, so their gradient is exactly 0.
#pragma once

#include <memory>
#include <vector>

#include "kernel_internal.hpp"
#include "smoothbeta/loo_loss.hpp"

namespace smoothbeta::internal {

struct TrialLanes;

// The prior and the count weight an evaluation uses (issue 15): row i's leave-one-out
// parameters are a_ic = prior_ic + weight * sum_{j != i} k_ij y_jc (Eq. 7 with every trial's
// counts scaled by `weight`), prior_ic = prior_c, or with row means (the adaptive prior)
// strength * row_mean(i, c).
struct PriorTerms {
  VectorXd prior;       // M values > 0
  double weight = 1.0;  // > 0
  std::shared_ptr<const RowMatrix> row_mean;  // n x M, rows of positive means; or none
  double strength = 0.0;                      // > 0 with row means
};
// d loss / d prior_c, d loss / d weight and d loss / d strength.
struct PriorGradient {
  VectorXd prior;
  double weight = 0.0;
  double strength = 0.0;
};

class LooProblem {
 public:
  // binary: the engine is a beta model, whose least-squares loss is Eq. 10 on the success
  // class only (half the class-summed loss of the two-class Dirichlet model).
  // held_out: the rows whose losses are averaged, strictly increasing, each < n; empty: every
  // row (the exact loss). Each held-out row is still predicted from all n - 1 other trials, so
  // the loss over a random subset is an unbiased estimate of the exact one (issue 14) at
  // |held_out| / n of its cost.
  // balanced: every row's loss is weighted so that each class present counts for the same
  // total (BandwidthOptions::balance_classes); the weights average to 1 over the trials.
  LooProblem(const SmoothedDirichlet& engine, Loss loss, bool binary,
             std::vector<Index> held_out = {}, bool balanced = false);

  Index dims() const noexcept { return spread_.size(); }
  Index size() const noexcept { return counts_.rows(); }
  Index held_out_size() const noexcept { return static_cast<Index>(rows_.size()); }
  const VectorXd& spread() const noexcept { return spread_; }

  // Mean loss over the held-out rows at standardised precisions v (>= 0); if gradient !=
  // nullptr, also d loss / d v. If gradient_features is given, only those entries of the
  // gradient are computed (the others are 0): the gradient's cost is O(n |held_out| g) for g
  // features, against O(n |held_out| d) for all, which dominates once few features are active.
  // terms: the prior and weight to use (nullptr: the engine's); prior_gradient,
  // if not nullptr, receives their gradient.
  double evaluate(const VectorXd& v, VectorXd* gradient,
                  const std::vector<Index>* gradient_features = nullptr,
                  const PriorTerms* terms = nullptr, PriorGradient* prior_gradient = nullptr) const;
  const VectorXd& prior() const noexcept { return prior_; }
  double weight() const noexcept { return weight_; }
  // Whether some trial holds a total count other than 1 (only then can the pseudo-likelihood
  // tell the count weight from the prior's scale).
  bool several_counts() const noexcept { return several_counts_; }
  Index classes() const noexcept { return counts_.cols(); }

  // Conversions between feature units (w) and standardised units (v = w * sd^2).
  VectorXd to_standard(const VectorXd& w) const;
  VectorXd to_feature_units(const VectorXd& v) const;

 private:
  struct TileResult;
  struct GradientColumns;
  void evaluate_tile(Index r0, Index rn, const TrialLanes& lanes, const GradientColumns* columns,
                     const PriorTerms& terms, bool prior_gradient, TileResult& out) const;
  // Loss of row i given its leave-one-out parameters a (size M); fills d loss / d a.
  double row_loss(Index i, const double* a, double* partial) const;

  Loss loss_;
  bool binary_;
  RowMatrix counts_;  // n x M
  VectorXd prior_;
  double weight_ = 1.0;  // the engine's count weight
  // The engine's adaptive prior at its trials (from all of them), if it has one.
  std::shared_ptr<const RowMatrix> row_mean_;
  double strength_ = 0.0;
  bool several_counts_ = false;
  VectorXd spread_;           // sd of each feature over the trials
  VectorXd log_coefficient_;  // per row: log of the multinomial coefficient (pseudo-likelihood)
  VectorXd row_weight_;       // per row: its weight in a balanced loss (empty: every row 1)
  // The same in the padded layouts of the fixed-order sums (loo_loss.cpp): n_padded_ and
  // d_padded_ are n and d rounded up to a whole number of lanes, the padding zeros.
  Index n_padded_ = 0, d_padded_ = 0;
  std::vector<double> xs_padded_;  // standardised trials, n x d_padded_ (0 in zero-spread
                                   // columns and in the padding)
  std::vector<double> counts_t_;   // M x n_padded_
  std::vector<Index> rows_;        // the held-out rows, in order (every row for the exact loss)
};

}  // namespace smoothbeta::internal
