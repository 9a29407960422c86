#pragma once
// A controller learned in a world by the cross-entropy method (Rubinstein 1999; for policies,
// Mannor, Rubinstein & Gat 2003): a distribution over deterministic finite-state controllers —
// each node's action and, per observation, its next node, all independent categoricals — is
// sampled, every sample played in the world, and the distribution moved toward the best fifth.
// It needs only a simulator, so it learns where no table exists; the paper's snake expert is "a
// reasonable — but not optimal — controller ... designed using alternative policy-learning
// techniques on the action space of motor primitives".
#include <cstdint>

#include "runtime/fsc.hpp"
#include "runtime/world_simulator.hpp"

namespace ppi {

/// The search's settings.
struct CrossEntropySettings {
  int nodes = 4;          ///< controller nodes
  int iterations = 20;    ///< rounds of sampling and refitting
  int population = 40;    ///< controllers sampled per round
  double elite = 0.2;     ///< the fraction kept to refit
  double smoothing = 0.7; ///< new probabilities = smoothing × the elites' frequencies + the rest × the old
  int episodes = 2;       ///< episodes each controller is scored on (the same episodes for all in a round)
  int episode_cap = 50;   ///< steps per episode
  std::uint64_t seed = 1;

  /// Throws std::invalid_argument naming the first setting out of range.
  void validate() const;
};

/// What the search found: the best controller of the last round and its mean return there.
struct CrossEntropyResult {
  Fsc controller;
  double mean_return = 0;
  std::vector<double> elite_means;  ///< the elites' mean return per round (the search's progress)
};

/// Runs the search in `world`; deterministic given settings.seed.
CrossEntropyResult cross_entropy_search(const WorldSimulator& world, const CrossEntropySettings& settings);

}  // namespace ppi
