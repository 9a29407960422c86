#pragma once
// One experiment spread over the ranks of an `mpirun -n K` job (engine/ranks.hpp). Whole trials
// are dealt out: trial t runs on rank (t − 1) mod K. Every rank runs run_experiment on its own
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

/// True when `trial` (1-based) is this rank's.
bool rank_runs_trial(int trial);

/// What rank 0 tells the other ranks before a run: go (with the checkpoints to resume from) or not.
struct RunGoAhead {
  bool go = false;
  std::map<int, TrialCheckpoint> checkpoints;
};
/// Collective: rank 0's `decision` on every rank (the others' argument is ignored).
RunGoAhead broadcast_go_ahead(const RunGoAhead& decision);

/// A rank other than 0: an observer that sends every event of its trials to rank 0 (polls are the
/// local ones given).
ExperimentObserver forwarding_observer(std::function<bool()> interrupted, std::function<bool()> stop_after_update);
/// A rank other than 0, after its trials: done, interrupted or with the failure's message.
void send_done(bool interrupted, const std::string& failure);

/// What the other ranks reported when they were done.
struct RemoteOutcome {
  bool interrupted = false;
  std::vector<std::string> failures;  ///< "rank R: message"
};
/// Rank 0's side of what the other ranks' trials produce, for run_directory_events.
struct RemoteSink {
  RunDirectory* run = nullptr;
  std::function<void(const UpdateRecord&)> on_update;  ///< after run->update (progress, --json)
  std::function<void(int trial)> on_trial;             ///< after run->trial
};
/// Rank 0: receives until every other rank is done, writing their events into `sink.run`.
RemoteOutcome receive_remote_events(const RemoteSink& sink);

}  // namespace ppi
