// The protocol on a world given as a simulator (runtime/world_simulator.hpp), the example
// examples/custom_simulator compiled in: the agent, the expert's controller, the references, the
// checkpoints and the threads work on it as on a table; what needs a table says so.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "engine/checkpoint.hpp"
#include "engine/experiment.hpp"
#include "engine/expert.hpp"
#include "engine/registry.hpp"
#include "examples/custom_simulator/drift.hpp"
#include "lang/lower.hpp"
#include "runtime/diagnostic.hpp"

using namespace ppi;

namespace {

/// A world that pays a reward it did not declare on its third step.
class LyingWorld final : public WorldSimulator {
 public:
  LyingWorld() {
    symbols_.action_names = {"a", "b"};
    symbols_.observation_names = {"o"};
    symbols_.rewards = {0, 1};
  }
  const WorldSymbols& symbols() const override { return symbols_; }
  std::unique_ptr<WorldEpisode> reset(Rng&) const override {
    struct Episode : WorldEpisode {
      int t = 0;
      WorldStep step(int, Rng&) override { return {0, ++t == 3 ? 0.5 : 0.0, false}; }
    };
    return std::make_unique<Episode>();
  }
  std::string episode_end() const override { return "never (the step cap only)"; }

 private:
  WorldSymbols symbols_;
};

Registry simulator_registry() {
  Registry r = make_registry();
  drift::register_drift(r);
  Entry lying;
  lying.name = "lying";
  lying.doc = "a world paying a reward it does not declare";
  lying.example = "environment w = lying;";
  lying.environment().simulator = [](const ResolvedCall&, EpisodeEndRule) { return std::make_shared<const LyingWorld>(); };
  r.register_environment(std::move(lying));
  return r;
}

constexpr const char* kTiny =
    "plan pbvi(beliefs = 30, backups = 8);\n"
    "experiment { trials = 2; iterations = 160; update_every = 80; episode_cap = 30; test_episodes = 8; }\n";

lang::Compilation compile(const std::string& text, const Registry& registry) {
  lang::Compilation c = lang::compile_text("drift.ppl", text, registry);
  INFO(lang::render(c.sources, c.diagnostics));
  REQUIRE(c.ok());
  return c;
}

const std::string kDriftSpec = std::string("environment cart = drift;\ninfer ipomdp { burnin = 10; samples = 4; }\n"
                                           "expert demo = policy_file(\"") +
                               PPI_SOURCE_DIR + "/examples/custom_simulator/push_right.json\");\n" + kTiny;

}  // namespace

TEST_CASE("simulated world: the protocol runs with the random and expert references and no true model", "[experiment][world]") {
  const Registry registry = simulator_registry();
  const lang::Compilation c = compile(kDriftSpec, registry);
  const RunPlan plan = bind_run(*c.graph, *c.program, registry);
  CHECK(plan.world.model() == nullptr);
  CHECK(plan.world.symbols().num_actions() == 2);
  CHECK(plan.world.rewards.values() == std::vector<double>{-1, 10});
  const ExperimentResult res = run_experiment(plan, {});
  REQUIRE(res.trials.size() == 2);
  for (const TrialRecord& t : res.trials) {
    CHECK_FALSE(t.true_model);
    REQUIRE(t.expert);
    REQUIRE_FALSE(t.updates.empty());
    CHECK(t.expert_episodes > 0);
    // The expert pushes right nine times in ten and reaches the far end; random actions rarely do.
    CHECK(t.expert->test_return.mean > t.random.test_return.mean + 10);
    CHECK(t.expert->test_per_step.mean > -1);  // some episode reached the +10
    for (const UpdateRecord& u : t.updates) CHECK(u.world_states >= 1);
  }
}

TEST_CASE("simulated world: the same seed gives the same records whatever the thread count", "[experiment][world]") {
  const Registry registry = simulator_registry();
  const lang::Compilation c = compile(kDriftSpec, registry);
  const RunPlan plan = bind_run(*c.graph, *c.program, registry);
  ExperimentOptions one, two;
  one.seed = two.seed = 5;
  two.threads = 2;
  const ExperimentResult a = run_experiment(plan, one), b = run_experiment(plan, two);
  REQUIRE(a.trials.size() == b.trials.size());
  const auto numbers = [](const TrialRecord& t) {  // the record without its timings
    nlohmann::json j = to_json(t);
    for (nlohmann::json& u : j.at("updates")) u.erase("seconds");
    return j;
  };
  for (std::size_t i = 0; i < a.trials.size(); ++i) CHECK(numbers(a.trials[i]) == numbers(b.trials[i]));
}

TEST_CASE("simulated world: a trial's record round-trips a checkpoint without the true model, with the expert", "[experiment][world]") {
  const Registry registry = simulator_registry();
  const lang::Compilation c = compile(kDriftSpec, registry);
  const ExperimentResult res = run_experiment(bind_run(*c.graph, *c.program, registry), {});
  const TrialRecord& t = res.trials.at(0);
  const nlohmann::json j = to_json(t);
  CHECK_FALSE(j.contains("true_model"));
  CHECK(j.contains("expert"));
  const TrialRecord back = trial_record_from_json(j);
  CHECK_FALSE(back.true_model);
  REQUIRE(back.expert);
  CHECK(back.expert->test_return.mean == t.expert->test_return.mean);
  CHECK(to_json(back).dump() == j.dump());
}

TEST_CASE("simulated world: an expert who plans in the table is refused where it is written, and none is the default", "[experiment][world][check]") {
  const Registry registry = simulator_registry();
  lang::Compilation bad =
      lang::compile_text("bad.ppl", "environment cart = drift;\nexpert demo = noisy(optimal(cart), 0.1);\ninfer ipomdp;\n", registry);
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(lang::render(bad.sources, bad.diagnostics),
             Catch::Contains("bad.ppl:2:") && Catch::Contains("expert 'optimal' plans in the world's tabular model") &&
                 Catch::Contains("known only as a simulator"));
  const lang::Compilation quiet = compile("environment cart = drift;\ninfer ipomdp;\n" + std::string(kTiny), registry);
  CHECK(quiet.graph->expert.value.entry == "none");
  const ExperimentResult res = run_experiment(*quiet.graph, *quiet.program, registry, {});
  for (const TrialRecord& t : res.trials) {
    CHECK(t.expert_episodes == 0);
    CHECK_FALSE(t.expert);
  }
}

TEST_CASE("simulated world: a policy needing the table is refused, a controller of the wrong size named", "[experiment][world]") {
  const Registry registry = simulator_registry();
  const auto expert_of = [&](const std::string& json) {
    const std::filesystem::path file = std::filesystem::temp_directory_path() / ("ppi_world_policy_" + std::to_string(::getpid()) + ".json");
    std::ofstream(file) << json;
    const lang::Compilation c =
        compile("environment cart = drift;\nexpert demo = policy_file(\"" + file.string() + "\");\ninfer ipomdp;\n" + kTiny, registry);
    const RunPlan plan = bind_run(*c.graph, *c.program, registry);
    try {
      make_expert(c.graph->expert.value, registry, *plan.world.simulator, 1);
    } catch (const UsageError& e) {
      std::filesystem::remove(file);
      return std::string(e.what());
    }
    std::filesystem::remove(file);
    return std::string("no error");
  };
  // Q-values over two states: a policy over the states of a model the world does not have.
  CHECK_THAT(expert_of(R"({"format": "ppi-qmdp", "Q": [[1, 2], [3, 4]]})"), Catch::Contains("needs the world's tabular model"));
  CHECK_THAT(expert_of(R"({"format": "ppi-fsc", "version": 1, "nodes": 1, "actions": 3, "observations": 2, "start": [1],
                          "pi": [[1, 0, 0]], "beta": [[[1], [1]]]})"),
             Catch::Contains("the controller has 3 actions and 2 observations; the world has 2 and 3"));
}

TEST_CASE("simulated world: a step paying an undeclared reward stops the run, naming the world and the reward", "[experiment][world]") {
  const Registry registry = simulator_registry();
  const lang::Compilation c = compile("environment w = lying;\ninfer ipomdp;\n" + std::string(kTiny), registry);
  CHECK_THROWS_WITH(run_experiment(*c.graph, *c.program, registry, {}),
                    Catch::Contains("environment lying() paid a reward of 0.5, which is not one of the rewards it declares (0, 1)"));
}

TEST_CASE("simulated world: impossible settings are positioned errors of the spec", "[experiment][world][check]") {
  const Registry registry = simulator_registry();
  lang::Compilation c = lang::compile_text("bad.ppl", "environment cart = drift(push = 0, noise = -1);\ninfer ipomdp;\n", registry);
  REQUIRE_FALSE(c.ok());
  const std::string text = lang::render(c.sources, c.diagnostics);
  CHECK_THAT(text, Catch::Contains("bad.ppl:1:") && Catch::Contains("push") && Catch::Contains("noise") && Catch::Contains("^"));
}

TEST_CASE("simulated world: an environment is a table or a simulator, not both", "[registry][world]") {
  Registry r = make_registry();
  Entry both;
  both.name = "both";
  both.doc = "a table and a simulator at once";
  both.example = "environment w = both;";
  both.environment().make = [](const ResolvedCall&) { return Pomdp{}; };
  both.environment().simulator = [](const ResolvedCall&, EpisodeEndRule) { return std::make_shared<const LyingWorld>(); };
  CHECK_THROWS_WITH(r.register_environment(both), Catch::Contains("a world is a table or a simulator"));
  Entry ends;
  ends.name = "ends";
  ends.doc = "a simulator with a table's episode rule";
  ends.example = "environment w = ends;";
  ends.environment().simulator = both.environment().simulator;
  ends.environment().episode_end = [](const ResolvedCall&, const Pomdp&, EpisodeEndRule) { return EpisodeEnd{}; };
  CHECK_THROWS_WITH(r.register_environment(ends), Catch::Contains("a simulator ends its own episodes"));
}
