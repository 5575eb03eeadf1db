// Private to the library: independent random streams from one user seed.
//
// A pool of m points needs m draws (Thompson sampling) or m tie-breaking keys, and they must not
// depend on how the points are split among threads. Each point i therefore gets its own value
// derived from (seed, i) by a fixed mixing function rather than a shared sequential generator.
#pragma once

#include <cstdint>

namespace smoothbeta::internal {

// The finaliser of SplitMix64 (Steele, Lea & Flood 2014): a bijection of 64-bit words whose
// outputs for consecutive inputs are statistically independent enough to seed generators.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The value of stream `index` under `seed`: different seeds give unrelated streams.
inline std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t index) {
  return mix64(mix64(seed) ^ index);
}

}  // namespace smoothbeta::internal
