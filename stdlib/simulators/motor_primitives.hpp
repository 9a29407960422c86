#pragma once
// "16 motor primitives for the action space using a clustering technique on a near-optimal
// trajectory" (paper §4): k-means (dlib's, its centres seeded farthest-first, so no randomness) of
// a trajectory's actions, each a vector of desired joint angles.
#include <Eigen/Core>

#include <vector>

namespace ppi::simulators {

/// The primitives of a trajectory and how well they stand for its actions.
struct PrimitiveClustering {
  std::vector<Eigen::VectorXd> primitives;  ///< the k cluster centres
  std::vector<int> assignment;              ///< each action's primitive
  double rms_error = 0;                     ///< root mean square distance of an action to its primitive (radians)
  double rms_spread = 0;                    ///< ... to the actions' mean (the error of one primitive)
};

/// k-means of `actions` (all of one size) into `k` primitives. Throws std::invalid_argument when
/// there are fewer actions than k, or they differ in size.
PrimitiveClustering cluster_primitives(const std::vector<Eigen::VectorXd>& actions, int k);

}  // namespace ppi::simulators
