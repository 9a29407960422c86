#include "runtime/episode_end.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <stdexcept>

namespace ppi {
namespace {

std::string names(const std::vector<int>& ids, const std::vector<std::string>& table) {
  std::string out;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const auto id = static_cast<std::size_t>(ids[i]);
    out += fmt::format("{}{}", i == 0 ? "" : i + 1 == ids.size() ? " or " : ", ", id < table.size() ? table[id] : std::to_string(ids[i]));
  }
  return out;
}

}  // namespace

const std::vector<std::string>& episode_end_rule_words() {
  static const std::vector<std::string> words{"task", "reset", "cap"};
  return words;
}

EpisodeEndRule episode_end_rule_of(const std::string& word) {
  const auto& words = episode_end_rule_words();
  const auto it = std::find(words.begin(), words.end(), word);
  if (it == words.end()) throw std::invalid_argument(fmt::format("unknown episode end rule '{}'", word));
  return static_cast<EpisodeEndRule>(it - words.begin());
}

EpisodeEnd EpisodeEnd::on_largest_reward(const Pomdp& pomdp) {
  EpisodeEnd end;
  if (pomdp.R.size() > 0) end.reward = pomdp.R.maxCoeff();
  return end;
}

bool EpisodeEnd::ends(int action, int next_state, double r) const {
  if (std::find(actions.begin(), actions.end(), action) != actions.end()) return true;
  if (std::find(states.begin(), states.end(), next_state) != states.end()) return true;
  const auto pays = [r](double v) { return std::abs(r - v) <= 1e-9 * std::max(1.0, std::abs(v)); };
  if (reward && pays(*reward)) return true;
  return std::any_of(arrivals.begin(), arrivals.end(), [&](const auto& a) { return a.first == next_state && pays(a.second); });
}

std::string EpisodeEnd::describe(const Pomdp& pomdp) const {
  std::vector<std::string> parts;
  if (!actions.empty()) parts.push_back("after " + names(actions, pomdp.action_names));
  if (!states.empty()) {
    parts.push_back(states.size() <= 4 ? "on entering " + names(states, pomdp.state_names)
                                       : fmt::format("on entering one of {} goal states", states.size()));
  }
  if (reward) parts.push_back(fmt::format("on a reward of {}", *reward));
  for (const auto& [state, r] : arrivals)
    parts.push_back(fmt::format("on entering {} with a reward of {}", names({state}, pomdp.state_names), r));
  if (parts.empty()) return "never (the step cap only)";
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? "; or " : "") + parts[i];
  return out;
}

}  // namespace ppi
