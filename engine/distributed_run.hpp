#pragma once
// Experiments spread over the ranks of an `mpirun -n K` job (engine/ranks.hpp). Whole trials are
// dealt out: the k-th trial of the runs (one for ppi infer, every cell of a sweep, in order) runs
// on rank k mod K. Every rank runs run_experiment on its own
// trials, with the same seed, so each trial's numbers are those of a single-process run; the other
// ranks send everything their trials produce — curve rows with their rendered trace lines,
// finished trials, checkpoints, saved samples — to rank 0 as JSON messages, and rank 0 writes them
// through the same RunDirectory calls as its own. Messages of one trial arrive in the order they
// were sent (MPI keeps the order between two ranks), so the appended traces come out as in a
// single-process run. Before the trials start rank 0 broadcasts a go-ahead (with the checkpoints of
// a resume) or a stop; after its trials every other rank says it is done (interrupted or failed).
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/checkpoint.hpp"
#include "engine/experiment.hpp"
#include "engine/run_directory.hpp"

namespace ppi {

/// What rank 0 tells the other ranks before the runs: for each, go (with the checkpoints to resume
/// from) or not.
struct RunGoAhead {
  bool go = false;
  std::map<int, TrialCheckpoint> checkpoints;
};
/// Collective: rank 0's `decisions` on every rank (the others' argument is ignored).
std::vector<RunGoAhead> broadcast_go_ahead(const std::vector<RunGoAhead>& decisions);

/// A rank other than 0: an observer that sends every event of its trials of run `run` to rank 0
/// (polls are the local ones given).
ExperimentObserver forwarding_observer(int run, std::function<bool()> interrupted, std::function<bool()> stop_after_update);

/// How one rank's share of a run ended.
struct CellOutcome {
  bool interrupted = false;
  std::string failure;  ///< empty: none
};
/// A rank other than 0, after all its trials: done, with how its share of each run ended.
void send_done(const std::vector<CellOutcome>& runs);

/// What the other ranks reported when they were done, per run.
struct RemoteOutcome {
  struct Run {
    bool interrupted = false;
    std::vector<std::string> failures;  ///< "rank R: message"
  };
  std::vector<Run> cells;
};
/// Rank 0's side of what the other ranks' trials of one run produce.
struct RemoteSink {
  RunDirectory* run = nullptr;                         ///< null: the run does not go (a message for it is an error)
  std::function<void(const UpdateRecord&)> on_update;  ///< after run->update (progress, --json)
  std::function<void(int trial)> on_trial;             ///< after run->trial
};
/// Rank 0: receives until every other rank is done, writing each run's events through sinks[run].
RemoteOutcome receive_remote_events(const std::vector<RemoteSink>& sinks);

}  // namespace ppi
