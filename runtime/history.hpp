#pragma once
// Histories of (action, observation, reward) triples, tagged by who acted (paper §3: D_a, D_e).
#include <iosfwd>
#include <string>
#include <vector>

namespace ppi {

/// Who chose the actions of a history: the learning agent or the expert.
enum class Source { agent, expert };

std::string to_string(Source s);

/// One time step: the action taken, the observation that followed, the reward received.
struct Step {
  int action = 0;
  int observation = 0;
  double reward = 0.0;
  bool operator==(const Step&) const = default;
};

/// One episode.
struct History {
  Source source = Source::agent;
  std::vector<Step> steps;
  int size() const { return static_cast<int>(steps.size()); }
  bool operator==(const History&) const = default;
};

/// A collection of episodes with a few summaries the samplers need.
struct Dataset {
  std::vector<History> histories;

  int num_steps() const;
  int num_steps(Source s) const;
  /// Histories from one source, copied (samplers own their inputs).
  Dataset only(Source s) const;

  /// JSON Lines: one history per line, {"source":"agent","actions":[..],"observations":[..],"rewards":[..]}.
  /// Throws ppi::InputError naming `name`:line:col on malformed input.
  static Dataset read_jsonl(std::istream& in, const std::string& name);
  void write_jsonl(std::ostream& out) const;
  bool operator==(const Dataset&) const = default;
};

}  // namespace ppi
