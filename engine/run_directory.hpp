#pragma once
// The directory a `ppi infer` run leaves (docs/formats.md describes every file):
//   run.json       the resolved spec, seed, threads, versions, command line, start/end time,
//                  status (running, complete, interrupted, time_limit, failed), the protocol's
//                  size (trials, interactions, update interval), seconds per phase
//   curves.csv     one row per trial × update (the learning curves)
//   summary.json   Table 1's columns for this approach beside the random and true-model policies:
//                  the cumulative reward (the area under the test curve), the training reward
//                  and the final reward
//   (the report of report/report.hpp — table.md, table.csv, curves.png/.svg, report.html — is
//   written by ppi infer when the run ends)
//   trace/trial-T.csv          every sweep of every update of trial T (kernels' figures)
//   trace/trial-T-weights.csv  the samples' weights at every update of trial T
//   checkpoint/trial-T.json    the trial's state after its last update (engine/checkpoint.hpp)
//   samples/trial-T/update-U/  with --save-samples: the sampled models (.POMDP) and their plans,
//                              the sampled controllers (FSC JSON), loadable by `ppi evaluate`
// Every file except the per-trial traces is rewritten whole through a temporary file and a rename
// after every finished update, so a reader never sees a torn file; curves.csv and summary.json
// hold no timing, so they are byte-identical for the same spec and seed whatever --threads is.
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "engine/checkpoint.hpp"
#include "engine/experiment.hpp"
#include "engine/trial_recovery.hpp"

namespace ppi {

/// What run.json says about the run besides its results.
struct RunInfo {
  std::string spec_path;
  std::string spec_text;  ///< the resolved spec (`ppi explain`'s text)
  std::string approach;
  std::string paper;      ///< "approach #3 (joint model-policy inference)"
  std::string variant;    ///< a sweep cell's variant ("pbvi.beliefs=100"): a column of its own in Table 1
  std::string environment;
  std::string problem;    ///< Table 1's row: a built-in's call ("tiger"), a file environment's declared name
  std::string episode_end;
  std::string command_line;
  std::vector<std::string> overrides;  ///< --set assignments (already in spec_text)
  std::uint64_t seed = 1;
  int threads = 1;
  int ranks = 1;  ///< MPI ranks the trials were spread over
  /// The protocol's size, so a reader of an unfinished run can say what is missing.
  int trials = 0;
  long long iterations = 0, update_every = 0;
  double expert_until = 0;  ///< interactions; the expert's demonstrations stop there
  bool has_expert = false;
  double time_limit = 0;    ///< --time-limit seconds (0: none)
  nlohmann::json program;  ///< InferenceProgram::to_json()
  nlohmann::json graph;    ///< FactorGraph::to_json()
};

/// Table 1's row for a run on `environment`: a built-in problem by its call ("tiger",
/// "rocksample(n = 5, k = 7)"), a problem read from a file by the name the spec declares it under
/// (`environment cheese = pomdp("cheese.95.POMDP");` is "cheese").
std::string problem_name(const DataSource& environment);

/// What run.json says of a bound run: its approach, environment, problem, episode-end rule,
/// protocol size, program and graph. The caller adds where it came from (spec, seed, threads,
/// command line, overrides, time limit).
RunInfo describe_run(const RunPlan& plan);

/// Writes a run directory as the run goes. Thread-safe.
class RunDirectory {
 public:
  /// Creates `dir` (it must not hold a run already unless `force`), writes run.json with status
  /// "running". Throws ppi::UsageError when the directory holds another run and !force.
  RunDirectory(std::filesystem::path dir, RunInfo info, bool force);
  /// Resume: `dir` must hold a run of the same resolved spec, seed and ppi version (ppi::UsageError
  /// saying which differs otherwise). Its checkpoints are loaded, the appended traces are cut back
  /// to what the checkpoints saw, and curves.csv and summary.json are rebuilt from them.
  struct Resume {};
  RunDirectory(std::filesystem::path dir, RunInfo info, Resume);
  /// The last checkpoint of every trial that had one when the resume constructor read them, and
  /// the complete trials rebuilt from summary.json and curves.csv whose checkpoints were gone
  /// (engine/trial_recovery.hpp).
  const std::map<int, TrialCheckpoint>& checkpoints() const { return checkpoints_; }
  /// The trials of checkpoints() rebuilt from the results, and sentences on those that could not be.
  const std::set<int>& rebuilt_trials() const { return rebuilt_; }
  const std::vector<std::string>& not_rebuilt() const { return not_rebuilt_; }
  /// Resume: how the graph this build compiles the spec to differs from the graph run.json records
  /// (a build whose defaults differ from the one that started the run: up to three entries, each
  /// with both values); empty when they agree or run.json records none.
  const std::string& graph_difference() const { return graph_difference_; }
  /// After every update and every trial: checkpoint/trial-T.json (with the traces' sizes).
  void checkpoint(TrialCheckpoint c);

  const std::filesystem::path& path() const { return dir_; }
  /// Complete trials written so far (by every rank).
  std::size_t trials_done();
  /// After every update: curves.csv, the trial's trace files, run.json.
  void update(const UpdateRecord& row, const UpdateTrace& trace);
  /// The same with the trace files' new rows already rendered (trace_text, weights_text): how rank 0
  /// writes the updates other MPI ranks send it.
  void update(const UpdateRecord& row, const std::string& trace_rows, const std::string& weights_rows);
  static std::string trace_text(const UpdateTrace& trace);
  static std::string weights_text(const UpdateTrace& trace);
  /// After every trial: summary.json.
  void trial(const TrialRecord& trial);
  /// The samples of one update (--save-samples).
  void samples(int trial, int update, const InferenceResult& result);
  /// The files of samples(): (path relative to the run directory, content).
  static std::vector<std::pair<std::string, std::string>> sample_files(int trial, int update, const InferenceResult& result);
  /// The first test episode of an update in a world with a picture: paths/scenery.csv
  /// (`line, point, x, y`: the world's fixed lines) and paths/trial-T-update-U.csv (`step, point,
  /// x, y`: the pose before the first step, step 0, and after each).
  void episode_path(int trial, int update, const std::vector<Polyline>& scenery, const std::vector<Polyline>& poses);
  /// The files of episode_path(): (path relative to the run directory, content).
  static std::vector<std::pair<std::string, std::string>> path_files(int trial, int update, const std::vector<Polyline>& scenery,
                                                                     const std::vector<Polyline>& poses);
  /// Writes files given relative to the run directory (paths leaving it are refused).
  void write_files(const std::vector<std::pair<std::string, std::string>>& files);
  /// The end: status "complete", "interrupted", "time_limit" or "failed" (with the message), end
  /// time, seconds.
  void finish(const std::string& status, double seconds, const std::string& message = {});

  /// curves.csv's text for rows sorted by (trial, update) (exposed for tests).
  static std::string curves_csv(const std::vector<UpdateRecord>& rows);
  /// curves.csv's rows read back, in file order (`name:line` in messages): the inverse of
  /// curves_csv on what the file holds (its timings and `histories` are not in it).
  static std::vector<UpdateRecord> read_curves_csv(const std::string& text, const std::string& name);
  /// summary.json's document for complete trials (in trial order).
  static nlohmann::json summary_json(const RunInfo& info, const std::vector<TrialRecord>& trials);

 private:
  void write_run_json(const std::string& status, const std::string& message);
  /// run.json's "trial_seconds": each complete trial's elapsed seconds by phase (a rebuilt trial's
  /// when its earlier run.json recorded them).
  nlohmann::json trial_seconds_json() const;

  std::filesystem::path dir_;
  RunInfo info_;
  std::string started_;
  std::mutex lock_;
  std::map<std::pair<int, int>, UpdateRecord> rows_;
  std::map<int, TrialRecord> trials_;
  std::map<int, TrialCheckpoint> checkpoints_;
  std::set<int> rebuilt_;
  std::map<int, PhaseSeconds> rebuilt_seconds_;
  std::vector<std::string> not_rebuilt_;
  std::string graph_difference_;
  int resumes_ = 0;
  double seconds_inference_ = 0, seconds_planning_ = 0, seconds_test_ = 0;
  std::string finished_;
  double seconds_total_ = 0;
};

/// The observer that writes every update, trial, sample set and checkpoint of a run into `run`
/// (what `ppi infer` records; it adds its progress display and stop requests on top).
ExperimentObserver recorder(RunDirectory& run);

/// One run of `plan` into a new directory: run.json from `info` (describe_run(plan) and what the
/// caller adds), every update and trial as it finishes, then the status ("complete", or
/// "interrupted" when options stopped it). What `ppi infer` does without its display, resume and
/// ranks, for programs that link ppi. `force`: replace a run already in `dir`.
ExperimentResult run_to_directory(const RunPlan& plan, const std::filesystem::path& dir, RunInfo info,
                                  const ExperimentOptions& options = {}, bool force = false);

/// Table 1's cumulative reward of a trial: the area under its test curve, the sum over the trial's
/// updates of the mean undiscounted test return (0 for a trial without updates).
double test_curve_area(const TrialRecord& trial);
/// The same for one of the trial's reference policies (random, the true model's plan): they do not
/// learn, so their test curve is flat at their test mean over the trial's updates.
double reference_curve_area(const TrialRecord& trial, const ReferenceRecord& reference);
/// The per-step reading of the cumulative reward: the per-step test reward of each update counted
/// for every interaction since the update before it (Σ_k rate_k · (n_k − n_{k−1})), the area under
/// the learning curve drawn over interactions. NaN when an update did not record the rate.
double per_step_curve_area(const TrialRecord& trial);
/// The same for a reference policy: its per-step test reward times the trial's interactions at its
/// last update.
double reference_per_step_area(const TrialRecord& trial, const ReferenceRecord& reference);

/// The default run directory: runs/<spec file stem>-<local time YYYYmmdd-HHMMSS>.
std::filesystem::path default_run_directory(const std::string& spec_path);

}  // namespace ppi
