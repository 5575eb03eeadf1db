// The mean of the adaptive prior: a multinomial logistic regression on some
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

// At most this many trials (evenly spaced over them) are kept as the regression's reference,
// so that its distance costs at most as much as a kernel sum over as many trials.
inline constexpr Index kPriorReferenceRows = 512;

struct PriorMean {
  std::vector<Index> features;  // the model features it reads, increasing
  VectorXd center, scale;       // their standardisation (mean and sd over the trials; sd 0: 1)
  // (M - 1) x (features + 1): row c is class c's intercept, then its weights.
  RowMatrix coefficients;
  double lambda = 0.0;  // the penalty chosen
  // Where the regression is trusted (above). No reference rows: g = 1 everywhere, the plain
  // regression (models written before format version 4, or fitted on no feature).
  VectorXd base;        // M: the classes' overall rates over the trials fitted
  RowMatrix reference;  // r x features: those trials' standardised features
  double reach = 0.0;   // > 0 when reference has rows, in standardised units
  Index classes() const noexcept { return coefficients.rows() + 1; }

  // m(x) for every row of x (the model's d features; only `features` are read): rows x M,
  // each row summing to 1, no entry below 1e-12 (a class the regression rules out keeps a
  // prior, as a Beta or Dirichlet parameter must).
  RowMatrix mean(const Eigen::Ref<const RowMatrix>& x) const;
  // g(x) for every row of x: 1 on the reference's rows, going to 0 far from all of them.
  VectorXd trust(const Eigen::Ref<const RowMatrix>& x) const;
  // std::invalid_argument unless its sizes agree, `features` is increasing and below dims,
  // everything is finite, scale > 0 and, with reference rows, reach > 0 and base M rates in
  // [0, 1].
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
// 1e-3 in half decades). Each is tried with every reach of the grid; loo_mean is damped by
// the trust g of each trial without it (its distance to the other reference rows).
PriorMeanFit fit_prior_mean(const Eigen::Ref<const RowMatrix>& x,
                            const Eigen::Ref<const RowMatrix>& counts,
                            const std::vector<Index>& features, Loss loss,
                            const std::vector<double>& lambdas = {});

}  // namespace smoothbeta
