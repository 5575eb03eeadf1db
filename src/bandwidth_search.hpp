// Private to the library: one start of the bound-constrained precision search (bandwidth.cpp),
// shared by the exact search and the staged one for many trials (bandwidth_staged.cpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "loo_problem.hpp"
#include "smoothbeta/bandwidth.hpp"

namespace smoothbeta::internal {

struct StartResult {
  VectorXd v;  // standardised precisions
  double value = 0.0;
  int evaluations = 0;
  std::string termination;
  PriorTerms terms;  // the prior and count weight at v (learned, or as given)
};

// What a search does with the prior and the count weight (BandwidthOptions::prior, issue 15):
// keeps `terms`, or learns the prior's M parameters and, if learn_weight, the weight, within
// the options' bounds, in log coordinates (they are scales).
struct PriorSearch {
  PriorTerms terms;
  bool learn_prior = false;
  bool learn_weight = false;
  bool learn_strength = false;  // the adaptive prior's (terms.row_mean set)
  double prior_lower = 0.0, prior_upper = 0.0, weight_lower = 0.0, weight_upper = 0.0;
  double strength_lower = 0.0;
};
// The prior search the options ask for on `problem`, starting from `prior` and `weight`; with
// row_mean (the adaptive prior's means at the problem's trials), the strength is learned from
// `strength`.
PriorSearch prior_search(const BandwidthOptions& options, const LooProblem& problem,
                         const VectorXd& prior, double weight,
                         std::shared_ptr<const RowMatrix> row_mean = nullptr,
                         double strength = 0.0);

// L-BFGS from `start` over the features `free` (the others keep their start value) within
// [lower, upper], standardised units; then precisions left just above 0 are snapped to 0.
// restrict_gradient: ask the problem for the gradient of the free features only (the staged
// search's saving); otherwise it computes every feature's, as the exact search always has.
// prior: the prior and weight, kept or learned jointly with the precisions (its terms are the
// start).
StartResult run_start(const LooProblem& problem, const std::vector<Index>& free, VectorXd start,
                      const VectorXd& lower, const VectorXd& upper, const BandwidthOptions& options,
                      const PriorSearch& prior, bool restrict_gradient = false);

// The exact search (every start) on `problem`, the summary in feature units; its prior and
// weight start from the problem's. row_mean: the adaptive prior's means at the problem's
// trials (PriorMode::kAdaptive), whose strength is learned from `strength`.
BandwidthSummary search_exact(const LooProblem& problem, const BandwidthOptions& options,
                              std::shared_ptr<const RowMatrix> row_mean = nullptr,
                              double strength = 0.0);

// Options' bounds and starts in a problem's standardised units, and its non-constant features.
struct SearchSpace {
  std::vector<Index> free;
  VectorXd lower, upper;
  VectorXd base;  // the default start, kStartScale / d_eff on the free features
};
SearchSpace search_space(const LooProblem& problem, const BandwidthOptions& options);

// The staged search of SearchMethod::kStaged (row_mean and strength as search_exact's).
BandwidthSummary search_staged(const SmoothedDirichlet& engine, bool binary,
                               const BandwidthOptions& options,
                               std::shared_ptr<const RowMatrix> row_mean = nullptr,
                               double strength = 0.0);

}  // namespace smoothbeta::internal
