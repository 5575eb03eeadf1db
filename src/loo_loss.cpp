#include "smoothbeta/loo_loss.hpp"

#include <algorithm>
#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "column_spread.hpp"
#include "interrupt_poll.hpp"
#include "kernel_internal.hpp"
#include "loo_problem.hpp"
#include "smoothbeta/parallel.hpp"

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

// Every sum below is written out in a fixed order, not left to Eigen's products and reductions:
// Eigen splits a product's inner dimension into blocks sized from the CPU's cache sizes, read at
// run time, and its reductions add in the order of its packets (4 or 8 doubles by instruction
// set), so the same trials learned other precisions, in their last bits, on another CPU; a later
// selection then went another way (issue 10: EI 17 or 18 of 18 in the same run of Table 2).
// Here a sum over a long index runs over kLanes logical lanes combined in one tree, and every
// other sum runs in index order, so the compiler may vectorise across independent sums but
// never reorders one; and this file is compiled without FMA contraction (CMakeLists.txt), which
// GCC applied differently for AVX2 and AVX-512.
constexpr Index kLanes = 8;
// Query rows whose kernel rows (and products with the features) are computed together, so that
// each trial coordinate read serves all of them.
constexpr int kRowBlock = 4;

Index padded(Index n) { return (n + kLanes - 1) / kLanes * kLanes; }

}  // namespace

// The scaled trial coordinates of one evaluation, transposed to one padded row per active
// feature, read by every tile.
struct TrialLanes {
  explicit TrialLanes(const ScaledTrials& st)
      : n(st.z.rows()),
        padded(internal::padded(n)),
        active(st.z.cols()),
        zt(static_cast<std::size_t>(active * padded), 0.0),
        half_norm(static_cast<std::size_t>(padded), 0.0),
        z(st.z.data()) {
    for (Index i = 0; i < n; ++i) {
      for (Index f = 0; f < active; ++f) zt[static_cast<std::size_t>(f * padded + i)] = st.z(i, f);
      half_norm[static_cast<std::size_t>(i)] = st.half_norm(i);
    }
  }
  Index n, padded, active;
  std::vector<double> zt;         // active x padded
  std::vector<double> half_norm;  // |z_i|^2 / 2, padded
  const double* z;                // n x active, row-major
};

namespace {

double combine_lanes(const double* acc) {
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

// sum_i x_i y_i over len entries, len a multiple of kLanes.
double lane_dot(const double* x, const double* y, Index len) {
  double acc[kLanes] = {};
  for (Index i = 0; i < len; i += kLanes)
    for (Index l = 0; l < kLanes; ++l) acc[l] += x[i + l] * y[i + l];
  return combine_lanes(acc);
}

double lane_sum(const double* x, Index len) {
  double acc[kLanes] = {};
  for (Index i = 0; i < len; i += kLanes)
    for (Index l = 0; l < kLanes; ++l) acc[l] += x[i + l];
  return combine_lanes(acc);
}

// kLanes doubles as whole vectors of the target's width: 1 (AVX-512), 2 (AVX2) or 4 (SSE2).
// Each logical lane does the same operations in the same order at every width.
constexpr int kVecs = static_cast<int>(kLanes) / kVecWidth;
static_assert(kLanes % kVecWidth == 0, "a lane group must be whole vectors");

// Kernel rows of Q trials (rows `zq` of the scaled coordinates, stride `active`) against all
// n trials: k[q * np + c] = exp(z_q . z_c - |z_q|^2/2 - |z_c|^2/2), 0 in the padding c >= n.
// The dot products run over the features in order, kLanes trials at a time. Coordinates are
// centred on the trials' mean, which keeps the cancellation error of expanding the square near
// machine precision for pairs near the data, where kernels are not tiny.
template <int Q>
void kernel_rows(const double* zq, const double* hq, const TrialLanes& lanes, double* k) {
  const Index np = lanes.padded, a = lanes.active;
  for (Index c0 = 0; c0 < np; c0 += kLanes) {
    Vec acc[Q][kVecs] = {};
    for (Index f = 0; f < a; ++f) {
      const double* zt = lanes.zt.data() + f * np + c0;
      Vec t[kVecs];
      for (int v = 0; v < kVecs; ++v) t[v] = load_vec(zt + v * kVecWidth);
      for (int q = 0; q < Q; ++q) {
        const double s = zq[q * a + f];
        for (int v = 0; v < kVecs; ++v) acc[q][v] += s * t[v];
      }
    }
    for (int q = 0; q < Q; ++q)
      for (int v = 0; v < kVecs; ++v) {
        const Index c = c0 + v * kVecWidth;
        // The exact exponent is <= 0; rounding may exceed it.
        const Vec e = (acc[q][v] - hq[q]) - load_vec(lanes.half_norm.data() + c);
        store_vec(k + q * np + c, exp_nonpositive(min_zero(e)));
      }
  }
  for (int q = 0; q < Q; ++q)
    for (Index c = lanes.n; c < np; ++c) k[q * np + c] = 0.0;
}

// out[q * dp + f] = sum_c k[q * np + c] x[c * dp + f] for Q kernel rows, summed over c in order.
template <int Q>
void rows_times_features(const double* k, Index np, const double* x, Index n, Index dp,
                         double* out) {
  for (Index f0 = 0; f0 < dp; f0 += kLanes) {
    Vec acc[Q][kVecs] = {};
    for (Index c = 0; c < n; ++c) {
      const double* xc = x + c * dp + f0;
      Vec t[kVecs];
      for (int v = 0; v < kVecs; ++v) t[v] = load_vec(xc + v * kVecWidth);
      for (int q = 0; q < Q; ++q) {
        const double s = k[q * np + c];
        for (int v = 0; v < kVecs; ++v) acc[q][v] += s * t[v];
      }
    }
    for (int q = 0; q < Q; ++q)
      for (int v = 0; v < kVecs; ++v) store_vec(out + q * dp + f0 + v * kVecWidth, acc[q][v]);
  }
}

}  // namespace

struct LooProblem::TileResult {
  double value = 0.0;
  VectorXd gradient;               // -2 x the tile's part of sum_ij c_ij (x_ik - x_jk)^2
                                   // without column terms
  std::vector<double> column_sum;  // sum over the tile's rows i of c_ij, for every j (padded)
  std::vector<double> prior_gradient;  // M values: sum of the rows' d loss / d a_c; then the
                                       // weight's: sum of d loss / d a_c times its kernel sum
};

// The standardised trials in the features the gradient is asked for: all of them in the
// padded layout itself, or a packed copy of some (LooProblem::evaluate).
struct LooProblem::GradientColumns {
  const double* x;  // n rows of `stride` values
  Index stride;     // a multiple of kLanes; the padding is 0
  Index count;      // features in a row
};

LooProblem::LooProblem(const SmoothedDirichlet& engine, Loss loss, bool binary,
                       std::vector<Index> held_out, bool balanced)
    : loss_(loss),
      binary_(binary),
      counts_(engine.counts()),
      prior_(engine.prior()),
      weight_(engine.count_weight()),
      rows_(std::move(held_out)) {
  if (const AdaptivePrior* adaptive = engine.adaptive_prior()) {
    row_mean_ = std::make_shared<const RowMatrix>(adaptive->mean.mean(engine.trials()));
    strength_ = adaptive->strength;
  }
  const auto x = engine.trials();
  const Index n = x.rows();
  const Index d = x.cols();
  if (n < 2)
    throw std::invalid_argument("the leave-one-out loss needs at least 2 trials, the model has " +
                                std::to_string(n));
  if (rows_.empty()) {
    rows_.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) rows_[static_cast<std::size_t>(i)] = i;
  }
  for (std::size_t r = 0; r < rows_.size(); ++r)
    if (rows_[r] < 0 || rows_[r] >= n || (r > 0 && rows_[r] <= rows_[r - 1]))
      throw std::invalid_argument(
          "the held-out rows must be strictly increasing trial indices below " + std::to_string(n));
  n_padded_ = padded(n);
  d_padded_ = padded(d);
  xs_padded_.assign(static_cast<std::size_t>(n * d_padded_), 0.0);
  spread_.resize(d);
  for (Index k = 0; k < d; ++k) {
    const auto [mean, sd] = column_spread(x, k);
    spread_(k) = sd;
    for (Index i = 0; i < n; ++i)
      xs_padded_[static_cast<std::size_t>(i * d_padded_ + k)] = sd > 0.0 ? (x(i, k) - mean) / sd : 0.0;
  }
  const Index classes = counts_.cols();
  counts_t_.assign(static_cast<std::size_t>(classes * n_padded_), 0.0);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < classes; ++j)
      counts_t_[static_cast<std::size_t>(j * n_padded_ + i)] = counts_(i, j);
  log_coefficient_.resize(n);
  for (Index i = 0; i < n; ++i) {
    double total = 0.0;
    for (Index j = 0; j < classes; ++j) total += counts_(i, j);
    several_counts_ = several_counts_ || total != 1.0;
    double c = boost::math::lgamma(total + 1.0);
    for (Index j = 0; j < classes; ++j) c -= boost::math::lgamma(counts_(i, j) + 1.0);
    log_coefficient_(i) = c;
  }
  if (balanced) {
    // Row i holds class c in the share y_ic / N_i; T_c adds those shares over the trials, and
    // w_i = sum_c (y_ic / N_i) n / (M' T_c) over the M' classes present, so that each class
    // weighs n / M' in all and the weights average to 1.
    VectorXd share_total = VectorXd::Zero(classes);
    for (Index i = 0; i < n; ++i) {
      double total = 0.0;
      for (Index j = 0; j < classes; ++j) total += counts_(i, j);
      for (Index j = 0; j < classes; ++j) share_total(j) += counts_(i, j) / total;
    }
    Index present = 0;
    for (Index j = 0; j < classes; ++j) present += share_total(j) > 0.0 ? 1 : 0;
    row_weight_.resize(n);
    for (Index i = 0; i < n; ++i) {
      double total = 0.0, w = 0.0;
      for (Index j = 0; j < classes; ++j) total += counts_(i, j);
      for (Index j = 0; j < classes; ++j)
        if (counts_(i, j) > 0.0)
          w += counts_(i, j) / total * static_cast<double>(n) /
               (static_cast<double>(present) * share_total(j));
      row_weight_(i) = w;
    }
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
  // The row's weight in a balanced loss (1 otherwise, which multiplies exactly).
  const double row_weight = row_weight_.size() == 0 ? 1.0 : row_weight_(i);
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
      partial[j] =
          row_weight * (scale * 2.0 * (partial[j] / total_a - weighted / (total_a * total_a)));
    return row_weight * (scale * value);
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
    partial[j] = -row_weight * (common + digamma(a[j] + y[j]) - digamma(a[j]));
  }
  return -row_weight * log_p;
}

void LooProblem::evaluate_tile(Index r0, Index rn, const TrialLanes& lanes,
                               const GradientColumns* columns, const PriorTerms& terms,
                               bool prior_gradient, TileResult& out) const {
  const Index n = size(), np = n_padded_;
  const Index classes = counts_.cols();
  const Index a = lanes.active;
  const std::size_t rnp = static_cast<std::size_t>(np);
  const Index* rows = rows_.data() + r0;  // the tile's held-out trials
  // Their scaled coordinates, gathered so that each block of kRowBlock is contiguous.
  std::vector<double> zq(static_cast<std::size_t>(rn * a)), hq(static_cast<std::size_t>(rn));
  for (Index r = 0; r < rn; ++r) {
    for (Index f = 0; f < a; ++f) zq[r * a + f] = lanes.z[rows[r] * a + f];
    hq[r] = lanes.half_norm[static_cast<std::size_t>(rows[r])];
  }
  std::vector<double> k(static_cast<std::size_t>(rn) * rnp);
  Index r = 0;
  for (; r + kRowBlock <= rn; r += kRowBlock)
    kernel_rows<kRowBlock>(zq.data() + r * a, hq.data() + r, lanes, k.data() + r * np);
  for (; r < rn; ++r) kernel_rows<1>(zq.data() + r * a, hq.data() + r, lanes, k.data() + r * np);
  for (r = 0; r < rn; ++r) k[r * rnp + rows[r]] = 0.0;  // leave each trial out of its own sum

  // a_i = prior + weight * sum_j k_ij y_j (Eq. 7 without trial i) and the loss of each row.
  // (A weight of 1 multiplies exactly: the paper's model keeps its bits.)
  const double count_weight = terms.weight;
  std::vector<double> alpha(static_cast<std::size_t>(classes)),
      sum(static_cast<std::size_t>(classes)), partial(static_cast<std::size_t>(rn * classes));
  out.value = 0.0;
  if (prior_gradient) out.prior_gradient.assign(static_cast<std::size_t>(classes + 2), 0.0);
  const RowMatrix* mean = terms.row_mean.get();
  for (r = 0; r < rn; ++r) {
    for (Index j = 0; j < classes; ++j) {
      sum[j] = lane_dot(k.data() + r * np, counts_t_.data() + j * np, np);
      const double prior = mean != nullptr ? terms.strength * (*mean)(rows[r], j) : terms.prior(j);
      alpha[j] = count_weight * sum[j] + prior;
    }
    double* p = partial.data() + r * classes;
    out.value += row_loss(rows[r], alpha.data(), p);
    if (prior_gradient)
      for (Index j = 0; j < classes; ++j) {
        out.prior_gradient[j] += p[j];
        out.prior_gradient[classes] += p[j] * sum[j];
        if (mean != nullptr) out.prior_gradient[classes + 1] += p[j] * (*mean)(rows[r], j);
      }
    // The precisions reach a_c through weight * k_ij.
    if (count_weight != 1.0)
      for (Index j = 0; j < classes; ++j) p[j] *= count_weight;
  }
  if (columns == nullptr) return;

  // dk_ij / dv_k = -1/2 (x_ik - x_jk)^2 k_ij, so d loss / dv_k = -1/2 sum_ij c_ij (x_ik - x_jk)^2
  // with c_ij = k_ij sum_c partial_ic y_jc. Expanding the square turns the triple sum into row
  // sums, column sums and one product C X: O(n^2 d), no n x n x d array. C overwrites k.
  std::vector<double> weight(rnp), row_sum(static_cast<std::size_t>(rn));
  out.column_sum.assign(rnp, 0.0);
  for (r = 0; r < rn; ++r) {
    std::fill(weight.begin(), weight.end(), 0.0);
    for (Index j = 0; j < classes; ++j) {
      const double p = partial[r * classes + j];
      const double* y = counts_t_.data() + j * np;
      for (Index c = 0; c < np; ++c) weight[c] += p * y[c];
    }
    double* row = k.data() + r * np;
    for (Index c = 0; c < np; ++c) row[c] *= weight[c];
    row_sum[r] = lane_sum(row, np);
    for (Index c = 0; c < np; ++c) out.column_sum[c] += row[c];
  }
  const Index gp = columns->stride, g = columns->count;
  std::vector<double> cx(static_cast<std::size_t>(rn * gp));
  for (r = 0; r + kRowBlock <= rn; r += kRowBlock)
    rows_times_features<kRowBlock>(k.data() + r * np, np, columns->x, n, gp, cx.data() + r * gp);
  for (; r < rn; ++r)
    rows_times_features<1>(k.data() + r * np, np, columns->x, n, gp, cx.data() + r * gp);
  std::vector<double> squares(static_cast<std::size_t>(gp), 0.0),
      cross(static_cast<std::size_t>(gp), 0.0);
  for (r = 0; r < rn; ++r) {
    const double* xt = columns->x + rows[r] * gp;
    const double* cxr = cx.data() + r * gp;
    for (Index f = 0; f < gp; ++f) {
      squares[f] += xt[f] * xt[f] * row_sum[r];
      cross[f] += xt[f] * cxr[f];
    }
  }
  out.gradient.resize(g);
  for (Index f = 0; f < g; ++f) out.gradient(f) = squares[f] - 2.0 * cross[f];
}

double LooProblem::evaluate(const VectorXd& v, VectorXd* gradient,
                            const std::vector<Index>* gradient_features, const PriorTerms* terms,
                            PriorGradient* prior_gradient) const {
  const Index n = size();
  const Index d = dims();
  const Index held = held_out_size();
  // The padded rows seen as the n x d trials: the padding columns are never read.
  const Eigen::Map<const RowMatrix, 0, Eigen::OuterStride<>> xs(xs_padded_.data(), n, d,
                                                                 Eigen::OuterStride<>(d_padded_));
  const ScaledTrials st(xs, v);
  const TrialLanes lanes(st);
  const Index rows = row_tile(n);
  const Index tiles = (held + rows - 1) / rows;
  const bool with_gradient = gradient != nullptr;
  const bool with_prior = prior_gradient != nullptr;
  const PriorTerms engine_terms{prior_, weight_, row_mean_, strength_};
  const PriorTerms& use = terms != nullptr ? *terms : engine_terms;
  if (use.prior.size() != classes() || !(use.weight > 0.0) || !std::isfinite(use.weight) ||
      !(use.prior.array() > 0.0).all() || !use.prior.allFinite())
    throw std::invalid_argument("the leave-one-out loss needs " + std::to_string(classes()) +
                                " prior values > 0 and a count weight > 0, all finite");
  if (use.row_mean &&
      (use.row_mean->rows() != n || use.row_mean->cols() != classes() || !(use.strength > 0.0) ||
       !std::isfinite(use.strength) || !(use.row_mean->array() > 0.0).all()))
    throw std::invalid_argument(
        "the leave-one-out loss needs a prior mean > 0 for every trial "
        "and every class, and a strength > 0");
  const Index pg = with_prior ? classes() + 2 : 0;  // the prior's gradient entries

  // The gradient's features: all (the padded trials as they are) or a packed copy of some.
  std::vector<double> packed;
  GradientColumns columns{xs_padded_.data(), d_padded_, d};
  if (with_gradient && gradient_features != nullptr) {
    const Index g = static_cast<Index>(gradient_features->size());
    columns.stride = padded(g);
    columns.count = g;
    packed.assign(static_cast<std::size_t>(n * columns.stride), 0.0);
    for (Index i = 0; i < n; ++i)
      for (Index f = 0; f < g; ++f)
        packed[static_cast<std::size_t>(i * columns.stride + f)] =
            xs_padded_[static_cast<std::size_t>(i * d_padded_ + (*gradient_features)[f])];
    columns.x = packed.data();
  }

  double value = 0.0;
  VectorXd g = VectorXd::Zero(columns.count);
  std::vector<double> column_sum(static_cast<std::size_t>(n_padded_), 0.0);
  std::vector<double> prior_sum(static_cast<std::size_t>(pg), 0.0);
  // Each tile's sums are added in tile order, also across processes (parallel.hpp): a rank
  // works on a contiguous share of the tiles, keeps its results, and adds them, in order, to
  // the sums of the ranks before it, which it receives from the previous rank; the last rank
  // has the single-process sums, to the bit, and sends the result to all.
  ProcessGroup* group = process_group();
  const int ranks = group != nullptr ? group->size() : 1, me = ranks > 1 ? group->rank() : 0;
  const Share mine = share_of(tiles, me, ranks);
  const auto add = [&](const TileResult& r) {
    value += r.value;
    for (Index j = 0; j < pg; ++j) prior_sum[j] += r.prior_gradient[j];
    if (with_gradient) {
      g += r.gradient;
      for (std::size_t c = 0; c < column_sum.size(); ++c) column_sum[c] += r.column_sum[c];
    }
  };
  std::vector<TileResult> kept;  // with other ranks: this rank's results, until the chain
  std::vector<TileResult> results(static_cast<std::size_t>(std::min(mine.end - mine.begin, kWave)));
  ParallelStop stop;  // interrupt.hpp: polled between row tiles
  for (Index w0 = mine.begin; w0 < mine.end; w0 += kWave) {
    const Index wn = std::min(kWave, mine.end - w0);
    // One tile (up to 128 trials) runs on the calling thread: waking a team for it cost 11 ms
    // on a loaded machine against 0.013 ms of work (20 trials).
#pragma omp parallel for schedule(static) if (wn > 1)
    for (Index t = 0; t < wn; ++t) {
      if (stop.skip()) continue;
      const Index r0 = (w0 + t) * rows;
      evaluate_tile(r0, std::min(rows, held - r0), lanes, with_gradient ? &columns : nullptr, use,
                    with_prior, results[static_cast<std::size_t>(t)]);
    }
    stop.throw_if_stopped();
    for (Index t = 0; t < wn; ++t) {
      if (ranks == 1)
        add(results[static_cast<std::size_t>(t)]);
      else
        kept.push_back(std::move(results[static_cast<std::size_t>(t)]));
    }
  }
  // The chain: (value, prior gradient, gradient, column sums) from rank me - 1, this rank's
  // tiles, to me + 1.
  const std::size_t chained =
      1 + static_cast<std::size_t>(pg) +
      (with_gradient ? static_cast<std::size_t>(columns.count) + column_sum.size() : 0);
  std::vector<double> buffer;
  const auto pack = [&] {
    buffer.assign(1, value);
    buffer.insert(buffer.end(), prior_sum.begin(), prior_sum.end());
    if (!with_gradient) return;
    buffer.insert(buffer.end(), g.data(), g.data() + g.size());
    buffer.insert(buffer.end(), column_sum.begin(), column_sum.end());
  };
  if (ranks > 1) {
    if (me > 0) {
      buffer.resize(chained);
      group->receive(me - 1, buffer.data(), chained);
      value = buffer[0];
      std::copy(buffer.begin() + 1, buffer.begin() + 1 + pg, prior_sum.begin());
      if (with_gradient) {
        const auto at = buffer.begin() + 1 + pg;
        std::copy(at, at + g.size(), g.data());
        std::copy(at + g.size(), buffer.end(), column_sum.begin());
      }
    }
    for (const TileResult& r : kept) add(r);
    if (me < ranks - 1) {
      pack();
      group->send(me + 1, buffer.data(), chained);
    }
  }
  // The column sums are whole on the last rank only (the only one, alone).
  if (with_gradient && me == ranks - 1) {
    for (Index c = 0; c < n; ++c) {
      const double* xc = columns.x + c * columns.stride;
      for (Index f = 0; f < columns.count; ++f) g(f) += xc[f] * xc[f] * column_sum[c];
    }
  }
  if (ranks > 1) {  // the last rank's value and gradients, to every rank
    buffer.assign(1, value);
    buffer.insert(buffer.end(), prior_sum.begin(), prior_sum.end());
    if (with_gradient) buffer.insert(buffer.end(), g.data(), g.data() + g.size());
    group->broadcast(ranks - 1, buffer.data(), buffer.size());
    value = buffer[0];
    std::copy(buffer.begin() + 1, buffer.begin() + 1 + pg, prior_sum.begin());
    if (with_gradient) std::copy(buffer.begin() + 1 + pg, buffer.end(), g.data());
  }
  if (with_prior) {
    prior_gradient->prior.resize(classes());
    for (Index j = 0; j < classes(); ++j)
      prior_gradient->prior(j) = prior_sum[j] / static_cast<double>(held);
    prior_gradient->weight = prior_sum[classes()] / static_cast<double>(held);
    prior_gradient->strength = prior_sum[classes() + 1] / static_cast<double>(held);
  }
  if (with_gradient) {
    g *= -0.5 / static_cast<double>(held);
    if (gradient_features == nullptr) {
      *gradient = g;
    } else {
      *gradient = VectorXd::Zero(d);
      for (Index f = 0; f < columns.count; ++f) (*gradient)((*gradient_features)[f]) = g(f);
    }
    for (Index k = 0; k < d; ++k)
      if (spread_(k) == 0.0) (*gradient)(k) = 0.0;
  }
  return value / static_cast<double>(held);
}

}  // namespace internal

namespace {

LossValue evaluate_in_feature_units(const SmoothedDirichlet& engine, const VectorXd& precision,
                                    Loss loss, bool binary, bool with_gradient,
                                    const std::vector<Index>& held_out,
                                    const internal::PriorTerms* terms = nullptr) {
  validate_precision(precision, engine.dims());
  const internal::LooProblem problem(engine, loss, binary, held_out);
  LossValue result;
  VectorXd g;
  internal::PriorGradient pg;
  result.value =
      problem.evaluate(problem.to_standard(precision), with_gradient ? &g : nullptr, nullptr, terms,
                       with_gradient && terms != nullptr ? &pg : nullptr);
  // d loss / dw_k = d loss / dv_k * sd_k^2, since v_k = w_k sd_k^2.
  if (with_gradient) result.gradient = g.array() * problem.spread().array().square();
  if (with_gradient && terms != nullptr) {
    result.prior_gradient = pg.prior;
    result.weight_gradient = pg.weight;
  }
  return result;
}

}  // namespace

LossValue loo_loss(const SmoothedBeta& model, const VectorXd& precision, Loss loss,
                   bool with_gradient, const std::vector<Index>& held_out) {
  return evaluate_in_feature_units(model.engine(), precision, loss, true, with_gradient, held_out);
}

LossValue loo_loss(const SmoothedDirichlet& model, const VectorXd& precision, Loss loss,
                   bool with_gradient, const std::vector<Index>& held_out) {
  return evaluate_in_feature_units(model, precision, loss, false, with_gradient, held_out);
}

LossValue loo_loss(const SmoothedBeta& model, const VectorXd& precision, const VectorXd& prior,
                   double count_weight, Loss loss, bool with_gradient,
                   const std::vector<Index>& held_out) {
  const internal::PriorTerms terms{prior, count_weight, nullptr, 0.0};
  return evaluate_in_feature_units(model.engine(), precision, loss, true, with_gradient, held_out,
                                   &terms);
}

LossValue loo_loss(const SmoothedDirichlet& model, const VectorXd& precision, const VectorXd& prior,
                   double count_weight, Loss loss, bool with_gradient,
                   const std::vector<Index>& held_out) {
  const internal::PriorTerms terms{prior, count_weight, nullptr, 0.0};
  return evaluate_in_feature_units(model, precision, loss, false, with_gradient, held_out, &terms);
}

}  // namespace smoothbeta
