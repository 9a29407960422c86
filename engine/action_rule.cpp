#include "engine/action_rule.hpp"

#include <stdexcept>
#include <vector>

#include "engine/agent.hpp"
#include "engine/greedy.hpp"

namespace ppi {

int WeightedSample::act(const SampleAgent& agent, Rng& rng) const {
  if (!per_episode_) return agent.preferred(sample_index(rng, agent.weights(), 1.0), rng);
  // Drawn at the first step of the episode; kept while its weight stays positive.
  int& chosen = agent.episode_sample();
  if (chosen < 0 || agent.weights()[static_cast<std::size_t>(chosen)] == 0) chosen = sample_index(rng, agent.weights(), 1.0);
  return agent.preferred(chosen, rng);
}

int GreedyMean::act(const SampleAgent& agent, Rng& rng) const { return greedy_action(agent.mean_scores(), rng); }

int EpsilonGreedy::act(const SampleAgent& agent, Rng& rng) const {
  if (uniform01(rng) < epsilon_) return uniform_index(rng, agent.num_actions());
  return greedy_action(agent.mean_scores(), rng);
}

int ForwardSearch::act(const SampleAgent& agent, Rng& rng) const {
  if (agent.models().empty())
    throw std::invalid_argument("forward_search acts with world-model samples; this approach acts with controllers (set act_with = models)");
  std::vector<SearchModel> search;
  std::vector<Eigen::VectorXd> beliefs;
  for (const ModelTracker& m : agent.models()) {
    if (!m.plan().values || !m.plan().lookahead)
      throw std::invalid_argument("forward_search needs a PBVI value function for every model (plan pbvi(...))");
    search.push_back({&m.model().pomdp, &*m.plan().values});
    beliefs.push_back(m.belief());
  }
  const Eigen::Map<const Eigen::VectorXd> w(agent.weights().data(), static_cast<Eigen::Index>(agent.weights().size()));
  return forward_search_action(search, beliefs, w, options_, rng);
}

}  // namespace ppi
