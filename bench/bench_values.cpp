// Planner values against published ones: for every problem with a published or independently
// measured value, our PBVI (the paper's 500 beliefs × 25 backups, and run to convergence) and BPI
// values at b0, beside the reference. Prints a Markdown table (docs/results/planners.md).
//   bench_values            every problem
//   bench_values --quick    smaller budgets, for a smoke run
#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <string>
#include <vector>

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

// From ../shared/problems/reference-values.md §0 and §1 (values of these exact files).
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
};

double cpu_seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int converged_backups = quick ? 60 : 300;
  const int bpi_iterations = quick ? 5 : 30;
  fmt::print("| problem | S/A/Z | published V(b0) | source | PBVI 500×25 | PBVI 500×{} | simulated (25) | BPI (nodes, sweeps) | seconds PBVI / BPI |\n",
             converged_backups);
  fmt::print("|---|---|---|---|---|---|---|---|---|\n");
  for (const Reference& ref : kReferences) {
    const std::string source = ref.problem.starts_with("builtin:") ? ref.problem : std::string(PPI_PROBLEMS_DIR) + "/" + ref.problem;
    const ppi::Pomdp pomdp = ppi::load_problem(source);
    ppi::PlannerSettings pbvi;
    pbvi.pbvi.seed = 1;
    ppi::PlannedPolicy p25, pconv, bpi;
    const double t25 = cpu_seconds_of([&] { p25 = ppi::plan(pomdp, pbvi); });
    pbvi.pbvi.backups = converged_backups;
    pbvi.pbvi.tolerance = 1e-6;
    pconv = ppi::plan(pomdp, pbvi);
    auto controller = p25.make_controller();
    const ppi::SimulatedReturn sim = ppi::simulate_return(pomdp, *controller, quick ? 200 : 2000, 100, 7);
    std::string bpi_cell = "skipped (size)";
    double tb = 0;
    if (ref.bpi_nodes > 0) {
      ppi::PlannerSettings s;
      s.name = "bpi";
      s.bpi.max_nodes = ref.bpi_nodes;
      s.bpi.iterations = bpi_iterations;
      tb = cpu_seconds_of([&] { bpi = ppi::plan(pomdp, s); });
      bpi_cell = fmt::format("{:.4f} ({}, {})", bpi.value, bpi.size, bpi.iterations);
    }
    fmt::print("| {} | {}/{}/{} | {} | {} | {:.4f} | {:.4f} ({} backups) | {:.3f} ± {:.3f} | {} | {:.2f} / {:.2f} |\n",
               ref.problem, pomdp.num_states(), pomdp.num_actions(), pomdp.num_observations(), ref.published, ref.source,
               p25.value, pconv.value, pconv.iterations, sim.mean, sim.ci95, bpi_cell, t25, tb);
    std::fflush(stdout);
  }
  fmt::print("\nPBVI values are lower bounds at b0 (Γ_0 = R, then backups−1 backups; 500 beliefs, seed 1).\n"
             "Simulated: discounted return of the 25-backup policy over 100 steps, mean ± 95% CI.\n"
             "BPI: exact value of the controller, from one blind node, node cap and sweeps as shown.\n");
}
