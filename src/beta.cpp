// Beta and Dirichlet distributions (paper Eq. 1-2, Table 1).
//
// Two numerical concerns shape this file:
//  * The model's posteriors quickly reach alpha + beta in the thousands or millions, where the
//    textbook entropy of Table 1 is a difference of terms of size ~alpha*log(alpha) that cancel
//    down to a number of order log(variance). It is evaluated below in a rearranged form where
//    the large pieces cancel analytically instead of in floating point.
//  * Boost.Math reports trouble through its own exception types by default. Every argument is
//    validated here first, and Boost is called with a policy that never throws, so the only
//    exception a caller sees is std::invalid_argument.
#include "smoothbeta/beta.hpp"

#include <algorithm>
#include <boost/math/policies/policy.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <boost/random/gamma_distribution.hpp>
#include <boost/random/uniform_01.hpp>
#include <charconv>
#include <cmath>
#include <exception>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

namespace smoothbeta {
namespace {

namespace bmp = boost::math::policies;

// Inputs are checked before any Boost call, so whatever Boost might still flag (an iteration
// limit, an underflow) is best answered with its best value rather than an exception.
using QuietPolicy =
    bmp::policy<bmp::domain_error<bmp::ignore_error>, bmp::pole_error<bmp::ignore_error>,
                bmp::overflow_error<bmp::ignore_error>, bmp::underflow_error<bmp::ignore_error>,
                bmp::denorm_error<bmp::ignore_error>, bmp::evaluation_error<bmp::ignore_error>,
                bmp::rounding_error<bmp::ignore_error>,
                bmp::indeterminate_result_error<bmp::ignore_error>>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHalfLog2Pi = 0.918938533204672741780329736406;   // log(2 pi) / 2
constexpr double kHalfLog2PiE = 1.418938533204672741780329736406;  // log(2 pi e) / 2
// From here on the Stirling series below are accurate to a few ulps with eight terms.
constexpr double kAsymptoticFrom = 10.0;

// Shortest text that reads back as the same double, so messages show the exact offending value.
std::string show(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

void require_positive(const char* where, const std::string& name, double value) {
  if (!std::isfinite(value) || !(value > 0.0))
    fail(where, name + " must be finite and > 0, got " + show(value));
}

void require_not_nan(const char* where, const char* name, double value) {
  if (std::isnan(value)) fail(where, std::string(name) + " must not be NaN");
}

double log_gamma(double x) {
  // Boost rather than std::lgamma: glibc's lgamma writes the global `signgam`, a data race when
  // posteriors are evaluated from several OpenMP threads.
  return boost::math::lgamma(x, QuietPolicy());
}

double digamma(double x) { return boost::math::digamma(x, QuietPolicy()); }

// The Bernoulli-number series of Stirling's formula, B_2k the Bernoulli numbers (k = 1..8):
//   lgamma(x) = (x - 1/2) log x - x + log(2 pi)/2 + sum_k B_2k / (2k (2k-1) x^(2k-1)),
//   psi(x)    = log x - 1/(2x) - sum_k B_2k / (2k x^2k).
// At x >= 10 the first omitted terms are below 1e-17.
constexpr double kLogGammaSeries[] = {1.0 / 12,   -1.0 / 360,      1.0 / 1260, -1.0 / 1680,
                                      1.0 / 1188, -691.0 / 360360, 1.0 / 156,  -3617.0 / 122400};
constexpr double kDigammaSeries[] = {1.0 / 12,  -1.0 / 120,     1.0 / 252, -1.0 / 240,
                                     1.0 / 132, -691.0 / 32760, 1.0 / 12,  -3617.0 / 8160};

// sum_k c[k] r^k by Horner's rule.
double power_series(const double (&c)[8], double r) {
  double sum = 0.0;
  for (int k = 7; k >= 0; --k) sum = sum * r + c[k];
  return sum;
}

// The lgamma series above (x >= 10 only).
double stirling_series(double x) { return power_series(kLogGammaSeries, 1.0 / (x * x)) / x; }

// The psi series above, the part psi subtracts from log x - 1/(2x) (x >= 10 only).
double digamma_series(double x) {
  const double r = 1.0 / (x * x);
  return power_series(kDigammaSeries, r) * r;
}

// log(a b / (a + b)) / 2, through log1p so that a tiny parameter next to a huge one keeps its
// digits (log(a + b) - log(max) would cancel).
double half_log_product_over_sum(double a, double b) {
  const double small = std::min(a, b);
  const double big = std::max(a, b);
  return 0.5 * (std::log(small) - std::log1p(small / big));
}

// The Stirling tail for any x > 0: below 10 lgamma is modest and the residual is taken directly.
double stirling_tail(double x) {
  if (x < kAsymptoticFrom) return log_gamma(x) - ((x - 0.5) * std::log(x) - x + kHalfLog2Pi);
  return stirling_series(x);
}

// g(x) = lgamma(x) - (x - 1) psi(x) is the per-parameter piece of the Table 1 entropy:
//   H(a, b) = g(a) + g(b) - g(a + b) - psi(a + b).
// Split g(x) = log(x)/2 - x + log(2 pi e)/2 + entropy_tail(x): the "-x" parts then cancel
// exactly between a, b and a + b, and the tail is O(1/x), so nothing large is left to cancel.
double entropy_tail(double x) {
  if (x < kAsymptoticFrom)  // small x: every term is modest, the direct form is accurate
    return log_gamma(x) - (x - 1.0) * digamma(x) - (0.5 * std::log(x) - x + kHalfLog2PiE);
  return stirling_series(x) - 0.5 / x + (x - 1.0) * digamma_series(x);
}

// log B(a, b) of Eq. 1. lgamma(a) + lgamma(b) - lgamma(a + b) cancels terms of size a log a for
// large arguments; through Stirling it becomes a log(a/s) + b log(b/s) + (small terms), where
// the two leading terms have the same sign and are no larger than the result.
double log_beta_function(double a, double b) {
  // x log(x/s) written as -x log1p(y/x): keeps big log(big/s) ~ -small exact when big >> small,
  // and avoids the cancellation in log(x) - log(s) for large x.
  const double small = std::min(a, b);
  const double big = std::max(a, b);
  const double ratio = big / small;
  const double small_term = std::isfinite(ratio) ? -small * std::log1p(ratio)
                                                 : small * (std::log(small) - std::log(a + b));
  return small_term - big * std::log1p(small / big) - half_log_product_over_sum(a, b) +
         kHalfLog2Pi + stirling_tail(a) + stirling_tail(b) - stirling_tail(a + b);
}

// Draws log(X), X ~ Gamma(shape, 1). Working with logs keeps tiny shapes usable: a Gamma(0.01)
// draw is often below the smallest double, and X / (X + Y) would then be 0 / 0.
class LogGammaSampler {
 public:
  explicit LogGammaSampler(double shape)
      : boosted_(shape < 1.0),
        inverse_shape_(1.0 / shape),
        gamma_(boosted_ ? shape + 1.0 : shape) {}

  double operator()(std::mt19937_64& engine) {
    const double log_draw = std::log(gamma_(engine));
    if (!boosted_) return log_draw;
    // Gamma(a) = Gamma(a + 1) * U^(1/a): Boost's own a < 1 branch forms exp(-y / a), which
    // underflows to 0 for small a. 1 - U lies in (0, 1], so its log is finite.
    const double u = 1.0 - boost::random::uniform_01<double>()(engine);
    return log_draw + std::log(u) * inverse_shape_;
  }

 private:
  bool boosted_;
  double inverse_shape_;
  // boost::random, not std::gamma_distribution: the algorithm behind std:: distributions is up
  // to each standard library, so the same seed would give different draws on another platform.
  boost::random::gamma_distribution<double> gamma_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// BetaDist

BetaDist::BetaDist(double alpha, double beta) : alpha_(alpha), beta_(beta) {
  require_positive("BetaDist", "alpha", alpha);
  require_positive("BetaDist", "beta", beta);
  // Every statistic divides by alpha + beta; past DBL_MAX they would all be silently wrong.
  if (!std::isfinite(alpha + beta))
    fail("BetaDist",
         "alpha + beta overflows (alpha = " + show(alpha) + ", beta = " + show(beta) + ")");
}

double BetaDist::mean() const noexcept { return alpha_ / (alpha_ + beta_); }

double BetaDist::variance() const noexcept {
  // Table 1: ab / ((a+b)^2 (a+b+1)), grouped so that neither ab nor (a+b)^2 can over- or
  // underflow for extreme parameters.
  const double s = alpha_ + beta_;
  return (alpha_ / s) * (beta_ / s) / (s + 1.0);
}

double BetaDist::mode() const noexcept {
  const bool a_peaked = alpha_ > 1.0;
  const bool b_peaked = beta_ > 1.0;
  if (a_peaked && b_peaked) {
    // (a-1)/(a+b-2), with the denominator summed from the exact differences a-1 and b-1 so
    // that parameters just above 1 do not lose digits.
    const double a1 = alpha_ - 1.0;
    return a1 / (a1 + (beta_ - 1.0));
  }
  if (b_peaked) return 0.0;  // alpha <= 1 < beta: density decreasing
  if (a_peaked) return 1.0;  // beta <= 1 < alpha: density increasing
  // Both <= 1. Flat, or U-shaped: report the end whose density blows up faster, i.e. the one
  // with the smaller parameter, and the middle when neither end wins.
  if (alpha_ < beta_) return 0.0;
  if (alpha_ > beta_) return 1.0;
  return 0.5;
}

double BetaDist::entropy() const {
  // Table 1 rewritten through g(x) (see entropy_tail):
  //   H = log(a b / s)/2 + log(2 pi e)/2 + tail(a) + tail(b) - tail(s) - psi(s),  s = a + b.
  const double s = alpha_ + beta_;
  return half_log_product_over_sum(alpha_, beta_) + kHalfLog2PiE + entropy_tail(alpha_) +
         entropy_tail(beta_) - entropy_tail(s) - digamma(s);
}

double BetaDist::log_pdf(double p) const {
  require_not_nan("BetaDist::log_pdf", "p", p);
  if (p < 0.0 || p > 1.0) return -kInf;
  // The ends of Eq. 1 are p^(a-1) and (1-p)^(b-1) at 0^x: unbounded for x < 0, zero for x > 0,
  // and for x = 0 the density is 1 / B(1, b) = b (or 1 / B(a, 1) = a).
  if (p == 0.0) {
    if (alpha_ < 1.0) return kInf;
    return alpha_ == 1.0 ? std::log(beta_) : -kInf;
  }
  if (p == 1.0) {
    if (beta_ < 1.0) return kInf;
    return beta_ == 1.0 ? std::log(alpha_) : -kInf;
  }
  // Boost's density keeps full relative accuracy where log B(a, b) and (a-1) log p cancel
  // (large a, b near the mode). Where it under- or overflows the direct log form is used; there
  // the result is so far from 0 that the cancellation no longer matters.
  const double density = boost::math::ibeta_derivative(alpha_, beta_, p, QuietPolicy());
  if (std::isfinite(density) && density >= std::numeric_limits<double>::min())
    return std::log(density);
  return (alpha_ - 1.0) * std::log(p) + (beta_ - 1.0) * std::log1p(-p) -
         log_beta_function(alpha_, beta_);
}

double BetaDist::cdf(double p) const {
  require_not_nan("BetaDist::cdf", "p", p);
  if (p <= 0.0) return 0.0;
  if (p >= 1.0) return 1.0;
  return boost::math::ibeta(alpha_, beta_, p, QuietPolicy());
}

namespace {

// Boost's inverse incomplete beta gives up (its root finder throws, whatever the policy) or
// returns bounds in the wrong order once a parameter exceeds about 1e19, far beyond any count
// of real trials; such a request becomes a clear std::invalid_argument instead.
template <class Inverse>
double checked_inverse(const char* where, double alpha, double beta, Inverse inverse) {
  double x = std::numeric_limits<double>::quiet_NaN();
  try {
    x = inverse();
  } catch (const std::exception&) {
  }
  if (!(x >= 0.0 && x <= 1.0))
    fail(where, "quantile not computable for Be(" + show(alpha) + ", " + show(beta) +
                    "): the parameters are too large");
  return x;
}

}  // namespace

double BetaDist::quantile(double q) const {
  if (!(q >= 0.0 && q <= 1.0))  // also catches NaN
    fail("BetaDist::quantile", "q must be in [0, 1], got " + show(q));
  if (q == 0.0) return 0.0;
  if (q == 1.0) return 1.0;
  return checked_inverse("BetaDist::quantile", alpha_, beta_,
                         [&] { return boost::math::ibeta_inv(alpha_, beta_, q, QuietPolicy()); });
}

Interval BetaDist::credible_interval(double level) const {
  if (!(level > 0.0 && level < 1.0))  // also catches NaN
    fail("BetaDist::credible_interval", "level must be in (0, 1), got " + show(level));
  const double tail = 0.5 * (1.0 - level);
  const char* where = "BetaDist::credible_interval";
  // The upper bound comes from the complement, so that for levels close to 1 the small upper
  // tail is not lost in 1 - tail.
  const Interval interval{
      checked_inverse(where, alpha_, beta_,
                      [&] { return boost::math::ibeta_inv(alpha_, beta_, tail, QuietPolicy()); }),
      checked_inverse(where, alpha_, beta_,
                      [&] { return boost::math::ibetac_inv(alpha_, beta_, tail, QuietPolicy()); })};
  if (interval.lower > interval.upper)
    fail(where, "interval not computable for Be(" + show(alpha_) + ", " + show(beta_) +
                    "): the parameters are too large");
  return interval;
}

std::vector<double> BetaDist::sample(std::size_t count, std::uint64_t seed) const {
  // std::mt19937_64 is specified bit for bit by the standard, so engine + Boost algorithm give
  // the same draws everywhere.
  std::mt19937_64 engine(seed);
  LogGammaSampler draw_a(alpha_);
  LogGammaSampler draw_b(beta_);
  std::vector<double> draws(count);
  for (double& p : draws) {
    // Two statements: the order of the draws must not depend on the compiler's choice of
    // evaluation order within one expression.
    const double log_x = draw_a(engine);
    const double log_y = draw_b(engine);
    // X / (X + Y) with X ~ Gamma(a), Y ~ Gamma(b), written on logs.
    p = 1.0 / (1.0 + std::exp(log_y - log_x));
  }
  return draws;
}

// ---------------------------------------------------------------------------------------------
// DirichletDist

DirichletDist::DirichletDist(Eigen::VectorXd alpha) : alpha_(std::move(alpha)) {
  if (alpha_.size() < 2)
    fail("DirichletDist",
         "alpha must have at least 2 classes, got " + std::to_string(alpha_.size()));
  for (Eigen::Index j = 0; j < alpha_.size(); ++j)
    require_positive("DirichletDist", "alpha[" + std::to_string(j) + "]", alpha_(j));
  if (!std::isfinite(alpha_.sum())) fail("DirichletDist", "the sum of alpha overflows");
}

Eigen::VectorXd DirichletDist::mean() const { return alpha_ / alpha_.sum(); }

Eigen::VectorXd DirichletDist::variance() const {
  // Var p_j = a_j (s - a_j) / (s^2 (s + 1)). s - a_j is summed from the other classes (prefix +
  // suffix sums) rather than subtracted, which would lose digits when a_j dominates; with two
  // classes it is then exactly the other parameter, as in the Beta case.
  const Eigen::Index m = alpha_.size();
  const double s = alpha_.sum();
  Eigen::VectorXd before(m);  // sum of alpha_k, k < j
  Eigen::VectorXd after(m);   // sum of alpha_k, k > j
  before(0) = 0.0;
  for (Eigen::Index j = 1; j < m; ++j) before(j) = before(j - 1) + alpha_(j - 1);
  after(m - 1) = 0.0;
  for (Eigen::Index j = m - 1; j > 0; --j) after(j - 1) = after(j) + alpha_(j);
  Eigen::VectorXd var(m);
  for (Eigen::Index j = 0; j < m; ++j)
    var(j) = (alpha_(j) / s) * ((before(j) + after(j)) / s) / (s + 1.0);
  return var;
}

Eigen::MatrixXd DirichletDist::sample(std::size_t count, std::uint64_t seed) const {
  // Normalised independent Gamma(alpha_j) draws, on logs as for the Beta, class by class in
  // order so that the stream of draws is fixed.
  const Eigen::Index m = alpha_.size();
  std::mt19937_64 engine(seed);
  std::vector<LogGammaSampler> samplers;
  samplers.reserve(static_cast<std::size_t>(m));
  for (Eigen::Index j = 0; j < m; ++j) samplers.emplace_back(alpha_(j));

  Eigen::MatrixXd draws(static_cast<Eigen::Index>(count), m);
  Eigen::VectorXd logs(m);
  for (Eigen::Index i = 0; i < draws.rows(); ++i) {
    for (Eigen::Index j = 0; j < m; ++j) logs(j) = samplers[static_cast<std::size_t>(j)](engine);
    // Shift by the largest log before exponentiating, so the largest weight is exactly 1 and
    // neither overflow nor total underflow can happen.
    const double top = logs.maxCoeff();
    double total = 0.0;
    for (Eigen::Index j = 0; j < m; ++j) {
      draws(i, j) = std::exp(logs(j) - top);
      total += draws(i, j);
    }
    draws.row(i) /= total;
  }
  return draws;
}

}  // namespace smoothbeta
