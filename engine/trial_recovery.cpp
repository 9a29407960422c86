#include "engine/trial_recovery.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "engine/run_directory.hpp"

namespace ppi {
namespace {

using nlohmann::json;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

double number_or_nan(const json& j, const char* key) {
  return !j.contains(key) || j.at(key).is_null() ? kNan : j.at(key).get<double>();
}

/// A reference policy's record from its object in a per_trial entry: the summary keeps its
/// training reward and its final test means; the rest of a ReferenceRecord (the spreads, the
/// discounted return) is in no result file and stays NaN.
ReferenceRecord reference_from_summary(int trial, const json& j) {
  ReferenceRecord r;
  r.trial = trial;
  r.cumulative_reward = j.at("training_reward").get<double>();
  r.test_return = {j.at("final_reward").get<double>(), kNan, 0};
  r.test_discounted = {kNan, kNan, 0};
  r.test_per_step = {number_or_nan(j, "final_per_step"), kNan, 0};
  return r;
}

TrialRecord record_from_summary(const json& entry, int trial, std::vector<UpdateRecord> rows) {
  TrialRecord r;
  r.trial = trial;
  r.updates = std::move(rows);
  r.cumulative_reward = entry.at("training_reward").get<double>();
  r.agent_steps = entry.at("agent_steps").get<long long>();
  r.agent_episodes = entry.at("agent_episodes").get<int>();
  r.expert_steps = entry.at("expert_steps").get<long long>();
  r.expert_episodes = entry.at("expert_episodes").get<int>();
  r.random = reference_from_summary(trial, entry.at("random"));
  if (entry.contains("true_model")) r.true_model = reference_from_summary(trial, entry.at("true_model"));
  if (entry.contains("expert")) r.expert = reference_from_summary(trial, entry.at("expert"));
  return r;
}

}  // namespace

RecoveredTrials recover_complete_trials(const RunInfo& info, const json& summary, const std::string& curves_text,
                                        const std::string& curves_name, const json& run_json, const std::set<int>& skip) {
  RecoveredTrials out;
  if (!summary.is_object() || summary.value("format", "") != "ppi-summary" || !summary.contains("per_trial") ||
      !summary.at("per_trial").is_array())
    return out;
  std::map<int, std::vector<UpdateRecord>> rows;
  try {
    for (UpdateRecord& r : RunDirectory::read_curves_csv(curves_text, curves_name)) rows[r.trial].push_back(std::move(r));
  } catch (const std::exception& e) {
    out.refused.push_back(fmt::format("no complete trial could be rebuilt: {}", e.what()));
    return out;
  }
  for (auto& [t, v] : rows)
    std::sort(v.begin(), v.end(), [](const UpdateRecord& a, const UpdateRecord& b) { return a.update < b.update; });
  const json* seconds = run_json.is_object() && run_json.contains("trial_seconds") ? &run_json.at("trial_seconds") : nullptr;
  for (const json& entry : summary.at("per_trial")) {
    const int trial = entry.is_object() && entry.contains("trial") && entry.at("trial").is_number_integer() ? entry.at("trial").get<int>() : 0;
    if (trial <= 0 || skip.count(trial)) continue;
    try {
      static const std::vector<UpdateRecord> no_rows;
      const auto found = rows.find(trial);
      const std::vector<UpdateRecord>& mine = found == rows.end() ? no_rows : found->second;
      for (std::size_t i = 0; i < mine.size(); ++i)
        if (mine[i].update != static_cast<int>(i + 1))
          throw std::runtime_error(fmt::format("curves.csv has no row for its update {}", i + 1));
      TrialRecord record = record_from_summary(entry, trial, mine);
      // The numbers a resume writes back must be the ones it read: the summary recomputed from the
      // rebuilt record is compared with the entry as text (NaN is written as null).
      const json again = RunDirectory::summary_json(info, {record}).at("per_trial").at(0);
      if (again.dump() != entry.dump())
        throw std::runtime_error("its rows of curves.csv do not give the numbers summary.json holds for it");
      TrialCheckpoint cp;
      cp.trial = trial;
      cp.complete = true;
      cp.n = record.agent_steps;
      cp.update = static_cast<int>(record.updates.size());
      cp.last_update = record.updates.empty() ? 0 : record.updates.back().n;
      cp.record = std::move(record);
      out.trials.emplace(trial, std::move(cp));
      const std::string key = std::to_string(trial);
      if (seconds && seconds->is_object() && seconds->contains(key)) {
        const json& s = seconds->at(key);
        out.seconds[trial] = {s.at("inference").get<double>(), s.at("planning").get<double>(), s.at("test_episodes").get<double>()};
      }
    } catch (const std::exception& e) {
      out.refused.push_back(fmt::format("trial {} runs again: {}", trial, e.what()));
    }
  }
  return out;
}

}  // namespace ppi
