#pragma once
// "A near-optimal trajectory produced by a rapidly-exploring random tree (RRT)" (paper §4): OMPL's
// kinodynamic RRT over the snake, the Box2D snake its state propagator. The tree grows in the
// snake's physical state (snake_body.hpp's 60 numbers), its nearest neighbours measured by where
// the head is, so that its Voronoi bias spreads the tree along the corridor; a control is a vector
// of desired joint angles held one control period. Deterministic given the seed: the search runs
// a fixed number of iterations, not for a time.
#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "stdlib/simulators/snake.hpp"

namespace ppi::simulators {

/// How the tree is grown.
struct RrtSettings {
  long iterations = 20000;   ///< tree expansions
  int steps = 50;            ///< the trajectory's length in control periods (an episode's cap)
  int tries = 8;             ///< controls tried per expansion, the one ending nearest the sample kept
  double wave_amplitude = 0.8;  ///< the first joint's new angle is drawn within ± this (radians)
  double wave_noise = 0.05;     ///< the noise on the angles carried down the body (radians)
  double time_scale = 0.1;      ///< metres a control period counts as in the nearest-neighbour distance
  std::uint32_t seed = 1;    ///< OMPL's random seed
};

/// A trajectory of the snake: the desired joint angles of each control period, the head's
/// progress along the corridor after each, and the progress it reached.
struct SnakeTrajectory {
  std::vector<Eigen::VectorXd> actions;
  std::vector<double> progress;
  double total = 0;  ///< metres along the corridor from the start pose
};

/// The trajectory from the world's start pose (heading jitter 0) whose end has the most
/// progress among the tree's nodes at most `steps` controls deep. Throws std::invalid_argument for
/// impossible settings.
SnakeTrajectory rrt_trajectory(const SnakeWorldSettings& world, const RrtSettings& settings);

/// Replays `actions` from the world's start pose (heading jitter 0): the head's progress after
/// each.
std::vector<double> replay(const SnakeWorldSettings& world, const std::vector<Eigen::VectorXd>& actions);

}  // namespace ppi::simulators
