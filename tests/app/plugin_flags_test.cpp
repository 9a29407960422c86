// --plugin and --problems take one value per use and may be repeated; the words after them stay
// positional arguments (`ppi kernels --plugin LIB NAME` once read NAME as a second plugin). A
// plugin's planner runs wherever a built-in one does.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "app_runner.hpp"

namespace {

const std::string kPlugin = PPI_CUSTOM_KERNEL_PLUGIN;
const std::string kSource = PPI_SOURCE_DIR;
const std::string kStickySpec = kSource + "/examples/custom_kernel/sticky.ppl";
const std::string kTigerSpec = kSource + "/examples/tiger.ppl";

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

}  // namespace

TEST_CASE("plugin flags: ppi kernels --plugin LIB NAME lists NAME from the plugin", "[cli][registry]") {
  for (const std::string& args : {"kernels --plugin " + kPlugin + " sticky_dirichlet",
                                  "kernels --plugin=" + kPlugin + " sticky_dirichlet",
                                  "kernels sticky_dirichlet --plugin " + kPlugin}) {
    INFO(args);
    const auto r = run_ppi(args);
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK_THAT(r.out, Catch::Contains("sticky_dirichlet(") && Catch::Contains("[from " + kPlugin + "]"));
    CHECK(count(r.out, "[from ") == 1);  // only the entry asked for
    CHECK_THAT(r.out, !Catch::Contains("ipomdp("));
  }
  const auto two = run_ppi("kernels --plugin " + kPlugin + " sticky_dirichlet sticky_gibbs");
  CHECK(two.status == 0);
  CHECK(count(two.out, "[from ") == 2);
  // A name the plugin does not define is a name error, not a plugin that cannot be loaded.
  const auto typo = run_ppi("kernels --plugin " + kPlugin + " sticky_dirichlett");
  CHECK(typo.status == 2);
  CHECK_THAT(typo.err, Catch::Contains("no registry entry is named 'sticky_dirichlett'; did you mean 'sticky_dirichlet'?"));
}

TEST_CASE("plugin flags: ppi check --plugin LIB SPEC and --problems DIR SPEC, in any order", "[cli][registry]") {
  for (const std::string& args : {"check --plugin " + kPlugin + " " + kStickySpec, "check " + kStickySpec + " --plugin " + kPlugin,
                                  "check --plugin " + kPlugin + " --problems " + PPI_PROBLEMS_DIR + " " + kStickySpec}) {
    INFO(args);
    const auto r = run_ppi(args);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("sticky.ppl: OK (infer ipomdp"));
  }
  for (const std::string& args : {"check --problems " + std::string(PPI_PROBLEMS_DIR) + " " + kTigerSpec,
                                  "check --problems /no/such/dir --problems " + std::string(PPI_PROBLEMS_DIR) + " " + kTigerSpec}) {
    INFO(args);
    const auto r = run_ppi(args);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("tiger.ppl: OK (infer joint"));
  }
}

TEST_CASE("plugin flags: --plugin A --plugin B loads both, in order, before the positional names", "[cli][registry]") {
  // The second file is read as a plugin (and named in the error), the name after it is not.
  const auto missing = run_ppi("kernels --plugin " + kPlugin + " --plugin /no/such/libx.so sticky_dirichlet");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.err, Catch::StartsWith("ppi: error: cannot load plugin '/no/such/libx.so': no such file"));
  // The same plugin twice: both loads happen, and the second one's names are taken.
  const auto twice = run_ppi("kernels --plugin " + kPlugin + " --plugin " + kPlugin + " sticky_dirichlet");
  CHECK(twice.status == 2);
  CHECK_THAT(twice.err, Catch::Contains("cannot register world-model prior 'sticky_dirichlet': the name is taken"));
  CHECK_THAT(twice.err, !Catch::Contains("cannot load plugin 'sticky_dirichlet'"));
  // A --plugin without a value is a usage error.
  CHECK(run_ppi("kernels --plugin").status == 2);
}

TEST_CASE("plugin planner: a planner a plugin registers runs in ppi solve, in a plan chain and as an expert's", "[cli][registry]") {
  const std::string plugin = PPI_CUSTOM_PLANNER_PLUGIN;
  const std::string spec = kSource + "/examples/custom_planner/blind.ppl";
  // On its own: tiger's best blind policy listens forever, -1 / (1 - 0.95).
  const auto solved = run_ppi("solve --plugin " + plugin + " --planner blind builtin:tiger --episodes 50 --json");
  INFO(solved.err);
  REQUIRE(solved.status == 0);
  const auto j = nlohmann::json::parse(solved.out);
  CHECK(j["planner"] == "blind");
  CHECK(j["value"].get<double>() == Approx(-20).margin(1e-6));
  CHECK(j["value_kind"] == "lower bound");
  // Without the plugin the planner is unknown, by name.
  const auto unknown = run_ppi("solve --planner blind builtin:tiger");
  CHECK(unknown.status == 2);
  CHECK_THAT(unknown.err, Catch::Contains("no planner 'blind'"));
  // In a spec: the agent's plan chain and the expert's planner.
  const std::string dir = fresh_dir("ppi-blind-plugin-run").string();
  const auto run = run_ppi("infer --plugin " + plugin + " " + spec + " --out " + dir +
                           " --force -q --trials 1 --set experiment.iterations=120 --set experiment.update_every=60"
                           " --set infer.burnin=5 --set infer.samples=2 --set infer.thin=1");
  INFO(run.err);
  REQUIRE(run.status == 0);
  std::ifstream in(dir + "/run.json");
  const auto rj = nlohmann::json::parse(in);
  CHECK(rj["status"] == "complete");
  CHECK(rj["protocol"]["expert"] == true);
  CHECK_THAT(rj["graph"].dump(), Catch::Contains("blind"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("plugin expert: an expert a plugin registers gives the demonstrations of ppi infer", "[cli][registry]") {
  const std::string plugin = PPI_CUSTOM_PLANNER_PLUGIN;
  const std::string spec = kSource + "/examples/custom_planner/repeat.ppl";
  const auto without = run_ppi("check " + spec);
  CHECK(without.status == 2);
  CHECK_THAT(without.err, Catch::Contains("'repeat'"));
  const std::string dir = fresh_dir("ppi-repeat-plugin-run").string();
  const auto run = run_ppi("infer --plugin " + plugin + " " + spec + " --out " + dir +
                           " --force -q --trials 1 --set experiment.iterations=120 --set experiment.update_every=60"
                           " --set experiment.expert_probability=1 --set experiment.expert_until=120"
                           " --set infer.burnin=5 --set infer.samples=2 --set infer.thin=1");
  INFO(run.err);
  REQUIRE(run.status == 0);
  std::ifstream in(dir + "/summary.json");
  const auto s = nlohmann::json::parse(in);
  const auto& trial = s["per_trial"][0];
  // The expert only listens, so its episodes run to the cap (tiger ends at the +10 open).
  CHECK(trial["expert_episodes"].get<int>() >= 1);
  CHECK(trial["expert_steps"].get<int>() == 50 * trial["expert_episodes"].get<int>());
  std::filesystem::remove_all(dir);
}
