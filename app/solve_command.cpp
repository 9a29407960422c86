#include <fmt/format.h>

#include <chrono>
#include <filesystem>

#include "app/command.hpp"
#include "inference/planning/pbvi.hpp"
#include "runtime/evaluation.hpp"
#include "runtime/output.hpp"
#include "runtime/rng.hpp"
#include "stdlib/problem_source.hpp"

namespace ppi::cli {
namespace {

struct SolveOptions {
  std::string problem;
  std::string planner = "pbvi";
  int beliefs = 500;
  int backups = 25;
  double tolerance = 0.0;
  int episodes = 1000;
  int steps = 100;
};

}  // namespace

Action add_solve_command(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<SolveOptions>();
  app.add_option("problem", o->problem, "A .POMDP file or builtin:NAME (see 'ppi problems')")->required();
  app.add_option("--planner", o->planner, "Planner to use")->check(CLI::IsMember({"pbvi"}))->capture_default_str();
  app.add_option("--beliefs", o->beliefs, "PBVI: number of sampled beliefs")->check(CLI::Range(1, 10000000))->capture_default_str();
  app.add_option("--backups", o->backups, "PBVI: number of backups (the first is the one-step reward)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--tolerance", o->tolerance, "PBVI: stop when no belief's value changes by more than this (0: run every backup)")
      ->check(CLI::Range(0.0, 1e300))
      ->capture_default_str();
  app.add_option("--episodes", o->episodes, "Episodes to simulate the policy for")->check(CLI::Range(1, 100000000))->capture_default_str();
  app.add_option("--steps", o->steps, "Steps per simulated episode")->check(CLI::Range(1, 100000000))->capture_default_str();

  return [o, &g] {
    const auto t0 = std::chrono::steady_clock::now();
    const Pomdp pomdp = load_problem(o->problem);
    PbviOptions opts;
    opts.beliefs = o->beliefs;
    opts.backups = o->backups;
    opts.tolerance = o->tolerance;
    opts.seed = derive_seed(g.seed, {0});
    const PbviResult result = solve_pbvi(pomdp, opts);
    AlphaVectorController controller(pomdp, result.policy);
    const SimulatedReturn sim = simulate_return(pomdp, controller, o->episodes, o->steps, derive_seed(g.seed, {1}));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    nlohmann::json j = {
        {"problem", o->problem},
        {"planner", o->planner},
        {"states", pomdp.num_states()},
        {"actions", pomdp.num_actions()},
        {"observations", pomdp.num_observations()},
        {"discount", pomdp.discount},
        {"value", result.value_at_start},
        {"simulated",
         {{"mean", sim.mean}, {"ci95", sim.ci95}, {"episodes", sim.episodes}, {"steps", sim.steps},
          {"undiscounted_mean", sim.undiscounted_mean}}},
        {"alpha_vectors", result.policy.size()},
        {"beliefs", result.beliefs_used},
        {"backups", result.backups_done},
        {"planner_seconds", result.seconds},
        {"seconds", seconds},
        {"seed", g.seed},
    };
    if (!g.out_dir.empty()) {
      const std::filesystem::path dir(g.out_dir);
      write_file_atomic(dir / "policy.json", result.policy.to_json(pomdp.action_names).dump(1) + "\n");
      write_file_atomic(dir / "summary.json", j.dump(2) + "\n");
    }
    if (g.json) {
      emit_json(j);
    } else {
      say(g, fmt::format("problem      {} ({} states, {} actions, {} observations, discount {})\n", o->problem,
                         pomdp.num_states(), pomdp.num_actions(), pomdp.num_observations(), pomdp.discount));
      say(g, fmt::format("planner      pbvi: {} beliefs, {} backups\n", result.beliefs_used, result.backups_done));
      say(g, fmt::format("value        {:.4f} at the start belief\n", result.value_at_start));
      say(g, fmt::format("simulated    {:.4f} ± {:.4f} (95% CI, {} episodes of {} steps, discounted)\n", sim.mean, sim.ci95,
                         sim.episodes, sim.steps));
      say(g, fmt::format("alpha        {} vectors\n", result.policy.size()));
      say(g, fmt::format("time         {:.3f} s planning, {:.3f} s total\n", result.seconds, seconds));
      if (!g.out_dir.empty()) say(g, fmt::format("wrote        {}/policy.json, {}/summary.json\n", g.out_dir, g.out_dir));
    }
    return 0;
  };
}

}  // namespace ppi::cli
