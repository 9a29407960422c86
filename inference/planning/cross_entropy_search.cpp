#include "inference/planning/cross_entropy_search.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace ppi {

void CrossEntropySettings::validate() const {
  if (nodes < 1) throw std::invalid_argument(fmt::format("the controller needs at least one node, not {}", nodes));
  if (iterations < 1 || population < 2 || episodes < 1 || episode_cap < 1)
    throw std::invalid_argument("the search needs at least one round, two controllers per round, one episode and one step");
  if (!(elite > 0 && elite <= 1)) throw std::invalid_argument(fmt::format("the elite fraction {} is not in (0, 1]", elite));
  if (!(smoothing > 0 && smoothing <= 1)) throw std::invalid_argument(fmt::format("the smoothing {} is not in (0, 1]", smoothing));
}

namespace {

/// A deterministic controller: node n's action, and its next node per observation.
struct Candidate {
  std::vector<int> action;
  std::vector<std::vector<int>> next;
  double score = 0;
};

double play(const WorldSimulator& world, const Candidate& c, int cap, Rng& rng) {
  const std::unique_ptr<WorldEpisode> episode = world.reset(rng);
  int node = 0;
  double total = 0;
  for (int t = 0; t < cap; ++t) {
    const WorldStep s = episode->step(c.action[static_cast<std::size_t>(node)], rng);
    total += s.reward;
    node = c.next[static_cast<std::size_t>(node)][static_cast<std::size_t>(s.observation)];
    if (s.done) break;
  }
  return total;
}

}  // namespace

CrossEntropyResult cross_entropy_search(const WorldSimulator& world, const CrossEntropySettings& settings) {
  settings.validate();
  const int N = settings.nodes, A = world.symbols().num_actions(), Z = world.symbols().num_observations();
  // The distribution: P(action of n), P(next of n after o).
  std::vector<std::vector<double>> p_action(static_cast<std::size_t>(N), std::vector<double>(static_cast<std::size_t>(A), 1.0 / A));
  std::vector<std::vector<std::vector<double>>> p_next(
      static_cast<std::size_t>(N), std::vector<std::vector<double>>(static_cast<std::size_t>(Z), std::vector<double>(static_cast<std::size_t>(N), 1.0 / N)));
  const int keep = std::max(1, static_cast<int>(settings.elite * settings.population));
  CrossEntropyResult out;
  Candidate best;
  for (int round = 0; round < settings.iterations; ++round) {
    Rng draw = make_rng(settings.seed, {static_cast<std::uint64_t>(round), 0});
    std::vector<Candidate> population(static_cast<std::size_t>(settings.population));
    for (Candidate& c : population) {
      for (int n = 0; n < N; ++n) {
        c.action.push_back(sample_index(draw, p_action[static_cast<std::size_t>(n)], 1.0));
        std::vector<int> row;
        for (int o = 0; o < Z; ++o) row.push_back(sample_index(draw, p_next[static_cast<std::size_t>(n)][static_cast<std::size_t>(o)], 1.0));
        c.next.push_back(std::move(row));
      }
      // Every controller of a round meets the same episodes (common random numbers).
      for (int e = 0; e < settings.episodes; ++e) {
        Rng rng = make_rng(settings.seed, {static_cast<std::uint64_t>(round), 1, static_cast<std::uint64_t>(e)});
        c.score += play(world, c, settings.episode_cap, rng) / settings.episodes;
      }
    }
    std::stable_sort(population.begin(), population.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
    double elite_mean = 0;
    for (int i = 0; i < keep; ++i) elite_mean += population[static_cast<std::size_t>(i)].score / keep;
    out.elite_means.push_back(elite_mean);
    best = population.front();
    // Refit to the elites' frequencies, smoothed toward the old distribution.
    const double a = settings.smoothing;
    for (int n = 0; n < N; ++n) {
      auto& pa = p_action[static_cast<std::size_t>(n)];
      for (double& v : pa) v *= 1 - a;
      for (int i = 0; i < keep; ++i) pa[static_cast<std::size_t>(population[static_cast<std::size_t>(i)].action[static_cast<std::size_t>(n)])] += a / keep;
      for (int o = 0; o < Z; ++o) {
        auto& pn = p_next[static_cast<std::size_t>(n)][static_cast<std::size_t>(o)];
        for (double& v : pn) v *= 1 - a;
        for (int i = 0; i < keep; ++i)
          pn[static_cast<std::size_t>(population[static_cast<std::size_t>(i)].next[static_cast<std::size_t>(n)][static_cast<std::size_t>(o)])] += a / keep;
      }
    }
  }
  out.controller = Fsc::deterministic(A, best.action, best.next);
  out.mean_return = best.score;
  return out;
}

}  // namespace ppi
