// The checker: a golden test per diagnostic (tests/lang/golden/check_bad/*.ppl -> *.err, the exact
// rendered diagnostics; check_warn/ for specs that pass with warnings), and unit tests of name
// resolution, defaults, constant folding and the typed result. PPI_UPDATE_GOLDEN=1 regenerates
// the expected files (then review the diff).
#include <catch2/catch.hpp>

#include <set>

#include "lang/ast_printer.hpp"
#include "lang/check.hpp"
#include "lang/check_errors.hpp"
#include "lang_helpers.hpp"

using namespace lang_test;
using ppi::EntryKind;
using ppi::Value;

namespace {

struct Checked {
  SourceManager sm;
  ParseResult parsed;
  ppi::lang::CheckResult result;
  std::string rendered;
};

Checked check_text(const std::string& text, const ppi::lang::CheckOptions& options = {}) {
  Checked c;
  const FileId id = c.sm.add_file("spec.ppl", text);
  c.parsed = parse(c.sm, id);
  INFO(render(c.sm, c.parsed.diagnostics));
  REQUIRE(c.parsed.ok());
  c.result = ppi::lang::check(c.parsed.spec, c.sm, ppi::default_registry(), options);
  c.rendered = render(c.sm, c.result.diagnostics);
  return c;
}

Checked check_file(const fs::path& file, const std::string& display) {
  Checked c;
  std::string why;
  const auto id = c.sm.load(file, &why, display);
  REQUIRE(id);
  c.parsed = parse(c.sm, *id);
  INFO(render(c.sm, c.parsed.diagnostics));
  REQUIRE(c.parsed.ok());  // a checker test must be free of syntax errors
  c.result = ppi::lang::check(c.parsed.spec, c.sm, ppi::default_registry());
  c.rendered = render(c.sm, c.result.diagnostics);
  return c;
}

}  // namespace

TEST_CASE("golden: every malformed spec gives its exact checker diagnostics", "[check][golden]") {
  const auto files = ppl_files(golden_dir() / "check_bad");
  REQUIRE(files.size() >= 25);
  std::set<std::string> first_messages;
  for (const fs::path& f : files) {
    INFO("spec " << f.string());
    const Checked c = check_file(f, "check_bad/" + f.filename().string());
    CHECK_FALSE(c.result.ok());
    CHECK(error_count(c.result.diagnostics) > 0);
    // Every error carries a position in the spec (file:line:col), never a bare "error:".
    for (const auto& d : c.result.diagnostics) CHECK(d.span.valid());
    fs::path expected = f;
    expected.replace_extension(".err");
    compare_with_golden(expected, c.rendered);
    first_messages.insert(c.result.diagnostics.empty() ? "" : c.result.diagnostics.front().message);
  }
  // Each file shows a different diagnostic.
  CHECK(first_messages.size() == files.size());
}

TEST_CASE("golden: specs with warnings pass and print them", "[check][golden]") {
  const auto files = ppl_files(golden_dir() / "check_warn");
  REQUIRE(files.size() >= 2);
  for (const fs::path& f : files) {
    INFO("spec " << f.string());
    const Checked c = check_file(f, "check_warn/" + f.filename().string());
    CHECK(c.result.ok());
    CHECK_FALSE(c.result.diagnostics.empty());
    for (const auto& d : c.result.diagnostics) CHECK(d.severity == Severity::warning);
    fs::path expected = f;
    expected.replace_extension(".err");
    compare_with_golden(expected, c.rendered);
  }
}

TEST_CASE("check: an empty spec is the paper's default experiment, every default filled in", "[check]") {
  const Checked c = check_text("");
  REQUIRE(c.result.ok());
  CHECK(c.result.diagnostics.empty());
  const auto& s = *c.result.spec;
  CHECK(s.environment.name == "tiger");
  CHECK(s.environment.value.entry == "tiger");
  CHECK(s.environment.defaulted);
  CHECK(s.world.value.entry == "ipomdp");
  CHECK(s.infer.value.entry == "joint");
  REQUIRE(s.policy);
  CHECK(s.policy->value.entry == "ifsc");
  REQUIRE(s.coupling);
  CHECK(s.coupling->value.entry == "counts");
  // The default schedule is geometric 0.1 -> 10 over the burn-in.
  const Value& scale = s.coupling->value.at("scale");
  REQUIRE(scale.type == Value::Type::call);
  CHECK(scale.call->entry == "geometric");
  CHECK(scale.call->integer("sweeps") == s.infer.value.integer("burnin"));
  CHECK(s.expert.value.entry == "optimal");
  CHECK(s.expert.value.at("environment").text == "tiger");
  REQUIRE(s.planners.size() == 1);
  CHECK(s.planners[0].entry == "pbvi");
  CHECK(s.experiment.value.integer("iterations") == 2500);
  CHECK(s.defaulted() == std::vector<std::string>{"environment", "expert", "world", "policy", "couple", "infer", "plan", "experiment"});
}

TEST_CASE("check: defaults follow the approach", "[check]") {
  SECTION("weighted_plan: the uniform policy prior and delta_plan") {
    const Checked c = check_text("environment t = tiger; infer weighted_plan;");
    REQUIRE(c.result.ok());
    CHECK(c.result.spec->policy->value.entry == "uniform");
    CHECK(c.result.spec->coupling->value.entry == "delta_plan");
  }
  SECTION("weighted_policy: ifsc and exp_value(scale = 1)") {
    const Checked c = check_text("environment t = tiger; infer weighted_policy;");
    REQUIRE(c.result.ok());
    CHECK(c.result.spec->policy->value.entry == "ifsc");
    CHECK(c.result.spec->coupling->value.entry == "exp_value");
    CHECK(c.result.spec->coupling->value.number("scale") == 1);
  }
  SECTION("ipomdp and em: no policy prior") {
    const Checked a = check_text("environment t = tiger; infer ipomdp;");
    REQUIRE(a.result.ok());
    CHECK_FALSE(a.result.spec->policy);
    const Checked b = check_text("environment t = tiger; world F ~ finite(states = 2); infer em;");
    REQUIRE(b.result.ok());
    CHECK_FALSE(b.result.spec->coupling);
  }
  SECTION("the joint default schedule follows a changed burn-in") {
    const Checked c = check_text("environment t = tiger; infer joint { burnin = 120; }");
    REQUIRE(c.result.ok());
    CHECK(c.result.spec->coupling->value.at("scale").call->integer("sweeps") == 120);
  }
}

TEST_CASE("check: arguments are typed, positional ones bound in signature order, defaults marked", "[check]") {
  const Checked c = check_text(
      "environment rs = rocksample(5, k = 3);\n"
      "expert e = epsilon_greedy(optimal(rs, qmdp()), 0.25);\n"
      "world M ~ ipomdp(alpha = 2 * 0.75, gamma ~ gamma(2, rate = 4));\n"
      "infer ipomdp { burnin = 2 * 50; samples = 10; }\n");
  INFO(c.rendered);
  REQUIRE(c.result.ok());
  const auto& s = *c.result.spec;
  CHECK(s.environment.value.integer("n") == 5);
  CHECK(s.environment.value.at("n").type == Value::Type::integer);
  CHECK_FALSE(s.environment.value.find("n")->defaulted);
  CHECK(s.expert.value.number("epsilon") == 0.25);
  const auto& inner = s.expert.value.call("expert");
  CHECK(inner.entry == "optimal");
  CHECK(inner.at("environment").type == Value::Type::reference);
  CHECK(inner.call("planner").entry == "qmdp");
  CHECK(s.world.value.number("alpha") == 1.5);  // folded
  const Value& g = s.world.value.at("gamma");
  REQUIRE(g.type == Value::Type::call);
  CHECK(g.prior);
  CHECK(g.call->number("shape") == 2);
  CHECK(g.call->number("rate") == 4);
  CHECK(s.world.value.find("observations")->defaulted);
  CHECK(s.infer.value.integer("burnin") == 100);
  CHECK(s.infer.value.find("thin")->defaulted);
}

TEST_CASE("check: protocol expressions keep n and N, folding constants around them", "[check]") {
  const Checked c = check_text("environment t = tiger; experiment { expert_probability = (1 - 0.5) * n / N; expert_until = N - 2 * 100; }");
  INFO(c.rendered);
  REQUIRE(c.result.ok());
  const Value& p = c.result.spec->experiment.value.at("expert_probability");
  REQUIRE(p.type == Value::Type::formula);
  CHECK(p.formula->depends_on("n"));
  CHECK(p.formula->evaluate({{"n", 1000}, {"N", 2500}}) == Approx(0.2));
  CHECK(ppi::format_value(p) == "0.5 * n / N");
  const Value& u = c.result.spec->experiment.value.at("expert_until");
  CHECK(ppi::format_value(u) == "N - 200");
}

TEST_CASE("check: a file is found next to the spec, then on the search path", "[check]") {
  const Checked missing = check_text("environment t = pomdp(\"tiger.95.POMDP\");");
  CHECK_FALSE(missing.result.ok());
  CHECK_THAT(missing.rendered, Catch::Contains("file 'tiger.95.POMDP' not found"));
  ppi::lang::CheckOptions options;
  options.search_path = {PPI_PROBLEMS_DIR};
  const Checked found = check_text("environment t = pomdp(\"tiger.95.POMDP\");", options);
  REQUIRE(found.result.ok());
  const Value& file = found.result.spec->environment.value.at("file");
  CHECK(file.text == "tiger.95.POMDP");
  CHECK(fs::path(file.path).filename() == "tiger.95.POMDP");
  CHECK(fs::exists(file.path));
}

TEST_CASE("check: declarations shadow registry names, and the default environment can be named", "[check]") {
  // `tiger` names the declared environment here, not the built-in.
  const Checked a = check_text("environment tiger = shuttle; expert e = optimal(tiger);");
  REQUIRE(a.result.ok());
  CHECK(a.result.spec->expert.value.at("environment").text == "tiger");
  CHECK(a.result.spec->environment.value.entry == "shuttle");
  // Without an environment statement the default one is called tiger.
  const Checked b = check_text("expert e = optimal(tiger);");
  REQUIRE(b.result.ok());
}

TEST_CASE("check: a user entry registered like a built-in is resolved the same way", "[check][registry]") {
  ppi::Registry registry = ppi::make_registry();
  ppi::Entry e;
  e.name = "sticky";
  e.doc = "test prior";
  e.params = {ppi::Param::real("kappa", "self-transition bonus").at_least(0).defaults_to(5.0)};
  e.factor().kernels = {{"posterior", "sample_world"}};
  registry.register_world_prior(std::move(e));
  SourceManager sm;
  const auto parsed = parse(sm, sm.add_file("u.ppl", "environment t = tiger; world M ~ sticky(kappa = 2); infer ipomdp;"));
  REQUIRE(parsed.ok());
  const auto r = ppi::lang::check(parsed.spec, sm, registry);
  INFO(render(sm, r.diagnostics));
  REQUIRE(r.ok());
  CHECK(r.spec->world.value.entry == "sticky");
  CHECK(r.spec->world.value.number("kappa") == 2);
  // The default registry does not know it, and says so with a suggestion from its own names.
  const auto plain = ppi::lang::check(parsed.spec, sm, ppi::default_registry());
  CHECK_FALSE(plain.ok());
  CHECK(plain.diagnostics.front().message == "unknown world-model prior 'sticky'");
}

TEST_CASE("check: to_ast writes every default and reads back to the same checked spec", "[check]") {
  for (const std::string text : {"", "environment t = tiger; infer weighted_plan;",
                                 "environment g = multicolored_gridworld(colours = action); infer weighted_policy;",
                                 "environment t = tiger; schedule a = linear(sweeps = 10); schedule b = a;"
                                 " couple f(pi | M) = smoothed(scale = b); policy pi ~ finite_fsc(nodes = 3);",
                                 "environment t = tiger; world F ~ finite(states = 2, rewards = 0.5); infer em { tolerance = 1e-8; }",
                                 "environment t = tiger; experiment { expert_probability = -(n - N) / N / 2; }"}) {
    INFO("spec: " << text);
    const Checked c = check_text(text);
    INFO(c.rendered);
    REQUIRE(c.result.ok());
    const std::string printed = format_spec(ppi::lang::to_ast(*c.result.spec));
    INFO("printed:\n" << printed);
    const Checked again = check_text(printed);
    REQUIRE(again.result.ok());
    CHECK(format_spec(ppi::lang::to_ast(*again.result.spec)) == printed);
    const auto& x = *c.result.spec;
    const auto& y = *again.result.spec;
    CHECK(x.environment.value == y.environment.value);
    CHECK(x.expert.value == y.expert.value);
    CHECK(x.world.value == y.world.value);
    CHECK(x.infer.value == y.infer.value);
    CHECK(x.experiment.value == y.experiment.value);
    CHECK(x.planners == y.planners);
    CHECK(x.policy.has_value() == y.policy.has_value());
    if (x.policy && y.policy) CHECK(x.policy->value == y.policy->value);
    if (x.coupling && y.coupling) CHECK(x.coupling->value == y.coupling->value);
    // Nothing is a default the second time round.
    CHECK(y.defaulted().empty());
  }
}

TEST_CASE("check: diagnostics come in source order and errors in included files name the include", "[check]") {
  const Checked c = check_file(golden_dir() / "check_bad" / "all_errors_reported.ppl", "all.ppl");
  REQUIRE(c.result.diagnostics.size() >= 4);
  for (std::size_t i = 1; i < c.result.diagnostics.size(); ++i)
    CHECK(c.result.diagnostics[i - 1].span.begin <= c.result.diagnostics[i].span.begin);
  const Checked inc = check_file(golden_dir() / "check_bad" / "error_in_included_file.ppl", "inc.ppl");
  REQUIRE_FALSE(inc.result.diagnostics.empty());
  CHECK_THAT(inc.rendered, Catch::Contains("included from here"));
}

TEST_CASE("check errors: articles and every constructor's wording", "[check]") {
  using namespace ppi::lang::errors;
  CHECK(with_article("planner") == "a planner");
  CHECK(with_article("inference approach") == "an inference approach");
  CHECK(with_article("expert") == "an expert");
  CHECK(division_by_zero(Span{}).message == "division by zero");
  CHECK(unused_schedule(Span{}, "a").severity == Severity::warning);
  CHECK(kernel_not_registered(Span{}, "k", "posterior", EntryKind::world_prior, "w").message ==
        "kernel 'k', the 'posterior' kernel of world-model prior 'w', is not registered");
}
