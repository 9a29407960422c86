// Overrides of a checked spec's settings (lang/overrides.hpp; `ppi infer --set KEY=VALUE` and a
// sweep's setting axes): each block (experiment, infer, world, a planner of the chain) takes its
// parameters with the spec's own type and range checks and the block's cross-checks; the
// compiler applies them before lowering, so the graph and the program both carry them, and a bad
// one is an error naming the key.
#include "lang/overrides.hpp"

#include <catch2/catch.hpp>
#include <set>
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

lang::Compilation compile_with(const std::vector<std::string>& sets, const std::string& text = kSpec, bool sweep = false) {
  lang::CompileOptions options;
  options.overrides = sets;
  options.sweep = sweep;
  return lang::compile_text("overrides.ppl", text, default_registry(), options);
}

/// The graph of `text` compiled with the overrides `sets`.
FactorGraph compile(const std::vector<std::string>& sets = {}, const std::string& text = kSpec) {
  const lang::Compilation c = compile_with(sets, text);
  INFO(lang::render(c.sources, c.diagnostics));
  REQUIRE(c.ok());
  return *c.graph;
}

/// Compiling with the one assignment fails with an error whose message contains every fragment.
void check_rejected(const std::string& assignment, const std::vector<std::string>& fragments) {
  INFO("--set " << assignment);
  const lang::Compilation c = compile_with({assignment});
  REQUIRE_FALSE(c.ok());
  REQUIRE(c.diagnostics.size() == 1);
  const lang::Diagnostic& d = c.diagnostics.front();
  CHECK(d.severity == lang::Severity::error);
  CHECK_FALSE(d.span.valid());  // a command-line flag: nowhere in the spec to point at
  INFO("message: " << d.message);
  for (const std::string& f : fragments) CHECK(d.message.find(f) != std::string::npos);
}

/// A command line growing one --set at a time: the spec compiled again with all of them.
struct CommandLine {
  explicit CommandLine(std::string spec = kSpec) : text(std::move(spec)), g(compile({}, text)) {}
  std::string text;
  std::vector<std::string> sets;
  FactorGraph g;
  void set(const std::string& assignment) {
    sets.push_back(assignment);
    g = compile(sets, text);
  }
};

const ResolvedCall& planner(const FactorGraph& g, const std::string& name) {
  for (const ResolvedCall& p : g.planners)
    if (p.entry == name) return p;
  FAIL("no planner " << name);
  return g.planners.front();
}

}  // namespace

TEST_CASE("overrides: experiment.trials changes the graph's experiment call", "[overrides]") {
  CommandLine cl;
  FactorGraph& g = cl.g;
  REQUIRE(g.experiment.integer("trials") == 1);
  const FactorGraph before = g;
  cl.set("experiment.trials=2");
  CHECK(g.experiment.integer("trials") == 2);
  CHECK_FALSE(g.experiment.find("trials")->defaulted);
  // Nothing else moved.
  CHECK(g.inference == before.inference);
  CHECK(g.planners == before.planners);
  CHECK(g.experiment.integer("iterations") == 200);
  // Spaces around the key and the value are allowed; the last assignment wins.
  cl.set("  experiment.trials = 7 ");
  CHECK(g.experiment.integer("trials") == 7);
}

TEST_CASE("overrides: infer.burnin changes the inference settings", "[overrides]") {
  CommandLine cl;
  FactorGraph& g = cl.g;
  REQUIRE(g.inference.entry == "weighted_plan");
  REQUIRE(g.inference.integer("burnin") == 10);
  const ResolvedCall experiment = g.experiment;
  cl.set("infer.burnin=5");
  CHECK(g.inference.integer("burnin") == 5);
  CHECK(g.inference.integer("samples") == 2);
  CHECK(g.experiment == experiment);
  // A real-valued setting of the approach.
  cl.set("infer.epsilon=0.2");
  CHECK(g.inference.number("epsilon") == 0.2);
  // The graph still builds an inference program.
  CHECK(build_inference_program(g, default_registry()).ok());
}

TEST_CASE("overrides: a planner's block changes only that planner of the chain", "[overrides]") {
  CommandLine cl;
  FactorGraph& g = cl.g;
  REQUIRE(g.planners.size() == 2);
  REQUIRE(planner(g, "pbvi").integer("beliefs") == 20);
  cl.set("pbvi.beliefs=100");
  CHECK(planner(g, "pbvi").integer("beliefs") == 100);
  CHECK(planner(g, "pbvi").integer("backups") == 5);
  CHECK(planner(g, "bpi").integer("iterations") == 1);
  cl.set("bpi.iterations=3");
  CHECK(planner(g, "bpi").integer("iterations") == 3);
  CHECK(planner(g, "pbvi").integer("beliefs") == 100);
  // Order in the chain is kept.
  CHECK(g.planners[0].entry == "pbvi");
  CHECK(g.planners[1].entry == "bpi");
}

TEST_CASE("overrides: the world block sets the world-model prior's parameters", "[overrides]") {
  CommandLine cl;
  FactorGraph& g = cl.g;
  const auto world = [&]() -> const ResolvedCall& {
    for (const GraphFactor& f : g.factors)
      if (f.role == FactorRole::world_prior && f.entry) return *f.entry;
    FAIL("no world prior");
    return g.experiment;
  };
  REQUIRE(world().entry == "ipomdp");
  CHECK(world().word("sampler") == "weak_limit");
  cl.set("world.sampler=beam");
  CHECK(world().word("sampler") == "beam");
  cl.set("world.truncation=12");
  CHECK(world().integer("truncation") == 12);
  check_rejected("world.sampler=gibbs", {"world.sampler", "gibbs"});
  check_rejected("world.nonesuch=1", {"world.nonesuch", "'nonesuch'"});
}

TEST_CASE("overrides: words, formulas and action rules are set like the spec sets them", "[overrides]") {
  CommandLine cl;
  FactorGraph& g = cl.g;
  cl.set("experiment.episode_end=cap");
  CHECK(g.experiment.word("episode_end") == "cap");
  cl.set("experiment.expert_probability=0.25");
  const Value& p = g.experiment.at("expert_probability");
  REQUIRE(p.type == Value::Type::formula);
  CHECK(p.formula->evaluate({{"n", 3.0}, {"N", 200.0}}) == 0.25);
  cl.set("experiment.act=greedy_mean");
  CHECK(g.experiment.call("act").entry == "greedy_mean");
  cl.set("experiment.act=epsilon_greedy");
  CHECK(g.experiment.call("act").entry == "epsilon_greedy");
  CHECK(g.experiment.call("act").number("epsilon") == 0.1);  // its own defaults filled in
}

TEST_CASE("overrides: a formula setting takes an expression in the protocol's variables", "[overrides]") {
  CommandLine cl;
  FactorGraph& g = cl.g;
  cl.set("experiment.expert_probability=0.5 * n / N");
  const Value& p = g.experiment.at("expert_probability");
  REQUIRE(p.type == Value::Type::formula);
  CHECK(p.formula->evaluate({{"n", 50.0}, {"N", 200.0}}) == 0.125);
  CHECK(p.formula->evaluate({{"n", 200.0}, {"N", 200.0}}) == 0.5);
  // The same formula written in the spec gives the same setting.
  const std::string in_spec = std::string(kSpec).replace(std::string(kSpec).find("update_every = 100;"), 19,
                                                         "update_every = 100; expert_probability = 0.5 * n / N;");
  CHECK(compile({}, in_spec).experiment.at("expert_probability") == p);
  cl.set("experiment.expert_until=0.75*N");
  CHECK(g.experiment.at("expert_until").formula->evaluate({{"n", 0.0}, {"N", 200.0}}) == 150.0);
}

TEST_CASE("overrides: a malformed formula setting is a usage error with a caret under the fault", "[overrides]") {
  check_rejected("experiment.expert_probability=0.5 * m / N",
                 {"experiment.expert_probability=0.5 * m / N", "'m'", "\n  0.5 * m / N\n        ^"});
  check_rejected("experiment.expert_probability=0.5 * n /", {"experiment.expert_probability=0.5 * n /"});
  check_rejected("experiment.expert_probability=n / 0", {"experiment.expert_probability", "zero"});
  check_rejected("experiment.expert_probability=\"half\"", {"experiment.expert_probability"});
  check_rejected("experiment.expert_probability=3 * 2", {"experiment.expert_probability", "[0, 1]", "not 6"});
  check_rejected("experiment.expert_probability=2 * n / N", {"experiment.expert_probability", "probability"});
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
  CommandLine cl;
  FactorGraph& g = cl.g;
  cl.set("experiment.update_every=200");
  CHECK(g.experiment.integer("update_every") == 200);
}

TEST_CASE("overrides: a rejected override leaves the checked spec as it was", "[overrides]") {
  lang::Compilation c = compile_with({});
  REQUIRE(c.checked);
  lang::CheckedSpec spec = *c.checked;
  const ResolvedCall before = spec.experiment.value;
  CHECK_THROWS_AS(lang::apply_overrides(spec, default_registry(), {"experiment.trials=3", "experiment.update_every=500"}), UsageError);
  CHECK(spec.experiment.value == before);
}

TEST_CASE("overrides: two settings that fit together are accepted in either order", "[overrides]") {
  // `--set experiment.iterations=50 --set experiment.update_every=10`: the first alone breaks the
  // cross-check against the spec's update_every = 100; the block is checked once, after both.
  for (const bool reversed : {false, true}) {
    std::vector<std::string> sets = {"experiment.iterations=50", "experiment.update_every=10"};
    if (reversed) std::swap(sets[0], sets[1]);
    const FactorGraph g = compile(sets);
    CHECK(g.experiment.integer("iterations") == 50);
    CHECK(g.experiment.integer("update_every") == 10);
  }
  // Alone, the first is checked on its own and rejected.
  check_rejected("experiment.iterations=50", {"experiment.iterations=50", "update_every"});
}

TEST_CASE("overrides: the joint approach's default schedule follows an overridden burn-in", "[overrides]") {
  // With no `couple` statement the joint approach's coupling is counts with
  // a = geometric(0.1 → 10) over the burn-in (sweeps = burnin). Overriding infer.burnin keeps the
  // schedule in step with it, so a reaches 10 at the end of a shortened burn-in too.
  CommandLine cl(R"(
environment tiger = tiger;
infer joint { burnin = 500; samples = 2; thin = 1; pool = 2; }
plan pbvi(beliefs = 20, backups = 5), bpi(iterations = 1);
experiment { trials = 1; iterations = 200; update_every = 100; }
)");
  const FactorGraph& g = cl.g;
  const auto sweeps_of_schedule = [](const FactorGraph& graph) {
    const GraphFactor* f = graph.factor(FactorRole::coupling);
    REQUIRE(f);
    REQUIRE(f->scale.has_value());
    REQUIRE(f->scale->type == Value::Type::call);
    return f->scale->call->integer("sweeps");
  };
  REQUIRE(sweeps_of_schedule(g) == 500);
  cl.set("infer.burnin=50");
  CHECK(g.inference.integer("burnin") == 50);
  CHECK(sweeps_of_schedule(g) == 50);
}

TEST_CASE("overrides: the program is built from the overridden settings", "[overrides]") {
  const lang::Compilation c = compile_with({"infer.burnin=7", "infer.samples=3"});
  REQUIRE(c.ok());
  CHECK(c.program->settings.integer("burnin") == 7);
  CHECK(c.program->settings.integer("samples") == 3);
  CHECK(c.checked->infer.value.integer("burnin") == 7);
}

TEST_CASE("overrides: every cell of a sweep takes them after its own axes, and a bad one is reported once", "[overrides][sweep]") {
  const std::string sweep = std::string(kSpec) + "sweep {\n  infer = weighted_plan, ipomdp;\n  pbvi.beliefs = 30, 40;\n}\n";
  const lang::Compilation c = compile_with({"experiment.trials=3", "pbvi.backups=2"}, sweep, /*sweep=*/true);
  INFO(lang::render(c.sources, c.diagnostics));
  REQUIRE(c.sweep_ok());
  REQUIRE(c.cells.size() == 4);
  for (const lang::CompiledCell& cell : c.cells) {
    CHECK(cell.graph.experiment.integer("trials") == 3);
    CHECK(planner(cell.graph, "pbvi").integer("backups") == 2);
  }
  std::multiset<long long> beliefs;  // the axis still gives each cell its own value
  for (const lang::CompiledCell& cell : c.cells) beliefs.insert(planner(cell.graph, "pbvi").integer("beliefs"));
  CHECK(beliefs == std::multiset<long long>{30, 30, 40, 40});
  // The command line wins over an axis it sets too.
  const lang::Compilation wins = compile_with({"pbvi.beliefs=55"}, sweep, /*sweep=*/true);
  REQUIRE(wins.sweep_ok());
  for (const lang::CompiledCell& cell : wins.cells) CHECK(planner(cell.graph, "pbvi").integer("beliefs") == 55);
  const lang::Compilation bad = compile_with({"experiment.trails=3"}, sweep, /*sweep=*/true);
  CHECK_FALSE(bad.sweep_ok());
  REQUIRE(bad.diagnostics.size() == 1);
  CHECK_THAT(bad.diagnostics.front().message, Catch::Contains("has no setting 'trails'"));
  REQUIRE_FALSE(bad.diagnostics.front().notes.empty());
  CHECK_THAT(bad.diagnostics.front().notes.back().message, Catch::Contains("in sweep cell 1 of 4"));
}

TEST_CASE("overrides: a sweep axis over a formula setting gives each cell its expression", "[overrides][sweep]") {
  const std::string sweep =
      std::string(kSpec) + "sweep {\n  experiment.expert_probability = 0.25, 0.5 * n / N;\n}\n";
  const lang::Compilation c = compile_with({}, sweep, /*sweep=*/true);
  INFO(lang::render(c.sources, c.diagnostics));
  REQUIRE(c.sweep_ok());
  REQUIRE(c.cells.size() == 2);
  std::multiset<double> at_n_100;  // n = 100 of N = 200
  for (const lang::CompiledCell& cell : c.cells)
    at_n_100.insert(cell.graph.experiment.at("expert_probability").formula->evaluate({{"n", 100.0}, {"N", 200.0}}));
  CHECK(at_n_100 == std::multiset<double>{0.25, 0.25});
  std::multiset<double> at_n_200;
  for (const lang::CompiledCell& cell : c.cells)
    at_n_200.insert(cell.graph.experiment.at("expert_probability").formula->evaluate({{"n", 200.0}, {"N", 200.0}}));
  CHECK(at_n_200 == std::multiset<double>{0.25, 0.5});
  // A bad expression on an axis is one error placed at the axis.
  const lang::Compilation bad =
      compile_with({}, std::string(kSpec) + "sweep {\n  experiment.expert_probability = 0.25, 2 * n / N;\n}\n", true);
  CHECK_FALSE(bad.sweep_ok());
  REQUIRE(error_count(bad.diagnostics) >= 1);
  CHECK(bad.diagnostics.front().span.valid());
}
