#pragma once
// Checkpoints of `ppi infer`: after every update of every trial, the trial's whole
// state at that update boundary, so that `ppi infer SPEC --resume DIR` continues a killed run and
// ends with results byte-identical to a run that was never stopped. What is saved: the histories
// so far, the three random streams (world, expert, agent actions) as Boost.Random's text state,
// the interaction counters and the trial's record so far (every UpdateRecord, so curves.csv is
// rebuilt from checkpoints alone). The agent is not saved: it is a deterministic function of the
// histories and the update's seed, so a resume re-runs that one update's inference and planning to
// rebuild it. The sizes of the trial's appended trace files are saved too; a resume cuts them back.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/experiment.hpp"
#include "runtime/history.hpp"

namespace ppi {

/// One trial at an update boundary (or complete).
struct TrialCheckpoint {
  int trial = 0;
  bool complete = false;      ///< the trial ended: `record` is final (references included)
  TrialRecord record;         ///< updates so far and the running sums
  Dataset data;               ///< every history so far, expert ones included
  long long n = 0, last_update = 0;
  int update = 0;             ///< updates done
  int fallbacks_before = 0;
  std::string world_rng, expert_rng, act_rng;  ///< Boost.Random text states
  std::uintmax_t trace_bytes = 0, weights_bytes = 0;  ///< trace/trial-T.csv, trace/trial-T-weights.csv sizes

  nlohmann::json to_json() const;
  /// Throws std::runtime_error naming what is missing or malformed.
  static TrialCheckpoint from_json(const nlohmann::json& j);
};

/// {"mean", "ci95", "n"} (summary.json and the checkpoints).
nlohmann::json to_json(const MeanCi& m);
nlohmann::json to_json(const TrialRecord& r);
/// One row of curves.csv with its timings (checkpoints, and the rows other MPI ranks send rank 0).
nlohmann::json to_json(const UpdateRecord& r);
UpdateRecord update_record_from_json(const nlohmann::json& j);
TrialRecord trial_record_from_json(const nlohmann::json& j);

/// Boost.Random's text state of `rng`, and back (std::runtime_error on a malformed state).
std::string rng_state(const Rng& rng);
Rng rng_from_state(const std::string& state);

}  // namespace ppi
