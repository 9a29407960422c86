#pragma once
// A controller the simulator can run: alpha-vector policies keep a belief, finite-state
// controllers keep a node. This is the one place ppi uses virtual dispatch for policies.
#include "runtime/rng.hpp"

namespace ppi {

/// A stateful policy: reset at the start of an episode, choose an action, absorb the outcome.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Starts an episode (back to b0, or to a start node drawn from `rng`).
  virtual void reset(Rng& rng) = 0;
  /// The action to take now; stochastic controllers draw from `rng`.
  virtual int act(Rng& rng) = 0;
  /// Tells the controller what happened after `action`.
  virtual void observe(int action, int observation, Rng& rng) = 0;
};

}  // namespace ppi
