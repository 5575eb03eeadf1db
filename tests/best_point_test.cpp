// The point the hand is sent to (control.hpp: best_point): each rule against scores worked out
// here in closed form, the restriction to the object, and the rule names.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "smoothbeta/control.hpp"

namespace smoothbeta {
namespace {

// Posteriors Be(a_k, 1): mean a / (a + 1), and the q-quantile q^(1/a) in closed form.
BetaPosterior posteriors(const std::vector<double>& a, const std::vector<double>& b) {
  BetaPosterior p;
  p.alpha = Eigen::Map<const VectorXd>(a.data(), static_cast<Index>(a.size()));
  p.beta = Eigen::Map<const VectorXd>(b.data(), static_cast<Index>(b.size()));
  return p;
}

TEST(BestPoint, TheLowerBoundPrefersSupportedSuccessToALoneLuckyPixel) {
  // Candidate 1 has the highest mean (5 / 6) but little support; candidate 2 a lower mean
  // (2 / 3) and a far tighter posterior.
  const BetaPosterior p = posteriors({1.0, 5.0, 40.0, 1.0}, {1.0, 1.0, 20.0, 3.0});
  BestPointOptions mean = parse_best_rule("mean");
  EXPECT_EQ(best_point(p, 2, 2, {}, mean).candidate, 1);
  BestPointOptions lower = parse_best_rule("lower");
  lower.level = 0.9;  // Be(5, 1) and Be(40, 20) at 5 %
  const BestPoint chosen = best_point(p, 2, 2, {}, lower);
  EXPECT_EQ(chosen.candidate, 2);
  // Be(5, 1)'s 5 % quantile is 0.05^(1/5) = 0.549; Be(40, 20)'s is near 2/3 - 1.645 sd = 0.565.
  const VectorXd scores = best_point_scores(p, 2, 2, lower);
  EXPECT_NEAR(scores(1), std::pow(0.05, 1.0 / 5.0), 1e-9);
  EXPECT_NEAR(scores(0), 0.05, 1e-9);  // Be(1, 1) is uniform
  const double sd = std::sqrt(40.0 * 20.0 / (60.0 * 60.0 * 61.0));
  EXPECT_NEAR(scores(2), 2.0 / 3.0 - 1.6449 * sd, 0.01);
  EXPECT_DOUBLE_EQ(chosen.score, scores(2));
  EXPECT_FALSE(chosen.on_object);
}

TEST(BestPoint, OnlyTheObjectsCandidatesCountWhenItIsMarked) {
  const BetaPosterior p =
      posteriors({9.0, 2.0, 3.0, 1.0, 1.0, 4.0}, {1.0, 1.0, 1.0, 1.0, 1.0, 1.0});
  BestPointOptions rule = parse_best_rule("mean+object");
  const std::vector<unsigned char> object{0, 1, 1, 0, 0, 1};
  const BestPoint chosen = best_point(p, 2, 3, object, rule);
  EXPECT_EQ(chosen.candidate, 5);  // 4 / 5, the best of 2 / 3, 3 / 4, 4 / 5
  EXPECT_TRUE(chosen.on_object);
  EXPECT_EQ(best_point(p, 2, 3, {}, rule).candidate, 0);  // no segmentation: every candidate
  EXPECT_EQ(best_point(p, 2, 3, std::vector<unsigned char>(6, 0), rule).candidate, 0);  // no object
  rule.object_only = false;
  EXPECT_EQ(best_point(p, 2, 3, object, rule).candidate, 0);
  EXPECT_THROW(best_point(p, 2, 3, std::vector<unsigned char>(5, 1), rule), std::invalid_argument);
  EXPECT_THROW(best_point(p, 3, 3, {}, rule), std::invalid_argument);
}

TEST(BestPoint, TheRobustRuleTakesTheBroadPlateauOverTheSpike) {
  // One row of 11: a spike of mean 0.9 at 1, a plateau of 0.7 over 6..10.
  std::vector<double> a(11, 1.0), b(11, 9.0);
  a[1] = 9.0, b[1] = 1.0;
  for (int k = 6; k <= 10; ++k)
    a[static_cast<std::size_t>(k)] = 7.0, b[static_cast<std::size_t>(k)] = 3.0;
  const BetaPosterior p = posteriors(a, b);
  BestPointOptions rule = parse_best_rule("robust");
  rule.control.sigma = 1.0;
  rule.control.border = BorderRule::kRenormalise;
  EXPECT_EQ(best_point(p, 1, 11, {}, parse_best_rule("mean")).candidate, 1);
  const Index k = best_point(p, 1, 11, {}, rule).candidate;
  EXPECT_GE(k, 7);
  EXPECT_LE(k, 10);
}

TEST(BestPoint, RuleNamesRoundTripAndBadOnesAreRefusedByName) {
  const std::vector<std::string> names = best_rule_names();
  ASSERT_EQ(names.size(), 8u);
  EXPECT_EQ(names.front(), best_rule_name(BestPointOptions{}));
  for (const std::string& name : names) EXPECT_EQ(best_rule_name(parse_best_rule(name)), name);
  EXPECT_EQ(parse_best_rule("robust-lower+object").score, BestScore::kRobustLower);
  try {
    parse_best_rule("median");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'median' is not a best-point rule"), std::string::npos);
  }
  BestPointOptions bad;
  bad.level = 1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta
