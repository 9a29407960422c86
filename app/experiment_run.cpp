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
#include "lang/overrides.hpp"
#include "report/report.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"

namespace ppi::cli {

CompiledRun with_overrides(lang::CheckedSpec checked, FactorGraph graph, InferenceProgram program, const Registry& registry,
                           const std::vector<std::string>& sets) {
  if (sets.empty()) return {std::move(checked), std::move(graph), std::move(program)};
  lang::apply_overrides(checked, registry, sets);
  FactorGraph lowered = lang::lower(checked, registry);
  ProgramBuild rebuilt = build_inference_program(lowered, registry);
  if (!rebuilt.ok()) throw UsageError("the overridden settings do not give an inference program");
  return {std::move(checked), std::move(lowered), std::move(*rebuilt.program)};
}

namespace {

/// A rank other than 0 of an mpirun job: its share of the trials, every event sent to rank 0.
RunOutcome run_as_worker(const RunRequest& rq, const GlobalOptions& g) {
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - rq.started).count(); };
  const RunGoAhead go = broadcast_go_ahead({});
  if (!go.go) return {"not started", kExitOk, elapsed()};
  ExperimentOptions options;
  options.seed = g.seed;
  options.threads = g.threads;
  options.keep_samples = rq.save_samples;
  options.resume = &go.checkpoints;
  options.runs_trial = rank_runs_trial;
  const ExperimentObserver observer = forwarding_observer([] { return stop_signal() != 0; },
                                                          [&] { return stop_signal() != 0 || (rq.time_limit > 0 && elapsed() >= rq.time_limit); });
  bool interrupted = false;
  std::string failure;
  try {
    interrupted = run_experiment(rq.run->graph, rq.run->program, *rq.registry, options, observer).interrupted;
  } catch (const std::exception& e) {
    failure = e.what();
  }
  send_done(interrupted, failure);
  if (!failure.empty()) return {"failed", kExitRuntime, elapsed()};
  const int sig = stop_signal();
  return {interrupted ? (sig != 0 ? "interrupted" : "time_limit") : "complete", interrupted && sig != 0 ? 128 + sig : kExitOk, elapsed()};
}

/// Rank 0 tells the other ranks (if any) not to start this run.
void call_off() {
  if (Ranks::distributed()) broadcast_go_ahead({});
}

}  // namespace

RunOutcome run_in_directory(const RunRequest& rq, const GlobalOptions& g) {
  if (Ranks::rank() != 0) return run_as_worker(rq, g);
  if (rq.skip) {
    call_off();
    return {"not started", kExitOk, 0};
  }
  const CompiledRun& c = *rq.run;
  const Registry& registry = *rq.registry;
  const FactorGraph& graph = c.graph;
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - rq.started).count(); };
  const std::string who = rq.cell.empty() ? "ppi infer" : fmt::format("ppi sweep: {}", rq.cell);

  RunInfo info;
  info.spec_path = rq.spec_path;
  info.spec_text = lang::format_spec(lang::to_ast(c.checked));
  info.approach = c.program.approach;
  info.paper = c.program.paper;
  info.variant = rq.variant;
  info.environment = format_call(graph.environment.value);
  info.seed = g.seed;
  info.threads = g.threads;
  info.ranks = Ranks::size();
  info.command_line = g.command_line;
  info.overrides = rq.overrides;
  info.program = c.program.to_json();
  info.graph = graph.to_json();
  const Protocol protocol = Protocol::from(graph.experiment);
  set_protocol(info, protocol, graph.has_variable(kVarExpertObservations));
  info.time_limit = rq.time_limit;
  {
    const World w = make_world(graph, registry, protocol.domain_episode_end);
    info.episode_end = w.episode_end.describe(w.pomdp);
  }
  const bool resume = rq.mode == RunRequest::Mode::resume;
  if (const int sig = stop_signal(); sig != 0) {  // before anything was written: nothing to keep
    call_off();
    std::cerr << fmt::format("{}: interrupted before the run started; nothing was written\n", who);
    return {"interrupted", 128 + sig, elapsed()};
  }
  if (resume) {  // a run that completed (perhaps killed while writing its report): only the report
    const auto old = read_file(rq.dir / "run.json");
    const nlohmann::json j = old ? nlohmann::json::parse(*old, nullptr, false) : nlohmann::json();
    if (j.is_object() && j.value("status", "") == "complete") {
      call_off();
      if (rq.write_report) {
        const report::ReportOutput rep = report::write_report({rq.dir}, rq.dir, {});
        if (!g.quiet) std::cerr << fmt::format("{}: {} holds a complete run; its report is rewritten\n", who, rq.dir.string());
        if (!g.quiet && !g.json && rq.print_table) std::cout << rep.table.markdown();
      }
      return {"complete", kExitOk, elapsed()};
    }
  }
  std::optional<RunDirectory> opened;
  try {
    if (resume)
      opened.emplace(rq.dir, info, RunDirectory::Resume{});
    else
      opened.emplace(rq.dir, info, rq.mode == RunRequest::Mode::force);
  } catch (...) {
    call_off();
    throw;
  }
  RunDirectory& run = *opened;
  if (Ranks::distributed()) broadcast_go_ahead({true, resume ? run.checkpoints() : std::map<int, TrialCheckpoint>{}});

  const bool progress = !g.quiet && !g.json;
  if (progress)
    std::cerr << fmt::format("{}: {} on {}, {} trial{} × {} interactions; writing {}\n", who, info.approach, info.environment,
                             protocol.trials, protocol.trials == 1 ? "" : "s", protocol.iterations, rq.dir.string());
  std::optional<Progress> shown;
  if (progress) shown.emplace(std::cerr, ::isatty(STDERR_FILENO) == 1, protocol.trials, protocol.iterations);
  std::atomic<bool> told = false;  // the stop has been announced (polled from the trials' threads)
  const auto announce = [&](const std::string& what) {
    if (!progress || told.exchange(true)) return;
    shown->note(what);
  };
  const auto time_up = [&] { return rq.time_limit > 0 && elapsed() >= rq.time_limit; };
  ExperimentObserver observer;
  observer.interrupted = [&] {
    if (stop_signal() == 0) return false;
    announce(fmt::format("{}: stopping: the update in flight is abandoned, every finished one is kept (again: end at once)", who));
    return true;
  };
  observer.stop_after_update = [&] {
    if (stop_signal() != 0) return true;
    if (!time_up()) return false;
    announce(fmt::format("{}: the time limit ({} s) has passed: stopping at this update", who, rq.time_limit));
    return true;
  };
  std::mutex out_lock;  // --json lines come from this rank's trials and the receiver of the others'
  const auto on_row = [&](const UpdateRecord& row) {
    if (shown) shown->update(row);
    if (g.json) {
      std::lock_guard<std::mutex> held(out_lock);
      nlohmann::json j{{"trial", row.trial},
                       {"update", row.update},
                       {"n", row.n},
                       {"expert_steps", row.expert_steps},
                       {"test_return", row.test_return.mean},
                       {"test_return_ci95", row.test_return.ci95},
                       {"cumulative_reward", row.cumulative_reward}};
      if (!rq.cell.empty()) j["cell"] = rq.cell;
      std::cout << j.dump() << std::endl;
    }
  };
  observer.on_update = [&](const UpdateRecord& row, const UpdateTrace& trace) {
    run.update(row, trace);
    on_row(row);
  };
  observer.on_trial = [&](const TrialRecord& t) {
    run.trial(t);
    if (shown) shown->trial_done(t.trial);
  };
  observer.on_samples = [&](int trial, int update, const InferenceResult& res) { run.samples(trial, update, res); };
  observer.on_checkpoint = [&](const TrialCheckpoint& cp) { run.checkpoint(cp); };

  ExperimentOptions options;
  options.seed = g.seed;
  options.threads = g.threads;
  options.keep_samples = rq.save_samples;
  if (Ranks::distributed()) options.runs_trial = rank_runs_trial;
  if (resume) {
    options.resume = &run.checkpoints();
    if (progress) {
      int done = 0;
      for (const auto& [t, cp] : run.checkpoints()) {
        done += cp.complete ? 1 : 0;
        shown->restore(t, cp.n, cp.complete);
      }
      shown->note(fmt::format("{}: resuming {}: {} of {} trials complete, {} with updates done", who, rq.dir.string(), done,
                              protocol.trials, run.checkpoints().size() - static_cast<std::size_t>(done)));
    }
  }
  // The other ranks' trials arrive on a thread of their own while this rank runs its share.
  RemoteOutcome remote;
  std::thread receiver;
  if (Ranks::distributed())
    receiver = std::thread([&] {
      remote = receive_remote_events({&run, on_row, [&](int trial) {
                                        if (shown) shown->trial_done(trial);
                                      }});
    });
  ExperimentResult result;
  std::string failure;
  try {
    result = run_experiment(graph, c.program, registry, options, observer);
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (receiver.joinable()) receiver.join();
  for (const std::string& f : remote.failures) failure += (failure.empty() ? "" : "; ") + f;
  result.interrupted = result.interrupted || remote.interrupted;
  if (!failure.empty()) {
    if (shown) shown->finish();
    run.finish("failed", elapsed(), failure);
    std::cerr << fmt::format("ppi: error: {}\n", failure);
    return {"failed", kExitRuntime, elapsed()};
  }
  if (shown) shown->finish();
  const double secs = elapsed();
  const int sig = stop_signal();
  const std::string status = !result.interrupted ? "complete" : sig != 0 ? "interrupted" : "time_limit";
  run.finish(status, secs);
  const int exit_code = status == "interrupted" ? 128 + sig : kExitOk;
  if (!g.quiet && status != "complete")
    std::cerr << fmt::format("{}: {} after {:.1f} s: {} of {} trials complete; {} keeps every finished update\n", who,
                             status == "interrupted" ? (sig == SIGTERM ? "stopped by SIGTERM" : "interrupted")
                                                     : "stopped at the time limit",
                             secs, run.trials_done(), protocol.trials, rq.dir.string());
  if (!rq.write_report) return {status, exit_code, secs};
  // The report of this run (the same code as ppi report): a missing gnuplot costs the plots only.
  const report::ReportOutput rep = report::write_report({rq.dir}, rq.dir, {});
  if (!g.quiet)
    for (const auto& w : rep.warnings) std::cerr << "ppi: warning: " << w << "\n";
  if (!g.quiet && !g.json && rq.print_table) {
    std::cout << rep.table.markdown();
    std::cout << fmt::format("\nWrote {} ({:.1f} s): table.md, curves.png, report.html, ...\n", rq.dir.string(), secs);
  }
  return {status, exit_code, secs};
}

}  // namespace ppi::cli
