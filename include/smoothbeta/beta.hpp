// Beta and Dirichlet distributions (paper Eq. 1-2, Table 1): the posterior the model returns at
// every query point, and the statistics the active-learning criteria are computed from.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace smoothbeta {

struct Interval {
  double lower;
  double upper;
};

// Be(p; alpha, beta), alpha > 0 and beta > 0 (std::invalid_argument otherwise).
class BetaDist {
 public:
  BetaDist(double alpha, double beta);

  double alpha() const noexcept { return alpha_; }
  double beta() const noexcept { return beta_; }

  double mean() const noexcept;
  double variance() const noexcept;
  // The location of the largest density. alpha, beta > 1: (alpha-1)/(alpha+beta-2).
  // alpha <= 1 < beta: 0. beta <= 1 < alpha: 1. alpha = beta = 1 (flat): 0.5.
  // alpha, beta <= 1, not both 1 (density unbounded at both ends): the end with the smaller
  // parameter (0 if alpha < beta, 1 if alpha > beta), 0.5 if they are equal.
  double mode() const noexcept;
  // Differential entropy, Table 1: log B(a,b) - (a-1)psi(a) - (b-1)psi(b) + (a+b-2)psi(a+b).
  double entropy() const;
  double log_pdf(double p) const;  // -inf outside [0, 1]
  double cdf(double p) const;
  double quantile(double q) const;  // q in [0, 1]
  // Equal-tailed credible interval holding `level` of the mass (0 < level < 1).
  Interval credible_interval(double level) const;
  // `count` independent draws; the same seed gives the same draws on every platform.
  std::vector<double> sample(std::size_t count, std::uint64_t seed) const;

 private:
  double alpha_;
  double beta_;
};

// Dir(p; alpha_1..alpha_M), M >= 2, every alpha_j > 0.
class DirichletDist {
 public:
  explicit DirichletDist(Eigen::VectorXd alpha);

  const Eigen::VectorXd& alpha() const noexcept { return alpha_; }
  Eigen::Index classes() const noexcept { return alpha_.size(); }

  Eigen::VectorXd mean() const;      // alpha_j / sum(alpha), Eq. 9
  Eigen::VectorXd variance() const;  // marginal variance of each p_j
  // `count` draws, one per row (count x M), each row summing to 1. Seeded as BetaDist::sample.
  Eigen::MatrixXd sample(std::size_t count, std::uint64_t seed) const;

 private:
  Eigen::VectorXd alpha_;
};

}  // namespace smoothbeta
