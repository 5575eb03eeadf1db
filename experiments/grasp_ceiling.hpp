// The ceiling study of the simulated world: could any learner find the grasp points from the
// descriptor bank's features, given all the ground truth there is? Strong standard learners
// (learners.hpp) and the model itself are trained on the true verdict at many candidates of
// other views, not on a few trials, and name one point on each held-out view; the strict count
// is Table 2's (a true grasp point, p >= 0.5, on the object). A learner that scores well here
// but not from trials says "the learner does not find it"; a low ceiling says "the features
// cannot see it".
//
// Two protocols:
//  - one object (Table 2's setting): its views are split into folds (view i in fold i mod
//    folds); each fold's views are judged by learners trained on the other folds' views;
//  - novel objects (Table 3's): learners trained on every view of the training objects judge
//    each novel object's test view, the one grasp-transfer judges (its first view with a grasp
//    point, else its first view).
#pragma once

#include <string>
#include <vector>

#include "experiment.hpp"
#include "grasp_common.hpp"

namespace smoothbeta::experiments {

struct GraspCeilingOptions {
  int folds = 7;   // one object: with 21 views each is judged from 18 of the other 20
  int stride = 2;  // candidates every stride-th pixel, as Table 2's
  // The training examples of each view: up to per_view of its true grasp points, as many of its
  // other object candidates (the renderer's segmentation, where the folder has it) and half as
  // many off the object, drawn from the seed, so that every view counts alike.
  int per_view = 200;
  // The model's trials: at most this many of those examples, drawn from the seed, so that its
  // exact leave-one-out search (Eq. 10) stays within a minute per fold; 0 leaves the model out.
  int model_trials = 1500;
  int max_evaluations = 150;   // of that search
  double control_sigma = 4.0;  // pixels: the robust rule's positioning error (grasp-transfer's)

  void validate() const;  // std::invalid_argument naming the bad option
};

// One judged point: a learner's or rule's choice on one held-out view.
struct CeilingScore {
  std::string rule;     // "knn+object", "model:lower+object", "baseline:centroid", ...
  double strict = 0.0;  // strict hits over the graspable held-out views (uniform: expected)
  int graspable = 0;    // graspable held-out views
};

// Writes into options.out_dir:
//   choices.csv   fold,object,view,graspable,rule,row,col,true,strict: every rule's point on
//                 every held-out view ("true": the true probability there; "strict" is 1 for a
//                 true grasp point on the object, 0 otherwise, and the expected value for
//                 baseline:uniform_silhouette)
//   training.csv  fold,examples,grasp_points,model_trials,model_active: what each fold learned
//                 from
//   ceiling.csv   rule,strict,graspable,rate,standard_error over the graspable held-out views
//   settings.csv
// The rules: each learner's largest score on what vision::segment_object calls the object
// ("<learner>+object"; every candidate where it finds none); the model's best-point rules
// mean+object, lower+object and robust+object ("model:..."); and beside them the rules that
// learn nothing (grasp_baselines.hpp: upper_bound, and where the folder knows the object's
// pixels centroid and uniform_silhouette). The features
// are standardised with the first training view's statistics.
std::vector<CeilingScore> run_grasp_ceiling(const ViewSet& views, const ExperimentOptions& options,
                                            const GraspCeilingOptions& ceiling = {});
std::vector<CeilingScore> run_grasp_ceiling(const std::vector<ViewSet>& training,
                                            const std::vector<ViewSet>& test,
                                            const ExperimentOptions& options,
                                            const GraspCeilingOptions& ceiling = {});

}  // namespace smoothbeta::experiments
