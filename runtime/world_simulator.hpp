#pragma once
// Worlds as the agent meets them: a generative model. reset(rng) starts an episode holding its
// hidden state; step(action, rng) gives (observation, reward, done). The agent, the experts and
// the protocol see only the symbols (discrete actions and observations, a finite set of rewards),
// so a world may keep any state inside (a table's state index, a physics engine's bodies).
// A tabular Pomdp is one such world (TabularWorld); a simulator written in C++ is another
// (registered as an environment entry's `simulator`, built in or from a plugin; docs/simulators.md).
#include <memory>
#include <string>
#include <vector>

#include "runtime/episode_end.hpp"
#include "runtime/pomdp.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// What the agent sees of a world: its symbols, the finite set of rewards a step can pay, the
/// discount, and how many hidden states it has when it is finite.
struct WorldSymbols {
  /// A table's symbols: its names, the distinct R(s, a), its discount and state count.
  static WorldSymbols of(const Pomdp& pomdp);
  std::vector<std::string> action_names;       ///< one per action (the agent's discrete actions)
  std::vector<std::string> observation_names;  ///< one per observation symbol
  /// Every reward a step can pay: the reward symbols the models learn over. A step paying any
  /// other value is an error of the simulator.
  std::vector<double> rewards;
  double discount = 0.95;
  /// The number of hidden states of a finite world (what `states = 0` settings size to); 0 when
  /// the world is not finite or the number is unknown.
  int num_states = 0;

  int num_actions() const { return static_cast<int>(action_names.size()); }
  int num_observations() const { return static_cast<int>(observation_names.size()); }
  /// Throws std::invalid_argument naming the first broken rule: at least one action, observation
  /// and reward; every reward finite; the discount in [0, 1]; num_states ≥ 0.
  void validate() const;
};

/// Points in the world's plane (metres, or its own units), for pictures of an episode.
using Polyline = std::vector<Eigen::Vector2d>;

/// What one step of a world gives.
struct WorldStep {
  int observation = 0;
  double reward = 0;
  bool done = false;  ///< the episode ends here (its task achieved, or the world's own end)
};

/// One episode of a world: its hidden state, advanced one action at a time.
class WorldEpisode {
 public:
  virtual ~WorldEpisode() = default;
  /// Applies `action` (0 ≤ action < num_actions), drawing any randomness from `rng`.
  virtual WorldStep step(int action, Rng& rng) = 0;
  /// The points of the world's moving part now, for pictures (a snake's segment centres, head
  /// first); empty when the world has no picture.
  virtual Polyline pose() const { return {}; }
};

/// A world given as a generative model. Implementations are immutable once built (one instance
/// serves every trial, in parallel): an episode's state lives in its WorldEpisode.
class WorldSimulator {
 public:
  virtual ~WorldSimulator() = default;
  virtual const WorldSymbols& symbols() const = 0;
  /// A new episode, its first hidden state drawn from `rng`.
  virtual std::unique_ptr<WorldEpisode> reset(Rng& rng) const = 0;
  /// When an episode ends before its step cap, in words ("on entering st", "when the head leaves
  /// the corridor").
  virtual std::string episode_end() const = 0;
  /// The world's tabular model when it has one (what a planning expert and the true model's
  /// reference plan in); nullptr for a world known only as a simulator.
  virtual const Pomdp* model() const { return nullptr; }
  /// The fixed lines of a picture of the world (a corridor's walls); empty when it has no picture
  /// (then no episode's pose is recorded).
  virtual std::vector<Polyline> scenery() const { return {}; }
};

/// A tabular Pomdp as a world: s_1 ~ b0, each step as Simulator draws it, ended by `end`.
class TabularWorld final : public WorldSimulator {
 public:
  /// Throws std::invalid_argument when the Pomdp is not valid (Pomdp::validate).
  TabularWorld(Pomdp pomdp, EpisodeEnd end);
  const WorldSymbols& symbols() const override { return symbols_; }
  std::unique_ptr<WorldEpisode> reset(Rng& rng) const override;
  std::string episode_end() const override { return end_.describe(pomdp_); }
  const Pomdp* model() const override { return &pomdp_; }

 private:
  Pomdp pomdp_;
  EpisodeEnd end_;
  WorldSymbols symbols_;
};

/// `values` sorted, each run of values within `tolerance` (relative, absolute below 1) kept once:
/// a world's reward set (a table's R(s, a) entries; the reward symbols the models learn over).
/// Throws std::invalid_argument for a value that is not finite.
std::vector<double> distinct_values(std::vector<double> values, double tolerance = 1e-9);

}  // namespace ppi
