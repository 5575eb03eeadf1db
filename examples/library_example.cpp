// The library in a few lines, as in the README: learn where a toy grasp succeeds from single
// trials, look at the posterior, add a trial. Built and run by `make test` (example_test), so
// the README's code keeps compiling.
#include <cmath>
#include <iostream>
#include <random>

#include <smoothbeta/bandwidth.hpp>
#include <smoothbeta/model.hpp>

int main() {
  using smoothbeta::RowMatrix;
  const Eigen::Index n = 200, d = 2;
  // Feature 0 decides the outcome (success near 0.5); feature 1 is noise.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RowMatrix x(n, d);
  Eigen::VectorXd successes(n), failures(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    x(i, 0) = u(rng);
    x(i, 1) = u(rng);
    const double p = std::exp(-0.5 * std::pow((x(i, 0) - 0.5) / 0.15, 2));
    successes(i) = u(rng) < p ? 1.0 : 0.0;
    failures(i) = 1.0 - successes(i);
  }

  smoothbeta::SmoothedBeta model(x, successes, failures, Eigen::VectorXd::Ones(d));
  model.set_feature_names({"position", "noise"});
  const smoothbeta::BandwidthSummary fit = smoothbeta::learn_precision(model);  // Sec. 3.3
  std::cout << fit.full_report(model.feature_names());

  RowMatrix queries(3, d);
  queries << 0.1, 0.5, 0.5, 0.5, 0.9, 0.5;
  const smoothbeta::BetaPosterior p = model.posterior(queries);  // Eq. 7
  for (Eigen::Index q = 0; q < p.size(); ++q) {
    const smoothbeta::Interval ci = p.at(q).credible_interval(0.95);
    std::cout << "position " << queries(q, 0) << ": mean " << p.mean()(q) << ", 95% in ["
              << ci.lower << ", " << ci.upper << "]\n";
  }
  Eigen::VectorXd trial(d);
  trial << 0.5, 0.3;
  model.add(trial, 1.0, 0.0);  // a new trial; nothing is refitted
  std::cout << "after one more success at 0.5: mean " << model.posterior_at(trial).mean()
            << "\n";
  // The example is also a check: the middle must look better than the edges.
  return p.mean()(1) > p.mean()(0) && p.mean()(1) > p.mean()(2) ? 0 : 1;
}
