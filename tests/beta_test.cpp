// Tests of the Beta and Dirichlet statistics (paper Eq. 1-2, Table 1). Every expected value is
// computed here independently of src/beta.cpp: by boost::math::beta_distribution, by a numerical
// integral, by the Table 1 formulas written out in long double, or by limit laws.
#include "smoothbeta/beta.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <boost/math/distributions/beta.hpp>
#include <boost/math/special_functions/digamma.hpp>
#include <cfloat>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing::relative_error;
using Reference = boost::math::beta_distribution<double>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Shapes the model produces: U-shaped, skewed with one side < 1, flat, smooth, and posteriors
// after many trials.
const std::vector<std::pair<double, double>> kShapes = {
    {0.5, 0.5}, {0.3, 2.0},   {2.0, 0.7}, {1.0, 1.0}, {1.0, 3.0},
    {2.5, 4.0}, {50.0, 20.0}, {1e3, 5e3}, {1e6, 1e6}, {0.05, 0.05}};

std::string name(double a, double b) {
  return "a = " + std::to_string(a) + ", b = " + std::to_string(b);
}

// Table 1's entropy evaluated literally, in long double, as the reference for the rearranged
// double computation. `scale` receives the sum of the magnitudes of the terms, which bounds the
// rounding error of the reference itself.
long double entropy_long_double(long double a, long double b, long double* scale) {
  using boost::math::digamma;
  const long double s = a + b;
  const long double terms[] = {std::lgamma(a),        std::lgamma(b),        -std::lgamma(s),
                               -(a - 1) * digamma(a), -(b - 1) * digamma(b), (s - 2) * digamma(s)};
  long double sum = 0;
  *scale = 0;
  for (long double t : terms) sum += t, *scale += std::fabs(t);
  return sum;
}

// Eq. 1 in logs, long double: the reference where the density itself is not a double.
long double log_pdf_long_double(long double a, long double b, long double p) {
  return (a - 1) * std::log(p) + (b - 1) * std::log1p(-p) -
         (std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b));
}

// -integral of f log f over [0, 1] by composite Simpson, f = Boost's density.
double entropy_by_integration(double a, double b, int intervals) {
  const Reference d(a, b);
  auto integrand = [&](double p) {
    const double f = boost::math::pdf(d, p);
    return f > 0.0 ? -f * std::log(f) : 0.0;
  };
  const double h = 1.0 / intervals;
  double sum = integrand(0.0) + integrand(1.0);
  for (int i = 1; i < intervals; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * integrand(i * h);
  return sum * h / 3.0;
}

// Largest gap between the empirical cdf of `draws` and Boost's cdf (Kolmogorov-Smirnov). Draws
// are rounded to doubles, so many can be equal (next to 1 they are 1.1e-16 apart): a run of equal
// values x is compared before it with F at the double below x, and after it with F(x).
double ks_statistic(std::vector<double> draws, const Reference& d) {
  std::sort(draws.begin(), draws.end());
  const double n = static_cast<double>(draws.size());
  double worst = 0.0;
  for (std::size_t i = 0, j = 0; i < draws.size(); i = j) {
    while (j < draws.size() && draws[j] == draws[i]) ++j;
    const double at = boost::math::cdf(d, draws[i]);
    double below = at;
    if (j - i > 1)
      below = draws[i] > 0.0 ? boost::math::cdf(d, std::nextafter(draws[i], 0.0)) : 0.0;
    worst = std::max({worst, std::abs(below - i / n), std::abs(at - j / n)});
  }
  return worst;
}

// The sample mean and (unbiased) variance of the draws lie within `k` standard errors of the
// truth; the variance's standard error comes from the fourth central moment (Boost's kurtosis).
void expect_moments_match(const std::vector<double>& x, const Reference& d, double k,
                          const std::string& what) {
  const double n = static_cast<double>(x.size());
  double m = 0.0, v = 0.0;
  for (double xi : x) m += xi / n;
  for (double xi : x) v += (xi - m) * (xi - m) / (n - 1.0);
  const double var = boost::math::variance(d);
  const double mu4 = (boost::math::kurtosis_excess(d) + 3.0) * var * var;
  EXPECT_LT(std::abs(m - boost::math::mean(d)), k * std::sqrt(var / n)) << what;
  EXPECT_LT(std::abs(v - var), k * std::sqrt((mu4 - var * var) / n)) << what;
}

// `call` throws std::invalid_argument whose message contains every one of `fragments`.
template <class Call>
void expect_invalid(Call call, std::initializer_list<const char*> fragments) {
  try {
    call();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    for (const char* fragment : fragments)
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------

TEST(BetaDist, MeanAndVarianceMatchBoost) {
  for (const auto& [a, b] : kShapes) {
    const BetaDist beta(a, b);
    const Reference ref(a, b);
    EXPECT_EQ(beta.alpha(), a);
    EXPECT_EQ(beta.beta(), b);
    EXPECT_LT(relative_error(beta.mean(), boost::math::mean(ref)), 1e-15) << name(a, b);
    EXPECT_LT(relative_error(beta.variance(), boost::math::variance(ref)), 1e-14) << name(a, b);
  }
  // Parameters at which a*b or (a+b)^2 alone would under- or overflow.
  EXPECT_DOUBLE_EQ(BetaDist(1e-200, 1e-200).variance(), 0.25);
  EXPECT_DOUBLE_EQ(BetaDist(1e200, 1e200).variance(), 0.25 / (2e200 + 1.0));
}

TEST(BetaDist, LogPdfBeyondDoubleRangeMatchesLongDoubleFormula) {
  // Densities that under- or overflow a double still have a finite log.
  struct Case {
    double a, b, p;
  };
  for (const Case& c :
       {Case{1e6, 1e6, 0.3}, Case{2e3, 3e3, 0.9}, Case{40.0, 60.0, 1e-30}, Case{0.01, 3.0, 5e-324},
        Case{3.0, 0.5, 1.0 - 1e-16}, Case{0.5, 1e6, 0.01}, Case{7e5, 2.0, 0.5}}) {
    const double got = BetaDist(c.a, c.b).log_pdf(c.p);
    const double want = static_cast<double>(log_pdf_long_double(c.a, c.b, c.p));
    EXPECT_TRUE(std::isfinite(got)) << name(c.a, c.b) << ", p = " << c.p;
    EXPECT_LT(relative_error(got, want), 1e-12) << name(c.a, c.b) << ", p = " << c.p;
  }
}

TEST(BetaDist, LogPdfAtAndBeyondTheEnds) {
  // Eq. 1 at p = 0 is 0^(a-1) / B(a, b): unbounded for a < 1, zero for a > 1, and for a = 1 it
  // is 1 / B(1, b) = b. Likewise at p = 1 with the roles of a and b swapped.
  struct Case {
    double a, b, p, log_density;
  };
  for (const Case& c :
       {Case{1.0, 3.0, 0.0, std::log(3.0)}, Case{2.5, 1.0, 1.0, std::log(2.5)},
        Case{1.0, 0.5, 0.0, std::log(0.5)}, Case{1.0, 1.0, 0.0, 0.0}, Case{1.0, 1.0, 1.0, 0.0},
        Case{0.5, 2.0, 0.0, kInf}, Case{2.0, 0.5, 1.0, kInf}, Case{2.0, 0.5, 0.0, -kInf},
        Case{0.5, 2.0, 1.0, -kInf}, Case{1.0, 2.0, 1.0, -kInf}, Case{1.0, 0.5, 1.0, kInf}}) {
    EXPECT_DOUBLE_EQ(BetaDist(c.a, c.b).log_pdf(c.p), c.log_density)
        << name(c.a, c.b) << ", p = " << c.p;
  }
  EXPECT_DOUBLE_EQ(BetaDist(1.0, 3.0).log_pdf(0.0), std::log(boost::math::pdf(Reference(1, 3), 0)));
  EXPECT_NEAR(BetaDist(1.0, 1.0).log_pdf(0.37), 0.0, 1e-15);
  for (double outside : {-1e-300, -0.5, 1.0 + 1e-15, 7.0, -kInf, kInf}) {
    EXPECT_EQ(BetaDist(0.5, 0.5).log_pdf(outside), -kInf) << outside;
    EXPECT_EQ(BetaDist(1.0, 1.0).log_pdf(outside), -kInf) << outside;
  }
}

TEST(BetaDist, PdfAndCdfMatchBoost) {
  for (const auto& [a, b] : kShapes) {
    const BetaDist beta(a, b);
    const Reference ref(a, b);
    std::vector<double> points = {1e-9, 0.2, 0.5, 0.8};
    for (double q : {0.001, 0.05, 0.25, 0.5, 0.75, 0.95, 0.999})  // where the mass is
      points.push_back(boost::math::quantile(ref, q));
    for (double p : points) {
      if (p <= 0.0 || p >= 1.0 || boost::math::pdf(ref, p) == 0.0) continue;
      EXPECT_LT(relative_error(std::exp(beta.log_pdf(p)), boost::math::pdf(ref, p)), 1e-12)
          << name(a, b) << ", p = " << p;
      EXPECT_LT(relative_error(beta.cdf(p), boost::math::cdf(ref, p)), 1e-13)
          << name(a, b) << ", p = " << p;
    }
    for (double p : {-kInf, -3.0, 0.0}) EXPECT_EQ(beta.cdf(p), 0.0) << p;
    for (double p : {1.0, 2.0, kInf}) EXPECT_EQ(beta.cdf(p), 1.0) << p;
  }
}

TEST(BetaDist, QuantileMatchesBoostAndInvertsTheCdf) {
  for (const auto& [a, b] : kShapes) {
    const BetaDist beta(a, b);
    const Reference ref(a, b);
    for (double q : {1e-6, 0.025, 0.3, 0.5, 0.7, 0.975, 1.0 - 1e-6}) {
      const double p = beta.quantile(q);
      EXPECT_LT(relative_error(p, boost::math::quantile(ref, q)), 1e-13)
          << name(a, b) << ", q = " << q;
      if (p > 0.0 && p < 1.0) {
        EXPECT_LT(relative_error(boost::math::cdf(ref, p), q), 1e-9) << name(a, b) << ", q = " << q;
      }
    }
    EXPECT_EQ(beta.quantile(0.0), 0.0);
    EXPECT_EQ(beta.quantile(1.0), 1.0);
  }
}

TEST(BetaDist, EntropyMatchesNumericalIntegral) {
  // Densities with a, b >= 2 or = 1, so that -f log f is smooth enough for Simpson's rule to
  // converge fast (its error here is below 1e-11 with 2e5 intervals).
  for (const auto& [a, b] :
       std::vector<std::pair<double, double>>{{2.5, 4.0}, {3.0, 3.0}, {1.0, 2.0}, {6.0, 3.0}}) {
    EXPECT_NEAR(BetaDist(a, b).entropy(), entropy_by_integration(a, b, 200000), 1e-10)
        << name(a, b);
  }
  // The flat density has zero differential entropy.
  EXPECT_NEAR(BetaDist(1.0, 1.0).entropy(), 0.0, 1e-15);
  // Be(1, 2) has density 2(1-p): H = 1/2 - log 2 by hand.
  EXPECT_NEAR(BetaDist(1.0, 2.0).entropy(), 0.5 - std::log(2.0), 1e-14);
}

TEST(BetaDist, EntropyMatchesTable1InLongDouble) {
  // Includes parameters either side of 10 (where an implementation may switch to asymptotic
  // series) and a = b = 1e6, where the terms of Table 1 are ~1e7 and cancel to about -6.5.
  std::vector<std::pair<double, double>> cases = {
      {9.999999, 10.0}, {10.0, 10.0}, {10.000001, 0.5}, {5.0, 5.0},   {5.0, 5.0000001},
      {30.0, 0.2},      {0.2, 1e5},   {1e6, 3.0},       {1e6, 2.5e6}, {123.25, 4567.5}};
  cases.insert(cases.end(), kShapes.begin(), kShapes.end());
  for (const auto& [a, b] : cases) {
    long double scale = 0;
    const long double want = entropy_long_double(a, b, &scale);
    const double tolerance = 4e-15 * (1.0 + std::fabs(static_cast<double>(want))) +
                             8.0 * static_cast<double>(LDBL_EPSILON * scale);
    EXPECT_NEAR(BetaDist(a, b).entropy(), static_cast<double>(want), tolerance) << name(a, b);
  }
  // The arcsine density Be(1/2, 1/2) has entropy log(pi / 4).
  EXPECT_NEAR(BetaDist(0.5, 0.5).entropy(), std::log(boost::math::constants::pi<double>() / 4.0),
              1e-15);
}

TEST(BetaDist, EntropyOfHugeParametersApproachesTheGaussian) {
  // For a, b -> inf the Beta tends to a normal of the same variance, whose entropy is
  // log(2 pi e var) / 2; the difference is O(1/a + 1/b).
  for (const auto& [a, b] :
       std::vector<std::pair<double, double>>{{1e12, 1e12}, {3e12, 1e12}, {1e15, 2e14}}) {
    const double s = a + b;
    const double gaussian = 0.5 * (std::log(2.0 * boost::math::constants::pi<double>() *
                                            boost::math::constants::e<double>()) +
                                   std::log(a) + std::log(b) - 3.0 * std::log(s));
    EXPECT_NEAR(BetaDist(a, b).entropy(), gaussian, 1e-10) << name(a, b);
  }
}

TEST(BetaDist, ModeFollowsTheDocumentedCases) {
  // Interior: (a-1)/(a+b-2), and Boost's density is indeed highest there.
  for (const auto& [a, b] :
       std::vector<std::pair<double, double>>{{3.0, 5.0}, {2.0, 2.0}, {1.5, 40.0}, {1e6, 1e6}}) {
    const double mode = BetaDist(a, b).mode();
    EXPECT_NEAR(mode, (a - 1.0) / (a + b - 2.0), 1e-15) << name(a, b);
    const Reference ref(a, b);
    const double step = 1e-4 * std::sqrt(boost::math::variance(ref));
    EXPECT_GE(boost::math::pdf(ref, mode), boost::math::pdf(ref, mode + step)) << name(a, b);
    EXPECT_GE(boost::math::pdf(ref, mode), boost::math::pdf(ref, mode - step)) << name(a, b);
  }
  // Just above 1 (a + b - 2 computed naively would lose six digits here).
  const double a1 = 1.0 + 1e-10, b1 = 1.0 + 3e-10;
  const long double a1_long = a1;  // in long double a1 + b1 - 2 is exact
  const long double exact = (a1_long - 1) / (a1_long + b1 - 2);
  EXPECT_LT(relative_error(BetaDist(a1, b1).mode(), static_cast<double>(exact)), 1e-15);
  // The edge cases, in the order the header lists them.
  struct Case {
    double a, b, mode;
  };
  for (const Case& c :
       {Case{1.0, 3.0, 0.0}, Case{0.5, 3.0, 0.0}, Case{1.0, 1.0 + 1e-12, 0.0}, Case{3.0, 1.0, 1.0},
        Case{3.0, 0.2, 1.0}, Case{1.0, 1.0, 0.5}, Case{0.5, 0.8, 0.0}, Case{0.5, 1.0, 0.0},
        Case{0.8, 0.5, 1.0}, Case{1.0, 0.5, 1.0}, Case{0.5, 0.5, 0.5}, Case{0.01, 0.01, 0.5}}) {
    EXPECT_EQ(BetaDist(c.a, c.b).mode(), c.mode) << name(c.a, c.b);
  }
}

TEST(BetaDist, CredibleIntervalHoldsTheLevelWithEqualTails) {
  for (const auto& [a, b] : kShapes) {
    const BetaDist beta(a, b);
    const Reference ref(a, b);
    // The upper tail of Be(a, b) is the lower tail of Be(b, a) seen from 1.
    const Reference mirrored(b, a);
    for (double level : {0.5, 0.9, 0.95, 0.999999}) {
      const Interval ci = beta.credible_interval(level);
      const double tail = 0.5 * (1.0 - level);
      const std::string what = name(a, b) + ", level = " + std::to_string(level);
      EXPECT_LE(0.0, ci.lower) << what;
      EXPECT_LT(ci.lower, ci.upper) << what;
      EXPECT_LE(ci.upper, 1.0) << what;
      const double below = boost::math::cdf(ref, ci.lower);
      EXPECT_LT(relative_error(below, tail), 1e-9) << what;
      const double gap_to_one = boost::math::quantile(mirrored, tail);
      if (gap_to_one > 1e-6) {
        const double above = boost::math::cdf(boost::math::complement(ref, ci.upper));
        EXPECT_LT(relative_error(above, tail), 1e-9) << what;
        EXPECT_NEAR(1.0 - below - above, level, 1e-12) << what;
      } else {
        // Doubles next to 1 are 1.1e-16 apart, too coarse to hold the tail mass accurately;
        // the bound must then be the double nearest 1 - gap.
        EXPECT_NEAR(ci.upper, 1.0 - gap_to_one, DBL_EPSILON) << what;
      }
    }
  }
}

TEST(BetaDist, SamplingIsReproducible) {
  const BetaDist beta(2.5, 4.0);
  const std::vector<double> first = beta.sample(1000, 42);
  ASSERT_EQ(first.size(), 1000u);
  EXPECT_EQ(first, beta.sample(1000, 42));
  // The first draws do not depend on how many are asked for.
  const std::vector<double> prefix = beta.sample(10, 42);
  EXPECT_TRUE(std::equal(prefix.begin(), prefix.end(), first.begin()));
  const std::vector<double> other = beta.sample(1000, 43);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < first.size(); ++i) differ += first[i] != other[i];
  EXPECT_GT(differ, 990u);
  EXPECT_TRUE(beta.sample(0, 42).empty());
}

TEST(BetaDist, SamplesHaveTheRightDistribution) {
  // Seeded, so the statistics below are fixed numbers; the bounds (5 standard errors, KS at
  // about the 0.1% level) are what a correct sampler would pass for nearly every seed.
  // Gamma(0.01) draws are often below the smallest double; a = b = 0.01 checks that the ratio
  // is still well defined.
  constexpr std::size_t kDraws = 200000;
  for (const auto& [a, b] : std::vector<std::pair<double, double>>{
           {2.5, 4.0}, {0.3, 0.7}, {0.05, 2.0}, {1.0, 1.0}, {1e3, 2e3}, {1.0, 3.0}, {0.01, 0.01}}) {
    const std::vector<double> x = BetaDist(a, b).sample(kDraws, 7);
    for (double v : x) ASSERT_TRUE(v >= 0.0 && v <= 1.0) << name(a, b) << ": draw " << v;
    const Reference ref(a, b);
    expect_moments_match(x, ref, 5.0, name(a, b));
    EXPECT_LT(ks_statistic(x, ref), 1.95 / std::sqrt(static_cast<double>(kDraws))) << name(a, b);
  }
}

TEST(BetaDist, RejectsBadParameters) {
  for (double bad : {0.0, -0.0, -1.5, kNaN, kInf, -kInf}) {
    EXPECT_THROW(BetaDist(bad, 1.0), std::invalid_argument) << bad;
    EXPECT_THROW(BetaDist(1.0, bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(BetaDist(1e308, 1e308), std::invalid_argument);  // alpha + beta overflows
  EXPECT_NO_THROW(BetaDist(5e-324, 1e300));
  // The message names the argument and its value.
  expect_invalid([] { BetaDist(-1.5, 2.0); }, {"alpha", "-1.5"});
  expect_invalid([] { BetaDist(2.0, kNaN); }, {"beta", "nan"});
}

TEST(BetaDist, RejectsBadArguments) {
  const BetaDist beta(2.0, 3.0);
  for (double bad : {-0.1, 1.5, kNaN, kInf, -kInf})
    EXPECT_THROW(beta.quantile(bad), std::invalid_argument) << bad;
  for (double bad : {0.0, 1.0, -0.5, 1.5, kNaN, kInf})
    EXPECT_THROW(beta.credible_interval(bad), std::invalid_argument) << bad;
  // Parameters far beyond any real count, where Boost's inverse cannot answer: a clear error.
  EXPECT_THROW(BetaDist(1e50, 2.0).credible_interval(0.95), std::invalid_argument);
  EXPECT_THROW(BetaDist(1e20, 1e20).credible_interval(0.95), std::invalid_argument);
  EXPECT_THROW(BetaDist(1e50, 2.0).quantile(0.5), std::invalid_argument);
  expect_invalid([&] { beta.quantile(1.5); }, {"q ", "1.5"});
  expect_invalid([&] { beta.credible_interval(1.0); }, {"level", "got 1"});
  expect_invalid([&] { beta.log_pdf(kNaN); }, {"p ", "NaN"});
  expect_invalid([&] { beta.cdf(kNaN); }, {"p ", "NaN"});
}

// ---------------------------------------------------------------------------------------------

TEST(DirichletDist, MeanAndVarianceMatchClosedForm) {
  Eigen::VectorXd alpha(4);
  alpha << 0.5, 2.0, 7.5, 1.0;
  const DirichletDist dir(alpha);
  EXPECT_EQ(dir.classes(), 4);
  EXPECT_EQ(dir.alpha(), alpha);
  const double s = 11.0;
  Eigen::VectorXd mean(4), var(4);
  for (int j = 0; j < 4; ++j) {
    mean(j) = alpha(j) / s;
    var(j) = alpha(j) * (s - alpha(j)) / (s * s * (s + 1.0));
  }
  EXPECT_LT(testing::max_relative_error(dir.mean(), mean), 1e-15);
  EXPECT_LT(testing::max_relative_error(dir.variance(), var), 1e-14);
  EXPECT_NEAR(dir.mean().sum(), 1.0, 1e-15);
}

TEST(DirichletDist, TwoClassesMatchTheBeta) {
  for (const auto& [a, b] : kShapes) {
    const DirichletDist dir(Eigen::Vector2d(a, b));
    const Reference ref(a, b);
    EXPECT_LT(relative_error(dir.mean()(0), boost::math::mean(ref)), 1e-15) << name(a, b);
    EXPECT_LT(relative_error(dir.variance()(0), boost::math::variance(ref)), 1e-14) << name(a, b);
    EXPECT_LT(relative_error(dir.variance()(1), boost::math::variance(ref)), 1e-14) << name(a, b);
    EXPECT_DOUBLE_EQ(dir.mean()(0), BetaDist(a, b).mean());
    EXPECT_DOUBLE_EQ(dir.variance()(0), BetaDist(a, b).variance());
  }
  // And the first coordinate of its draws is Beta distributed.
  const Eigen::MatrixXd x = DirichletDist(Eigen::Vector2d(0.4, 3.0)).sample(200000, 5);
  std::vector<double> first(x.col(0).data(), x.col(0).data() + x.rows());
  EXPECT_LT(ks_statistic(first, Reference(0.4, 3.0)), 1.95 / std::sqrt(200000.0));
}

TEST(DirichletDist, SamplesSumToOneAndMatchTheMoments) {
  Eigen::VectorXd alpha(4);
  alpha << 0.3, 2.0, 7.5, 1.0;
  const double s = alpha.sum();
  const Eigen::MatrixXd x = DirichletDist(alpha).sample(200000, 11);
  ASSERT_TRUE(x.rows() == 200000 && x.cols() == 4);
  EXPECT_TRUE((x.array() >= 0.0).all() && (x.array() <= 1.0).all());
  EXPECT_LT(((x.rowwise().sum().array() - 1.0).abs()).maxCoeff(), 1e-14);
  // Each marginal p_j is Be(alpha_j, s - alpha_j).
  for (Eigen::Index j = 0; j < 4; ++j) {
    std::vector<double> column(x.col(j).data(), x.col(j).data() + x.rows());
    expect_moments_match(column, Reference(alpha(j), s - alpha(j)), 5.0,
                         "class " + std::to_string(j));
  }
}

TEST(DirichletDist, SamplingIsReproducible) {
  const DirichletDist dir(Eigen::Vector3d(0.01, 1.0, 4.0));
  const Eigen::MatrixXd first = dir.sample(500, 99);
  EXPECT_EQ(first, dir.sample(500, 99));
  EXPECT_EQ(first.topRows(20), dir.sample(20, 99));
  EXPECT_NE(first, dir.sample(500, 100));
  EXPECT_FALSE(first.array().isNaN().any());  // even with a tiny alpha_1
  EXPECT_EQ(dir.sample(0, 99).rows(), 0);
}

TEST(DirichletDist, RejectsBadInput) {
  // Braces: with parentheses the statement is a declaration (clang says so; GCC does not).
  EXPECT_THROW(DirichletDist{Eigen::VectorXd()}, std::invalid_argument);
  EXPECT_THROW(DirichletDist(Eigen::VectorXd::Ones(1)), std::invalid_argument);
  for (double bad : {0.0, -2.0, kNaN, kInf, -kInf}) {
    EXPECT_THROW(DirichletDist(Eigen::Vector3d(1.0, 2.0, bad)), std::invalid_argument) << bad;
    EXPECT_THROW(DirichletDist(Eigen::Vector2d(bad, 2.0)), std::invalid_argument) << bad;
  }
  EXPECT_THROW(DirichletDist(Eigen::Vector2d(1e308, 1e308)), std::invalid_argument);
  expect_invalid([] { DirichletDist(Eigen::Vector3d(1.0, 2.0, -0.25)); }, {"alpha[2]", "-0.25"});
  expect_invalid([] { DirichletDist(Eigen::VectorXd::Ones(1)); }, {"2 classes", "got 1"});
}

}  // namespace
}  // namespace smoothbeta
