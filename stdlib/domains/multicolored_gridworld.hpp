#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// What the colour half of an observation depends on.
enum class ColourMode {
  kCell,    ///< the colour of the square, ((x−1) + 2(y−1)) mod 4 (the paper's wording; default)
  kAction,  ///< the index of the action just taken (what Finale's generator actually emits)
  kRandom,  ///< a uniform colour at every step, independent of everything
};

/// The multicolored gridworld of Doshi-Velez et al. (NIPS 2010, §4 and Fig. 2 left): "26 states,
/// 4 colors, standard NSEW actions, and an 80% chance of a successful action", observations
/// = adjacent walls × colour of the square; the optimal policy goes east to the wall, then
/// south. Recovered from robotColoredGridWorld.m (shared/problems/domains.md §2).
/// 26 states / 4 actions / 64 observations at the default size, γ = 0.95.
///
/// Dynamics, rewards and start as gridworld() (grid_navigation.hpp) but without the obstacle:
/// +50 goal (size, size), −20 at (3,3), (2,4), (1,5), −1 elsewhere, start (1,1), absorbing
/// terminal `done` after the goal. Observation (deterministic except kRandom, next state):
/// 4·(wall code) + colour, named e.g. "walls-NW-c0".
/// Choices where the sources differ: 5×5 + terminal to reach the paper's 26 states (Finale's stored model
/// is 10×10; size = 10 rebuilds it plus the terminal); the colour rule (ColourMode, default
/// kCell, whose map gives all 4 colours and differs between 4-neighbours); the terminal state
/// emits what the goal cell would.
Pomdp multicolored_gridworld(int size = 5, ColourMode colours = ColourMode::kCell);

}  // namespace ppi::domains
