#pragma once
// Policy evaluation by simulation.
#include "runtime/policy.hpp"
#include "runtime/pomdp.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// Mean of per-episode returns with a normal-approximation 95% confidence half-width.
struct SimulatedReturn {
  double mean = 0.0;
  double ci95 = 0.0;       ///< half-width: mean ± ci95
  double undiscounted_mean = 0.0;
  int episodes = 0;
  int steps = 0;           ///< steps per episode (the horizon)
};

/// Runs `episodes` episodes of `steps` steps each from s ~ b0 and returns the discounted return
/// Σ_t γ^t r_t (the value the planners estimate) and the undiscounted sum.
/// Episode e uses the stream derived from (seed, e), so results do not depend on threading.
SimulatedReturn simulate_return(const Pomdp& pomdp, Controller& controller, int episodes, int steps,
                                std::uint64_t seed);

}  // namespace ppi
