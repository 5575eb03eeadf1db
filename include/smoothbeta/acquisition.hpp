// Active-learning criteria (paper Sec. 4, Table 1, Eq. 12-13): the value I(x) of trying a point
// whose success probability has the posterior Be(alpha, beta). Pool selection (active.hpp)
// picks the point of largest value, Eq. 11.
//
//   random      a constant (Table 1): every point ties, and the seeded tie-break of the
//               selection makes the pick uniformly random
//   mean        alpha / (alpha + beta): exploitation, the predicted success (Eq. 14's choice)
//   entropy     differential entropy of the Beta (Table 1)
//   variance    alpha beta / ((alpha + beta)^2 (alpha + beta + 1)) (Table 1)
//   ei          mean * variance (Eq. 12)
//   ei-extreme  |mean - 0.5| * variance (Eq. 13)
//   thompson    one seeded draw from Be(alpha, beta) per point (beyond the paper)
//   ucb         the `level` quantile of Be(alpha, beta), an upper credible bound (beyond the
//               paper; ucb:0.9 on the command line)
//   custom      a user's function of (alpha, beta)
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace smoothbeta {

enum class CriterionKind {
  kRandom,
  kMean,
  kEntropy,
  kVariance,
  kExpectedImprovement,  // Eq. 12
  kExtremeImprovement,   // Eq. 13
  kThompson,
  kUpperBound,
  kCustom,
};

class Criterion {
 public:
  using Function = std::function<double(double alpha, double beta)>;

  static Criterion random();
  static Criterion mean();
  static Criterion entropy();
  static Criterion variance();
  static Criterion expected_improvement();
  static Criterion extreme_improvement();
  static Criterion thompson();
  // level in (0, 1).
  static Criterion upper_bound(double level = 0.95);
  // name: non-empty, used in summaries and files. The function is called from one thread, in
  // the order of the points, so it may keep state; a NaN it returns is an error.
  static Criterion custom(std::string name, Function function);

  CriterionKind kind() const noexcept { return kind_; }
  // "random", "entropy", ..., "ucb:0.95", or the custom name.
  const std::string& name() const noexcept { return name_; }
  double level() const noexcept { return level_; }
  // Whether the value of a point is a random draw (thompson): then `seed` and `index` below
  // choose the draw, and the same (seed, index) gives the same draw.
  bool is_random_draw() const noexcept { return kind_ == CriterionKind::kThompson; }

  // I at one Be(alpha, beta), alpha > 0 and beta > 0 (std::invalid_argument otherwise).
  double operator()(double alpha, double beta, std::uint64_t seed = 0,
                    std::uint64_t index = 0) const;

  // I at every point i of a pool, point i drawing (thompson) from stream (seed, i). Built-in
  // criteria run in parallel; the result does not depend on the number of threads.
  // std::invalid_argument naming the first bad point (alpha or beta <= 0 or not finite, a NaN
  // from a custom function).
  Eigen::VectorXd score(const Eigen::Ref<const Eigen::VectorXd>& alpha,
                        const Eigen::Ref<const Eigen::VectorXd>& beta,
                        std::uint64_t seed = 0) const;
  void score(const Eigen::Ref<const Eigen::VectorXd>& alpha,
             const Eigen::Ref<const Eigen::VectorXd>& beta, std::uint64_t seed,
             Eigen::Ref<Eigen::VectorXd> out) const;

 private:
  Criterion(CriterionKind kind, std::string name) : kind_(kind), name_(std::move(name)) {}

  CriterionKind kind_;
  std::string name_;
  double level_ = 0.0;
  Function function_;
};

// The criteria by name, as the command line takes them: "random", "mean", "entropy",
// "variance", "ei", "ei-extreme", "thompson", "ucb" (level 0.95) or "ucb:<level>".
// std::invalid_argument listing the names for anything else.
Criterion parse_criterion(const std::string& text);
std::vector<std::string> criterion_names();

}  // namespace smoothbeta
