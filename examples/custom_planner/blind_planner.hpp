#pragma once
// A planner and an expert of one's own for ppi. The planner: the blind policies' value function
// (Hauskrecht 1997). For each action a, the vector α_a solves α_a = R(·, a) + γ T_a α_a, the
// value of taking a forever whatever is observed; max_a bᵀα_a is a lower bound on the optimal
// value. Registered as `blind(...)`, it runs wherever a built-in planner does: in a spec's plan
// chain, as an expert's planner, and in `ppi solve --planner blind`. The expert, `repeat(...)`,
// demonstrates one action over and over (by default the best blind policy's).
#include "engine/expert.hpp"
#include "engine/registry.hpp"

namespace blind {

/// Adds the `blind` planner and the `repeat` expert to `registry`.
void register_blind_planner(ppi::Registry& registry);

}  // namespace blind
