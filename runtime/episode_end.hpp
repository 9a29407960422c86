#pragma once
// When an episode ends before its step cap: "each episode was capped at 50 iterations (though it
// could be shorter, if the task was achieved in fewer iterations)" (paper §4). Each built-in
// domain declares its rule (stdlib/domains/builtin.hpp, builtin_episode_end); a problem read from
// a file has none and runs to the cap.
#include <optional>
#include <string>
#include <vector>

#include "runtime/pomdp.hpp"

namespace ppi {

struct EpisodeEnd {
  std::vector<int> actions;      ///< the episode ends after any of these actions (tiger: opening a door)
  std::vector<int> states;       ///< ... on entering any of these states (rocksample: the exit)
  std::optional<double> reward;  ///< ... on a step paying exactly this reward (the reference simulator's maxReward rule)

  bool empty() const { return actions.empty() && states.empty() && !reward; }
  /// Does the step (action, the state it led to, its reward) end the episode?
  bool ends(int action, int next_state, double reward) const;
  /// "after open-left or open-right", "on entering st", "on a reward of 50", "never (the step cap only)".
  std::string describe(const Pomdp& pomdp) const;
};

}  // namespace ppi
