#pragma once
// A world of one's own for ppi, given as a simulator: a cart on a line drifting under noisy
// pushes, seen through a coarse, noisy position sensor. Its state is a real number, so no table
// describes it; the agent learns over its symbols (two actions, three observations, two rewards)
// exactly as over a table's. Copy this file pair to start a simulator (docs/simulators.md).
#include "engine/registry.hpp"
#include "runtime/world_simulator.hpp"

namespace drift {

/// The world's settings (the environment call's parameters).
struct DriftSettings {
  double push = 0.1;     ///< how far a push moves the cart
  double noise = 0.03;   ///< the standard deviation of each move
  double sensor = 0.1;   ///< the probability that the sensor reports a neighbouring zone
};

/// The cart at x ∈ [0, 1]: starts in [0, 0.2); `left` and `right` push it; the episode ends (its
/// task achieved) when x reaches 1, paying 10; every other step pays −1. The sensor reports the
/// zone of x ("near" below 1/3, "middle", "far" above 2/3), a neighbouring zone with probability
/// `sensor`.
class DriftWorld final : public ppi::WorldSimulator {
 public:
  DriftWorld(DriftSettings settings, bool task_ends_episode);
  const ppi::WorldSymbols& symbols() const override { return symbols_; }
  std::unique_ptr<ppi::WorldEpisode> reset(ppi::Rng& rng) const override;
  std::string episode_end() const override;

 private:
  DriftSettings settings_;
  bool task_ends_episode_;
  ppi::WorldSymbols symbols_;
};

/// Registers the environment `drift(push, noise, sensor)`.
void register_drift(ppi::Registry& registry);

}  // namespace drift
