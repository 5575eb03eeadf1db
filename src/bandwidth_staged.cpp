// The staged precision search for many trials (SearchMethod::kStaged, bandwidth.hpp; issue 14).
//
// The exact search costs O(n^2 d) per evaluation: 10,000 trials took minutes. Most of that is
// spent where it changes little: early on, finding which features matter (a few thousand trials
// show that as well as all of them), and later, in the gradient of features that are already
// switched off (d = 151 against some 12 active, in the grasping models). So: find the active
// set and a start on a subset of trials; refine on all trials with the loss averaged over a
// random subset of held-out rows, each still predicted from every other trial (an unbiased
// estimate of the exact loss, whose minimiser moves little), and the gradient of the active
// features only; check the switched-off ones' gradient at the end of each round.
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "bandwidth_search.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::internal {
namespace {

// A switched-off feature is switched on when raising its precision from 0 to the active
// features' median would lower the held-out loss, to first order, by more than this fraction
// of it: the search then looks whether the gain is real; below it, a feature is left off.
constexpr double kEnterGain = 1e-3;

// Seed streams of the subsets (seeds.hpp), under BandwidthOptions::seed.
enum Stream : std::uint64_t { kWarmTrials = 1, kHeldOut, kFinalRows };

// `count` distinct indices below n, increasing: those with the smallest hash keys under `seed`.
// A fixed function of (n, count, seed), whatever the library's random generators do.
std::vector<Index> random_subset(Index n, Index count, std::uint64_t seed) {
  std::vector<Index> out;
  if (count >= n) {
    for (Index i = 0; i < n; ++i) out.push_back(i);
    return out;
  }
  std::vector<std::pair<std::uint64_t, Index>> keys(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i)
    keys[static_cast<std::size_t>(i)] = {stream_seed(seed, static_cast<std::uint64_t>(i)), i};
  std::nth_element(keys.begin(), keys.begin() + count, keys.end());
  for (Index i = 0; i < count; ++i) out.push_back(keys[static_cast<std::size_t>(i)].second);
  std::sort(out.begin(), out.end());
  return out;
}

SmoothedDirichlet subset_engine(const SmoothedDirichlet& engine, const std::vector<Index>& rows) {
  const Index m = static_cast<Index>(rows.size());
  RowMatrix x(m, engine.dims()), c(m, engine.counts().cols());
  for (Index r = 0; r < m; ++r) {
    x.row(r) = engine.trials().row(rows[static_cast<std::size_t>(r)]);
    c.row(r) = engine.counts().row(rows[static_cast<std::size_t>(r)]);
  }
  SmoothedDirichlet out(std::move(x), std::move(c), VectorXd::Ones(engine.dims()), engine.prior());
  out.set_prior(engine.prior(), engine.count_weight());
  if (const AdaptivePrior* adaptive = engine.adaptive_prior()) out.set_adaptive_prior(*adaptive);
  return out;
}

double median_positive(const VectorXd& v) {
  std::vector<double> p;
  for (Index k = 0; k < v.size(); ++k)
    if (v(k) > 0.0) p.push_back(v(k));
  if (p.empty()) return 0.0;
  std::nth_element(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(p.size() / 2), p.end());
  return p[p.size() / 2];
}

}  // namespace

BandwidthSummary search_staged(const SmoothedDirichlet& engine, bool binary,
                               const BandwidthOptions& options,
                               std::shared_ptr<const RowMatrix> row_mean, double strength) {
  const Index n = engine.size();
  const std::uint64_t seed = options.seed;
  // Stage 1: the exact search, restarts and all, on a subset of the trials.
  const std::vector<Index> warm_rows =
      random_subset(n, options.warm_start_trials, stream_seed(seed, kWarmTrials));
  BandwidthSummary summary;
  {
    const SmoothedDirichlet warm = subset_engine(engine, warm_rows);
    std::shared_ptr<const RowMatrix> warm_mean;
    if (row_mean) {
      RowMatrix m(static_cast<Index>(warm_rows.size()), row_mean->cols());
      for (std::size_t r = 0; r < warm_rows.size(); ++r)
        m.row(static_cast<Index>(r)) = row_mean->row(warm_rows[r]);
      warm_mean = std::make_shared<const RowMatrix>(std::move(m));
    }
    summary = search_exact(LooProblem(warm, options.loss, binary, {}, options.balance_classes),
                           options, warm_mean, strength);
  }
  summary.method = SearchMethod::kStaged;
  summary.warm_start_trials = static_cast<Index>(warm_rows.size());

  // Stage 2: every trial predicts the held-out rows; the gradient of the active features only.
  StartResult result;
  {
    const LooProblem problem(engine, options.loss, binary,
                             random_subset(n, options.held_out, stream_seed(seed, kHeldOut)),
                             options.balance_classes);
    const SearchSpace space = search_space(problem, options);
    // Stage 1's prior and weight (learned on its subset, or the model's) are stage 2's start.
    PriorSearch prior = prior_search(options, problem, summary.prior, summary.count_weight,
                                     row_mean, summary.prior_strength);
    result.v = problem.to_standard(summary.precision);
    for (Index k = 0; k < result.v.size(); ++k)
      result.v(k) = std::clamp(result.v(k), space.lower(k), space.upper(k));
    result.terms = prior.terms;
    result.value = problem.evaluate(result.v, nullptr, nullptr, &result.terms);
    result.termination = summary.termination;  // stage 1's, if stage 2 has nothing to search
    ++summary.evaluations;
    std::vector<Index> enter;
    for (int round = 0;; ++round) {
      std::vector<Index> on, off;
      for (Index k : space.free)
        (result.v(k) > 0.0 || std::binary_search(enter.begin(), enter.end(), k) ? on : off)
            .push_back(k);
      if (!on.empty() || prior.learn_prior || prior.learn_strength) {
        prior.terms = result.terms;
        result = run_start(problem, on, result.v, space.lower, space.upper, options, prior, true);
        summary.evaluations += result.evaluations;
      }
      if (round == options.refine_rounds) break;
      off.clear();
      for (Index k : space.free)
        if (result.v(k) == 0.0) off.push_back(k);
      if (off.empty()) break;
      VectorXd g;
      problem.evaluate(result.v, &g, &off, &result.terms);
      ++summary.evaluations;
      const double typical = median_positive(result.v);
      enter.clear();
      for (Index k : off)
        if (-g(k) * (typical > 0.0 ? typical : space.base(k)) > kEnterGain * result.value)
          enter.push_back(k);
      if (enter.empty()) break;
      summary.entered += static_cast<int>(enter.size());
    }
    summary.held_out = problem.held_out_size();
    summary.held_out_loss = result.value;
    summary.precision = problem.to_feature_units(result.v);
    summary.termination = result.termination;
  }

  // Stage 3: the loss reported, exact where that is affordable. Its problem standardises by
  // the same spreads (all trials) as stage 2's, so the standardised result carries over.
  const bool exact = n <= options.final_exact_limit;
  const LooProblem final_problem(
      engine, options.loss, binary,
      exact ? std::vector<Index>{}
            : random_subset(n, options.final_held_out, stream_seed(seed, kFinalRows)),
      options.balance_classes);
  summary.loss = final_problem.evaluate(result.v, nullptr, nullptr, &result.terms);
  summary.prior = result.terms.prior;
  summary.count_weight = result.terms.weight;
  summary.prior_strength = result.terms.strength;
  ++summary.evaluations;
  summary.loss_rows = final_problem.held_out_size();
  summary.active = active_features(summary.precision);
  return summary;
}

}  // namespace smoothbeta::internal
