#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// Which of the two readings of the paper's "adapted gridworld" to build.
enum class GridworldVariant {
  kTerminal26,  ///< 25 cells + an absorbing terminal state: the paper's 26 states (default)
  kMatlab25,    ///< 25 cells, non-absorbing goal: bit-for-bit Finale's gridworld.mat
};

/// The adapted gridworld of Doshi-Velez et al. (NIPS 2010, §4 "Tests on Standard Problems",
/// 26 states), recovered from Finale Doshi-Velez's robotGridWorld.m / gridworld.mat
/// (shared/problems/domains.md §1): 26 states / 4 actions / 16 observations, γ = 0.95.
///
/// 5×5 cells (x east, y south, state (x−1) + 5(y−1), names x1y1 … x5y5), with an obstacle at
/// (2,2) that is a state but never entered. Actions east, west, south, north: the move succeeds
/// with probability 0.8 and slips to each perpendicular side with 0.1; moving into a wall or the
/// obstacle stays. Observations (deterministic, next state): the adjacent walls,
/// 1·S + 2·N + 4·E + 8·W blocked (see grid_navigation.hpp). Rewards R(s, a): +50 in the goal
/// (5,5), −20 in the bad cells (3,3), (2,4), (1,5), −1 elsewhere. Start (1,1).
/// Choices where the sources differ: the 26th state is an absorbing terminal `done` that every action in
/// the goal reaches (paying +50), with reward 0 and the goal's wall code as its observation;
/// for episodes that end on the +50 this equals the 25-state .mat. Goal reward 50 (the .mat)
/// rather than 10 (the .m generator). Episodes in the paper: at most 50 steps, end on +50.
Pomdp gridworld(GridworldVariant variant = GridworldVariant::kTerminal26);

}  // namespace ppi::domains
