#include "runtime/world_simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "runtime/simulator.hpp"

namespace ppi {

void WorldSymbols::validate() const {
  if (action_names.empty()) throw std::invalid_argument("the world has no actions");
  if (observation_names.empty()) throw std::invalid_argument("the world has no observations");
  if (rewards.empty()) throw std::invalid_argument("the world declares no rewards (every reward a step can pay)");
  for (double r : rewards)
    if (!std::isfinite(r)) throw std::invalid_argument(fmt::format("the world declares a reward that is not finite ({})", r));
  if (!(discount >= 0 && discount <= 1)) throw std::invalid_argument(fmt::format("the world's discount {} is not in [0, 1]", discount));
  if (num_states < 0) throw std::invalid_argument(fmt::format("the world's number of states {} is negative", num_states));
}

WorldSymbols WorldSymbols::of(const Pomdp& pomdp) {
  WorldSymbols s;
  s.action_names = pomdp.action_names;
  s.observation_names = pomdp.observation_names;
  s.rewards = distinct_values(std::vector<double>(pomdp.R.data(), pomdp.R.data() + pomdp.R.size()));
  s.discount = pomdp.discount;
  s.num_states = pomdp.num_states();
  return s;
}

std::vector<double> distinct_values(std::vector<double> values, double tolerance) {
  for (double v : values)
    if (!std::isfinite(v)) throw std::invalid_argument(fmt::format("the value {} is not finite", v));
  std::sort(values.begin(), values.end());
  std::vector<double> out;
  for (double v : values)
    if (out.empty() || std::abs(v - out.back()) > tolerance * std::max(1.0, std::abs(v))) out.push_back(v);
  return out;
}

namespace {

/// One episode of a table: the state index, stepped as Simulator steps it.
class TabularEpisode final : public WorldEpisode {
 public:
  TabularEpisode(const Pomdp& pomdp, const EpisodeEnd& end, Rng& rng) : pomdp_(pomdp), end_(end) {
    // s_1 is the second of two draws from b0 (Simulator's constructor draws one, reset another):
    // the stream layout of every recorded run, which resumed runs replay.
    Simulator sim(pomdp_, rng);
    sim.reset();
    state_ = sim.state();
  }

  WorldStep step(int action, Rng& rng) override {
    Simulator sim(pomdp_, rng, state_);
    const StepResult r = sim.step(action);
    state_ = r.next_state;
    return {r.observation, r.reward, end_.ends(action, r.next_state, r.reward)};
  }

 private:
  const Pomdp& pomdp_;
  const EpisodeEnd& end_;
  int state_ = 0;
};

}  // namespace

TabularWorld::TabularWorld(Pomdp pomdp, EpisodeEnd end) : pomdp_(std::move(pomdp)), end_(std::move(end)) {
  pomdp_.validate();
  symbols_ = WorldSymbols::of(pomdp_);
}

std::unique_ptr<WorldEpisode> TabularWorld::reset(Rng& rng) const { return std::make_unique<TabularEpisode>(pomdp_, end_, rng); }

}  // namespace ppi
