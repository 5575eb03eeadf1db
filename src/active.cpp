#include "smoothbeta/active.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "fast_exp.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta {

namespace {

using internal::Vec;
using internal::kVecWidth;

// Pool points per block. The projected pool is stored block after block, each block feature by
// feature (z of points [256 b, 256 b + 256) for feature j is contiguous): the update then reads
// memory in one stream, and a block of 12 active features (24 KB) stays in L1 while every new
// trial passes over it.
constexpr Index kBlock = 256;

Index block_count(Index m) { return (m + kBlock - 1) / kBlock; }

template <class Real>
SMOOTHBETA_INLINE Real load_lanes(const double* p);
template <>
SMOOTHBETA_INLINE double load_lanes<double>(const double* p) {
  return *p;
}
template <>
SMOOTHBETA_INLINE Vec load_lanes<Vec>(const double* p) {
  return internal::load_vec(p);
}
SMOOTHBETA_INLINE void store_lanes(double* p, double v) { *p = v; }
SMOOTHBETA_INLINE void store_lanes(double* p, Vec v) { internal::store_vec(p, v); }

// Eq. 7 for one trial at pool points [p, p + lanes): alpha += K s, beta += K f, with
// K = exp(-|z_p - zx|^2 / 2). The scalar and the vector form do the same arithmetic lane by
// lane, so a point's value does not depend on where the vector loop ends.
template <class Real>
SMOOTHBETA_INLINE void add_trial_lanes(const double* zt, Index stride, Index active, Index p,
                                       const double* zx, double s, double f, double* alpha,
                                       double* beta) {
  Real d2{};
  for (Index j = 0; j < active; ++j) {
    const Real diff = load_lanes<Real>(zt + j * stride + p) - zx[j];
    d2 += diff * diff;
  }
  const Real k = internal::exp_nonpositive(d2 * -0.5);
  store_lanes(alpha + p, load_lanes<Real>(alpha + p) + k * s);
  store_lanes(beta + p, load_lanes<Real>(beta + p) + k * f);
}

std::string row_text(Index row) { return "pool row " + std::to_string(row); }

}  // namespace

PoolCache::PoolCache(const SmoothedBeta& model, const RowMatrix& pool)
    : pool_(&pool), m_(pool.rows()) {
  if (pool.cols() != model.dims())
    throw std::invalid_argument("PoolCache: the pool has " + std::to_string(pool.cols()) +
                                " features, the model " + std::to_string(model.dims()));
  rebuild(model);
}

RowMatrix PoolCache::project(const Eigen::Ref<const RowMatrix>& rows) const {
  const Index a = static_cast<Index>(active_.size());
  RowMatrix z(rows.rows(), a);
  for (Index r = 0; r < rows.rows(); ++r)
    for (Index j = 0; j < a; ++j) z(r, j) = scale_(j) * rows(r, active_[j]);
  return z;
}

void PoolCache::rebuild(const SmoothedBeta& model) {
  const RowMatrix& pool = *pool_;
  if (precision_.size() != model.precision().size() || precision_ != model.precision()) {
    // Project the pool onto the features the new precisions use: one parallel pass over the
    // pool's rows, block by block, into a new buffer, checking the values on the way. The cache
    // takes the buffer only if every value is finite, so a bad pool leaves it as it was. The
    // first bad row is found by a min-reduction, so the error names the same row whatever the
    // thread count.
    const std::vector<Index> active = active_features(model.precision());
    const Index a = static_cast<Index>(active.size());
    VectorXd scale(a);
    for (Index j = 0; j < a; ++j)
      scale(j) = std::sqrt(model.precision()(active[static_cast<std::size_t>(j)]));
    const Index blocks = block_count(m_);
    std::vector<double> zt(static_cast<std::size_t>(blocks * a * kBlock));
    Index bad = m_;
#pragma omp parallel for schedule(static) reduction(min : bad)
    for (Index b = 0; b < blocks; ++b) {
      double* block = zt.data() + static_cast<std::size_t>(b * a * kBlock);
      const Index rows = std::min(kBlock, m_ - b * kBlock);
      for (Index i = 0; i < rows; ++i)  // row by row: each pool row is read from memory once
        for (Index j = 0; j < a; ++j) {
          const double x = pool(b * kBlock + i, active[static_cast<std::size_t>(j)]);
          if (!std::isfinite(x)) bad = std::min(bad, b * kBlock + i);
          block[j * kBlock + i] = scale(j) * x;
        }
      // The last block's tail stays 0 (the vector is zero-initialised).
    }
    if (bad < m_) {
      const Index k = *std::find_if(active.begin(), active.end(),
                                    [&](Index f) { return !std::isfinite(pool(bad, f)); });
      throw std::invalid_argument(row_text(bad) + ": feature " + std::to_string(k) +
                                  " is NaN or infinite, and the model uses it");
    }
    active_ = active;
    precision_ = model.precision();
    scale_ = scale;
    zt_ = std::move(zt);
  }
  // All trials at once through the tiled posterior sums (kernel.cpp), which beat n passes of
  // the incremental update.
  const BetaPosterior post = model.posterior(pool);
  alpha_ = post.alpha;
  beta_ = post.beta;
  alpha0_ = model.alpha0();
  beta0_ = model.beta0();
  weight_ = model.count_weight();
  adaptive_.reset();
  if (const AdaptivePrior* a = model.adaptive_prior()) adaptive_ = *a;
  seen_ = model.size();
  if (seen_ > 0) {
    last_trial_ = model.trials().row(seen_ - 1).transpose();
    last_s_ = model.engine().counts()(seen_ - 1, 0);
    last_f_ = model.engine().counts()(seen_ - 1, 1);
  }
}

void PoolCache::sync(const SmoothedBeta& model) {
  if (model.dims() != dims())
    throw std::invalid_argument("PoolCache::sync: the model has " +
                                std::to_string(model.dims()) + " features, the pool " +
                                std::to_string(dims()));
  const AdaptivePrior* adaptive = model.adaptive_prior();
  bool same = model.precision() == precision_ && model.alpha0() == alpha0_ &&
              model.beta0() == beta0_ && model.count_weight() == weight_ &&
              (adaptive == nullptr ? !adaptive_ : adaptive_ && *adaptive_ == *adaptive) &&
              model.size() >= seen_;
  if (same && seen_ > 0) {
    const Index last = seen_ - 1;
    same = model.trials().row(last).transpose() == last_trial_ &&
           model.engine().counts()(last, 0) == last_s_ &&
           model.engine().counts()(last, 1) == last_f_;
  }
  if (!same) {
    rebuild(model);
    return;
  }
  const Index n = model.size();
  if (n == seen_) return;
  const Index t = n - seen_;
  const auto counts = model.engine().counts();
  // Each new trial's counts, weighted as the model weighs them (SmoothedDirichlet::count_weight).
  add_projected(project(model.trials().middleRows(seen_, t)),
                weight_ * counts.col(0).segment(seen_, t),
                weight_ * counts.col(1).segment(seen_, t), alpha_.data(), beta_.data());
  seen_ = n;
  last_trial_ = model.trials().row(n - 1).transpose();
  last_s_ = counts(n - 1, 0);
  last_f_ = counts(n - 1, 1);
}

void PoolCache::add_projected(const RowMatrix& zx, const VectorXd& s, const VectorXd& f,
                              double* alpha, double* beta) const {
  const Index a = static_cast<Index>(active_.size());
  const Index trials = zx.rows();
  const Index blocks = block_count(m_);
  // Every point is updated by one thread, trial after trial in order: the result does not
  // depend on the number of threads.
#pragma omp parallel for schedule(static) if (m_ * trials * (a + 8) > 200000)
  for (Index b = 0; b < blocks; ++b) {
    const Index begin = b * kBlock;
    const Index size = std::min(m_ - begin, kBlock);
    const double* zt = zt_.data() + b * a * kBlock;
    double* ab = alpha + begin;
    double* bb = beta + begin;
    for (Index t = 0; t < trials; ++t) {
      const double* z = zx.row(t).data();
      Index p = 0;
      for (; p + kVecWidth <= size; p += kVecWidth)
        add_trial_lanes<Vec>(zt, kBlock, a, p, z, s(t), f(t), ab, bb);
      for (; p < size; ++p) add_trial_lanes<double>(zt, kBlock, a, p, z, s(t), f(t), ab, bb);
    }
  }
}

void PoolCache::accumulate(const Eigen::Ref<const VectorXd>& x, double s, double f,
                           Eigen::Ref<VectorXd> alpha, Eigen::Ref<VectorXd> beta) const {
  if (x.size() != dims())
    throw std::invalid_argument("PoolCache::accumulate: x has " + std::to_string(x.size()) +
                                " features, the pool " + std::to_string(dims()));
  if (alpha.size() != m_ || beta.size() != m_)
    throw std::invalid_argument("PoolCache::accumulate: alpha and beta need " +
                                std::to_string(m_) + " values (one per pool point)");
  if (!(std::isfinite(s) && s >= 0.0 && std::isfinite(f) && f >= 0.0))
    throw std::invalid_argument("PoolCache::accumulate: the counts must be finite and >= 0");
  for (const Index k : active_)
    if (!std::isfinite(x(k)))
      throw std::invalid_argument("PoolCache::accumulate: x[" + std::to_string(k) +
                                  "] is NaN or infinite, and the model uses it");
  const RowMatrix zx = project(x.transpose());
  add_projected(zx, VectorXd::Constant(1, weight_ * s), VectorXd::Constant(1, weight_ * f),
                alpha.data(), beta.data());
}

void PoolCache::accumulate_at(Index index, double s, double f, Eigen::Ref<VectorXd> alpha,
                              Eigen::Ref<VectorXd> beta) const {
  if (index < 0 || index >= m_)
    throw std::invalid_argument("PoolCache::accumulate_at: index " + std::to_string(index) +
                                " is outside the pool of " + std::to_string(m_) + " points");
  accumulate(pool_->row(index).transpose(), s, f, alpha, beta);
}

// ---------------------------------------------------------------------------------------------
// Selection

void SelectOptions::validate() const {
  if (count < 1)
    throw std::invalid_argument("SelectOptions::count must be >= 1, got " +
                                std::to_string(count));
  if (batch != BatchMode::kGreedy && batch != BatchMode::kTop)
    throw std::invalid_argument("SelectOptions::batch is not a BatchMode");
}

namespace {

// Tie-breaking keys: point i's key is a hash of (seed, i), independent of the criterion's own
// draws, so that among equal scores the point of smallest key wins and each is equally likely.
constexpr std::uint64_t kTieSalt = 0x7469652d62726b21ull;  // "tie-brk!"

std::uint64_t tie_key(std::uint64_t seed, Index i) {
  return stream_seed(seed ^ kTieSalt, static_cast<std::uint64_t>(i));
}

void check_scores(const Eigen::Ref<const VectorXd>& scores) {
  for (Index i = 0; i < scores.size(); ++i)
    if (std::isnan(scores(i)))
      throw std::invalid_argument("score of point " + std::to_string(i) + " is NaN");
}

// Whether point i ranks before point j: larger score, then smaller key.
struct Ranking {
  const VectorXd& scores;
  std::uint64_t seed;
  bool operator()(Index i, Index j) const {
    if (scores(i) != scores(j)) return scores(i) > scores(j);
    return tie_key(seed, i) < tie_key(seed, j);
  }
};

// The best point not yet chosen.
Index best_unchosen(const VectorXd& scores, const std::vector<char>& chosen,
                    std::uint64_t seed) {
  const Ranking before{scores, seed};
  Index best = -1;
  for (Index i = 0; i < scores.size(); ++i)
    if (!chosen[static_cast<std::size_t>(i)] && (best < 0 || before(i, best))) best = i;
  return best;
}

}  // namespace

Index seeded_argmax(const Eigen::Ref<const VectorXd>& scores, std::uint64_t seed) {
  if (scores.size() == 0) throw std::invalid_argument("seeded_argmax: no scores");
  check_scores(scores);
  const VectorXd copy = scores;
  return best_unchosen(copy, std::vector<char>(static_cast<std::size_t>(copy.size()), 0), seed);
}

Selection select(const PoolCache& cache, const Criterion& criterion,
                 const SelectOptions& options) {
  options.validate();
  const Index m = cache.size();
  // Excluded rows start as chosen, so neither mode below can pick them.
  std::vector<char> chosen(static_cast<std::size_t>(m), 0);
  Index left = m;
  for (const Index e : options.exclude) {
    if (e < 0 || e >= m)
      throw std::invalid_argument("SelectOptions::exclude: " + row_text(e) +
                                  " is outside the pool of " + std::to_string(m) + " points");
    left -= chosen[static_cast<std::size_t>(e)] == 0;
    chosen[static_cast<std::size_t>(e)] = 1;
  }
  if (options.count > left)
    throw std::invalid_argument("cannot choose " + std::to_string(options.count) +
                                " points from a pool of " + std::to_string(m) +
                                (left < m ? " with " + std::to_string(m - left) + " excluded"
                                          : std::string()));
  // The criterion's draws for the k-th choice of a batch come from stream k of the seed.
  const auto draw_seed = [&](Index k) {
    return stream_seed(options.seed, static_cast<std::uint64_t>(k));
  };
  Selection result;
  VectorXd alpha = cache.alpha(), beta = cache.beta();
  VectorXd scores = criterion.score(alpha, beta, draw_seed(0));
  check_scores(scores);
  result.pool_scores = scores;

  if (options.batch == BatchMode::kTop) {
    std::vector<Index> order;
    order.reserve(static_cast<std::size_t>(left));
    for (Index i = 0; i < m; ++i)
      if (!chosen[static_cast<std::size_t>(i)]) order.push_back(i);
    const auto k = static_cast<std::ptrdiff_t>(options.count);
    std::partial_sort(order.begin(), order.begin() + k, order.end(), Ranking{scores, options.seed});
    for (std::ptrdiff_t i = 0; i < k; ++i) {
      result.indices.push_back(order[static_cast<std::size_t>(i)]);
      result.scores.push_back(scores(order[static_cast<std::size_t>(i)]));
    }
    return result;
  }

  for (Index k = 0; k < options.count; ++k) {
    if (k > 0) {
      // Fantasy: the last choice's expected outcome (its posterior mean as a fractional
      // success, the rest as a failure) is added as if it had been tried, then all re-scored.
      const Index last = result.indices.back();
      const double p = alpha(last) / (alpha(last) + beta(last));
      cache.accumulate_at(last, p, 1.0 - p, alpha, beta);
      criterion.score(alpha, beta, draw_seed(k), scores);
      check_scores(scores);
    }
    const Index best = best_unchosen(scores, chosen, options.seed);
    chosen[static_cast<std::size_t>(best)] = 1;
    result.indices.push_back(best);
    result.scores.push_back(scores(best));
  }
  return result;
}

Selection select(const SmoothedBeta& model, const RowMatrix& pool, const Criterion& criterion,
                 const SelectOptions& options) {
  options.validate();
  const PoolCache cache(model, pool);
  return select(cache, criterion, options);
}

}  // namespace smoothbeta
