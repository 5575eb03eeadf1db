// Controller parameters learned with the object features (paper Sec. 6.2, Fig. 7): objects
// x = (x1, x2, x3) with x3 pure noise, one free action parameter rho, and a success probability
// that peaks at rho = atan(x1 / x2) and falls off as a Gaussian in rho. Each run starts from a
// few random trials and adds epochs of trials chosen by a criterion from random (x, rho)
// candidates; after every epoch the model acts on fresh objects with Eq. 14.
#pragma once

#include "experiment.hpp"

namespace smoothbeta::experiments {

struct ControllerOptions {
  // What ExperimentOptions::runs and queries mean when they are 0.
  static constexpr int kDefaultRuns = 10;
  static constexpr int kDefaultQueries = 200;
  int epoch = 10;             // trials per epoch (the paper: 10)
  int initial = 10;           // random trials every run starts from, the same for all criteria
  int pool = 1000;            // random (x, rho) candidates per epoch, a fixed pool for its trials
  int test_objects = 100;     // fresh objects acted on after each epoch (Eq. 14)
  int action_steps = 64;      // grid of rho over [0, pi/2] for Eq. 14
  int error_points = 2000;    // random (x, rho) where the prediction error is measured
  double peak = 0.9;          // success probability at rho = atan(x1 / x2)
  double width = 0.2;         // standard deviation of the Gaussian in rho (radians)
  // > 0: learn the precisions by leave-one-out (Eq. 10) every this many trials (the default:
  // after every epoch); 0: keep `precision` for all four features throughout.
  int relearn_every = 10;
  double precision = 25.0;  // before the first learning, or always if relearn_every = 0

  void validate() const;  // std::invalid_argument naming the bad option
};

// Default runs and queries: ControllerOptions::kDefaultRuns, kDefaultQueries (20 epochs of 10).
// Files in options.out_dir:
//   fig7_runs.csv       criterion,run,epoch,trials,successes,expected_successes,mse,w_x1..w_rho
//   fig7.csv            criterion,epoch,trials and the mean and standard deviation over runs of
//                       successes, expected_successes and mse
//   summary.csv         criterion and the figures docs/RESULTS.md compares with the paper
//   settings.csv        name,value
// and fig7.png if options.plots. successes: Bernoulli outcomes of acting on test_objects fresh
// objects with the rho of Eq. 14; expected_successes: the sum of their true probabilities (the
// same without the outcome noise); mse: mean squared error of the posterior mean against the
// true probability over error_points random (x, rho).
void run_controller(const ExperimentOptions& options, const ControllerOptions& controller = {});

}  // namespace smoothbeta::experiments
