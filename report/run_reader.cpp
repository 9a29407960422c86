#include "report/run_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/run_directory.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"

namespace ppi::report {
namespace {

namespace fs = std::filesystem;

/// A summary.json number a run directory may lack (written before ppi recorded it) or hold as
/// null (NaN): NaN then.
double optional_number(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j.at(key).is_null()) return std::numeric_limits<double>::quiet_NaN();
  return j.at(key).get<double>();
}

}  // namespace

std::string RunRecord::problem() const {
  if (!problem_name.empty()) return problem_name;
  if (environment.size() > 2 && environment.ends_with("()")) return environment.substr(0, environment.size() - 2);
  return environment;
}

long long RunRecord::planned_updates() const { return update_every > 0 ? iterations / update_every : 0; }

std::vector<std::string> RunRecord::missing() const {
  std::vector<std::string> out;
  const int done = static_cast<int>(complete.size());
  if (status == "complete" && done == trials_planned) return out;
  out.push_back(fmt::format("{} of {} trials complete (status {})", done, trials_planned, status));
  std::map<int, int> updates;
  for (const CurvePoint& p : curves) updates[p.trial] = std::max(updates[p.trial], p.update);
  for (const auto& [trial, u] : updates) {
    const bool whole = std::any_of(complete.begin(), complete.end(), [&](const TrialOutcome& t) { return t.trial == trial; });
    if (!whole) out.push_back(fmt::format("trial {} stopped after {} of at most {} updates", trial, u, planned_updates()));
  }
  const int started = static_cast<int>(updates.size()) + static_cast<int>(std::count_if(
                          complete.begin(), complete.end(), [&](const TrialOutcome& t) { return !updates.count(t.trial); }));
  if (started < trials_planned)
    out.push_back(fmt::format("{} trial{} did not start", trials_planned - started, trials_planned - started == 1 ? "" : "s"));
  return out;
}

std::vector<fs::path> run_directories(const fs::path& dir) {
  if (fs::exists(dir / "run.json") || !fs::exists(dir / "sweep.json")) return {dir};
  const auto text = read_file(dir / "sweep.json");
  const nlohmann::json j = text ? nlohmann::json::parse(*text, nullptr, false) : nlohmann::json();
  if (!j.is_object() || j.value("format", "") != "ppi-sweep" || !j.contains("cells") || !j["cells"].is_array())
    throw UsageError(fmt::format("{}: not a ppi sweep (no \"format\": \"ppi-sweep\" with its cells)", (dir / "sweep.json").string()));
  std::vector<fs::path> out;
  for (const nlohmann::json& c : j["cells"]) {
    if (!c.is_object() || !c.contains("dir") || !c["dir"].is_string())
      throw UsageError(fmt::format("{}: a cell without its \"dir\"", (dir / "sweep.json").string()));
    const fs::path d = dir / c["dir"].get<std::string>();
    if (fs::exists(d / "run.json")) out.push_back(d);
  }
  if (out.empty()) throw UsageError(fmt::format("'{}' is a sweep none of whose cells has started", dir.string()));
  return out;
}

RunRecord read_run(const fs::path& dir) {
  RunRecord r;
  r.dir = dir;
  const fs::path run_json = dir / "run.json";
  const auto text = read_file(run_json);
  if (!text)
    throw UsageError(fmt::format("'{}' is not a run directory: it has no run.json (give directories written by ppi infer)", dir.string()));
  try {
    r.run = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(fmt::format("{}: not valid JSON: {}", run_json.string(), e.what()));
  }
  if (!r.run.is_object() || r.run.value("format", "") != "ppi-run")
    throw UsageError(fmt::format("{}: not a ppi run (no \"format\": \"ppi-run\")", run_json.string()));
  try {
    r.approach = r.run.at("approach").get<std::string>();
    r.variant = r.run.value("variant", std::string());
    r.environment = r.run.at("environment").get<std::string>();
    r.problem_name = r.run.value("problem", std::string());
    r.status = r.run.at("status").get<std::string>();
    r.seed = r.run.at("seed").get<std::uint64_t>();
    const nlohmann::json& p = r.run.at("protocol");
    r.trials_planned = p.at("trials").get<int>();
    r.iterations = p.at("iterations").get<long long>();
    r.update_every = p.at("update_every").get<long long>();
    r.expert_until = p.at("expert_until").get<double>();
    r.has_expert = p.at("expert").get<bool>();
    const nlohmann::json settings = r.run.at("program").value("settings", nlohmann::json::object());
    if (settings.contains("burnin")) r.burnin = std::stoi(settings.at("burnin").get<std::string>());
  } catch (const std::exception& e) {
    throw UsageError(fmt::format("{}: a field is missing or has the wrong type ({}); was it written by an older ppi?",
                                 run_json.string(), e.what()));
  }
  if (const auto curves = read_file(dir / "curves.csv")) {
    const std::string name = (dir / "curves.csv").string();
    for (const UpdateRecord& u : RunDirectory::read_curves_csv(*curves, name)) {
      CurvePoint c;
      c.trial = u.trial;
      c.update = u.update;
      c.n = u.n;
      c.expert_steps = u.expert_steps;
      c.test_return = u.test_return.mean;
      c.test_return_ci95 = std::isnan(u.test_return.ci95) ? 0.0 : u.test_return.ci95;
      c.test_per_step = u.test_per_step.mean;
      c.training_reward = u.cumulative_reward;
      c.samples = u.samples;
      c.ess = u.ess;
      c.world_states = u.world_states;
      c.policy_nodes = u.policy_nodes;
      r.curves.push_back(c);
    }
    std::sort(r.curves.begin(), r.curves.end(),
              [](const CurvePoint& a, const CurvePoint& b) { return std::pair(a.trial, a.update) < std::pair(b.trial, b.update); });
  }
  if (const auto summary = read_file(dir / "summary.json")) {
    const fs::path name = dir / "summary.json";
    try {
      const nlohmann::json s = nlohmann::json::parse(*summary);
      // A summary without training_reward holds the training sum as its cumulative_reward; the
      // area under the test curve then comes from the trial's rows of curves.csv (NaN when some
      // are missing; a reference's is its final reward times the rows).
      for (const nlohmann::json& t : s.at("per_trial")) {
        TrialOutcome o;
        o.trial = t.at("trial").get<int>();
        const bool with_training = t.contains("training_reward");
        long long rows = 0;
        double area = 0;
        for (const CurvePoint& c : r.curves)
          if (c.trial == o.trial) area += c.test_return, ++rows;
        const bool known = rows == t.value("updates", -1LL);
        // A policy's numbers from its object of the trial (the trial's own for the agent).
        const auto outcome = [&](const nlohmann::json& j, bool agent) {
          PolicyOutcome p;
          p.final_reward = j.at("final_reward").get<double>();
          p.cumulative_per_step = optional_number(j, "cumulative_per_step");
          p.final_per_step = optional_number(j, "final_per_step");
          if (with_training) {
            p.cumulative = j.at("cumulative_reward").get<double>();
            p.training = j.at("training_reward").get<double>();
          } else {
            p.training = j.at("cumulative_reward").get<double>();
            p.cumulative = !known ? std::numeric_limits<double>::quiet_NaN() : agent ? area : static_cast<double>(rows) * p.final_reward;
          }
          return p;
        };
        static_cast<PolicyOutcome&>(o) = outcome(t, true);
        for (const std::string& key : reference_keys())
          if (t.contains(key)) o.references[key] = outcome(t.at(key), false);
        r.complete.push_back(o);
      }
    } catch (const std::exception& e) {
      throw UsageError(fmt::format("{}: cannot read the per-trial results ({})", name.string(), e.what()));
    }
  }
  return r;
}

const std::vector<std::string>& reference_keys() {
  static const std::vector<std::string> keys = {"random", "true_model", "expert"};
  return keys;
}

std::vector<SweepPoint> read_trace(const RunRecord& run, int trial) {
  const fs::path path = run.dir / "trace" / fmt::format("trial-{}.csv", trial);
  const auto text = read_file(path);
  if (!text) throw UsageError(fmt::format("{} has no trace of trial {} ({} is missing)", run.dir.string(), trial, path.string()));
  std::vector<SweepPoint> out;
  int line = 1;
  for (const auto& row : read_csv_rows(*text, path.string())) {
    const std::string where = fmt::format("{}:{}", path.string(), ++line);
    SweepPoint p;
    p.update = static_cast<int>(csv_number(row, "update", where, 0));
    p.chain = static_cast<int>(csv_number(row, "chain", where, 0));
    p.phase = row.count("phase") ? row.at("phase") : "";
    p.sweep = static_cast<long long>(csv_number(row, "sweep", where, 0));
    p.world_states = static_cast<int>(csv_number(row, "world_states", where, -1));
    p.policy_nodes = static_cast<int>(csv_number(row, "policy_nodes", where, -1));
    p.world_log_joint = csv_number(row, "world_log_joint", where);
    p.world_log_likelihood = csv_number(row, "world_log_likelihood", where);
    p.policy_log_joint = csv_number(row, "policy_log_joint", where);
    p.world_alpha = csv_number(row, "world_alpha", where);
    p.world_gamma = csv_number(row, "world_gamma", where);
    p.policy_alpha = csv_number(row, "policy_alpha", where);
    p.policy_gamma = csv_number(row, "policy_gamma", where);
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace ppi::report
