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
    const std::string stem = fmt::format("{:03}", s.sample);
    const fs::path model_path = dir / fmt::format("model-{}.POMDP", stem);
    if (fs::exists(model_path)) {
      if (const auto plan = read_controller(dir / fmt::format("model-{}.fsc.json", stem))) {
        s.plan_in_model = exact_value(*plan, read_cassandra_file(model_path.string()));
        s.plan_in_problem = exact_value(*plan, problem);
      }
    }
    if (const auto policy = read_controller(dir / fmt::format("policy-{}.fsc.json", stem))) s.policy_in_problem = exact_value(*policy, problem);
  }
  if (out.samples.empty()) throw UsageError(fmt::format("{}: no samples", weights_path.string()));

  std::vector<double> weights;
  for (const SampleScore& s : out.samples) weights.push_back(s.weight);
  out.ess = dist::effective_sample_size(weights);
  out.heaviest = static_cast<int>(std::max_element(out.samples.begin(), out.samples.end(),
                                                   [](const SampleScore& a, const SampleScore& b) { return a.weight < b.weight; }) -
                                  out.samples.begin());
  std::vector<double> log_weights, values;
  for (const SampleScore& s : out.samples)
    if (s.plan_in_problem) {
      log_weights.push_back(s.log_weight);
      values.push_back(*s.plan_in_problem);
    }
  out.plans = static_cast<int>(values.size());
  out.weight_value_correlation = spearman_correlation(log_weights, values);
  const SampleScore& h = out.samples[static_cast<std::size_t>(out.heaviest)];
  if (h.plan_in_problem)
    out.heaviest_plan_rank =
        1 + static_cast<int>(std::count_if(values.begin(), values.end(), [&](double v) { return v > *h.plan_in_problem; }));
  return out;
}

}  // namespace ppi::report
