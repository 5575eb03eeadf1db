// Pool-based active learning (paper Sec. 4, Eq. 11): among unlabelled candidates X0, try next
// the one of largest criterion value I (acquisition.hpp),
//
//   x_n = argmax over x in X0 of I(x).                                       (Eq. 11)
//
// PoolCache keeps the posterior of a fixed pool (the pixels of an image, a candidate set) up to
// date as trials arrive: by Eq. 7 a new trial adds K(x, x_new) S_new to alpha and
// K(x, x_new) U_new to beta at every pool point x, so one trial costs O(m * active features)
// instead of a recomputation from all n trials.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "smoothbeta/acquisition.hpp"
#include "smoothbeta/model.hpp"

namespace smoothbeta {

class PoolCache {
 public:
  // Projects the pool (m x d, the model's features, finite in every feature the model uses) and
  // computes its posterior from all the model's trials. The cache keeps a pointer to `pool`,
  // which must outlive it unchanged (it is read again whenever sync rebuilds); a temporary is
  // refused at compile time.
  PoolCache(const SmoothedBeta& model, const RowMatrix& pool);
  PoolCache(const SmoothedBeta& model, RowMatrix&& pool) = delete;

  // Brings the cache up to date with `model`: the trials added to it since the last sync are
  // added at O(m * active) each. If the precisions or the prior changed, or `model` is not an
  // extension of the trials seen so far (fewer trials, or another trial where the last one seen
  // was: a different model), the posterior is recomputed from all trials instead.
  void sync(const SmoothedBeta& model);

  Index size() const noexcept { return m_; }
  Index dims() const noexcept { return pool_->cols(); }
  // The number of the model's trials the cache holds.
  Index trials_seen() const noexcept { return seen_; }
  const VectorXd& precision() const noexcept { return precision_; }
  const RowMatrix& pool() const noexcept { return *pool_; }

  // The posterior Be(alpha_i, beta_i) of every pool point.
  const VectorXd& alpha() const noexcept { return alpha_; }
  const VectorXd& beta() const noexcept { return beta_; }
  BetaPosterior posterior() const { return {alpha_, beta_}; }

  // Adds K(x_i, x) s to alpha(i) and K(x_i, x) f to beta(i) for every pool point i (arrays of
  // size m), at the cache's precisions and times the model's count weight: a trial the cache
  // does not hold, as the fantasised outcomes of a greedy batch. The cache itself is unchanged.
  // x: d finite values; s, f >= 0.
  void accumulate(const Eigen::Ref<const VectorXd>& x, double s, double f,
                  Eigen::Ref<VectorXd> alpha, Eigen::Ref<VectorXd> beta) const;
  // The same for a trial at pool point `index`.
  void accumulate_at(Index index, double s, double f, Eigen::Ref<VectorXd> alpha,
                     Eigen::Ref<VectorXd> beta) const;

 private:
  void rebuild(const SmoothedBeta& model);
  // Adds the trials whose projected coordinates are the rows of zx (t x active) with counts
  // s, f to the arrays (length m).
  void add_projected(const RowMatrix& zx, const VectorXd& s, const VectorXd& f, double* alpha,
                     double* beta) const;
  RowMatrix project(const Eigen::Ref<const RowMatrix>& rows) const;

  const RowMatrix* pool_;
  Index m_ = 0;
  VectorXd precision_;
  double alpha0_ = 0.0, beta0_ = 0.0, weight_ = 1.0;  // the model's prior and count weight
  std::optional<AdaptivePrior> adaptive_;             // and its adaptive prior, if any
  std::vector<Index> active_;
  VectorXd scale_;        // sqrt(w_k) of the active features
  std::vector<double> zt_;  // z_jp = sqrt(w_k) x_pk in blocks of points (active.cpp)
  VectorXd alpha_, beta_;
  Index seen_ = 0;
  VectorXd last_trial_;  // the last trial seen and its counts, to notice another model
  double last_s_ = 0.0, last_f_ = 0.0;
};

enum class BatchMode {
  kGreedy,  // choose, add the chosen point's expected outcome as a fantasy trial, re-score
  kTop,     // the count best points of one scoring
};

struct SelectOptions {
  Index count = 1;  // points to choose, 1 <= count <= pool size; never the same point twice
  BatchMode batch = BatchMode::kGreedy;
  // Pool rows never chosen (for example candidates reserved by an ask not yet told); each in
  // [0, pool size), repeats allowed. count must not exceed the rows left.
  std::vector<Index> exclude;
  // Breaks ties (a random draw, not the position in the pool, picks among equal scores) and
  // seeds random criteria.
  std::uint64_t seed = 0;

  void validate() const;  // std::invalid_argument naming the bad option
};

struct Selection {
  std::vector<Index> indices;  // the chosen pool rows, in the order chosen
  std::vector<double> scores;  // the score of each when it was chosen
  VectorXd pool_scores;        // every candidate's score before the first choice
};

// Eq. 11 over the cached pool (batches as options.batch says).
Selection select(const PoolCache& cache, const Criterion& criterion,
                 const SelectOptions& options = {});
// The same for a pool used once: builds the cache, then selects.
Selection select(const SmoothedBeta& model, const RowMatrix& pool, const Criterion& criterion,
                 const SelectOptions& options = {});

// The index of the largest score; among equal largest scores, one chosen by a draw from `seed`
// (every tied index equally likely). NaN scores are an error (std::invalid_argument).
Index seeded_argmax(const Eigen::Ref<const VectorXd>& scores, std::uint64_t seed);

}  // namespace smoothbeta
