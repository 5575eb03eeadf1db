// Synthetic data shaped like the paper's grasping problem (Sec. 6.3.3): n = 550 trials with
// d = 151 filter responses, success depending on a few of them, and a 640 x 480 image of
// query pixels.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "smoothbeta/model.hpp"

namespace smoothbeta::bench {

inline RowMatrix uniform_matrix(Index rows, Index cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RowMatrix m(rows, cols);
  for (Index i = 0; i < rows; ++i)
    for (Index k = 0; k < cols; ++k) m(i, k) = u(rng);
  return m;
}

// Single Bernoulli trials whose success probability depends on the first `relevant` features.
inline SmoothedBeta grasp_like_model(Index n, Index d, Index relevant, std::uint64_t seed) {
  const RowMatrix x = uniform_matrix(n, d, seed);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VectorXd s(n), f(n);
  for (Index i = 0; i < n; ++i) {
    double z = 0.0;
    for (Index k = 0; k < relevant; ++k) z += std::sin(4.0 * x(i, k) + static_cast<double>(k));
    s(i) = u(rng) < 1.0 / (1.0 + std::exp(-1.5 * z)) ? 1.0 : 0.0;
    f(i) = 1.0 - s(i);
  }
  return SmoothedBeta(x, s, f, VectorXd::Ones(d));
}

}  // namespace smoothbeta::bench
