#include "app/experiment_run.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include "app/progress.hpp"
#include "app/stop_signals.hpp"
#include "engine/distributed_run.hpp"
#include "engine/experiment.hpp"
#include "engine/ranks.hpp"
#include "engine/run_directory.hpp"
#include "lang/ast_printer.hpp"
#include "lang/lower.hpp"
#include "lang/source.hpp"
#include "report/report.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"
#include "runtime/timing.hpp"

namespace ppi::cli {

ResumableRun read_resumable_run(const std::filesystem::path& dir) {
  const auto text = read_file(dir / "run.json");
  if (!text) throw UsageError(fmt::format("cannot resume '{}': it holds no run (no run.json)", dir.string()));
  ResumableRun r;
  r.dir = dir;
  try {
    const nlohmann::json j = nlohmann::json::parse(*text);
    if (j.value("format", "") != "ppi-run") throw std::runtime_error("no \"format\": \"ppi-run\"");
    r.spec_path = j.at("spec_path").get<std::string>();
    r.spec_text = j.at("spec").get<std::string>();
    r.seed = j.at("seed").get<std::uint64_t>();
    r.overrides = j.value("overrides", std::vector<std::string>{});
  } catch (const std::exception& e) {
    throw UsageError(fmt::format("cannot resume '{}': its run.json is not a ppi run ({})", dir.string(), e.what()));
  }
  return r;
}

lang::Compilation compile_recorded_spec(const ResumableRun& run, const SpecFlags& flags, const Registry& registry,
                                        bool quiet_diagnostics, const std::vector<std::string>& overrides) {
  lang::CompileOptions options;
  options.overrides = overrides;
  std::vector<std::filesystem::path> dirs(flags.problems.begin(), flags.problems.end());
  options.check.search_path = lang::problem_search_path(dirs);
  lang::Compilation c = lang::compile_text(run.spec_path, run.spec_text, registry, options);
  if (!quiet_diagnostics && !c.diagnostics.empty())
    std::cerr << fmt::format("in the spec recorded in {}:\n", (run.dir / "run.json").string()) << lang::render(c.sources, c.diagnostics)
              << std::flush;
  return c;
}

namespace {

using timing::seconds_since;

std::string who_of(const RunRequest& rq) { return rq.cell.empty() ? "ppi infer" : fmt::format("ppi sweep: {}", rq.cell); }

/// run.json's metadata of the request, bound as `plan`.
RunInfo run_info(const RunRequest& rq, const RunPlan& plan, const GlobalOptions& g) {
  RunInfo info = describe_run(plan);
  info.spec_path = rq.spec_path;
  info.spec_text = lang::format_spec(lang::to_ast(rq.run->checked));
  info.variant = rq.variant;
  info.seed = g.seed;
  info.threads = g.threads;
  info.ranks = Ranks::size();
  info.command_line = g.command_line;
  info.overrides = rq.overrides;
  info.time_limit = rq.time_limit;
  return info;
}

/// A resume of a run that completed (perhaps killed while writing its report): its report is
/// rewritten and nothing runs.
bool complete_already(const RunRequest& rq, const GlobalOptions& g) {
  if (rq.mode != RunRequest::Mode::resume) return false;
  const auto old = read_file(rq.dir / "run.json");
  const nlohmann::json j = old ? nlohmann::json::parse(*old, nullptr, false) : nlohmann::json();
  if (!j.is_object() || j.value("status", "") != "complete") return false;
  if (rq.write_report) {
    const report::ReportOutput rep = report::write_report({rq.dir}, rq.dir, {});
    if (!g.quiet) std::cerr << fmt::format("{}: {} holds a complete run; its report is rewritten\n", who_of(rq), rq.dir.string());
    if (!g.quiet && !g.json && rq.print_table) std::cout << rep.table.markdown();
  }
  return true;
}

/// Rank 0's side of one run from opening its directory to its end: the directory, the progress
/// display, the observer of this rank's trials and the sink of the other ranks'.
class OpenRun {
 public:
  /// `live`: a terminal's redrawn line is allowed (one run at a time on the screen).
  OpenRun(const RunRequest& rq, const RunPlan& plan, const GlobalOptions& g, bool live)
      : rq_(rq), g_(g), protocol_(plan.protocol), who_(who_of(rq)) {
    const RunInfo info = run_info(rq, plan, g);
    if (rq.mode == RunRequest::Mode::resume)
      run_.emplace(rq.dir, info, RunDirectory::Resume{});
    else
      run_.emplace(rq.dir, info, rq.mode == RunRequest::Mode::force);
    if (!g.quiet && !run_->graph_difference().empty())
      std::cerr << fmt::format(
          "{}: warning: {} was started by a build that compiles its spec to another graph ({}); the trials run from "
          "here are not those of a run never stopped: to keep them alike, resume with the build that started it\n",
          who_, rq.dir.string(), run_->graph_difference());
    progress_ = !g.quiet && !g.json;
    if (rq.mode == RunRequest::Mode::resume && !g.json)
      for (const std::string& why : run_->not_rebuilt()) std::cerr << fmt::format("{}: {}: {}\n", who_, rq.dir.string(), why);
    if (!progress_) return;
    std::cerr << fmt::format("{}: {} on {}, {} trial{} × {} interactions; writing {}\n", who_, info.approach, info.environment,
                             protocol_.trials, protocol_.trials == 1 ? "" : "s", protocol_.iterations, rq.dir.string());
    shown_.emplace(std::cerr, live && ::isatty(STDERR_FILENO) == 1, protocol_.trials, protocol_.iterations,
                   live ? std::string() : rq.cell.empty() ? std::string() : rq.cell + ": ");
    if (rq.mode != RunRequest::Mode::resume) return;
    int done = 0;
    for (const auto& [t, cp] : run_->checkpoints()) {
      done += cp.complete ? 1 : 0;
      shown_->restore(t, cp.n, cp.complete);
    }
    const std::size_t rebuilt = run_->rebuilt_trials().size();
    shown_->note(fmt::format("{}: resuming {}: {} of {} trials complete{}, {} with updates done", who_, rq.dir.string(), done,
                             protocol_.trials,
                             rebuilt == 0 ? std::string()
                                          : fmt::format(" ({} rebuilt from summary.json and curves.csv: no checkpoint)", rebuilt),
                             run_->checkpoints().size() - static_cast<std::size_t>(done)));
  }

  const std::map<int, TrialCheckpoint>& checkpoints() const {
    static const std::map<int, TrialCheckpoint> none;
    return rq_.mode == RunRequest::Mode::resume ? run_->checkpoints() : none;
  }

  ExperimentObserver observer() {
    ExperimentObserver o = recorder(*run_);
    o.interrupted = [this] {
      if (stop_signal() == 0) return false;
      announce(fmt::format("{}: stopping: the update in flight is abandoned, every finished one is kept (again: end at once)", who_));
      return true;
    };
    o.stop_after_update = [this] {
      if (stop_signal() != 0) return true;
      if (!(rq_.time_limit > 0 && seconds_since(rq_.started) >= rq_.time_limit)) return false;
      announce(fmt::format("{}: the time limit ({} s) has passed: stopping at this update", who_, rq_.time_limit));
      return true;
    };
    o.on_update = [this, record = o.on_update](const UpdateRecord& row, const UpdateTrace& trace) {
      record(row, trace);
      on_row(row);
    };
    o.on_trial = [this, record = o.on_trial](const TrialRecord& t) {
      record(t);
      on_trial(t.trial);
    };
    return o;
  }

  RemoteSink sink() {
    return {&*run_, [this](const UpdateRecord& row) { on_row(row); }, [this](int trial) { on_trial(trial); }};
  }

  /// Writes the status (and the report); `interrupted` by a signal or the time limit, or `failure`.
  RunOutcome finish(bool interrupted, const std::string& failure) {
    if (shown_) shown_->finish();
    const double secs = seconds_since(rq_.started);
    if (!failure.empty()) {
      run_->finish("failed", secs, failure);
      std::cerr << fmt::format("ppi: error: {}\n", failure);
      return {"failed", kExitRuntime, secs};
    }
    const int sig = stop_signal();
    const std::string status = !interrupted ? "complete" : sig != 0 ? "interrupted" : "time_limit";
    run_->finish(status, secs);
    const int exit_code = status == "interrupted" ? 128 + sig : kExitOk;
    if (!g_.quiet && status != "complete")
      std::cerr << fmt::format("{}: {} after {:.1f} s: {} of {} trials complete; {} keeps every finished update\n", who_,
                               status == "interrupted" ? (sig == SIGTERM ? "stopped by SIGTERM" : "interrupted")
                                                       : "stopped at the time limit",
                               secs, run_->trials_done(), protocol_.trials, rq_.dir.string());
    if (!rq_.write_report) return {status, exit_code, secs};
    // The report of this run (the same code as ppi report): a missing gnuplot costs the plots only.
    const report::ReportOutput rep = report::write_report({rq_.dir}, rq_.dir, {});
    if (!g_.quiet)
      for (const auto& w : rep.warnings) std::cerr << "ppi: warning: " << w << "\n";
    if (!g_.quiet && !g_.json && rq_.print_table) {
      std::cout << rep.table.markdown();
      std::cout << fmt::format("\nWrote {} ({:.1f} s): table.md, curves.png, report.html, ...\n", rq_.dir.string(), secs);
    }
    return {status, exit_code, secs};
  }

 private:
  void announce(const std::string& what) {
    if (!progress_ || told_.exchange(true)) return;
    shown_->note(what);
  }
  void on_row(const UpdateRecord& row) {
    if (shown_) shown_->update(row);
    if (!g_.json) return;
    nlohmann::json j{{"trial", row.trial},
                     {"update", row.update},
                     {"n", row.n},
                     {"expert_steps", row.expert_steps},
                     {"test_return", row.test_return.mean},
                     {"test_return_ci95", row.test_return.ci95},
                     {"training_reward", row.cumulative_reward}};
    if (!rq_.cell.empty()) j["cell"] = rq_.cell;
    std::lock_guard<std::mutex> held(out_lock());  // lines come from trial threads and the receiver
    std::cout << j.dump() << std::endl;
  }
  void on_trial(int trial) {
    if (shown_) shown_->trial_done(trial);
  }
  static std::mutex& out_lock() {
    static std::mutex m;
    return m;
  }

  const RunRequest& rq_;
  const GlobalOptions& g_;
  const Protocol protocol_;
  const std::string who_;
  std::optional<RunDirectory> run_;
  bool progress_ = false;
  std::optional<Progress> shown_;
  std::atomic<bool> told_ = false;  // the stop has been announced (polled from the trials' threads)
};

}  // namespace

std::vector<RunOutcome> run_in_directories(const std::vector<RunRequest>& requests, const GlobalOptions& g) {
  const std::size_t n = requests.size();
  const bool root = Ranks::rank() == 0;
  std::vector<RunOutcome> out(n);
  // Rank 0 decides which runs go, and opens their directories (all of them before any trial runs:
  // another rank's trial of any of them may report first).
  std::vector<std::unique_ptr<OpenRun>> open(n);
  std::vector<RunGoAhead> plan(n);
  std::vector<std::optional<RunPlan>> bound(n);  // each run that goes, bound once
  const auto bind = [&](std::size_t i) {
    if (!bound[i]) bound[i] = bind_run(requests[i].run->graph, requests[i].run->program, *requests[i].registry);
    return &*bound[i];
  };
  if (root) {
    try {
      for (std::size_t i = 0; i < n; ++i) {
        const RunRequest& rq = requests[i];
        out[i] = {"not started", kExitOk, 0};
        if (rq.skip) continue;
        if (const int sig = stop_signal(); sig != 0) {  // before anything was written: nothing to keep
          std::cerr << fmt::format("{}: interrupted before the run started; nothing was written\n", who_of(rq));
          out[i] = {"interrupted", 128 + sig, seconds_since(rq.started)};
          continue;
        }
        if (complete_already(rq, g)) {
          out[i] = {"complete", kExitOk, seconds_since(rq.started)};
          continue;
        }
        open[i] = std::make_unique<OpenRun>(rq, *bind(i), g, n == 1);
        plan[i] = {true, open[i]->checkpoints()};
      }
    } catch (...) {  // a directory that cannot be opened: no rank starts anything
      if (Ranks::distributed()) broadcast_go_ahead(std::vector<RunGoAhead>(n));
      throw;
    }
  }
  if (Ranks::distributed()) plan = broadcast_go_ahead(plan);

  // Whole trials dealt out over the ranks in order: the k-th trial of the runs that go is rank k mod K's.
  std::vector<std::map<int, int>> owner(n);
  for (std::size_t i = 0, k = 0; i < n; ++i)
    if (plan[i].go)
      for (int t = 1; t <= bind(i)->protocol.trials; ++t) owner[i][t] = static_cast<int>(k++ % Ranks::size());

  RemoteOutcome remote;
  std::thread receiver;
  if (root && Ranks::distributed()) {
    std::vector<RemoteSink> sinks(n);
    for (std::size_t i = 0; i < n; ++i)
      if (open[i]) sinks[i] = open[i]->sink();
    receiver = std::thread([&remote, sinks] { remote = receive_remote_events(sinks); });
  }
  std::vector<CellOutcome> mine(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!plan[i].go) continue;
    const RunRequest& rq = requests[i];
    const auto& own = owner[i];
    if (std::none_of(own.begin(), own.end(), [](const auto& p) { return p.second == Ranks::rank(); })) continue;
    ExperimentOptions options;
    options.seed = g.seed;
    options.threads = g.threads;
    options.threads_per_trial = rq.threads_per_trial;
    options.keep_samples = rq.save_samples;
    options.resume = root ? &open[i]->checkpoints() : &plan[i].checkpoints;
    options.runs_trial = [&own](int t) { return own.at(t) == Ranks::rank(); };
    const ExperimentObserver observer =
        root ? open[i]->observer()
             : forwarding_observer(static_cast<int>(i), [] { return stop_signal() != 0; },
                                   [&rq] { return stop_signal() != 0 || (rq.time_limit > 0 && seconds_since(rq.started) >= rq.time_limit); });
    try {
      mine[i].interrupted = run_experiment(*bound[i], options, observer).interrupted;
    } catch (const std::exception& e) {
      mine[i].failure = e.what();
    }
    bound[i].reset();  // a sweep's later cells need not hold this one's world
  }
  if (!root) {
    send_done(mine);
    for (std::size_t i = 0; i < n; ++i)  // what this rank saw (rank 0 reports the run's own status)
      out[i] = {!plan[i].go ? "not started" : !mine[i].failure.empty() ? "failed" : mine[i].interrupted ? "interrupted" : "complete",
                mine[i].failure.empty() ? kExitOk : kExitRuntime, seconds_since(requests[i].started)};
    return out;
  }
  if (receiver.joinable()) receiver.join();
  for (std::size_t i = 0; i < n; ++i) {
    if (!open[i]) continue;
    std::string failure = mine[i].failure;
    if (i < remote.cells.size())
      for (const std::string& f : remote.cells[i].failures) failure += (failure.empty() ? "" : "; ") + f;
    const bool interrupted = mine[i].interrupted || (i < remote.cells.size() && remote.cells[i].interrupted);
    out[i] = open[i]->finish(interrupted, failure);
  }
  return out;
}

RunOutcome run_in_directory(const RunRequest& request, const GlobalOptions& g) { return run_in_directories({request}, g).front(); }

}  // namespace ppi::cli
