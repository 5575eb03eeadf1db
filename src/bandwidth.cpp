#include "smoothbeta/bandwidth.hpp"

#include <nlopt.h>

#include <algorithm>
#include <boost/random/mersenne_twister.hpp>
#include <boost/random/uniform_real_distribution.hpp>
#include <cmath>
#include <exception>
#include <iomanip>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "bandwidth_search.hpp"
#include "bandwidth_snap.hpp"
#include "loo_problem.hpp"
#include "smoothbeta/interrupt.hpp"

namespace smoothbeta {
namespace {

// Default upper bound, in standardised units: a bandwidth of 1/1000 of a feature's spread.
constexpr double kDefaultUpper = 1e6;
constexpr double kStartScale = 3.0;

void check_vector(const VectorXd& v, Index dims, const char* name) {
  if (v.size() == 0) return;
  if (v.size() != dims) {
    std::ostringstream msg;
    msg << "BandwidthOptions::" << name << ": expected " << dims << " values, got " << v.size();
    throw std::invalid_argument(msg.str());
  }
  for (Index k = 0; k < dims; ++k) {
    if (!std::isfinite(v(k)) || v(k) < 0.0) {
      std::ostringstream msg;
      msg << "BandwidthOptions::" << name << "[" << k << "] = " << v(k)
          << ": must be finite and >= 0";
      throw std::invalid_argument(msg.str());
    }
  }
}

const char* describe(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
      return "converged";
    case NLOPT_STOPVAL_REACHED:
      return "loss reached the stop value";
    case NLOPT_FTOL_REACHED:
      return "relative change of the loss below tolerance";
    case NLOPT_XTOL_REACHED:
      return "change of the precisions below tolerance";
    case NLOPT_MAXEVAL_REACHED:
      return "evaluation limit reached";
    case NLOPT_MAXTIME_REACHED:
      return "time limit reached";
    case NLOPT_ROUNDOFF_LIMITED:
      return "stopped by round-off (best point kept)";
    case NLOPT_FORCED_STOP:
      return "stopped by an error in the loss";
    case NLOPT_OUT_OF_MEMORY:
      return "out of memory";
    case NLOPT_INVALID_ARGS:
      return "invalid arguments to NLopt";
    default:
      return "line search failed (best point kept)";
  }
}

// One bound-constrained L-BFGS search over the free (non-constant) features, and the prior's
// parameters and the count weight where they are learned: x = [v of the free features,
// log prior_c (M, if learned), log weight (if learned)].
struct Search {
  Search(const internal::LooProblem& p, const std::vector<Index>& f, VectorXd start,
         const internal::PriorSearch& prior_search, bool restrict_gradient)
      : problem(p),
        free(f),
        full(std::move(start)),
        prior(prior_search),
        terms(prior_search.terms),
        restrict(restrict_gradient) {}

  const internal::LooProblem& problem;
  const std::vector<Index>& free;
  VectorXd full;  // all d standardised precisions; the fixed ones keep their start value
  const internal::PriorSearch& prior;
  internal::PriorTerms terms;  // at the point evaluated last
  bool restrict;  // the gradient of the free features only
  VectorXd gradient;
  internal::PriorGradient prior_gradient;
  int evaluations = 0;
  double best_value = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
  std::exception_ptr error;
  nlopt_opt opt = nullptr;  // the search running this, so that an error can stop it

  std::size_t size() const {
    return free.size() + (prior.learn_prior ? static_cast<std::size_t>(problem.classes()) : 0) +
           (prior.learn_weight ? 1 : 0) + (prior.learn_strength ? 1 : 0);
  }
  // The prior, weight and strength of point x (their entries after the precisions').
  void unpack(const double* x) {
    std::size_t at = free.size();
    if (prior.learn_prior)
      for (Index c = 0; c < problem.classes(); ++c) terms.prior(c) = std::exp(x[at++]);
    if (prior.learn_weight) terms.weight = std::exp(x[at++]);
    if (prior.learn_strength) terms.strength = std::exp(x[at]);
  }

  double evaluate(const double* x, double* grad) {
    throw_if_interrupted();  // interrupt.hpp; loo_loss also polls inside an evaluation
    for (std::size_t i = 0; i < free.size(); ++i) full(free[i]) = x[i];
    unpack(x);
    const bool learns = prior.learn_prior || prior.learn_weight || prior.learn_strength;
    const double value =
        problem.evaluate(full, grad != nullptr ? &gradient : nullptr, restrict ? &free : nullptr,
                         &terms, grad != nullptr && learns ? &prior_gradient : nullptr);
    ++evaluations;
    if (grad != nullptr) {
      for (std::size_t i = 0; i < free.size(); ++i) grad[i] = gradient(free[i]);
      // d loss / d log p = p d loss / d p.
      std::size_t at = free.size();
      if (prior.learn_prior)
        for (Index c = 0; c < problem.classes(); ++c)
          grad[at++] = terms.prior(c) * prior_gradient.prior(c);
      if (prior.learn_weight) grad[at++] = terms.weight * prior_gradient.weight;
      if (prior.learn_strength) grad[at] = terms.strength * prior_gradient.strength;
    }
    if (value < best_value) {
      best_value = value;
      best_x.assign(x, x + size());
    }
    return value;
  }

  static double callback(unsigned, const double* x, double* grad, void* data) {
    auto* self = static_cast<Search*>(data);
    try {
      return self->evaluate(x, grad);
    } catch (...) {  // never unwind through NLopt's C code: stop it, rethrow after
      self->error = std::current_exception();
      nlopt_force_stop(self->opt);
      return std::numeric_limits<double>::infinity();
    }
  }
};

}  // namespace

namespace internal {

PriorSearch prior_search(const BandwidthOptions& options, const LooProblem& problem,
                         const VectorXd& prior, double weight,
                         std::shared_ptr<const RowMatrix> row_mean, double strength) {
  PriorSearch p;
  p.terms.prior = prior;
  p.terms.weight = weight;
  p.learn_strength = row_mean != nullptr;
  p.terms.row_mean = std::move(row_mean);
  p.terms.strength = strength;
  p.learn_prior = options.prior == PriorMode::kLearned;
  // Under least squares the weight cannot be told from the prior's scale: the leave-one-out
  // means (prior_c + w S_c) / (sum prior + w N) depend on prior / w only, so it stays as it is;
  // so does the pseudo-likelihood of trials of one count each, which is the log of that mean.
  // Learning it there would only let it drift along a valley where the loss does not change.
  p.learn_weight =
      p.learn_prior && options.loss == Loss::kPseudoLikelihood && problem.several_counts();
  p.prior_lower = options.prior_lower;
  p.prior_upper = options.prior_upper;
  p.weight_lower = options.weight_lower;
  p.weight_upper = options.weight_upper;
  p.strength_lower = options.strength_lower;
  return p;
}

StartResult run_start(const LooProblem& problem, const std::vector<Index>& free, VectorXd start,
                      const VectorXd& lower, const VectorXd& upper, const BandwidthOptions& options,
                      const PriorSearch& prior, bool restrict_gradient) {
  const unsigned nfree = static_cast<unsigned>(free.size());
  Search search{problem, free, start, prior, restrict_gradient};
  StartResult result{start, 0.0, 0, "", prior.terms};
  const unsigned size = static_cast<unsigned>(search.size());
  if (size == 0) {
    result.value = problem.evaluate(start, nullptr, nullptr, &prior.terms);
    result.evaluations = 1;
    result.termination = "no feature varies: nothing to learn";
    return result;
  }
  std::vector<double> x(size), lo(size), hi(size);
  for (unsigned i = 0; i < nfree; ++i) {
    lo[i] = lower(free[i]);
    hi[i] = upper(free[i]);
    x[i] = std::clamp(start(free[i]), lo[i], hi[i]);
  }
  unsigned at = nfree;
  const auto log_entry = [&](double value, double low, double high) {
    lo[at] = std::log(low);
    hi[at] = std::log(high);
    x[at] = std::clamp(std::log(value), lo[at], hi[at]);
    ++at;
  };
  if (prior.learn_prior)
    for (Index c = 0; c < problem.classes(); ++c)
      log_entry(prior.terms.prior(c), prior.prior_lower, prior.prior_upper);
  if (prior.learn_weight) log_entry(prior.terms.weight, prior.weight_lower, prior.weight_upper);
  if (prior.learn_strength)
    log_entry(prior.terms.strength, prior.strength_lower, prior.prior_upper);
  nlopt_opt opt = nlopt_create(NLOPT_LD_LBFGS, size);
  if (opt == nullptr) throw std::runtime_error("NLopt could not create the L-BFGS search");
  nlopt_set_lower_bounds(opt, lo.data());
  nlopt_set_upper_bounds(opt, hi.data());
  search.opt = opt;
  nlopt_set_min_objective(opt, &Search::callback, &search);
  nlopt_set_ftol_rel(opt, options.relative_tolerance);
  nlopt_set_maxeval(opt, options.max_evaluations);
  if (options.max_seconds > 0.0) nlopt_set_maxtime(opt, options.max_seconds);
  double value = 0.0;
  const nlopt_result status = nlopt_optimize(opt, x.data(), &value);
  nlopt_destroy(opt);
  if (search.error) std::rethrow_exception(search.error);

  // NLopt's line search may end on a failure code after good progress; the best point
  // evaluated is the answer either way.
  for (unsigned i = 0; i < nfree; ++i) result.v(free[i]) = search.best_x[i];
  search.unpack(search.best_x.data());
  result.terms = search.terms;
  result.value = search.best_value;
  result.evaluations = search.evaluations;
  result.termination = describe(status);

  // Precisions left just above the bound 0 become exactly 0 (Sec. 3.3; bandwidth_snap.hpp).
  result.evaluations += snap_to_zero(result.v, result.value, lower, free, [&](const VectorXd& v) {
    return problem.evaluate(v, nullptr, nullptr, &result.terms);
  });
  return result;
}

}  // namespace internal

void BandwidthOptions::validate(Index dims) const {
  check_vector(initial_precision, dims, "initial_precision");
  check_vector(lower_bound, dims, "lower_bound");
  check_vector(upper_bound, dims, "upper_bound");
  if (lower_bound.size() > 0 && upper_bound.size() > 0)
    for (Index k = 0; k < dims; ++k)
      if (lower_bound(k) > upper_bound(k))
        throw std::invalid_argument("BandwidthOptions: lower_bound[" + std::to_string(k) +
                                    "] > upper_bound[" + std::to_string(k) + "]");
  if (max_evaluations < 1)
    throw std::invalid_argument("BandwidthOptions::max_evaluations must be >= 1");
  if (!(relative_tolerance >= 0.0))
    throw std::invalid_argument("BandwidthOptions::relative_tolerance must be >= 0");
  if (!(max_seconds >= 0.0))
    throw std::invalid_argument("BandwidthOptions::max_seconds must be >= 0");
  if (restarts < 0) throw std::invalid_argument("BandwidthOptions::restarts must be >= 0");
  if (auto_limit < 2 || warm_start_trials < 2 || held_out < 1 || final_held_out < 1 ||
      final_exact_limit < 0)
    throw std::invalid_argument(
        "BandwidthOptions: auto_limit and warm_start_trials must be >= 2, held_out and "
        "final_held_out >= 1, final_exact_limit >= 0");
  if (refine_rounds < 0)
    throw std::invalid_argument("BandwidthOptions::refine_rounds must be >= 0");
  const auto positive_range = [](double low, double high, const char* name) {
    if (!(low > 0.0 && low <= high && std::isfinite(high)))
      throw std::invalid_argument(std::string("BandwidthOptions::") + name +
                                  "_lower and _upper must be finite, > 0 and lower <= upper");
  };
  positive_range(prior_lower, prior_upper, "prior");
  positive_range(weight_lower, weight_upper, "weight");
  if (!(strength_lower > 0.0 && strength_lower <= prior_upper))
    throw std::invalid_argument(
        "BandwidthOptions::strength_lower must be > 0 and at most "
        "prior_upper, not " +
        std::to_string(strength_lower));
}

const char* to_string(PriorMode mode) noexcept {
  switch (mode) {
    case PriorMode::kFixed:
      return "fixed";
    case PriorMode::kLearned:
      return "learned";
    case PriorMode::kAdaptive:
      return "adaptive";
  }
  return "unknown";
}

PriorMode parse_prior_mode(const std::string& name) {
  if (name == "fixed") return PriorMode::kFixed;
  if (name == "learned") return PriorMode::kLearned;
  if (name == "adaptive") return PriorMode::kAdaptive;
  throw std::invalid_argument("prior '" + name + "' is not one of: fixed, learned, adaptive");
}

const char* to_string(SearchMethod method) noexcept {
  switch (method) {
    case SearchMethod::kExact:
      return "exact";
    case SearchMethod::kStaged:
      return "staged";
    case SearchMethod::kAuto:
      return "auto";
  }
  return "unknown";
}

SearchMethod parse_search_method(const std::string& name) {
  if (name == "exact") return SearchMethod::kExact;
  if (name == "staged") return SearchMethod::kStaged;
  if (name == "auto") return SearchMethod::kAuto;
  throw std::invalid_argument("search method '" + name + "' is not one of: exact, staged, auto");
}

namespace internal {

SearchSpace search_space(const LooProblem& problem, const BandwidthOptions& options) {
  const Index d = problem.dims();
  SearchSpace space;
  for (Index k = 0; k < d; ++k)
    if (problem.spread()(k) > 0.0) space.free.push_back(k);
  const double d_eff = std::max<double>(1.0, static_cast<double>(space.free.size()));
  space.lower =
      options.lower_bound.size() > 0 ? problem.to_standard(options.lower_bound) : VectorXd::Zero(d);
  space.upper = options.upper_bound.size() > 0 ? problem.to_standard(options.upper_bound)
                                               : VectorXd::Constant(d, kDefaultUpper);
  // Default start: the mean squared standardised distance between two trials is 2 per feature,
  // so v = kStartScale / d_eff gives a typical kernel between two trials of exp(-kStartScale)
  // in any dimension, alive however many features there are, yet local enough that the first
  // steps see which features matter (a flatter start more often ends in a local minimum that
  // has dropped a relevant feature).
  space.base = VectorXd::Zero(d);
  for (Index k : space.free) space.base(k) = kStartScale / d_eff;
  return space;
}

BandwidthSummary search_exact(const LooProblem& problem, const BandwidthOptions& options,
                              std::shared_ptr<const RowMatrix> row_mean, double strength) {
  const SearchSpace space = search_space(problem, options);
  const VectorXd first = options.initial_precision.size() > 0
                             ? problem.to_standard(options.initial_precision)
                             : space.base;
  BandwidthSummary summary;
  summary.loss_kind = options.loss;
  const PriorSearch prior = prior_search(options, problem, problem.prior(), problem.weight(),
                                         std::move(row_mean), strength);
  summary.initial_loss = problem.evaluate(first, nullptr, nullptr, &prior.terms);
  boost::random::mt19937_64 rng(options.seed);
  boost::random::uniform_real_distribution<double> log_factor(-std::log(100.0), std::log(100.0));
  StartResult best{};
  for (int s = 0; s <= options.restarts; ++s) {
    VectorXd start = first;
    if (s > 0)
      for (Index k : space.free) start(k) = space.base(k) * std::exp(log_factor(rng));
    StartResult r = run_start(problem, space.free, start, space.lower, space.upper, options, prior);
    summary.evaluations += r.evaluations;
    summary.start_losses.push_back(r.value);
    if (s == 0 || r.value < best.value) best = std::move(r);
  }
  summary.precision = problem.to_feature_units(best.v);
  summary.loss = best.value;
  summary.iterations = best.evaluations;
  summary.termination = best.termination;
  summary.active = active_features(summary.precision);
  summary.method = SearchMethod::kExact;
  summary.loss_rows = problem.size();
  summary.prior_mode = options.prior;
  summary.prior = best.terms.prior;
  summary.count_weight = best.terms.weight;
  summary.prior_strength = best.terms.strength;
  return summary;
}

}  // namespace internal

namespace {

// PriorMode::kAdaptive (bandwidth.hpp says the steps).
BandwidthSummary learn_adaptive(const SmoothedDirichlet& engine, bool binary,
                                const BandwidthOptions& options, bool staged) {
  // The regression on every feature that varies; each trial's mean without it.
  std::vector<Index> varying;
  const auto x = engine.trials();
  for (Index k = 0; k < engine.dims(); ++k)
    if ((x.col(k).array() != x(0, k)).any()) varying.push_back(k);
  const PriorMeanFit all = fit_prior_mean(x, engine.counts(), varying, options.loss);
  const double start = engine.prior().sum();  // the strength of the constant prior
  auto mean = std::make_shared<const RowMatrix>(all.loo_mean);
  // Every trial held out: the exact search's problem, and the final strength's unless the
  // staged search's final loss is over a subset.
  const bool exact = !staged || engine.size() <= options.final_exact_limit;
  std::optional<internal::LooProblem> loss_problem;
  if (exact)
    loss_problem.emplace(engine, options.loss, binary, std::vector<Index>{},
                         options.balance_classes);
  BandwidthSummary summary = staged ? internal::search_staged(engine, binary, options, mean, start)
                                    : internal::search_exact(*loss_problem, options, mean, start);
  // The regression again on the features kept (the same fit if all were), and its strength
  // for the precisions found.
  const PriorMeanFit kept = summary.active == varying
                                ? all
                                : fit_prior_mean(x, engine.counts(), summary.active, options.loss);
  // Past the staged search's final_exact_limit, final_held_out rows spread evenly over the
  // trials (increasing, distinct since there are fewer of them than trials).
  if (!exact) {
    std::vector<Index> rows;
    for (Index r = 0; r < options.final_held_out; ++r)
      rows.push_back(r * engine.size() / options.final_held_out);
    loss_problem.emplace(engine, options.loss, binary, std::move(rows), options.balance_classes);
  }
  const internal::LooProblem& problem = *loss_problem;
  const internal::PriorSearch strength = internal::prior_search(
      options, problem, engine.prior(), engine.count_weight(),
      std::make_shared<const RowMatrix>(kept.loo_mean), summary.prior_strength);
  const internal::StartResult r = internal::run_start(
      problem, {}, problem.to_standard(summary.precision), VectorXd::Zero(engine.dims()),
      VectorXd::Zero(engine.dims()), options, strength);
  summary.evaluations += r.evaluations;
  summary.loss = r.value;
  summary.loss_rows = problem.held_out_size();
  summary.prior_mode = PriorMode::kAdaptive;
  summary.prior_strength = r.terms.strength;
  summary.adaptive = AdaptivePrior{r.terms.strength, kept.mean};
  return summary;
}

BandwidthSummary learn(const SmoothedDirichlet& engine, bool binary,
                       const BandwidthOptions& options) {
  options.validate(engine.dims());
  const bool staged = options.method == SearchMethod::kStaged ||
                      (options.method == SearchMethod::kAuto && engine.size() > options.auto_limit);
  BandwidthSummary summary;
  if (options.prior == PriorMode::kAdaptive) {
    summary = learn_adaptive(engine, binary, options, staged);
  } else if (staged) {
    summary = internal::search_staged(engine, binary, options);
  } else {
    const internal::LooProblem problem(engine, options.loss, binary, {}, options.balance_classes);
    summary = internal::search_exact(problem, options);
  }
  summary.balanced = options.balance_classes;
  return summary;
}

}  // namespace

BandwidthSummary learn_precision(SmoothedDirichlet& model, const BandwidthOptions& options) {
  BandwidthSummary summary = learn(model, false, options);
  model.set_precision(summary.precision);
  if (options.prior == PriorMode::kLearned) model.set_prior(summary.prior, summary.count_weight);
  if (options.prior == PriorMode::kAdaptive) model.set_adaptive_prior(*summary.adaptive);
  return summary;
}

BandwidthSummary learn_precision(SmoothedBeta& model, const BandwidthOptions& options) {
  BandwidthSummary summary = learn(model.engine(), true, options);
  model.set_precision(summary.precision);
  if (options.prior == PriorMode::kLearned)
    model.set_prior(summary.prior(0), summary.prior(1), summary.count_weight);
  if (options.prior == PriorMode::kAdaptive) model.set_adaptive_prior(*summary.adaptive);
  return summary;
}

std::string BandwidthSummary::brief_report() const {
  std::ostringstream out;
  out << (balanced ? "class-balanced " : "") << to_string(loss_kind) << " loss "
      << std::setprecision(6) << loss << " (start " << initial_loss << ") after " << iterations
      << (iterations == 1 ? " evaluation" : " evaluations");
  if (start_losses.size() > 1)
    out << " (" << evaluations << " over " << start_losses.size() << " starts)";
  out << ": " << termination << "; " << active.size() << " of " << precision.size()
      << " features active";
  if (prior_mode == PriorMode::kLearned && prior.size() > 0) {
    out << "; learned prior";
    for (Index c = 0; c < prior.size(); ++c) out << (c == 0 ? " " : ", ") << prior(c);
    out << ", count weight " << count_weight;
  }
  if (prior_mode == PriorMode::kAdaptive && adaptive)
    out << "; adaptive prior of strength " << prior_strength << " (a logistic regression on "
        << adaptive->mean.features.size() << " features, penalty " << adaptive->mean.lambda << ")";
  if (method == SearchMethod::kStaged)
    out << " (staged: started on " << warm_start_trials << " trials, refined on " << held_out
        << " held-out rows" << (entered > 0 ? ", " + std::to_string(entered) + " switched on" : "")
        << "; the loss over " << loss_rows << " trials)";
  return out.str();
}

std::string BandwidthSummary::full_report(const std::vector<std::string>& feature_names) const {
  return brief_report() + "\n" + active_precision_report(precision, feature_names);
}

VectorXd default_precision(Index dims) {
  if (dims < 1) throw std::invalid_argument("default_precision: dims must be >= 1");
  return VectorXd::Constant(dims, kStartScale / static_cast<double>(dims));
}

std::string active_precision_report(const VectorXd& precision,
                                    const std::vector<std::string>& feature_names) {
  std::ostringstream out;
  for (Index k : active_features(precision)) {
    const std::string name = static_cast<std::size_t>(k) < feature_names.size()
                                 ? feature_names[static_cast<std::size_t>(k)]
                                 : "x" + std::to_string(k);
    out << "  " << name << "  precision " << std::setprecision(6) << precision(k) << "\n";
  }
  return out.str();
}

}  // namespace smoothbeta
