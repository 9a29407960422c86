#pragma once
// `ppi evaluate SAMPLES_DIR PROBLEM`: one update's saved samples (`ppi infer --save-samples`,
// samples/trial-T/update-UU/) judged in a problem, usually the true one. Each world model's plan
// (its controller, model-III.fsc.json) is evaluated exactly in its own model — what the model
// promises — and in the problem — what the world pays; each sampled controller (policy-III.fsc.json)
// in the problem. Beside the weights (weights.csv) this answers "which models does the weighting
// prefer, and are their plans any good?": the heaviest sample's rank among the plans and the rank
// correlation of log-weight and the plan's value in the problem.
#include <filesystem>
#include <optional>
#include <vector>

#include "runtime/pomdp.hpp"

namespace ppi::report {

/// One sample of the update. Values are exact discounted values at the start belief (the
/// controller's start node); empty when the file is absent (no plan controller: a plan chain
/// without bpi; no policy sample: approaches that sample world models only).
struct SampleScore {
  int sample = 0;  ///< 1-based, as the files are numbered
  double log_weight = 0, weight = 0;
  int world_states = -1;  ///< instantiated states of the world model (-1: none)
  std::optional<double> plan_in_model, plan_in_problem, policy_in_problem;
};

/// The update's samples, in file order, and what they add up to.
struct SampleEvaluation {
  std::vector<SampleScore> samples;
  double ess = 0;              ///< of the weights
  int heaviest = -1;           ///< index into samples of the largest weight (-1: none)
  int heaviest_plan_rank = 0;  ///< 1 + the plans worth more in the problem than the heaviest's (0: no plan)
  int plans = 0;               ///< samples with a plan evaluated in the problem
  /// Spearman's ρ of log-weight and the plan's value in the problem (NaN: fewer than three plans,
  /// or either side constant).
  double weight_value_correlation = 0;
};

/// Reads `dir` (weights.csv, model-III.POMDP, model-III.fsc.json, policy-III.fsc.json) and
/// evaluates it in `problem`. Throws ppi::UsageError when `dir` holds no weights.csv, a file is
/// malformed (naming it), or a controller does not fit the problem's actions and observations.
SampleEvaluation evaluate_samples(const std::filesystem::path& dir, const Pomdp& problem);

/// Spearman's rank correlation (ties share their mean rank); NaN when fewer than three pairs or
/// either side is constant. The sizes must agree.
double spearman_correlation(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace ppi::report
