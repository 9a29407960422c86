#pragma once
// The greedy choice among action scores, shared by acting and by the expert-action likelihood:
// actions whose score is within a relative 1e-9 of the best are tied (scores from different
// alpha vectors or controller nodes that agree up to rounding), and a tie is broken uniformly at
// random, so no action is preferred only for its index.
#include <Eigen/Core>

#include "runtime/rng.hpp"

namespace ppi {

/// Whether score q[a] is tied with the best of q.
bool is_greedy(const Eigen::VectorXd& q, int a);
/// How many actions are tied with the best.
int greedy_count(const Eigen::VectorXd& q);
/// An action tied with the best, each with probability 1/greedy_count(q); draws from `rng` only
/// when there is a tie. q must not be empty.
int greedy_action(const Eigen::VectorXd& q, Rng& rng);

}  // namespace ppi
