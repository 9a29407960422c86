#include "report/sample_evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>

#include "inference/distributions.hpp"
#include "inference/planning/planner.hpp"
#include "report/run_reader.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"
#include "stdlib/cassandra.hpp"

namespace ppi::report {
namespace {

namespace fs = std::filesystem;

/// The exact value of the controller in `path` in `pomdp`; empty when the file does not exist.
std::optional<double> controller_value(const fs::path& path, const Pomdp& pomdp) {
  const std::optional<std::string> text = read_file(path);
  if (!text) return std::nullopt;
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError(fmt::format("{}: malformed JSON at byte {}", path.string(), e.byte));
  }
  const LoadedPolicy policy = load_policy(doc, path.string());
  if (!policy.exact_value) throw UsageError(fmt::format("{}: holds {}, not a finite-state controller", path.string(), policy.kind));
  policy.check_fits(pomdp);
  return policy.exact_value(pomdp);
}

std::vector<double> mean_ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean = 0.5 * static_cast<double>(i + j);  // ties share the mean of their positions
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = mean;
    i = j + 1;
  }
  return rank;
}

}  // namespace

double spearman_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("spearman_correlation: the two sides differ in size");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (x.size() < 3) return nan;
  const std::vector<double> rx = mean_ranks(x), ry = mean_ranks(y);
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(rx.begin(), rx.end(), 0.0) / n, my = std::accumulate(ry.begin(), ry.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mx) * (ry[i] - my);
    sxx += (rx[i] - mx) * (rx[i] - mx);
    syy += (ry[i] - my) * (ry[i] - my);
  }
  if (sxx == 0 || syy == 0) return nan;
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
      const Pomdp model = read_cassandra_file(model_path.string());
      s.plan_in_model = controller_value(dir / fmt::format("model-{}.fsc.json", stem), model);
      s.plan_in_problem = controller_value(dir / fmt::format("model-{}.fsc.json", stem), problem);
    }
    s.policy_in_problem = controller_value(dir / fmt::format("policy-{}.fsc.json", stem), problem);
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
