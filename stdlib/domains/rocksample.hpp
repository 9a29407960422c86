#pragma once
#include <utility>
#include <vector>

#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// Where the rocks are, where the robot starts and how fast the sensor fades.
struct RockSampleLayout {
  int n = 4;
  std::pair<int, int> start;               ///< robot cell (x, y)
  std::vector<std::pair<int, int>> rocks;  ///< k distinct cells
  double sensor_decay = 1.0;               ///< efficiency η = exp(−sensor_decay · distance)
};

/// The layout rocksample(n, k) uses.
/// * Trey Smith's published instances keep his layouts (zmdp gen_RockSample_* scripts):
///   (4,4) start (0,2), rocks (3,1) (2,1) (1,3) (1,0), η = exp(−d);
///   (5,5) start (0,2), rocks (2,4) (0,4) (3,3) (2,2) (4,1), half-efficiency distance 4;
///   (5,7) start (0,2), rocks (1,0) (2,1) (1,2) (2,2) (4,2) (0,3) (3,4), half-efficiency 20;
///   (7,8) start (0,3), rocks (2,0) (0,1) (3,1) (6,3) (2,4) (3,4) (5,5) (1,6), half-efficiency 20;
///   (10,10) start (0,5), rocks (0,3) (0,7) (1,8) (3,3) (3,8) (4,3) (5,8) (6,1) (9,3) (9,9),
///   half-efficiency 20 (η = 2^(−d/20)).
/// * Chosen for every other (n, k): start (0, ⌊n/2⌋) as in all of Smith's instances;
///   half-efficiency distance 20 as in his later ones; rock i is the i-th cell drawn by a
///   partial Fisher–Yates shuffle of the cells other than the start (listed x-major:
///   index x·n + y), driven by std::mt19937 seeded with n — element j is swapped with element
///   j + (engine() mod (cells − j)). std::mt19937's output is fixed by the C++ standard, so the
///   layout is the same everywhere, and rocksample(n, k) ⊂ rocksample(n, k+1).
/// Throws std::invalid_argument unless n >= 2 and 0 <= k < n².
RockSampleLayout rocksample_layout(int n, int k);

/// RockSample[n,k] (Smith & Simmons, "Heuristic search value iteration for POMDPs", UAI 2004),
/// with the exact rules of Smith's generator (zmdp gen_RockSample_4_4; reference-values.md §3a):
/// n²·2^k + 1 states / 5 + k actions / 2 observations, γ = 0.95.
///
/// State s<x><y><r_0…r_{k−1}> (rock bits, 1 = good; index (x·n + y)·2^k + Σ r_i·2^(k−1−i))
/// plus the terminal `st`. Actions amn ame ams amw (deterministic moves, north = +y),
/// ac0 … ac(k−1) (check a rock, reward 0), as (sample). Moving off the east edge pays +10 and
/// ends in `st`; moving off another edge or sampling where there is no rock costs −100 and also
/// ends in `st` (Smith's "illegal action" convention); sampling a rock pays +10 if it is good and
/// −10 if bad, and makes it bad. `st` is absorbing with reward 0. Observation ogood after every
/// non-check action; check i reports the true value of rock i with probability (1 + η)/2,
/// η = exp(−decay · Euclidean distance). Those two probabilities are rounded to 6 decimals as
/// Smith's generator printed them (printed_6_decimals), so rocksample(4,4) equals
/// RockSample_4_4.pomdp exactly. b0: robot at the start cell, rocks independently good with 1/2.
/// Names beyond n = 10 put '_' between x, y and the rock bits so they stay unambiguous.
/// What the exit east pays (the task; builtin_episode_end's rule).
inline constexpr double kRockSampleExitReward = 10.0;

Pomdp rocksample(int n = 4, int k = 4);
Pomdp rocksample(const RockSampleLayout& layout);

}  // namespace ppi::domains
