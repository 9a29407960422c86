#pragma once
// One experiment run into one run directory, as `ppi infer` does it and as `ppi sweep` does it for
// every cell: --set overrides applied to the checked spec, run.json's metadata, the run directory
// opened fresh or resumed, the protocol run with progress, interrupts and the time limit, the
// status written, and the run's report.
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "app/command.hpp"
#include "engine/factor_graph.hpp"
#include "engine/inference_program.hpp"
#include "lang/check.hpp"

namespace ppi::cli {

/// A compiled spec that runs: the checked spec (its --set overrides applied), its graph and program.
struct CompiledRun {
  lang::CheckedSpec checked;
  FactorGraph graph;
  InferenceProgram program;
};

/// What a run directory's run.json says about the run it holds, for `ppi infer --resume DIR`.
struct ResumableRun {
  std::filesystem::path dir;
  std::string spec_path;               ///< the spec file as it was given
  std::string spec_text;               ///< the resolved spec, --set overrides applied
  std::uint64_t seed = 1;
  std::vector<std::string> overrides;  ///< the --set assignments
};
/// Reads DIR/run.json. ppi::UsageError when DIR holds no run or its run.json is not one.
ResumableRun read_resumable_run(const std::filesystem::path& dir);
/// Compiles the run's recorded spec (includes and problem files resolve from its spec path, as
/// they did) with `overrides` (--set) and prints its diagnostics like compile_spec.
lang::Compilation compile_recorded_spec(const ResumableRun& run, const SpecFlags& flags, const Registry& registry,
                                        bool quiet_diagnostics, const std::vector<std::string>& overrides);

/// What one run is asked to do.
struct RunRequest {
  const CompiledRun* run = nullptr;
  const Registry* registry = nullptr;
  std::string spec_path;
  std::vector<std::string> overrides;  ///< every assignment in the resolved spec (run.json)
  std::string variant;                 ///< a sweep cell's variant (run.json; Table 1's column)
  std::filesystem::path dir;
  enum class Mode { fresh, force, resume } mode = Mode::fresh;
  bool save_samples = false;
  /// Seconds after `started` at which every trial stops at its update boundary (0: none).
  double time_limit = 0;
  /// Threads each trial uses for its own work (0: the threads over the trials, the rest inside them).
  int threads_per_trial = 0;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  std::string cell;          ///< a sweep cell's name ("" for ppi infer): on --json lines and messages
  bool write_report = true;  ///< the run's own report in its directory at the end
  bool print_table = true;   ///< table.md on stdout at the end (not --quiet / --json)
  /// Rank 0 decided not to start this run (a sweep stopping): the other ranks are told so.
  bool skip = false;
};

struct RunOutcome {
  std::string status;  ///< complete, interrupted, time_limit, failed
  int exit_code = 0;   ///< 0, 128 + signal, kExitRuntime
  double seconds = 0;
};

/// Runs `request` (the stop signals must be installed). The run directory's constructor's
/// ppi::UsageError (a directory holding another run, a resume of a different spec) propagates.
/// Under `mpirun -n K` every rank calls it with the same request: rank 0 decides and writes,
/// the others run their trials (engine/distributed_run.hpp) and return what they saw.
RunOutcome run_in_directory(const RunRequest& request, const GlobalOptions& g);
/// Several runs (a sweep's cells) at once: rank 0 opens every directory first, then the trials of all
/// of them are dealt out over the ranks in order (a run's trials may run on every rank at once), and
/// each run ends as run_in_directory's would. With one rank the runs still go one after another.
std::vector<RunOutcome> run_in_directories(const std::vector<RunRequest>& requests, const GlobalOptions& g);

}  // namespace ppi::cli
