// Planner values against published ones: for every problem with a published or independently
// measured value, our PBVI (the paper's 500 beliefs × 25 backups, and run to convergence) and BPI
// values at b0, beside the reference. Prints a Markdown table (docs/results/planners.md).
//
// Then the choices that change PBVI's policy, judged by what they give: for every
// problem and every configuration (belief expansion farthest / ssea, vector pruning), PBVI
// 500 × 25 from --seeds belief-set seeds; each policy's greedy (alpha argmax) discounted return
// is simulated over --episodes episodes of 100 steps, seed i's episodes on the same streams for
// every configuration (paired). The table gives the mean over seeds ± its standard error, the
// paired difference from the first configuration ± its standard error, and the mean PBVI CPU
// seconds, beliefs and vectors, so configurations compare at equal time.
//   bench_values                 every problem, both tables
//   bench_values --quick         smaller budgets, for a smoke run
//   bench_values --choices-only  only the second table
//   bench_values --seeds N --episodes E   (defaults 5 and 500)
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "runtime/timing.hpp"
#include "inference/planning/planner.hpp"
#include "runtime/evaluation.hpp"
#include "stdlib/problem_source.hpp"

namespace {

struct Reference {
  std::string problem;    // a file under PPI_PROBLEMS_DIR or builtin:NAME
  std::string published;  // the reference value, as published / measured
  std::string source;
  int bpi_nodes;          // BPI node cap (0: skip BPI, too large for a table run)
};

// The problem set's published reference values of these exact files (its reference-values.md, §0 and §1).
const std::vector<Reference> kReferences = {
    {"tiger.95.POMDP", "19.37", "exact (pomdp-solve, SARSOP)", 20},
    {"tiger.aaai.POMDP", "1.9334", "exact (belief grid; R pomdp)", 20},
    {"shuttle.95.POMDP", "32.89", "SARSOP, pomdp-solve incprune", 20},
    {"RockSample_4_4.pomdp", "17.92", "SARSOP converged", 10},
    {"hallway.POMDP", "0.989 - 1.208", "SARSOP bounds after 30 s", 10},
    {"hallway2.POMDP", "0.334 - 0.910", "SARSOP bounds after 30 s", 10},
    {"TagAvoid.pomdp", "-6.26 - -1.68", "SARSOP bounds after 30 s", 0},
    {"builtin:network", "-", "none published for the uniform start", 20},
    {"builtin:follow", "-", "none published", 10},
    {"builtin:gridworld", "-", "none published", 10},
};

double cpu_seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Choice {
  std::string label;
  ppi::BeliefExpansion expansion;
  double prune;
};

const std::vector<Choice> kChoices = {
    {"farthest", ppi::BeliefExpansion::farthest, 0},
    {"ssea", ppi::BeliefExpansion::ssea, 0},
    {"farthest, prune 1e-5", ppi::BeliefExpansion::farthest, 1e-5},
    {"farthest, prune 1e-3", ppi::BeliefExpansion::farthest, 1e-3},
};

double mean_of(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

/// Standard error of the mean of x (0 for a single value).
double se_of(const std::vector<double>& x) {
  if (x.size() < 2) return 0;
  const double m = mean_of(x);
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()));
}

void choices_table(const std::vector<std::string>& sources, int seeds, int episodes) {
  fmt::print("| problem | choice | simulated return ± s.e. | difference from {} ± s.e. | PBVI s | beliefs | vectors |\n",
             kChoices.front().label);
  fmt::print("|---|---|---:|---:|---:|---:|---:|\n");
  for (const std::string& source : sources) {
    const ppi::Pomdp pomdp = ppi::load_problem(source);
    std::vector<double> first;
    for (const Choice& choice : kChoices) {
      std::vector<double> returns, diffs;
      double seconds = 0, beliefs = 0, vectors = 0;
      for (int seed = 1; seed <= seeds; ++seed) {
        ppi::PbviOptions o;
        o.seed = static_cast<std::uint64_t>(seed);
        o.expansion = choice.expansion;
        o.prune = choice.prune;
        const double t0 = ppi::timing::thread_cpu_seconds();
        const ppi::PbviResult r = ppi::solve_pbvi(pomdp, o);
        seconds += ppi::timing::thread_cpu_seconds() - t0;
        beliefs += static_cast<double>(r.beliefs_used);
        vectors += r.policy.size();
        ppi::AlphaVectorController controller(pomdp, r.policy);
        returns.push_back(ppi::simulate_return(pomdp, controller, episodes, 100, 1000 + static_cast<std::uint64_t>(seed)).mean);
      }
      if (first.empty()) first = returns;
      for (std::size_t i = 0; i < returns.size(); ++i) diffs.push_back(returns[i] - first[i]);
      const std::string name = source.starts_with("builtin:") ? source : source.substr(source.find_last_of('/') + 1);
      fmt::print("| {} | {} | {:.3f} ± {:.3f} | {:+.3f} ± {:.3f} | {:.3f} | {:.0f} | {:.0f} |\n", name, choice.label,
                 mean_of(returns), se_of(returns), mean_of(diffs), se_of(diffs), seconds / seeds, beliefs / seeds,
                 vectors / seeds);
      std::fflush(stdout);
    }
  }
  fmt::print("\nPBVI 500 beliefs × 25 backups from belief-set seeds 1..{}; greedy policy, {} episodes × 100 steps per seed "
             "(seed i's episodes on the same streams for every choice); ± is the standard error over seeds; PBVI s is "
             "thread CPU time per solve.\n",
             seeds, episodes);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, choices_only = false;
  int seeds = 5, episodes = 500;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    else if (std::strcmp(argv[i], "--choices-only") == 0) choices_only = true;
    else if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) seeds = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--episodes") == 0 && i + 1 < argc) episodes = std::max(1, std::atoi(argv[++i]));
    else {
      fmt::print(stderr, "usage: bench_values [--quick] [--choices-only] [--seeds N] [--episodes E]\n");
      return 2;
    }
  }
  if (quick) seeds = std::min(seeds, 2), episodes = std::min(episodes, 100);
  std::vector<std::string> sources;
  for (const Reference& ref : kReferences)
    sources.push_back(ref.problem.starts_with("builtin:") ? ref.problem : std::string(PPI_PROBLEMS_DIR) + "/" + ref.problem);
  if (choices_only) {
    choices_table(sources, seeds, episodes);
    return 0;
  }
  const int converged_backups = quick ? 60 : 300;
  const int bpi_iterations = quick ? 5 : 30;
  fmt::print("| problem | S/A/Z | published V(b0) | source | PBVI 500×25 | PBVI 500×{} | simulated (25) | BPI (nodes, sweeps) | seconds PBVI / BPI |\n",
             converged_backups);
  fmt::print("|---|---|---|---|---|---|---|---|---|\n");
  for (const Reference& ref : kReferences) {
    const std::string source = ref.problem.starts_with("builtin:") ? ref.problem : std::string(PPI_PROBLEMS_DIR) + "/" + ref.problem;
    const ppi::Pomdp pomdp = ppi::load_problem(source);
    ppi::PbviOptions pbvi;
    ppi::PlannedPolicy p25, pconv, bpi;
    const double t25 = cpu_seconds_of([&] { p25 = ppi::PbviPlanner(pbvi).plan(pomdp, 1); });
    pbvi.backups = converged_backups;
    pbvi.tolerance = 1e-6;
    pconv = ppi::PbviPlanner(pbvi).plan(pomdp, 1);
    auto controller = p25.make_controller();
    const ppi::SimulatedReturn sim = ppi::simulate_return(pomdp, *controller, quick ? 200 : 2000, 100, 7);
    std::string bpi_cell = "skipped (size)";
    double tb = 0;
    if (ref.bpi_nodes > 0) {
      ppi::BpiOptions s = ppi::default_bpi_options();
      s.max_nodes = ref.bpi_nodes;
      s.iterations = bpi_iterations;
      tb = cpu_seconds_of([&] { bpi = ppi::BpiPlanner(s).plan(pomdp, 0); });
      bpi_cell = fmt::format("{:.4f} ({}, {})", bpi.value, bpi.size, bpi.iterations);
    }
    fmt::print("| {} | {}/{}/{} | {} | {} | {:.4f} | {:.4f} ({} backups) | {:.3f} ± {:.3f} | {} | {:.2f} / {:.2f} |\n",
               ref.problem, pomdp.num_states(), pomdp.num_actions(), pomdp.num_observations(), ref.published, ref.source,
               p25.value, pconv.value, pconv.iterations, sim.mean, sim.ci95, bpi_cell, t25, tb);
    std::fflush(stdout);
  }
  fmt::print("\nPBVI values are lower bounds at b0 (Γ_0 = R, then backups−1 backups; 500 beliefs, seed 1).\n"
             "Simulated: discounted return of the 25-backup policy over 100 steps, mean ± 95% CI.\n"
             "BPI: exact value of the controller, from PBVI 500×25's policy graph capped at the nodes shown (ppi::plan), and its sweeps.\n\n");
  choices_table(sources, seeds, episodes);
}
