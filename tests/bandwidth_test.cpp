// The bandwidth search (Sec. 3.3): irrelevant features switch off, the loss reaches BKP's, and a
// 64-feature problem learns something useful.
#include "smoothbeta/bandwidth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "bandwidth_snap.hpp"  // white-box: the snap step
#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing::random_matrix;

// Success rises along x0 and falls off in |x1|: two features matter, in different ways.
double true_probability(double x0, double x1) {
  return 1.0 / (1.0 + std::exp(-(6.0 * x0 - 4.0 * x1 * x1 + 1.0)));
}

struct Sample {
  RowMatrix x;
  VectorXd s, u;
};

// n trials in [-1, 1]^d, one Bernoulli outcome each, depending on features 0 and 1 only.
Sample bernoulli_sample(Index n, Index d, std::uint64_t seed) {
  Sample out{random_matrix(n, d, seed, -1.0, 1.0), VectorXd(n), VectorXd(n)};
  std::mt19937_64 rng(seed + 7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (Index i = 0; i < n; ++i) {
    out.s(i) = uniform(rng) < true_probability(out.x(i, 0), out.x(i, 1)) ? 1.0 : 0.0;
    out.u(i) = 1.0 - out.s(i);
  }
  return out;
}

double brier(const SmoothedBeta& model, const Sample& test) {
  const VectorXd mean = model.posterior(test.x).mean();
  return (mean - test.s).squaredNorm() / static_cast<double>(test.s.size());
}

TEST(Bandwidth, IrrelevantFeaturesSwitchOff) {
  const Sample train = bernoulli_sample(400, 10, 1);
  const Sample test = bernoulli_sample(3000, 10, 2);
  SmoothedBeta full(train.x, train.s, train.u, VectorXd::Ones(10));
  const BandwidthSummary summary = learn_precision(full);
  const double relevant = std::min(summary.precision(0), summary.precision(1));
  ASSERT_GT(relevant, 0.0) << summary.brief_report();
  for (Index k = 2; k < 10; ++k)
    EXPECT_TRUE(summary.precision(k) == 0.0 || summary.precision(k) < 1e-3 * relevant)
        << "feature " << k << ": " << summary.precision(k) << "\n"
        << summary.full_report({});
  EXPECT_TRUE(full.precision() == summary.precision);
  EXPECT_EQ(summary.active.front(), 0);
  EXPECT_FALSE(summary.termination.empty());
  EXPECT_LT(summary.loss, summary.initial_loss);

  // The same search on the two relevant features alone, as the reference.
  SmoothedBeta oracle(train.x.leftCols(2), train.s, train.u, VectorXd::Ones(2));
  learn_precision(oracle);
  Sample test2 = test;
  test2.x = test.x.leftCols(2);
  const double full_brier = brier(full, test), oracle_brier = brier(oracle, test2);
  EXPECT_LT(full_brier, 1.1 * oracle_brier) << full_brier << " vs " << oracle_brier;
}

// The snap step alone (bandwidth_snap.hpp): which precisions become exactly 0, and only when
// the loss does not rise. A threshold moved from 1e-6 to 1e-1 of the largest went unnoticed
// by the whole suite before this test.
TEST(Bandwidth, SnapSetsOnlyTinyPrecisionsToZero) {
  const std::vector<Index> free = {0, 1, 2, 3, 4};
  const VectorXd lower = (VectorXd(5) << 0, 0, 0, 0.5e-6, 0).finished();
  VectorXd v = (VectorXd(5) << 2.0, 2e-6, 2.1e-6, 1e-6, 1e-3).finished();
  double value = 0.25;
  std::vector<VectorXd> asked;
  const auto flat = [&](const VectorXd& x) {
    asked.push_back(x);
    return 0.25;
  };
  EXPECT_EQ(internal::snap_to_zero(v, value, lower, free, flat), 1);
  ASSERT_EQ(asked.size(), 1u);
  // At most 1e-6 of the largest (2.0) with the bound 0: feature 1 only. Feature 2 is just
  // above the threshold, feature 3's bound is not 0, feature 4 is far above.
  EXPECT_EQ(v, (VectorXd(5) << 2.0, 0.0, 2.1e-6, 1e-6, 1e-3).finished());
  EXPECT_EQ(value, 0.25);
  // Fixed features (not free) are left alone.
  v = (VectorXd(2) << 1.0, 1e-9).finished();
  EXPECT_EQ(internal::snap_to_zero(v, value, VectorXd::Zero(2), {0}, flat), 0);
  EXPECT_EQ(v(1), 1e-9);
  // A snap that raises the loss is undone; one that lowers it keeps the lower loss.
  v = (VectorXd(2) << 1.0, 1e-9).finished();
  value = 0.25;
  EXPECT_EQ(internal::snap_to_zero(v, value, VectorXd::Zero(2), {0, 1},
                                   [](const VectorXd&) { return 0.2500001; }),
            1);
  EXPECT_EQ(v(1), 1e-9);
  EXPECT_EQ(value, 0.25);
  EXPECT_EQ(internal::snap_to_zero(v, value, VectorXd::Zero(2), {0, 1},
                                   [](const VectorXd&) { return 0.2; }),
            1);
  EXPECT_EQ(v(1), 0.0);
  EXPECT_EQ(value, 0.2);
}

TEST(Bandwidth, ReachesTheBkpLoss) {
  const std::string dir = std::string(SMOOTHBETA_PEERS_DIR) + "/bkp/";
  const auto train = testing::read_table(dir + "peer2d.train.csv");
  const double bkp_loss = 0.1165930433666172;  // peer2d.bkp_fit.txt
  SmoothedBeta model(train.values.leftCols(2), train.values.col(2), train.values.col(3),
                     VectorXd::Ones(2));
  BandwidthOptions options;
  options.restarts = 4;
  const BandwidthSummary summary = learn_precision(model, options);
  EXPECT_LE(summary.loss, bkp_loss + 1e-12) << summary.full_report({"u", "v"});
  // The reported loss is Eq. 10 / n at the returned precisions.
  EXPECT_NEAR(loo_loss(model, summary.precision).value, summary.loss, 1e-14);
}

TEST(Bandwidth, SixtyFourPixelDigits) {
  const auto digits = testing::read_table(std::string(SMOOTHBETA_TEST_DATA) + "/digits_3_8.csv");
  const Index n = digits.values.rows(), d = 64;
  std::vector<Index> train_rows, test_rows;
  for (Index i = 0; i < n; ++i) (i % 2 == 0 ? train_rows : test_rows).push_back(i);
  auto rows = [&](const std::vector<Index>& idx, Index first, Index count) {
    RowMatrix m(static_cast<Index>(idx.size()), count);
    for (std::size_t r = 0; r < idx.size(); ++r)
      m.row(static_cast<Index>(r)) = digits.values.row(idx[r]).segment(first, count);
    return m;
  };
  const RowMatrix counts = rows(train_rows, d, 2);
  SmoothedBeta model(rows(train_rows, 0, d), counts.col(0), counts.col(1), VectorXd::Ones(d));
  const BandwidthSummary summary = learn_precision(model);
  // The default start keeps the kernels alive in 64 dimensions: the search leaves the prior.
  EXPECT_LT(summary.initial_loss, 0.2) << summary.brief_report();
  const Sample test{rows(test_rows, 0, d), rows(test_rows, d, 1).col(0),
                    rows(test_rows, d + 1, 1).col(0)};
  const double model_brier = brier(model, test);
  const double prior_brier = (test.s.array() - 0.5).square().mean();  // Be(1, 1) predicts 0.5
  EXPECT_LT(model_brier, 0.3 * prior_brier) << summary.full_report(model.feature_names());
}

TEST(Bandwidth, DirichletSwitchesOffNoise) {
  // Three classes decided by feature 0; feature 1 is noise.
  RowMatrix x = random_matrix(200, 2, 3, -1.0, 1.0);
  RowMatrix counts = RowMatrix::Zero(200, 3);
  for (Index i = 0; i < 200; ++i) counts(i, x(i, 0) < -0.3 ? 0 : (x(i, 0) < 0.4 ? 1 : 2)) = 1.0;
  SmoothedDirichlet model(x, counts, VectorXd::Ones(2), VectorXd::Ones(3));
  const BandwidthSummary summary = learn_precision(model);
  EXPECT_GT(summary.precision(0), 0.0);
  EXPECT_LT(summary.precision(1), 1e-3 * summary.precision(0)) << summary.full_report({});
  EXPECT_LT(summary.loss, summary.initial_loss);
}

TEST(Bandwidth, PseudoLikelihoodAlsoLearns) {
  const Sample train = bernoulli_sample(300, 3, 4);
  SmoothedBeta model(train.x, train.s, train.u, VectorXd::Ones(3));
  BandwidthOptions options;
  options.loss = Loss::kPseudoLikelihood;
  const BandwidthSummary summary = learn_precision(model, options);
  EXPECT_LT(summary.loss, summary.initial_loss);
  EXPECT_NEAR(loo_loss(model, summary.precision, Loss::kPseudoLikelihood).value, summary.loss,
              1e-13);
  EXPECT_GT(summary.precision(0), 0.0);
}

TEST(Bandwidth, DeterministicForASeed) {
  const Sample train = bernoulli_sample(150, 4, 5);
  BandwidthOptions options;
  options.restarts = 3;
  options.seed = 42;
  SmoothedBeta a(train.x, train.s, train.u, VectorXd::Ones(4)), b = a;
  const BandwidthSummary sa = learn_precision(a, options), sb = learn_precision(b, options);
  EXPECT_TRUE(sa.precision == sb.precision);
  EXPECT_EQ(sa.start_losses, sb.start_losses);
  EXPECT_EQ(sa.start_losses.size(), 4u);
}

TEST(Bandwidth, ZeroSpreadFeatureStaysOff) {
  Sample train = bernoulli_sample(100, 3, 6);
  train.x.col(2).setConstant(4.0);
  SmoothedBeta model(train.x, train.s, train.u, VectorXd::Ones(3));
  EXPECT_EQ(learn_precision(model).precision(2), 0.0);
}

TEST(Bandwidth, RejectsBadOptions) {
  const Sample train = bernoulli_sample(20, 2, 7);
  SmoothedBeta model(train.x, train.s, train.u, VectorXd::Ones(2));
  BandwidthOptions o;
  o.initial_precision = VectorXd::Ones(3);
  EXPECT_THROW(learn_precision(model, o), std::invalid_argument);
  o = {};
  o.lower_bound = -VectorXd::Ones(2);
  EXPECT_THROW(learn_precision(model, o), std::invalid_argument);
  o = {};
  o.lower_bound = VectorXd::Constant(2, 5.0);
  o.upper_bound = VectorXd::Constant(2, 1.0);
  EXPECT_THROW(learn_precision(model, o), std::invalid_argument);
  o = {};
  o.max_evaluations = 0;
  EXPECT_THROW(learn_precision(model, o), std::invalid_argument);
  o = {};
  o.restarts = -1;
  EXPECT_THROW(learn_precision(model, o), std::invalid_argument);
  SmoothedBeta one(VectorXd::Ones(2));
  one.add(train.x.row(0).transpose(), 1, 0);
  EXPECT_THROW(learn_precision(one), std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta
