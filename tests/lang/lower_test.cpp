// Lowering: golden factor graphs of every example spec (tests/lang/golden/examples/*.graph, next
// to the *.ast trees), the shape rules of Fig. 1(a)/(b), and the round trip through `explain`
// (the resolved spec printed as .ppl parses back and lowers to the same graph).
#include <catch2/catch.hpp>

#include "lang/ast_printer.hpp"
#include "lang/lower.hpp"
#include "lang_helpers.hpp"

using namespace lang_test;
using ppi::FactorRole;

namespace {

ppi::lang::CompileOptions problems_options() {
  ppi::lang::CompileOptions o;
  o.check.search_path = {PPI_PROBLEMS_DIR};
  return o;
}

ppi::lang::Compilation compile(const std::string& text) {
  auto c = ppi::lang::compile_text("spec.ppl", text, ppi::default_registry(), problems_options());
  INFO(render(c.sources, c.diagnostics));
  REQUIRE(c.ok());
  return c;
}

}  // namespace

TEST_CASE("golden: every example spec lowers to its expected factor graph", "[lower][golden]") {
  const auto files = ppl_files(source_dir() / "examples");
  REQUIRE(files.size() >= 6);
  for (const fs::path& f : files) {
    INFO("spec " << f.string());
    const auto c = ppi::lang::compile_file(f, ppi::default_registry(), problems_options());
    INFO(render(c.sources, c.diagnostics));
    REQUIRE(c.ok());
    CHECK(c.diagnostics.empty());
    compare_with_golden(golden_dir() / "examples" / (f.stem().string() + ".graph"), c.graph->to_text());
  }
}

TEST_CASE("round trip: the explained spec parses back and lowers to the same graph", "[lower]") {
  for (const fs::path& f : ppl_files(source_dir() / "examples")) {
    INFO("spec " << f.string());
    const auto c = ppi::lang::compile_file(f, ppi::default_registry(), problems_options());
    REQUIRE(c.ok());
    const std::string explained = format_spec(ppi::lang::to_ast(*c.checked));
    INFO("explained:\n" << explained);
    const auto again = ppi::lang::compile_text("explained.ppl", explained, ppi::default_registry(), problems_options());
    INFO(render(again.sources, again.diagnostics));
    REQUIRE(again.ok());
    CHECK(again.graph->to_text() == c.graph->to_text());
    CHECK(again.graph->to_dot() == c.graph->to_dot());
    CHECK(again.program->to_text() == c.program->to_text());
  }
}

TEST_CASE("lower: the graph of Fig. 1(b) with a policy prior, Fig. 1(a) without one", "[lower]") {
  SECTION("joint: five variables, five factors, the coupling on M and π_e") {
    const auto c = compile("environment t = tiger; infer joint;");
    const auto& g = *c.graph;
    CHECK(g.variables.size() == 5);
    CHECK(g.factors.size() == 5);
    const auto* f = g.factor(FactorRole::coupling);
    REQUIRE(f);
    CHECK(f->variables == std::vector<std::string>{"M", "pi_e"});
    REQUIRE(f->scale);
    CHECK_THAT(g.scale_text(), Catch::StartsWith("geometric(from = 0.1, to = 10, sweeps = 500)"));
    CHECK(g.factor(FactorRole::policy_likelihood)->variables == std::vector<std::string>{"pi_e", "D_e_a"});
  }
  SECTION("ipomdp: no policy, no D_e^a") {
    const auto c = compile("environment t = tiger; infer ipomdp;");
    CHECK_FALSE(c.graph->has_variable(ppi::kVarPolicy));
    CHECK_FALSE(c.graph->has_variable(ppi::kVarExpertActions));
    CHECK(c.graph->has_variable(ppi::kVarExpertObservations));
    CHECK(c.graph->factor(FactorRole::world_likelihood)->name == "p(D_a, D_e^{o,r} | M)");
  }
  SECTION("expert none: no expert data at all") {
    const auto c = compile("environment t = tiger; expert e = none; infer ipomdp;");
    CHECK_FALSE(c.graph->has_variable(ppi::kVarExpertObservations));
    CHECK(c.graph->factor(FactorRole::world_likelihood)->name == "p(D_a | M)");
  }
  SECTION("a named schedule is followed through references") {
    const auto c = compile("environment t = tiger; schedule a = linear(sweeps = 10); schedule b = a;"
                           " policy pi ~ ifsc(); couple f(pi | M) = smoothed(scale = b);");
    CHECK(c.graph->scale_text() == "b = a = linear(from = 0.1, to = 10, sweeps = 10)");
  }
}

TEST_CASE("lower: dot output is a graph with one node per variable and factor", "[lower]") {
  const auto c = compile("environment t = tiger;");
  const std::string dot = c.graph->to_dot();
  CHECK_THAT(dot, Catch::StartsWith("graph factor_graph {"));
  CHECK_THAT(dot, Catch::EndsWith("}\n"));
  for (const auto& v : c.graph->variables) CHECK_THAT(dot, Catch::Contains("  " + v.id + " [shape=ellipse"));
  for (const auto& f : c.graph->factors) CHECK_THAT(dot, Catch::Contains("  " + f.id + " [shape=box"));
  CHECK_THAT(dot, Catch::Contains("f_M -- pi_e;"));
  const auto j = c.graph->to_json();
  CHECK(j["variables"].size() == 5);
  CHECK(j["factors"][0]["entry"].get<std::string>().rfind("ipomdp(", 0) == 0);
}

TEST_CASE("compile: the pipeline stops at the first stage with errors", "[lower]") {
  const auto syntax = ppi::lang::compile_text("bad.ppl", "world M ~ ;", ppi::default_registry());
  CHECK_FALSE(syntax.ast);
  CHECK_FALSE(syntax.diagnostics.empty());
  const auto names = ppi::lang::compile_text("bad.ppl", "world M ~ nothing();", ppi::default_registry());
  CHECK(names.ast);
  CHECK_FALSE(names.checked);
  CHECK_FALSE(names.graph);
  CHECK_THROWS_AS(ppi::lang::compile_file("/no/such/spec.ppl", ppi::default_registry()), ppi::UsageError);
}
