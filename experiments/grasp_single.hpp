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
  // views, precisions learned by leave-one-out (Eq. 10); the active runs keep 3 / 151.
  int reference_trials = 500;
  int max_evaluations = 150;

  void validate() const;  // std::invalid_argument naming the bad option
};

// Writes into options.out_dir:
//   accumulated.csv       criterion,run,trial,view,row,col,outcome,successes (cumulative)
//   accumulated_mean.csv  criterion,trial,successes,successes_sd (over runs)
//   map_error.csv         criterion,run,high_error,low_error: mean absolute difference from the
//                         reference over the candidates where the reference is above / below 0.5
//   maps/reference.npy, maps/<criterion>.npy  the first view's predicted mean (run 0)
//   models/<criterion>.sbm  run 0's final model of each criterion, with the standardisation;
//                  model.sbm is the first criterion's
//   settings.csv
// and fig10.png if options.plots. The views are visited in turn, trial t on view t mod views.
void run_grasp_single(const ViewSet& views, GraspOracle& oracle,
                      const ExperimentOptions& options, const GraspSingleOptions& single = {});

}  // namespace smoothbeta::experiments
