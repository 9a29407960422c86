#pragma once
// Shared pieces of the ppi subcommands: the common flags and how results reach the user.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "runtime/evaluation.hpp"

namespace ppi {
class Registry;
namespace lang {
struct Compilation;
}
}  // namespace ppi

namespace ppi::cli {

/// Flags every subcommand accepts (before or after the subcommand name).
struct GlobalOptions {
  std::uint64_t seed = 1;
  bool seed_given = false;  ///< --seed was on the command line (a resume otherwise takes the run's own)
  int threads = 1;
  std::string out_dir;  ///< empty: write no files
  bool quiet = false;
  bool json = false;    ///< one JSON object on stdout instead of text
  std::string command_line;  ///< argv joined with spaces (recorded in run metadata)
};

/// A subcommand registers its flags on `app` and returns the action to run after parsing.
using Action = std::function<int()>;

/// Prints `text` unless --quiet or --json is set.
void say(const GlobalOptions& g, const std::string& text);
/// Prints one JSON object on stdout (used with --json).
void emit_json(const nlohmann::json& j);

/// Accepts a finite number ≥ 0 (CLI11's own range check prints the whole double range).
CLI::Validator finite_non_negative();

/// --threads-per-trial N of the commands that run experiments (infer, sweep).
void add_threads_per_trial_option(CLI::App& app, int& threads_per_trial);

/// --episodes and --steps for commands that simulate a policy.
void add_simulation_flags(CLI::App& app, int& episodes, int& steps);
/// The "simulated" object of --json output.
nlohmann::json simulated_json(const SimulatedReturn& sim);

/// The spec commands' shared flags: the spec file, `--plugin LIB` (repeatable: shared libraries
/// adding registry entries) and `--problems DIR` (repeatable: where problem files are looked for
/// after the spec's own directory, before $PPI_PROBLEM_PATH). Defined in check_command.cpp.
struct SpecFlags {
  std::string spec;
  std::vector<std::string> plugins;
  std::vector<std::string> problems;
};
void add_spec_flags(CLI::App& app, SpecFlags& flags, bool with_spec = true);
/// The built-ins plus every --plugin, loaded in order (ppi::UsageError when one fails to load).
std::unique_ptr<Registry> load_registry(const SpecFlags& flags);
/// Runs the front end on flags.spec; prints the diagnostics (warnings too) on stderr unless
/// `quiet_diagnostics`. `sweep`: compile a sweep's cells (lang::CompileOptions::sweep);
/// `overrides`: the --set assignments (lang::CompileOptions::overrides).
lang::Compilation compile_spec(const SpecFlags& flags, const Registry& registry, bool quiet_diagnostics = false,
                               bool sweep = false, const std::vector<std::string>& overrides = {});

Action add_evaluate_command(CLI::App& app, const GlobalOptions& g);
Action add_solve_command(CLI::App& app, const GlobalOptions& g);
Action add_export_command(CLI::App& app, const GlobalOptions& g);
Action add_problems_command(CLI::App& app, const GlobalOptions& g);
Action add_check_command(CLI::App& app, const GlobalOptions& g);
Action add_graph_command(CLI::App& app, const GlobalOptions& g);
Action add_explain_command(CLI::App& app, const GlobalOptions& g);
Action add_kernels_command(CLI::App& app, const GlobalOptions& g);
Action add_simulate_command(CLI::App& app, const GlobalOptions& g);
Action add_posterior_command(CLI::App& app, const GlobalOptions& g);
Action add_infer_command(CLI::App& app, const GlobalOptions& g);
Action add_score_command(CLI::App& app, const GlobalOptions& g);
Action add_report_command(CLI::App& app, const GlobalOptions& g);
Action add_sweep_command(CLI::App& app, const GlobalOptions& g);

}  // namespace ppi::cli
