// The one-dimensional example of paper Sec. 6.1: p(x) = (1 + sin(c x)) / 2 on [-1, 1], one
// Bernoulli outcome per query, queries chosen by each criterion of Table 1 from a fixed grid of
// candidates. Writes the numbers of Figs. 1, 2, 5 and 6 (see run_sine) and draws them.
#pragma once

#include <string>
#include <vector>

#include "experiment.hpp"

namespace smoothbeta::experiments {

struct SineOptions {
  // What ExperimentOptions::runs and queries mean when they are 0.
  static constexpr int kDefaultRuns = 20;
  static constexpr int kDefaultQueries = 200;
  // 2 pi: two whole periods on [-1, 1], so p has two peaks (p = 1 at x = -0.75 and 0.25) and
  // two troughs (p = 0 at -0.25 and 0.75). The paper does not give c.
  double c = 6.283185307179586;
  int grid = 201;  // candidate points (and the points the error is summed over), x_i evenly spaced
  // The kernel precision w of x (bandwidth 1 / sqrt(w) = 0.05 by default), used throughout
  // unless relearn_every > 0.
  double precision = 400.0;
  // > 0: learn w by the leave-one-out search (Eq. 10) every this many queries (the learner's
  // schedule, LearnerOptions::relearn_every; before the first search, `precision`).
  int relearn_every = 0;
  int figure_queries = 60;       // Fig. 5: the posterior after this many queries
  int figure_observations = 60;  // Fig. 1: random observations

  void validate() const;  // std::invalid_argument naming the bad option
};

// Default runs and queries: SineOptions::kDefaultRuns, kDefaultQueries. Files in options.out_dir:
//   fig1_observations.csv  x,outcome                 random observations of Fig. 1
//   fig1_posterior.csv     x,p_true,mean,mode,lower,upper    posterior from them (95% interval)
//   fig1_density.csv       x,p,density               posterior density on an (x, p) grid
//   fig2_criteria.csv      alpha,beta,<criterion>... each criterion over an (alpha, beta) grid
//   fig5_density.csv       criterion,x,p,density     run 0 after figure_queries queries (all
//                                                    of them in a shorter run)
//   fig5_queries.csv       criterion,order,x,outcome the queries of those runs
//   fig6_runs.csv          criterion,run,queries,sse_mean,sse_mode,precision   every run
//   fig6_error.csv         criterion,queries,sse_mean,sse_mean_sd,sse_mode,sse_mode_sd
//   summary.csv            criterion and the figures docs/RESULTS.md compares with the paper
//   settings.csv           name,value: the options used
// and fig1.png, fig2.png, fig5.png, fig6.png if options.plots.
void run_sine(const ExperimentOptions& options, const SineOptions& sine = {});

}  // namespace smoothbeta::experiments
