// When an episode ends before its cap (runtime/episode_end.hpp) and each built-in domain's rule
// (stdlib/domains/builtin.hpp, builtin_episode_end; shared/problems/domains.md §0.2).
#include "runtime/episode_end.hpp"

#include <catch2/catch.hpp>
#include <algorithm>
#include <string>

#include "runtime/rng.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/domains/builtin.hpp"

using namespace ppi;

namespace {

int index_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  REQUIRE(it != names.end());
  return static_cast<int>(it - names.begin());
}

/// Some (state, action) paying exactly `reward`, or (−1, −1).
std::pair<int, int> paying(const Pomdp& p, double reward) {
  for (int s = 0; s < p.num_states(); ++s)
    for (int a = 0; a < p.num_actions(); ++a)
      if (p.R(s, a) == reward) return {s, a};
  return {-1, -1};
}

/// Checks a reward rule on a built-in: the model pays exactly that reward somewhere (so the rule can
/// fire), that step ends the episode, and no step paying anything else does.
void check_reward_rule(const std::string& name, double reward) {
  INFO(name);
  const Pomdp p = domains::make_builtin(name);
  const EpisodeEnd end = domains::builtin_episode_end(name, p);
  REQUIRE(end.reward.has_value());
  CHECK(*end.reward == reward);
  CHECK(end.actions.empty());
  CHECK(end.states.empty());
  CHECK_FALSE(end.empty());
  const auto [s, a] = paying(p, reward);
  REQUIRE(s >= 0);
  CHECK(end.ends(a, 0, p.R(s, a)));
  for (int s2 = 0; s2 < p.num_states(); ++s2)
    for (int a2 = 0; a2 < p.num_actions(); ++a2)
      if (p.R(s2, a2) != reward) {
        if (end.ends(a2, s2, p.R(s2, a2))) FAIL("state " << s2 << " action " << a2 << " pays " << p.R(s2, a2));
      }
  CHECK(end.describe(p) == "on a reward of " + std::to_string(static_cast<int>(reward)));
}

}  // namespace

TEST_CASE("episode end: tiger's task is the +10 open, the wrong open resets it and the episode goes on", "[episode_end]") {
  const Pomdp tiger = domains::make_builtin("tiger");
  const EpisodeEnd end = domains::builtin_episode_end("tiger", tiger);  // the task: the default
  const int listen = index_of(tiger.action_names, "listen");
  const int left = index_of(tiger.action_names, "open-left");
  const int tiger_left = index_of(tiger.state_names, "tiger-left");
  REQUIRE(tiger_left >= 0);
  CHECK(end.describe(tiger) == "on a reward of 10");
  CHECK(end.ends(left, 0, tiger.R(1 - tiger_left, left)));   // open-left with the tiger on the right: +10
  CHECK_FALSE(end.ends(left, 0, tiger.R(tiger_left, left)));  // with the tiger behind it: -100, go on
  CHECK_FALSE(end.ends(listen, 0, -1.0));
  CHECK(domains::builtin_episode_end("tiger", tiger, EpisodeEndRule::cap).describe(tiger) == "never (the step cap only)");
  CHECK(episode_end_rule_of("reset") == EpisodeEndRule::reset);
  CHECK_THROWS(episode_end_rule_of("domain"));
}

TEST_CASE("episode end: tiger with episode_end = reset ends after opening a door, not after listening", "[episode_end]") {
  const Pomdp tiger = domains::make_builtin("tiger");
  const EpisodeEnd end = domains::builtin_episode_end("tiger", tiger, EpisodeEndRule::reset);
  const int listen = index_of(tiger.action_names, "listen");
  const int left = index_of(tiger.action_names, "open-left");
  const int right = index_of(tiger.action_names, "open-right");
  for (int s = 0; s < 2; ++s) {
    CHECK(end.ends(left, s, tiger.R(s, left)));
    CHECK(end.ends(right, s, tiger.R(s, right)));
    CHECK_FALSE(end.ends(listen, s, -1.0));
  }
  CHECK_FALSE(end.reward.has_value());
  CHECK(end.states.empty());
  CHECK(end.describe(tiger) == "after open-left or open-right");

  // Simulated random-action episodes end exactly at the first open action.
  Rng rng = make_rng(31, {0xe1});
  Simulator sim(tiger, rng);
  for (int episode = 0; episode < 50; ++episode) {
    sim.reset();
    int steps = 0, first_open = -1;
    for (int t = 0; t < 50; ++t) {
      const int a = std::min(static_cast<int>(uniform01(rng) * 3), 2);
      const StepResult r = sim.step(a);
      ++steps;
      if (a != listen && first_open < 0) first_open = t;
      if (end.ends(a, r.next_state, r.reward)) break;
    }
    CHECK((first_open < 0 ? 50 : first_open + 1) == steps);
  }
}

TEST_CASE("episode end: rocksample's task is the exit east, and an illegal move ends only under the reset rule", "[episode_end]") {
  const Pomdp p = domains::make_builtin("rocksample");
  const EpisodeEnd end = domains::builtin_episode_end("rocksample", p);
  const int st = index_of(p.state_names, "st");
  REQUIRE(end.arrivals == std::vector<std::pair<int, double>>{{st, 10.0}});
  CHECK(end.states.empty());
  CHECK(end.actions.empty());
  CHECK_FALSE(end.reward.has_value());
  CHECK(end.describe(p) == "on entering st with a reward of 10");
  // Moving east off the east edge exits: x = 3, y = 0, no rock sampled (state s300000 of RockSample(4,4)).
  Rng rng = make_rng(32, {0xe2});
  Simulator sim(p, rng);
  const int east = index_of(p.action_names, "ame"), west = index_of(p.action_names, "amw");
  sim.set_state(index_of(p.state_names, "s300000"));
  const StepResult exit = sim.step(east);
  CHECK(exit.next_state == st);
  CHECK(exit.reward == 10.0);
  CHECK(end.ends(east, exit.next_state, exit.reward));
  // Moving west off the west edge is illegal: −100 into st, a failure; the episode goes on in st.
  sim.set_state(index_of(p.state_names, "s000000"));
  const StepResult illegal = sim.step(west);
  CHECK(illegal.next_state == st);
  CHECK(illegal.reward == -100.0);
  CHECK_FALSE(end.ends(west, illegal.next_state, illegal.reward));
  CHECK_FALSE(end.ends(east, st, 0.0));  // st is absorbing: staying there is not the exit
  // Sampling a good rock pays +10 too, and is not the task.
  for (int s = 0; s < p.num_states(); ++s)
    if (s != st && end.ends(0, s, 10.0)) FAIL("state " << p.state_names[static_cast<std::size_t>(s)] << " ends the episode");
  // Under the reset rule every entry into st ends it.
  const EpisodeEnd reset = domains::builtin_episode_end("rocksample", p, EpisodeEndRule::reset);
  CHECK(reset.states == std::vector<int>{st});
  CHECK(reset.ends(west, illegal.next_state, illegal.reward));
  // Another size names its exit the same way.
  const Pomdp small = domains::make_builtin("rocksample(n=3, k=2)");
  CHECK(domains::builtin_episode_end("rocksample", small).arrivals.front().first == index_of(small.state_names, "st"));
}

TEST_CASE("episode end: reward goals of gridworld, the multicoloured gridworld, follow, tag and image-search", "[episode_end]") {
  check_reward_rule("gridworld", 50);
  check_reward_rule("multicolored-gridworld", 50);
  check_reward_rule("follow", 10);
  check_reward_rule("tag", 10);
  check_reward_rule("image-search", 500);
  // The reward is compared with a relative tolerance of 1e-9, not more.
  const Pomdp g = domains::make_builtin("gridworld");
  const EpisodeEnd end = domains::builtin_episode_end("gridworld", g);
  CHECK(end.ends(0, 0, 50.0 + 1e-10));
  CHECK_FALSE(end.ends(0, 0, 50.0 + 1e-6));
  CHECK_FALSE(end.ends(0, 0, -50.0));
  // The underscore spellings name the same rules.
  CHECK(domains::builtin_episode_end("multicolored_gridworld", domains::make_builtin("multicolored-gridworld")).reward == 50.0);
}

TEST_CASE("episode end: network, shuttle and beach run to the cap", "[episode_end]") {
  for (const char* name : {"network", "shuttle", "beach"}) {
    INFO(name);
    const Pomdp p = domains::make_builtin(name);
    const EpisodeEnd end = domains::builtin_episode_end(name, p);
    CHECK(end.empty());
    CHECK(end.describe(p) == "never (the step cap only)");
    for (int s = 0; s < p.num_states(); ++s)
      for (int a = 0; a < p.num_actions(); ++a)
        if (end.ends(a, s, p.R(s, a))) FAIL("state " << s << " action " << a << " ends the episode");
  }
}

TEST_CASE("episode end: hallway and hallway2 end on entering a goal cell", "[episode_end]") {
  SECTION("hallway: the goal is cell 14, all four headings") {
    const Pomdp p = domains::make_builtin("hallway");
    const EpisodeEnd end = domains::builtin_episode_end("hallway", p);
    std::vector<int> expected;
    for (const char* h : {"N", "E", "S", "W"}) expected.push_back(index_of(p.state_names, std::string("c14-") + h));
    std::sort(expected.begin(), expected.end());
    CHECK(end.states == expected);
    CHECK(end.actions.empty());
    CHECK_FALSE(end.reward.has_value());
    CHECK(end.describe(p) == "on entering c14-N, c14-E, c14-S or c14-W");
    for (int s = 0; s < p.num_states(); ++s) {
      const bool goal = std::find(expected.begin(), expected.end(), s) != expected.end();
      CHECK(end.ends(0, s, 0.0) == goal);
    }
  }
  SECTION("hallway2: four goal states, each emitting 'goal' with certainty") {
    const Pomdp p = domains::make_builtin("hallway2");
    const EpisodeEnd end = domains::builtin_episode_end("hallway2", p);
    REQUIRE(end.states.size() == 4);
    const int goal = index_of(p.observation_names, "goal");
    for (int s : end.states)
      for (int a = 0; a < p.num_actions(); ++a) CHECK(p.O[static_cast<std::size_t>(a)].coeff(s, goal) == 1.0);
    // The four share one cell: the names differ only after the '-'.
    const std::string first = p.state_names[static_cast<std::size_t>(end.states[0])];
    const std::string cell = first.substr(0, first.find('-'));
    for (int s : end.states) CHECK(p.state_names[static_cast<std::size_t>(s)].rfind(cell + "-", 0) == 0);
  }
}

TEST_CASE("episode end: rules combine and describe themselves", "[episode_end]") {
  const Pomdp tiger = domains::make_builtin("tiger");
  EpisodeEnd end;
  CHECK(end.empty());
  CHECK_FALSE(end.ends(0, 0, 0.0));
  CHECK(end.describe(tiger) == "never (the step cap only)");
  end.actions = {1};
  CHECK(end.describe(tiger) == "after open-left");
  end.actions = {0, 1, 2};
  CHECK(end.describe(tiger) == "after listen, open-left or open-right");
  end.actions = {1};
  end.states = {1};
  end.reward = 10.0;
  CHECK_FALSE(end.empty());
  CHECK(end.describe(tiger) == "after open-left; or on entering tiger-right; or on a reward of 10");
  CHECK(end.ends(1, 0, 0.0));   // the action
  CHECK(end.ends(0, 1, 0.0));   // the state
  CHECK(end.ends(0, 0, 10.0));  // the reward
  CHECK_FALSE(end.ends(0, 0, -1.0));
  // More than four states are counted, not listed.
  const Pomdp rs = domains::make_builtin("rocksample(n=2, k=1)");
  EpisodeEnd many;
  many.states = {0, 1, 2, 3, 4};
  CHECK(many.describe(rs) == "on entering one of 5 goal states");
  EpisodeEnd fractional;
  fractional.reward = 2.5;
  CHECK(fractional.describe(tiger) == "on a reward of 2.5");
}
