// One full update of `ppi infer`, as the agent meets it in the middle of a paper run: inference on
// the data so far (the approach's whole program: 500 burn-in sweeps, 50 samples 10 apart, weights,
// pool, MH), planning of every sample with the paper's plan chain (PBVI 500 beliefs × 25 backups,
// then one BPI iteration), and 50 test episodes, for each problem of the paper's Table 1 and each
// approach. The data: random-action agent episodes until `--steps` interactions (default 1000,
// episodes capped at 50 steps, ended by the domain's rule) plus one expert episode for every five
// agent episodes, from the optimal expert (PBVI 500 × 25). One thread.
//
// Baseline, measured in the same run on the same data: the iPOMDP approach's update on that
// problem. The ratio column is an approach's total ÷ the iPOMDP total: what the extra machinery
// of approaches #1–#3 and EM costs. Times are this thread's CPU seconds of each phase (inference
// = sampling and weighting; planning; test episodes), so other work on the machine inflates them
// less than wall time.
//
// With several data sizes (--steps 100,500,1000,2500) it also estimates a Table 1 cell: a trial
// of the paper's protocol updates at n = 100, 200, ..., 2500 interactions; an update's cost is
// interpolated linearly between the sizes measured (held constant beyond them), summed over the
// 25 updates and multiplied by 10 trials. The estimate leaves out what is not an update: the
// expert's plan (once per trial) and the interactions themselves.
//
// Usage: bench_infer [--quick] [--steps N[,N...]] [--whole-chain] [--approach NAME ...] [PROBLEM ...] (--help lists them)
//   --quick: 50 burn-in, 10 samples × 5, PBVI 100 × 10 — a smoke run, not the paper's settings
//   --whole-chain: solve every sample with the whole plan chain, BPI included, as --save-samples
//     does (by default the samples are solved up to the planner the agent acts with)
//   --approach: only these approaches (repeatable; default all five)
//   PROBLEM: built-in problem names (default the ten of Table 1)
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "runtime/timing.hpp"
#include "engine/executor.hpp"
#include "engine/experiment.hpp"
#include "engine/expert.hpp"
#include "engine/registry.hpp"
#include "lang/lower.hpp"
#include "runtime/world_simulator.hpp"

using namespace ppi;

namespace {

/// One update's cost (CPU seconds) at `steps` interactions of data.
struct Point {
  long long steps = 0;
  double seconds = 0;
};

/// Σ over the paper's 25 updates (n = 100, ..., 2500) of the cost interpolated from `points`
/// (sorted by steps), × 10 trials: the CPU seconds of one Table 1 cell.
double cell_estimate(const std::vector<Point>& points) {
  double total = 0;
  for (long long n = 100; n <= 2500; n += 100) {
    double c = points.front().seconds;
    if (n >= points.back().steps) {
      c = points.back().seconds;
    } else {
      for (std::size_t i = 0; i + 1 < points.size(); ++i)
        if (n >= points[i].steps && n <= points[i + 1].steps) {
          const double f = static_cast<double>(n - points[i].steps) / static_cast<double>(points[i + 1].steps - points[i].steps);
          c = points[i].seconds + f * (points[i + 1].seconds - points[i].seconds);
        }
    }
    total += c;
  }
  return 10 * total;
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
    const auto sim = world.simulator->reset(rng);
    const int actions = world.symbols().num_actions();
    for (int t = 0; t < 50 && n < steps; ++t, ++n) {
      const int a = std::min(static_cast<int>(uniform01(rng) * actions), actions - 1);
      const WorldStep r = sim->step(a, rng);
      h.steps.push_back({a, r.observation, r.reward});
      if (r.done) break;
    }
    data.histories.push_back(h);
    if (++episodes % 5 == 0 && expert.gives_demonstrations()) {
      History e;
      e.source = Source::expert;
      auto c = expert.make_controller();
      c->reset(rng);
      const auto es = world.simulator->reset(rng);
      for (int t = 0; t < 50; ++t) {
        const int a = c->act(rng);
        const WorldStep r = es->step(a, rng);
        e.steps.push_back({a, r.observation, r.reward});
        c->observe(a, r.observation, rng);
        if (r.done) break;
      }
      data.histories.push_back(e);
    }
  }
  return data;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, whole_chain = false;
  std::vector<long long> sizes;
  std::vector<std::string> problems, approaches, settings;
  CLI::App app{"One update of ppi infer at the paper's settings, per problem and approach, against the iPOMDP's update measured in the same run"};
  app.add_flag("--quick", quick, "50 burn-in sweeps, 10 samples 5 apart, PBVI 100 x 10: a smoke run, not the paper's settings");
  app.add_flag("--whole-chain", whole_chain, "solve every sample with the whole plan chain, BPI included, as --save-samples does");
  app.add_option("--steps", sizes, "interactions of data (comma-separated; several sizes also estimate a Table 1 cell)")
      ->delimiter(',')
      ->check(CLI::Range(1LL, 1000000000LL))
      ->type_name("N[,N...]")
      ->allow_extra_args(false);
  app.add_option("--approach", approaches, "only this approach (repeatable; default all five)")->allow_extra_args(false);
  app.add_option("--set", settings, "override a setting as ppi infer --set does (repeatable), e.g. --set bpi.pool_seed=always")
      ->allow_extra_args(false);
  app.add_option("problems", problems, "built-in problem names (default the ten of Table 1)");
  CLI11_PARSE(app, argc, argv);
  if (sizes.empty()) sizes = {1000};
  std::sort(sizes.begin(), sizes.end());
  if (problems.empty())
    problems = {"tiger", "network", "shuttle", "follow", "gridworld", "hallway", "beach", "rocksample", "tag", "image_search"};
  if (approaches.empty()) approaches = {"ipomdp", "weighted_plan", "weighted_policy", "joint", "em"};
  const Registry& registry = default_registry();
  std::printf("One update of ppi infer (one thread; phases in wall seconds, total in CPU seconds)%s%s\n",
              quick ? ", --quick settings" : ", the paper's settings", whole_chain ? ", samples solved by the whole plan chain" : "");
  std::printf("%-12s %-16s %6s %8s %9s %9s %9s %9s %8s %8s %8s %8s\n", "problem", "approach", "steps", "samples", "infer s", "plan s",
              "test s", "cpu s", "ratio", "K mean", "vectors", "test ret");
  std::map<std::pair<std::string, std::string>, std::vector<Point>> measured;
  for (const std::string& problem : problems) {
    std::map<long long, double> baseline;
    for (const std::string& approach : approaches) {
      lang::CompileOptions options;
      if (quick)
        for (const char* s : {"infer.burnin=50", "infer.samples=10", "infer.thin=5", "pbvi.beliefs=100", "pbvi.backups=10"})
          if (approach != "em" || std::string(s).rfind("infer.", 0) != 0) options.overrides.emplace_back(s);
      if (quick && approach == "joint") options.overrides.emplace_back("infer.pool=10");
      for (const std::string& s : settings) options.overrides.push_back(s);
      const lang::Compilation c = lang::compile_text(fmt::format("bench_{}.ppl", problem), spec_for(problem, approach), registry, options);
      if (!c.ok()) {
        std::fprintf(stderr, "%s", lang::render(c.sources, c.diagnostics).c_str());
        return 1;
      }
      const RunPlan bound = bind_run(*c.graph, *c.program, registry);
      const FactorGraph& graph = bound.sized_graph;
      const InferenceProgram& program = bound.program;
      const Protocol& protocol = bound.protocol;
      const World& world = bound.world;
      const Expert expert = make_expert(graph.expert.value, registry, *world.simulator, 7);
      for (const long long steps : sizes) {
        auto inputs = std::make_shared<InferenceInputs>();
        inputs->data = make_data(world, expert, steps, 11);
        inputs->problem = world.problem();
        inputs->planners = bound.planners;
        ExecutorOptions eo;
        eo.seed = 3;
        eo.plan_samples = !acts_with_policies(program);
        eo.plan_controllers = whole_chain;
        const double c0 = timing::thread_cpu_seconds();
        const InferenceResult res = run_inference(program, graph, registry, inputs, eo);
        const double infer = res.seconds_sampling + res.seconds_weighting, plan = res.seconds_planning;
        const SampleAgent agent = agent_of(res, program, inputs->problem);
        const auto t1 = std::chrono::steady_clock::now();
        const MeanCi ret = test_agent(agent, world, protocol, 5).undiscounted;
        const double test = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        const double cpu = timing::thread_cpu_seconds() - c0;
        if (approach == "ipomdp") baseline[steps] = cpu;
        measured[{problem, approach}].push_back({steps, cpu});
        double k = 0, vectors = 0;
        int nk = 0, nv = 0;
        for (const RecordedSample& s : res.samples)
          if (s.world) k += s.world->num_instantiated, ++nk;
        for (const auto& p : res.planned)
          if (p && p->values) vectors += p->values->size(), ++nv;
        const double base = baseline.count(steps) ? baseline[steps] : 0.0;
        std::printf("%-12s %-16s %6lld %8d %9.2f %9.2f %9.2f %9.2f %8.2f %8.1f %8.1f %8.2f\n", problem.c_str(), approach.c_str(), steps,
                    agent.size(), infer, plan, test, cpu, base > 0 ? cpu / base : 1.0, nk ? k / nk : 0.0, nv ? vectors / nv : 0.0,
                    ret.mean);
        std::fflush(stdout);
      }
    }
  }
  if (sizes.size() > 1) {
    std::printf("\nEstimated CPU hours of one Table 1 cell (10 trials x 25 updates at n = 100 ... 2500)\n");
    std::printf("%-12s", "problem");
    for (const std::string& a : approaches) std::printf(" %16s", a.c_str());
    std::printf(" %10s\n", "row");
    double grid = 0;
    for (const std::string& problem : problems) {
      std::printf("%-12s", problem.c_str());
      double row = 0;
      for (const std::string& a : approaches) {
        const double h = cell_estimate(measured[{problem, a}]) / 3600;
        row += h;
        std::printf(" %16.2f", h);
      }
      grid += row;
      std::printf(" %10.2f\n", row);
    }
    std::printf("grid: %.1f CPU hours (%.1f wall hours on 2 cores)\n", grid, grid / 2);
  }
  return 0;
}
