// Learning the kernel precisions (paper Sec. 3.3): minimise a leave-one-out loss (loo_loss.hpp)
// over w >= 0 with a bound-constrained quasi-Newton search (NLopt's L-BFGS). A feature whose
// best precision is the bound 0 is switched off exactly (w_k = 0), not left at a tiny value.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "smoothbeta/loo_loss.hpp"
#include "smoothbeta/model.hpp"

namespace smoothbeta {

// How the search evaluates the loss (issue 14; docs/SCALING.md has the measured errors).
enum class SearchMethod {
  // Every trial held out in turn (Sec. 3.3): O(n^2 d) per evaluation.
  kExact,
  // For many trials, in three stages:
  //  1. the exact search (with the restarts) on a random subset of warm_start_trials trials;
  //  2. from its result, the search on the loss over held_out random held-out rows, each still
  //     predicted from all n trials, with the gradient over the features active after stage 1
  //     only; then the gradient of the switched-off features at the result: those whose first-
  //     order gain is worth it (kEnterGain, bandwidth_staged.cpp) are switched on and the
  //     search resumes, at most refine_rounds times;
  //  3. the reported loss: exact (every trial held out) up to final_exact_limit trials, else
  //     over final_held_out random rows.
  kStaged,
  // kExact up to auto_limit trials, kStaged above.
  kAuto,
};

// "exact" / "staged" / "auto"; parse_search_method throws std::invalid_argument otherwise.
const char* to_string(SearchMethod method) noexcept;
SearchMethod parse_search_method(const std::string& name);

// What the search does with the prior (issue 15; docs/RESULTS.md, "Calibration").
enum class PriorMode {
  // The model's prior as it is (Be(1, 1) unless given): the paper's model.
  kFixed,
  // The prior's M parameters (alpha0 and beta0: its strength alpha0 + beta0 and its mean) are
  // learned jointly with the precisions, by the same leave-one-out loss, within
  // [prior_lower, prior_upper] each. Under the pseudo-likelihood the count weight (every
  // trial's counts in Eq. 7 scaled by it, SmoothedDirichlet::count_weight) is learned too,
  // within [weight_lower, weight_upper], where some trial holds a total count other than 1;
  // otherwise, and under least squares, it stays as it is: the leave-one-out means depend on
  // prior / weight only, and the pseudo-likelihood of a single count is the log of that mean.
  kLearned,
  // The adaptive prior (AdaptivePrior in model.hpp): strength r (>= strength_lower) times a
  // logistic regression's mean m(x), set on the model. The regression is fitted on every
  // feature that varies (its penalty chosen by its own leave-one-out loss), the precisions and
  // r are then learned together with each trial's prior mean from the regression without that
  // trial; finally the regression is refitted on the features the precisions kept (so that a
  // pool holding only those, as an image pool does, can be scored) and r learned again for it.
  kAdaptive,
};
// "fixed" / "learned" / "adaptive"; parse_prior_mode throws std::invalid_argument otherwise.
const char* to_string(PriorMode mode) noexcept;
PriorMode parse_prior_mode(const std::string& name);

struct BandwidthOptions {
  Loss loss = Loss::kLeastSquares;
  // Weight each trial's leave-one-out loss so that every outcome class counts for the same
  // total (a trial of class c by n / (M n_c), n_c the trials of that class; a trial of several
  // counts by its shares). With 1 % successes the unweighted loss is mostly about the
  // failures; the weighted one asks as much of the successes. The adaptive prior's regression
  // is not weighted.
  bool balance_classes = false;
  // Starting precisions in feature units (empty: the default start). The default is
  // 3 / (d_eff * spread_k^2), d_eff being the number of features with non-zero spread (spread =
  // standard deviation over the trials): a typical kernel between two trials is then exp(-3)
  // however many features there are, so the leave-one-out kernels stay alive in high
  // dimension. A feature with zero spread starts (and stays) at 0.
  VectorXd initial_precision;
  // Bounds in feature units (empty: lower 0, upper 1e6 / spread_k^2). lower >= 0.
  VectorXd lower_bound;
  VectorXd upper_bound;
  int max_evaluations = 500;         // loss+gradient evaluations per start
  double relative_tolerance = 1e-9;  // stop when the loss changes by less than this, relatively
  double max_seconds = 0.0;          // wall-clock limit per start; 0 = none
  // Extra starts after the first, drawn log-uniformly around the default start within a factor
  // of 100 either way, from `seed`. The best start wins.
  int restarts = 0;
  std::uint64_t seed = 0;  // also draws the staged search's subsets

  SearchMethod method = SearchMethod::kAuto;
  Index auto_limit = 3000;  // every experiment of docs/RESULTS.md stays below it, so exact
  Index warm_start_trials = 1000;
  Index held_out = 2000;
  int refine_rounds = 3;
  Index final_exact_limit = 20000;
  Index final_held_out = 10000;

  PriorMode prior = PriorMode::kFixed;
  double prior_lower = 1e-3, prior_upper = 1e4;    // each learned prior parameter (> 0)
  double weight_lower = 1e-2, weight_upper = 1e2;  // the learned count weight (> 0)
  // The adaptive prior's strength r is learned within [strength_lower, prior_upper]. The
  // leave-one-out loss only ever looks at a trial with its neighbours, so it is often least as
  // r goes to 0 (at 0.001 on every data set of docs/RESULTS.md); the model is then sure
  // wherever a little kernel weight of one trial reaches, on a photograph's empty table too.
  // With r >= 1 the prior counts for at least one trial, so that where the kernel weight is
  // less than a trial's the posterior stays near the prior, and far away at the base rate.
  double strength_lower = 1.0;

  void validate(Index dims) const;  // std::invalid_argument naming the bad option
};

struct BandwidthSummary {
  VectorXd precision;                // the result, in feature units
  double loss = 0.0;                 // loss at `precision`
  double initial_loss = 0.0;         // loss at the first start
  int evaluations = 0;               // loss+gradient evaluations, over all starts
  int iterations = 0;                // evaluations of the winning start
  std::string termination;           // why the winning start's search stopped
  std::vector<Index> active;         // features with precision > 0
  std::vector<double> start_losses;  // final loss of every start, in order
  Loss loss_kind = Loss::kLeastSquares;
  bool balanced = false;  // the loss weighted by class (BandwidthOptions::balance_classes)
  // How it was found. kExact: every figure above is over all trials. kStaged: start_losses,
  // initial_loss and iterations are stage 1's (on its subset of trials), evaluations count
  // every stage; `loss` is stage 3's, over loss_rows trials (n where exact).
  SearchMethod method = SearchMethod::kExact;
  Index loss_rows = 0;
  Index warm_start_trials = 0, held_out = 0;  // kStaged: stage 1's trials, stage 2's rows
  double held_out_loss = 0.0;                 // kStaged: stage 2's loss at the result
  int entered = 0;  // kStaged: features switched on by stage 2's gradient checks
  // The prior and count weight at `precision`: learned (PriorMode::kLearned) or the model's.
  PriorMode prior_mode = PriorMode::kFixed;
  VectorXd prior;
  double count_weight = 1.0;
  double prior_strength = 0.0;            // kAdaptive: r
  std::optional<AdaptivePrior> adaptive;  // kAdaptive: the prior set on the model

  std::string brief_report() const;
  // Multi-line: the brief report plus one line per active feature (name and precision).
  std::string full_report(const std::vector<std::string>& feature_names) const;
};

// One line per feature with non-zero precision: its name (x<k> where names are missing) and
// its precision, to 6 significant digits.
std::string active_precision_report(const VectorXd& precision,
                                    const std::vector<std::string>& feature_names);

// The documented start of a model's precisions for d standardised features (unit spread):
// 3 / d each, so that a typical kernel between two trials is exp(-3) in any dimension (the
// search's default start above, for unit spreads). dims >= 1.
VectorXd default_precision(Index dims);

// Finds the precisions and sets them on the model, and the prior and count weight where they
// are learned (BandwidthOptions::prior). Needs at least 2 trials.
BandwidthSummary learn_precision(SmoothedBeta& model, const BandwidthOptions& options = {});
BandwidthSummary learn_precision(SmoothedDirichlet& model, const BandwidthOptions& options = {});

}  // namespace smoothbeta
