// Leave-one-out losses for choosing the kernel precisions (paper Sec. 3.3, Eq. 10, footnote 1).
//
// For trial i, alpha_i and beta_i are the posterior at x_i computed from every other trial:
//   alpha_i = alpha0 + c sum_{j != i} k_ij S_j,   beta_i = beta0 + c sum_{j != i} k_ij U_j,
// c the model's count weight (1 in the paper's model).
// Both losses are means over the n training rows, so they do not grow with n:
// - least-squares (Eq. 10 / n): the Brier score of the leave-one-out means against the observed
//   rate S_i / (S_i + U_i). For the Dirichlet model it is summed over the classes.
// - pseudo-likelihood: the negative log of the leave-one-out beta-binomial (Dirichlet-multinomial)
//   probability of trial i's own counts, averaged over i.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "smoothbeta/kernel.hpp"
#include "smoothbeta/model.hpp"

namespace smoothbeta {

enum class Loss { kLeastSquares, kPseudoLikelihood };

// "least-squares" / "pseudo-likelihood"; parse_loss throws std::invalid_argument otherwise.
const char* to_string(Loss loss) noexcept;
Loss parse_loss(const std::string& name);

struct LossValue {
  double value = 0.0;
  VectorXd gradient;  // d/d precision, in the units of the features; empty if not asked for
  // With a prior and count weight given (the overloads below), when the gradient is asked for:
  // d/d prior_c (M values) and d/d count weight.
  VectorXd prior_gradient;
  double weight_gradient = 0.0;
};

// The loss of the model's trials at `precision` (in feature units, one per feature; the
// model's own precision is not used). The gradient is analytic: O(n^2 d) time by matrix
// products, in row tiles, never an n x n x d array. Throws std::invalid_argument for a model
// with fewer than 2 trials or a bad precision vector.
// held_out: the trials whose losses are averaged (strictly increasing indices; empty: all of
// them, the exact loss). Each is still predicted from all the others, so a random subset gives
// an unbiased estimate of the exact loss at |held_out| / n of the cost (issue 14).
LossValue loo_loss(const SmoothedBeta& model, const VectorXd& precision,
                   Loss loss = Loss::kLeastSquares, bool with_gradient = true,
                   const std::vector<Index>& held_out = {});
LossValue loo_loss(const SmoothedDirichlet& model, const VectorXd& precision,
                   Loss loss = Loss::kLeastSquares, bool with_gradient = true,
                   const std::vector<Index>& held_out = {});

// The same at a prior and count weight of one's own (issue 15; the model's are not used):
//   alpha_i = prior + count_weight * sum_{j != i} k_ij y_j,
// prior: M values > 0, count_weight > 0 (std::invalid_argument otherwise). The gradient is
// also taken in the prior's M parameters and the weight (analytic, as the precisions').
LossValue loo_loss(const SmoothedBeta& model, const VectorXd& precision, const VectorXd& prior,
                   double count_weight, Loss loss = Loss::kLeastSquares, bool with_gradient = true,
                   const std::vector<Index>& held_out = {});
LossValue loo_loss(const SmoothedDirichlet& model, const VectorXd& precision, const VectorXd& prior,
                   double count_weight, Loss loss = Loss::kLeastSquares, bool with_gradient = true,
                   const std::vector<Index>& held_out = {});

}  // namespace smoothbeta
