// The inference program: golden programs of every example spec (tests/lang/golden/examples/
// *.program), the kernel sequence of each approach, and user kernels found by name like built-ins.
#include <catch2/catch.hpp>

#include "lang/lower.hpp"
#include "lang/lang_helpers.hpp"
#include "engine/inference_program.hpp"
#include "inference/prior_chain.hpp"

using namespace lang_test;

namespace {

ppi::lang::CompileOptions problems_options() {
  ppi::lang::CompileOptions o;
  o.check.search_path = {PPI_PROBLEMS_DIR};
  return o;
}

ppi::lang::Compilation compile(const std::string& text, const ppi::Registry& registry = ppi::default_registry()) {
  return ppi::lang::compile_text("spec.ppl", text, registry, problems_options());
}

std::vector<std::string> kernels_of(const ppi::InferenceProgram& p) {
  std::vector<std::string> out;
  for (const auto& ph : p.phases)
    for (const auto& k : ph.steps) out.push_back(k.kernel);
  return out;
}

}  // namespace

TEST_CASE("golden: every example spec builds its expected inference program", "[program][golden]") {
  for (const fs::path& f : ppl_files(source_dir() / "examples")) {
    INFO("spec " << f.string());
    const auto c = ppi::lang::compile_file(f, ppi::default_registry(), problems_options());
    INFO(render(c.sources, c.diagnostics));
    REQUIRE(c.ok());
    const fs::path expected = golden_dir() / "examples" / (f.stem().string() + ".program");
    if (updating_golden()) {
      write_file(expected, c.program->to_text());
      continue;
    }
    REQUIRE(fs::exists(expected));
    CHECK(read_file(expected) == c.program->to_text());
  }
}

TEST_CASE("program: each approach runs the kernels of the paper, in order", "[program]") {
  struct Case {
    const char* spec;
    std::vector<std::string> kernels;
  };
  const std::vector<Case> cases = {
      {"infer ipomdp;", {"sample_world"}},
      {"infer weighted_plan;", {"sample_world", "importance_plan"}},
      {"infer weighted_policy;", {"sample_world", "beam_policy", "weight_value"}},
      {"infer joint;", {"sample_world", "gibbs_policy", "mh_world"}},
      {"world F ~ finite(states = 2); infer em;", {"baum_welch"}},
      {"world F ~ finite(states = 3); infer ipomdp;", {"gibbs_finite"}},
      {"policy pi ~ finite_fsc(nodes = 4); infer weighted_policy;", {"sample_world", "gibbs_finite", "weight_value"}},
  };
  for (const Case& c : cases) {
    INFO(c.spec);
    const auto r = compile(c.spec);
    INFO(render(r.sources, r.diagnostics));
    REQUIRE(r.ok());
    CHECK(kernels_of(*r.program) == c.kernels);
  }
}

TEST_CASE("program: approach #3 has a pool phase, then Gibbs and MH steps tempered by a_k", "[program]") {
  const auto r = compile("schedule a = geometric(from = 0.1, to = 10, sweeps = 500); policy pi ~ ifsc();"
                         " couple f(pi | M) = counts(scale = a); infer joint { burnin = 500; samples = 50; thin = 10; pool = 60; }");
  REQUIRE(r.ok());
  const auto& p = *r.program;
  REQUIRE(p.phases.size() == 2);
  CHECK(p.phases[0].repeat == ppi::PhaseRepeat::pool);
  CHECK(p.phases[0].repeats == 60);
  CHECK(p.phases[1].repeats == 1000);
  const auto& gibbs = p.phases[1].steps.at(0);
  CHECK(gibbs.kernel == "gibbs_policy");
  CHECK(gibbs.updates == ppi::StepTarget::policy);
  CHECK(notation(gibbs.updates) == "π_e");
  CHECK(gibbs.given == std::vector<std::string>{"D_e^a", "f_M(π_e; a_k)"});
  CHECK(gibbs.via == "coupling counts");
  const auto& mh = p.phases[1].steps.at(1);
  CHECK(mh.kernel == "mh_world");
  CHECK(mh.given == std::vector<std::string>{"D_a", "D_e^{o,r}", "f_M(π_e; a_k)"});
  // The tempering schedule's endpoints: a_1 = 0.1, held at 10 from the end of the schedule.
  CHECK(p.temperature == "a = geometric(from = 0.1, to = 10, sweeps = 500); a_1 = 0.1, a_1000 = 10");
}

TEST_CASE("program: data the graph does not have is not conditioned on", "[program]") {
  const auto r = compile("expert e = none; infer ipomdp;");
  REQUIRE(r.ok());
  CHECK(r.program->phases.at(0).steps.at(0).given == std::vector<std::string>{"D_a"});
}

TEST_CASE("program: a user prior with a user kernel is found by name, like a built-in", "[program][registry]") {
  ppi::Registry registry = ppi::make_registry();
  ppi::Entry prior;
  prior.name = "sticky";
  prior.doc = "a test prior";
  prior.factor().kernels = {{"posterior", "sticky_beam"}};
  registry.register_world_prior(prior);
  const std::string spec = "world M ~ sticky(); infer ipomdp;";
  SECTION("without the kernel: a diagnostic names it") {
    const auto r = compile(spec, registry);
    CHECK_FALSE(r.ok());
    CHECK(r.graph);
    INFO(render(r.sources, r.diagnostics));
    REQUIRE(r.diagnostics.size() == 1);
    CHECK(r.diagnostics[0].message == "kernel 'sticky_beam', the 'posterior' kernel of world-model prior 'sticky', is not registered");
  }
  SECTION("with it: the program uses it") {
    ppi::Entry k;
    k.name = "sticky_beam";
    k.doc = "beam-sample a sticky HDP-HMM";
    k.kernel().updates = "M";
    k.kernel().given = "D";
    k.kernel().make_prior = [](const ppi::ResolvedCall&) -> std::unique_ptr<ppi::PriorKernel> { return nullptr; };
    registry.register_kernel(k);
    const auto r = compile(spec, registry);
    INFO(render(r.sources, r.diagnostics));
    REQUIRE(r.ok());
    CHECK(kernels_of(*r.program) == std::vector<std::string>{"sticky_beam"});
    CHECK(r.program->phases[0].steps[0].via == "world-model prior sticky");
    CHECK(r.program->phases[0].steps[0].doc == "beam-sample a sticky HDP-HMM");
  }
}

TEST_CASE("program: text and JSON carry the same steps", "[program]") {
  const auto r = compile("infer weighted_policy { samples = 20; }");
  REQUIRE(r.ok());
  const auto j = r.program->to_json();
  CHECK(j["approach"] == "weighted_policy");
  REQUIRE(j["phases"].size() == 2);
  CHECK(j["phases"][1]["steps"][0]["kernel"] == "weight_value");
  CHECK(j["phases"][1]["repeats"] == 20);
  const std::string text = r.program->to_text(true);
  CHECK_THAT(text, Catch::Contains("for each of the 20 recorded samples"));
  CHECK_THAT(text, Catch::Contains("kernels:\n  sample_world: "));
}
