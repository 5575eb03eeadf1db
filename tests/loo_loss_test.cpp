// Leave-one-out losses (Eq. 10 and footnote 1's pseudo-likelihood): values against plain loops,
// analytic gradients against central finite differences of those plain loops.
#include "smoothbeta/loo_loss.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "loo_problem.hpp"  // white-box: the gradient of some features only
#include "smoothbeta/bandwidth.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing::random_matrix;
using testing::relative_error;

// Leave-one-out parameters of row i, written out (j != i). Accepts negative precisions, so a
// central difference can step across 0.
VectorXd loo_params(const RowMatrix& x, const RowMatrix& y, const VectorXd& prior,
                    const VectorXd& w, Index i) {
  VectorXd a = prior;
  for (Index j = 0; j < x.rows(); ++j) {
    if (j == i) continue;
    double e = 0.0;
    for (Index k = 0; k < x.cols(); ++k) e += w(k) * (x(i, k) - x(j, k)) * (x(i, k) - x(j, k));
    a += std::exp(-0.5 * e) * y.row(j).transpose();
  }
  return a;
}

// Mean loss over rows (`rows`: those only). class_summed: the Dirichlet least-squares loss
// (all classes); otherwise Eq. 10 on class 0 only.
double direct_loss(const RowMatrix& x, const RowMatrix& y, const VectorXd& prior, const VectorXd& w,
                   Loss loss, bool class_summed, const std::vector<Index>& rows = {}) {
  double total = 0.0;
  const Index count = rows.empty() ? x.rows() : static_cast<Index>(rows.size());
  for (Index r = 0; r < count; ++r) {
    const Index i = rows.empty() ? r : rows[static_cast<std::size_t>(r)];
    const VectorXd a = loo_params(x, y, prior, w, i);
    const double big_a = a.sum(), n = y.row(i).sum();
    if (loss == Loss::kLeastSquares) {
      const Index classes = class_summed ? y.cols() : 1;
      for (Index c = 0; c < classes; ++c) total += std::pow(a(c) / big_a - y(i, c) / n, 2);
    } else {
      double lp = std::lgamma(n + 1) + std::lgamma(big_a) - std::lgamma(big_a + n);
      for (Index c = 0; c < y.cols(); ++c)
        lp += std::lgamma(a(c) + y(i, c)) - std::lgamma(a(c)) - std::lgamma(y(i, c) + 1);
      total -= lp;
    }
  }
  return total / static_cast<double>(count);
}

struct Problem {
  RowMatrix x, y;
  VectorXd prior;
};

Problem random_problem(Index n, Index d, Index classes, std::uint64_t seed) {
  Problem p{random_matrix(n, d, seed, -1.0, 1.0), random_matrix(n, classes, seed + 1, 0.0, 3.0),
            VectorXd::Ones(classes)};
  p.y = p.y.array().floor();
  for (Index i = 0; i < n; ++i)
    if (p.y.row(i).sum() == 0.0) p.y(i, i % classes) = 1.0;
  p.prior(0) = 0.7;
  return p;
}

SmoothedBeta as_beta(const Problem& p) {
  return SmoothedBeta(p.x, p.y.col(0), p.y.col(1), VectorXd::Ones(p.x.cols()), p.prior(0),
                      p.prior(1));
}

TEST(LooLoss, ValuesMatchPlainLoops) {
  const Problem p = random_problem(45, 3, 2, 1);
  const SmoothedBeta beta = as_beta(p);
  const SmoothedDirichlet dir(p.x, p.y, VectorXd::Ones(3), p.prior);
  VectorXd w(3);
  w << 2.0, 0.0, 7.5;
  for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood}) {
    EXPECT_LT(relative_error(loo_loss(beta, w, loss).value,
                             direct_loss(p.x, p.y, p.prior, w, loss, false)),
              1e-12);
    EXPECT_LT(
        relative_error(loo_loss(dir, w, loss).value, direct_loss(p.x, p.y, p.prior, w, loss, true)),
        1e-12);
  }
  const Problem q = random_problem(300, 2, 3, 2);  // more than one row tile
  const SmoothedDirichlet dir3(q.x, q.y, VectorXd::Ones(2), q.prior);
  for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood})
    EXPECT_LT(relative_error(loo_loss(dir3, w.head(2), loss).value,
                             direct_loss(q.x, q.y, q.prior, w.head(2), loss, true)),
              1e-12);
}

TEST(LooLoss, BinaryLeastSquaresIsHalfTheTwoClassSum) {
  const Problem p = random_problem(30, 2, 2, 3);
  const VectorXd w = VectorXd::Constant(2, 4.0);
  const SmoothedDirichlet dir(p.x, p.y, w, p.prior);
  EXPECT_NEAR(loo_loss(dir, w).value, 2.0 * loo_loss(as_beta(p), w).value, 1e-15);
  EXPECT_NEAR(loo_loss(dir, w, Loss::kPseudoLikelihood).value,
              loo_loss(as_beta(p), w, Loss::kPseudoLikelihood).value, 1e-13);
}

TEST(LooLoss, NeverUsesThePointItself) {
  // Two trials so far apart that the kernel between them vanishes: each is predicted by the
  // prior alone. Had a trial counted itself, its prediction would move towards its own outcome.
  RowMatrix x(2, 1);
  x << 0.0, 100.0;
  VectorXd s(2), u(2);
  s << 1, 0;
  u << 0, 1;
  const SmoothedBeta model(x, s, u, VectorXd::Ones(1));
  VectorXd w(1);
  w << 1.0;
  EXPECT_DOUBLE_EQ(loo_loss(model, w).value, 0.25);  // (0.5 - 1)^2 and (0.5 - 0)^2, averaged
}

// Central finite differences of the plain-loop loss, against the analytic gradient.
void check_gradient(const Problem& p, const VectorXd& w, Loss loss, bool dirichlet) {
  const VectorXd g = dirichlet ? loo_loss(SmoothedDirichlet(p.x, p.y, w, p.prior), w, loss).gradient
                               : loo_loss(as_beta(p), w, loss).gradient;
  for (Index k = 0; k < w.size(); ++k) {
    const double h = 1e-5 * std::max(1.0, w(k));
    VectorXd lo = w, hi = w;
    lo(k) -= h;
    hi(k) += h;
    const double fd = (direct_loss(p.x, p.y, p.prior, hi, loss, dirichlet) -
                       direct_loss(p.x, p.y, p.prior, lo, loss, dirichlet)) /
                      (2 * h);
    // Relative to the gradient's size, so that a tiny component is not held to 1e-5 of itself.
    EXPECT_LT(std::abs(g(k) - fd), 1e-5 * std::max(std::abs(fd), 1e-3 * g.cwiseAbs().maxCoeff()))
        << "feature " << k << " analytic " << g(k) << " finite difference " << fd << " loss "
        << to_string(loss) << (dirichlet ? " dirichlet" : " beta");
  }
}

TEST(LooLoss, GradientsMatchFiniteDifferences) {
  const Problem beta = random_problem(60, 4, 2, 4);
  const Problem dir = random_problem(50, 3, 3, 5);
  std::vector<VectorXd> points;
  VectorXd w(4);
  w << 1.0, 3.0, 0.5, 8.0;
  points.push_back(w);
  w << 0.0, 2.0, 0.0, 4.0;  // some precisions at the bound 0
  points.push_back(w);
  w << 12.0, 0.0, 0.1, 0.0;
  points.push_back(w);
  for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood})
    for (const VectorXd& point : points) {
      check_gradient(beta, point, loss, false);
      check_gradient(dir, point.head(3), loss, true);
    }
}

// The loss over held-out rows only (issue 14): each still predicted from all the other trials.
TEST(LooLoss, HeldOutRowsAverageTheirOwnLossesPredictedFromAllTrials) {
  const Problem p = random_problem(290, 4, 2, 11);  // more than one row tile of 128
  const SmoothedBeta beta = as_beta(p);
  const SmoothedDirichlet dir(p.x, p.y, VectorXd::Ones(4), p.prior);
  std::vector<Index> rows;
  for (Index i = 3; i < 290; i += 2) rows.push_back(i);  // 144 rows, not a whole tile
  VectorXd w(4);
  w << 2.0, 0.0, 0.7, 5.0;
  for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood}) {
    const LossValue b = loo_loss(beta, w, loss, true, rows);
    EXPECT_LT(relative_error(b.value, direct_loss(p.x, p.y, p.prior, w, loss, false, rows)), 1e-12);
    const LossValue c = loo_loss(dir, w, loss, true, rows);
    EXPECT_LT(relative_error(c.value, direct_loss(p.x, p.y, p.prior, w, loss, true, rows)), 1e-12);
    // The gradient against central differences of the plain loops over the same rows.
    for (Index k = 0; k < 4; ++k) {
      const double h = 1e-5 * std::max(1.0, w(k));
      VectorXd lo = w, hi = w;
      lo(k) -= h;
      hi(k) += h;
      const double fd = (direct_loss(p.x, p.y, p.prior, hi, loss, false, rows) -
                         direct_loss(p.x, p.y, p.prior, lo, loss, false, rows)) /
                        (2 * h);
      EXPECT_LT(std::abs(b.gradient(k) - fd),
                1e-5 * std::max(std::abs(fd), 1e-3 * b.gradient.cwiseAbs().maxCoeff()))
          << "feature " << k << " " << to_string(loss);
    }
  }
  // Every row held out is the exact loss, to the bit.
  std::vector<Index> all(290);
  for (Index i = 0; i < 290; ++i) all[static_cast<std::size_t>(i)] = i;
  const LossValue exact = loo_loss(beta, w),
                  listed = loo_loss(beta, w, Loss::kLeastSquares, true, all);
  EXPECT_EQ(exact.value, listed.value);
  EXPECT_TRUE(exact.gradient == listed.gradient);
  // Rows out of order, repeated or out of range are refused.
  for (const std::vector<Index>& bad : {std::vector<Index>{4, 2}, std::vector<Index>{2, 2},
                                        std::vector<Index>{-1}, std::vector<Index>{290}})
    EXPECT_THROW(loo_loss(beta, w, Loss::kLeastSquares, true, bad), std::invalid_argument);
}

// The staged search asks for the gradient of a few features (loo_problem.hpp): those entries
// are the full gradient's, to the bit, and the others are 0.
// The class-balanced loss: each row's loss times n / (2 n_c) for its class c, against the
// plain loops, at 1 success in 8; its gradient against central differences of itself.
TEST(LooLoss, BalancedRowsWeighEachClassAlike) {
  Problem p = random_problem(80, 3, 2, 21);
  for (Index i = 0; i < 80; ++i) {
    p.y(i, 0) = i % 8 == 3 ? 1.0 : 0.0;
    p.y(i, 1) = 1.0 - p.y(i, 0);
  }
  const SmoothedBeta beta = as_beta(p);
  VectorXd w(3);
  w << 2.0, 0.5, 6.0;
  for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood}) {
    const internal::LooProblem balanced(beta.engine(), loss, true, {}, true);
    const internal::LooProblem plain(beta.engine(), loss, true);
    double expected = 0.0;
    for (Index i = 0; i < 80; ++i)
      expected += (p.y(i, 0) == 1.0 ? 80.0 / 20.0 : 80.0 / 140.0) *
                  direct_loss(p.x, p.y, p.prior, w, loss, false, {i});
    expected /= 80.0;
    const VectorXd v = balanced.to_standard(w);
    VectorXd g;
    const double value = balanced.evaluate(v, &g);
    EXPECT_LT(relative_error(value, expected), 1e-10) << to_string(loss);
    EXPECT_GT(std::abs(value - plain.evaluate(v, nullptr)), 1e-3 * value);  // it does weigh
    for (Index k = 0; k < 3; ++k) {
      VectorXd up = v, down = v;
      const double h = 1e-5 * std::max(1.0, v(k));
      up(k) += h;
      down(k) -= h;
      const double fd =
          (balanced.evaluate(up, nullptr) - balanced.evaluate(down, nullptr)) / (2 * h);
      EXPECT_LT(std::abs(g(k) - fd), 1e-6 * std::max(1.0, std::abs(fd))) << to_string(loss) << k;
    }
  }
  // Through the search: the summary says so.
  SmoothedBeta model = beta;
  BandwidthOptions o;
  o.balance_classes = true;
  const BandwidthSummary s = learn_precision(model, o);
  EXPECT_TRUE(s.balanced);
  EXPECT_EQ(s.brief_report().rfind("class-balanced least-squares loss", 0), 0u) << s.brief_report();
}

TEST(LooLoss, GradientOfSomeFeaturesIsTheFullGradientsEntries) {
  const Problem p = random_problem(260, 19, 2, 12);
  const SmoothedBeta beta = as_beta(p);
  const internal::LooProblem problem(beta.engine(), Loss::kLeastSquares, true, {1, 5, 100, 259});
  VectorXd v = VectorXd::Constant(19, 0.3);
  v(4) = 0.0;
  VectorXd full, some;
  const double value = problem.evaluate(v, &full);
  const std::vector<Index> features{0, 4, 9, 17};
  EXPECT_EQ(problem.evaluate(v, &some, &features), value);
  ASSERT_EQ(some.size(), 19);
  for (Index k = 0; k < 19; ++k)
    if (std::find(features.begin(), features.end(), k) != features.end())
      EXPECT_EQ(some(k), full(k)) << "feature " << k;
    else
      EXPECT_EQ(some(k), 0.0) << "feature " << k;
}

TEST(LooLoss, SameResultWhateverTheThreadCount) {
  const Problem p = random_problem(700, 5, 2, 8);  // several row tiles
  const SmoothedBeta model = as_beta(p);
  const VectorXd w = VectorXd::Constant(5, 3.0);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const LossValue one = loo_loss(model, w, Loss::kPseudoLikelihood);
  omp_set_num_threads(std::max(2, threads));
  const LossValue many = loo_loss(model, w, Loss::kPseudoLikelihood);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.value, many.value);
  EXPECT_TRUE(one.gradient == many.gradient);
}

// Eigen sizes the blocks of its matrix products from the CPU's cache sizes; a loss computed with
// them learned other precisions, in the last bits, on CPUs with other caches (issue 10). The loss
// is now summed in a fixed order, so telling Eigen other cache sizes must change no bit.
TEST(LooLoss, SameBitsWhateverTheCacheSizes) {
  const Problem p = random_problem(301, 37, 2, 9);  // neither a whole number of lanes
  const SmoothedBeta model = as_beta(p);
  VectorXd w = VectorXd::Constant(37, 0.2);
  w.segment(3, 5).setZero();
  std::ptrdiff_t l1 = 0, l2 = 0, l3 = 0;
  Eigen::internal::manage_caching_sizes(Eigen::GetAction, &l1, &l2, &l3);
  std::vector<LossValue> runs;
  for (std::ptrdiff_t scale : {1, 8})
    for (Loss loss : {Loss::kLeastSquares, Loss::kPseudoLikelihood}) {
      Eigen::setCpuCacheSizes(l1 / scale, l2 / scale, l3);
      runs.push_back(loo_loss(model, w, loss));
    }
  Eigen::setCpuCacheSizes(l1, l2, l3);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(runs[i].value, runs[i + 2].value);
    EXPECT_TRUE(runs[i].gradient == runs[i + 2].gradient);
  }
}

TEST(LooLoss, ConstantFeatureHasZeroGradient) {
  Problem p = random_problem(20, 2, 2, 6);
  p.x.col(1).setConstant(3.0);
  const LossValue v = loo_loss(as_beta(p), VectorXd::Ones(2));
  EXPECT_EQ(v.gradient(1), 0.0);
  EXPECT_NE(v.gradient(0), 0.0);
}

TEST(LooLoss, RejectsBadInput) {
  const Problem p = random_problem(10, 2, 2, 7);
  VectorXd bad(2);
  bad << 1.0, -0.5;
  EXPECT_THROW(loo_loss(as_beta(p), bad), std::invalid_argument);
  EXPECT_THROW(loo_loss(as_beta(p), VectorXd::Ones(3)), std::invalid_argument);
  EXPECT_THROW(loo_loss(SmoothedBeta(VectorXd::Ones(2)), VectorXd::Ones(2)), std::invalid_argument);
  EXPECT_THROW(parse_loss("brier"), std::invalid_argument);
  EXPECT_EQ(parse_loss("pseudo-likelihood"), Loss::kPseudoLikelihood);
  EXPECT_STREQ(to_string(Loss::kLeastSquares), "least-squares");
}

}  // namespace
}  // namespace smoothbeta
