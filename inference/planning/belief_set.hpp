#pragma once
// The belief set PBVI backs up (algorithms.md §5.2, CHOICE C6).
#include <Eigen/Core>
#include <vector>

#include "runtime/pomdp.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// A finite set of beliefs (each a probability vector of size S).
using BeliefSet = std::vector<Eigen::VectorXd>;

/// Parameters of the up-front belief expansion of CHOICE C6.
struct BeliefExpansionOptions {
  int max_beliefs = 500;         ///< stop once the set holds this many beliefs
  double min_distance = 0.05;    ///< a candidate joins only if its L1 distance to every member is ≥ this
  int max_stagnant_rounds = 100; ///< stop after this many consecutive rounds that added nothing
};

/// PBVI's stochastic farthest-successor expansion, run before any backup (CHOICE C6).
/// B starts as {b0}. One round visits every belief b that was in B when the round began; for each
/// action a it samples s ~ b, s' ~ T[a](s,·), o ~ O[a](s',·) and forms the exact successor b_{a,o};
/// the candidate farthest (L1) from the current B joins B when that distance is ≥ min_distance
/// (and > 0: never an exact duplicate)
/// (B grows during the round, so the members added are also min_distance apart; a round at most
/// doubles B). Stops at max_beliefs or after max_stagnant_rounds consecutive rounds without
/// growth (small models cannot supply max_beliefs distinct beliefs). Deterministic given `rng`.
/// Throws ppi::UsageError for max_beliefs < 1, a negative or non-finite min_distance, or
/// max_stagnant_rounds < 1.
BeliefSet expand_beliefs(const Pomdp& pomdp, const BeliefExpansionOptions& options, Rng& rng);

/// min over B of ||b - c||_1 (+infinity for an empty B).
double l1_distance_to_set(const BeliefSet& set, const Eigen::VectorXd& c);

}  // namespace ppi
