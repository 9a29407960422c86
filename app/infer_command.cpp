// `ppi infer SPEC`: the main job. Compiles the spec, runs the paper's experiment protocol with the
// spec's inference program (engine/experiment.hpp), and writes the run directory
// (engine/run_directory.hpp) as updates finish.
#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "app/command.hpp"
#include "app/experiment_run.hpp"
#include "app/stop_signals.hpp"
#include "engine/ranks.hpp"
#include "engine/run_directory.hpp"
#include "lang/lower.hpp"
#include "runtime/diagnostic.hpp"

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
  int threads_per_trial = 0;  ///< 0: --threads over the trials
};

}  // namespace

Action add_infer_command(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<InferOptions>();
  app.add_option("spec", o->spec.spec, "The .ppl spec (with --resume DIR: optional, DIR's run.json holds it)");
  add_spec_flags(app, o->spec, /*with_spec=*/false);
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
                 "Continue the run in DIR (killed, interrupted or stopped at its time limit) from its checkpoints; the spec, "
                 "its --set overrides and the seed come from DIR's run.json (a spec, --set or --seed given as well must "
                 "agree with them), and the results are those of a run never stopped")
      ->type_name("DIR");
  app.add_option("--time-limit", o->time_limit,
                 "Stop at the first update boundary after this many seconds (run.json status \"time_limit\")")
      ->check(CLI::PositiveNumber)
      ->type_name("SECONDS");
  add_threads_per_trial_option(app, o->threads_per_trial);

  return [o, &g]() -> int {
    const auto t0 = std::chrono::steady_clock::now();
    install_stop_signals();  // first: a signal at any later point is a clean stop
    if (!o->resume.empty() && (!g.out_dir.empty() || o->force))
      throw UsageError("--resume DIR continues the run in DIR: it does not take --out or --force");
    if (o->spec.spec.empty() && o->resume.empty()) throw UsageError("ppi infer needs a spec file (or --resume DIR)");
    GlobalOptions run_g = g;
    std::vector<std::string> recorded_overrides;
    const auto registry = load_registry(o->spec);
    if (o->trials > 0) o->sets.insert(o->sets.begin(), fmt::format("experiment.trials={}", o->trials));
    lang::Compilation c;
    if (o->spec.spec.empty()) {
      // The run's own resolved spec: it already holds its --set overrides.
      const ResumableRun recorded = read_resumable_run(o->resume);
      if (!g.seed_given) run_g.seed = recorded.seed;
      recorded_overrides = recorded.overrides;
      o->spec.spec = recorded.spec_path;
      c = compile_recorded_spec(recorded, o->spec, *registry, g.quiet, o->sets);
    } else {
      c = compile_spec(o->spec, *registry, g.quiet, /*sweep=*/false, o->sets);
      if (!o->resume.empty() && !g.seed_given) run_g.seed = read_resumable_run(o->resume).seed;
    }
    if (!c.ok()) {
      if (g.quiet && Ranks::rank() == 0) std::cerr << lang::render(c.sources, c.diagnostics) << std::flush;  // --quiet keeps the errors
      return kExitBadInput;
    }
    const CompiledRun compiled{std::move(*c.checked), std::move(*c.graph), std::move(*c.program)};

    RunRequest rq;
    rq.run = &compiled;
    rq.registry = registry.get();
    rq.spec_path = o->spec.spec;
    rq.overrides = o->sets;
    if (rq.overrides.empty()) rq.overrides = recorded_overrides;
    rq.dir = !o->resume.empty() ? std::filesystem::path(o->resume)
             : g.out_dir.empty() ? default_run_directory(o->spec.spec)
                                 : std::filesystem::path(g.out_dir);
    rq.mode = !o->resume.empty() ? RunRequest::Mode::resume : o->force ? RunRequest::Mode::force : RunRequest::Mode::fresh;
    rq.save_samples = o->save_samples;
    rq.time_limit = o->time_limit;
    rq.threads_per_trial = o->threads_per_trial;
    rq.started = t0;
    return run_in_directory(rq, run_g).exit_code;
  };
}

}  // namespace ppi::cli
