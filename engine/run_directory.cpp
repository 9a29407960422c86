#include "engine/run_directory.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

#include "engine/registry.hpp"
#include "runtime/timing.hpp"
#include "runtime/build_info.hpp"
#include "runtime/csv.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"
#include "stdlib/cassandra.hpp"

namespace ppi {
namespace {

namespace fs = std::filesystem;

std::string now_iso() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S%z", &tm);
  return buf;
}

/// Shortest round-trip text of a double ("" for NaN, which CSV readers take as missing).
std::string num(double v) {
  if (std::isnan(v)) return "";
  return fmt::format("{}", v);
}

/// The notes every built-in kernel may write; others go to the `extra` column.
const std::vector<std::string> kNoteColumns = {"mh_accept", "log_f", "policy_value", "improved_value", "em_iterations",
                                               "em_log_likelihood"};

std::string trace_rows(const UpdateTrace& t) {
  std::string out;
  for (const SweepRecord& r : t.sweeps) {
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", t.trial, t.update, r.chain, r.phase, r.sweep,
                       num(r.temperature), r.world_states, num(r.world_log_joint), num(r.world_log_likelihood), r.policy_nodes,
                       num(r.policy_log_joint), num(r.world_alpha), num(r.world_gamma), num(r.policy_alpha),
                       num(r.policy_gamma));
    std::string extra;
    for (const std::string& c : kNoteColumns) {
      const auto it = r.notes.find(c);
      out += ',';
      if (it != r.notes.end()) out += num(it->second);
    }
    for (const auto& [k, v] : r.notes)
      if (std::find(kNoteColumns.begin(), kNoteColumns.end(), k) == kNoteColumns.end())
        extra += fmt::format("{}{}={}", extra.empty() ? "" : "|", k, num(v));
    out += ',';
    out += extra;
    out += '\n';
  }
  return out;
}

std::string trace_header() {
  std::string h =
      "trial,update,chain,phase,sweep,temperature,world_states,world_log_joint,world_log_likelihood,policy_nodes,policy_log_joint,"
      "world_alpha,world_gamma,policy_alpha,policy_gamma";
  for (const std::string& c : kNoteColumns) {
    h += ',';
    h += c;
  }
  h += ",extra\n";
  return h;
}

void append(const fs::path& path, const std::string& header, const std::string& rows) {
  const bool fresh = !fs::exists(path);
  std::ofstream out(path, std::ios::app | std::ios::binary);
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", path.string()));
  if (fresh) out << header;
  out << rows;
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("error while writing {}", path.string()));
}

}  // namespace

ExperimentObserver recorder(RunDirectory& run) {
  ExperimentObserver o;
  o.on_update = [&run](const UpdateRecord& row, const UpdateTrace& trace) { run.update(row, trace); };
  o.on_trial = [&run](const TrialRecord& t) { run.trial(t); };
  o.on_samples = [&run](int trial, int update, const InferenceResult& res) { run.samples(trial, update, res); };
  o.on_path = [&run](int trial, int update, const std::vector<Polyline>& scenery, const std::vector<Polyline>& poses) {
    run.episode_path(trial, update, scenery, poses);
  };
  o.on_checkpoint = [&run](const TrialCheckpoint& cp) { run.checkpoint(cp); };
  return o;
}

ExperimentResult run_to_directory(const RunPlan& plan, const std::filesystem::path& dir, RunInfo info,
                                  const ExperimentOptions& options, bool force) {
  const auto started = std::chrono::steady_clock::now();
  RunDirectory run(dir, std::move(info), force);
  try {
    ExperimentResult result = run_experiment(plan, options, recorder(run));
    run.finish(result.interrupted ? "interrupted" : "complete", result.seconds);
    return result;
  } catch (const std::exception& e) {
    run.finish("failed", timing::seconds_since(started), e.what());
    throw;
  }
}

RunInfo describe_run(const RunPlan& plan) {
  RunInfo info;
  info.approach = plan.program.approach;
  info.paper = plan.program.paper;
  info.environment = format_call(plan.graph.environment.value);
  info.problem = problem_name(plan.graph.environment);
  info.episode_end = plan.world.simulator->episode_end();
  info.trials = plan.protocol.trials;
  info.iterations = plan.protocol.iterations;
  info.update_every = plan.protocol.update_every;
  info.expert_until = plan.protocol.expert_until;
  info.has_expert = plan.graph.has_variable(kVarExpertObservations);
  info.program = plan.program.to_json();
  info.graph = plan.graph.to_json();
  return info;
}

fs::path default_run_directory(const std::string& spec_path) {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return fs::path("runs") / fmt::format("{}-{}", fs::path(spec_path).stem().string(), buf);
}

RunDirectory::RunDirectory(fs::path dir, RunInfo info, bool force) : dir_(std::move(dir)), info_(std::move(info)) {
  if (fs::exists(dir_ / "run.json") && !force)
    throw UsageError(fmt::format("'{}' already holds a run (run.json); choose another --out or pass --force to overwrite it",
                                 dir_.string()));
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw UsageError(fmt::format("cannot create the run directory '{}': {}", dir_.string(), ec.message()));
  if (force) {
    for (const char* f : {"curves.csv", "summary.json", "table.md", "table.csv", "table.tex", "report.html", "curves.png",
                          "curves.svg"})
      fs::remove(dir_ / f, ec);
    fs::remove_all(dir_ / "trace", ec);
    fs::remove_all(dir_ / "checkpoint", ec);
    fs::remove_all(dir_ / "samples", ec);
  }
  fs::create_directories(dir_ / "trace", ec);
  started_ = now_iso();
  write_run_json("running", "");
}

RunDirectory::RunDirectory(fs::path dir, RunInfo info, Resume) : dir_(std::move(dir)), info_(std::move(info)) {
  const fs::path run_json = dir_ / "run.json";
  const auto text = read_file(run_json);
  if (!text) throw UsageError(fmt::format("cannot resume '{}': it holds no run (no run.json)", dir_.string()));
  nlohmann::json old;
  try {
    old = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(fmt::format("cannot resume '{}': run.json is not valid JSON ({})", dir_.string(), e.what()));
  }
  const auto differs = [&](const char* key, const nlohmann::json& now) { return !old.contains(key) || old[key] != now; };
  if (differs("ppi_version", PPI_VERSION))
    throw UsageError(fmt::format("cannot resume '{}': it was written by ppi {}, this is ppi {}", dir_.string(),
                                 old.value("ppi_version", "?"), PPI_VERSION));
  if (differs("seed", info_.seed))
    throw UsageError(fmt::format("cannot resume '{}': it was run with --seed {}, not {}", dir_.string(),
                                 old.value("seed", nlohmann::json()).dump(), info_.seed));
  if (differs("spec", info_.spec_text))
    throw UsageError(fmt::format("cannot resume '{}': it was run with a different spec (or --set overrides); "
                                 "`ppi explain` of both shows the difference",
                                 dir_.string()));
  if (old.value("status", "") == "complete")
    throw UsageError(fmt::format("'{}' holds a complete run: there is nothing to resume", dir_.string()));
  if (old.contains("graph")) {
    std::vector<std::string> parts;
    // diff's operations turn run.json's graph into this build's: "add", "remove" or "replace".
    for (const nlohmann::json& op : nlohmann::json::diff(old["graph"], info_.graph)) {
      const std::string path = op["path"].get<std::string>(), kind = op["op"].get<std::string>();
      const std::string was = kind == "add" ? "nothing" : old["graph"].at(nlohmann::json::json_pointer(path)).dump();
      const std::string is = kind == "remove" ? "nothing" : op["value"].dump();
      parts.push_back(fmt::format("{}: {} in run.json, {} in this build", path, was, is));
      if (parts.size() == 3) break;
    }
    graph_difference_ = fmt::format("{}", fmt::join(parts, "; "));
  }
  started_ = old.value("started", now_iso());
  resumes_ = old.value("resumes", 0) + 1;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir_ / "checkpoint", ec)) {
    if (entry.path().extension() != ".json") continue;
    const auto c = read_file(entry.path());
    try {
      TrialCheckpoint cp = TrialCheckpoint::from_json(nlohmann::json::parse(c.value_or("")));
      checkpoints_[cp.trial] = std::move(cp);
    } catch (const std::exception& e) {
      throw UsageError(fmt::format("cannot resume '{}': {}: {}", dir_.string(), entry.path().string(), e.what()));
    }
  }
  // Complete trials whose checkpoints are gone (a run directory kept as its small files) are
  // rebuilt from summary.json and curves.csv, read before they are rewritten below.
  {
    std::set<int> with_checkpoint;
    for (const auto& [t, c] : checkpoints_) with_checkpoint.insert(t);
    const auto summary = read_file(dir_ / "summary.json");
    const auto curves = read_file(dir_ / "curves.csv");
    if (summary && curves) {
      const nlohmann::json s = nlohmann::json::parse(*summary, nullptr, false);
      RecoveredTrials found = recover_complete_trials(info_, s, *curves, (dir_ / "curves.csv").string(), old, with_checkpoint);
      for (auto& [t, c] : found.trials) {
        rebuilt_.insert(t);
        checkpoints_.emplace(t, std::move(c));
      }
      rebuilt_seconds_ = std::move(found.seconds);
      not_rebuilt_ = std::move(found.refused);
    }
  }
  // The traces hold exactly what the checkpoints saw: later appends (an update that did not reach
  // its checkpoint) are cut, trials without a checkpoint start their traces afresh (a rebuilt
  // trial's trace, if one is left, is kept as it is).
  for (const auto& entry : fs::directory_iterator(dir_ / "trace", ec)) {
    const std::string name = entry.path().filename().string();
    int trial = 0;
    bool weights = false;
    if (std::sscanf(name.c_str(), "trial-%d", &trial) != 1) continue;
    if (rebuilt_.count(trial)) continue;
    weights = name.find("-weights") != std::string::npos;
    const auto it = checkpoints_.find(trial);
    if (it == checkpoints_.end()) {
      fs::remove(entry.path(), ec);
      continue;
    }
    fs::resize_file(entry.path(), weights ? it->second.weights_bytes : it->second.trace_bytes, ec);
  }
  fs::create_directories(dir_ / "trace", ec);
  for (const auto& [trial, c] : checkpoints_) {
    for (const UpdateRecord& u : c.record.updates) {
      rows_[{u.trial, u.update}] = u;
      seconds_inference_ += u.seconds_inference;
      seconds_planning_ += u.seconds_planning;
      seconds_test_ += u.seconds_test;
    }
    if (c.complete) trials_[trial] = c.record;
  }
  for (const auto& [trial, s] : rebuilt_seconds_) {
    seconds_inference_ += s.inference;
    seconds_planning_ += s.planning;
    seconds_test_ += s.test_episodes;
  }
  std::vector<UpdateRecord> rows;
  for (const auto& [k, r] : rows_) rows.push_back(r);
  write_file_atomic(dir_ / "curves.csv", curves_csv(rows));
  std::vector<TrialRecord> done;
  for (const auto& [k, v] : trials_) done.push_back(v);
  if (done.empty())
    fs::remove(dir_ / "summary.json", ec);
  else
    write_file_atomic(dir_ / "summary.json", summary_json(info_, done).dump(2) + "\n");
  write_run_json("running", "");
}

// Not kept in memory: checkpoints() is what a resume started from, and a trial's histories are large.
void RunDirectory::checkpoint(TrialCheckpoint c) {
  std::lock_guard<std::mutex> g(lock_);
  std::error_code ec;
  const auto size = [&](const fs::path& p) {
    const auto s = fs::file_size(p, ec);
    return ec ? std::uintmax_t{0} : s;
  };
  const fs::path trace = dir_ / "trace" / fmt::format("trial-{}.csv", c.trial);
  const fs::path weights = dir_ / "trace" / fmt::format("trial-{}-weights.csv", c.trial);
  c.trace_bytes = size(trace);
  c.weights_bytes = size(weights);
  sync_file(trace);  // the checkpoint never claims trace bytes a power cut could lose
  sync_file(weights);
  write_file_atomic(dir_ / "checkpoint" / fmt::format("trial-{}.json", c.trial), c.to_json().dump() + "\n", Durability::machine);
}

void RunDirectory::write_run_json(const std::string& status, const std::string& message) {
  nlohmann::json j = {{"format", "ppi-run"},
                      {"version", 1},
                      {"ppi_version", PPI_VERSION},
                      {"versions", build_versions()},
                      {"status", status},
                      {"spec_path", info_.spec_path},
                      {"spec", info_.spec_text},
                      {"approach", info_.approach},
                      {"paper", info_.paper},
                      {"environment", info_.environment},
                      {"problem", info_.problem},
                      {"episode_end", info_.episode_end},
                      {"seed", info_.seed},
                      {"threads", info_.threads},
                      {"ranks", info_.ranks},
                      {"command_line", info_.command_line},
                      {"overrides", info_.overrides},
                      {"protocol", {{"trials", info_.trials},
                                    {"iterations", info_.iterations},
                                    {"update_every", info_.update_every},
                                    {"expert_until", info_.expert_until},
                                    {"expert", info_.has_expert}}},
                      {"time_limit", info_.time_limit},
                      {"started", started_},
                      {"resumes", resumes_},
                      {"updates_done", rows_.size()},
                      {"trials_done", trials_.size()},
                      {"seconds", {{"total", seconds_total_},
                                   {"inference", seconds_inference_},
                                   {"planning", seconds_planning_},
                                   {"test_episodes", seconds_test_}}},
                      {"trial_seconds", trial_seconds_json()},
                      {"program", info_.program},
                      {"graph", info_.graph}};
  if (!info_.variant.empty()) j["variant"] = info_.variant;
  if (!rebuilt_.empty()) {
    j["rebuilt_trials"] = rebuilt_;
    std::vector<int> unknown;
    for (int t : rebuilt_)
      if (!rebuilt_seconds_.count(t)) unknown.push_back(t);
    if (!unknown.empty()) j["trials_without_seconds"] = unknown;
  }
  if (!finished_.empty()) j["finished"] = finished_;
  if (!message.empty()) j["message"] = message;
  write_file_atomic(dir_ / "run.json", j.dump(2) + "\n", Durability::machine);
}

nlohmann::json RunDirectory::trial_seconds_json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [t, record] : trials_) {
    PhaseSeconds s;
    if (rebuilt_.count(t)) {
      const auto it = rebuilt_seconds_.find(t);
      if (it == rebuilt_seconds_.end()) continue;  // rebuilt from a run.json that did not record them
      s = it->second;
    } else {
      for (const UpdateRecord& u : record.updates) {
        s.inference += u.seconds_inference;
        s.planning += u.seconds_planning;
        s.test_episodes += u.seconds_test;
      }
    }
    j[std::to_string(t)] = {{"inference", s.inference}, {"planning", s.planning}, {"test_episodes", s.test_episodes}};
  }
  return j;
}

std::string RunDirectory::curves_csv(const std::vector<UpdateRecord>& rows) {
  std::string out =
      "trial,update,n,expert_steps,expert_episodes,test_return_mean,test_return_ci95,test_discounted_mean,"
      "test_discounted_ci95,test_per_step_mean,test_per_step_ci95,test_episodes,training_reward,samples,ess,mh_acceptance,"
      "world_states,policy_nodes,fallbacks\n";
  for (const UpdateRecord& r : rows)
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.trial, r.update, r.n, r.expert_steps,
                       r.expert_episodes, num(r.test_return.mean), num(r.test_return.ci95), num(r.test_discounted.mean),
                       num(r.test_discounted.ci95), num(r.test_per_step.mean), num(r.test_per_step.ci95), r.test_return.n,
                       num(r.cumulative_reward), r.samples, num(r.ess),
                       r.mh_acceptance < 0 ? std::string() : num(r.mh_acceptance),
                       r.world_states < 0 ? std::string() : num(r.world_states),
                       r.policy_nodes < 0 ? std::string() : num(r.policy_nodes), r.fallbacks);
  return out;
}

std::vector<UpdateRecord> RunDirectory::read_curves_csv(const std::string& text, const std::string& name) {
  std::vector<UpdateRecord> out;
  int line = 1;
  for (const auto& row : read_csv_rows(text, name)) {
    const std::string where = fmt::format("{}:{}", name, ++line);
    UpdateRecord r;
    r.trial = static_cast<int>(csv_number(row, "trial", where, 0));
    r.update = static_cast<int>(csv_number(row, "update", where, 0));
    r.n = static_cast<long long>(csv_number(row, "n", where, 0));
    r.expert_steps = static_cast<long long>(csv_number(row, "expert_steps", where, 0));
    r.expert_episodes = static_cast<int>(csv_number(row, "expert_episodes", where, 0));
    const int episodes = static_cast<int>(csv_number(row, "test_episodes", where, 0));
    r.test_return = {csv_number(row, "test_return_mean", where), csv_number(row, "test_return_ci95", where), episodes};
    r.test_discounted = {csv_number(row, "test_discounted_mean", where), csv_number(row, "test_discounted_ci95", where), episodes};
    r.test_per_step = {csv_number(row, "test_per_step_mean", where), csv_number(row, "test_per_step_ci95", where), episodes};
    // Run directories whose summary.json is version 1 call the column cumulative_reward.
    r.cumulative_reward = csv_number(row, row.count("training_reward") ? "training_reward" : "cumulative_reward", where);
    r.samples = static_cast<int>(csv_number(row, "samples", where, 0));
    r.ess = csv_number(row, "ess", where);
    r.mh_acceptance = csv_number(row, "mh_acceptance", where, -1);
    r.world_states = csv_number(row, "world_states", where, -1);
    r.policy_nodes = csv_number(row, "policy_nodes", where, -1);
    r.fallbacks = static_cast<int>(csv_number(row, "fallbacks", where, 0));
    out.push_back(r);
  }
  return out;
}

std::string RunDirectory::trace_text(const UpdateTrace& trace) { return trace_rows(trace); }

std::string RunDirectory::weights_text(const UpdateTrace& trace) {
  std::string w;
  for (std::size_t i = 0; i < trace.weights.size(); ++i)
    w += fmt::format("{},{},{},{}\n", trace.update, i + 1, num(trace.log_weights[i]), num(trace.weights[i]));
  return w;
}

void RunDirectory::update(const UpdateRecord& row, const UpdateTrace& trace) {
  update(row, trace_text(trace), weights_text(trace));
}

void RunDirectory::update(const UpdateRecord& row, const std::string& trace_rows_text, const std::string& weights_rows_text) {
  std::lock_guard<std::mutex> g(lock_);
  rows_[{row.trial, row.update}] = row;
  seconds_inference_ += row.seconds_inference;
  seconds_planning_ += row.seconds_planning;
  seconds_test_ += row.seconds_test;
  std::vector<UpdateRecord> rows;
  for (const auto& [k, r] : rows_) rows.push_back(r);
  write_file_atomic(dir_ / "curves.csv", curves_csv(rows));
  append(dir_ / "trace" / fmt::format("trial-{}.csv", row.trial), trace_header(), trace_rows_text);
  append(dir_ / "trace" / fmt::format("trial-{}-weights.csv", row.trial), "update,sample,log_weight,weight\n", weights_rows_text);
  write_run_json("running", "");
}

std::string problem_name(const DataSource& environment) {
  if (environment.value.entry == "pomdp" && !environment.name.empty()) return environment.name;
  const std::string call = format_call(environment.value);
  return call.ends_with("()") ? call.substr(0, call.size() - 2) : call;
}

double test_curve_area(const TrialRecord& trial) {
  double area = 0;
  for (const UpdateRecord& u : trial.updates) area += u.test_return.mean;
  return area;
}

double reference_curve_area(const TrialRecord& trial, const ReferenceRecord& reference) {
  return static_cast<double>(trial.updates.size()) * reference.test_return.mean;
}

double per_step_curve_area(const TrialRecord& trial) {
  double area = 0;
  long long before = 0;
  for (const UpdateRecord& u : trial.updates) {
    area += u.test_per_step.mean * static_cast<double>(u.n - before);
    before = u.n;
  }
  return area;
}

double reference_per_step_area(const TrialRecord& trial, const ReferenceRecord& reference) {
  return trial.updates.empty() ? 0.0 : reference.test_per_step.mean * static_cast<double>(trial.updates.back().n);
}

nlohmann::json RunDirectory::summary_json(const RunInfo& info, const std::vector<TrialRecord>& trials) {
  // Per policy (the agent and the references: random, the true model's plan, the expert):
  // cumulative, training and final reward, and the cumulative and final reward per step. A
  // reference appears when every trial has it (a world without a tabular model has no true model's
  // plan; an expert who gives no demonstrations has no return).
  struct Columns {
    std::vector<double> cumulative, training, final_reward, cumulative_per_step, final_per_step;
    nlohmann::json add(double c, double t, double f, double cs, double fs) {
      cumulative.push_back(c);
      training.push_back(t);
      final_reward.push_back(f);
      cumulative_per_step.push_back(cs);
      final_per_step.push_back(fs);
      return {{"cumulative_reward", c}, {"training_reward", t}, {"final_reward", f}, {"cumulative_per_step", cs}, {"final_per_step", fs}};
    }
    nlohmann::json add(const TrialRecord& t, const ReferenceRecord& r) {
      return add(reference_curve_area(t, r), r.cumulative_reward, r.test_return.mean, reference_per_step_area(t, r), r.test_per_step.mean);
    }
    nlohmann::json stats() const {
      return {{"cumulative_reward", to_json(MeanCi::of(cumulative))},
              {"training_reward", to_json(MeanCi::of(training))},
              {"final_reward", to_json(MeanCi::of(final_reward))},
              {"cumulative_per_step", to_json(MeanCi::of(cumulative_per_step))},
              {"final_per_step", to_json(MeanCi::of(final_per_step))}};
    }
  } agent, random, true_model, expert;
  const auto every = [&](auto member) {
    return std::all_of(trials.begin(), trials.end(), [&](const TrialRecord& t) { return (t.*member).has_value(); });
  };
  const bool with_true_model = every(&TrialRecord::true_model), with_expert = !trials.empty() && every(&TrialRecord::expert);
  nlohmann::json per = nlohmann::json::array();
  for (const TrialRecord& t : trials) {
    nlohmann::json row = agent.add(test_curve_area(t), t.cumulative_reward, t.final_reward(), per_step_curve_area(t), t.final_per_step());
    row["trial"] = t.trial;
    row["updates"] = t.updates.size();
    row["agent_steps"] = t.agent_steps;
    row["agent_episodes"] = t.agent_episodes;
    row["expert_steps"] = t.expert_steps;
    row["expert_episodes"] = t.expert_episodes;
    row["random"] = random.add(t, t.random);
    if (with_true_model) row["true_model"] = true_model.add(t, *t.true_model);
    if (with_expert) row["expert"] = expert.add(t, *t.expert);
    per.push_back(std::move(row));
  }
  nlohmann::json j = {{"format", "ppi-summary"},
                      {"version", 2},
                      {"approach", info.approach},
                      {"paper", info.paper},
                      {"environment", info.environment},
                      {"seed", info.seed},
                      {"trials", trials.size()},
                      {"agent", agent.stats()},
                      {"random", random.stats()},
                      {"per_trial", per}};
  if (with_true_model) j["true_model"] = true_model.stats();
  if (with_expert) j["expert"] = expert.stats();
  return j;
}

void RunDirectory::trial(const TrialRecord& t) {
  std::lock_guard<std::mutex> g(lock_);
  trials_[t.trial] = t;
  std::vector<TrialRecord> done;
  for (const auto& [k, v] : trials_) done.push_back(v);
  write_file_atomic(dir_ / "summary.json", summary_json(info_, done).dump(2) + "\n");
  write_run_json("running", "");
}

std::vector<std::pair<std::string, std::string>> RunDirectory::sample_files(int trial, int update, const InferenceResult& result) {
  std::vector<std::pair<std::string, std::string>> files;
  const std::string d = fmt::format("samples/trial-{}/update-{:02}/", trial, update);
  std::string weights = "sample,log_weight,weight,world_states,policy_nodes\n";
  const std::vector<double> w = result.weights();
  for (std::size_t i = 0; i < result.samples.size(); ++i) {
    const RecordedSample& s = result.samples[i];
    const std::string stem = fmt::format("{:03}", i + 1);
    if (s.world) {
      std::ostringstream text;
      write_cassandra(text, s.world->pomdp);
      files.emplace_back(d + fmt::format("model-{}.POMDP", stem), text.str());
      if (i < result.planned.size() && result.planned[i]) {
        const SolvedModel& plan = *result.planned[i];
        if (plan.values) files.emplace_back(d + fmt::format("model-{}.policy.json", stem), plan.values->to_json(s.world->pomdp.action_names).dump() + "\n");
        if (plan.controller) files.emplace_back(d + fmt::format("model-{}.fsc.json", stem), plan.controller->to_json_text() + "\n");
      }
    }
    if (s.policy) files.emplace_back(d + fmt::format("policy-{}.fsc.json", stem), s.policy->fsc.to_json_text() + "\n");
    weights += fmt::format("{},{},{},{},{}\n", i + 1, num(s.log_weight), num(w[i]), s.world ? s.world->num_instantiated : -1,
                           s.policy ? s.policy->num_instantiated : -1);
  }
  files.emplace_back(d + "weights.csv", weights);
  return files;
}

void RunDirectory::samples(int trial, int update, const InferenceResult& result) { write_files(sample_files(trial, update, result)); }

std::vector<std::pair<std::string, std::string>> RunDirectory::path_files(int trial, int update, const std::vector<Polyline>& scenery,
                                                                          const std::vector<Polyline>& poses) {
  const auto rows = [](const char* first, const std::vector<Polyline>& lines) {
    std::string text = fmt::format("{},point,x,y\n", first);
    for (std::size_t l = 0; l < lines.size(); ++l)
      for (std::size_t p = 0; p < lines[l].size(); ++p) text += fmt::format("{},{},{},{}\n", l, p, lines[l][p].x(), lines[l][p].y());
    return text;
  };
  return {{"paths/scenery.csv", rows("line", scenery)}, {fmt::format("paths/trial-{}-update-{}.csv", trial, update), rows("step", poses)}};
}

void RunDirectory::episode_path(int trial, int update, const std::vector<Polyline>& scenery, const std::vector<Polyline>& poses) {
  write_files(path_files(trial, update, scenery, poses));
}

void RunDirectory::write_files(const std::vector<std::pair<std::string, std::string>>& files) {
  for (const auto& [rel, text] : files) {
    if (rel.find("..") != std::string::npos || fs::path(rel).is_absolute())
      throw std::runtime_error(fmt::format("refusing to write '{}' outside the run directory", rel));
    write_file_atomic(dir_ / rel, text);
  }
}

std::size_t RunDirectory::trials_done() {
  std::lock_guard<std::mutex> g(lock_);
  return trials_.size();
}

void RunDirectory::finish(const std::string& status, double seconds, const std::string& message) {
  std::lock_guard<std::mutex> g(lock_);
  finished_ = now_iso();
  seconds_total_ = seconds;
  write_run_json(status, message);
}

}  // namespace ppi
