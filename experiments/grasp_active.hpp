// Active learning of grasping points over the views of one object (paper Sec. 6.3.1, Table 2,
// Fig. 8). Every pixel of a view is a candidate, described by the 151 responses of the
// descriptor bank; the model starts from 4 failures on the background and 1 success; in each
// epoch every view is visited once and the one pixel the criterion picks is tried. At the end,
// for every view, the candidate of highest predicted mean is judged:
//  - a view with a grasp point (the folder's "graspable", i.e. its mask has a point) counts
//    under the strict verdict, Table 2's headline, only if that point is on the object
//    (segmentation == camera.object_body) and its true probability is at least 0.5; the older
//    verdict (the point is a mask point) is kept beside it;
//  - a view without one counts if the model predicts no candidate above 0.5.
// Beside the criteria, rules that learn nothing are scored the same way from the folder alone
// (grasp_baselines.hpp): the silhouette's centroid, the image centre, a point drawn uniformly on
// the silhouette, and the upper bound (the object's candidate of largest true probability).
// The first three always answer a point, so on views without a grasp point they score 0.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "grasp_common.hpp"
#include "smoothbeta/learner.hpp"

namespace smoothbeta::experiments {

// The seed streams of run_grasp_active (under stream_seed(seed, 1), seeds.hpp): what the k-th
// trial's selection, outcome and random pick draw from, the final tie-break and the uniform
// silhouette baseline's draws. Public so that a benchmark can replay a run exactly
// (bench/grasp_epoch_bench.cpp).
enum GraspActiveStream : std::uint64_t {
  kSelectStream = kLearnerSelectStream,
  kOutcomeStream,
  kRandomPickStream,
  kTieStream,
  kUniformSilhouetteStream  // baseline:uniform_silhouette's draw at view position v is draw v
};

struct GraspActiveOptions {
  std::vector<std::string> criteria{"ei", "variance", "random"};  // "random": see below
  int epochs = 24;  // each tries one pixel in every view (the paper: 24 x 21 = 504 trials)
  int stride = 2;   // candidates are every stride-th pixel in each direction
  // The paper's random baseline draws around the image centre, where the object is: a Gaussian
  // of this standard deviation, as a fraction of the image's width (x) and height (y).
  double random_sigma = 0.15;
  // Learn the precisions by leave-one-out (Eq. 10) after every this many epochs; 0 keeps the
  // initial precision default_precision(151) = 3 / 151 (standardised features) throughout.
  int relearn_every = 2;
  int max_evaluations = 150;  // of the leave-one-out search, per learning
  // What each learning does with the prior (issue 15; BandwidthOptions::prior): the paper's
  // fixed Be(1, 1), or learned / adaptive with the precisions (needs relearn_every > 0).
  PriorMode prior = PriorMode::kFixed;

  void validate() const;  // std::invalid_argument naming the bad option
};

// The learner of one criterion's run (before its bootstrap trials are told): relearning every
// g.relearn_every epochs of `views` trials each, the search limited to g.max_evaluations, the
// selections seeded from `run_seed` (kSelectStream is the learner's kLearnerSelectStream).
LearnerOptions grasp_active_learner_options(const GraspActiveOptions& g, std::size_t views,
                                            std::uint64_t run_seed);

// Table 2's row of one criterion or baseline (criterion "baseline:<rule>").
struct CriterionScore {
  std::string criterion;
  // graspable_correct: the older verdict (the best point is a mask point); graspable_strict:
  // the strict one (a true grasp point, p >= 0.5, on the object).
  int graspable_correct = 0, graspable_strict = 0, graspable_total = 0;
  int non_graspable_correct = 0, non_graspable_total = 0;
  // Of the graspable views counted correct, those whose best point is on the object itself
  // (known only where the folder has segmentation images and the object's body id).
  int graspable_on_object = 0;
  bool on_object_known = false;  // whether the folder says, for every graspable view
  // The mean true probability at the best point of the graspable views (nan without maps).
  double true_at_best_mean = NAN;
  // baseline:uniform_silhouette only: its expected strict score, the fraction of the object's
  // candidates that are true grasp points averaged over the graspable views (nan elsewhere).
  double expected_strict_fraction = NAN;
  int trials = 0;  // 0 for a baseline
};

// Writes into options.out_dir:
//   trials.csv     criterion,epoch,view,row,col,outcome,score (epoch 0: the 5 initial trials)
//   views.csv      criterion,view,graspable,best_row,best_col,best_mean,above_half,correct,
//                  on_object,true_probability,strict_correct: per entry (criteria, then the
//                  baselines) and view, the point chosen; best_mean is nan and above_half is
//                  1 (a point is claimed) or 0 (none) for a baseline; correct is the older
//                  verdict, strict_correct the strict one (on a view without a grasp point both
//                  say whether no point was claimed); on_object is 1/0, -1 where the folder
//                  does not say; true_probability is nan without a map
//   table2.csv     criterion,graspable_correct,graspable_total,non_graspable_correct,
//                  non_graspable_total,graspable_on_object,strict_correct,true_at_best_mean,
//                  expected_strict_fraction: strict_correct counts the graspable views (of
//                  graspable_total) under the strict verdict; true_at_best_mean is the mean true
//                  probability at the best point of the graspable views; the baselines follow
//                  the criteria as rows baseline:centroid, baseline:image_centre,
//                  baseline:uniform_silhouette (those two need every view's segmentation and
//                  object_body, else they are left out) and baseline:upper_bound
//   difficulty.csv view,graspable,grid_graspable,object_pixels,grasp_pixels,fraction,max_true:
//                  per view, the object's candidates and those that are true grasp points
//                  (p >= 0.5; -1 where the folder does not know the object), their fraction,
//                  whether any candidate is a true grasp point (it should agree with
//                  graspable; a warning says where not) and the largest true probability on the
//                  object; the last row, view "total", sums over the graspable views (graspable:
//                  their number; fraction: the pooled one)
//   precision.csv  criterion,epoch,active,features (names of the active features)
//   prior.csv      (a learned or adaptive prior only) criterion,epoch,alpha0,beta0,count_weight,
//                  strength,regression_features,penalty: what each learning chose
//                  (add_prior_row in grasp_common.hpp)
//   maps/<criterion>_view<i>.npy  the predicted mean on the candidate grid, float32
//   models/<criterion>.sbm  each criterion's final model, with the features' standardisation;
//                  model.sbm is the first criterion's (smoothbeta predict --image applies it)
//   settings.csv
// and, if options.plots, panels/view<i>.png (Fig. 8-style: image, true grasp points, each
// criterion's map with its points above 0.5 and its best point). Returns Table 2's rows: the
// criteria in order, then the baselines.
std::vector<CriterionScore> run_grasp_active(const ViewSet& views, GraspOracle& oracle,
                                             const ExperimentOptions& options,
                                             const GraspActiveOptions& grasp = {});

}  // namespace smoothbeta::experiments
