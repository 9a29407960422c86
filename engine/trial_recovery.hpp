#pragma once
// Complete trials rebuilt from a run directory's results when their checkpoints are gone: a run
// directory kept as its small files only (run.json, summary.json, curves.csv, e.g. committed to a
// repository from a machine that was not kept) still resumes with the trials it finished, and only
// the unfinished ones run again. summary.json's per_trial entry and the trial's curves.csv rows hold
// everything the results are computed from; the rebuilt record is accepted only when the summary
// computed from it is the entry it came from, number for number.
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "engine/checkpoint.hpp"
#include "engine/experiment.hpp"

namespace ppi {

struct RunInfo;

/// Elapsed (wall-clock) seconds of one trial by phase, summed over its updates (run.json's
/// "trial_seconds"): its CPU seconds only while the trial's threads had their cores to themselves.
struct PhaseSeconds {
  double inference = 0, planning = 0, test_episodes = 0;
};

/// What recover_complete_trials found.
struct RecoveredTrials {
  /// Complete checkpoints (complete = true, the record rebuilt, no histories: a finished trial
  /// needs none), by trial.
  std::map<int, TrialCheckpoint> trials;
  /// The rebuilt trials' seconds where run.json recorded them ("trial_seconds").
  std::map<int, PhaseSeconds> seconds;
  /// Sentences on the trials summary.json lists but that could not be rebuilt, and why.
  std::vector<std::string> refused;
};

/// The complete trials of `summary` (summary.json as written) that are not in `skip` (trials with a
/// checkpoint), rebuilt from their per_trial entries and their rows of `curves_text` (curves.csv;
/// `curves_name` names it in messages). `run_json` is the run's earlier run.json (its
/// "trial_seconds" give the rebuilt trials' seconds). A summary that is not a ppi summary gives
/// nothing to rebuild; a trial whose rows or numbers do not agree with its entry is refused.
RecoveredTrials recover_complete_trials(const RunInfo& info, const nlohmann::json& summary, const std::string& curves_text,
                                        const std::string& curves_name, const nlohmann::json& run_json,
                                        const std::set<int>& skip);

}  // namespace ppi
