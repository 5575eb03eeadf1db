// Acting with a learned model: controller parameters (paper Sec. 6.2, Eq. 14) and the
// control-error-aware grasping point (Sec. 6.3.2, Fig. 12).
//
// Controller parameters. The model's d features are the object's features x plus r free action
// parameters rho (a hand orientation, an approach angle) at given columns. Trials store both;
// when acting, x is given and rho is chosen:
//
//   rho^ = argmax over rho of p(y = success | x, rho)                         (Eq. 14)
//
// over a candidate set of rho (a grid or seeded uniform draws in a box). With another
// criterion (acquisition.hpp) the same search explores instead of exploiting.
//
// Control-error-aware point. The hand does not land exactly on the chosen pixel: if the landing
// point is the aim plus a Gaussian error of sigma pixels, the success to expect when aiming at
// pixel q is the predicted mean averaged over the landing points, i.e. the mean map convolved
// with that Gaussian. Its argmax is Fig. 12's asterisk, beside the plain argmax (the triangle):
// a narrow spike of high predicted success loses to a broad, slightly lower plateau.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "smoothbeta/acquisition.hpp"
#include "smoothbeta/beta.hpp"
#include "smoothbeta/model.hpp"

namespace smoothbeta {

// ---------------------------------------------------------------------------------------------
// Controller parameters (Eq. 14)

// The free action parameters and the candidates searched over. Exactly one of `steps` (grid)
// and `samples` (random draws) is > 0.
struct ActionSpaceOptions {
  // Model columns of the r >= 1 action parameters, distinct, in [0, d). The object's d - r
  // features fill the other columns in increasing column order.
  std::vector<Index> columns;
  // Bounds of each parameter (r finite values each, lower <= upper). A parameter with
  // lower == upper is fixed at that value.
  VectorXd lower;
  VectorXd upper;
  // Grid: `steps` >= 2 evenly spaced values per parameter, both bounds included, and all their
  // combinations (steps^r candidates, the first parameter varying slowest).
  Index steps = 0;
  // Or `samples` >= 1 independent uniform draws in the box [lower, upper), from `seed`: the same
  // seed gives the same candidates on every platform and thread count.
  Index samples = 0;
  std::uint64_t seed = 0;

  // At most this many candidates (a grid of steps^r grows fast; the posterior is evaluated at
  // every candidate for every object).
  static constexpr Index kMaxCandidates = Index{1} << 24;

  // std::invalid_argument naming the bad option. The second form also checks the columns
  // against a model of `dims` features.
  void validate() const;
  void validate(Index dims) const;
};

// The candidate actions, one per row (c x r): the grid or the draws the options describe.
RowMatrix action_candidates(const ActionSpaceOptions& space);

// The choice for one object.
struct ActionChoice {
  VectorXd action;   // the chosen rho (r values)
  Index index = -1;  // its row in `candidates`
  double score = 0.0;
  double alpha = 0.0;  // the posterior Be(alpha, beta) of success at (object, rho)
  double beta = 0.0;
  RowMatrix candidates;     // every candidate (c x r)
  VectorXd scores;          // the criterion at every candidate
  BetaPosterior posterior;  // the posterior at every candidate

  BetaDist distribution() const { return BetaDist(alpha, beta); }
  double mean() const { return alpha / (alpha + beta); }  // predicted success
};

// The choices for n objects, which share one candidate set.
struct ActionChoices {
  RowMatrix candidates;         // c x r
  std::vector<Index> indices;   // per object, the chosen row of `candidates`
  RowMatrix actions;            // n x r, the chosen rho per object
  VectorXd score, alpha, beta;  // n: the chosen candidate's score and posterior
  RowMatrix scores;             // n x c: every candidate's score, per object
  RowMatrix alphas, betas;      // n x c: every candidate's posterior, per object

  Index size() const noexcept { return static_cast<Index>(indices.size()); }
  // Object i's choice, as choose_action returns it.
  ActionChoice at(Index i) const;
};

// Eq. 14 for one object: object holds the d - r object features (finite). The criterion scores
// every candidate's posterior (Criterion::mean() exploits, as Eq. 14; variance, ei, thompson,
// ucb explore). `seed` breaks ties among equal scores (a draw, not the candidate order) and
// seeds random criteria.
ActionChoice choose_action(const SmoothedBeta& model, const Eigen::Ref<const VectorXd>& object,
                           const ActionSpaceOptions& space,
                           const Criterion& criterion = Criterion::mean(), std::uint64_t seed = 0);

// The same for every row of `objects` (n x (d - r), finite), with one posterior evaluation of
// all n c (object, candidate) pairs. Object i is scored with object_seed(seed, i): row i equals
// choose_action(model, objects.row(i), space, criterion, object_seed(seed, i)).
ActionChoices choose_actions(const SmoothedBeta& model, const Eigen::Ref<const RowMatrix>& objects,
                             const ActionSpaceOptions& space,
                             const Criterion& criterion = Criterion::mean(),
                             std::uint64_t seed = 0);

// The seed object i of a batch is scored with: `seed` itself for object 0, an unrelated stream
// of it for the others (not seed + i, which would repeat draws between batches of seeds s and
// s + 1).
std::uint64_t object_seed(std::uint64_t seed, Index object);

// ---------------------------------------------------------------------------------------------
// Control-error-aware point (Fig. 12)

// What a landing point outside the map counts as.
enum class BorderRule {
  // Success `outside_value` (default 0: a hand that lands off the image has missed what the
  // image shows, so it must not count as a success; aiming near the border is penalised for
  // the share of landings that fall off).
  kConstant,
  // Average over the landing points inside the map only, weights renormalised: for a map that
  // is a crop of a larger scene that continues beyond the border (the outside is unknown rather
  // than a failure). It judges a border pixel from fewer landings and never penalises it.
  kRenormalise,
};

struct ControlErrorOptions {
  double sigma = 0.0;  // standard deviation of the positioning error, pixels (>= 0, finite)
  // The Gaussian is cut at |dx|, |dy| <= radius = ceil(truncation * sigma) (a square window,
  // so that the 2-D kernel is the product of two 1-D ones) and renormalised to sum 1. At 4
  // sigma the mass cut off is 6e-5 per axis: smaller than any difference a map can resolve.
  double truncation = 4.0;  // > 0, finite
  BorderRule border = BorderRule::kConstant;
  double outside_value = 0.0;  // kConstant: the success of a landing outside the map (finite)
  std::uint64_t seed = 0;      // breaks ties among equal values (seeded_argmax)

  // The largest window radius (truncation * sigma) accepted: its normaliser sums every weight,
  // and a positioning error far wider than any image blurs it to a constant anyway.
  static constexpr double kMaxRadius = 1e7;

  void validate() const;  // std::invalid_argument naming the bad option
};

struct MapPoint {
  Index row = -1;
  Index col = -1;
  double mean = 0.0;      // the map's value there (predicted success when landing exactly)
  double expected = 0.0;  // the blurred value (expected success under the positioning error)
};

struct ControlErrorPoint {
  MapPoint plain;     // the argmax of the map (Fig. 12's triangle)
  MapPoint robust;    // the argmax of the blurred map (Fig. 12's asterisk)
  RowMatrix blurred;  // H x W: the map averaged over the positioning error
  Index radius = 0;   // the window's half-width in pixels
};

// The map averaged over a Gaussian positioning error (H x W, finite values; H, W >= 1): entry
// (y, x) is sum over (dy, dx) of g(dy) g(dx) map(y + dy, x + dx), g the normalised truncated
// 1-D Gaussian, landings outside the map handled by options.border. Computed as two 1-D passes.
// sigma = 0 returns the map unchanged.
RowMatrix blur_control_error(const Eigen::Ref<const RowMatrix>& mean_map,
                             const ControlErrorOptions& options);

// Both points over a map of predicted mean success (a pool laid out as an image, row-major:
// pool row y W + x is pixel (y, x), e.g. Eigen::Map<const RowMatrix>(mean.data(), H, W) of
// BetaPosterior::mean()). Any finite score map works the same way. sigma is in map pixels: for
// a pool sampled every K image pixels (features --stride K), pass the error in pixels over K.
// With sigma = 0 both are the plain argmax.
ControlErrorPoint control_error_aware_point(const Eigen::Ref<const RowMatrix>& mean_map,
                                            const ControlErrorOptions& options);

// ---------------------------------------------------------------------------------------------
// The point to send the hand to

// What the best point maximises over a grid of candidates:
//  - kMean: the posterior mean (the paper's rule, Sec. 6.3).
//  - kLower: the lower end of the equal-tailed credible interval of mass `level`. With few
//    trials the mean's argmax is often a candidate far from every trial, where the posterior is
//    the prior's, or one lucky neighbour's; its credible interval is wide there, so its lower
//    end is low, and the point goes where success is both likely and supported by trials.
//  - kRobust, kRobustLower: the mean or the lower end averaged over the hand's positioning error
//    (Fig. 12, blur_control_error).
// `object_only` restricts the choice to the candidates a segmentation marks as the object (the
// hand must touch something), when it marks any.
enum class BestScore { kMean, kLower, kRobust, kRobustLower };

struct BestPointOptions {
  BestScore score = BestScore::kLower;
  bool object_only = true;
  double level = 0.95;          // in (0, 1): predict's --level, whose default this is
  ControlErrorOptions control;  // kRobust*: sigma in grid cells; seed breaks ties for every rule

  void validate() const;  // std::invalid_argument naming the bad option
};

// Rule names: "mean", "lower", "robust", "robust-lower", each optionally with "+object"
// ("lower+object"). parse_best_rule sets score and object_only of `base` and keeps the rest;
// std::invalid_argument naming the accepted names otherwise.
std::string best_rule_name(const BestPointOptions& options);
BestPointOptions parse_best_rule(const std::string& name, BestPointOptions base = {});
// The names parse_best_rule accepts, the default first.
std::vector<std::string> best_rule_names();

struct BestPoint {
  Index candidate = -1;  // row-major in the grid
  double score = 0.0;    // the rule's score there
  bool on_object = false;
};

// The best candidate of a rows x cols grid (row-major, as an image pool's) of posteriors:
// the largest score among the allowed candidates, ties broken by options.control.seed
// (seeded_argmax). `object` holds 1 for the object's candidates and 0 elsewhere (rows x cols
// entries), or is empty: no segmentation, every candidate allowed.
BestPoint best_point(const BetaPosterior& posterior, Index rows, Index cols,
                     const std::vector<unsigned char>& object, const BestPointOptions& options);
// Every candidate's score under the rule, before the restriction to the object.
VectorXd best_point_scores(const BetaPosterior& posterior, Index rows, Index cols,
                           const BestPointOptions& options);

}  // namespace smoothbeta
