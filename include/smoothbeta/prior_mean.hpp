// The mean of the adaptive prior (issue 15, item 2): a multinomial logistic regression on some
// of the model's features, so that far from every trial the model falls back to a global
// trend instead of the prior's constant mean.
//
//   m(x) = softmax(eta(x)),  eta_c(x) = b_c + sum_k B_ck (x_k - center_k) / scale_k  (c < M - 1),
//   eta_{M-1} = 0 (the reference class),
//
// fitted by Newton's method to the trials' counts with an L2 penalty lambda / 2 |B|^2 (the
// intercepts b are not penalised), lambda chosen on a grid by the leave-one-out loss of the
// regression's own predictions, each approximated by one Newton step from the full fit without
// the trial (the "approximate leave-one-out" of Rad & Maleki 2020, exact for a quadratic loss).
// Every sum runs in a fixed order and the linear algebra is written out (no Eigen products or
// decompositions, whose blocking depends on the CPU's caches), so results are the same bits on
// every machine.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "smoothbeta/kernel.hpp"

namespace smoothbeta {

enum class Loss;

struct PriorMean {
  std::vector<Index> features;  // the model features it reads, increasing
  VectorXd center, scale;       // their standardisation (mean and sd over the trials; sd 0: 1)
  // (M - 1) x (features + 1): row c is class c's intercept, then its weights.
  RowMatrix coefficients;
  double lambda = 0.0;  // the penalty chosen
  Index classes() const noexcept { return coefficients.rows() + 1; }

  // m(x) for every row of x (the model's d features; only `features` are read): rows x M,
  // each row summing to 1, no entry below 1e-12 (a class the regression rules out keeps a
  // prior, as a Beta or Dirichlet parameter must).
  RowMatrix mean(const Eigen::Ref<const RowMatrix>& x) const;
  // std::invalid_argument unless its sizes agree, `features` is increasing and below dims,
  // everything is finite and scale > 0.
  void validate(Index dims, Index classes) const;
  bool operator==(const PriorMean& other) const;
};

struct PriorMeanFit {
  PriorMean mean;
  RowMatrix loo_mean;     // n x M: each trial's mean without that trial (approximate, as above)
  double loo_loss = 0.0;  // of loo_mean, the loss that chose lambda
};

// Fits the regression to trials x (n x d) and counts (n x M, M >= 2) on `features` (any subset
// of the d, increasing; empty: the intercepts alone, the classes' overall rates). `loss` says
// how lambda is chosen: least squares (the Brier score of loo_mean against each trial's rates,
// summed over classes) or pseudo-likelihood (minus the log multinomial probability of its
// counts). Needs n >= 2. lambdas: the penalties to try, largest first (empty: 1e3 down to
// 1e-3 in half decades).
PriorMeanFit fit_prior_mean(const Eigen::Ref<const RowMatrix>& x,
                            const Eigen::Ref<const RowMatrix>& counts,
                            const std::vector<Index>& features, Loss loss,
                            const std::vector<double>& lambdas = {});

}  // namespace smoothbeta
