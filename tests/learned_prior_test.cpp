// A learned prior and count weight (issue 15, item 1): the leave-one-out loss at a prior and
// weight of one's own against plain loops, its gradient in them against finite differences,
// the search that learns them, and the model's count weight in the posterior and the pool cache.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "smoothbeta/active.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/kernel.hpp"
#include "smoothbeta/loo_loss.hpp"
#include "smoothbeta/model.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing::random_matrix;
using testing::relative_error;

// The loss written out: row i's parameters prior + weight * sum_{j != i} k_ij y_j. class_summed:
// the Dirichlet least squares (every class), else Eq. 10 on class 0.
double plain_loss(const RowMatrix& x, const RowMatrix& y, const VectorXd& w, const VectorXd& prior,
                  double weight, Loss loss, bool class_summed) {
  const Index n = x.rows();
  double total = 0.0;
  for (Index i = 0; i < n; ++i) {
    VectorXd a = prior;
    for (Index j = 0; j < n; ++j) {
      if (j == i) continue;
      double e = 0.0;
      for (Index k = 0; k < x.cols(); ++k) e += w(k) * std::pow(x(i, k) - x(j, k), 2);
      a += weight * std::exp(-0.5 * e) * y.row(j).transpose();
    }
    const double big_a = a.sum(), count = y.row(i).sum();
    if (loss == Loss::kLeastSquares) {
      for (Index c = 0; c < (class_summed ? y.cols() : 1); ++c)
        total += std::pow(a(c) / big_a - y(i, c) / count, 2);
    } else {
      double lp = std::lgamma(count + 1) + std::lgamma(big_a) - std::lgamma(big_a + count);
      for (Index c = 0; c < y.cols(); ++c)
        lp += std::lgamma(a(c) + y(i, c)) - std::lgamma(a(c)) - std::lgamma(y(i, c) + 1);
      total -= lp;
    }
  }
  return total / static_cast<double>(n);
}

// Trials with several counts each (so that the pseudo-likelihood sees the weight).
struct Data {
  RowMatrix x, y;
};
Data data(Index n, Index d, Index classes, std::uint64_t seed) {
  Data out{random_matrix(n, d, seed, -1.0, 1.0), random_matrix(n, classes, seed + 1, 0.0, 4.0)};
  out.y = out.y.array().floor();
  for (Index i = 0; i < n; ++i)
    if (out.y.row(i).sum() == 0.0) out.y(i, i % classes) = 1.0;
  return out;
}

LossValue loss_of(const Data& p, bool dirichlet, const VectorXd& w, const VectorXd& prior,
                  double weight, Loss loss) {
  if (dirichlet)
    return loo_loss(SmoothedDirichlet(p.x, p.y, w, VectorXd::Ones(p.y.cols())), w, prior, weight,
                    loss);
  return loo_loss(SmoothedBeta(p.x, p.y.col(0), p.y.col(1), w), w, prior, weight, loss);
}

TEST(LearnedPrior, LossAtAPriorAndWeightMatchesPlainLoops) {
  const Data beta = data(40, 3, 2, 1), dir = data(300, 2, 3, 3);  // 300: several row tiles
  VectorXd w(3), prior2(2), prior3(3);
  w << 2.0, 0.0, 6.0;
  prior2 << 0.3, 2.5;
  prior3 << 0.5, 1.5, 4.0;
  for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood})
    for (double weight : {1.0, 0.35, 2.0}) {
      EXPECT_LT(relative_error(loss_of(beta, false, w, prior2, weight, loss).value,
                               plain_loss(beta.x, beta.y, w, prior2, weight, loss, false)),
                1e-12)
          << to_string(loss) << " weight " << weight;
      EXPECT_LT(relative_error(loss_of(dir, true, w.head(2), prior3, weight, loss).value,
                               plain_loss(dir.x, dir.y, w.head(2), prior3, weight, loss, true)),
                1e-12)
          << to_string(loss) << " weight " << weight;
    }
}

// Finite differences of the plain loops in every parameter: the precisions, the M prior
// parameters and the weight.
TEST(LearnedPrior, GradientsMatchFiniteDifferences) {
  for (const bool dirichlet : {false, true}) {
    const Data p = dirichlet ? data(45, 2, 3, 5) : data(50, 3, 2, 7);
    const Index d = p.x.cols(), classes = p.y.cols();
    VectorXd w = VectorXd::LinSpaced(d, 0.5, 4.0);
    w(0) = 0.0;  // a precision at the bound
    VectorXd prior = VectorXd::LinSpaced(classes, 0.4, 3.0);
    for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood})
      for (double weight : {1.0, 0.6}) {
        const LossValue got = loss_of(p, dirichlet, w, prior, weight, loss);
        ASSERT_EQ(got.prior_gradient.size(), classes);
        // Parameter t of [w, prior, weight] moved by +-h.
        const auto at = [&](Index t, double h) {
          VectorXd w2 = w, prior2 = prior;
          double weight2 = weight;
          if (t < d)
            w2(t) += h;
          else if (t < d + classes)
            prior2(t - d) += h;
          else
            weight2 += h;
          return plain_loss(p.x, p.y, w2, prior2, weight2, loss, dirichlet);
        };
        VectorXd analytic(d + classes + 1);
        analytic << got.gradient, got.prior_gradient, got.weight_gradient;
        for (Index t = 0; t < analytic.size(); ++t) {
          // The five-point stencil: its error is O(h^4), far below the tolerance.
          const double h = 1e-3;
          const double fd =
              (at(t, -2 * h) - 8 * at(t, -h) + 8 * at(t, h) - at(t, 2 * h)) / (12 * h);
          EXPECT_LT(std::abs(analytic(t) - fd),
                    1e-5 * std::max(std::abs(fd), 1e-3 * analytic.cwiseAbs().maxCoeff()))
              << "parameter " << t << " analytic " << analytic(t) << " difference " << fd << " "
              << to_string(loss) << " weight " << weight << (dirichlet ? " dirichlet" : " beta");
        }
      }
  }
}

TEST(LearnedPrior, TheModelsOwnPriorAndWeightOneGiveThePlainLossToTheBit) {
  const Data p = data(200, 3, 2, 9);
  const SmoothedBeta model(p.x, p.y.col(0), p.y.col(1), VectorXd::Ones(3), 0.7, 1.3);
  const VectorXd w = VectorXd::Constant(3, 1.7);
  for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood}) {
    const LossValue plain = loo_loss(model, w, loss);
    const LossValue given = loo_loss(model, w, Eigen::Vector2d(0.7, 1.3), 1.0, loss);
    EXPECT_EQ(plain.value, given.value);
    EXPECT_TRUE(plain.gradient == given.gradient);
  }
  EXPECT_THROW(loo_loss(model, w, Eigen::Vector2d(0.7, 0.0), 1.0), std::invalid_argument);
  EXPECT_THROW(loo_loss(model, w, Eigen::Vector2d(0.7, 1.0), -1.0), std::invalid_argument);
  EXPECT_THROW(loo_loss(model, w, VectorXd::Ones(3), 1.0), std::invalid_argument);
}

// Outcomes that are rare (10 %) except in one corner: Be(1, 1) pulls every sparsely supported
// prediction to 1/2, a learned prior towards the rare outcome's rate.
SmoothedBeta rare_successes(Index n, std::uint64_t seed) {
  const RowMatrix x = random_matrix(n, 3, seed, 0.0, 1.0);
  const RowMatrix u = random_matrix(n, 1, seed + 1, 0.0, 1.0);
  VectorXd s(n), f(n);
  for (Index i = 0; i < n; ++i) {
    const double p = x(i, 0) > 0.8 && x(i, 1) > 0.8 ? 0.9 : 0.1;
    s(i) = u(i, 0) < p ? 1.0 : 0.0;
    f(i) = 1.0 - s(i);
  }
  return SmoothedBeta(x, s, f, VectorXd::Ones(3));
}

TEST(LearnedPrior, SearchLowersTheLossAndLearnsTheRareOutcomesRate) {
  for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood}) {
    SmoothedBeta fixed = rare_successes(250, 11), learned = fixed;
    BandwidthOptions o;
    o.loss = loss;
    const BandwidthSummary a = learn_precision(fixed, o);
    o.prior = PriorMode::kLearned;
    const BandwidthSummary b = learn_precision(learned, o);
    EXPECT_LT(b.loss, a.loss) << to_string(loss);
    // The loss reported is the loss of the model as it is left.
    EXPECT_NEAR(loo_loss(learned, learned.precision(), loss, false).value, b.loss, 1e-12 * b.loss);
    EXPECT_EQ(learned.alpha0(), b.prior(0));
    EXPECT_EQ(learned.beta0(), b.prior(1));
    EXPECT_LT(learned.alpha0() / (learned.alpha0() + learned.beta0()), 0.35) << to_string(loss);
    // The fixed search leaves the prior alone; the weight is learned under the
    // pseudo-likelihood only (one count per trial: it cannot be told apart from the prior's
    // scale, so only its bounds hold it).
    EXPECT_EQ(fixed.alpha0(), 1.0);
    EXPECT_EQ(fixed.count_weight(), 1.0);
    if (loss == Loss::kLeastSquares) {
      EXPECT_EQ(learned.count_weight(), 1.0);
    }
    EXPECT_GE(learned.count_weight(), o.weight_lower);
    EXPECT_LE(learned.count_weight(), o.weight_upper);
    for (Index c = 0; c < 2; ++c) {
      EXPECT_GE(b.prior(c), o.prior_lower);
      EXPECT_LE(b.prior(c), o.prior_upper);
    }
  }
}

// Trials of 6 grasps each, the grasps of one trial alike (each trial's own rate is drawn about
// the smooth one): the pseudo-likelihood sees how much one trial's counts say, and learns a
// weight; least squares cannot, and leaves it at 1.
TEST(LearnedPrior, TrialsOfSeveralCountsTeachTheWeight) {
  const Index n = 150;
  const RowMatrix x = random_matrix(n, 2, 21, -1.0, 1.0);
  const RowMatrix u = random_matrix(n, 7, 22, 0.0, 1.0);
  VectorXd s(n), f(n);
  for (Index i = 0; i < n; ++i) {
    const double rate = 0.5 * (1.0 + std::tanh(2.0 * x(i, 0) + 3.0 * (u(i, 6) - 0.5)));
    s(i) = 0.0;
    for (Index k = 0; k < 6; ++k) s(i) += u(i, k) < rate ? 1.0 : 0.0;
    f(i) = 6.0 - s(i);
  }
  for (Loss loss : {Loss::kPseudoLikelihood, Loss::kLeastSquares}) {
    SmoothedBeta fixed(x, s, f, VectorXd::Ones(2)), learned = fixed;
    BandwidthOptions o;
    o.loss = loss;
    const BandwidthSummary a = learn_precision(fixed, o);
    o.prior = PriorMode::kLearned;
    const BandwidthSummary b = learn_precision(learned, o);
    EXPECT_LT(b.loss, a.loss) << to_string(loss);
    EXPECT_EQ(learned.count_weight(), b.count_weight);
    if (loss == Loss::kPseudoLikelihood) {
      EXPECT_NE(b.count_weight, 1.0);
    } else {
      EXPECT_EQ(b.count_weight, 1.0);
    }
  }
}

TEST(LearnedPrior, TheDirichletModelLearnsItsMParameters) {
  // Three classes, the third rare: the learned prior gives it less than a third.
  const Index n = 200;
  const RowMatrix x = random_matrix(n, 2, 31, -1.0, 1.0);
  const RowMatrix u = random_matrix(n, 1, 32, 0.0, 1.0);
  RowMatrix counts = RowMatrix::Zero(n, 3);
  for (Index i = 0; i < n; ++i) counts(i, u(i, 0) < 0.05 ? 2 : (x(i, 0) > 0.0 ? 0 : 1)) = 1.0;
  SmoothedDirichlet fixed(x, counts, VectorXd::Ones(2), VectorXd::Ones(3)), learned = fixed;
  BandwidthOptions o;
  const BandwidthSummary a = learn_precision(fixed, o);
  o.prior = PriorMode::kLearned;
  const BandwidthSummary b = learn_precision(learned, o);
  EXPECT_LT(b.loss, a.loss);
  EXPECT_TRUE(learned.prior() == b.prior);
  EXPECT_LT(learned.prior()(2) / learned.prior().sum(), 1.0 / 3.0);
  EXPECT_TRUE(fixed.prior() == VectorXd::Ones(3));
}

TEST(LearnedPrior, TheStagedSearchLearnsItToo) {
  SmoothedBeta fixed = rare_successes(700, 13), learned = fixed;
  BandwidthOptions o;
  o.method = SearchMethod::kStaged;
  o.warm_start_trials = 200;
  o.held_out = 300;
  const BandwidthSummary a = learn_precision(fixed, o);
  o.prior = PriorMode::kLearned;
  const BandwidthSummary b = learn_precision(learned, o);
  EXPECT_EQ(b.method, SearchMethod::kStaged);
  EXPECT_LT(b.loss, a.loss);
  EXPECT_NEAR(loo_loss(learned, learned.precision(), o.loss, false).value, b.loss, 1e-12 * b.loss);
  // (Its prior is the best for stage 2's 300 held-out rows, which few isolated trials decide:
  // here its mean is 0.58, where the exact loss at the same precisions prefers 0.2 by 1e-4.)
}

TEST(LearnedPrior, OptionsAreChecked) {
  BandwidthOptions o;
  o.prior_lower = 0.0;
  EXPECT_THROW(o.validate(2), std::invalid_argument);
  o = BandwidthOptions{};
  o.weight_lower = 3.0;
  o.weight_upper = 2.0;
  EXPECT_THROW(o.validate(2), std::invalid_argument);
  EXPECT_EQ(parse_prior_mode("learned"), PriorMode::kLearned);
  EXPECT_STREQ(to_string(PriorMode::kFixed), "fixed");
  EXPECT_THROW(parse_prior_mode("adaptive?"), std::invalid_argument);
}

// Eq. 7 with the counts weighted: prior + weight * the kernel-weighted counts, computed here
// by kernel_weighted_sums; the pool cache, updated trial by trial, agrees.
TEST(LearnedPrior, TheCountWeightScalesTheKernelSumsEverywhere) {
  const Data p = data(80, 2, 2, 17);
  const VectorXd w = VectorXd::Constant(2, 3.0);
  SmoothedBeta model(p.x, p.y.col(0), p.y.col(1), w, 0.4, 2.0);
  model.set_prior(0.4, 2.0, 0.3);
  const RowMatrix pool = random_matrix(33, 2, 19, -1.0, 1.0);
  const BetaPosterior post = model.posterior(pool);
  const RowMatrix sums = kernel_weighted_sums(pool, p.x, p.y, w);
  for (Index q = 0; q < pool.rows(); ++q) {
    EXPECT_NEAR(post.alpha(q), 0.4 + 0.3 * sums(q, 0), 1e-12);
    EXPECT_NEAR(post.beta(q), 2.0 + 0.3 * sums(q, 1), 1e-12);
  }
  SmoothedBeta growing(p.x.topRows(50), p.y.col(0).head(50), p.y.col(1).head(50), w, 0.4, 2.0);
  growing.set_prior(0.4, 2.0, 0.3);
  PoolCache cache(growing, pool);
  growing.add(p.x.bottomRows(30), p.y.col(0).tail(30), p.y.col(1).tail(30));
  cache.sync(growing);  // the last 30 trials added one by one, weighted
  for (Index q = 0; q < pool.rows(); ++q) {
    EXPECT_NEAR(cache.alpha()(q), post.alpha(q), 1e-12);
    EXPECT_NEAR(cache.beta()(q), post.beta(q), 1e-12);
  }
  EXPECT_THROW(model.set_prior(1.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(model.set_prior(1.0, -1.0, 1.0), std::invalid_argument);
  EXPECT_EQ(model.count_weight(), 0.3);  // unchanged by the refused calls
}

}  // namespace
}  // namespace smoothbeta
