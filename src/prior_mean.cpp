#include "smoothbeta/prior_mean.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "column_spread.hpp"
#include "smoothbeta/loo_loss.hpp"

namespace smoothbeta {
namespace {

// The penalties tried, largest first (each fit starts from the one before): half decades from
// 1e3 to 1e-3, in units of the summed loss over trials of standardised features.
constexpr int kLambdas = 13;
double lambda_at(int k) { return std::pow(10.0, 3.0 - 0.5 * k); }
constexpr int kMaxNewton = 100;
// The least mean the regression gives a class (PriorMean::mean, approximate_loo).
constexpr double kFloor = 1e-12;
// The reaches tried, as multiples of the trials' median distance to their nearest neighbour,
// largest first. With the largest, a query six such distances from every trial keeps 0.32 of
// the regression's departure from the base rate (exp(-(6 / 4)^2 / 2)), one at twelve 0.011.
constexpr double kReachFactors[] = {4.0, 2.0, 1.0, 0.5};

// The squared distance from z (q values) to the nearest row of ref other than row `skip`
// (-1: none skipped); +inf if there is none. Stops adding up a row once it is farther than the
// nearest so far, which leaves the minimum unchanged.
double nearest_squared(const RowMatrix& ref, const double* z, Index skip) {
  double best = std::numeric_limits<double>::infinity();
  const Index q = ref.cols();
  for (Index r = 0; r < ref.rows(); ++r) {
    if (r == skip) continue;
    const double* row = ref.row(r).data();
    double s = 0.0;
    for (Index k = 0; k < q && s < best; ++k) {
      const double e = z[k] - row[k];
      s += e * e;
    }
    if (s < best) best = s;
  }
  return best;
}

// The largest standardised value a query takes, and the largest coefficient a prior holds
// (PriorMean::validate): with both, every logit is finite, however a file sets the scales.
// Far below either, nothing fitted changes: a fitted coefficient is of order 1 to 1e3.
constexpr double kZLimit = 1e100;
constexpr double kCoefficientLimit = 1e100;

// Row i of x on the prior's standardised features, into z.
void standardise(const PriorMean& m, const Eigen::Ref<const RowMatrix>& x, Index i, double* z) {
  for (std::size_t k = 0; k < m.features.size(); ++k) {
    const auto j = static_cast<Index>(k);
    z[k] = std::clamp((x(i, m.features[k]) - m.center(j)) / m.scale(j), -kZLimit, kZLimit);
  }
}

// exp(-(d / reach)^2 / 2) for squared = d^2. A reach whose square is 0 or infinite (only a
// file can hold one) takes the slower form, which is 1 at d = 0 and 0 for an infinite ratio.
double trust_at(double squared, double reach) {
  const double r2 = reach * reach;
  if (r2 > 0.0 && std::isfinite(r2)) return std::exp(-0.5 * squared / r2);
  const double t = std::sqrt(squared) / reach;
  return std::exp(-0.5 * t * t);
}

// base + g (p - base) (p itself without a base), floored and summing to 1, into p (M values).
void damp(double* p, const double* base, double g, Index m) {
  double total = 0.0;
  for (Index c = 0; c < m; ++c) {
    const double v = base == nullptr ? p[c] : base[c] + g * (p[c] - base[c]);
    total += (p[c] = std::max(v, kFloor));
  }
  for (Index c = 0; c < m; ++c) p[c] /= total;
}

// Softmax of M - 1 logits and the reference's 0, into p (M values), stable for large logits.
void softmax(const double* eta, Index m1, double* p) {
  double top = 0.0;
  for (Index c = 0; c < m1; ++c) top = std::max(top, eta[c]);
  double total = std::exp(-top);
  for (Index c = 0; c < m1; ++c) total += (p[c] = std::exp(eta[c] - top));
  p[m1] = std::exp(-top);
  for (Index c = 0; c <= m1; ++c) p[c] /= total;
}

// In-place Cholesky factor (lower) of a symmetric positive definite P x P row-major matrix,
// written out so that its order of operations is fixed. False if it is not positive definite.
bool cholesky(std::vector<double>& a, Index n) {
  for (Index j = 0; j < n; ++j) {
    double d = a[j * n + j];
    for (Index k = 0; k < j; ++k) d -= a[j * n + k] * a[j * n + k];
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    a[j * n + j] = d;
    for (Index i = j + 1; i < n; ++i) {
      double s = a[i * n + j];
      for (Index k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / d;
    }
  }
  return true;
}

// Solves L y = b in place (L lower, from cholesky), then, if `both`, L^T x = y.
void solve(const std::vector<double>& l, Index n, double* b, bool both) {
  for (Index i = 0; i < n; ++i) {
    double s = b[i];
    for (Index k = 0; k < i; ++k) s -= l[i * n + k] * b[k];
    b[i] = s / l[i * n + i];
  }
  if (!both) return;
  for (Index i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (Index k = i + 1; k < n; ++k) s -= l[k * n + i] * b[k];
    b[i] = s / l[i * n + i];
  }
}

// Solves the small dense system a x = b (m x m, row-major) by Gaussian elimination with
// partial pivoting; a and b are overwritten. False if a is singular.
bool solve_small(std::vector<double>& a, std::vector<double>& b, Index m) {
  for (Index c = 0; c < m; ++c) {
    Index pivot = c;
    for (Index r = c + 1; r < m; ++r)
      if (std::abs(a[r * m + c]) > std::abs(a[pivot * m + c])) pivot = r;
    if (a[pivot * m + c] == 0.0) return false;
    if (pivot != c) {
      for (Index k = 0; k < m; ++k) std::swap(a[c * m + k], a[pivot * m + k]);
      std::swap(b[c], b[pivot]);
    }
    for (Index r = c + 1; r < m; ++r) {
      const double f = a[r * m + c] / a[c * m + c];
      for (Index k = c; k < m; ++k) a[r * m + k] -= f * a[c * m + k];
      b[r] -= f * b[c];
    }
  }
  for (Index c = m - 1; c >= 0; --c) {
    double s = b[c];
    for (Index k = c + 1; k < m; ++k) s -= a[c * m + k] * b[k];
    b[c] = s / a[c * m + c];
  }
  return true;
}

// The penalised problem on standardised features with an intercept column: z (n x q1, first
// column 1), counts y (n x M).
struct Problem {
  const RowMatrix& z;
  const Eigen::Ref<const RowMatrix>& y;
  Index n, q1, m1, p;  // trials, columns, free classes, parameters
  VectorXd total;      // N_i

  // eta (n x m1) of beta (m1 x q1, row-major).
  void logits(const std::vector<double>& beta, std::vector<double>& eta) const {
    eta.assign(static_cast<std::size_t>(n * m1), 0.0);
    for (Index i = 0; i < n; ++i)
      for (Index c = 0; c < m1; ++c) {
        double s = 0.0;
        for (Index k = 0; k < q1; ++k) s += beta[c * q1 + k] * z(i, k);
        eta[i * m1 + c] = s;
      }
  }
  double objective(const std::vector<double>& beta, double lambda) const {
    std::vector<double> eta, prob(static_cast<std::size_t>(m1 + 1));
    logits(beta, eta);
    double f = 0.0;
    for (Index i = 0; i < n; ++i) {
      softmax(eta.data() + i * m1, m1, prob.data());
      for (Index c = 0; c <= m1; ++c)
        if (y(i, c) > 0.0) f -= y(i, c) * std::log(std::max(prob[c], 1e-300));
    }
    for (Index c = 0; c < m1; ++c)
      for (Index k = 1; k < q1; ++k) f += 0.5 * lambda * beta[c * q1 + k] * beta[c * q1 + k];
    return f;
  }
  // Gradient g and Hessian h (p x p) of the objective at beta.
  void derivatives(const std::vector<double>& beta, double lambda, std::vector<double>& g,
                   std::vector<double>& h) const {
    std::vector<double> eta, prob(static_cast<std::size_t>(m1 + 1));
    logits(beta, eta);
    g.assign(static_cast<std::size_t>(p), 0.0);
    h.assign(static_cast<std::size_t>(p * p), 0.0);
    for (Index i = 0; i < n; ++i) {
      softmax(eta.data() + i * m1, m1, prob.data());
      for (Index c = 0; c < m1; ++c) {
        const double r = total(i) * prob[c] - y(i, c);
        for (Index k = 0; k < q1; ++k) g[c * q1 + k] += r * z(i, k);
        for (Index c2 = 0; c2 < m1; ++c2) {
          const double w = total(i) * ((c == c2 ? prob[c] : 0.0) - prob[c] * prob[c2]);
          if (w == 0.0) continue;
          for (Index k = 0; k < q1; ++k) {
            const double wk = w * z(i, k);
            double* row = h.data() + (c * q1 + k) * p + c2 * q1;
            for (Index k2 = 0; k2 < q1; ++k2) row[k2] += wk * z(i, k2);
          }
        }
      }
    }
    for (Index c = 0; c < m1; ++c)
      for (Index k = 1; k < q1; ++k) {
        g[c * q1 + k] += lambda * beta[c * q1 + k];
        h[(c * q1 + k) * p + c * q1 + k] += lambda;
      }
  }
};

// Newton's method with halving steps from `beta`; returns the Hessian's Cholesky factor at the
// result in `factor`.
// The gradient g at beta, and the Hessian's Cholesky factor in `factor`.
void factor_at(const Problem& pr, const std::vector<double>& beta, double lambda,
               std::vector<double>& g, std::vector<double>& factor) {
  pr.derivatives(beta, lambda, g, factor);
  if (cholesky(factor, pr.p)) return;
  // The intercepts of a class no trial holds have no curvature: a tiny ridge on every
  // parameter keeps the step defined.
  pr.derivatives(beta, lambda, g, factor);
  for (Index j = 0; j < pr.p; ++j) factor[j * pr.p + j] += 1e-8;
  if (!cholesky(factor, pr.p)) throw std::runtime_error("prior mean: singular Hessian");
}

void newton(const Problem& pr, double lambda, std::vector<double>& beta,
            std::vector<double>& factor) {
  std::vector<double> g;
  double f = pr.objective(beta, lambda);
  bool current = false;  // factor is the Hessian's at beta
  for (int it = 0; it < kMaxNewton; ++it) {
    factor_at(pr, beta, lambda, g, factor);
    current = true;
    std::vector<double> step = g;
    solve(factor, pr.p, step.data(), true);
    double size = 0.0;
    for (double s : step) size = std::max(size, std::abs(s));
    if (size < 1e-10) break;
    double t = 1.0, next = f;
    std::vector<double> trial(beta.size());
    for (int half = 0; half < 40; ++half, t *= 0.5) {
      for (std::size_t j = 0; j < beta.size(); ++j) trial[j] = beta[j] - t * step[j];
      next = pr.objective(trial, lambda);
      if (next <= f) break;
    }
    if (!(next <= f)) break;  // no decrease along the Newton direction: at the minimum
    beta = trial;
    current = false;
    const bool flat = f - next <= 1e-14 * std::max(1.0, std::abs(f));
    f = next;
    if (flat) break;
  }
  if (!current) factor_at(pr, beta, lambda, g, factor);
}

// Each trial's mean without it: eta_-i = eta_i + A_i (I - G_i A_i)^-1 g_i, A_i = X_i K^-1 X_i^T.
RowMatrix approximate_loo(const Problem& pr, const std::vector<double>& beta,
                          const std::vector<double>& factor) {
  const Index m1 = pr.m1, q1 = pr.q1, p = pr.p;
  std::vector<double> eta, prob(static_cast<std::size_t>(m1 + 1));
  pr.logits(beta, eta);
  RowMatrix out(pr.n, m1 + 1);
  std::vector<double> zc(static_cast<std::size_t>(m1 * p)), a(static_cast<std::size_t>(m1 * m1)),
      sys(static_cast<std::size_t>(m1 * m1)), rhs(static_cast<std::size_t>(m1)),
      shifted(static_cast<std::size_t>(m1));
  for (Index i = 0; i < pr.n; ++i) {
    softmax(eta.data() + i * m1, m1, prob.data());
    // L^-1 X_i^T, one column per free class (X_i^T's column c holds z_i in block c).
    for (Index c = 0; c < m1; ++c) {
      double* col = zc.data() + c * p;
      std::fill(col, col + p, 0.0);
      for (Index k = 0; k < q1; ++k) col[c * q1 + k] = pr.z(i, k);
      solve(factor, p, col, false);
    }
    for (Index c = 0; c < m1; ++c)
      for (Index c2 = 0; c2 < m1; ++c2) {
        double s = 0.0;
        for (Index j = 0; j < p; ++j) s += zc[c * p + j] * zc[c2 * p + j];
        a[c * m1 + c2] = s;
      }
    // (I - G A) v = g, then eta_-i = eta_i + A v.
    for (Index c = 0; c < m1; ++c) {
      rhs[c] = pr.total(i) * prob[c] - pr.y(i, c);
      for (Index c2 = 0; c2 < m1; ++c2) {
        double ga = 0.0;
        for (Index c3 = 0; c3 < m1; ++c3) {
          const double gcc = pr.total(i) * ((c == c3 ? prob[c] : 0.0) - prob[c] * prob[c3]);
          ga += gcc * a[c3 * m1 + c2];
        }
        sys[c * m1 + c2] = (c == c2 ? 1.0 : 0.0) - ga;
      }
    }
    if (!solve_small(sys, rhs, m1)) std::fill(rhs.begin(), rhs.end(), 0.0);
    for (Index c = 0; c < m1; ++c) {
      double s = 0.0;
      for (Index c2 = 0; c2 < m1; ++c2) s += a[c * m1 + c2] * rhs[c2];
      shifted[c] = eta[i * m1 + c] + s;
    }
    softmax(shifted.data(), m1, prob.data());
    double total = 0.0;
    for (Index c = 0; c <= m1; ++c) total += (prob[c] = std::max(prob[c], kFloor));
    for (Index c = 0; c <= m1; ++c) out(i, c) = prob[c] / total;
  }
  return out;
}

double loo_score(const RowMatrix& mean, const Eigen::Ref<const RowMatrix>& y, const VectorXd& total,
                 Loss loss) {
  double s = 0.0;
  for (Index i = 0; i < mean.rows(); ++i)
    for (Index c = 0; c < mean.cols(); ++c) {
      if (loss == Loss::kLeastSquares) {
        const double e = mean(i, c) - y(i, c) / total(i);
        s += e * e;
      } else if (y(i, c) > 0.0) {
        s -= y(i, c) * std::log(std::max(mean(i, c), 1e-300));
      }
    }
  return s / static_cast<double>(mean.rows());
}

}  // namespace

RowMatrix PriorMean::mean(const Eigen::Ref<const RowMatrix>& x) const {
  const Index m1 = coefficients.rows(), q = static_cast<Index>(features.size());
  const bool trusted = reference.rows() == 0;
  RowMatrix out(x.rows(), m1 + 1);
  std::vector<double> eta(static_cast<std::size_t>(m1)), z(static_cast<std::size_t>(q));
  for (Index i = 0; i < x.rows(); ++i) {
    standardise(*this, x, i, z.data());
    for (Index c = 0; c < m1; ++c) {
      double s = coefficients(c, 0);
      for (Index k = 0; k < q; ++k) s += coefficients(c, k + 1) * z[k];
      eta[c] = s;
    }
    double* row = out.row(i).data();
    softmax(eta.data(), m1, row);
    // Never exactly 0: a class the regression rules out still gets a prior (a Beta or
    // Dirichlet parameter must be > 0 where no trial is near).
    if (trusted) {
      damp(row, nullptr, 1.0, m1 + 1);
    } else {
      damp(row, base.data(), trust_at(nearest_squared(reference, z.data(), -1), reach), m1 + 1);
    }
  }
  return out;
}

VectorXd PriorMean::trust(const Eigen::Ref<const RowMatrix>& x) const {
  const Index q = static_cast<Index>(features.size());
  VectorXd out = VectorXd::Ones(x.rows());
  if (reference.rows() == 0) return out;
  std::vector<double> z(static_cast<std::size_t>(q));
  for (Index i = 0; i < x.rows(); ++i) {
    standardise(*this, x, i, z.data());
    out(i) = trust_at(nearest_squared(reference, z.data(), -1), reach);
  }
  return out;
}

void PriorMean::validate(Index dims, Index classes) const {
  const Index q = static_cast<Index>(features.size());
  if (coefficients.rows() != classes - 1 || coefficients.cols() != q + 1 || center.size() != q ||
      scale.size() != q)
    throw std::invalid_argument("prior mean: sizes do not agree with " + std::to_string(q) +
                                " features and " + std::to_string(classes) + " classes");
  for (Index k = 0; k < q; ++k) {
    const Index f = features[static_cast<std::size_t>(k)];
    if (f < 0 || f >= dims || (k > 0 && f <= features[static_cast<std::size_t>(k - 1)]))
      throw std::invalid_argument("prior mean: its features must be increasing and below " +
                                  std::to_string(dims));
    if (!std::isfinite(center(k)) || !(scale(k) > 0.0) || !std::isfinite(scale(k)))
      throw std::invalid_argument("prior mean: feature " + std::to_string(f) +
                                  " has a bad centre or scale");
  }
  if (!coefficients.allFinite() || !std::isfinite(lambda) || lambda < 0.0)
    throw std::invalid_argument("prior mean: its coefficients and penalty must be finite");
  if (coefficients.size() > 0 && coefficients.cwiseAbs().maxCoeff() > kCoefficientLimit)
    throw std::invalid_argument("prior mean: a coefficient is larger than 1e100 in magnitude");
  if (reference.rows() == 0) return;
  if (reference.cols() != q || base.size() != classes)
    throw std::invalid_argument("prior mean: its reference needs " + std::to_string(q) +
                                " columns and its base rates " + std::to_string(classes) +
                                " values");
  if (!reference.allFinite() || !(reach > 0.0) || !std::isfinite(reach))
    throw std::invalid_argument("prior mean: its reference must be finite and its reach " +
                                std::to_string(reach) + " finite and > 0");
  for (Index c = 0; c < classes; ++c)
    if (!(base(c) >= 0.0 && base(c) <= 1.0))
      throw std::invalid_argument("prior mean: base rate " + std::to_string(base(c)) +
                                  " is not in [0, 1]");
}

bool PriorMean::operator==(const PriorMean& o) const {
  return features == o.features && center == o.center && scale == o.scale &&
         coefficients.rows() == o.coefficients.rows() &&
         coefficients.cols() == o.coefficients.cols() && coefficients == o.coefficients &&
         lambda == o.lambda && base.size() == o.base.size() && base == o.base &&
         reference.rows() == o.reference.rows() && reference.cols() == o.reference.cols() &&
         reference == o.reference && reach == o.reach;
}

PriorMeanFit fit_prior_mean(const Eigen::Ref<const RowMatrix>& x,
                            const Eigen::Ref<const RowMatrix>& counts,
                            const std::vector<Index>& features, Loss loss,
                            const std::vector<double>& lambdas) {
  const Index n = x.rows(), classes = counts.cols(), q = static_cast<Index>(features.size());
  if (n < 2 || counts.rows() != n || classes < 2)
    throw std::invalid_argument("prior mean: needs at least 2 trials and 2 classes");
  PriorMeanFit fit;
  PriorMean& m = fit.mean;
  m.features = features;
  m.center.resize(q);
  m.scale.resize(q);
  RowMatrix z(n, q + 1);
  for (Index i = 0; i < n; ++i) z(i, 0) = 1.0;
  for (Index k = 0; k < q; ++k) {
    const Index f = features[static_cast<std::size_t>(k)];
    if (f < 0 || f >= x.cols())
      throw std::invalid_argument("prior mean: feature " + std::to_string(f) + " out of range");
    const auto [mean, sd] = internal::column_spread(x, f);
    m.center(k) = mean;
    m.scale(k) = sd > 0.0 ? sd : 1.0;
    for (Index i = 0; i < n; ++i) z(i, k + 1) = (x(i, f) - mean) / m.scale(k);
  }
  Problem pr{z, counts, n, q + 1, classes - 1, (classes - 1) * (q + 1), counts.rowwise().sum()};
  // The intercepts start at the log ratios of the classes' overall counts.
  std::vector<double> beta(static_cast<std::size_t>(pr.p), 0.0), factor;
  VectorXd class_total = VectorXd::Zero(classes);
  for (Index i = 0; i < n; ++i)
    for (Index c = 0; c < classes; ++c) class_total(c) += counts(i, c);
  for (Index c = 0; c < pr.m1; ++c)
    beta[c * pr.q1] =
        std::log(std::max(class_total(c), 0.5)) - std::log(std::max(class_total(pr.m1), 0.5));
  // Where the regression is trusted: up to kPriorReferenceRows trials evenly spaced, each
  // trial's squared distance to the nearest reference row but its own, and the reaches to try
  // (none when no two trials differ: the regression is then flat).
  const Index r = q == 0 ? 0 : std::min(n, kPriorReferenceRows);
  RowMatrix reference(r, q);
  std::vector<Index> own(static_cast<std::size_t>(n), -1);
  for (Index j = 0; j < r; ++j) {
    const Index i = j * n / r;
    reference.row(j) = z.row(i).tail(q);
    own[static_cast<std::size_t>(i)] = j;
  }
  VectorXd far(n);
  std::vector<double> spacing;
  for (Index i = 0; i < n; ++i) {
    far(i) = r == 0 ? 0.0 : nearest_squared(reference, z.row(i).data() + 1, own[i]);
    if (far(i) > 0.0 && std::isfinite(far(i))) spacing.push_back(std::sqrt(far(i)));
  }
  std::vector<double> reaches;
  if (!spacing.empty()) {
    const auto middle = spacing.begin() + static_cast<std::ptrdiff_t>(spacing.size() / 2);
    std::nth_element(spacing.begin(), middle, spacing.end());
    for (const double f : kReachFactors) reaches.push_back(f * *middle);
  }
  // The base rates, overall and without each trial.
  double all = 0.0;
  for (Index c = 0; c < classes; ++c) all += class_total(c);
  m.base = class_total / all;
  RowMatrix loo_base(n, classes);
  for (Index i = 0; i < n; ++i) {
    const double rest = all - pr.total(i);
    for (Index c = 0; c < classes; ++c)
      loo_base(i, c) = rest > 0.0 ? (class_total(c) - counts(i, c)) / rest : m.base(c);
  }
  if (!reaches.empty()) m.reference = std::move(reference);

  fit.loo_loss = std::numeric_limits<double>::infinity();
  std::vector<double> grid = lambdas;
  if (grid.empty())
    for (int k = 0; k < kLambdas; ++k) grid.push_back(lambda_at(k));
  for (const double lambda : grid) {
    if (!(lambda > 0.0) || !std::isfinite(lambda))
      throw std::invalid_argument("prior mean: a penalty must be finite and > 0");
    newton(pr, lambda, beta, factor);
    const RowMatrix loo = approximate_loo(pr, beta, factor);
    const auto keep = [&](RowMatrix&& mean, double reach) {
      const double score = loo_score(mean, counts, pr.total, loss);
      if (!(score < fit.loo_loss)) return;
      fit.loo_loss = score;
      fit.loo_mean = std::move(mean);
      m.lambda = lambda;
      m.reach = reach;
      m.coefficients = Eigen::Map<const RowMatrix>(beta.data(), pr.m1, pr.q1);
    };
    if (reaches.empty()) keep(RowMatrix(loo), 0.0);
    for (const double reach : reaches) {
      RowMatrix damped = loo;
      for (Index i = 0; i < n; ++i)
        damp(damped.row(i).data(), loo_base.row(i).data(), trust_at(far(i), reach), classes);
      keep(std::move(damped), reach);
    }
  }
  return fit;
}

}  // namespace smoothbeta
