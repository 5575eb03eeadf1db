// The active-learning criteria (Table 1, Eq. 12-13 and the two bandit criteria) against their
// formulas, computed here in long double or through Boost directly.
#include "smoothbeta/acquisition.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <boost/math/special_functions/beta.hpp>
#include <boost/math/special_functions/digamma.hpp>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace smoothbeta {
namespace {

struct Params {
  double a, b;
};

const std::vector<Params> kParams = {{1, 1},   {0.3, 0.7}, {2, 5},  {5, 2},
                                     {40, 38}, {1e-3, 2},  {1e4, 3}, {7.5, 7.5}};

long double mean_ld(Params p) { return static_cast<long double>(p.a) / (p.a + p.b); }
long double variance_ld(Params p) {
  const long double a = p.a, b = p.b, s = a + b;
  return a * b / (s * s * (s + 1));
}

TEST(Criterion, ClosedFormsMatchTable1AndEq12And13) {
  for (const Params p : kParams) {
    SCOPED_TRACE(std::to_string(p.a) + ", " + std::to_string(p.b));
    const double m = static_cast<double>(mean_ld(p));
    const double v = static_cast<double>(variance_ld(p));
    EXPECT_EQ(Criterion::random()(p.a, p.b), 0.0);
    EXPECT_NEAR(Criterion::mean()(p.a, p.b), m, 1e-15);
    EXPECT_NEAR(Criterion::variance()(p.a, p.b), v, 1e-15 * v);
    EXPECT_NEAR(Criterion::expected_improvement()(p.a, p.b),
                static_cast<double>(mean_ld(p) * variance_ld(p)), 1e-14 * m * v);
    EXPECT_NEAR(Criterion::extreme_improvement()(p.a, p.b),
                static_cast<double>(std::fabs(mean_ld(p) - 0.5L) * variance_ld(p)),
                1e-14 * v + 1e-300);
  }
}

TEST(Criterion, EntropyIsTable1) {
  for (const Params p : kParams) {
    if (p.a > 1e3) continue;  // the textbook form cancels catastrophically there
    const double a = p.a, b = p.b;
    const double expected = std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b) -
                            (a - 1) * boost::math::digamma(a) - (b - 1) * boost::math::digamma(b) +
                            (a + b - 2) * boost::math::digamma(a + b);
    EXPECT_NEAR(Criterion::entropy()(a, b), expected, 1e-11 * std::max(1.0, std::fabs(expected)))
        << a << ", " << b;
  }
}

TEST(Criterion, UpperBoundIsTheLevelQuantile) {
  for (const double level : {0.5, 0.9, 0.975}) {
    const Criterion ucb = Criterion::upper_bound(level);
    EXPECT_EQ(ucb.level(), level);
    for (const Params p : kParams) {
      const double q = ucb(p.a, p.b);
      ASSERT_GE(q, 0.0);
      ASSERT_LE(q, 1.0);
      if (q > 0.0 && q < 1.0) {
        EXPECT_NEAR(boost::math::ibeta(p.a, p.b, q), level, 1e-9);
      }
    }
  }
  EXPECT_THROW(Criterion::upper_bound(0.0), std::invalid_argument);
  EXPECT_THROW(Criterion::upper_bound(1.0), std::invalid_argument);
}

TEST(Criterion, ThompsonDrawsAreSeededAndFollowTheBeta) {
  const Criterion t = Criterion::thompson();
  EXPECT_TRUE(t.is_random_draw());
  EXPECT_EQ(t(2, 5, 9, 4), t(2, 5, 9, 4));
  EXPECT_NE(t(2, 5, 9, 4), t(2, 5, 9, 5));
  EXPECT_NE(t(2, 5, 9, 4), t(2, 5, 10, 4));
  // Draws of many points with the same posterior: the sample mean and variance of Be(2, 5).
  const int m = 40000;
  const Eigen::VectorXd draws =
      t.score(Eigen::VectorXd::Constant(m, 2.0), Eigen::VectorXd::Constant(m, 5.0), 17);
  EXPECT_GE(draws.minCoeff(), 0.0);
  EXPECT_LE(draws.maxCoeff(), 1.0);
  const double mean = draws.mean();
  const double var = (draws.array() - mean).square().mean();
  EXPECT_NEAR(mean, 2.0 / 7.0, 4 * std::sqrt(variance_ld({2, 5}) / m));
  EXPECT_NEAR(var, static_cast<double>(variance_ld({2, 5})), 0.03 * var);
}

TEST(Criterion, ScoresDoNotDependOnTheThreadCount) {
  const int m = 20000;
  Eigen::VectorXd a(m), b(m);
  for (int i = 0; i < m; ++i) {
    a(i) = 0.5 + (i % 97) * 0.3;
    b(i) = 0.2 + (i % 31) * 0.7;
  }
  for (const Criterion& c : {Criterion::thompson(), Criterion::entropy(), Criterion::upper_bound()}) {
    omp_set_num_threads(1);
    const Eigen::VectorXd one = c.score(a, b, 3);
    omp_set_num_threads(2);
    const Eigen::VectorXd two = c.score(a, b, 3);
    EXPECT_TRUE(one == two) << c.name();
    for (int i = 0; i < m; i += 997) EXPECT_EQ(one(i), c(a(i), b(i), 3, i)) << c.name();
  }
}

TEST(Criterion, CustomIsCalledInOrderAndNaNIsAnError) {
  std::vector<double> seen;
  const Criterion c = Criterion::custom("alpha-only", [&](double a, double b) {
    seen.push_back(a);
    return a - b;
  });
  EXPECT_EQ(c.kind(), CriterionKind::kCustom);
  EXPECT_EQ(c.name(), "alpha-only");
  const Eigen::VectorXd s = c.score(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(3, 2, 1));
  EXPECT_EQ(s, Eigen::Vector3d(-2, 0, 2));
  EXPECT_EQ(seen, (std::vector<double>{1, 2, 3}));

  const Criterion nan = Criterion::custom("nan", [](double, double) { return std::nan(""); });
  try {
    nan.score(Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Criterion::custom("", [](double, double) { return 0.0; }), std::invalid_argument);
  EXPECT_THROW(Criterion::custom("none", nullptr), std::invalid_argument);
}

TEST(Criterion, BadParametersNameThePoint) {
  Eigen::VectorXd a = Eigen::VectorXd::Ones(6000), b = Eigen::VectorXd::Ones(6000);
  a(4321) = 0.0;
  a(5000) = std::nan("");
  try {
    Criterion::variance().score(a, b);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 4321"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Criterion::mean()(1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(Criterion::mean().score(Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(2)),
               std::invalid_argument);
}

TEST(Criterion, ParsesEveryName) {
  for (const std::string name : {"random", "mean", "entropy", "variance", "ei", "ei-extreme",
                                  "thompson"})
    EXPECT_EQ(parse_criterion(name).name(), name);
  EXPECT_EQ(parse_criterion("ei").kind(), CriterionKind::kExpectedImprovement);
  EXPECT_EQ(parse_criterion("ei-extreme").kind(), CriterionKind::kExtremeImprovement);
  EXPECT_EQ(parse_criterion("ucb").level(), 0.95);
  EXPECT_EQ(parse_criterion("ucb:0.8").level(), 0.8);
  for (const std::string bad : {"", "EI", "ucb:", "ucb:x", "ucb:1.5", "ucb:0.5x", "ucb:-0.5"}) {
    try {
      parse_criterion(bad);
      FAIL() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad.empty() ? "criterion" : bad), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace smoothbeta
