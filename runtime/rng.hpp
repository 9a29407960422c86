#pragma once
// Seeded random streams. There is no global engine anywhere in ppi: every draw comes from an
// Rng derived from the user's seed and the coordinates of the work (trial, chain, ...), so the
// numbers do not depend on how work is scheduled across threads.
#include <boost/random/mersenne_twister.hpp>
#include <algorithm>
#include <cstdint>
#include <initializer_list>

namespace ppi {

/// The engine used for every random draw in ppi.
using Rng = boost::random::mt19937_64;

/// Stream derivation: an independent engine for (seed, path...), e.g. make_rng(seed, {trial, chain}).
/// Different paths give statistically independent streams (splitmix64 mixing of each coordinate).
Rng make_rng(std::uint64_t seed, std::initializer_list<std::uint64_t> path = {});

/// The 64-bit seed make_rng would feed the engine; exposed so children can derive further streams.
std::uint64_t derive_seed(std::uint64_t seed, std::initializer_list<std::uint64_t> path);

/// A uniform double in [0, 1).
double uniform01(Rng& rng);

/// A uniform index in [0, n), from one uniform01 draw (n ≥ 1).
inline int uniform_index(Rng& rng, int n) { return std::min(static_cast<int>(uniform01(rng) * n), n - 1); }

/// Draws an index from unnormalised non-negative weights (linear scan; fine for short vectors).
template <class Weights>
int sample_index(Rng& rng, const Weights& w, double total) {
  double u = uniform01(rng) * total;
  const int n = static_cast<int>(w.size());
  for (int i = 0; i < n; ++i) {
    u -= w[i];
    if (u < 0) return i;
  }
  for (int i = n - 1; i >= 0; --i)  // rounding put u past the end: take the last positive weight
    if (w[i] > 0) return i;
  return n - 1;
}

}  // namespace ppi
