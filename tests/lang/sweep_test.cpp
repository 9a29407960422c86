// Sweeps: the grammar of `sweep { ... }`, the cells it expands to (order, names, the values put in
// place), and the errors of a malformed sweep or of one cell, each at its place in the file.
#include <catch2/catch.hpp>

#include "engine/registry.hpp"
#include "lang/lower.hpp"
#include "lang/sweep.hpp"
#include "lang_helpers.hpp"

using namespace lang_test;

namespace {

ppi::lang::Compilation compile_sweep(const std::string& text, bool sweep = true) {
  ppi::lang::CompileOptions o;
  o.sweep = sweep;
  return ppi::lang::compile_text("grid.ppl", text, ppi::default_registry(), o);
}

std::string rendered(const ppi::lang::Compilation& c) { return render(c.sources, c.diagnostics); }

}  // namespace

TEST_CASE("sweep: parses, prints back and keeps every value's span", "[sweep]") {
  SourceManager sm;
  const FileId id = sm.add_file("g.ppl", "sweep {\n  environment = tiger, rocksample(n = 4, k = 2);\n  pbvi.beliefs = 100, 500;\n}\n");
  const ParseResult p = parse(sm, id);
  INFO(render(sm, p.diagnostics));
  REQUIRE(p.ok());
  const auto* sw = ppi::lang::find_sweep(p.spec);
  REQUIRE(sw);
  REQUIRE(sw->axes.size() == 2);
  CHECK(sw->axes[0].text() == "environment");
  CHECK(sw->axes[1].text() == "pbvi.beliefs");
  REQUIRE(sw->axes[0].values.size() == 2);
  CHECK(sm.position(sw->axes[0].values[1].span()).col == 24);
  const std::string printed = format_spec(p.spec);
  CHECK(printed == "sweep {\n  environment = tiger, rocksample(n = 4, k = 2);\n  pbvi.beliefs = 100, 500;\n}\n");
  SourceManager sm2;
  const ParseResult again = parse(sm2, sm2.add_file("g.ppl", printed));
  REQUIRE(again.ok());
  CHECK(print_tree(again.spec, sm2, {false}) == print_tree(p.spec, sm, {false}));
}

TEST_CASE("sweep: syntax errors are positioned", "[sweep]") {
  SourceManager sm;
  const ParseResult p = parse(sm, sm.add_file("g.ppl", "sweep {\n  environment = tiger network;\n}\n"));
  REQUIRE_FALSE(p.ok());
  CHECK_THAT(render(sm, p.diagnostics), Catch::Contains("g.ppl:2:22: error: expected ',' or ';' after the axis's value"));
}

TEST_CASE("sweep: the cells are every combination, the first axis slowest, each a spec of its own", "[sweep]") {
  const auto c = compile_sweep(
      "experiment { trials = 2; iterations = 200; }\n"
      "sweep {\n  environment = tiger, network;\n  infer = ipomdp, joint(burnin = 20), em;\n  pbvi.beliefs = 50, 60;\n}\n");
  INFO(rendered(c));
  REQUIRE(c.sweep_ok());
  REQUIRE(c.cells.size() == 12);
  CHECK(c.cells[0].cell.name == "tiger-ipomdp-beliefs_50");
  CHECK(c.cells[1].cell.name == "tiger-ipomdp-beliefs_60");
  CHECK(c.cells[3].cell.name == "tiger-joint-beliefs_60");
  CHECK(c.cells[11].cell.name == "network-em-beliefs_60");
  CHECK(c.cells[3].cell.label() == "environment = tiger, infer = joint(burnin = 20), pbvi.beliefs = 60");
  CHECK(c.cells[3].cell.variant() == "pbvi.beliefs=60");  // one joint on the axis: the approach is the column
  CHECK(c.cells[0].cell.variant() == "pbvi.beliefs=50");
  // The values are in each cell's checked spec.
  const auto& cell = c.cells[3];
  CHECK(cell.checked.environment.value.entry == "tiger");
  CHECK(cell.checked.infer.value.entry == "joint");
  CHECK(cell.checked.infer.value.at("burnin").integer == 20);
  CHECK(cell.checked.planners[0].at("beliefs").integer == 60);
  CHECK(cell.checked.experiment.value.at("trials").integer == 2);
  // An approach's own defaults: em fits a finite model, joint gets the iFSC and its coupling.
  CHECK(c.cells[4].checked.world.value.entry == "finite");
  CHECK(cell.checked.policy.has_value());
  CHECK(cell.checked.coupling.has_value());
  CHECK(c.cells[6].checked.environment.value.entry == "network");
  CHECK_FALSE(c.cells[0].checked.policy.has_value());
}

TEST_CASE("sweep: an approach on its axis twice is told apart by its settings", "[sweep]") {
  const auto c = compile_sweep("sweep { infer = joint, joint(burnin = 20), ipomdp(burnin = 30); }\n");
  REQUIRE(c.sweep_ok());
  REQUIRE(c.cells.size() == 3);
  CHECK(c.cells[0].cell.variant() == "defaults");
  CHECK(c.cells[1].cell.variant() == "burnin = 20");
  CHECK(c.cells[2].cell.variant().empty());
}

TEST_CASE("sweep: an axis with one value does not name the cells", "[sweep]") {
  const auto c = compile_sweep("sweep { infer = ipomdp, em; experiment.trials = 3; }\n");
  REQUIRE(c.sweep_ok());
  REQUIRE(c.cells.size() == 2);
  CHECK(c.cells[0].cell.name == "ipomdp");
  CHECK(c.cells[1].cell.name == "em");
  CHECK(c.cells[1].cell.variant().empty());
  CHECK(c.cells[1].cell.overrides() == std::vector<std::string>{"experiment.trials=3"});
}

TEST_CASE("sweep: a statement the spec declares is replaced, keeping its name", "[sweep]") {
  const auto c = compile_sweep(
      "environment env = tiger;\nexpert demo = optimal(env, pbvi(beliefs = 50));\n"
      "sweep { environment = shuttle, network; world = ipomdp(truncation = 20), ipomdp(truncation = 30); }\n");
  INFO(rendered(c));
  REQUIRE(c.sweep_ok());
  REQUIRE(c.cells.size() == 4);
  CHECK(c.cells[0].checked.environment.name == "env");
  CHECK(c.cells[0].checked.environment.value.entry == "shuttle");
  CHECK(c.cells[2].checked.environment.value.entry == "network");
  CHECK(c.cells[1].checked.world.value.at("truncation").integer == 30);
  CHECK(c.cells[1].cell.name == "shuttle-ipomdp_truncation_30");
}

TEST_CASE("sweep: malformed sweeps are errors at their place", "[sweep]") {
  {
    const auto c = compile_sweep("sweep { enviroment = tiger; }\n");
    CHECK_FALSE(c.sweep_ok());
    CHECK_THAT(rendered(c), Catch::Contains("grid.ppl:1:9: error: unknown sweep axis 'enviroment'; did you mean 'environment'?"));
  }
  {
    const auto c = compile_sweep("sweep { infer = ipomdp; infer = em; }\n");
    CHECK_THAT(rendered(c), Catch::Contains("1:25: error: sweep axis 'infer' is given twice") && Catch::Contains("1:9: note: first given here"));
  }
  {
    const auto c = compile_sweep("sweep { world = 3; infer = joint(20); }\n");
    const std::string r = rendered(c);
    CHECK_THAT(r, Catch::Contains("1:17: error: a value of sweep axis 'world' is a call"));
    CHECK_THAT(r, Catch::Contains("1:28: error: the settings of an approach in a sweep are named"));
  }
  {
    const auto c = compile_sweep("sweep { }\n");
    CHECK_THAT(rendered(c), Catch::Contains("1:1: error: a sweep needs at least one axis"));
  }
  {
    const auto c = compile_sweep("sweep { infer = em; }\nsweep { infer = joint; }\n");
    CHECK_THAT(rendered(c), Catch::Contains("2:1: error: a spec has one sweep statement"));
  }
  {  // 11^4 cells
    std::string values = "1";
    for (int i = 2; i <= 11; ++i) values += ", " + std::to_string(i);
    const auto c = compile_sweep("sweep { experiment.trials = " + values + "; infer.burnin = " + values + "; pbvi.beliefs = " + values +
                                 "; pbvi.backups = " + values + "; }\n");
    CHECK_THAT(rendered(c), Catch::Contains("error: this sweep has more than 10000 cells"));
    CHECK(c.cells.empty());
  }
}

TEST_CASE("sweep: a cell's errors point at its values and name the cell, shared ones are said once", "[sweep]") {
  const auto c = compile_sweep(
      "world M ~ ipomdp();\nexperiment { trials = 0; }\n"
      "sweep {\n  environment = tiger, netwrk;\n  infer = ipomdp, em;\n  pbvi.belief = 50;\n}\n");
  const std::string r = rendered(c);
  INFO(r);
  CHECK_FALSE(c.sweep_ok());
  CHECK(c.cells.empty());
  // The shared error (trials = 0) once, although every cell has it.
  std::size_t count = 0;
  for (std::size_t at = r.find("'trials' of experiment"); at != std::string::npos; at = r.find("'trials' of experiment", at + 1)) ++count;
  CHECK(count == 1);
  CHECK_THAT(r, Catch::Contains("grid.ppl:4:24: error: unknown environment 'netwrk'") || Catch::Contains("grid.ppl:4:24: error:"));
  CHECK_THAT(r, Catch::Contains("note: in sweep cell 3 of 4 (environment = netwrk, infer = ipomdp, pbvi.belief = 50)"));
}

TEST_CASE("sweep: a cell whose approach does not fit a declared prior is named", "[sweep]") {
  const auto c = compile_sweep("world M ~ ipomdp();\nsweep { infer = ipomdp, em; }\n");
  const std::string r = rendered(c);
  CHECK_THAT(r, Catch::Contains("grid.ppl:1:11: error: infer em needs a world-model prior with a kernel for 'em'") &&
                    Catch::Contains("grid.ppl:2:25: note: infer em is chosen here") &&
                    Catch::Contains("note: in sweep cell 2 of 2 (infer = em)"));
}

TEST_CASE("sweep: a setting axis is checked as --set checks it, the error at the value", "[sweep]") {
  const auto c = compile_sweep("sweep {\n  infer = ipomdp;\n  pbvi.belief = 50, 100;\n  infer.burnin = -1;\n}\n");
  const std::string r = rendered(c);
  INFO(r);
  CHECK_THAT(r, Catch::Contains("grid.ppl:3:17: error: sweep axis pbvi.belief: pbvi has no setting 'belief'"));
  CHECK_THAT(r, Catch::Contains("grid.ppl:3:21: error: sweep axis pbvi.belief"));
}

TEST_CASE("sweep: a spec with a sweep is not a single experiment", "[sweep]") {
  const auto c = compile_sweep("sweep { infer = ipomdp, em; }\n", /*sweep=*/false);
  CHECK(c.is_sweep);
  CHECK_FALSE(c.ok());
  CHECK_THAT(rendered(c), Catch::Contains("grid.ppl:1:1: error: this spec is a sweep (a grid of experiments): run it with `ppi sweep`"));
  const auto plain = compile_sweep("infer ipomdp;\n");
  CHECK_FALSE(plain.is_sweep);
  CHECK(plain.ok());
  CHECK(plain.cells.empty());
}
