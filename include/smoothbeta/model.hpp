// The smoothed beta model (paper Sec. 3.2, Eq. 6-8) and its multi-class form (Eq. 9).
//
// Every trial i has features x_i and class counts y_i (successes and failures in the binary
// case; real and non-negative, so fractional or already-smoothed counts are allowed). The
// posterior at a query x* is the prior plus the kernel-weighted counts of all trials:
//
//   alpha_j(x*) = alpha0_j + sum_i K(x*, x_i) y_ij          (Eq. 7, Eq. 9)
//
// Nothing is fitted besides the precisions of K (see bandwidth.hpp) and, where asked, the prior
// and a weight of the counts, so adding a trial is appending a row: a model built by
// add() equals one built from all trials at once.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "smoothbeta/beta.hpp"
#include "smoothbeta/kernel.hpp"
#include "smoothbeta/prior_mean.hpp"

namespace smoothbeta {

// The largest count (and prior parameter) a model takes: 2^53, past which adding one trial no
// longer changes a double. Larger values are refused: they are not counts of trials, and
// log-gamma terms of the losses overflow near 1e305.
inline constexpr double kMaxCount = 9007199254740992.0;

// The adaptive prior: at x the prior is strength * m(x), m the regression
// of prior_mean.hpp, instead of the same M parameters everywhere: Be(r m(x), r (1 - m(x))) for
// a beta model.
struct AdaptivePrior {
  double strength = 1.0;  // r, in (0, 2^53]
  PriorMean mean;
  bool operator==(const AdaptivePrior& o) const { return strength == o.strength && mean == o.mean; }
};

// The Dirichlet posterior of M outcome classes over d features (Eq. 9). The binary SmoothedBeta
// below is this model with M = 2; both share every computation.
class SmoothedDirichlet {
 public:
  // An empty model: it predicts the prior everywhere until trials are added.
  // precision: d values >= 0 (d >= 1); prior: M >= 2 values in (0, kMaxCount].
  SmoothedDirichlet(VectorXd precision, VectorXd prior);
  // trials: n x d finite features; counts: n x M in [0, kMaxCount], every row summing to > 0.
  SmoothedDirichlet(RowMatrix trials, RowMatrix counts, VectorXd precision, VectorXd prior);

  // Appends trials (rows of x with their counts) without refitting anything. Validates all
  // rows before changing the model, so a bad row leaves the model as it was.
  void add(const Eigen::Ref<const RowMatrix>& x, const Eigen::Ref<const RowMatrix>& counts);

  // The m x M Dirichlet parameters at each query row (queries: m x d, finite).
  RowMatrix posterior(const Eigen::Ref<const RowMatrix>& queries,
                      const KernelSumOptions& options = {}) const;

  Index dims() const noexcept { return precision_.size(); }
  Index classes() const noexcept { return prior_.size(); }
  Index size() const noexcept { return size_; }
  Eigen::Ref<const RowMatrix> trials() const { return trials_.topRows(size_); }
  Eigen::Ref<const RowMatrix> counts() const { return counts_.topRows(size_); }
  const VectorXd& precision() const noexcept { return precision_; }
  const VectorXd& prior() const noexcept { return prior_; }
  // The weight of every trial's counts in Eq. 7: alpha_j(x*) = alpha0_j +
  // count_weight * sum_i K(x*, x_i) y_ij. 1 (the paper's model) unless learned
  // (BandwidthOptions::prior): below 1 a trial counts for less than one observation.
  double count_weight() const noexcept { return count_weight_; }
  void set_precision(VectorXd precision);
  // M values as the constructor takes them, and a count weight in (0, 2^53]
  // (std::invalid_argument otherwise; the model is then unchanged). Ends an adaptive prior.
  void set_prior(VectorXd prior, double count_weight = 1.0);
  // The adaptive prior, if the model has one (nullptr: the constant prior() everywhere). With
  // one, posteriors and the leave-one-out losses use strength * m(x) in place of prior().
  const AdaptivePrior* adaptive_prior() const noexcept { return adaptive_.get(); }
  // std::invalid_argument (the model unchanged) unless the strength is in (0, 2^53] and the
  // mean fits the model's features and classes (PriorMean::validate).
  void set_adaptive_prior(AdaptivePrior prior);
  // The prior at each query row (m x M): prior() in every row, or the adaptive prior's.
  RowMatrix prior_at(const Eigen::Ref<const RowMatrix>& queries) const;

  // Names of the d features; "x0", "x1", ... unless set. Saved with the model, and used to find
  // the feature columns of a query file. set_feature_names: std::invalid_argument unless there
  // are d names, each non-empty and none twice.
  const std::vector<std::string>& feature_names() const noexcept { return feature_names_; }
  void set_feature_names(std::vector<std::string> names);

 private:
  void reserve_rows(Index rows);

  VectorXd precision_;
  VectorXd prior_;
  double count_weight_ = 1.0;
  std::shared_ptr<const AdaptivePrior> adaptive_;  // shared by copies: it never changes
  // Storage grows geometrically, so n single-row add() calls cost O(n d) amortised in total;
  // rows [0, size_) are the trials.
  RowMatrix trials_;
  RowMatrix counts_;
  Index size_ = 0;
  std::vector<std::string> feature_names_;
};

// Posterior Beta parameters at m query points.
struct BetaPosterior {
  VectorXd alpha;
  VectorXd beta;

  Index size() const noexcept { return alpha.size(); }
  BetaDist at(Index i) const { return BetaDist(alpha(i), beta(i)); }
  VectorXd mean() const;
  VectorXd variance() const;
};

// The binary model of Eq. 6-8: successes S and failures U per trial, prior Be(alpha0, beta0).
class SmoothedBeta {
 public:
  SmoothedBeta(VectorXd precision, double alpha0 = 1.0, double beta0 = 1.0);
  SmoothedBeta(RowMatrix trials, const VectorXd& successes, const VectorXd& failures,
               VectorXd precision, double alpha0 = 1.0, double beta0 = 1.0);
  // Views a two-class Dirichlet model (class 0 = success) as a beta model.
  explicit SmoothedBeta(SmoothedDirichlet engine);

  void add(const Eigen::Ref<const VectorXd>& x, double successes, double failures);
  void add(const Eigen::Ref<const RowMatrix>& x, const VectorXd& successes,
           const VectorXd& failures);

  BetaPosterior posterior(const Eigen::Ref<const RowMatrix>& queries,
                          const KernelSumOptions& options = {}) const;
  BetaDist posterior_at(const Eigen::Ref<const VectorXd>& x) const;

  Index dims() const noexcept { return engine_.dims(); }
  Index size() const noexcept { return engine_.size(); }
  double alpha0() const noexcept { return engine_.prior()(0); }
  double beta0() const noexcept { return engine_.prior()(1); }
  double count_weight() const noexcept { return engine_.count_weight(); }
  void set_prior(double alpha0, double beta0, double count_weight = 1.0);
  const AdaptivePrior* adaptive_prior() const noexcept { return engine_.adaptive_prior(); }
  void set_adaptive_prior(AdaptivePrior prior) { engine_.set_adaptive_prior(std::move(prior)); }
  Eigen::Ref<const RowMatrix> trials() const { return engine_.trials(); }
  // (An empty model's counts have no storage, and a column of it would offset a null pointer.)
  VectorXd successes() const { return size() == 0 ? VectorXd() : engine_.counts().col(0); }
  VectorXd failures() const { return size() == 0 ? VectorXd() : engine_.counts().col(1); }
  const VectorXd& precision() const noexcept { return engine_.precision(); }
  void set_precision(VectorXd precision) { engine_.set_precision(std::move(precision)); }
  const std::vector<std::string>& feature_names() const noexcept { return engine_.feature_names(); }
  void set_feature_names(std::vector<std::string> names) {
    engine_.set_feature_names(std::move(names));
  }

  // The two-class model this one is built on (counts columns: successes, failures).
  const SmoothedDirichlet& engine() const noexcept { return engine_; }

 private:
  SmoothedDirichlet engine_;
};

}  // namespace smoothbeta
