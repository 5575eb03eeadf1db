// Kernel (Eq. 4) and tiled kernel-weighted sums, against plain double loops.
#include "smoothbeta/kernel.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "fast_exp.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing::max_relative_error;
using testing::random_matrix;

// The brute-force reference: every pair, every feature, straight from Eq. 4.
RowMatrix brute_sums(const RowMatrix& q, const RowMatrix& x, const RowMatrix& w,
                     const VectorXd& precision) {
  RowMatrix out = RowMatrix::Zero(q.rows(), w.cols());
  for (Index r = 0; r < q.rows(); ++r)
    for (Index i = 0; i < x.rows(); ++i) {
      double e = 0.0;
      for (Index k = 0; k < x.cols(); ++k) e += precision(k) * std::pow(q(r, k) - x(i, k), 2);
      const double kv = std::exp(-0.5 * e);
      for (Index j = 0; j < w.cols(); ++j) out(r, j) += kv * w(i, j);
    }
  return out;
}

TEST(Kernel, PairMatchesFormula) {
  VectorXd x(3), y(3), w(3);
  x << 0.1, -2.0, 5.0;
  y << 0.4, 1.0, 4.0;
  w << 2.0, 0.5, 0.0;
  const double expected = std::exp(-0.5 * (2.0 * 0.09 + 0.5 * 9.0));
  EXPECT_NEAR(kernel(x, y, w), expected, 1e-15);
  EXPECT_DOUBLE_EQ(kernel(x, x, w), 1.0);
}

TEST(Kernel, SwitchedOffFeatureIsNotRead) {
  VectorXd x(2), y(2), w(2);
  x << 0.0, std::numeric_limits<double>::quiet_NaN();
  y << 1.0, 3.0;
  w << 1.0, 0.0;
  EXPECT_NEAR(kernel(x, y, w), std::exp(-0.5), 1e-15);
}

TEST(Kernel, ActiveFeatures) {
  VectorXd w(5);
  w << 0.0, 1.0, 0.0, 3.0, 1e-300;
  EXPECT_EQ(active_features(w), (std::vector<Index>{1, 3, 4}));
}

TEST(KernelSums, MatchBruteForceForAnyTiling) {
  const RowMatrix x = random_matrix(37, 4, 1, -1.0, 1.0);
  const RowMatrix q = random_matrix(23, 4, 2, -1.2, 1.2);
  const RowMatrix w = random_matrix(37, 3, 3, 0.0, 2.0);
  VectorXd precision(4);
  precision << 3.0, 0.0, 10.0, 0.7;
  const RowMatrix expected = brute_sums(q, x, w, precision);
  for (Index qt : {1, 5, 256}) {
    KernelSumOptions o;
    o.query_tile = qt;
    EXPECT_LT(max_relative_error(kernel_weighted_sums(q, x, w, precision, o), expected), 1e-12)
        << "query tile " << qt;
  }
}

TEST(KernelSums, AccurateFarFromTheOrigin) {
  // Features with a large common offset: the expanded square must not lose the small
  // differences (the sums centre the coordinates on the trials).
  RowMatrix x = random_matrix(50, 3, 4, 0.0, 1.0).array() + 1e6;
  RowMatrix q = random_matrix(20, 3, 5, 0.0, 1.0).array() + 1e6;
  const RowMatrix w = random_matrix(50, 2, 6, 0.5, 1.0);
  const VectorXd precision = VectorXd::Constant(3, 20.0);
  EXPECT_LT(
      max_relative_error(kernel_weighted_sums(q, x, w, precision), brute_sums(q, x, w, precision)),
      1e-9);
}

TEST(KernelSums, FarAwayTrialsContributeNothing) {
  // Exponents far below exp's range: the kernel is exactly 0, never NaN or garbage.
  RowMatrix x(2, 1), q(1, 1), w(2, 1);
  x << 0.0, 30.0;
  q << 0.0;
  w << 1.0, 1.0;
  const RowMatrix out = kernel_weighted_sums(q, x, w, VectorXd::Constant(1, 1e3));
  EXPECT_EQ(out(0, 0), 1.0);
}

TEST(KernelSums, ExponentialIsAccurateOverItsRange) {
  // One trial at distance r from the query: the sum is exp(-r^2/2), checked against std::exp
  // over the whole range the kernel can take.
  for (double e = 0.0; e < 700.0; e = e * 1.37 + 0.01) {
    RowMatrix x(1, 1), q(1, 1), w(1, 1);
    x << std::sqrt(2.0 * e);
    q << 0.0;
    w << 1.0;
    const double got = kernel_weighted_sums(q, x, w, VectorXd::Ones(1))(0, 0);
    EXPECT_LT(testing::relative_error(got, std::exp(-e)), 1e-13) << "exponent " << -e;
  }
}

TEST(FastExp, CloseToStdExpOverTheWholeRange) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> wide(-708.0, 0.0), narrow(-1.0, 0.0);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i % 2 == 0 ? wide(rng) : narrow(rng);
    worst = std::max(worst, testing::relative_error(internal::exp_nonpositive(x), std::exp(x)));
  }
  EXPECT_LT(worst, 5e-16);  // a few ulp
  EXPECT_EQ(internal::exp_nonpositive(0.0), 1.0);
  EXPECT_EQ(internal::exp_nonpositive(-708.5), 0.0);
  EXPECT_EQ(internal::exp_nonpositive(-1e300), 0.0);
  // Far below -708 the exponent field cannot be formed; under UBSan (make sanitize) these
  // showed a left shift of a negative value until it was built in unsigned arithmetic.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(internal::exp_nonpositive(-inf), 0.0);
  EXPECT_EQ(internal::exp_nonpositive(-std::numeric_limits<double>::max()), 0.0);
  double in[internal::kVecWidth], out[internal::kVecWidth];
  for (int l = 0; l < internal::kVecWidth; ++l) in[l] = l % 2 ? -inf : -1e300 * (l + 1);
  internal::store_vec(out, internal::exp_nonpositive(internal::load_vec(in)));
  for (int l = 0; l < internal::kVecWidth; ++l) EXPECT_EQ(out[l], 0.0) << "x = " << in[l];
}

TEST(FastExp, VectorGivesTheSameBitsAsScalar) {
  // The vector form (AVX-512 instructions where present) must agree with the scalar form to
  // the bit, or results would depend on the machine.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-750.0, 0.0);
  for (int i = 0; i < 100000; ++i) {
    double in[internal::kVecWidth], out[internal::kVecWidth];
    for (double& v : in) v = i % 3 == 0 ? u(rng) / 700.0 : u(rng);
    internal::store_vec(out, internal::exp_nonpositive(internal::load_vec(in)));
    for (int l = 0; l < internal::kVecWidth; ++l)
      ASSERT_EQ(out[l], internal::exp_nonpositive(in[l])) << "x = " << in[l];
  }
}

TEST(KernelSums, AllFeaturesOffGivesColumnSums) {
  const RowMatrix x = random_matrix(10, 2, 7);
  const RowMatrix q = random_matrix(4, 2, 8);
  const RowMatrix w = random_matrix(10, 2, 9);
  const RowMatrix out = kernel_weighted_sums(q, x, w, VectorXd::Zero(2));
  for (Index r = 0; r < 4; ++r)
    for (Index j = 0; j < 2; ++j) EXPECT_NEAR(out(r, j), w.col(j).sum(), 1e-13);
}

TEST(KernelSums, EmptyTrialsGiveZero) {
  const RowMatrix out = kernel_weighted_sums(random_matrix(3, 2, 1), RowMatrix(0, 2),
                                             RowMatrix(0, 2), VectorXd::Ones(2));
  EXPECT_EQ(out.rows(), 3);
  EXPECT_TRUE((out.array() == 0.0).all());
}

TEST(KernelSums, SameResultWhateverTheThreadCount) {
  const RowMatrix x = random_matrix(300, 5, 10);
  const RowMatrix q = random_matrix(1000, 5, 11);
  const RowMatrix w = random_matrix(300, 2, 12);
  const VectorXd precision = VectorXd::Constant(5, 4.0);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const RowMatrix one = kernel_weighted_sums(q, x, w, precision);
  omp_set_num_threads(std::max(2, threads));
  const RowMatrix many = kernel_weighted_sums(q, x, w, precision);
  omp_set_num_threads(threads);
  EXPECT_TRUE(one == many);
}

TEST(KernelSums, RejectsBadInput) {
  const RowMatrix x = random_matrix(5, 2, 1);
  const RowMatrix w = random_matrix(5, 2, 2);
  VectorXd bad(2);
  bad << 1.0, -1.0;
  EXPECT_THROW(kernel_weighted_sums(x, x, w, bad), std::invalid_argument);
  bad << 1.0, std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(kernel_weighted_sums(x, x, w, bad), std::invalid_argument);
  EXPECT_THROW(kernel_weighted_sums(x, x, w, VectorXd::Ones(3)), std::invalid_argument);
  EXPECT_THROW(kernel_weighted_sums(random_matrix(2, 3, 3), x, w, VectorXd::Ones(2)),
               std::invalid_argument);
  RowMatrix q = random_matrix(3, 2, 4);
  q(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(kernel_weighted_sums(q, x, w, VectorXd::Ones(2)), std::invalid_argument);
  KernelSumOptions o;
  o.query_tile = 0;
  EXPECT_THROW(kernel_weighted_sums(x, x, w, VectorXd::Ones(2), o), std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta
