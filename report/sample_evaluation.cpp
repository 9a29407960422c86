#include "report/sample_evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "inference/distributions.hpp"
#include "inference/mcmc_diagnostics.hpp"
#include "inference/planning/planner.hpp"
#include "report/run_reader.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"
#include "stdlib/cassandra.hpp"

namespace ppi::report {
namespace {

namespace fs = std::filesystem;

/// The finite-state controller in `path`; empty when the file does not exist.
std::optional<LoadedPolicy> read_controller(const fs::path& path) {
  const std::optional<std::string> text = read_file(path);
  if (!text) return std::nullopt;
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError(fmt::format("{}: malformed JSON at byte {}", path.string(), e.byte));
  }
  LoadedPolicy policy = load_policy(doc, path.string());
  if (!policy.exact_value) throw UsageError(fmt::format("{}: holds {}, not a finite-state controller", path.string(), policy.kind));
  return policy;
}

double exact_value(const LoadedPolicy& controller, const Pomdp& pomdp) {
  controller.check_fits(pomdp);
  return controller.exact_value(pomdp);
}

fs::path sample_file(const fs::path& dir, const char* kind, int sample, const char* extension) {
  return dir / fmt::format("{}-{:03}{}", kind, sample, extension);
}

/// What a weighting of `samples` (those at `members`, with these log-weights and weights)
/// prefers: the heaviest, its plan's rank, and the rank correlation of log-weight and plan value.
struct Preference {
  int heaviest = -1, heaviest_plan_rank = 0, plans = 0;
  double correlation = 0;
};

Preference preference(const std::vector<SampleScore>& samples, const std::vector<int>& members,
                      const std::vector<double>& log_weights, const std::vector<double>& weights) {
  Preference p;
  std::size_t top = 0;
  for (std::size_t k = 1; k < members.size(); ++k)
    if (weights[k] > weights[top]) top = k;
  p.heaviest = members[top];
  std::vector<double> lw, values;
  for (std::size_t k = 0; k < members.size(); ++k)
    if (const auto& v = samples[static_cast<std::size_t>(members[k])].plan_in_problem) {
      lw.push_back(log_weights[k]);
      values.push_back(*v);
    }
  p.plans = static_cast<int>(values.size());
  p.correlation = spearman_correlation(lw, values);
  if (const auto& h = samples[static_cast<std::size_t>(p.heaviest)].plan_in_problem)
    p.heaviest_plan_rank = 1 + static_cast<int>(std::count_if(values.begin(), values.end(), [&](double v) { return v > *h; }));
  return p;
}

}  // namespace

double spearman_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("spearman_correlation: the two sides differ in size");
  if (x.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> rx = average_ranks(x), ry = average_ranks(y);
  const double mean = (static_cast<double>(x.size()) + 1) / 2;  // of the ranks 1..n, ties or not
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  if (sxx == 0 || syy == 0) return std::numeric_limits<double>::quiet_NaN();
  return sxy / std::sqrt(sxx * syy);
}

SampleEvaluation evaluate_samples(const fs::path& dir, const Pomdp& problem) {
  const fs::path weights_path = dir / "weights.csv";
  const std::optional<std::string> weights_text = read_file(weights_path);
  if (!weights_text)
    throw UsageError(fmt::format("'{}' holds no weights.csv: not one update's samples (ppi infer --save-samples writes "
                                 "them under samples/trial-T/update-UU/)",
                                 dir.string()));
  SampleEvaluation out;
  try {  // the CSV readers throw std::runtime_error naming file:line: a usage error here
    int line = 1;
    for (const auto& row : read_csv_rows(*weights_text, weights_path.string())) {
      const std::string where = fmt::format("{}:{}", weights_path.string(), ++line);
      SampleScore s;
      s.sample = static_cast<int>(csv_number(row, "sample", where, 0));
      s.log_weight = csv_number(row, "log_weight", where);
      s.weight = csv_number(row, "weight", where);
      s.world_states = static_cast<int>(csv_number(row, "world_states", where, -1));
      if (s.sample < 1 || !std::isfinite(s.weight) || s.weight < 0)
        throw std::runtime_error(fmt::format("{}: a sample needs a number from 1 and a weight >= 0", where));
      out.samples.push_back(s);
    }
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  for (SampleScore& s : out.samples) {
    const fs::path model_path = sample_file(dir, "model", s.sample, ".POMDP");
    if (fs::exists(model_path)) {
      if (const auto plan = read_controller(sample_file(dir, "model", s.sample, ".fsc.json"))) {
        s.plan_in_model = exact_value(*plan, read_cassandra_file(model_path.string()));
        s.plan_in_problem = exact_value(*plan, problem);
      }
    }
    if (const auto policy = read_controller(sample_file(dir, "policy", s.sample, ".fsc.json")))
      s.policy_in_problem = exact_value(*policy, problem);
  }
  if (out.samples.empty()) throw UsageError(fmt::format("{}: no samples", weights_path.string()));

  std::vector<double> weights, log_weights;
  std::vector<int> all(out.samples.size());
  for (std::size_t i = 0; i < out.samples.size(); ++i) {
    weights.push_back(out.samples[i].weight);
    log_weights.push_back(out.samples[i].log_weight);
    all[i] = static_cast<int>(i);
  }
  out.ess = dist::effective_sample_size(weights);
  const Preference p = preference(out.samples, all, log_weights, weights);
  out.heaviest = p.heaviest;
  out.heaviest_plan_rank = p.heaviest_plan_rank;
  out.plans = p.plans;
  out.weight_value_correlation = p.correlation;
  return out;
}

PolicyValues policy_values_in_models(const fs::path& dir, const SampleEvaluation& e) {
  std::vector<LoadedPolicy> policies;
  for (const SampleScore& s : e.samples)
    if (auto policy = read_controller(sample_file(dir, "policy", s.sample, ".fsc.json"))) policies.push_back(std::move(*policy));
  if (policies.empty())
    throw UsageError(fmt::format("'{}' holds no policy samples (policy-III.fsc.json): weighing world models by the policy "
                                 "samples' values needs an approach that samples controllers (weighted_policy, joint)",
                                 dir.string()));
  PolicyValues out;
  for (std::size_t i = 0; i < e.samples.size(); ++i) {
    const fs::path model_path = sample_file(dir, "model", e.samples[i].sample, ".POMDP");
    if (!fs::exists(model_path)) continue;
    const Pomdp model = read_cassandra_file(model_path.string());
    std::vector<double> row;
    for (const LoadedPolicy& policy : policies) row.push_back(exact_value(policy, model));
    out.models.push_back(static_cast<int>(i));
    out.V.push_back(std::move(row));
  }
  if (out.models.empty()) throw UsageError(fmt::format("'{}' holds no world models (model-III.POMDP)", dir.string()));
  return out;
}

std::vector<ValueReweighting> reweigh_by_policy_values(const SampleEvaluation& e, const PolicyValues& values,
                                                       const std::vector<double>& scales) {
  std::vector<ValueReweighting> out;
  for (double a : scales) {
    if (!std::isfinite(a)) throw std::invalid_argument(fmt::format("a value scale must be a finite number, not {}", a));
    ValueReweighting r;
    r.scale = a;
    for (const std::vector<double>& row : values.V) {
      std::vector<double> terms;
      for (double v : row) terms.push_back(a * v);
      r.log_weights.push_back(dist::log_sum_exp(terms));
    }
    const std::vector<double> w = dist::normalised_weights(r.log_weights);
    r.ess = dist::effective_sample_size(w);
    const Preference p = preference(e.samples, values.models, r.log_weights, w);
    r.heaviest = p.heaviest;
    r.heaviest_plan_rank = p.heaviest_plan_rank;
    r.weight_value_correlation = p.correlation;
    double mass = 0, sum = 0;
    for (std::size_t k = 0; k < w.size(); ++k)
      if (const auto& v = e.samples[static_cast<std::size_t>(values.models[k])].plan_in_problem) {
        mass += w[k];
        sum += w[k] * *v;
      }
    r.weighted_plan_value = mass > 0 ? sum / mass : std::numeric_limits<double>::quiet_NaN();
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace ppi::report
