#pragma once
// `ppi evaluate SAMPLES_DIR PROBLEM`: one update's saved samples (`ppi infer --save-samples`,
// samples/trial-T/update-UU/) judged in a problem, usually the true one. Each world model's plan
// (its controller, model-III.fsc.json) is evaluated exactly in its own model — what the model
// promises — and in the problem — what the world pays; each sampled controller (policy-III.fsc.json)
// in the problem. Beside the weights (weights.csv) this answers "which models does the weighting
// prefer, and are their plans any good?": the heaviest sample's rank among the plans and the rank
// correlation of log-weight and the plan's value in the problem. With its policy samples the
// update's world models can also be weighed again as approach #2 weighs them (Eq. 8) at other
// scales of the value: "would a tempered coupling prefer other models?", without a new run.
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

/// Eq. 8's weighting of the update's world models at one scale a of the value:
/// log w(M_i) = log Σ_j exp{a·V(π_j | M_i)} over the update's policy samples π_j; a = 0 weighs the
/// models equally. The run's own weights are those at its coupling's scale times the update's
/// temperature.
struct ValueReweighting {
  double scale = 0;
  std::vector<double> log_weights;  ///< one a world model, as PolicyValues::models
  double ess = 0;
  int heaviest = -1;           ///< index into SampleEvaluation::samples of the largest weight
  int heaviest_plan_rank = 0;  ///< as SampleEvaluation's (0: the heaviest has no plan)
  /// Σ_i w_i · (the plan of M_i in the problem), the weights renormalised over the models with a
  /// plan: what a weighting of the plans would average (not the return of acting on the mixture).
  /// NaN when no model has a plan.
  double weighted_plan_value = 0;
  double weight_value_correlation = 0;  ///< Spearman's ρ of log-weight and the plan's value in the problem
};

/// V(π_j | M_i), exactly at the start belief, of every policy sample j (policy-III.fsc.json) in
/// every world model i (model-III.POMDP).
struct PolicyValues {
  std::vector<int> models;               ///< index into SampleEvaluation::samples of each world model
  std::vector<std::vector<double>> V;    ///< [model][policy sample]
};

/// Reads and evaluates them. Throws ppi::UsageError when `dir` holds no world model or no policy
/// sample, or a controller does not fit a model.
PolicyValues policy_values_in_models(const std::filesystem::path& dir, const SampleEvaluation& e);

/// The weighting at each scale, judged as evaluate_samples judges the run's weights. Throws
/// std::invalid_argument on a scale that is not a finite number.
std::vector<ValueReweighting> reweigh_by_policy_values(const SampleEvaluation& e, const PolicyValues& values,
                                                       const std::vector<double>& scales);

/// Spearman's rank correlation (ties share their mean rank); NaN when fewer than three pairs or
/// either side is constant. The sizes must agree.
double spearman_correlation(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace ppi::report
