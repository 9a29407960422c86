#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// The adapted follow problem of Doshi-Velez et al. (NIPS 2010, §4, 26 states), after Ross,
/// Chaib-draa & Pineau (NIPS 2007), recovered from Finale Doshi-Velez's make_follow.m /
/// follow.mat (shared/problems/domains.md §3): 26 states / 5 actions / 6 observations, γ = 0.95.
///
/// The state is the person's offset from the robot on a 5×5 window, cells (x, y), x, y ∈ 1..5
/// (state (x−1) + 5(y−1), names x1y1 … x5y5; the centre x3y3 means "on the person"), plus
/// `lost`. Actions none, N (y−1), S (y+1), E (x+1), W (x−1). A step adds the action's
/// displacement and then a person move drawn from none 0.3, N 0.4, S 0.2, E 0.05, W 0.05 (same
/// displacement table); only the final cell is bounds-checked, and leaving the window is
/// `lost`, from which every action returns to the start cell. Observations (next state):
/// same / N / S / E / W with probability 0.8 — "same" at the centre, else the larger axis of
/// the offset (ties to E/W): W if x < 3, E if x > 3, N if y < 3, S if y > 3 — and "out" with
/// 0.2; "out" surely when lost. Rewards R(s, a): +10 at the centre, 0 on the inner ring, −1 on
/// the border, −20 when lost. Start: cell (1,1) (a corner) with probability 1.
/// Choices where the sources differ: the .mat values (+10 centre, corner start) over the .m generator's
/// +1; one person (Ross's original follows one of two). Episodes: at most 50 steps, end on +10.
Pomdp follow();

}  // namespace ppi::domains
