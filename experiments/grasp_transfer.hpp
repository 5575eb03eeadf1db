// Grasping novel objects from a model learned in batch (paper Sec. 6.3.2, Table 3, Figs. 11-12):
// about 550 trials over a set of training objects, precisions learned by leave-one-out from
// random starts (how many of the 151 features stay on, which, and do the starts agree?), then,
// on each novel object, grasps at the point of highest predicted mean and at the point that is
// best under the robot's positioning error (control.hpp), against the predicted success.
#pragma once

#include <string>
#include <vector>

#include "experiment.hpp"
#include "grasp_common.hpp"

namespace smoothbeta::experiments {

struct GraspTransferOptions {
  int trials = 550;  // batch trials, spread in turn over the training objects and their views
  int starts = 5;    // leave-one-out searches, each from its own random start
  // Each start draws every precision log-uniformly within this factor of the default start
  // 3 / 151 (standardised features).
  double start_spread = 10.0;
  int max_evaluations = 300;  // per start
  int stride = 2;
  double random_sigma = 0.15;    // the batch trials: the random baseline around the centre
  double control_sigma = 4.0;    // the positioning error, in image pixels (Fig. 12's asterisk)
  int test_trials = 5;           // grasps at each chosen point of each test object (Table 3)
  // What every start does with the prior (issue 15; BandwidthOptions::prior): the paper's fixed
  // Be(1, 1), or learned / adaptive with the precisions.
  PriorMode prior = PriorMode::kFixed;
  // The leave-one-out loss of every start and whether it is weighted by class
  // (BandwidthOptions::loss, balance_classes): the paper's is least squares, unweighted.
  Loss loss = Loss::kLeastSquares;
  bool balance_classes = false;
  // The adaptive prior's least strength (BandwidthOptions::strength_lower).
  double strength_lower = BandwidthOptions{}.strength_lower;

  void validate() const;  // std::invalid_argument naming the bad option
};

// Writes into options.out_dir:
//   trials.csv     trial,object,view,row,col,outcome: the batch trials, in the model's order
//                  (trial t on training object t mod n, at its view (t div n) mod its views)
//   starts.csv     start,loss,active,features: every leave-one-out start's result
//   prior.csv      (a learned or adaptive prior only) start,alpha0,beta0,count_weight,strength,
//                  regression_features,penalty: each start's prior (add_prior_row in
//                  grasp_common.hpp)
//   features.csv   feature,precision,starts_active: the winning precisions (non-zero only) and
//                  in how many starts each feature was active
//   table3.csv     object,view,point,row,col,predicted,expected,variance,successes,trials,true,
//                  view_max_true,object_max_true: point "best" (largest mean) and "robust"
//                  (largest mean under the error); "true" is the view's true probability at
//                  the point (nan without a map); view_max_true the largest true probability on
//                  the object's candidates of the test view (on every candidate where the folder
//                  has no segmentation with camera.object_body), object_max_true the same over
//                  all the object's views: below 0.5 the view, or the object, has no true grasp
//                  point, and no choice of point could succeed there
//   maps/<object>.npy  predicted mean on the test view's candidate grid (the test view: the
//                  object's first view with a true grasp point, else its first view)
//   model.sbm      the trained model at the best start's precisions (and prior), with the
//                  standardisation
//   settings.csv
// and, if options.plots, fig9.png (the training objects) and fig12.png. The model is fitted on
// the training objects (features standardised with the first training view's statistics,
// applied to every object).
void run_grasp_transfer(const std::vector<ViewSet>& training, const std::vector<ViewSet>& test,
                        GraspOracle& oracle, const ExperimentOptions& options,
                        const GraspTransferOptions& transfer = {});

}  // namespace smoothbeta::experiments
