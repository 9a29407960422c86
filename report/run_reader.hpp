#pragma once
// Reading a `ppi infer` run directory back (engine/run_directory.hpp writes it): run.json,
// summary.json (complete trials), curves.csv (one row per trial × update) and the per-trial
// traces. A run that was interrupted reads as what it finished; a torn last line of a trace
// (a process killed mid-append) is skipped.
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "runtime/csv.hpp"

namespace ppi::report {

/// One row of curves.csv.
struct CurvePoint {
  int trial = 0, update = 0;
  long long n = 0, expert_steps = 0;
  double test_return = 0, test_return_ci95 = 0;
  double test_per_step = 0;  ///< each episode's return over its length (NaN: a run directory without the column)
  double training_reward = 0;  ///< the agent's training rewards so far
  int samples = 0;
  double ess = 0;
  double world_states = -1, policy_nodes = -1;  ///< -1: not sampled
};

/// One policy's numbers of Table 1 in a trial. Cumulative: the area under the test curve (the sum
/// over updates of the mean test return; NaN when neither summary.json nor curves.csv gives it).
/// Training: the rewards of the N training interactions summed. Final: the test mean after the
/// last update. Per step (NaN in a run directory written without them): the cumulative and final
/// reward with each test episode's return divided by its length, the cumulative one counting each
/// update's rate for the interactions since the update before.
struct PolicyOutcome {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  double cumulative = 0, training = 0, final_reward = 0, cumulative_per_step = kUnknown, final_per_step = kUnknown;
};

/// A complete trial: the agent's numbers, and its reference policies'.
struct TrialOutcome : PolicyOutcome {
  int trial = 0;
  /// The references the summary holds, by key (reference_keys()): the random policy always, the
  /// true model's plan in a world with a tabular model, the expert where it gave demonstrations.
  std::map<std::string, PolicyOutcome> references;
};

/// The reference policies' keys in summary.json, in the order tables and pictures show them:
/// "random", "true_model", "expert".
const std::vector<std::string>& reference_keys();

/// Everything a report needs from one run directory.
struct RunRecord {
  std::filesystem::path dir;
  nlohmann::json run;  ///< run.json as written
  std::string approach, environment, status;
  std::string problem_name;  ///< run.json's "problem" ("" in a run directory written without it)
  std::string variant;  ///< a sweep cell's variant ("pbvi.beliefs=100"); empty otherwise
  std::uint64_t seed = 0;
  int trials_planned = 0;
  long long iterations = 0, update_every = 0;
  double expert_until = 0;
  bool has_expert = false;
  int burnin = 0;  ///< the program's burn-in sweeps (0 when it has none)
  std::vector<CurvePoint> curves;       ///< in (trial, update) order
  std::vector<TrialOutcome> complete;   ///< the trials summary.json holds, in trial order

  /// Table 1's column of this run: the approach, or "approach|variant" for a sweep cell with a variant.
  std::string column() const { return variant.empty() ? approach : approach + "|" + variant; }
  /// "tiger" for "tiger()"; other environments as written.
  std::string problem() const;
  /// The updates a complete trial makes at most: iterations / update_every.
  long long planned_updates() const;
  /// Sentences on what did not finish ("3 of 10 trials complete (interrupted); trial 4 stopped after
  /// 5 of at most 25 updates"); empty for a complete run.
  std::vector<std::string> missing() const;
};

/// The run directories DIR stands for: DIR itself, or for a `ppi sweep` directory (sweep.json, no
/// run.json) every cell of it that has started (cells/NAME/run.json), in the sweep's order.
std::vector<std::filesystem::path> run_directories(const std::filesystem::path& dir);

/// Reads DIR. Throws ppi::UsageError naming the file when run.json is missing or is not a ppi
/// run, and std::runtime_error naming file:line for a malformed curves.csv row.
RunRecord read_run(const std::filesystem::path& dir);

/// One sweep of trace/trial-T.csv (the columns a report draws).
struct SweepPoint {
  int update = 0, chain = 0;
  std::string phase;
  long long sweep = 0;
  int world_states = -1, policy_nodes = -1;
  double world_log_joint = 0, policy_log_joint = 0;
  double world_log_likelihood = 0;  ///< NaN: not set (or a trace written before ppi had the column)
  double world_alpha = 0, world_gamma = 0, policy_alpha = 0, policy_gamma = 0;  ///< NaN: not set
};

/// trace/trial-T.csv of `run`; throws ppi::UsageError when the trial has no trace.
std::vector<SweepPoint> read_trace(const RunRecord& run, int trial);

}  // namespace ppi::report
