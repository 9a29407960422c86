// The snake world (stdlib/simulators/snake.hpp, snake_body.hpp, corridor.hpp): its physics is
// deterministic, a travelling-wave gait makes progress along the corridor and a frozen snake does
// not, its observations and rewards are what the docs say, and impossible settings are errors of
// the spec where they are written.
#include <catch2/catch.hpp>

#include <cmath>

#include "engine/experiment.hpp"
#include "engine/registry.hpp"
#include "lang/lower.hpp"
#include "inference/planning/cross_entropy_search.hpp"
#include "stdlib/simulators/motor_primitives.hpp"
#include "stdlib/simulators/snake.hpp"
#include "stdlib/simulators/snake_rrt.hpp"

using namespace ppi;
using namespace ppi::simulators;

namespace {

SnakeWorldSettings default_settings() {
  SnakeWorldSettings s;
  s.primitives = serpenoid_primitives(s.body.segments - 1, 16, 0.6, 1);
  return s;
}

/// The head's progress along the corridor over actions `settle` to `steps` chosen by `action(t)`.
template <class Action>
double progress(const SnakeWorld& world, int steps, Action action, int settle = 0) {
  Rng rng = make_rng(1);
  auto episode = world.reset(rng);
  const auto& snake = dynamic_cast<const SnakeEpisode&>(*episode);
  double start = 0;
  for (int t = 0; t < steps; ++t) {
    if (t == settle) start = world.corridor().place(snake.body().head()).along;
    episode->step(action(t), rng);
  }
  return world.corridor().place(snake.body().head()).along - start;
}

}  // namespace

TEST_CASE("snake: the physics is deterministic given its seed and actions", "[snake]") {
  const SnakeWorld world(default_settings(), true);
  const auto run = [&](std::uint64_t seed) {
    Rng rng = make_rng(seed);
    auto episode = world.reset(rng);
    std::vector<int> observations;
    for (int t = 0; t < 30; ++t) observations.push_back(episode->step((3 * t) % 16, rng).observation);
    return std::pair(dynamic_cast<const SnakeEpisode&>(*episode).body().state(), observations);
  };
  const auto a = run(4), b = run(4), c = run(5);
  CHECK(a.first == b.first);  // bit for bit
  CHECK(a.second == b.second);
  CHECK(a.first != c.first);  // another seed: another starting heading
  CHECK(a.first.size() == 60);
}

TEST_CASE("snake: a travelling-wave gait makes progress along the corridor, a frozen snake does not", "[snake]") {
  const SnakeWorld world(default_settings(), true);
  const double gait = progress(world, 50, [](int t) { return t % 16; });
  const double frozen = progress(world, 50, [](int) { return 0; }, 10);  // once it has taken the shape
  const double backwards = progress(world, 50, [](int t) { return 15 - t % 16; });
  CHECK(gait > 1.5);  // metres in 50 actions (12.5 s)
  CHECK(std::abs(frozen) < 0.02);
  CHECK(backwards < gait / 2);
  // Faster waves (every other phase) go further: the agent's choices matter.
  CHECK(progress(world, 50, [](int t) { return (2 * t) % 16; }) > gait);
}

TEST_CASE("snake: the twisty corridor's geometry", "[snake]") {
  const Corridor c = Corridor::twisty(3, 4, 1);
  CHECK(c.length() == Approx(16));
  CHECK(c.centre().back().isApprox(Eigen::Vector2d(8, 8)));  // east, north, east, north
  const Corridor::Place p = c.place({2, 0.3});
  CHECK(p.along == Approx(2));
  CHECK(p.piece == 0);
  CHECK(p.offset == Approx(0.3));
  CHECK(c.place({4.2, 1}).along == Approx(5));  // on the second piece
  CHECK(c.clearance({2, 0}, {0, 1}) == Approx(0.5));   // the left wall, half the width away
  CHECK(c.clearance({3, 0}, {1, 0}) == Approx(1.5));   // the wall across the first turn
  CHECK(c.walls().size() == 4);                        // two sides and the two ends
  CHECK_THROWS_AS(Corridor({{0, 0}, {0, 0}}, 1), std::invalid_argument);
}

TEST_CASE("snake: observations of the head, rewards of progress", "[snake]") {
  const SnakeWorld world(default_settings(), true);
  const WorldSymbols& s = world.symbols();
  CHECK(s.num_actions() == 16);
  CHECK(s.num_observations() == 9);
  CHECK(s.rewards == std::vector<double>{-10, -5, 0, 5, 10, 15, 20, 25});
  CHECK(world.reward_of(0.07) == 5);
  CHECK(world.reward_of(0.08) == 10);
  CHECK(world.reward_of(1.0) == 25);
  CHECK(world.reward_of(-1.0) == -10);
  CHECK(world.reward_of(0.0) == 0);
  Rng rng = make_rng(1);
  const auto episode = world.reset(rng);
  const SnakeBody& body = dynamic_cast<const SnakeEpisode&>(*episode).body();
  CHECK(s.observation_names.at(static_cast<std::size_t>(world.observe(body))) == "straight_clear");
  // Laid with its head 0.4 m from the wall across the first turn (a left one), the snake reads a
  // wall with room to its left.
  SnakeWorldSettings near = default_settings();
  near.start = 4.1;
  near.start_jitter = 0;
  const SnakeWorld turning(near, true);
  const SnakeBody at_turn(near.body, turning.corridor(), near.start, 0);
  CHECK(s.observation_names.at(static_cast<std::size_t>(turning.observe(at_turn))) == "straight_wall_open_left");
}

TEST_CASE("snake: a body moved into another's state moves on as it does", "[snake]") {
  const SnakeWorldSettings s = default_settings();
  const Corridor corridor = s.corridor();
  SnakeBody a(s.body, corridor, s.start, 0.05), b(s.body, corridor, s.start, 0);
  for (int t = 0; t < 6; ++t) {
    a.set_desired(s.primitives[static_cast<std::size_t>(t)]);
    a.advance();
  }
  b.set_state(a.state());
  CHECK(b.state() == a.state());
  for (int t = 6; t < 12; ++t) {
    a.set_desired(s.primitives[static_cast<std::size_t>(t)]);
    b.set_desired(s.primitives[static_cast<std::size_t>(t)]);
    a.advance();
    b.advance();
  }
  // The joints' warm-start impulses are not part of the state: close, not bit for bit.
  CHECK((a.head() - b.head()).norm() < 0.01);
}

TEST_CASE("snake: impossible settings are errors of the spec, with file, line and column", "[snake][check]") {
  const Registry& registry = default_registry();
  for (const auto& [text, what] : std::vector<std::pair<std::string, std::string>>{
           {"environment robot = snake(segments = 0);\ninfer ipomdp;\n", "'segments' of snake must be in [2, 30], not 0"},
           {"environment robot = snake(lateral_friction = -1);\ninfer ipomdp;\n", "'lateral_friction' of snake must be"},
           {"environment robot = snake(piece = 1, width = 2);\ninfer ipomdp;\n", "pieces must be longer than it is wide"}}) {
    const lang::Compilation c = lang::compile_text("bad.ppl", text, registry);
    REQUIRE_FALSE(c.ok());
    const std::string out = lang::render(c.sources, c.diagnostics);
    CHECK_THAT(out, Catch::Contains("bad.ppl:1:") && Catch::Contains(what) && Catch::Contains("^"));
  }
}

TEST_CASE("snake: the protocol runs on it through the registry, with random as its reference", "[snake][experiment]") {
  const Registry& registry = default_registry();
  const lang::Compilation c = lang::compile_text(
      "snake.ppl",
      "environment robot = snake(turns = 1, motion = wave);\ninfer ipomdp { burnin = 10; samples = 3; }\nplan pbvi(beliefs = 20, backups = 5);\n"
      "experiment { trials = 1; iterations = 120; update_every = 60; episode_cap = 30; test_episodes = 3; }\n",
      registry);
  INFO(lang::render(c.sources, c.diagnostics));
  REQUIRE(c.ok());
  const RunPlan plan = bind_run(*c.graph, *c.program, registry);
  CHECK(plan.world.model() == nullptr);
  const ExperimentResult r = run_experiment(plan, {});
  REQUIRE(r.trials.size() == 1);
  CHECK_FALSE(r.trials[0].true_model);
  CHECK_FALSE(r.trials[0].expert);
  CHECK(r.trials[0].updates.size() == 2);
}

TEST_CASE("snake: the first test episode of every update is recorded as the body's pose at every step", "[snake][experiment]") {
  const Registry& registry = default_registry();
  const lang::Compilation c = lang::compile_text(
      "snake.ppl",
      "environment robot = snake(motion = wave);\ninfer ipomdp { burnin = 5; samples = 2; }\nplan pbvi(beliefs = 10, backups = 3);\n"
      "experiment { trials = 1; iterations = 80; update_every = 40; episode_cap = 20; test_episodes = 2; }\n",
      registry);
  REQUIRE(c.ok());
  const RunPlan plan = bind_run(*c.graph, *c.program, registry);
  std::vector<std::pair<int, std::vector<Polyline>>> recorded;
  std::size_t walls = 0;
  ExperimentObserver o;
  o.on_path = [&](int, int update, const std::vector<Polyline>& scenery, const std::vector<Polyline>& poses) {
    walls = scenery.size();
    recorded.emplace_back(update, poses);
  };
  run_experiment(plan, {}, o);
  REQUIRE(recorded.size() == 2);
  CHECK(walls == 4);
  for (const auto& [update, poses] : recorded) {
    CHECK(poses.size() == 21);  // before the first action and after each of 20
    for (const Polyline& pose : poses) CHECK(pose.size() == 10);
  }
  // A table has no picture: nothing is recorded.
  const lang::Compilation t = lang::compile_text(
      "tiger.ppl", "environment t = tiger;\ninfer ipomdp { burnin = 5; samples = 2; }\nplan pbvi(beliefs = 10, backups = 3);\n"
                   "experiment { trials = 1; iterations = 40; update_every = 40; test_episodes = 2; }\n",
      registry);
  REQUIRE(t.ok());
  recorded.clear();
  run_experiment(bind_run(*t.graph, *t.program, registry), {}, o);
  CHECK(recorded.empty());
}

TEST_CASE("snake: RRT grows a trajectory that slithers, and 16 primitives clustered from it reproduce it", "[snake]") {
  const SnakeWorldSettings w = default_settings();
  RrtSettings r;
  r.iterations = 2000;
  const SnakeTrajectory t = rrt_trajectory(w, r);
  REQUIRE(t.actions.size() == 50);
  CHECK(t.total > 2.5);  // metres in 50 controls; random actions make a few centimetres
  CHECK(rrt_trajectory(w, r).actions == t.actions);  // deterministic given the seed
  const PrimitiveClustering c = cluster_primitives(t.actions, 16);
  REQUIRE(c.primitives.size() == 16);
  CHECK(c.rms_error < 0.75 * c.rms_spread);  // 16 centres explain most of the actions' spread
  std::vector<Eigen::VectorXd> replaced;
  double error = 0;
  for (std::size_t i = 0; i < t.actions.size(); ++i) {
    replaced.push_back(c.primitives[static_cast<std::size_t>(c.assignment[i])]);
    error += (t.actions[i] - replaced.back()).squaredNorm();
  }
  CHECK(std::sqrt(error / 50) == Approx(c.rms_error));  // each action within the clustering error of its primitive
  CHECK(replay(w, replaced).back() > 0.2 * t.total);    // and the primitives, played in its order, still go forward
  CHECK_THROWS_AS(cluster_primitives(std::vector<Eigen::VectorXd>(3, Eigen::VectorXd::Zero(9)), 16), std::invalid_argument);
}

TEST_CASE("snake: the cross-entropy method finds a controller over the primitives better than random actions", "[snake]") {
  const SnakeWorld world(default_settings(), true);
  CrossEntropySettings s;
  s.nodes = 4;
  s.iterations = 10;
  s.population = 50;
  s.episodes = 1;
  s.episode_cap = 50;
  const CrossEntropyResult r = cross_entropy_search(world, s);
  CHECK(r.controller.num_nodes() == 4);
  CHECK(r.elite_means.back() > r.elite_means.front());
  // Random actions over 50 steps: a few tens of centimetres.
  Rng rng = make_rng(9);
  double random = 0;
  for (int e = 0; e < 4; ++e) {
    auto ep = world.reset(rng);
    for (int t = 0; t < 50; ++t) random += ep->step(uniform_index(rng, 16), rng).reward / 4;
  }
  CHECK(r.mean_return > random + 100);
  CHECK(cross_entropy_search(world, s).controller == r.controller);  // deterministic given the seed
}
