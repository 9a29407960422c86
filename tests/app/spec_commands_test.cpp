// End-to-end tests of the spec commands: ppi check, graph, explain, kernels; exit codes, streams,
// --json, --plugin (the examples/custom_kernel plugin) and --problems.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "app_runner.hpp"
#include "examples/custom_kernel/sticky_dirichlet.hpp"
#include "lang/lower.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kSource = PPI_SOURCE_DIR;
const std::string kProblems = std::string(" --problems ") + PPI_PROBLEMS_DIR;
const std::string kPlugin = PPI_CUSTOM_KERNEL_PLUGIN;

std::string example(const std::string& name) { return kSource + "/examples/" + name; }

fs::path temp_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

}  // namespace

TEST_CASE("ppi check: OK on one line and exit 0 for every example", "[cli][check]") {
  for (const char* name : {"tiger.ppl", "em_tiger.ppl", "ipomdp_network.ppl", "joint_rocksample.ppl", "paper_protocol.ppl",
                           "weighted_plan_shuttle.ppl", "weighted_policy_gridworld.ppl"}) {
    INFO(name);
    const auto r = run_ppi("check " + example(name) + kProblems);
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK_THAT(r.out, Catch::Contains(": OK (infer "));
    CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  }
  CHECK(run_ppi("check " + example("tiger.ppl") + kProblems + " --quiet").out.empty());
}

TEST_CASE("ppi check: diagnostics on stderr, exit 2, for checker and syntax errors", "[cli][check]") {
  const auto bad = run_ppi("check " + kSource + "/tests/lang/golden/check_bad/all_errors_reported.ppl");
  CHECK(bad.status == 2);
  CHECK(bad.out.empty());
  CHECK_THAT(bad.err, Catch::Contains("all_errors_reported.ppl:3:38: error: 'beliefs' of pbvi must be in [1, 10000000], not 0"));
  CHECK_THAT(bad.err, Catch::Contains("note: did you mean 'gamma'?"));
  CHECK_THAT(bad.err, Catch::EndsWith("5 errors\n"));
  const auto syntax = run_ppi("check " + kSource + "/tests/lang/golden/bad/missing_comma.ppl");
  CHECK(syntax.status == 2);
  CHECK_THAT(syntax.err, Catch::Contains("error: expected ',' or ')' after the argument"));
  // A problem file is found only along the search path (the examples use built-ins, which need none).
  const fs::path file_spec = temp_file("file_tiger.ppl", "environment tiger = pomdp(\"tiger.95.POMDP\");\ninfer ipomdp;\n");
  const auto no_path = run_ppi("check " + file_spec.string());
  CHECK(no_path.status == 2);
  CHECK_THAT(no_path.err, Catch::Contains("error: file 'tiger.95.POMDP' not found"));
  CHECK(run_ppi("check " + example("tiger.ppl")).status == 0);
  ::setenv("PPI_PROBLEM_PATH", PPI_PROBLEMS_DIR, 1);
  const auto env = run_ppi("check " + file_spec.string());
  ::unsetenv("PPI_PROBLEM_PATH");
  fs::remove(file_spec);
  CHECK(env.status == 0);
  CHECK_THAT(env.out, Catch::Contains(": OK"));
  // A spec that cannot be read is a usage error.
  const auto missing = run_ppi("check /no/such/spec.ppl");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.err, Catch::StartsWith("ppi: error: cannot read spec"));
  CHECK(run_ppi("check").status == 2);
}

TEST_CASE("ppi check: warnings do not fail the check", "[cli][check]") {
  const auto r = run_ppi("check " + kSource + "/tests/lang/golden/check_warn/unused_schedule.ppl");
  CHECK(r.status == 0);
  CHECK_THAT(r.err, Catch::Contains("warning: schedule 'b' is never used"));
  CHECK_THAT(r.out, Catch::Contains("OK (infer joint") && Catch::Contains("1 warning"));
}

TEST_CASE("ppi check --json: one object with every diagnostic", "[cli][check]") {
  const auto r = run_ppi("check --json " + kSource + "/tests/lang/golden/check_bad/not_a_choice.ppl");
  CHECK(r.status == 2);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["ok"] == false);
  CHECK(j["errors"] == 1);
  REQUIRE(j["diagnostics"].size() == 1);
  CHECK(j["diagnostics"][0]["at"]["line"] == 1);
  CHECK(j["diagnostics"][0]["at"]["col"] == 60);
  CHECK(j["diagnostics"][0]["notes"][0]["message"] == "did you mean 'cell'?");
  const auto ok = run_ppi("check --json " + example("tiger.ppl") + kProblems);
  CHECK(ok.status == 0);
  CHECK(nlohmann::json::parse(ok.out)["ok"] == true);
}

TEST_CASE("ppi graph: the factor graph as text, dot and JSON", "[cli][lower]") {
  const auto text = run_ppi("graph " + example("tiger.ppl") + kProblems);
  CHECK(text.status == 0);
  std::ifstream golden(kSource + "/tests/lang/golden/examples/tiger.graph");
  std::stringstream expected;
  expected << golden.rdbuf();
  CHECK(text.out == expected.str());
  const auto dot = run_ppi("graph --dot " + example("tiger.ppl") + kProblems);
  CHECK(dot.status == 0);
  CHECK_THAT(dot.out, Catch::StartsWith("graph factor_graph {") && Catch::Contains("f_M -- M;"));
  const auto json = run_ppi("graph --json " + example("ipomdp_network.ppl") + kProblems);
  CHECK(json.status == 0);
  CHECK(nlohmann::json::parse(json.out)["factors"].size() == 2);
  CHECK(run_ppi("graph " + kSource + "/tests/lang/golden/check_bad/unknown_approach.ppl").status == 2);
}

TEST_CASE("ppi explain: every default filled in, parses back to the same graph", "[cli][lower]") {
  for (const char* name : {"tiger.ppl", "paper_protocol.ppl", "weighted_plan_shuttle.ppl", "em_tiger.ppl"}) {
    INFO(name);
    const auto r = run_ppi("explain " + example(name) + kProblems);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("// inference program: ") && Catch::Contains("experiment {"));
    const fs::path again = temp_file("explained.ppl", r.out);
    const auto g1 = run_ppi("graph " + example(name) + kProblems);
    const auto g2 = run_ppi("graph " + again.string() + kProblems);
    CHECK(g2.status == 0);
    CHECK(g1.out == g2.out);
    // Explaining the explanation changes nothing but the header line.
    const auto e2 = run_ppi("explain " + again.string() + kProblems);
    CHECK(e2.out.substr(e2.out.find('\n')) == r.out.substr(r.out.find('\n')));
    fs::remove(again);
  }
  const auto empty = run_ppi("explain " + temp_file("empty.ppl", "").string());
  CHECK(empty.status == 0);
  CHECK_THAT(empty.out, Catch::Contains("statements it leaves out: environment, expert, world, policy, couple, infer, plan, experiment"));
  // With --set: the spec as ppi infer would run it, and a bad setting is a usage error.
  const auto set = run_ppi("explain " + example("tiger.ppl") + kProblems +
                           " --set experiment.trials=2 --set 'experiment.expert_probability=0.5 * n / 2500'");
  REQUIRE(set.status == 0);
  CHECK_THAT(set.out, Catch::Contains("trials = 2;") && Catch::Contains("expert_probability = 0.5 * n / 2500;"));
  const auto bad = run_ppi("explain " + example("tiger.ppl") + kProblems + " --set 'experiment.expert_probability=n / m'");
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains("unknown name 'm'"));
  const auto j = nlohmann::json::parse(run_ppi("explain --json " + example("tiger.ppl") + kProblems).out);
  CHECK(j["program"]["approach"] == "joint");
  CHECK_THAT(j["spec"].get<std::string>(), Catch::StartsWith("environment tiger = tiger();"));
}

TEST_CASE("ppi kernels: every entry, one entry, JSON, markdown", "[cli][registry]") {
  const auto all = run_ppi("kernels");
  CHECK(all.status == 0);
  for (const char* s : {"environments:", "experts:", "world-model priors:", "policy priors:", "hyperpriors:", "couplings:",
                        "schedules:", "planners:", "inference approaches:", "settings blocks:", "kernels:"})
    CHECK_THAT(all.out, Catch::Contains(s));
  const auto one = run_ppi("kernels geometric");
  CHECK_THAT(one.out, Catch::StartsWith("schedules:\n  geometric(from = 0.1, to = 10, sweeps = 500)"));
  const auto typo = run_ppi("kernels geometrc");
  CHECK(typo.status == 2);
  CHECK_THAT(typo.err, Catch::Contains("no registry entry is named 'geometrc'; did you mean 'geometric'?"));
  const auto json = nlohmann::json::parse(run_ppi("kernels --json").out);
  CHECK(json.size() > 40);
  const auto md = run_ppi("kernels --markdown");
  CHECK_THAT(md.out, Catch::Contains("#### `ipomdp` (world-model prior)"));
}

TEST_CASE("plugin flag: the custom kernel resolves in check, explain, graph and kernels", "[cli][registry]") {
  const std::string spec = kSource + "/examples/custom_kernel/sticky.ppl";
  const auto without = run_ppi("check " + spec);
  CHECK(without.status == 2);
  CHECK_THAT(without.err, Catch::Contains("unknown world-model prior 'sticky_dirichlet'"));
  const auto check = run_ppi("check --plugin " + kPlugin + " " + spec);
  CHECK(check.status == 0);
  CHECK_THAT(check.out, Catch::Contains("sticky.ppl: OK (infer ipomdp"));
  const auto explain = run_ppi("explain " + spec + " --plugin " + kPlugin);
  CHECK(explain.status == 0);
  CHECK_THAT(explain.out, Catch::Contains("world M ~ sticky_dirichlet(states = 3, stickiness = 10, transitions = 1, "
                                          "observations ~ dirichlet(concentration = 0.5), rewards = 0.1);"));
  CHECK_THAT(explain.out, Catch::Contains("1. sticky_gibbs") && Catch::Contains("[world-model prior sticky_dirichlet]"));
  const auto graph = run_ppi("graph --plugin " + kPlugin + " " + spec);
  CHECK_THAT(graph.out, Catch::Contains("world-model prior: M ~ sticky_dirichlet(states = 3,"));
  const auto kernels = run_ppi("kernels sticky_gibbs sticky_dirichlet --plugin " + kPlugin);
  CHECK(kernels.status == 0);
  CHECK_THAT(kernels.out, Catch::Contains("[from " + kPlugin + "]"));
  // Loading twice registers the same names twice: a clear error, not a crash.
  const auto twice = run_ppi("kernels --plugin " + kPlugin + " --plugin " + kPlugin);
  CHECK(twice.status == 2);
  CHECK_THAT(twice.err, Catch::Contains("failed to register: cannot register world-model prior 'sticky_dirichlet': the name is taken"));
}

TEST_CASE("plugin flag: a file that is not a plugin is a usage error naming it", "[cli][registry]") {
  const auto missing = run_ppi("check --plugin /no/such/libx.so " + example("tiger.ppl"));
  CHECK(missing.status == 2);
  CHECK_THAT(missing.err, Catch::StartsWith("ppi: error: cannot load plugin '/no/such/libx.so': no such file"));
  const fs::path fake = temp_file("fake.so", "not a shared library\n");
  const auto r = run_ppi("kernels --plugin " + fake.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::StartsWith("ppi: error: cannot load plugin '" + fake.string() + "': "));
  fs::remove(fake);
}

TEST_CASE("compiled in: a program linking ppi registers the custom kernel and samples with it", "[registry][program]") {
  ppi::Registry registry = ppi::make_registry();
  sticky::register_sticky_dirichlet(registry);
  const auto c = ppi::lang::compile_file(kSource + "/examples/custom_kernel/sticky.ppl", registry);
  INFO(ppi::lang::render(c.sources, c.diagnostics));
  REQUIRE(c.ok());
  const auto& step = c.program->phases.at(0).steps.at(0);
  CHECK(step.kernel == "sticky_gibbs");
  const ppi::Entry* kernel = registry.find(ppi::EntryKind::kernel, step.kernel);
  REQUIRE(kernel);
  REQUIRE(kernel->kernel().make_prior);
  const auto sampler = kernel->kernel().make_prior(c.checked->world.value);
  // A two-state world that stays put: the sticky prior's draws keep a heavy diagonal.
  ppi::IohmmData data;
  data.spec.num_inputs = 1;
  data.spec.channels = {{"observation", 2, ppi::Attach::next, true}, {"reward", 1, ppi::Attach::current, true}};
  for (int e = 0; e < 4; ++e) {
    ppi::IohmmEpisode ep;
    for (int t = 0; t < 20; ++t) ep.inputs.push_back(0);
    ep.outputs = {std::vector<int>(20, e % 2), std::vector<int>(20, 0)};
    data.episodes.push_back(ep);
  }
  ppi::Rng rng = ppi::make_rng(3);
  ppi::RunSchedule schedule;
  schedule.burn_in = 30;
  schedule.samples = 10;
  schedule.thin = 2;
  int sweeps = 0;
  ppi::RunCallbacks callbacks;
  callbacks.on_iteration = [&](const ppi::IterationStats&) { ++sweeps; };
  const auto result = sampler->sample_posterior(data, schedule, rng, callbacks);
  CHECK(sweeps == 50);
  REQUIRE(result.samples.size() == 10);
  double diagonal = 0;
  for (const auto& s : result.samples) {
    CHECK(s.params.K == 3);
    CHECK_NOTHROW(s.params.check(data.spec));
    CHECK(s.params.beta[3] == 0);
    diagonal += s.params.transitions[0].diagonal().sum() / 3;
  }
  CHECK(diagonal / 10 > 0.6);
  // Interrupted before the first sweep: no samples, flagged.
  ppi::RunCallbacks stop;
  stop.interrupted = [] { return true; };
  const auto none = sampler->sample_posterior(data, schedule, rng, stop);
  CHECK(none.interrupted);
  CHECK(none.samples.empty());
}
