// SmoothedBeta (Eq. 6-8) and SmoothedDirichlet (Eq. 9) against direct computations, and
// against the numbers of the R package BKP (tests/peers/bkp).
#include "smoothbeta/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing::max_relative_error;
using testing::random_matrix;

// Eq. 7 written out for one query.
std::pair<double, double> direct_posterior(const RowMatrix& x, const VectorXd& s, const VectorXd& u,
                                           const VectorXd& w, double a0, double b0,
                                           const VectorXd& q) {
  double a = a0, b = b0;
  for (Index i = 0; i < x.rows(); ++i) {
    double e = 0.0;
    for (Index k = 0; k < x.cols(); ++k) e += w(k) * (q(k) - x(i, k)) * (q(k) - x(i, k));
    a += std::exp(-0.5 * e) * s(i);
    b += std::exp(-0.5 * e) * u(i);
  }
  return {a, b};
}

struct Data {
  RowMatrix x;
  VectorXd s, u, w;
};

Data random_data(Index n, Index d, std::uint64_t seed) {
  Data data{random_matrix(n, d, seed), {}, {}, VectorXd::Constant(d, 8.0)};
  const RowMatrix c = random_matrix(n, 2, seed + 100, 0.0, 3.0);
  data.s = c.col(0).array().floor();
  data.u = c.col(1).array().floor() + (data.s.array() == 0.0).cast<double>();
  return data;
}

TEST(SmoothedBeta, PosteriorIsEq7) {
  const Data data = random_data(40, 3, 1);
  const SmoothedBeta model(data.x, data.s, data.u, data.w, 1.5, 0.7);
  const RowMatrix q = random_matrix(15, 3, 2, -0.2, 1.2);
  const BetaPosterior p = model.posterior(q);
  for (Index r = 0; r < q.rows(); ++r) {
    const auto [a, b] =
        direct_posterior(data.x, data.s, data.u, data.w, 1.5, 0.7, q.row(r).transpose());
    EXPECT_NEAR(p.alpha(r), a, 1e-12 * a);
    EXPECT_NEAR(p.beta(r), b, 1e-12 * b);
    EXPECT_NEAR(p.mean()(r), a / (a + b), 1e-13);
    EXPECT_NEAR(p.variance()(r), a * b / ((a + b) * (a + b) * (a + b + 1)), 1e-13);
  }
}

TEST(SmoothedBeta, MeanIsKernelRegressionForSingleTrials) {
  // Eq. 8: with one trial per point the mean is a kernel regression of the outcomes.
  const RowMatrix x = random_matrix(25, 2, 3);
  VectorXd s(25), u(25);
  for (Index i = 0; i < 25; ++i) {
    s(i) = i % 3 == 0;
    u(i) = 1.0 - s(i);
  }
  const VectorXd w = VectorXd::Constant(2, 30.0);
  const SmoothedBeta model(x, s, u, w, 1.0, 1.0);
  VectorXd q(2);
  q << 0.3, 0.6;
  double num = 1.0, den = 2.0;
  for (Index i = 0; i < 25; ++i) {
    const double k = std::exp(-0.5 * 30.0 * (x.row(i).transpose() - q).squaredNorm());
    num += s(i) * k;
    den += k;
  }
  EXPECT_NEAR(model.posterior_at(q).mean(), num / den, 1e-14);
}

TEST(SmoothedBeta, AddOneByOneEqualsBatch) {
  const Data data = random_data(60, 4, 5);
  const SmoothedBeta batch(data.x, data.s, data.u, data.w, 1.0, 2.0);
  SmoothedBeta incremental(data.w, 1.0, 2.0);
  for (Index i = 0; i < 60; ++i) incremental.add(data.x.row(i).transpose(), data.s(i), data.u(i));
  EXPECT_EQ(incremental.size(), 60);
  EXPECT_TRUE(incremental.trials() == batch.trials());
  EXPECT_TRUE(incremental.successes() == batch.successes());
  const RowMatrix q = random_matrix(30, 4, 6);
  const BetaPosterior a = incremental.posterior(q), b = batch.posterior(q);
  EXPECT_TRUE(a.alpha == b.alpha);
  EXPECT_TRUE(a.beta == b.beta);
}

TEST(SmoothedBeta, EmptyModelAndVanishingKernelsGiveThePrior) {
  const SmoothedBeta empty(VectorXd::Ones(2), 2.0, 3.0);
  const BetaPosterior p = empty.posterior(random_matrix(4, 2, 7));
  EXPECT_TRUE((p.alpha.array() == 2.0).all() && (p.beta.array() == 3.0).all());

  const Data data = random_data(20, 2, 8);
  SmoothedBeta model(data.x, data.s, data.u, VectorXd::Constant(2, 1e12), 2.0, 3.0);
  const RowMatrix far = random_matrix(10, 2, 9, 5.0, 6.0);
  const BetaPosterior q = model.posterior(far);
  EXPECT_TRUE((q.alpha.array() == 2.0).all() && (q.beta.array() == 3.0).all());
}

TEST(SmoothedBeta, RejectsBadInputAndStaysUnchanged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SmoothedBeta(VectorXd::Ones(2), 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(SmoothedBeta(VectorXd::Ones(2), 1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(SmoothedBeta(VectorXd::Ones(2), nan, 1.0), std::invalid_argument);
  EXPECT_THROW(SmoothedBeta(-VectorXd::Ones(2)), std::invalid_argument);
  SmoothedBeta model(VectorXd::Ones(2));
  VectorXd x(2);
  x << 0.5, nan;
  EXPECT_THROW(model.add(x, 1, 0), std::invalid_argument);
  x << 0.5, inf;
  EXPECT_THROW(model.add(x, 1, 0), std::invalid_argument);
  x << 0.5, 0.5;
  EXPECT_THROW(model.add(x, -1, 1), std::invalid_argument);
  EXPECT_THROW(model.add(x, nan, 1), std::invalid_argument);
  EXPECT_THROW(model.add(x, 0, 0), std::invalid_argument);
  EXPECT_THROW(model.add(VectorXd::Ones(3), 1, 0), std::invalid_argument);
  // A batch with one bad row adds nothing.
  RowMatrix batch = random_matrix(3, 2, 1);
  VectorXd s(3), u(3);
  s << 1, 0, 1;
  u << 0, 0, 1;
  EXPECT_THROW(model.add(batch, s, u), std::invalid_argument);
  EXPECT_EQ(model.size(), 0);
  EXPECT_THROW(model.posterior(random_matrix(2, 3, 1)), std::invalid_argument);
  EXPECT_THROW(model.set_feature_names({"a"}), std::invalid_argument);
  // Features are found by name: a name twice, or an empty one, could not say which.
  EXPECT_THROW(model.set_feature_names({"a", "a"}), std::invalid_argument);
  EXPECT_THROW(model.set_feature_names({"a", ""}), std::invalid_argument);
  EXPECT_NO_THROW(model.set_feature_names({"a", "b"}));
}

TEST(SmoothedDirichlet, MatchesEq9) {
  const RowMatrix x = random_matrix(30, 2, 11);
  const RowMatrix counts = random_matrix(30, 3, 12, 0.1, 4.0);
  VectorXd prior(3), w(2);
  prior << 1.0, 0.5, 2.0;
  w << 5.0, 12.0;
  const SmoothedDirichlet model(x, counts, w, prior);
  const RowMatrix q = random_matrix(8, 2, 13);
  const RowMatrix p = model.posterior(q);
  for (Index r = 0; r < q.rows(); ++r)
    for (Index j = 0; j < 3; ++j) {
      double a = prior(j);
      for (Index i = 0; i < 30; ++i)
        a += std::exp(-0.5 *
                      (w.array() * (q.row(r) - x.row(i)).array().square().transpose()).sum()) *
             counts(i, j);
      EXPECT_NEAR(p(r, j), a, 1e-12 * a);
    }
}

TEST(SmoothedDirichlet, TwoClassesEqualTheBetaModel) {
  const Data data = random_data(30, 3, 14);
  RowMatrix counts(30, 2);
  counts << data.s, data.u;
  Eigen::Vector2d prior(1.3, 0.4);
  const SmoothedDirichlet dir(data.x, counts, data.w, prior);
  const SmoothedBeta beta(data.x, data.s, data.u, data.w, 1.3, 0.4);
  const RowMatrix q = random_matrix(10, 3, 15);
  const RowMatrix pd = dir.posterior(q);
  const BetaPosterior pb = beta.posterior(q);
  EXPECT_TRUE(pd.col(0) == pb.alpha);
  EXPECT_TRUE(pd.col(1) == pb.beta);
  EXPECT_THROW(SmoothedBeta(SmoothedDirichlet(VectorXd::Ones(2), VectorXd::Ones(3))),
               std::invalid_argument);
}

TEST(SmoothedBeta, MatchesTheBkpPackage) {
  const std::string dir = std::string(SMOOTHBETA_PEERS_DIR) + "/bkp/";
  const auto train = testing::read_table(dir + "peer2d.train.csv");
  const auto query = testing::read_table(dir + "peer2d.query.csv");
  const auto expected = testing::read_table(dir + "peer2d.bkp_posterior.csv");
  std::ifstream fit(dir + "peer2d.bkp_fit.txt");
  std::string word, list;
  fit >> word >> list;
  ASSERT_EQ(word, "precision");
  VectorXd w(2);
  char comma;
  std::stringstream(list) >> w(0) >> comma >> w(1);

  const SmoothedBeta model(train.values.leftCols(2), train.values.col(2), train.values.col(3), w,
                           1.0, 1.0);
  const BetaPosterior p = model.posterior(query.values);
  ASSERT_EQ(p.size(), expected.values.rows());
  EXPECT_LT(max_relative_error(p.alpha, expected.values.col(0)), 1e-10);
  EXPECT_LT(max_relative_error(p.beta, expected.values.col(1)), 1e-10);
  EXPECT_LT(max_relative_error(p.mean(), expected.values.col(2)), 1e-10);
}

}  // namespace
}  // namespace smoothbeta
