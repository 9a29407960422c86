// `ppi sweep SPEC`: a grid of experiments. The spec's `sweep { ... }` statement names the axes
// (lang/sweep.hpp); every cell is an ordinary `ppi infer` run with the same --seed, written to
// DIR/cells/NAME/ (a run directory of its own: `ppi infer --resume` and `ppi report` take it), one
// after the other, each using --threads for its trials. DIR/sweep.json says what the sweep is and
// how far it got; at the end `ppi report` over the cells writes the combined Table 1 and the
// per-problem learning curves into DIR. `--resume DIR` continues a stopped sweep: complete cells
// are kept, a started one is resumed from its checkpoints, the rest run. `--cells PATTERN` runs
// only the cells whose names match (shell wildcards); the others stay "not started", so a large
// grid can be run a part at a time into the same directory.
#include <fmt/format.h>
#include <fnmatch.h>

#include <chrono>
#include <iostream>

#include "app/command.hpp"
#include "app/experiment_run.hpp"
#include "app/stop_signals.hpp"
#include "engine/ranks.hpp"
#include "engine/run_directory.hpp"
#include "lang/ast_printer.hpp"
#include "lang/lower.hpp"
#include "report/report.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"

namespace ppi::cli {
namespace {

namespace fs = std::filesystem;

struct SweepOptions {
  SpecFlags spec;
  bool force = false;
  bool save_samples = false;
  int trials = 0;
  std::vector<std::string> sets;
  double time_limit = 0;
  int threads_per_trial = 0;  ///< 0: --threads over the trials
  std::string resume;
  std::vector<std::string> cells;  ///< name patterns; empty: every cell
};

bool selected(const std::vector<std::string>& patterns, const std::string& name) {
  if (patterns.empty()) return true;
  for (const std::string& p : patterns)
    if (fnmatch(p.c_str(), name.c_str(), 0) == 0) return true;
  return false;
}

/// DIR/sweep.json: the sweep as run (spec, seed, overrides) and every cell's status.
nlohmann::json sweep_json(const std::string& spec_path, const std::string& spec_text, const GlobalOptions& g,
                          const std::vector<std::string>& sets, const std::vector<lang::CompiledCell>& cells,
                          const std::vector<std::string>& statuses, const std::string& status) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < cells.size(); ++i)
    list.push_back({{"name", cells[i].cell.name},
                    {"label", cells[i].cell.label()},
                    {"dir", fmt::format("cells/{}", cells[i].cell.name)},
                    {"approach", cells[i].program.approach},
                    {"status", statuses[i]}});
  return {{"format", "ppi-sweep"}, {"version", 1},          {"ppi_version", PPI_VERSION}, {"status", status},
          {"spec_path", spec_path}, {"spec", spec_text},    {"seed", g.seed},             {"overrides", sets},
          {"command_line", g.command_line}, {"cells", list}};
}

/// A resumed sweep must be the same sweep: spec text, seed, overrides and ppi version.
void check_resumable(const fs::path& dir, const nlohmann::json& now) {
  const auto text = read_file(dir / "sweep.json");
  if (!text) throw UsageError(fmt::format("'{}' holds no sweep (no sweep.json) to resume", dir.string()));
  const nlohmann::json old = nlohmann::json::parse(*text, nullptr, false);
  if (!old.is_object() || old.value("format", "") != "ppi-sweep")
    throw UsageError(fmt::format("'{}' is not a ppi sweep.json", (dir / "sweep.json").string()));
  for (const char* key : {"ppi_version", "spec", "seed", "overrides"})
    if (old.value(key, nlohmann::json()) != now.at(key))
      throw UsageError(fmt::format("cannot resume '{}': its {} differs from this one's ({} was {})", dir.string(),
                                   std::string(key) == "spec" ? "sweep spec" : key, key, old.value(key, nlohmann::json()).dump()));
}

}  // namespace

Action add_sweep_command(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<SweepOptions>();
  add_spec_flags(app, o->spec);
  app.add_flag("--force", o->force, "Overwrite a directory that already holds a sweep");
  app.add_flag("--save-samples", o->save_samples, "Also write every update's sampled models and controllers in every cell");
  app.add_option("--trials", o->trials, "Run this many trials in every cell instead of the spec's experiment.trials")
      ->check(CLI::Range(1, 100000));
  app.add_option("--set", o->sets, "Override a setting in every cell: BLOCK.NAME=VALUE as for ppi infer; repeatable")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  app.add_option("--resume", o->resume,
                 "Continue the sweep in DIR: complete cells are kept, a started cell resumes from its checkpoints, the rest run")
      ->type_name("DIR");
  app.add_option("--time-limit", o->time_limit,
                 "Stop the whole sweep at the first update boundary after this many seconds (cells not started stay so)")
      ->check(CLI::PositiveNumber)
      ->type_name("SECONDS");
  add_threads_per_trial_option(app, o->threads_per_trial);
  app.add_option("--cells", o->cells,
                 "Run only the cells whose names match this pattern (shell wildcards, e.g. 'network-*' or '*-em'; repeatable); "
                 "the others stay not started, for a later run with --resume")
      ->type_name("PATTERN")
      ->allow_extra_args(false);

  return [o, &g]() -> int {
    const auto t0 = std::chrono::steady_clock::now();
    install_stop_signals();
    const auto registry = load_registry(o->spec);
    if (o->trials > 0) o->sets.insert(o->sets.begin(), fmt::format("experiment.trials={}", o->trials));
    lang::Compilation c = compile_spec(o->spec, *registry, g.quiet, /*sweep=*/true, o->sets);
    const bool root = Ranks::rank() == 0;  // under mpirun: rank 0 decides and writes (engine/ranks.hpp)
    if (!c.is_sweep) {
      if (root) std::cerr << fmt::format("ppi sweep: '{}' has no sweep {{ ... }} statement; ppi infer runs it\n", o->spec.spec);
      return kExitBadInput;
    }
    if (!c.sweep_ok()) {
      if (g.quiet && Ranks::rank() == 0) std::cerr << lang::render(c.sources, c.diagnostics) << std::flush;
      return kExitBadInput;
    }
    if (!o->resume.empty() && (!g.out_dir.empty() || o->force))
      throw UsageError("--resume DIR continues the sweep in DIR: it does not take --out or --force");
    const fs::path dir = !o->resume.empty() ? fs::path(o->resume) : g.out_dir.empty() ? default_run_directory(o->spec.spec) : fs::path(g.out_dir);

    std::vector<CompiledRun> runs;
    for (lang::CompiledCell& cell : c.cells) runs.push_back({std::move(cell.checked), std::move(cell.graph), std::move(cell.program)});
    const std::string spec_text = lang::format_spec(*c.ast);
    bool any_selected = false;
    for (const lang::CompiledCell& cell : c.cells) any_selected = any_selected || selected(o->cells, cell.cell.name);
    if (!any_selected) {
      std::string names;
      for (const lang::CompiledCell& cell : c.cells) names += (names.empty() ? "" : ", ") + cell.cell.name;
      throw UsageError(fmt::format("--cells: no cell of the sweep matches (its cells: {})", names));
    }
    std::vector<std::string> statuses(c.cells.size(), "not started");
    // A cell left out by --cells keeps what an earlier run of the sweep made of it.
    for (std::size_t i = 0; i < c.cells.size(); ++i) {
      if (selected(o->cells, c.cells[i].cell.name) || o->resume.empty()) continue;
      const auto text = read_file(dir / "cells" / c.cells[i].cell.name / "run.json");
      if (!text) continue;
      const auto run = nlohmann::json::parse(*text, nullptr, false);
      if (run.is_object() && run.contains("status") && run["status"].is_string()) statuses[i] = run["status"].get<std::string>();
    }
    const nlohmann::json now = sweep_json(o->spec.spec, spec_text, g, o->sets, c.cells, statuses, "running");
    if (!root) {
      // the checks and sweep.json are rank 0's
    } else if (!o->resume.empty()) {
      check_resumable(dir, now);
    } else if (fs::exists(dir / "sweep.json") && !o->force) {
      throw UsageError(fmt::format("'{}' already holds a sweep (sweep.json); choose another --out, pass --force to overwrite "
                                   "it or --resume to continue it",
                                   dir.string()));
    } else if (fs::exists(dir / "run.json")) {
      throw UsageError(fmt::format("'{}' holds a ppi infer run; a sweep needs a directory of its own", dir.string()));
    }
    const auto write_state = [&](const std::string& status) {
      if (!root) return;
      write_file_atomic(dir / "sweep.json", sweep_json(o->spec.spec, spec_text, g, o->sets, c.cells, statuses, status).dump(2) + "\n",
                        Durability::machine);
    };
    if (o->force && root) {  // the cells of the sweep this one replaces
      std::error_code ec;
      fs::remove_all(dir / "cells", ec);
    }
    write_state("running");
    if (!g.quiet && !g.json)
      std::cerr << fmt::format("ppi sweep: {} cells, one after the other; writing {}\n", c.cells.size(), dir.string());

    int exit_code = kExitOk;
    std::string overall = "complete";
    bool started_any = false;
    const auto request = [&](std::size_t i) {
      const lang::SweepCell& cell = c.cells[i].cell;
      const fs::path cell_dir = dir / "cells" / cell.name;
      const bool started = root && fs::exists(cell_dir / "run.json");
      RunRequest rq;
      rq.run = &runs[i];
      rq.registry = registry.get();
      rq.spec_path = o->spec.spec;
      rq.overrides = cell.overrides();
      rq.overrides.insert(rq.overrides.end(), o->sets.begin(), o->sets.end());
      rq.variant = cell.variant();
      rq.dir = cell_dir;
      rq.mode = !o->resume.empty() && started ? RunRequest::Mode::resume : o->force ? RunRequest::Mode::force : RunRequest::Mode::fresh;
      rq.save_samples = o->save_samples;
      rq.time_limit = o->time_limit;
      rq.threads_per_trial = o->threads_per_trial;
      rq.started = t0;
      rq.cell = cell.name;
      rq.print_table = false;
      // Stopping (a signal, the time limit): the cells not started stay so (a resume runs them).
      rq.skip = !selected(o->cells, cell.name) ||
                (root && (stop_signal() != 0 ||
                          (o->time_limit > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= o->time_limit)));
      started_any = started_any || started;
      return rq;
    };
    const auto record = [&](std::size_t i, const RunOutcome& r) {
      if (r.status == "not started") return;
      statuses[i] = r.status;
      started_any = true;
      if (r.status != "complete") {
        overall = r.status;
        if (r.exit_code != kExitOk) exit_code = r.exit_code;
      }
    };
    if (Ranks::distributed()) {  // every cell's trials dealt out over the ranks at once
      std::vector<RunRequest> all;
      for (std::size_t i = 0; i < c.cells.size(); ++i) all.push_back(request(i));
      if (root && !g.quiet && !g.json)
        std::cerr << fmt::format("ppi sweep: the {} cells' trials over {} ranks\n", c.cells.size(), Ranks::size());
      const std::vector<RunOutcome> outcomes = run_in_directories(all, g);
      for (std::size_t i = 0; i < outcomes.size(); ++i) record(i, outcomes[i]);
      write_state("running");
    } else {  // one cell after the other, each with --threads for its trials
      for (std::size_t i = 0; i < c.cells.size(); ++i) {
        const RunRequest rq = request(i);
        if (!rq.skip && !g.quiet && !g.json)
          std::cerr << fmt::format("ppi sweep: cell {} of {}: {} ({})\n", i + 1, c.cells.size(), c.cells[i].cell.name, c.cells[i].cell.label());
        record(i, run_in_directory(rq, g));
        write_state("running");
      }
    }
    for (std::size_t i = 0; i < statuses.size(); ++i)
      if (statuses[i] == "not started" && overall == "complete" && selected(o->cells, c.cells[i].cell.name))
        overall = stop_signal() != 0 ? "interrupted" : "time_limit";
    for (const std::string& s : statuses)
      if (s == "not started" && overall == "complete") overall = "partial";  // cells left out by --cells
    write_state(overall);

    // The combined report: every cell that has started (report::run_directories).
    if (!started_any || !root) return exit_code;
    const report::ReportOutput rep = report::write_report({dir}, dir, {});
    if (!g.quiet)
      for (const auto& w : rep.warnings) std::cerr << "ppi: warning: " << w << "\n";
    if (!g.quiet && !g.json) {
      std::cout << rep.table.markdown();
      std::cout << fmt::format("\nWrote {} ({:.1f} s): sweep.json, table.md, curves-*.png, report.html; cells/ holds a run directory "
                               "per cell\n",
                               dir.string(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return exit_code;
  };
}

}  // namespace ppi::cli
