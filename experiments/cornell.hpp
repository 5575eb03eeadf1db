// `smoothbeta experiment cornell`: the grasping model judged on real photographs, the Cornell
// Grasping Dataset's RGB-D images with human-drawn grasp rectangles (cornell_data.hpp).
//
// Batch protocol: the images are split into folds by blocks of consecutive ids, so that the
// poses of one object (consecutive ids) mostly stay together and a test image mostly shows an
// object no training image shows. The folder does not say which ids show one object, so a
// block boundary can still split one.
// For each fold a model learns from the trials of the other folds' images (a success at every
// positive rectangle's centre, a failure at every negative one's, background failures) with its
// precisions chosen by leave-one-out (Eq. 10); on every test image it then names one best point
// per rule, and a point counts when it lies inside a positive rectangle and inside no negative
// one (the strict verdict). Beside the model's rules the table holds rules that learn nothing
// (the image centre, the mean position of the training grasps, the centroid of the object that
// depth and colour segment, a uniform draw on that object), three standard learners on the
// same features and trials (boosted trees, logistic regression, k nearest neighbours) and the
// upper bound: whether any candidate of the grid is a hit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "smoothbeta/bandwidth.hpp"

namespace smoothbeta::experiments {

struct CornellOptions {
  std::string data;  // a folder in the Cornell layout (read_cornell_folder)
  int first = 0;     // image ids in [first, last]
  int last = 1 << 30;
  int folds = 5;               // cross-validation folds
  int blocks = 0;              // blocks of consecutive ids; 0: 2 per fold
  int background = 5;          // background failures per training image
  double min_distance = 60.0;  // pixels from every rectangle centre
  int stride = 4;              // candidates every stride-th row and column
  double control_sigma = 8.0;  // pixels: the hand's positioning error of the robust rules
  double level = 0.95;         // mass of the credible interval whose lower end "lower" ranks by
  std::string feature_set = "paper";  // vision::FilterBankOptions::feature_set
  PriorMode prior = PriorMode::kFixed;
  bool learners = true;  // the boosted trees, logistic regression and k-NN rows
  // The active protocol (Table 2 on real images), after the batch one when epochs > 0.
  int epochs = 0;
  int relearn_every = 2;  // epochs between two searches of the precisions
  std::vector<std::string> criteria{"ei", "variance", "random"};

  void validate() const;  // std::invalid_argument naming the bad option
};

// Writes to options.out_dir: hits.csv (fold, image, rule, row, col, hit), summary.csv (rule,
// hits, images, rate, the standard error of the rate), ranking.csv (per test image, the share
// of positive-negative centre pairs the model's mean orders right), precisions.csv (per fold,
// the learned active features), settings.csv, maps/pcdNNNN_mean.npy (each test image's mean
// map on the candidate grid) and, with plots, panels.png (image, rectangles, map, points).
// With learners, the ceiling rows ("ceiling:...") are the same learners trained on the strict
// verdict at sampled candidates of the training images instead of the rectangles' centres:
// whether the features can see a grasp point at all, whatever learns from them.
// With epochs > 0 also active_learning.csv (per fold, criterion and epoch: the successes of the
// epoch's grasps), active_hits.csv (the default best point on every training and test image
// after learning) and active_summary.csv (their rates, and the successes during learning).
void run_cornell(const ExperimentOptions& options, const CornellOptions& cornell);

}  // namespace smoothbeta::experiments
