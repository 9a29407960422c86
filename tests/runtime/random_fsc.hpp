#pragma once
// Test-only random controllers: random points of the simplex and random stochastic FSCs in BPI
// form (η depends on the action), drawn from a given stream so that each test's draws are its own.
#include <Eigen/Core>
#include <cstdint>
#include <functional>

#include "runtime/fsc.hpp"
#include "runtime/rng.hpp"

namespace ppi::testing {

/// A random point of the n-simplex with every entry positive: floor + U(0, 1), normalised (one
/// draw an entry).
inline Eigen::VectorXd random_distribution(Rng& rng, int n, double floor = 0.05) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = floor + uniform01(rng);
  return v / v.sum();
}

/// A random point of the n-simplex with exact zeros: each entry is zero with probability
/// `zero_probability`, else 0.05 + U(0, 1) (two draws an entry, whatever the probability); an
/// all-zero draw puts its mass on one entry chosen at random.
inline Eigen::VectorXd random_distribution_with_zeros(Rng& rng, int n, double zero_probability) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform01(rng) < zero_probability ? 0.0 : 0.05 + uniform01(rng);
  if (v.sum() == 0) v[static_cast<Eigen::Index>(uniform01(rng) * n)] = 1;
  return v / v.sum();
}

/// Draws a distribution over n cells from the stream.
using DistributionDraw = std::function<Eigen::VectorXd(Rng&, int)>;

/// A random N-node controller for A actions and Z observations: ψ rows, then η rows (action by
/// action, observation by observation) drawn by `row`, the start distribution by `start`.
inline Fsc random_fsc(Rng& rng, int N, int A, int Z, const DistributionDraw& row, const DistributionDraw& start) {
  Fsc f(N, A, Z);
  for (int n = 0; n < N; ++n) f.psi().row(n) = row(rng, A).transpose();
  for (int a = 0; a < A; ++a)
    for (int o = 0; o < Z; ++o)
      for (int n = 0; n < N; ++n) f.eta(a, o).row(n) = row(rng, N).transpose();
  f.start() = start(rng, N);
  f.validate();
  return f;
}

/// A random controller with every entry positive (random_distribution with `floor`).
inline Fsc random_fsc(Rng& rng, int N, int A, int Z, double floor = 0.05) {
  const DistributionDraw draw = [floor](Rng& r, int n) { return random_distribution(r, n, floor); };
  return random_fsc(rng, N, A, Z, draw, draw);
}

/// A random controller from its own stream `seed` whose ψ and η entries are zero with
/// probability `zero_probability` (random_distribution_with_zeros; the start has no zeros).
inline Fsc random_fsc_with_zeros(std::uint64_t seed, int N, int A, int Z, double zero_probability) {
  Rng rng = make_rng(seed);
  return random_fsc(
      rng, N, A, Z, [zero_probability](Rng& r, int n) { return random_distribution_with_zeros(r, n, zero_probability); },
      [](Rng& r, int n) { return random_distribution_with_zeros(r, n, 0.0); });
}

}  // namespace ppi::testing
