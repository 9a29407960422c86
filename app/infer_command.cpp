// `ppi infer SPEC`: the main job. Compiles the spec, runs the paper's experiment protocol with the
// spec's inference program (engine/experiment.hpp), and writes the run directory
// (engine/run_directory.hpp) as updates finish.
#include <fmt/format.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <optional>

#include "app/command.hpp"
#include "app/progress.hpp"
#include "app/stop_signals.hpp"
#include "engine/experiment.hpp"
#include "lang/overrides.hpp"
#include "engine/run_directory.hpp"
#include "report/report.hpp"
#include "lang/ast_printer.hpp"
#include "lang/lower.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"

namespace ppi::cli {
namespace {

struct InferOptions {
  SpecFlags spec;
  bool force = false;
  bool save_samples = false;
  int trials = 0;  ///< 0: the spec's
  std::vector<std::string> sets;
  std::string command_line;
  double time_limit = 0;  ///< seconds; 0: none
  std::string resume;     ///< a run directory to continue
};

}  // namespace

Action add_infer_command(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<InferOptions>();
  add_spec_flags(app, o->spec);
  app.add_flag("--force", o->force, "Overwrite a run directory that already holds a run");
  app.add_flag("--save-samples", o->save_samples,
               "Also write every update's sampled models (.POMDP + plans) and controllers (FSC JSON) under samples/");
  app.add_option("--trials", o->trials, "Run this many trials instead of the spec's experiment.trials")->check(CLI::Range(1, 100000));
  app.add_option("--set", o->sets,
                 "Override a setting: BLOCK.NAME=VALUE with BLOCK experiment, infer, world (the world-model prior) or a planner of the plan chain "
                 "(e.g. --set experiment.iterations=300 --set infer.burnin=50 --set pbvi.beliefs=100); repeatable")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  app.add_option("--resume", o->resume,
                 "Continue the run in DIR (killed, interrupted or stopped at its time limit) from its checkpoints; the same "
                 "spec, --set overrides and --seed are required, and the results are those of a run never stopped")
      ->type_name("DIR");
  app.add_option("--time-limit", o->time_limit,
                 "Stop at the first update boundary after this many seconds (run.json status \"time_limit\")")
      ->check(CLI::PositiveNumber)
      ->type_name("SECONDS");

  return [o, &g]() -> int {
    const auto t0 = std::chrono::steady_clock::now();
    install_stop_signals();  // first: a signal at any later point is a clean stop
    const auto registry = load_registry(o->spec);
    lang::Compilation c = compile_spec(o->spec, *registry, g.quiet);
    if (!c.ok()) {
      if (g.quiet) std::cerr << lang::render(c.sources, c.diagnostics) << std::flush;  // --quiet keeps the errors
      return kExitBadInput;
    }
    if (o->trials > 0) o->sets.insert(o->sets.begin(), fmt::format("experiment.trials={}", o->trials));
    if (!o->sets.empty()) {  // the graph and the program follow the overridden settings
      lang::apply_overrides(*c.checked, *registry, o->sets);
      c.graph = lang::lower(*c.checked, *registry);
      ProgramBuild rebuilt = build_inference_program(*c.graph, *registry);
      if (!rebuilt.ok()) throw UsageError("the overridden settings do not give an inference program");
      c.program = std::move(*rebuilt.program);
    }
    FactorGraph& graph = *c.graph;

    RunInfo info;
    info.spec_path = o->spec.spec;
    info.spec_text = lang::format_spec(lang::to_ast(*c.checked));
    info.approach = c.program->approach;
    info.paper = c.program->paper;
    info.environment = format_call(graph.environment.value);
    info.seed = g.seed;
    info.threads = g.threads;
    info.command_line = g.command_line;
    info.overrides = o->sets;
    info.program = c.program->to_json();
    info.graph = graph.to_json();
    const Protocol protocol = Protocol::from(graph.experiment);
    set_protocol(info, protocol, graph.has_variable(kVarExpertObservations));
    info.time_limit = o->time_limit;
    {
      const World w = make_world(graph, *registry, protocol.domain_episode_end);
      info.episode_end = w.episode_end.describe(w.pomdp);
    }
    if (!o->resume.empty() && (!g.out_dir.empty() || o->force))
      throw UsageError("--resume DIR continues the run in DIR: it does not take --out or --force");
    const Argument* warm = c.program->settings.find("warm_start");
    if (!o->resume.empty() && warm && warm->value.text == "on")
      throw UsageError("--resume does not support infer { warm_start = on; } yet (the chains' states are not checkpointed)");
    const std::filesystem::path dir = !o->resume.empty() ? std::filesystem::path(o->resume)
                                      : g.out_dir.empty() ? default_run_directory(o->spec.spec)
                                                          : std::filesystem::path(g.out_dir);
    if (const int sig = stop_signal(); sig != 0) {  // before anything was written: nothing to keep
      std::cerr << "ppi infer: interrupted before the run started; nothing was written\n";
      return 128 + sig;
    }
    if (!o->resume.empty()) {  // a run that completed (perhaps killed while writing its report): only the report
      const auto old = read_file(dir / "run.json");
      const nlohmann::json j = old ? nlohmann::json::parse(*old, nullptr, false) : nlohmann::json();
      if (j.is_object() && j.value("status", "") == "complete") {
        const report::ReportOutput rep = report::write_report({dir}, dir, {});
        if (!g.quiet) std::cerr << fmt::format("ppi infer: {} holds a complete run; its report is rewritten\n", dir.string());
        if (!g.quiet && !g.json) std::cout << rep.table.markdown();
        return kExitOk;
      }
    }
    std::optional<RunDirectory> opened;
    if (o->resume.empty())
      opened.emplace(dir, info, o->force);
    else
      opened.emplace(dir, info, RunDirectory::Resume{});
    RunDirectory& run = *opened;

    const bool progress = !g.quiet && !g.json;
    if (progress)
      std::cerr << fmt::format("ppi infer: {} on {}, {} trial{} × {} interactions; writing {}\n", info.approach, info.environment,
                               protocol.trials, protocol.trials == 1 ? "" : "s", protocol.iterations, dir.string());
    std::optional<Progress> shown;
    if (progress) shown.emplace(std::cerr, ::isatty(STDERR_FILENO) == 1, protocol.trials, protocol.iterations);
    std::atomic<bool> told = false;  // the stop has been announced (polled from the trials' threads)
    const auto announce = [&](const std::string& what) {
      if (!progress || told.exchange(true)) return;
      shown->note(what);
    };
    const auto time_up = [&] {
      return o->time_limit > 0 &&
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= o->time_limit;
    };
    ExperimentObserver observer;
    observer.interrupted = [&] {
      if (stop_signal() == 0) return false;
      announce("ppi infer: stopping: the update in flight is abandoned, every finished one is kept (again: end at once)");
      return true;
    };
    observer.stop_after_update = [&] {
      if (stop_signal() != 0) return true;
      if (!time_up()) return false;
      announce(fmt::format("ppi infer: the time limit ({} s) has passed: stopping at this update", o->time_limit));
      return true;
    };
    observer.on_update = [&](const UpdateRecord& row, const UpdateTrace& trace) {
      run.update(row, trace);
      if (shown) shown->update(row);
      if (g.json)
        std::cout << nlohmann::json{{"trial", row.trial},
                                    {"update", row.update},
                                    {"n", row.n},
                                    {"expert_steps", row.expert_steps},
                                    {"test_return", row.test_return.mean},
                                    {"test_return_ci95", row.test_return.ci95},
                                    {"cumulative_reward", row.cumulative_reward}}
                         .dump()
                  << std::endl;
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
    options.keep_samples = o->save_samples;
    if (!o->resume.empty()) {
      options.resume = &run.checkpoints();
      if (progress) {
        int done = 0;
        for (const auto& [t, cp] : run.checkpoints()) {
          done += cp.complete ? 1 : 0;
          shown->restore(t, cp.n, cp.complete);
        }
        shown->note(fmt::format("ppi infer: resuming {}: {} of {} trials complete, {} with updates done", dir.string(), done,
                                protocol.trials, run.checkpoints().size() - static_cast<std::size_t>(done)));
      }
    }
    ExperimentResult result;
    try {
      result = run_experiment(graph, *c.program, *registry, options, observer);
    } catch (const std::exception& e) {
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (shown) shown->finish();
      run.finish("failed", secs, e.what());
      std::cerr << fmt::format("ppi: error: {}\n", e.what());
      return kExitRuntime;
    }
    if (shown) shown->finish();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int sig = stop_signal();
    const std::string status = !result.interrupted ? "complete" : sig != 0 ? "interrupted" : "time_limit";
    run.finish(status, secs);
    const int exit_code = status == "interrupted" ? 128 + sig : kExitOk;
    if (!g.quiet && status != "complete")
      std::cerr << fmt::format("ppi infer: {} after {:.1f} s: {} of {} trials complete; {} keeps every finished update\n",
                               status == "interrupted" ? (sig == SIGTERM ? "stopped by SIGTERM" : "interrupted")
                                                       : "stopped at the time limit",
                               secs, result.trials.size(), protocol.trials, dir.string());
    // The report of this run (the same code as ppi report): a missing gnuplot costs the plots only.
    const report::ReportOutput rep = report::write_report({dir}, dir, {});
    if (!g.quiet)
      for (const auto& w : rep.warnings) std::cerr << "ppi: warning: " << w << "\n";
    if (g.json) return exit_code;
    if (!g.quiet) {
      std::cout << rep.table.markdown();
      std::cout << fmt::format("\nWrote {} ({:.1f} s): table.md, curves.png, report.html, ...\n", dir.string(), secs);
    }
    return exit_code;
  };
}

}  // namespace ppi::cli
