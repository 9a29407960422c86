#pragma once
// When an episode ends before its step cap: "each episode was capped at 50 iterations (though it
// could be shorter, if the task was achieved in fewer iterations)" (paper §4). The experiment's
// `episode_end` setting picks one of three rules (EpisodeEndRule); each built-in domain declares
// what its task and its resets are (stdlib/domains/builtin.hpp, builtin_episode_end), and a
// problem read from a file achieves its task on a step paying its largest reward.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "runtime/pomdp.hpp"

namespace ppi {

/// Which steps end an episode before its cap (the experiment's `episode_end` setting).
enum class EpisodeEndRule {
  task,   ///< the task is achieved: the domain's goal (tiger: the +10 open; a file: its largest reward)
  reset,  ///< the task is achieved or the problem resets without it (tiger: either open)
  cap,    ///< never: only the step cap
};

/// "task", "reset", "cap": the setting's words, in the enum's order.
const std::vector<std::string>& episode_end_rule_words();
/// The rule named by one of episode_end_rule_words() (throws std::invalid_argument otherwise).
EpisodeEndRule episode_end_rule_of(const std::string& word);

struct EpisodeEnd {
  std::vector<int> actions;      ///< the episode ends after any of these actions (tiger: opening a door)
  std::vector<int> states;       ///< ... on entering any of these states (rocksample: the exit)
  std::optional<double> reward;  ///< ... on a step paying exactly this reward (the reference simulator's maxReward rule)
  /// ... on entering state s by a step paying r (rocksample: st with +10, the exit east; entering st
  /// by an illegal move, −100, is not the task).
  std::vector<std::pair<int, double>> arrivals;

  bool empty() const { return actions.empty() && states.empty() && !reward && arrivals.empty(); }
  /// Does the step (action, the state it led to, its reward) end the episode?
  bool ends(int action, int next_state, double reward) const;
  /// "after open-left or open-right", "on entering st", "on a reward of 50", "on entering st with a
  /// reward of 10", "never (the step cap only)".
  std::string describe(const Pomdp& pomdp) const;

  /// The rule of the authors' test loop: a step paying the problem's largest reward R(s, a) ends it.
  static EpisodeEnd on_largest_reward(const Pomdp& pomdp);
};

}  // namespace ppi
