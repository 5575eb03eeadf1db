// Active learning of grasping points over the views of one object (paper Sec. 6.3.1, Table 2,
// Fig. 8). Every pixel of a view is a candidate, described by the 151 responses of the
// descriptor bank; the model starts from 4 failures on the background and 1 success; in each
// epoch every view is visited once and the one pixel the criterion picks is tried. At the end,
// for every view: is the pixel of highest predicted mean a true grasp point (views with one),
// or does the model predict no point above 0.5 (views without)?
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "smoothbeta/learner.hpp"
#include "grasp_common.hpp"

namespace smoothbeta::experiments {

// The seed streams of run_grasp_active (under stream_seed(seed, 1), seeds.hpp): what the k-th
// trial's selection, outcome and random pick draw from, and the final tie-break. Public so that
// a benchmark can replay a run exactly (bench/grasp_epoch_bench.cpp).
enum GraspActiveStream : std::uint64_t {
  kSelectStream = kLearnerSelectStream,
  kOutcomeStream,
  kRandomPickStream,
  kTieStream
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

  void validate() const;  // std::invalid_argument naming the bad option
};

// The learner of one criterion's run (before its bootstrap trials are told): relearning every
// g.relearn_every epochs of `views` trials each, the search limited to g.max_evaluations, the
// selections seeded from `run_seed` (kSelectStream is the learner's kLearnerSelectStream).
LearnerOptions grasp_active_learner_options(const GraspActiveOptions& g, std::size_t views,
                                            std::uint64_t run_seed);

struct CriterionScore {
  std::string criterion;
  int graspable_correct = 0, graspable_total = 0;
  int non_graspable_correct = 0, non_graspable_total = 0;
  // Of the graspable views counted correct, those whose best point is on the object itself
  // (known only where the folder has segmentation images and the object's body id).
  int graspable_on_object = 0;
  bool on_object_known = false;  // whether the folder says, for every graspable view
  int trials = 0;
};

// Writes into options.out_dir:
//   trials.csv     criterion,epoch,view,row,col,outcome,score (epoch 0: the 5 initial trials)
//   views.csv      criterion,view,graspable,best_row,best_col,best_mean,above_half,correct,
//                  on_object (1/0; -1 where the folder does not say), true_probability (the
//                  view's true success probability at the best point; nan without a map)
//   table2.csv     criterion,graspable_correct,graspable_total,non_graspable_correct,
//                  non_graspable_total,graspable_on_object
//   precision.csv  criterion,epoch,active,features (names of the active features)
//   maps/<criterion>_view<i>.npy  the predicted mean on the candidate grid, float32
//   models/<criterion>.sbm  each criterion's final model, with the features' standardisation;
//                  model.sbm is the first criterion's (smoothbeta predict --image applies it)
//   settings.csv
// and, if options.plots, panels/view<i>.png (Fig. 8-style: image, true grasp points, each
// criterion's map with its points above 0.5 and its best point). Returns Table 2's counts.
std::vector<CriterionScore> run_grasp_active(const ViewSet& views, GraspOracle& oracle,
                                             const ExperimentOptions& options,
                                             const GraspActiveOptions& grasp = {});

}  // namespace smoothbeta::experiments
