#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// The beach problem of Doshi-Velez et al. (NIPS 2010, §4: "the agent needed to track a beach
/// ball on a 2D grid", 100 states), recovered from Finale Doshi-Velez's beach.pomdp +
/// proc_beach.m = beach.mat (shared/problems/domains.md §4): 100 states / 5 actions /
/// 2 observations, γ = 0.95.
///
/// State S<i><j><d>: the ball's cell (i, j) ∈ 1..5² relative to the agent's view (i grows to
/// the right, j downwards) on a torus, and its heading d ∈ U, D, L, R; index
/// 4·(5(i−1) + (j−1)) + d. Actions aU aD aL aR move the agent one cell, aX stays. A step first
/// draws the new heading (kept with 0.925, each other one 0.025), then moves the ball one cell
/// along it and shifts the view by the agent's move: (i, j) += δ(d') − δ(a), wrapped mod 5.
/// Observation (next state, deterministic): B when the ball is centred, (3,3), else b.
/// Reward R(s, a) = 1 when the ball is centred, else 0. Start S33U.
/// No choices were needed; Finale's maxReward of 2 is never reached, so episodes run 50 steps.
Pomdp beach();

}  // namespace ppi::domains
