// Worlds as generative models (runtime/world_simulator.hpp): a table as a world steps as its
// Simulator does, declares its symbols and reward set, and ends its episodes by its rule; broken
// symbols are refused in words.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "runtime/simulator.hpp"
#include "runtime/world_simulator.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

TEST_CASE("a table as a world draws what its Simulator draws, from the same stream", "[world]") {
  const Pomdp tiger = domains::tiger();
  EpisodeEnd never;
  const TabularWorld world(tiger, never);
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    Rng a = make_rng(seed), b = make_rng(seed);
    const auto episode = world.reset(a);
    Simulator sim(tiger, b);  // s_1: the second of two draws from b0
    sim.reset();
    for (int t = 0; t < 40; ++t) {
      const int action = t % 3;
      const WorldStep w = episode->step(action, a);
      const StepResult s = sim.step(action);
      REQUIRE(w.observation == s.observation);
      REQUIRE(w.reward == s.reward);
      CHECK_FALSE(w.done);
    }
    CHECK(a() == b());  // the streams are where each other's are
  }
}

TEST_CASE("a table as a world declares its symbols, its distinct rewards and its episode rule", "[world]") {
  const Pomdp tiger = domains::tiger();
  EpisodeEnd end;
  end.actions = {1, 2};  // either open
  const TabularWorld world(tiger, end);
  const WorldSymbols& s = world.symbols();
  CHECK(s.action_names == tiger.action_names);
  CHECK(s.observation_names == tiger.observation_names);
  CHECK(s.rewards == std::vector<double>{-100, -1, 10});
  CHECK(s.num_states == 2);
  CHECK(s.discount == tiger.discount);
  REQUIRE(world.model());
  CHECK(world.model()->num_states() == 2);
  CHECK(world.episode_end() == end.describe(tiger));
  Rng rng = make_rng(7);
  const auto episode = world.reset(rng);
  CHECK_FALSE(episode->step(0, rng).done);  // listening goes on
  CHECK(episode->step(1, rng).done);        // an open ends it
}

TEST_CASE("a world's symbols are checked: actions, observations, finite rewards, a discount from 0 to 1", "[world]") {
  WorldSymbols s;
  s.action_names = {"a"};
  s.observation_names = {"o"};
  s.rewards = {0};
  CHECK_NOTHROW(s.validate());
  WorldSymbols no_actions = s;
  no_actions.action_names.clear();
  CHECK_THROWS_WITH(no_actions.validate(), Catch::Contains("no actions"));
  WorldSymbols no_rewards = s;
  no_rewards.rewards.clear();
  CHECK_THROWS_WITH(no_rewards.validate(), Catch::Contains("declares no rewards"));
  WorldSymbols nan_reward = s;
  nan_reward.rewards = {1, std::numeric_limits<double>::quiet_NaN()};
  CHECK_THROWS_WITH(nan_reward.validate(), Catch::Contains("not finite"));
  WorldSymbols bad_discount = s;
  bad_discount.discount = 1.5;
  CHECK_THROWS_WITH(bad_discount.validate(), Catch::Contains("discount 1.5 is not in [0, 1]"));
  WorldSymbols negative = s;
  negative.num_states = -1;
  CHECK_THROWS_WITH(negative.validate(), Catch::Contains("negative"));
}

TEST_CASE("a table refuses to become a world when it is not a valid POMDP", "[world]") {
  Pomdp broken = domains::tiger();
  broken.start(0) = 0.9;  // b0 no longer sums to 1
  CHECK_THROWS_AS(TabularWorld(broken, EpisodeEnd{}), std::invalid_argument);
}

TEST_CASE("distinct values: sorted, near-equal values kept once, non-finite refused", "[world]") {
  CHECK(distinct_values({10, -1, 10, -100, -1 + 1e-12}) == std::vector<double>{-100, -1, 10});
  CHECK(distinct_values({}).empty());
  CHECK_THROWS_AS(distinct_values({1, INFINITY}), std::invalid_argument);
}
