#pragma once
// `ppi report --samples`: the pictures a user looks at to trust one update of a run — the
// histogram of instantiated world-model states and controller nodes over the retained sweeps,
// the log joint of every chain sweep by sweep, α0 and γ of every chain, and the effective sample
// size of the importance weights over the trial's updates (docs/cli.md says how to read them) —
// and whether the update's world-model chains agree (R̂ and ESS of their log likelihood).
#include <filesystem>

#include "inference/mcmc_diagnostics.hpp"
#include "report/gnuplot.hpp"
#include "report/run_reader.hpp"

namespace ppi::report {

/// The update's pictures in one 2 × 2 job. `update` 0: the trial's last update. Throws
/// ppi::UsageError when the trial or update is not in the run.
PlotJob posterior_plot(const RunRecord& run, const std::vector<SweepPoint>& trace, int trial, int update);

/// Whether an update's chains agree: the world model's log likelihood and log joint over every
/// chain's sweeps after the burn-in (each chain cut to the shortest), as `ppi posterior` reports
/// them. Rows are empty (chains = 0) when the update has no world model or no sweeps after the
/// burn-in; their diagnostics are NaN when too few draws (mcmc_diagnostics.hpp).
struct ChainAgreement {
  SummaryRow world_log_likelihood, world_log_joint;
};
ChainAgreement chain_agreement(const RunRecord& run, const std::vector<SweepPoint>& trace, int update);

/// The last update of `trial` in `trace` (0 when none).
int last_update(const std::vector<SweepPoint>& trace);

}  // namespace ppi::report
