#pragma once
// Steps a Pomdp forward with a caller-owned random stream.
#include "runtime/pomdp.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// What the world returns for one action (in the order r from s_t, then s', then o).
struct StepResult {
  int observation = 0;
  double reward = 0.0;
  int next_state = 0;
};

/// A sampled trajectory through a Pomdp. Holds a reference: the Pomdp must outlive it.
class Simulator {
 public:
  /// Starts at s_1 ~ b0 (one draw from `rng`).
  Simulator(const Pomdp& pomdp, Rng& rng);
  /// Starts at `state`, drawing nothing.
  Simulator(const Pomdp& pomdp, Rng& rng, int state) : pomdp_(pomdp), rng_(rng), state_(state) {}
  Simulator(Pomdp&&, Rng&) = delete;  // a temporary would dangle
  Simulator(Pomdp&&, Rng&, int) = delete;
  /// Draws s_1 ~ b0.
  void reset();
  /// Sets the hidden state directly (tests, expert rollouts from a known state).
  void set_state(int s) { state_ = s; }
  int state() const { return state_; }
  StepResult step(int action);

 private:
  const Pomdp& pomdp_;
  Rng& rng_;
  int state_ = 0;
};

}  // namespace ppi
