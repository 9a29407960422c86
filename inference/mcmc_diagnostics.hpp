#pragma once
// Convergence diagnostics over several chains of one scalar quantity, as Stan computes them
// (Gelman et al., BDA3 §11.4; Vehtari, Gelman, Simpson, Carpenter & Bürkner 2021):
//   * split_rhat: every chain cut into two halves (the middle draw of an odd chain dropped), then
//     R̂ = sqrt(((n−1)/n · W + B/n) / W) over the 2m half-chains;
//   * rank_normalized_rhat: max of the bulk R̂ (split R̂ of the rank-normalised draws) and the tail
//     R̂ (the same of the folded draws |x − median|) — the R̂ Stan ≥ 2.26 reports;
//   * ess: Geyer's initial-monotone-sequence estimator over chains (the stan::analyze algorithm:
//     within-chain autocovariances combined with the between-chain variance, truncated at the
//     first negative pair sum, made monotone); split_ess applies it to the split chains and
//     bulk_ess to the rank-normalised split chains; tail_ess is min of the ESS of the 5% and 95%
//     quantile indicators.
// Chains shorter than 4 draws, chains of unequal length (the shortest length is used: longer
// chains are cut), or a quantity that is constant everywhere give NaN (Stan does the same for
// constants). Inputs containing a non-finite value give NaN.
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace ppi {

/// Draws of one scalar: [chain][draw].
using ChainDraws = std::vector<std::vector<double>>;

/// Plain R̂ of the chains as given (no splitting).
double rhat(const ChainDraws& chains);
/// Split-R̂ (BDA3).
double split_rhat(const ChainDraws& chains);
/// Rank-normalised split-R̂, max(bulk, tail) (Vehtari et al. 2021).
double rank_normalized_rhat(const ChainDraws& chains);
/// Geyer initial-monotone-sequence ESS over the chains as given.
double ess(const ChainDraws& chains);
/// ess() of the split chains.
double split_ess(const ChainDraws& chains);
/// Bulk ESS: ess() of the rank-normalised split chains.
double bulk_ess(const ChainDraws& chains);
/// Tail ESS: min ESS of the indicators x ≤ q05 and x ≤ q95 over the split chains.
double tail_ess(const ChainDraws& chains);

/// The chains cut into halves (each chain of n draws gives draws [0, n/2) and [n − n/2, n)).
ChainDraws split_chains(const ChainDraws& chains);
/// The 1-based ranks of x, ties sharing the average of their ranks.
std::vector<double> average_ranks(const std::vector<double>& x);
/// Φ⁻¹((r − 3/8) / (S + 1/4)) of the pooled average ranks r (ties get their average rank).
ChainDraws rank_normalize(const ChainDraws& chains);
/// Type-7 (linear interpolation) quantile of the pooled draws, p in [0, 1].
double pooled_quantile(const ChainDraws& chains, double p);

/// One row of a stansummary-like table.
struct SummaryRow {
  std::string name;
  double mean = 0, sd = 0, q5 = 0, q50 = 0, q95 = 0;
  double mcse_mean = 0;  ///< sd / sqrt(ess_bulk)
  double ess_bulk = 0;
  double ess_tail = 0;
  double ess = 0;        ///< split_ess (plain Geyer over split chains)
  double rhat = 0;       ///< rank-normalised split-R̂
  double rhat_split = 0; ///< plain split-R̂
  int chains = 0;
  int draws_per_chain = 0;
};

SummaryRow summarize(const std::string& name, const ChainDraws& chains);
/// R̂ (rank-normalised split) at or above which ppi says that chains disagree on the log
/// likelihood (docs/results/posterior.md).
constexpr double kAgreeingRhat = 1.05;
/// The row's R̂ is known and at least kAgreeingRhat.
inline bool chains_disagree(const SummaryRow& row) { return std::isfinite(row.rhat) && row.rhat >= kAgreeingRhat; }
/// JSON object of a row (NaN written as null).
nlohmann::json to_json(const SummaryRow& row);
/// A fixed-width text table, one line per row, with a header, like CmdStan's stansummary.
std::string format_summary_table(const std::vector<SummaryRow>& rows);

}  // namespace ppi
