#include "smoothbeta/loo_loss.hpp"

#include <algorithm>
#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "kernel_internal.hpp"
#include "loo_problem.hpp"

namespace smoothbeta {

const char* to_string(Loss loss) noexcept {
  switch (loss) {
    case Loss::kLeastSquares:
      return "least-squares";
    case Loss::kPseudoLikelihood:
      return "pseudo-likelihood";
  }
  return "unknown";
}

Loss parse_loss(const std::string& name) {
  if (name == "least-squares") return Loss::kLeastSquares;
  if (name == "pseudo-likelihood") return Loss::kPseudoLikelihood;
  throw std::invalid_argument("loss '" + name +
                              "' is not one of: least-squares, pseudo-likelihood");
}

namespace internal {
namespace {

// Rows per tile: up to 128, fewer for large n, so that the tile's kernel rows (rows x n doubles,
// a few such arrays per thread) stay near 2^21 entries. Depends on n only, never on threads.
Index row_tile(Index n) {
  return std::clamp<Index>((Index{1} << 21) / std::max<Index>(n, 1), 8, 128);
}
// Row tiles are processed in waves of this many; each tile's partial sums are added in tile
// order, so the result does not depend on the number of threads, and the partial column sums
// held at once stay at kWave x n whatever n is.
constexpr Index kWave = 32;

}  // namespace

struct LooProblem::TileResult {
  double value = 0.0;
  VectorXd gradient;    // -2 x the tile's part of sum_ij c_ij (x_ik - x_jk)^2 without column terms
  VectorXd column_sum;  // sum over the tile's rows i of c_ij, for every j
};

LooProblem::LooProblem(const SmoothedDirichlet& engine, Loss loss, bool binary)
    : loss_(loss), binary_(binary), counts_(engine.counts()), prior_(engine.prior()) {
  const auto x = engine.trials();
  const Index n = x.rows();
  const Index d = x.cols();
  if (n < 2)
    throw std::invalid_argument("the leave-one-out loss needs at least 2 trials, the model has " +
                                std::to_string(n));
  xs_.resize(n, d);
  spread_.resize(d);
  for (Index k = 0; k < d; ++k) {
    const double mean = x.col(k).mean();
    const double sd = std::sqrt((x.col(k).array() - mean).square().mean());
    spread_(k) = sd;
    if (sd > 0.0)
      xs_.col(k) = (x.col(k).array() - mean) / sd;
    else
      xs_.col(k).setZero();
  }
  log_coefficient_.resize(n);
  for (Index i = 0; i < n; ++i) {
    double c = boost::math::lgamma(counts_.row(i).sum() + 1.0);
    for (Index j = 0; j < counts_.cols(); ++j) c -= boost::math::lgamma(counts_(i, j) + 1.0);
    log_coefficient_(i) = c;
  }
}

VectorXd LooProblem::to_standard(const VectorXd& w) const {
  return w.array() * spread_.array().square();
}

VectorXd LooProblem::to_feature_units(const VectorXd& v) const {
  VectorXd w(v.size());
  for (Index k = 0; k < v.size(); ++k)
    w(k) = spread_(k) > 0.0 ? v(k) / (spread_(k) * spread_(k)) : 0.0;
  return w;
}

double LooProblem::row_loss(Index i, const double* a, double* partial) const {
  const Index classes = counts_.cols();
  const double* y = counts_.row(i).data();
  double total_a = 0.0, total_y = 0.0;
  for (Index j = 0; j < classes; ++j) {
    total_a += a[j];
    total_y += y[j];
  }
  if (loss_ == Loss::kLeastSquares) {
    // Eq. 10 summed over classes: sum_c (a_c / A - y_c / N)^2. Its derivative in a_j is
    // 2 e_j / A - 2 (sum_c e_c a_c) / A^2, e_c the error of class c.
    const double scale = binary_ ? 0.5 : 1.0;  // two-class sum = 2 x Eq. 10
    double value = 0.0, weighted = 0.0;
    for (Index j = 0; j < classes; ++j) {
      const double e = a[j] / total_a - y[j] / total_y;
      value += e * e;
      weighted += e * a[j];
      partial[j] = e;  // completed below
    }
    for (Index j = 0; j < classes; ++j)
      partial[j] = scale * 2.0 * (partial[j] / total_a - weighted / (total_a * total_a));
    return scale * value;
  }
  // Footnote 1's pseudo-likelihood: minus the log Dirichlet-multinomial (beta-binomial for
  // M = 2) probability of row i's counts under its leave-one-out posterior.
  // Boost's lgamma, not std::lgamma: glibc's writes the global signgam, a data race when rows
  // are evaluated on several threads.
  using boost::math::digamma;
  double log_p =
      log_coefficient_(i) + boost::math::lgamma(total_a) - boost::math::lgamma(total_a + total_y);
  const double common = digamma(total_a) - digamma(total_a + total_y);
  for (Index j = 0; j < classes; ++j) {
    log_p += boost::math::lgamma(a[j] + y[j]) - boost::math::lgamma(a[j]);
    partial[j] = -(common + digamma(a[j] + y[j]) - digamma(a[j]));
  }
  return -log_p;
}

void LooProblem::evaluate_tile(Index r0, Index rn, const ScaledTrials& st, bool with_gradient,
                               TileResult& out) const {
  const Index n = size();
  const Index classes = counts_.cols();
  RowMatrix k;
  kernel_block(st.z.middleRows(r0, rn), st.half_norm.segment(r0, rn), st, 0, n, k);
  for (Index r = 0; r < rn; ++r) k(r, r0 + r) = 0.0;  // leave trial r0 + r out of its own sum

  RowMatrix a = k * counts_;
  a.rowwise() += prior_.transpose();
  RowMatrix partial(rn, classes);
  out.value = 0.0;
  for (Index r = 0; r < rn; ++r)
    out.value += row_loss(r0 + r, a.row(r).data(), partial.row(r).data());
  if (!with_gradient) return;

  // dk_ij / dv_k = -1/2 (x_ik - x_jk)^2 k_ij, so d loss / dv_k = -1/2 sum_ij c_ij (x_ik - x_jk)^2
  // with c_ij = k_ij sum_c partial_ic y_jc. Expanding the square turns the triple sum into row
  // sums, column sums and one product C X: O(n^2 d), no n x n x d array.
  RowMatrix c = (partial * counts_.transpose()).cwiseProduct(k);
  const auto xt = xs_.middleRows(r0, rn);
  const VectorXd row_sum = c.rowwise().sum();
  const RowMatrix cx = c * xs_;
  out.gradient = (xt.array().square().colwise() * row_sum.array()).colwise().sum().transpose() -
                 2.0 * (xt.array() * cx.array()).colwise().sum().transpose();
  out.column_sum = c.colwise().sum().transpose();
}

double LooProblem::evaluate(const VectorXd& v, VectorXd* gradient) const {
  const Index n = size();
  const Index d = dims();
  const ScaledTrials st(xs_, v);
  const Index rows = row_tile(n);
  const Index tiles = (n + rows - 1) / rows;
  const bool with_gradient = gradient != nullptr;

  double value = 0.0;
  VectorXd g = VectorXd::Zero(d);
  VectorXd column_sum = VectorXd::Zero(n);
  std::vector<TileResult> results(static_cast<std::size_t>(std::min(tiles, kWave)));
  for (Index w0 = 0; w0 < tiles; w0 += kWave) {
    const Index wn = std::min(kWave, tiles - w0);
#pragma omp parallel for schedule(static)
    for (Index t = 0; t < wn; ++t) {
      const Index r0 = (w0 + t) * rows;
      evaluate_tile(r0, std::min(rows, n - r0), st, with_gradient,
                    results[static_cast<std::size_t>(t)]);
    }
    for (Index t = 0; t < wn; ++t) {
      const TileResult& r = results[static_cast<std::size_t>(t)];
      value += r.value;
      if (with_gradient) {
        g += r.gradient;
        column_sum += r.column_sum;
      }
    }
  }
  if (with_gradient) {
    g += (xs_.array().square().colwise() * column_sum.array()).colwise().sum().transpose().matrix();
    *gradient = (-0.5 / static_cast<double>(n)) * g;
    for (Index k = 0; k < d; ++k)
      if (spread_(k) == 0.0) (*gradient)(k) = 0.0;
  }
  return value / static_cast<double>(n);
}

}  // namespace internal

namespace {

LossValue evaluate_in_feature_units(const SmoothedDirichlet& engine, const VectorXd& precision,
                                    Loss loss, bool binary, bool with_gradient) {
  validate_precision(precision, engine.dims());
  const internal::LooProblem problem(engine, loss, binary);
  LossValue result;
  VectorXd g;
  result.value = problem.evaluate(problem.to_standard(precision), with_gradient ? &g : nullptr);
  // d loss / dw_k = d loss / dv_k * sd_k^2, since v_k = w_k sd_k^2.
  if (with_gradient) result.gradient = g.array() * problem.spread().array().square();
  return result;
}

}  // namespace

LossValue loo_loss(const SmoothedBeta& model, const VectorXd& precision, Loss loss,
                   bool with_gradient) {
  return evaluate_in_feature_units(model.engine(), precision, loss, true, with_gradient);
}

LossValue loo_loss(const SmoothedDirichlet& model, const VectorXd& precision, Loss loss,
                   bool with_gradient) {
  return evaluate_in_feature_units(model, precision, loss, false, with_gradient);
}

}  // namespace smoothbeta
