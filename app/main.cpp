// ppi: the command-line driver. Parses flags, runs one subcommand, maps failures to exit codes:
// 0 ok, 1 runtime failure, 2 bad input or usage. Errors go to stderr.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>

#include "app/command.hpp"
#include "engine/ranks.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi::cli {

void say(const GlobalOptions& g, const std::string& text) {
  if (!g.quiet && !g.json) std::cout << text << std::flush;
}

void emit_json(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

void add_threads_per_trial_option(CLI::App& app, int& threads_per_trial) {
  app.add_option("--threads-per-trial", threads_per_trial,
                 "Threads each trial uses for its own work (its chains, the solves of its samples, approach #3's MH step), "
                 "so that --threads / N trials run at once (default: --threads over the trials, the rest inside them); "
                 "results do not depend on it")
      ->check(CLI::Range(1, 1024))
      ->type_name("N");
}

CLI::Validator finite_non_negative() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(text, &used);
          if (used == text.size() && std::isfinite(v) && v >= 0) return {};
        } catch (const std::exception&) {
        }
        return "must be a finite number >= 0, not '" + text + "'";
      },
      "NUMBER>=0");
}

}  // namespace ppi::cli

namespace {

/// Under mpirun but built without MPI, every process would run the whole job into the same files.
int refuse_mpirun_without_mpi() {
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (ppi::Ranks::available() || !size || std::atoi(size) <= 1) return -1;
  const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
  if (!rank || std::atoi(rank) == 0)
    std::cerr << "ppi: error: this ppi was built without Open MPI, so mpirun would run the whole job in every process; run it "
                 "without mpirun, or install libopenmpi-dev openmpi-bin and rebuild (README.md)\n";
  return ppi::kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ppi;
  if (const int refused = refuse_mpirun_without_mpi(); refused >= 0) return refused;
  try {
    Ranks::init(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "ppi: error: " << e.what() << "\n";
    return kExitRuntime;
  }
  cli::GlobalOptions g;
  for (int i = 0; i < argc; ++i) g.command_line += (i ? " " : "") + std::string(argv[i]);
  CLI::App app{"ppi: nonparametric Bayesian policy priors for reinforcement learning in POMDPs"};
  app.set_version_flag("--version", std::string("ppi ") + PPI_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // common flags may follow the subcommand name
  app.add_option("--seed", g.seed, "Seed for every random stream (default 1)");
  app.add_option("--threads", g.threads, "Worker threads; results do not depend on it")
      ->check(CLI::Range(1, 1024));
  app.add_option("--out", g.out_dir, "Directory to write results into");
  app.add_flag("--quiet,-q", g.quiet, "Print nothing but errors");
  app.add_flag("--json", g.json, "Print one JSON object on stdout, for scripts");

  std::map<const CLI::App*, cli::Action> actions;
  auto add = [&](const char* name, const char* help, auto adder) {
    CLI::App* sub = app.add_subcommand(name, help);
    actions[sub] = adder(*sub, g);
  };
  add("infer", "Run the spec's learning experiment (the paper's protocol) and write a run directory", cli::add_infer_command);
  add("sweep", "Run a spec's sweep { ... }: a grid of experiments (problems x approaches x settings), one run directory per cell, one combined Table 1",
      cli::add_sweep_command);
  add("solve", "Plan in a POMDP and evaluate the policy", cli::add_solve_command);
  add("evaluate",
      "Evaluate a saved policy in a POMDP (simulation, or exactly for controllers), or one update's saved samples beside "
      "their weights",
      cli::add_evaluate_command);
  add("export", "Write a problem as canonical Cassandra .POMDP text to stdout", cli::add_export_command);
  add("problems", "List the built-in problems", cli::add_problems_command);
  add("check", "Check a .ppl spec: every diagnostic, exit 2 on error", cli::add_check_command);
  add("graph", "Print the factor graph of a .ppl spec (text, or Graphviz with --dot)", cli::add_graph_command);
  add("explain", "Print a spec with every default filled in, and its inference program", cli::add_explain_command);
  add("kernels", "List every registry entry with its signature and doc", cli::add_kernels_command);
  add("simulate", "Simulate a policy in a problem and write the histories (JSON Lines)", cli::add_simulate_command);
  add("posterior", "Sample the iPOMDP model or iFSC policy posterior of a history file, on parallel chains", cli::add_posterior_command);
  add("report", "Write Table 1, learning-curve plots and report.html from run directories (or --samples: one update's posterior)",
      cli::add_report_command);
  add("score", "Score world models (or a directory of samples) by how well they predict held-out histories", cli::add_score_command);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "ppi: error: " << e.what() << "\n" << "Run 'ppi --help' for usage.\n";
    return kExitBadInput;
  }
  g.seed_given = app.get_option("--seed")->count() > 0;
  // Under mpirun only infer and sweep spread their work over the ranks; any other command runs on
  // rank 0 alone. The other ranks print nothing (rank 0 says it all).
  const bool spread = app.got_subcommand("infer") || app.got_subcommand("sweep");
  if (Ranks::rank() != 0) {
    if (!spread) return kExitOk;
    g.quiet = true;
    g.json = false;
  }
  // An error on one rank of a job ends the whole job: the others may be waiting for it.
  const auto fail = [&](int code, const std::string& text) {
    if (Ranks::rank() == 0) std::cerr << text << std::flush;
    if (Ranks::distributed()) Ranks::abort(code);
    return code;
  };
  try {
    for (const CLI::App* sub : app.get_subcommands()) return actions.at(sub)();
    return kExitBadInput;
  } catch (const InputError& e) {
    return fail(kExitBadInput, std::string(e.what()) + "\n");
  } catch (const UsageError& e) {
    return fail(kExitBadInput, fmt::format("ppi: error: {}\n", e.what()));
  } catch (const std::exception& e) {
    return fail(kExitRuntime, fmt::format("ppi: error: {} (seed {})\n", e.what(), g.seed));
  }
}
