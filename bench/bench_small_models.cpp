// Benchmark: PBVI on the small models the agent meets, the inner loop of an update. At every update the agent solves 50 sampled world models with PBVI, 500 beliefs × 25
// backups (Γ_0 = R̄ + 24 backups); experts are planned on the true problems.
//
// The models are drawn here the way the agent draws them: random-policy histories of a true
// problem (40 episodes × 25 steps, as `ppi simulate --policy random` writes them), then the
// iPOMDP beam sampler (`ppi posterior model`, inference/chains.hpp) with the default priors,
// 200 burn-in sweeps, then one sample every 10 sweeps. Sources: tiger, network, shuttle and
// gridworld data (4–10 states with the aggregate new state, up to 16 observations); plus the
// true network (7 states), whose 500 × 25 AI-Toolbox solves in 0.02–0.05 s on this machine.
//
// For every model: PBVI with the options given (seed 1, like `ppi solve`), timed in this
// thread's CPU seconds (the machine may be shared), the smallest of --repeats runs, with the belief
// expansion alone timed the same way; the vectors kept, V_Γ(b0), and the greedy (alpha argmax)
// policy's discounted return simulated in the model itself (1,000 episodes × 100 steps, mean ±
// standard error). A Markdown table per model, then the mean per source.
//
// Usage: bench_small_models [--expansion farthest|ssea] [--prune P] [--models N] [--repeats R]
//                           [--save DIR] [--quick]
//   --prune P    PbviOptions::prune (default 0: keep every vector)
//   --models N   samples per source (default 5)
//   --save DIR   also write every model as DIR/<source>_<i>.POMDP (for `ppi solve`)
//   --quick      2 models per source, 1 repeat, 200 episodes (a smoke run)
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "runtime/timing.hpp"
#include "inference/chains.hpp"
#include "inference/planning/alpha_vectors.hpp"
#include "inference/planning/belief_set.hpp"
#include "inference/planning/pbvi.hpp"
#include "runtime/evaluation.hpp"
#include "runtime/history.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/problem_source.hpp"

using namespace ppi;

namespace {

/// Histories of the uniformly random policy (the streams of `ppi simulate`: episode e draws from
/// make_rng(seed, {e})).
Dataset random_policy_data(const Pomdp& pomdp, int episodes, int steps, std::uint64_t seed) {
  Dataset data;
  const int A = pomdp.num_actions();
  for (int e = 0; e < episodes; ++e) {
    Rng rng = make_rng(seed, {static_cast<std::uint64_t>(e)});
    Simulator sim(pomdp, rng);
    History h;
    for (int t = 0; t < steps; ++t) {
      const int a = std::min(static_cast<int>(uniform01(rng) * A), A - 1);
      const StepResult r = sim.step(a);
      h.steps.push_back({a, r.observation, r.reward});
    }
    data.histories.push_back(std::move(h));
  }
  return data;
}

struct Model {
  std::string source;  ///< where its data came from ("network (true)" for the true model)
  Pomdp pomdp;
};

std::vector<Model> sampled_models(const std::string& problem, int count, std::uint64_t seed) {
  const Pomdp truth = load_problem("builtin:" + problem);
  const Dataset data = random_policy_data(truth, 40, 25, seed);
  IpomdpOptions opt;
  opt.schedule = RunSchedule{200, count, 10};
  const auto chains = run_ipomdp_chains(data, IpomdpProblem::from_domain(truth), opt, 1, 1, seed);
  std::vector<Model> out;
  for (const auto& s : chains.front().samples) out.push_back({problem, s.pomdp});
  return out;
}

struct Row {
  std::string source;
  int S = 0, A = 0, Z = 0;
  std::size_t beliefs = 0;
  int vectors = 0;
  double value = 0, ret = 0, ret_se = 0, expand_s = 0, total_s = 0;
};

}  // namespace

int main(int argc, char** argv) {
  PbviOptions options;
  options.seed = 1;
  int models = 5, repeats = 3, episodes = 1000;
  std::string save_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&] {
      if (i + 1 >= argc) {
        fmt::print(stderr, "{} needs a value\n", arg);
        std::exit(2);
      }
      return std::string(argv[++i]);
    };
    if (arg == "--expansion") options.expansion = parse_belief_expansion(value());
    else if (arg == "--prune") options.prune = std::atof(value().c_str());
    else if (arg == "--models") models = std::max(1, std::atoi(value().c_str()));
    else if (arg == "--repeats") repeats = std::max(1, std::atoi(value().c_str()));
    else if (arg == "--save") save_dir = value();
    else if (arg == "--quick") models = 2, repeats = 1, episodes = 200;
    else {
      fmt::print(stderr, "usage: bench_small_models [--expansion farthest|ssea] [--prune P] [--models N] [--repeats R] [--save DIR] [--quick]\n");
      return 2;
    }
  }

  std::vector<Model> all;
  std::uint64_t seed = 1;
  for (const char* problem : {"tiger", "network", "shuttle", "gridworld"})
    for (Model& m : sampled_models(problem, models, seed++)) all.push_back(std::move(m));
  all.push_back({"network (true)", load_problem("builtin:network")});
  if (!save_dir.empty()) {
    std::filesystem::create_directories(save_dir);
    std::vector<int> count(all.size(), 0);
    for (std::size_t i = 0; i < all.size(); ++i) {
      const std::string name = all[i].source == "network (true)" ? "network_true" : fmt::format("{}_{}", all[i].source, i % static_cast<std::size_t>(models));
      std::ofstream(std::filesystem::path(save_dir) / (name + ".POMDP")) << to_cassandra(all[i].pomdp);
    }
  }

  fmt::print("PBVI {} beliefs × {} backups, expansion {}, prune {}, seed {}, screening kernel {}; CPU seconds, best of {}\n\n",
             options.beliefs, options.backups, to_string(options.expansion), options.prune, options.seed, pbvi_screening_kernel(),
             repeats);
  fmt::print("| model | S/A/Z | beliefs | vectors | V(b0) | simulated return ± s.e. | expansion s | PBVI s |\n");
  fmt::print("|---|---|---:|---:|---:|---:|---:|---:|\n");
  std::vector<Row> rows;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Pomdp& p = all[i].pomdp;
    Row row{all[i].source, p.num_states(), p.num_actions(), p.num_observations()};
    row.expand_s = row.total_s = 1e300;
    PbviResult r;
    for (int k = 0; k < repeats; ++k) {
      BeliefExpansionOptions ex;
      ex.max_beliefs = options.beliefs;
      ex.method = options.expansion;
      Rng rng = make_rng(options.seed);
      double t0 = ppi::timing::thread_cpu_seconds();
      const BeliefSet B = expand_beliefs(p, ex, rng);
      row.expand_s = std::min(row.expand_s, ppi::timing::thread_cpu_seconds() - t0);
      t0 = ppi::timing::thread_cpu_seconds();
      r = solve_pbvi(p, options);
      row.total_s = std::min(row.total_s, ppi::timing::thread_cpu_seconds() - t0);
    }
    row.beliefs = r.beliefs_used;
    row.vectors = r.policy.size();
    row.value = r.value_at_start;
    AlphaVectorController controller(p, r.policy);
    const SimulatedReturn sim = simulate_return(p, controller, episodes, 100, 7);
    row.ret = sim.mean;
    row.ret_se = sim.ci95 / 1.96;
    fmt::print("| {} #{} | {}/{}/{} | {} | {} | {:.4f} | {:.3f} ± {:.3f} | {:.4f} | {:.4f} |\n", row.source, i, row.S, row.A,
               row.Z, row.beliefs, row.vectors, row.value, row.ret, row.ret_se, row.expand_s, row.total_s);
    std::fflush(stdout);
    rows.push_back(row);
  }

  fmt::print("\n| source | models | states | mean vectors | mean simulated return | mean PBVI s | max PBVI s |\n");
  fmt::print("|---|---:|---|---:|---:|---:|---:|\n");
  for (const char* source : {"tiger", "network", "shuttle", "gridworld", "network (true)"}) {
    int n = 0, smin = 1 << 30, smax = 0;
    double vec = 0, ret = 0, secs = 0, worst = 0;
    for (const Row& r : rows) {
      if (r.source != source) continue;
      ++n;
      smin = std::min(smin, r.S);
      smax = std::max(smax, r.S);
      vec += r.vectors;
      ret += r.ret;
      secs += r.total_s;
      worst = std::max(worst, r.total_s);
    }
    if (n == 0) continue;
    fmt::print("| {} | {} | {}–{} | {:.0f} | {:.3f} | {:.4f} | {:.4f} |\n", source, n, smin, smax, vec / n, ret / n, secs / n, worst);
  }
}
