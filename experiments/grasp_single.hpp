// Active learning on one object (paper Sec. 6.3.2, Fig. 10): a robot shown the same object again
// and again tries, each time, the pixel a criterion picks. After a few grasps, how do the
// criteria's maps compare with a reference learned in batch from many trials, and how many
// grasps succeeded along the way (the "accumulated reward")?
#pragma once

#include <string>
#include <vector>

#include "experiment.hpp"
#include "grasp_common.hpp"

namespace smoothbeta::experiments {

struct GraspSingleOptions {
  std::vector<std::string> criteria{"ei", "random"};
  int trials = 20;  // actively chosen grasps after the bootstrap (the paper: 20)
  int runs = 10;    // repetitions with independent draws; accumulated successes are averaged
  int stride = 2;
  double random_sigma = 0.15;  // the random baseline around the image centre (grasp_common)
  // The batch reference of Fig. 10 (top): this many random trials (the same baseline) over the
  // views, then the precisions learned once by leave-one-out (Eq. 10) from all of them.
  int reference_trials = 500;
  int max_evaluations = 150;  // of every leave-one-out search, the reference's and the runs'
  // The active runs learn their precisions by the same search after every this many grasps
  // (counted after the bootstrap) and once more after the last grasp if that one did not, so
  // that each final map, like the reference's, comes from precisions learned on its own trials.
  // 5: four searches in the paper's 20 grasps, so that the later grasps are chosen with
  // precisions learned from the earlier ones, at little cost (a search over some 25 trials is
  // quick beside the reference's over 505). 0 keeps 3 / 151 throughout.
  int relearn_every = 5;
  // What every learning, the reference's and the runs', does with the prior (issue 15;
  // BandwidthOptions::prior): the paper's fixed Be(1, 1), or learned / adaptive with the
  // precisions (the runs then need relearn_every > 0).
  PriorMode prior = PriorMode::kFixed;

  void validate() const;  // std::invalid_argument naming the bad option
};

// Writes into options.out_dir:
//   accumulated.csv       criterion,run,trial,view,row,col,outcome,successes (cumulative)
//   accumulated_mean.csv  criterion,trial,successes,successes_sd (over runs)
//   map_error.csv         criterion,run,high_error,low_error,object_error_true,
//                         table_error_true,object_error_reference,table_error_reference,
//                         active: on the compared view's candidates, the mean absolute difference
//                         of the run's final map from the reference where the reference is
//                         above / below 0.5 (high, low); then split by region (segmentation),
//                         on the object's candidates (camera.object_body) and on the others
//                         where something is seen (the table; segmentation >= 0), against the
//                         true probability map and against the reference (nan where the folder
//                         has no segmentation or no map); and the features active at the end
//   maps/reference.npy, maps/<criterion>.npy  the compared view's predicted mean (run 0)
//   models/<criterion>.sbm  run 0's final model of each criterion, with the standardisation;
//                  model.sbm is the first criterion's
//   settings.csv          also map_view, the compared view's index (the first view with a
//                         grasp point, else view 0), and the reference's own errors against
//                         the true map on the object and on the table
//                         (reference_object_error_true, ..._table_...)
// and fig10.png if options.plots. The views are visited in turn, trial t on view t mod views.
void run_grasp_single(const ViewSet& views, GraspOracle& oracle,
                      const ExperimentOptions& options, const GraspSingleOptions& single = {});

}  // namespace smoothbeta::experiments
