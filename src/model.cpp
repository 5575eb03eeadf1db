#include "smoothbeta/model.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "kernel_internal.hpp"
#include "smoothbeta/error.hpp"

namespace smoothbeta {
namespace {

// Eq. 7's kernel-weighted counts of every trial, times the count weight, into `columns`, with
// the constant prior as their offsets; with an adaptive prior none (the caller adds it per
// query). A weight of 1 sums the counts as they are, so the paper's model keeps its bits.
void kernel_counts(const SmoothedDirichlet& model, const Eigen::Ref<const RowMatrix>& queries,
                   const KernelSumOptions& options, internal::OutputColumns& columns) {
  if (model.adaptive_prior() == nullptr)
    columns.offset.assign(model.prior().data(), model.prior().data() + model.classes());
  if (model.count_weight() == 1.0) {
    internal::weighted_sums(queries, model.trials(), model.counts(), model.precision(), options,
                            columns);
    return;
  }
  const RowMatrix weighted = model.count_weight() * model.counts();
  internal::weighted_sums(queries, model.trials(), weighted, model.precision(), options, columns);
}

void validate_count_weight(double weight) {
  if (!(weight > 0.0) || !(weight <= kMaxCount))
    throw std::invalid_argument("count weight " + std::to_string(weight) +
                                ": must be > 0 and at most 2^53");
}

void validate_prior(const VectorXd& prior) {
  if (prior.size() < 2) throw std::invalid_argument("prior: needs at least 2 classes");
  for (Index j = 0; j < prior.size(); ++j) {
    if (!std::isfinite(prior(j)) || prior(j) <= 0.0 || prior(j) > kMaxCount) {
      std::ostringstream msg;
      msg << "prior[" << j << "] = " << prior(j) << ": must be > 0 and at most 2^53";
      throw std::invalid_argument(msg.str());
    }
  }
}

// Checks trial rows before anything is stored, so a bad row never half-updates a model.
void validate_trials(const Eigen::Ref<const RowMatrix>& x,
                     const Eigen::Ref<const RowMatrix>& counts, Index dims, Index classes) {
  if (x.cols() != dims) {
    std::ostringstream msg;
    msg << "trials have " << x.cols() << " features, the model " << dims;
    throw std::invalid_argument(msg.str());
  }
  if (counts.cols() != classes) {
    std::ostringstream msg;
    msg << "counts have " << counts.cols() << " columns, the model has " << classes << " classes";
    throw std::invalid_argument(msg.str());
  }
  if (counts.rows() != x.rows()) {
    std::ostringstream msg;
    msg << x.rows() << " trial rows but " << counts.rows() << " count rows";
    throw std::invalid_argument(msg.str());
  }
  for (Index i = 0; i < x.rows(); ++i) {
    for (Index k = 0; k < dims; ++k) {
      if (!std::isfinite(x(i, k))) {
        std::ostringstream msg;
        msg << "trial row " << i << ", feature " << k << ": value " << x(i, k) << " is not finite";
        throw std::invalid_argument(msg.str());
      }
    }
    double total = 0.0;
    for (Index j = 0; j < classes; ++j) {
      const double c = counts(i, j);
      if (!std::isfinite(c) || c < 0.0 || c > kMaxCount) {
        std::ostringstream msg;
        msg << "trial row " << i << ", count column " << j << ": " << c
            << " (counts must be >= 0 and at most 2^53)";
        throw std::invalid_argument(msg.str());
      }
      total += c;
    }
    if (!(total > 0.0)) {
      std::ostringstream msg;
      msg << "trial row " << i << ": counts sum to 0 (a trial needs an outcome)";
      throw std::invalid_argument(msg.str());
    }
  }
}

std::vector<std::string> default_names(Index dims) {
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(dims));
  for (Index k = 0; k < dims; ++k) names.push_back("x" + std::to_string(k));
  return names;
}

RowMatrix two_columns(const VectorXd& successes, const VectorXd& failures) {
  if (successes.size() != failures.size())
    throw std::invalid_argument("successes and failures must have the same length");
  RowMatrix counts(successes.size(), 2);
  // Eigen's second column of a matrix without rows is its (null) data pointer plus one: UB.
  if (counts.rows() == 0) return counts;
  counts.col(0) = successes;
  counts.col(1) = failures;
  return counts;
}

}  // namespace

SmoothedDirichlet::SmoothedDirichlet(VectorXd precision, VectorXd prior)
    : precision_(std::move(precision)), prior_(std::move(prior)) {
  if (precision_.size() < 1) throw std::invalid_argument("a model needs at least 1 feature");
  validate_precision(precision_, precision_.size());
  validate_prior(prior_);
  trials_.resize(0, dims());
  counts_.resize(0, classes());
  feature_names_ = default_names(dims());
}

SmoothedDirichlet::SmoothedDirichlet(RowMatrix trials, RowMatrix counts, VectorXd precision,
                                     VectorXd prior)
    : SmoothedDirichlet(std::move(precision), std::move(prior)) {
  validate_trials(trials, counts, dims(), classes());
  size_ = trials.rows();
  trials_ = std::move(trials);
  counts_ = std::move(counts);
}

void SmoothedDirichlet::reserve_rows(Index rows) {
  if (rows <= trials_.rows()) return;
  const Index capacity = std::max<Index>(rows, 2 * trials_.rows());
  trials_.conservativeResize(capacity, Eigen::NoChange);
  counts_.conservativeResize(capacity, Eigen::NoChange);
}

void SmoothedDirichlet::add(const Eigen::Ref<const RowMatrix>& x,
                            const Eigen::Ref<const RowMatrix>& counts) {
  validate_trials(x, counts, dims(), classes());
  reserve_rows(size_ + x.rows());
  trials_.middleRows(size_, x.rows()) = x;
  counts_.middleRows(size_, x.rows()) = counts;
  size_ += x.rows();
}

RowMatrix SmoothedDirichlet::posterior(const Eigen::Ref<const RowMatrix>& queries,
                                       const KernelSumOptions& options) const {
  // Eq. 7 / Eq. 9: prior plus the kernel-weighted counts of every trial.
  RowMatrix out(queries.rows(), classes());
  internal::OutputColumns columns;
  for (Index j = 0; j < classes(); ++j) columns.column.push_back(out.data() + j);
  columns.stride = classes();
  kernel_counts(*this, queries, options, columns);
  if (adaptive_) out += prior_at(queries);
  return out;
}

RowMatrix SmoothedDirichlet::prior_at(const Eigen::Ref<const RowMatrix>& queries) const {
  if (!adaptive_) return prior_.transpose().replicate(queries.rows(), 1);
  for (const Index k : adaptive_->mean.features)
    if (!queries.col(k).allFinite())
      throw std::invalid_argument("the adaptive prior reads feature " + std::to_string(k) +
                                  ", which is NaN or infinite in a query");
  return adaptive_->strength * adaptive_->mean.mean(queries);
}

void SmoothedDirichlet::set_adaptive_prior(AdaptivePrior prior) {
  if (!(prior.strength > 0.0) || !(prior.strength <= kMaxCount))
    throw std::invalid_argument("adaptive prior: strength " + std::to_string(prior.strength) +
                                " must be > 0 and at most 2^53");
  prior.mean.validate(dims(), classes());
  adaptive_ = std::make_shared<const AdaptivePrior>(std::move(prior));
}

void SmoothedDirichlet::set_prior(VectorXd prior, double count_weight) {
  validate_prior(prior);
  if (prior.size() != classes())
    throw std::invalid_argument("prior: " + std::to_string(prior.size()) +
                                " values for a model of " + std::to_string(classes()) + " classes");
  validate_count_weight(count_weight);
  prior_ = std::move(prior);
  count_weight_ = count_weight;
  adaptive_.reset();
}

void SmoothedDirichlet::set_precision(VectorXd precision) {
  validate_precision(precision, dims());
  precision_ = std::move(precision);
}

void SmoothedDirichlet::set_feature_names(std::vector<std::string> names) {
  if (static_cast<Index>(names.size()) != dims()) {
    std::ostringstream msg;
    msg << "feature names: expected " << dims() << ", got " << names.size();
    throw std::invalid_argument(msg.str());
  }
  // Features are matched to CSV columns and scalers by name: a name must say which one.
  std::set<std::string> seen;
  for (const std::string& name : names) {
    if (name.empty()) throw std::invalid_argument("feature names: a name is empty");
    if (!seen.insert(name).second)
      throw std::invalid_argument("feature names: '" + printable(name, 80) + "' appears twice");
  }
  feature_names_ = std::move(names);
}

VectorXd BetaPosterior::mean() const { return alpha.array() / (alpha + beta).array(); }

VectorXd BetaPosterior::variance() const {
  const auto t = (alpha + beta).array();
  return (alpha.array() * beta.array()) / (t * t * (t + 1.0));
}

SmoothedBeta::SmoothedBeta(VectorXd precision, double alpha0, double beta0)
    : engine_(std::move(precision), Eigen::Vector2d(alpha0, beta0)) {}

SmoothedBeta::SmoothedBeta(RowMatrix trials, const VectorXd& successes, const VectorXd& failures,
                           VectorXd precision, double alpha0, double beta0)
    : engine_(std::move(trials), two_columns(successes, failures), std::move(precision),
              Eigen::Vector2d(alpha0, beta0)) {}

SmoothedBeta::SmoothedBeta(SmoothedDirichlet engine) : engine_(std::move(engine)) {
  if (engine_.classes() != 2)
    throw std::invalid_argument("a beta model needs a two-class engine, this one has " +
                                std::to_string(engine_.classes()));
}

void SmoothedBeta::add(const Eigen::Ref<const VectorXd>& x, double successes, double failures) {
  engine_.add(x.transpose(), Eigen::RowVector2d(successes, failures));
}

void SmoothedBeta::add(const Eigen::Ref<const RowMatrix>& x, const VectorXd& successes,
                       const VectorXd& failures) {
  engine_.add(x, two_columns(successes, failures));
}

BetaPosterior SmoothedBeta::posterior(const Eigen::Ref<const RowMatrix>& queries,
                                      const KernelSumOptions& options) const {
  // Written straight into alpha and beta (Eq. 7), without a temporary m x 2 matrix.
  BetaPosterior p{VectorXd(queries.rows()), VectorXd(queries.rows())};
  internal::OutputColumns columns;
  columns.column = {p.alpha.data(), p.beta.data()};
  kernel_counts(engine_, queries, options, columns);
  if (adaptive_prior() != nullptr) {
    const RowMatrix prior = engine_.prior_at(queries);
    p.alpha += prior.col(0);
    p.beta += prior.col(1);
  }
  return p;
}

void SmoothedBeta::set_prior(double alpha0, double beta0, double count_weight) {
  engine_.set_prior(Eigen::Vector2d(alpha0, beta0), count_weight);
}

BetaDist SmoothedBeta::posterior_at(const Eigen::Ref<const VectorXd>& x) const {
  const RowMatrix ab = engine_.posterior(x.transpose());
  return BetaDist(ab(0, 0), ab(0, 1));
}

}  // namespace smoothbeta
