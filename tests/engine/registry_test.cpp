// The registry: the built-in table, registration rules, the factories (environments, planners,
// schedules, prior kernels), the generated reference, and docs/language.md kept equal to it.
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>
#include <unistd.h>

#include "inference/ipomdp_posterior.hpp"
#include "inference/planning/planner.hpp"
#include "lang/lang_helpers.hpp"
#include "lang/lower.hpp"
#include "engine/ipomdp_settings.hpp"
#include "engine/kernel.hpp"
#include "engine/registry.hpp"
#include "stdlib/domains/builtin.hpp"

using namespace ppi;

namespace {

std::vector<std::string> names_of(const Registry& r, EntryKind k) {
  std::vector<std::string> out;
  for (std::string_view n : r.names(k)) out.emplace_back(n);
  return out;
}

}  // namespace

TEST_CASE("registry: the built-ins of every kind", "[registry]") {
  const Registry& r = default_registry();
  CHECK(names_of(r, EntryKind::expert) == std::vector<std::string>{"optimal", "policy_file", "epsilon_greedy", "noisy", "cross_entropy", "none"});
  CHECK(names_of(r, EntryKind::world_prior) == std::vector<std::string>{"ipomdp", "finite"});
  CHECK(names_of(r, EntryKind::policy_prior) == std::vector<std::string>{"ifsc", "finite_fsc", "uniform"});
  CHECK(names_of(r, EntryKind::hyperprior) == std::vector<std::string>{"gamma", "dirichlet", "fixed"});
  CHECK(names_of(r, EntryKind::coupling) == std::vector<std::string>{"delta_plan", "exp_value", "smoothed", "counts"});
  CHECK(names_of(r, EntryKind::schedule) == std::vector<std::string>{"constant", "linear", "geometric", "exponential"});
  CHECK(names_of(r, EntryKind::planner) == std::vector<std::string>{"pbvi", "bpi", "qmdp"});
  CHECK(names_of(r, EntryKind::approach) == std::vector<std::string>{"ipomdp", "weighted_plan", "weighted_policy", "joint", "em"});
  CHECK(names_of(r, EntryKind::settings) == std::vector<std::string>{"experiment"});
  for (const Entry* e : r.all()) {
    INFO(e->name);
    CHECK_FALSE(e->doc.empty());
    CHECK(e->origin == "built-in");
    for (const Param& p : e->params) CHECK_FALSE(p.doc.empty());
  }
}

TEST_CASE("registry: environments are the built-in problems' own schema, plus pomdp(file) and the simulators", "[registry]") {
  const Registry& r = default_registry();
  const auto& builtins = domains::builtin_problems();
  const auto envs = r.entries(EntryKind::environment);
  REQUIRE(envs.size() == builtins.size() + 2);
  CHECK(envs.back()->name == "snake");
  CHECK(envs.back()->environment().simulator);
  CHECK_FALSE(envs.back()->environment().make);
  for (std::size_t i = 0; i < builtins.size(); ++i) {
    const domains::BuiltinInfo& b = builtins[i];
    const Entry& e = *envs[i];
    std::string spec_name = b.name;
    std::replace(spec_name.begin(), spec_name.end(), '-', '_');
    CHECK(e.name == spec_name);
    CHECK(e.doc == b.description);
    REQUIRE(e.params.size() == b.params.size());
    for (std::size_t j = 0; j < b.params.size(); ++j) {
      CHECK(e.params[j].name == b.params[j].name);
      CHECK(e.params[j].doc == b.params[j].help);
      CHECK(format_value(*e.params[j].default_value) == b.params[j].default_value);
      if (b.params[j].choices.empty()) {
        CHECK(e.params[j].min == b.params[j].min);
        CHECK(e.params[j].max == b.params[j].max);
      } else {
        CHECK(e.params[j].choices == b.params[j].choices);
      }
    }
  }
  CHECK(envs[builtins.size()]->name == "pomdp");
  const Pomdp tiger = r.find(EntryKind::environment, "tiger")->environment().make(complete_call(r, EntryKind::environment, "tiger"));
  CHECK(tiger.num_states() == 2);
  const Pomdp rs = r.find(EntryKind::environment, "rocksample")
                       ->environment().make(complete_call(r, EntryKind::environment, "rocksample",
                                                        {{"n", Value::of_integer(3)}, {"k", Value::of_integer(2)}}));
  CHECK(rs.num_states() == 3 * 3 * 4 + 1);
}

TEST_CASE("registry: defaults are the algorithms' own option defaults", "[registry]") {
  const Registry& r = default_registry();
  const PbviOptions d;
  const auto pbvi = complete_call(r, EntryKind::planner, "pbvi");
  CHECK(pbvi.integer("beliefs") == d.beliefs);
  CHECK(pbvi.integer("backups") == d.backups);
  const auto s = r.find(EntryKind::planner, "pbvi")->planner().make(pbvi);
  CHECK(s->name() == "pbvi");
  CHECK(dynamic_cast<const PbviPlanner&>(*s).options().beliefs == d.beliefs);
  const auto b = r.find(EntryKind::planner, "bpi")->planner().make(
      complete_call(r, EntryKind::planner, "bpi", {{"iterations", Value::of_integer(1)}}));
  CHECK(b->name() == "bpi");
  CHECK(dynamic_cast<const BpiPlanner&>(*b).options().iterations == 1);
  CHECK(dynamic_cast<const BpiPlanner&>(*b).options().max_nodes == default_bpi_options().max_nodes);
  CHECK(r.find(EntryKind::planner, "qmdp")->planner().make(complete_call(r, EntryKind::planner, "qmdp"))->name() == "qmdp");
  const auto world = complete_call(r, EntryKind::world_prior, "ipomdp");
  const BeamSamplerOptions w = ipomdp_default_options();
  CHECK(world.call("gamma").number("shape") == w.gamma.shape);
  CHECK(world.call("observations").number("concentration") == w.channel_prior(kObservationChannel));
  CHECK(world.call("rewards").number("concentration") == w.channel_prior(kRewardChannel));
  const RunSchedule rs;
  CHECK(complete_call(r, EntryKind::approach, "joint").integer("burnin") == rs.burn_in);
  CHECK(r.find(EntryKind::planner, "pbvi")->signature() == "pbvi(beliefs = 500, backups = 25, tolerance = 0, expansion = farthest, prune = 1e-05, init = reward)");
}

TEST_CASE("registry: schedules hit their end points exactly and are held after", "[registry]") {
  const Registry& r = default_registry();
  const auto at = [&](const char* name, std::vector<std::pair<std::string, Value>> args, long long k) {
    return scale_at(r, Value::of_call(complete_call(r, EntryKind::schedule, name, std::move(args))), k);
  };
  // The tempering endpoints: a_1 = 0.1 and a_500 = 10 exactly.
  CHECK(at("geometric", {}, 1) == 0.1);
  CHECK(at("geometric", {}, 500) == 10);
  CHECK(at("geometric", {}, 10000) == 10);
  CHECK(at("geometric", {{"sweeps", Value::of_integer(3)}}, 2) == Approx(1.0));
  CHECK(at("linear", {{"from", Value::of_real(0)}, {"to", Value::of_real(1)}, {"sweeps", Value::of_integer(11)}}, 6) == Approx(0.5));
  CHECK(at("linear", {}, 1) == 0.1);
  CHECK(at("constant", {{"value", Value::of_real(3)}}, 77) == 3);
  CHECK(at("exponential", {{"from", Value::of_real(1)}, {"rate", Value::of_real(std::log(2.0))}, {"sweeps", Value::of_integer(4)}}, 3) ==
        Approx(4.0));
  CHECK(at("exponential", {{"from", Value::of_real(1)}, {"rate", Value::of_real(std::log(2.0))}, {"sweeps", Value::of_integer(4)}}, 9) ==
        Approx(8.0));
  // A number is a constant scale; a reference is followed.
  CHECK(scale_at(r, Value::of_real(2.5), 10) == 2.5);
  const Value sched = Value::of_call(complete_call(r, EntryKind::schedule, "constant", {{"value", Value::of_real(4)}}));
  CHECK(scale_at(r, Value::of_reference(EntryKind::schedule, "a"), 1,
                 [&](std::string_view n) { return n == "a" ? &sched : nullptr; }) == 4);
  CHECK_THROWS_AS(scale_at(r, Value::of_reference(EntryKind::schedule, "zz"), 1), std::invalid_argument);
}

TEST_CASE("registry: registration rules", "[registry]") {
  Registry r;
  Entry e;
  e.name = "thing";
  e.doc = "a test entry";
  e.params = {Param::integer("n", "a count").range(1, 10).defaults_to(3)};
  Entry lacking = e;
  CHECK_THROWS_WITH(r.register_planner(lacking), Catch::Contains("it has no planner().make"));
  CHECK_THROWS_WITH(r.register_schedule(lacking), Catch::Contains("it has no schedule().value"));
  CHECK_THROWS_WITH(r.register_environment(lacking), Catch::Contains("it has no environment().make"));
  CHECK_THROWS_WITH(r.register_expert(lacking), Catch::Contains("it has no expert().make"));
  CHECK_THROWS_WITH(r.register_action_rule(lacking), Catch::Contains("it has no action_rule().make"));
  CHECK_THROWS_WITH(r.register_kernel(lacking), Catch::Contains("it has no kernel().make or kernel().make_prior"));
  Entry planner = e, schedule = e, kernel = e;
  planner.planner().make = [](const ResolvedCall&) { return std::make_shared<const QmdpPlanner>(QmdpOptions{}); };
  schedule.schedule().value = [](const ResolvedCall&, long long) { return 1.0; };
  kernel.kernel().make = [](const KernelContext&) -> std::unique_ptr<Kernel> { return nullptr; };
  r.register_planner(planner);
  CHECK(r.find(EntryKind::planner, "thing"));
  CHECK_FALSE(r.find(EntryKind::world_prior, "thing"));
  CHECK_THROWS_WITH(r.register_planner(planner), Catch::Contains("the name is taken"));
  r.register_world_prior(e);  // the same name in another kind is fine; a prior's members may all be defaults
  CHECK(r.find_any("thing").size() == 2);
  // An entry is of one kind: the part of another kind is refused, and it cannot hold two.
  Entry other = planner;
  other.name = "other_kind";
  CHECK_THROWS_WITH(r.register_schedule(other), Catch::Contains("carries the members of another kind"));
  CHECK_THROWS_WITH(r.register_hyperprior(other), Catch::Contains("carries the members of another kind"));
  CHECK_THROWS_AS(other.schedule(), std::logic_error);
  CHECK_FALSE(std::as_const(other).schedule().value);  // read as another kind: empty

  Entry bad = kernel;
  bad.name = "bad-name";
  CHECK_THROWS_WITH(r.register_kernel(bad), Catch::Contains("not a .ppl name"));
  bad.name = "repeated";
  bad.params.push_back(Param::real("n", "again").defaults_to(1.0));
  CHECK_THROWS_WITH(r.register_kernel(bad), Catch::Contains("declared twice"));
  bad.params = {Param::integer("n", "a count").range(1, 10).defaults_to(30)};
  CHECK_THROWS_WITH(r.register_kernel(bad), Catch::Contains("outside [1, 10]"));
  bad.params = {Param::real("x", "no default")};
  CHECK_THROWS_WITH(r.register_kernel(bad), Catch::Contains("neither required nor defaulted"));
  bad.params = {Param::word("w", {"a", "b"}, "a word").defaults_to(Value::of_word("c"))};
  CHECK_THROWS_WITH(r.register_kernel(bad), Catch::Contains("not one of its choices"));

  r.set_origin("libmine.so");
  schedule.name = "other";
  CHECK(r.register_schedule(schedule).origin == "libmine.so");

  CHECK_THROWS_AS(complete_call(r, EntryKind::planner, "nothing"), std::invalid_argument);
  CHECK_THROWS_AS(complete_call(r, EntryKind::planner, "thing", {{"m", Value::of_integer(1)}}), std::invalid_argument);
}

TEST_CASE("registry: parameter types read as a user reads them", "[registry]") {
  CHECK(Param::integer("n", "").range(1, 10).type_text() == "whole number in [1, 10]");
  CHECK(Param::real("x", "").above(0).type_text() == "number > 0");
  CHECK(Param::real("a", "").above(0).or_prior({"gamma", "fixed"}).type_text() == "number > 0, or ~ gamma or fixed prior");
  CHECK(Param::real("scale", "").at_least(0).or_schedule().type_text() == "number ≥ 0, or a schedule");
  CHECK(Param::word("c", {"x", "y"}, "").type_text() == "one of x, y");
  CHECK(Param::entry("p", {EntryKind::planner}, "").type_text() == "planner");
  CHECK(Param::formula("f", {"n", "N"}, "").type_text() == "expression in n or N");
}

TEST_CASE("registry: values print as .ppl, formulas with minimal parentheses", "[registry]") {
  using Op = Formula::Op;
  const Formula n = Formula::var("n"), N = Formula::var("N");
  CHECK(format_value(Value::of_formula(Formula::apply(Op::mul, {Formula::apply(Op::add, {n, Formula::constant(1)}), Formula::constant(2)}))) ==
        "(n + 1) * 2");
  CHECK(format_value(Value::of_formula(Formula::apply(Op::sub, {n, Formula::apply(Op::sub, {N, Formula::constant(1)})}))) == "n - (N - 1)");
  CHECK(format_value(Value::of_formula(Formula::apply(Op::pow, {n, Formula::constant(-1)}))) == "n ^ -1");
  CHECK(format_value(Value::of_formula(Formula::apply(Op::neg, {Formula::apply(Op::div, {n, N})}))) == "-(n / N)");
  CHECK(format_value(Value::of_real(1e-6)) == "1e-06");
  CHECK(format_value(Value::of_real(2)) == "2");
  CHECK(format_value(Value::of_text("a\"b")) == "\"a\\\"b\"");
  CHECK(format_number(0.1) == "0.1");
}

TEST_CASE("registry: the beam-sampler kernels of ipomdp and ifsc draw posterior samples", "[registry]") {
  const Registry& r = default_registry();
  const Entry* k = r.find(EntryKind::kernel, r.find(EntryKind::world_prior, "ipomdp")->factor().kernels.at("posterior"));
  REQUIRE(k);
  REQUIRE(k->kernel().make_prior);
  const auto prior = complete_call(r, EntryKind::world_prior, "ipomdp", {{"alpha", Value::of_real(1.0)}});
  const auto kernel = k->kernel().make_prior(prior);
  IohmmData data;
  data.spec.num_inputs = 2;
  data.spec.channels = {{"observation", 2, Attach::next, true}, {"reward", 2, Attach::current, true}};
  for (int e = 0; e < 3; ++e) data.episodes.push_back({{0, 1, 0, 1}, {{0, 1, 1, 0}, {1, 0, 0, 1}}});
  Rng rng = make_rng(7);
  RunSchedule schedule;
  schedule.burn_in = 5;
  schedule.samples = 3;
  schedule.thin = 2;
  const RunResult result = kernel->sample_posterior(data, schedule, rng, {});
  REQUIRE(result.samples.size() == 3);
  for (const auto& s : result.samples) {
    CHECK(s.params.alpha0 == 1.0);  // fixed by the spec
    CHECK_NOTHROW(s.params.check(data.spec));
  }
}

TEST_CASE("registry: ipomdp's sampler picks its posterior kernel, and the pick draws what the sampler it names draws", "[registry]") {
  const Registry& r = default_registry();
  const Entry& ipomdp = *r.find(EntryKind::world_prior, "ipomdp");
  const auto beam = complete_call(r, EntryKind::world_prior, "ipomdp", {{"sampler", Value::of_word("beam")}});
  const auto weak = complete_call(r, EntryKind::world_prior, "ipomdp");
  CHECK(ipomdp.kernel_for("posterior", beam) == "beam_world");
  CHECK(ipomdp.kernel_for("posterior", weak) == "sample_world");
  CHECK(ipomdp.kernel_for("em", weak).empty());
  const RoleKernel rk = resolve_role(r, beam, "posterior");
  REQUIRE(rk.kernel);
  CHECK(rk.owner == &ipomdp);
  CHECK(rk.kernel->name == "beam_world");

  IohmmData data;
  data.spec.num_inputs = 2;
  data.spec.channels = {{"observation", 2, Attach::next, true}, {"reward", 2, Attach::current, true}};
  for (int e = 0; e < 3; ++e) data.episodes.push_back({{0, 1, 0, 1}, {{0, 1, 1, 0}, {1, 0, 0, 1}}});
  RunSchedule schedule;
  schedule.burn_in = 4;
  schedule.samples = 2;
  schedule.thin = 1;
  const auto call = complete_call(r, EntryKind::world_prior, "ipomdp",
                                  {{"sampler", Value::of_word("beam")}, {"alpha", Value::of_real(1.0)}, {"gamma", Value::of_real(2.0)}});
  Rng a = make_rng(11), b = make_rng(11);
  const RunResult picked = rk.kernel->kernel().make_prior(call)->sample_posterior(data, schedule, a, {});
  const RunResult direct = world_kernel(ipomdp_schema().decode(call))->sample_posterior(data, schedule, b, {});
  REQUIRE(picked.samples.size() == direct.samples.size());
  for (std::size_t i = 0; i < picked.samples.size(); ++i) {
    CHECK(picked.samples[i].params.K == direct.samples[i].params.K);
    CHECK(picked.samples[i].params.beta == direct.samples[i].params.beta);
  }
}

TEST_CASE("registry: a kernel pick must name a word parameter and cover its choices", "[registry]") {
  Registry r;
  Entry e;
  e.name = "prior";
  e.doc = "a test prior";
  e.params = {Param::word("how", {"a", "b"}, "which kernel").defaults_to(Value::of_word("a")),
              Param::integer("n", "a count").range(1, 10).defaults_to(3)};
  e.factor().kernels = {{"posterior", "ka"}};
  Entry no_role = e;
  no_role.factor().kernel_picks = {{"em", {"how", {{"a", "ka"}, {"b", "kb"}}}}};
  CHECK_THROWS_WITH(r.register_world_prior(no_role), Catch::Contains("the role is not in kernels"));
  Entry not_word = e;
  not_word.factor().kernel_picks = {{"posterior", {"n", {{"a", "ka"}}}}};
  CHECK_THROWS_WITH(r.register_world_prior(not_word), Catch::Contains("not a word parameter"));
  Entry uncovered = e;
  uncovered.factor().kernel_picks = {{"posterior", {"how", {{"a", "ka"}}}}};
  CHECK_THROWS_WITH(r.register_world_prior(uncovered), Catch::Contains("has no kernel for how = b"));
  e.factor().kernel_picks = {{"posterior", {"how", {{"a", "ka"}, {"b", "kb"}}}}};
  const Entry& ok = r.register_world_prior(e);
  CHECK(ok.kernel_for("posterior", complete_call(r, EntryKind::world_prior, "prior", {{"how", Value::of_word("b")}})) == "kb");
  CHECK(ok.kernel_for("posterior", complete_call(r, EntryKind::world_prior, "prior")) == "ka");
}

TEST_CASE("registry: the reference in text, JSON and markdown lists every entry", "[registry]") {
  const Registry& r = default_registry();
  const std::string text = registry_text(r), md = registry_markdown(r);
  const nlohmann::json j = registry_json(r);
  REQUIRE(j.size() == r.size());
  for (const Entry* e : r.all()) {
    CHECK_THAT(text, Catch::Contains(e->signature()));
    CHECK_THAT(md, Catch::Contains(fmt::format("#### `{}` ({})", e->name, kind_name(e->kind))));
  }
  CHECK(j[0]["kind"] == "environment");
  CHECK(registry_text(r, {"pbvi"}) == "planners:\n  pbvi(beliefs = 500, backups = 25, tolerance = 0, expansion = farthest, prune = 1e-05, init = reward)\n"
                                       "      point-based value iteration over a fixed belief set (Pineau, Gordon & Thrun 2003)\n"
                                       "      beliefs: whole number in [1, 10000000], default 500: size of the belief set expanded from b0 before the first backup\n"
                                       "      backups: whole number in [1, 1000000], default 25: backups; Γ_0 = the one-step rewards counts as the first\n"
                                       "      tolerance: number ≥ 0, default 0: stop once no belief's value changes by more (0: run every backup)\n"
                                       "      expansion: one of farthest, ssea, default farthest: belief set: farthest successor ≥ 0.05 away (L1) or Pineau et al.'s SSEA\n"
                                       "      prune: number ≥ 0, default 1e-05: after each backup drop vectors costing ≤ prune·max|Γ| at every belief (0: keep all)\n"
                                       "      init: one of reward, blind, default reward: Γ_0: the one-step rewards (V_Γ is the backups-step value) or the blind policies' values (V_Γ is a lower bound on V*)\n");
}

TEST_CASE("docs: the registry reference in docs/language.md is the current `ppi kernels --markdown`", "[registry][docs]") {
  const std::string doc = lang_test::read_file(lang_test::source_dir() / "docs" / "language.md");
  const std::string begin = "<!-- BEGIN GENERATED: ppi kernels --markdown -->\n";
  const std::string end = "<!-- END GENERATED -->";
  const auto b = doc.find(begin), e = doc.find(end);
  REQUIRE(b != std::string::npos);
  REQUIRE(e != std::string::npos);
  const std::string section = doc.substr(b + begin.size(), e - b - begin.size());
  if (lang_test::updating_golden()) {
    lang_test::write_file(lang_test::source_dir() / "docs" / "language.md",
                          doc.substr(0, b + begin.size()) + registry_markdown(default_registry()) + doc.substr(e));
    return;
  }
  INFO("regenerate with PPI_UPDATE_GOLDEN=1 ppi_tests \"[docs]\" (or paste `ppi kernels --markdown` between the markers)");
  CHECK(section == registry_markdown(default_registry()));
}

TEST_CASE("registry: every entry's example is a spec that checks", "[registry][docs]") {
  const auto dir = std::filesystem::temp_directory_path() / ("ppi_examples_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "expert_policy.json") << "{}\n";
  ppi::lang::CompileOptions options;
  options.check.search_path = {PPI_PROBLEMS_DIR};
  for (const Entry* e : default_registry().all()) {
    CHECK_FALSE(e->example.empty());
    if (e->example.empty()) continue;
    INFO(kind_name(e->kind) << " " << e->name << ": " << e->example);
    std::ofstream(dir / "example.ppl") << e->example << "\n";
    const auto c = ppi::lang::compile_file(dir / "example.ppl", default_registry(), options);
    INFO(ppi::lang::render(c.sources, c.diagnostics));
    REQUIRE(c.ok());
    if (e->kind == EntryKind::kernel) {
      // A kernel is not named in specs: its example is a spec whose program runs it.
      bool used = false;
      for (const auto& ph : c.program->phases)
        for (const auto& k : ph.steps) used = used || k.kernel == e->name;
      CHECK(used);
    } else {
      CHECK_THAT(std::string(c.sources.text(c.root)), Catch::Contains(e->name));
    }
  }
  std::filesystem::remove_all(dir);
}
