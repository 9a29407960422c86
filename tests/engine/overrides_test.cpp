// Command-line overrides of a checked spec (engine/overrides.hpp, `ppi infer --set KEY=VALUE`):
// each block (experiment, infer, a planner of the chain) takes its parameters with the spec's own
// type and range checks and the block's cross-checks, and every error is a UsageError naming the key.
#include "engine/overrides.hpp"

#include <catch2/catch.hpp>
#include <string>

#include "engine/registry.hpp"
#include "lang/lower.hpp"
#include "runtime/diagnostic.hpp"

using namespace ppi;

namespace {

const char* const kSpec = R"(
environment tiger = tiger;
infer weighted_plan { burnin = 10; samples = 2; thin = 1; }
plan pbvi(beliefs = 20, backups = 5), bpi(iterations = 1);
experiment { trials = 1; iterations = 200; update_every = 100; }
)";

FactorGraph compile(const std::string& text = kSpec) {
  const lang::Compilation c = lang::compile_text("overrides.ppl", text, default_registry());
  INFO(lang::render(c.sources, c.diagnostics));
  REQUIRE(c.ok());
  return *c.graph;
}

/// apply_override throws a UsageError whose message contains every fragment.
void check_rejected(const std::string& assignment, const std::vector<std::string>& fragments) {
  FactorGraph g = compile();
  INFO("--set " << assignment);
  try {
    apply_override(g, default_registry(), assignment);
    FAIL("no error");
  } catch (const UsageError& e) {
    const std::string what = e.what();
    INFO("message: " << what);
    for (const std::string& f : fragments) CHECK(what.find(f) != std::string::npos);
  }
}

const ResolvedCall& planner(const FactorGraph& g, const std::string& name) {
  for (const ResolvedCall& p : g.planners)
    if (p.entry == name) return p;
  FAIL("no planner " << name);
  return g.planners.front();
}

}  // namespace

TEST_CASE("overrides: experiment.trials changes the graph's experiment call", "[overrides]") {
  FactorGraph g = compile();
  REQUIRE(g.experiment.integer("trials") == 1);
  const FactorGraph before = g;
  apply_override(g, default_registry(), "experiment.trials=2");
  CHECK(g.experiment.integer("trials") == 2);
  CHECK_FALSE(g.experiment.find("trials")->defaulted);
  // Nothing else moved.
  CHECK(g.inference == before.inference);
  CHECK(g.planners == before.planners);
  CHECK(g.experiment.integer("iterations") == 200);
  // Spaces around the key and the value are allowed; the last assignment wins.
  apply_override(g, default_registry(), "  experiment.trials = 7 ");
  CHECK(g.experiment.integer("trials") == 7);
}

TEST_CASE("overrides: infer.burnin changes the inference settings", "[overrides]") {
  FactorGraph g = compile();
  REQUIRE(g.inference.entry == "weighted_plan");
  REQUIRE(g.inference.integer("burnin") == 10);
  const ResolvedCall experiment = g.experiment;
  apply_override(g, default_registry(), "infer.burnin=5");
  CHECK(g.inference.integer("burnin") == 5);
  CHECK(g.inference.integer("samples") == 2);
  CHECK(g.experiment == experiment);
  // A real-valued setting of the approach.
  apply_override(g, default_registry(), "infer.epsilon=0.2");
  CHECK(g.inference.number("epsilon") == 0.2);
  // The graph still builds an inference program.
  CHECK(build_inference_program(g, default_registry()).ok());
}

TEST_CASE("overrides: a planner's block changes only that planner of the chain", "[overrides]") {
  FactorGraph g = compile();
  REQUIRE(g.planners.size() == 2);
  REQUIRE(planner(g, "pbvi").integer("beliefs") == 20);
  apply_override(g, default_registry(), "pbvi.beliefs=100");
  CHECK(planner(g, "pbvi").integer("beliefs") == 100);
  CHECK(planner(g, "pbvi").integer("backups") == 5);
  CHECK(planner(g, "bpi").integer("iterations") == 1);
  apply_override(g, default_registry(), "bpi.iterations=3");
  CHECK(planner(g, "bpi").integer("iterations") == 3);
  CHECK(planner(g, "pbvi").integer("beliefs") == 100);
  // Order in the chain is kept.
  CHECK(g.planners[0].entry == "pbvi");
  CHECK(g.planners[1].entry == "bpi");
}

TEST_CASE("overrides: the world block sets the world-model prior's parameters", "[overrides]") {
  FactorGraph g = compile();
  const auto world = [&]() -> const ResolvedCall& {
    for (const GraphFactor& f : g.factors)
      if (f.role == FactorRole::world_prior && f.entry) return *f.entry;
    FAIL("no world prior");
    return g.experiment;
  };
  REQUIRE(world().entry == "ipomdp");
  CHECK(world().word("sampler") == "weak_limit");
  apply_override(g, default_registry(), "world.sampler=beam");
  CHECK(world().word("sampler") == "beam");
  apply_override(g, default_registry(), "world.truncation=12");
  CHECK(world().integer("truncation") == 12);
  check_rejected("world.sampler=gibbs", {"world.sampler", "gibbs"});
  check_rejected("world.nonesuch=1", {"world.nonesuch", "'nonesuch'"});
}

TEST_CASE("overrides: words, formulas and action rules are set like the spec sets them", "[overrides]") {
  FactorGraph g = compile();
  apply_override(g, default_registry(), "experiment.episode_end=cap");
  CHECK(g.experiment.word("episode_end") == "cap");
  apply_override(g, default_registry(), "experiment.expert_probability=0.25");
  const Value& p = g.experiment.at("expert_probability");
  REQUIRE(p.type == Value::Type::formula);
  CHECK(p.formula->evaluate({{"n", 3.0}, {"N", 200.0}}) == 0.25);
  apply_override(g, default_registry(), "experiment.act=greedy_mean");
  CHECK(g.experiment.call("act").entry == "greedy_mean");
  apply_override(g, default_registry(), "experiment.act=epsilon_greedy");
  CHECK(g.experiment.call("act").entry == "epsilon_greedy");
  CHECK(g.experiment.call("act").number("epsilon") == 0.1);  // its own defaults filled in
}

TEST_CASE("overrides: malformed keys, unknown blocks and names are usage errors naming the key", "[overrides]") {
  check_rejected("experiment.trials", {"experiment.trials"});  // no '='
  check_rejected("=2", {"=2"});
  check_rejected("trials=2", {"trials", "experiment.trials"});  // no block: suggests one
  check_rejected("foo.bar=1", {"foo.bar", "'foo'"});
  check_rejected("qmdp.tolerance=1", {"qmdp.tolerance", "'qmdp'"});  // not a planner of this chain
  check_rejected("experiment.nope=1", {"experiment.nope", "'nope'", "trials"});
  check_rejected("infer.pool=3", {"infer.pool", "'pool'"});  // a setting of another approach
  check_rejected("pbvi.depth=3", {"pbvi.depth", "'depth'"});
}

TEST_CASE("overrides: values of the wrong type or range are usage errors naming the key", "[overrides]") {
  check_rejected("experiment.trials=0", {"experiment.trials=0", "out of range"});
  check_rejected("experiment.trials=-3", {"experiment.trials", "out of range"});
  check_rejected("experiment.trials=two", {"experiment.trials=two", "whole number"});
  check_rejected("experiment.trials=2.5", {"experiment.trials=2.5", "whole number"});
  check_rejected("experiment.trials=", {"experiment.trials"});
  check_rejected("pbvi.beliefs=0", {"pbvi.beliefs=0", "out of range"});
  check_rejected("pbvi.tolerance=abc", {"pbvi.tolerance=abc", "number"});
  check_rejected("pbvi.tolerance=inf", {"pbvi.tolerance", "number"});
  check_rejected("pbvi.tolerance=-1", {"pbvi.tolerance", "out of range"});
  check_rejected("infer.epsilon=1.5", {"infer.epsilon", "out of range"});
  check_rejected("experiment.expert_probability=2", {"experiment.expert_probability", "out of range"});
  check_rejected("experiment.episode_end=sometimes", {"experiment.episode_end=sometimes", "choices"});
  check_rejected("experiment.act=teleport", {"experiment.act=teleport"});
}

TEST_CASE("overrides: a value that breaks the block's cross-check is a usage error naming the key", "[overrides]") {
  check_rejected("experiment.update_every=500", {"experiment.update_every=500", "update_every", "iterations"});
  check_rejected("experiment.iterations=50", {"experiment.iterations=50", "update_every"});
  check_rejected("experiment.expert_until=1000", {"experiment.expert_until", "expert_until"});
  // Within the bounds it is accepted.
  FactorGraph g = compile();
  apply_override(g, default_registry(), "experiment.update_every=200");
  CHECK(g.experiment.integer("update_every") == 200);
}

TEST_CASE("overrides: a rejected override leaves the graph as it was", "[overrides]") {
  FactorGraph g = compile();
  const ResolvedCall before = g.experiment;
  CHECK_THROWS_AS(apply_override(g, default_registry(), "experiment.update_every=500"), UsageError);
  CHECK(g.experiment == before);
}

TEST_CASE("overrides: two settings that fit together are accepted in either order", "[overrides]") {
  // `--set experiment.iterations=50 --set experiment.update_every=10`: the first alone breaks the
  // cross-check against the spec's update_every = 100; the block is checked once, after both.
  for (const bool reversed : {false, true}) {
    FactorGraph g = compile();
    std::vector<std::string> sets = {"experiment.iterations=50", "experiment.update_every=10"};
    if (reversed) std::swap(sets[0], sets[1]);
    CHECK_NOTHROW(apply_overrides(g, default_registry(), sets));
    CHECK(g.experiment.integer("iterations") == 50);
    CHECK(g.experiment.integer("update_every") == 10);
  }
  // One at a time, the first is checked on its own and rejected.
  FactorGraph g = compile();
  CHECK_THROWS_AS(apply_override(g, default_registry(), "experiment.iterations=50"), UsageError);
}

TEST_CASE("overrides: the joint approach's default schedule follows an overridden burn-in", "[overrides]") {
  // With no `couple` statement the joint approach's coupling is counts with
  // a = geometric(0.1 → 10) over the burn-in (sweeps = burnin). Overriding infer.burnin keeps the
  // schedule in step with it, so a reaches 10 at the end of a shortened burn-in too.
  FactorGraph g = compile(R"(
environment tiger = tiger;
infer joint { burnin = 500; samples = 2; thin = 1; pool = 2; }
plan pbvi(beliefs = 20, backups = 5), bpi(iterations = 1);
experiment { trials = 1; iterations = 200; update_every = 100; }
)");
  const auto sweeps_of_schedule = [](const FactorGraph& graph) {
    const GraphFactor* f = graph.factor(FactorRole::coupling);
    REQUIRE(f);
    REQUIRE(f->scale.has_value());
    REQUIRE(f->scale->type == Value::Type::call);
    return f->scale->call->integer("sweeps");
  };
  REQUIRE(sweeps_of_schedule(g) == 500);
  apply_override(g, default_registry(), "infer.burnin=50");
  CHECK(g.inference.integer("burnin") == 50);
  CHECK(sweeps_of_schedule(g) == 50);
}
