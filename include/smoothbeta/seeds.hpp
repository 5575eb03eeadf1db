// Seed streams: every random choice of smoothbeta (Thompson draws, tie-breaks, the learner's
// selections, the experiments' outcomes) is a value of a stream derived from one user seed.
//
// A point's draw must not depend on which thread handled it or on how many draws came before,
// so stream i of seed s is a fixed function of (s, i), not the i-th output of a generator. These
// functions are public because reproducible runs are a promise to users: the same seed gives the
// same run in every later version, and a user can replay or extend one.
#pragma once

#include <cstdint>

namespace smoothbeta {

// The finaliser of SplitMix64 (Steele, Lea & Flood 2014): a bijection of 64-bit words whose
// outputs for consecutive inputs are independent enough to seed generators.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The seed of stream `index` under `seed`: different seeds give unrelated streams, and streams
// nest (stream_seed(stream_seed(s, a), b) is stream b of stream a).
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t index) {
  return mix64(mix64(seed) ^ index);
}

// Draw `index` of stream `seed` as a uniform double in [0, 1) (53 random bits).
constexpr double uniform01(std::uint64_t seed, std::uint64_t index) {
  return static_cast<double>(stream_seed(seed, index) >> 11) * 0x1.0p-53;
}

}  // namespace smoothbeta
