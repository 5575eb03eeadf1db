// The adaptive prior: the logistic regression of its mean and its approximate leave-one-out
// against refits, where the regression is trusted, the strength's gradient, the model far from
// every trial, the search, the pool cache and model files.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "loo_problem.hpp"  // white-box: the strength's gradient
#include "smoothbeta/active.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/loo_loss.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/model_file.hpp"
#include "smoothbeta/prior_mean.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing::random_matrix;

// Outcomes of a logistic trend in the first two features (classes = 2) or a softmax of three
// linear logits (classes = 3), with the third feature irrelevant.
struct Data {
  RowMatrix x, counts;
};
Data trend(Index n, Index classes, std::uint64_t seed) {
  Data d{random_matrix(n, 3, seed, -2.0, 2.0), RowMatrix::Zero(n, classes)};
  const RowMatrix u = random_matrix(n, 1, seed + 1, 0.0, 1.0);
  for (Index i = 0; i < n; ++i) {
    std::vector<double> logit = {1.5 * d.x(i, 0) - d.x(i, 1), 0.0, 0.7 * d.x(i, 1)};
    double total = 0.0;
    for (Index c = 0; c < classes; ++c) total += std::exp(logit[static_cast<std::size_t>(c)]);
    double acc = 0.0;
    Index pick = classes - 1;
    for (Index c = 0; c < classes; ++c) {
      acc += std::exp(logit[static_cast<std::size_t>(c)]) / total;
      if (u(i, 0) < acc) {
        pick = c;
        break;
      }
    }
    d.counts(i, pick) = 1.0;
  }
  return d;
}

RowMatrix without(const RowMatrix& m, Index row) {
  RowMatrix out(m.rows() - 1, m.cols());
  out << m.topRows(row), m.bottomRows(m.rows() - row - 1);
  return out;
}

// The approximate leave-one-out mean of a trial against the regression refitted without it at
// the same penalty: one Newton step from the full fit is close for a smooth penalised loss.
TEST(AdaptivePrior, ApproximateLeaveOneOutIsCloseToRefits) {
  for (Index classes : {2, 3}) {
    const Data d = trend(120, classes, 3);
    const std::vector<Index> features = {0, 1, 2};
    const PriorMeanFit fit =
        fit_prior_mean(d.x, d.counts, features, Loss::kPseudoLikelihood, {1.0});
    ASSERT_EQ(fit.loo_mean.rows(), 120);
    double worst = 0.0;
    for (Index i : {0, 7, 33, 64, 119}) {
      const PriorMeanFit refit = fit_prior_mean(without(d.x, i), without(d.counts, i), features,
                                                Loss::kPseudoLikelihood, {1.0});
      const RowMatrix m = refit.mean.mean(d.x.row(i));
      for (Index c = 0; c < classes; ++c)
        worst = std::max(worst, std::abs(m(0, c) - fit.loo_mean(i, c)));
    }
    EXPECT_LT(worst, 2e-3) << classes << " classes";
    // And the full fit's own means differ from both by more: the approximation is not a copy.
    EXPECT_GT((fit.mean.mean(d.x) - fit.loo_mean).cwiseAbs().maxCoeff(), 5 * worst);
  }
}

TEST(AdaptivePrior, TheRegressionFindsTheTrendAndItsPenalty) {
  const Data d = trend(400, 2, 5);
  const PriorMeanFit fit = fit_prior_mean(d.x, d.counts, {0, 1, 2}, Loss::kLeastSquares);
  // Standardised weights: about 1.5 sd(x0) and -sd(x1) (sd of U(-2, 2) is 1.15), nothing for x2.
  const RowMatrix& b = fit.mean.coefficients;
  EXPECT_NEAR(b(0, 1), 1.5 * 1.155, 0.6);
  EXPECT_NEAR(b(0, 2), -1.155, 0.5);
  EXPECT_LT(std::abs(b(0, 3)), 0.3);
  EXPECT_GT(fit.mean.lambda, 0.0);
  // With no feature, the overall rate.
  const PriorMeanFit flat = fit_prior_mean(d.x, d.counts, {}, Loss::kLeastSquares);
  const double rate = d.counts.col(0).mean();
  EXPECT_NEAR(flat.mean.mean(d.x.topRows(1))(0, 0), rate, 1e-9);
  EXPECT_THROW(fit_prior_mean(d.x.topRows(1), d.counts.topRows(1), {0}, Loss::kLeastSquares),
               std::invalid_argument);
}

SmoothedBeta beta_of(const Data& d, const VectorXd& w) {
  return SmoothedBeta(d.x, d.counts.col(0), d.counts.col(1), w);
}

// Far from every trial the kernel sums vanish, the regression is not trusted and the posterior
// mean is the trials' overall rate of success.
TEST(AdaptivePrior, FarFromTheTrialsThePosteriorMeanIsTheBaseRate) {
  const Data d = trend(150, 2, 7);
  SmoothedBeta model = beta_of(d, VectorXd::Constant(3, 50.0));
  const PriorMeanFit fit = fit_prior_mean(d.x, d.counts, {0, 1}, Loss::kLeastSquares);
  model.set_adaptive_prior(AdaptivePrior{3.0, fit.mean});
  RowMatrix far(2, 3);
  far << 40.0, -35.0, 0.0, -30.0, 30.0, 60.0;
  const BetaPosterior p = model.posterior(far);
  const double rate = d.counts.col(0).sum() / 150.0;
  for (Index q = 0; q < 2; ++q) {
    EXPECT_NEAR(p.alpha(q), 3.0 * rate, 1e-12);
    EXPECT_NEAR(p.beta(q), 3.0 * (1.0 - rate), 1e-12);
  }
  // Where the logistic regression alone would have been nearly certain.
  const double eta = fit.mean.coefficients(0, 0) +
                     fit.mean.coefficients(0, 1) * (40.0 - fit.mean.center(0)) / fit.mean.scale(0) +
                     fit.mean.coefficients(0, 2) * (-35.0 - fit.mean.center(1)) / fit.mean.scale(1);
  EXPECT_GT(1.0 / (1.0 + std::exp(-eta)), 1.0 - 1e-9);
  // A constant prior would have said 1/2 there.
  SmoothedBeta fixed = beta_of(d, VectorXd::Constant(3, 50.0));
  EXPECT_DOUBLE_EQ(fixed.posterior(far).mean()(0), 0.5);
  // Near the trials: prior plus kernel counts, the pool cache agreeing.
  const RowMatrix pool = random_matrix(40, 3, 9, -2.0, 2.0);
  const BetaPosterior near = model.posterior(pool);
  fixed.set_precision(model.precision());
  const BetaPosterior counts = fixed.posterior(pool);
  const RowMatrix mp = fit.mean.mean(pool);
  PoolCache cache(model, pool);
  for (Index q = 0; q < pool.rows(); ++q) {
    EXPECT_NEAR(near.alpha(q), counts.alpha(q) - 1.0 + 3.0 * mp(q, 0), 1e-12);
    EXPECT_NEAR(cache.alpha()(q), near.alpha(q), 1e-12);
  }
  // Bad priors are refused, and a constant prior ends the adaptive one.
  PriorMean bad = fit.mean;
  bad.features = {0, 5};
  EXPECT_THROW(model.set_adaptive_prior(AdaptivePrior{3.0, bad}), std::invalid_argument);
  EXPECT_THROW(model.set_adaptive_prior(AdaptivePrior{0.0, fit.mean}), std::invalid_argument);
  model.set_prior(1.0, 1.0);
  EXPECT_EQ(model.adaptive_prior(), nullptr);
}

// d loss / d strength against central differences of the loss itself (row means fixed).
TEST(AdaptivePrior, TheStrengthsGradientMatchesFiniteDifferences) {
  const Data d = trend(90, 2, 11);
  const SmoothedBeta model = beta_of(d, VectorXd::Constant(3, 2.0));
  const PriorMeanFit fit = fit_prior_mean(d.x, d.counts, {0, 1, 2}, Loss::kLeastSquares);
  for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood}) {
    const internal::LooProblem problem(model.engine(), loss, true);
    const VectorXd v = problem.to_standard(VectorXd::Constant(3, 2.0));
    internal::PriorTerms terms{Eigen::Vector2d(1.0, 1.0), 1.0,
                               std::make_shared<const RowMatrix>(fit.loo_mean), 2.5};
    internal::PriorGradient g;
    problem.evaluate(v, nullptr, nullptr, &terms, &g);
    const auto at = [&](double s) {
      internal::PriorTerms t = terms;
      t.strength = s;
      return problem.evaluate(v, nullptr, nullptr, &t);
    };
    const double h = 1e-2;
    const double fd =
        (at(2.5 - 2 * h) - 8 * at(2.5 - h) + 8 * at(2.5 + h) - at(2.5 + 2 * h)) / (12 * h);
    EXPECT_NEAR(g.strength, fd, 1e-6 * std::max(1.0, std::abs(fd))) << to_string(loss);
  }
}

// Sparse trials of a logistic trend: the adaptive prior carries the trend where the kernels
// see no trial, and the loss falls below both other options'.
TEST(AdaptivePrior, TheSearchLearnsItAndLowersTheLoss) {
  const Data d = trend(120, 2, 13);
  BandwidthOptions o;
  SmoothedBeta fixed = beta_of(d, VectorXd::Ones(3)), learned = fixed, adaptive = fixed;
  const double a = learn_precision(fixed, o).loss;
  o.prior = PriorMode::kLearned;
  const double b = learn_precision(learned, o).loss;
  o.prior = PriorMode::kAdaptive;
  const BandwidthSummary c = learn_precision(adaptive, o);
  EXPECT_LT(c.loss, a);
  EXPECT_LT(c.loss, b);
  ASSERT_NE(adaptive.adaptive_prior(), nullptr);
  EXPECT_EQ(adaptive.adaptive_prior()->strength, c.prior_strength);
  // The regression reads only features the kernel uses.
  for (const Index k : adaptive.adaptive_prior()->mean.features)
    EXPECT_GT(adaptive.precision()(k), 0.0);
  EXPECT_NE(c.brief_report().find("adaptive prior"), std::string::npos);
  // The strength stays within its bounds (searched as its log): at least one trial's worth.
  EXPECT_EQ(o.strength_lower, 1.0);
  EXPECT_GE(c.prior_strength, o.strength_lower * (1.0 - 1e-12));
  BandwidthOptions weak = o;
  weak.strength_lower = 0.0;
  EXPECT_THROW(weak.validate(3), std::invalid_argument);
  ASSERT_LT(c.prior_strength, 5.0);  // so that the bound below is what holds it
  weak.strength_lower = 5.0;
  SmoothedBeta strong = fixed;
  EXPECT_GE(learn_precision(strong, weak).prior_strength, 5.0 - 1e-12);
  // The loss reported is the search's (leave-one-out means of the regression); the model's
  // own loss uses the regression fitted on all trials, and is lower.
  EXPECT_LE(loo_loss(adaptive, adaptive.precision(), o.loss, false).value, c.loss + 1e-12);
  // A Dirichlet model of 3 classes too, through the staged search.
  const Data d3 = trend(300, 3, 17);
  SmoothedDirichlet dir(d3.x, d3.counts, VectorXd::Ones(3), VectorXd::Ones(3)), dir_fixed = dir;
  o.method = SearchMethod::kStaged;
  o.warm_start_trials = 100;
  o.held_out = 150;
  const BandwidthSummary s = learn_precision(dir, o);
  o.prior = PriorMode::kFixed;
  EXPECT_LT(s.loss, learn_precision(dir_fixed, o).loss);
  EXPECT_EQ(dir.adaptive_prior()->mean.classes(), 3);
  // Past final_exact_limit the reported loss is over final_held_out rows.
  SmoothedDirichlet subset = dir_fixed;
  o.prior = PriorMode::kAdaptive;
  o.final_exact_limit = 200;
  o.final_held_out = 150;
  const BandwidthSummary t = learn_precision(subset, o);
  EXPECT_EQ(t.loss_rows, 150);
  EXPECT_TRUE(std::isfinite(t.loss) && t.prior_strength > 0.0);
}

// The trust g(x) against a brute-force distance to the reference, the regression undamped on
// a reference row, the reach one of the grid's multiples of the trials' spacing.
TEST(AdaptivePrior, TheRegressionIsTrustedNearItsTrials) {
  const Data d = trend(200, 2, 23);
  const PriorMeanFit fit = fit_prior_mean(d.x, d.counts, {0, 1}, Loss::kPseudoLikelihood);
  const PriorMean& m = fit.mean;
  ASSERT_EQ(m.reference.rows(), 200);  // fewer trials than kPriorReferenceRows: all of them
  ASSERT_EQ(m.base.size(), 2);
  EXPECT_NEAR(m.base(0), d.counts.col(0).sum() / 200.0, 1e-15);
  // Each trial's distance to its nearest neighbour, standardised as the regression does.
  std::vector<double> nearest;
  const auto z = [&](const RowMatrix& x, Index i, Index k) {
    return (x(i, k) - m.center(k)) / m.scale(k);
  };
  for (Index i = 0; i < 200; ++i) {
    double best = 1e300;
    for (Index j = 0; j < 200; ++j) {
      if (j == i) continue;
      const double a = z(d.x, i, 0) - z(d.x, j, 0), b = z(d.x, i, 1) - z(d.x, j, 1);
      best = std::min(best, a * a + b * b);
    }
    nearest.push_back(std::sqrt(best));
  }
  std::nth_element(nearest.begin(), nearest.begin() + 100, nearest.end());
  const double ratio = m.reach / nearest[100];
  EXPECT_TRUE(ratio == 4.0 || ratio == 2.0 || ratio == 1.0 || ratio == 0.5) << ratio;
  // On a trial the trust is 1 and the mean is the plain regression's.
  const RowMatrix on = d.x.row(17);
  EXPECT_EQ(m.trust(on)(0), 1.0);
  const double eta = m.coefficients(0, 0) + m.coefficients(0, 1) * z(d.x, 17, 0) +
                     m.coefficients(0, 2) * z(d.x, 17, 1);
  EXPECT_NEAR(m.mean(on)(0, 0), 1.0 / (1.0 + std::exp(-eta)), 1e-14);
  // Off the trials: exp(-(dist / reach)^2 / 2), and the mean between the regression and the
  // base rate in that proportion; the third feature is not read.
  const RowMatrix off = random_matrix(30, 3, 29, -6.0, 6.0);
  const VectorXd g = m.trust(off);
  for (Index q = 0; q < off.rows(); ++q) {
    double best = 1e300;
    for (Index j = 0; j < 200; ++j) {
      const double a = z(off, q, 0) - z(d.x, j, 0), b = z(off, q, 1) - z(d.x, j, 1);
      best = std::min(best, a * a + b * b);
    }
    EXPECT_NEAR(g(q), std::exp(-0.5 * best / (m.reach * m.reach)), 1e-12) << q;
    const double e = m.coefficients(0, 0) + m.coefficients(0, 1) * z(off, q, 0) +
                     m.coefficients(0, 2) * z(off, q, 1);
    const double plain = 1.0 / (1.0 + std::exp(-e));
    EXPECT_NEAR(m.mean(off)(q, 0), std::max(m.base(0) + g(q) * (plain - m.base(0)), 1e-12), 1e-12);
  }
  EXPECT_LT(g.minCoeff(), 1e-3);  // some of the queries are far
  EXPECT_GT(g.maxCoeff(), 0.1);   // and some near enough to keep part of the regression
  // Without a feature nothing is damped: the intercept is the base rate already.
  const PriorMeanFit flat = fit_prior_mean(d.x, d.counts, {}, Loss::kLeastSquares);
  EXPECT_EQ(flat.mean.reference.rows(), 0);
  EXPECT_EQ(flat.mean.trust(off)(0), 1.0);
  // Bad trust settings are refused by name.
  PriorMean bad = m;
  bad.reach = 0.0;
  EXPECT_THROW(bad.validate(3, 2), std::invalid_argument);
  bad = m;
  bad.base(0) = 1.5;
  EXPECT_THROW(bad.validate(3, 2), std::invalid_argument);
  bad = m;
  bad.reference.resize(3, 1);
  bad.reference.setZero();
  EXPECT_THROW(bad.validate(3, 2), std::invalid_argument);
}

// A prior a file could hold but no fit makes: a scale of 1e-313, a reach whose square is 0.
// Its means stay finite, in (0, 1) and summing to 1; a coefficient past 1e100 is refused.
TEST(AdaptivePrior, ExtremeValuesOfAFileGiveFiniteMeans) {
  PriorMean m;
  m.features = {0, 1};
  m.center = (VectorXd(2) << 0.5, 0.5).finished();
  m.scale = (VectorXd(2) << 0.3, 2.25e-313).finished();
  m.coefficients = (RowMatrix(1, 3) << 0.7, 1.5, -1.1).finished();
  m.base = (VectorXd(2) << 0.6, 0.4).finished();
  m.reference = (RowMatrix(2, 2) << 0.0, 0.0, 1.0, -1.0).finished();
  for (const double reach : {1e-200, 1.0, 1e200}) {
    m.reach = reach;
    m.validate(2, 2);
    const RowMatrix x = (RowMatrix(3, 2) << 0.0, 0.0, 0.5, 0.5, 1e300, -1e300).finished();
    const RowMatrix p = m.mean(x);
    for (Index i = 0; i < 3; ++i) {
      EXPECT_TRUE(p.row(i).allFinite()) << reach << " " << i;
      EXPECT_GT(p.row(i).minCoeff(), 0.0);
      EXPECT_NEAR(p.row(i).sum(), 1.0, 1e-15);
    }
  }
  m.coefficients(0, 1) = 1e101;
  EXPECT_THROW(m.validate(2, 2), std::invalid_argument);
}

// Past kPriorReferenceRows trials the reference is that many of them, evenly spaced.
TEST(AdaptivePrior, TheReferenceKeepsAtMostItsRows) {
  const Data d = trend(kPriorReferenceRows * 2 + 3, 2, 31);
  const PriorMeanFit fit = fit_prior_mean(d.x, d.counts, {0, 1, 2}, Loss::kLeastSquares, {1.0});
  ASSERT_EQ(fit.mean.reference.rows(), kPriorReferenceRows);
  const Index n = d.x.rows();
  for (const Index j : {Index{0}, Index{1}, kPriorReferenceRows - 1}) {
    const Index i = j * n / kPriorReferenceRows;
    for (Index k = 0; k < 3; ++k)
      EXPECT_EQ(fit.mean.reference(j, k), (d.x(i, k) - fit.mean.center(k)) / fit.mean.scale(k));
  }
}

TEST(AdaptivePrior, ModelFilesKeepIt) {
  const Data d = trend(60, 3, 19);
  SmoothedDirichlet model(d.x, d.counts, VectorXd::Constant(3, 0.5), VectorXd::Ones(3));
  model.set_adaptive_prior(
      AdaptivePrior{4.25, fit_prior_mean(d.x, d.counts, {0, 2}, Loss::kLeastSquares).mean});
  ModelMetadata meta;
  meta.prior = "adaptive";
  const LoadedModel back =
      deserialize_model(serialize_model(model, ModelKind::kDirichlet, meta), "adaptive.sbm");
  ASSERT_NE(back.engine.adaptive_prior(), nullptr);
  EXPECT_TRUE(*back.engine.adaptive_prior() == *model.adaptive_prior());
  EXPECT_EQ(back.metadata.prior, "adaptive");
  const RowMatrix q = random_matrix(5, 3, 21, -3.0, 3.0);
  EXPECT_TRUE(back.engine.posterior(q) == model.posterior(q));
}

}  // namespace
}  // namespace smoothbeta
