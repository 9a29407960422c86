// One full update of `ppi infer`, as the agent meets it in the middle of a paper run: inference on
// the data so far (the approach's whole program: 500 burn-in sweeps, 50 samples 10 apart, weights,
// pool, MH), planning of every sample with the paper's plan chain (PBVI 500 beliefs × 25 backups,
// then one BPI iteration), and 50 test episodes, for tiger, network, shuttle and hallway and each
// approach. The data: random-action agent episodes until `--steps` interactions (default 1000,
// episodes capped at 50 steps, ended by the domain's rule) plus one expert episode for every five
// agent episodes, from the optimal expert (PBVI 500 × 25). One thread.
//
// Baseline, measured in the same run on the same data: the iPOMDP approach's update on that
// problem. The ratio column is an approach's total ÷ the iPOMDP total: what the extra machinery
// of approaches #1–#3 and EM costs. Times are wall seconds of each phase (inference = sampling and
// weighting; planning; test episodes).
//
// Usage: bench_infer [--quick] [--steps N] [--whole-chain] [--approach NAME ...] [PROBLEM ...]
//   --quick: 50 burn-in, 10 samples × 5, PBVI 100 × 10 — a smoke run, not the paper's settings
//   --whole-chain: solve every sample with the whole plan chain, BPI included, as --save-samples
//     does (by default the samples are solved up to the planner the agent acts with)
//   --approach: only these approaches (repeatable; default all five)
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "engine/executor.hpp"
#include "engine/experiment.hpp"
#include "engine/expert.hpp"
#include "engine/overrides.hpp"
#include "engine/registry.hpp"
#include "lang/lower.hpp"
#include "runtime/simulator.hpp"

using namespace ppi;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string spec_for(const std::string& problem, const std::string& approach) {
  std::string s = fmt::format("environment world = {};\nexpert demo = optimal(world, pbvi(beliefs = 500, backups = 25));\n", problem);
  if (approach == "em") s += "world M ~ finite();\n";
  s += fmt::format("infer {};\nplan pbvi(beliefs = 500, backups = 25), bpi(iterations = 1);\n", approach);
  return s;
}

Dataset make_data(const World& world, const Expert& expert, long long steps, std::uint64_t seed) {
  Rng rng = make_rng(seed);
  Dataset data;
  long long n = 0;
  int episodes = 0;
  while (n < steps) {
    History h;
    Simulator sim(world.pomdp, rng);
    sim.reset();
    for (int t = 0; t < 50 && n < steps; ++t, ++n) {
      const int a = std::min(static_cast<int>(uniform01(rng) * world.pomdp.num_actions()), world.pomdp.num_actions() - 1);
      const StepResult r = sim.step(a);
      h.steps.push_back({a, r.observation, r.reward});
      if (world.episode_end.ends(a, r.next_state, r.reward)) break;
    }
    data.histories.push_back(h);
    if (++episodes % 5 == 0 && expert.gives_demonstrations()) {
      History e;
      e.source = Source::expert;
      auto c = expert.make_controller();
      c->reset(rng);
      Simulator es(world.pomdp, rng);
      es.reset();
      for (int t = 0; t < 50; ++t) {
        const int a = c->act(rng);
        const StepResult r = es.step(a);
        e.steps.push_back({a, r.observation, r.reward});
        c->observe(a, r.observation, rng);
        if (world.episode_end.ends(a, r.next_state, r.reward)) break;
      }
      data.histories.push_back(e);
    }
  }
  return data;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, whole_chain = false;
  long long steps = 1000;
  std::vector<std::string> problems, approaches;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") quick = true;
    else if (a == "--whole-chain") whole_chain = true;
    else if (a == "--steps" && i + 1 < argc) steps = std::stoll(argv[++i]);
    else if (a == "--approach" && i + 1 < argc) approaches.push_back(argv[++i]);
    else problems.push_back(a);
  }
  if (problems.empty()) problems = {"tiger", "network", "shuttle", "hallway"};
  if (approaches.empty()) approaches = {"ipomdp", "weighted_plan", "weighted_policy", "joint", "em"};
  const Registry& registry = default_registry();
  std::printf("One update of ppi infer (one thread, wall seconds), %lld interactions of data%s%s\n", steps,
              quick ? ", --quick settings" : ", the paper's settings", whole_chain ? ", samples solved by the whole plan chain" : "");
  std::printf("%-9s %-16s %8s %9s %9s %9s %9s %8s %8s %8s\n", "problem", "approach", "samples", "infer s", "plan s",
              "test s", "total s", "ratio", "K mean", "test ret");
  for (const std::string& problem : problems) {
    double baseline = 0;
    for (const std::string& approach : approaches) {
      const lang::Compilation c = lang::compile_text(fmt::format("bench_{}.ppl", problem), spec_for(problem, approach), registry);
      if (!c.ok()) {
        std::fprintf(stderr, "%s", lang::render(c.sources, c.diagnostics).c_str());
        return 1;
      }
      FactorGraph graph = *c.graph;
      if (quick)
        for (const char* s : {"infer.burnin=50", "infer.samples=10", "infer.thin=5", "pbvi.beliefs=100", "pbvi.backups=10"})
          if (approach != "em" || std::string(s).rfind("infer.", 0) != 0) apply_override(graph, registry, s);
      if (quick && approach == "joint") apply_override(graph, registry, "infer.pool=10");
      const InferenceProgram program = *build_inference_program(graph, registry).program;
      const Protocol protocol = Protocol::from(graph.experiment);
      const World world = make_world(graph, registry, EpisodeEndRule::task);
      const Expert expert = make_expert(graph.expert.value, registry, world.pomdp, 7);
      auto inputs = std::make_shared<InferenceInputs>();
      inputs->data = make_data(world, expert, steps, 11);
      inputs->problem = IpomdpProblem::from_domain(world.pomdp);
      inputs->true_states = world.pomdp.num_states();
      for (const ResolvedCall& p : graph.planners) inputs->planners.push_back(registry.find(EntryKind::planner, p.entry)->make_planner(p));
      ExecutorOptions eo;
      eo.seed = 3;
      eo.plan_samples = !acts_with_policies(program);
      eo.plan_controllers = whole_chain;
      const auto t0 = std::chrono::steady_clock::now();
      const InferenceResult res = run_inference(program, graph, registry, inputs, eo);
      const double infer = res.seconds_sampling + res.seconds_weighting, plan = res.seconds_planning;
      const SampleAgent agent = agent_of(res, program, inputs->problem);
      const auto t1 = std::chrono::steady_clock::now();
      MeanCi ret, disc;
      test_agent(agent, world, protocol, 5, ret, disc);
      const double test = since(t1), total = since(t0);
      if (approach == "ipomdp") baseline = total;
      double k = 0;
      int nk = 0;
      for (const RecordedSample& s : res.samples)
        if (s.world) k += s.world->num_instantiated, ++nk;
      std::printf("%-9s %-16s %8d %9.2f %9.2f %9.2f %9.2f %8.2f %8.1f %8.2f\n", problem.c_str(), approach.c_str(), agent.size(), infer,
                  plan, test, total, baseline > 0 ? total / baseline : 1.0, nk ? k / nk : 0.0, ret.mean);
      std::fflush(stdout);
    }
  }
  return 0;
}
