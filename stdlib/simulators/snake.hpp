#pragma once
// The paper's snake (§4, Fig. 2 right) as a world the agent learns: the Box2D snake of
// snake_body.hpp in a twisty corridor, acting through motor primitives (each a vector of desired
// joint angles, held for one control period), seeing a few discrete facts about its head, and
// rewarded by its progress along the corridor's centre line. Its 6-numbers-per-segment physical
// state stays inside the simulator. docs/simulators.md describes the choices.
#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "runtime/world_simulator.hpp"
#include "stdlib/simulators/corridor.hpp"
#include "stdlib/simulators/snake_body.hpp"

namespace ppi::simulators {

/// The motor primitives of a travelling (serpenoid) wave: primitive k sets joint j to
/// amplitude · sin(2π k / count − 2π waves j / joints), so stepping through them in order sends a
/// wave from head to tail, which moves the snake forward.
std::vector<Eigen::VectorXd> serpenoid_primitives(int joints, int count, double amplitude, double waves);

/// The snake world's settings (the `snake` environment's parameters).
struct SnakeWorldSettings {
  SnakeSettings body;
  int turns = 3;            ///< the corridor's right-angle turns (alternately left and right)
  double piece = 4;         ///< metres of each straight piece
  double width = 1;         ///< metres between the walls
  double start = 2.2;       ///< where the head starts, metres along the corridor (the body lies behind it)
  double start_jitter = 0.1;///< the starting heading is drawn uniformly within ± this (radians)
  double heading_bin = 0.4; ///< |head's angle to the corridor| above this reads as turned (radians)
  double wall_ahead = 0.5;  ///< a wall closer than this ahead of the head reads as a wall (metres)
  double reward_step = 5;   ///< the reward is the step's progress in centimetres, rounded to a multiple of this
  double reward_low = -10, reward_high = 25;  ///< ... and clamped to this range
  std::vector<Eigen::VectorXd> primitives;    ///< the agent's actions: desired joint angles

  /// Throws std::invalid_argument naming the first setting out of range.
  void validate() const;
  /// The corridor these settings describe.
  Corridor corridor() const { return Corridor::twisty(turns, piece, width); }
};

/// The snake in its corridor as a world. Observations: the head's heading relative to the
/// corridor's direction at the head (turned left, straight, turned right) × what is ahead of it
/// (clear; a wall, with more room to its left; a wall, with more room to its right): 9 symbols.
/// Reward: the step's progress of the head along the centre line, in centimetres, rounded and
/// clamped as the settings say. The task is achieved (the episode ends) when the head is within
/// half a metre of the corridor's end.
class SnakeWorld final : public WorldSimulator {
 public:
  SnakeWorld(SnakeWorldSettings settings, bool task_ends_episode);
  const WorldSymbols& symbols() const override { return symbols_; }
  std::unique_ptr<WorldEpisode> reset(Rng& rng) const override;
  std::string episode_end() const override;
  /// The corridor's walls.
  std::vector<Polyline> scenery() const override { return corridor_.walls(); }

  const SnakeWorldSettings& settings() const { return settings_; }
  const Corridor& corridor() const { return corridor_; }
  /// The observation symbol of a snake's head where it is now.
  int observe(const SnakeBody& body) const;
  /// The reward of a step that moved the head `progress` metres along the corridor.
  double reward_of(double progress) const;

 private:
  SnakeWorldSettings settings_;
  bool task_ends_episode_;
  Corridor corridor_;
  WorldSymbols symbols_;
};

/// The snake episode's body, for pictures and planners that read the physical state (an episode
/// of a SnakeWorld is one).
class SnakeEpisode : public WorldEpisode {
 public:
  virtual const SnakeBody& body() const = 0;
  /// The segments' centres, head first.
  Polyline pose() const override { return body().centres(); }
};

}  // namespace ppi::simulators
