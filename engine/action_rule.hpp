#pragma once
// How the agent picks its action from its weighted samples (the `act` and `test_act` settings of
// `experiment`): what an action-rule entry's factory makes of a checked call. The built-ins:
// weighted_sample (the paper's rule, §3.3), greedy_mean, epsilon_greedy, forward_search.
#include <memory>
#include <string>

#include "inference/forward_search.hpp"
#include "runtime/rng.hpp"

namespace ppi {

class SampleAgent;

/// An action rule: the action of an agent that has samples (an agent without samples acts
/// uniformly at random, whatever the rule).
class ActionRule {
 public:
  virtual ~ActionRule() = default;
  virtual std::string name() const = 0;
  /// The action now, from the agent's samples, weights and scores (SampleAgent's accessors).
  virtual int act(const SampleAgent& agent, Rng& rng) const = 0;
};

/// Draw a sample by its weight and take its preferred action, at every step or once an episode
/// (the draw is kept while its weight stays positive).
class WeightedSample final : public ActionRule {
 public:
  explicit WeightedSample(bool per_episode = false) : per_episode_(per_episode) {}
  std::string name() const override { return "weighted_sample"; }
  int act(const SampleAgent& agent, Rng& rng) const override;

 private:
  bool per_episode_;
};

/// argmax_a Σ_i w_i score_i(a) (the test episodes' default: no exploration).
class GreedyMean final : public ActionRule {
 public:
  std::string name() const override { return "greedy_mean"; }
  int act(const SampleAgent& agent, Rng& rng) const override;
};

/// greedy_mean, or a uniformly random action with probability ε.
class EpsilonGreedy final : public ActionRule {
 public:
  explicit EpsilonGreedy(double epsilon) : epsilon_(epsilon) {}
  std::string name() const override { return "epsilon_greedy"; }
  int act(const SampleAgent& agent, Rng& rng) const override;

 private:
  double epsilon_;
};

/// Doshi-Velez 2009's stochastic forward search over the weighted models (needs model samples with
/// PBVI value functions; std::invalid_argument otherwise).
class ForwardSearch final : public ActionRule {
 public:
  explicit ForwardSearch(ForwardSearchOptions options) : options_(options) {}
  std::string name() const override { return "forward_search"; }
  int act(const SampleAgent& agent, Rng& rng) const override;

 private:
  ForwardSearchOptions options_;
};

}  // namespace ppi
