// `ppi check SPEC`: every diagnostic of the spec (syntax, names, arguments, the model), exit 2 on
// an error, a one-line OK otherwise. Also the helpers every spec command shares.
#include <fmt/format.h>

#include <iostream>

#include "app/command.hpp"
#include "lang/lower.hpp"
#include "engine/plugin.hpp"
#include "engine/registry.hpp"

namespace ppi::cli {

void add_spec_flags(CLI::App& app, SpecFlags& flags, bool with_spec) {
  if (with_spec) app.add_option("spec", flags.spec, "The .ppl spec")->required();
  // One value per use, repeatable: CLI11 lets a vector option take every following word, so
  // without allow_extra_args(false) `ppi kernels --plugin LIB NAME` would read NAME as a plugin.
  app.add_option("--plugin", flags.plugins, "A shared library adding registry entries (repeatable; see docs/tutorial.md)")
      ->type_name("LIB")
      ->allow_extra_args(false);
  app.add_option("--problems", flags.problems,
                 "A directory where problem files are looked for after the spec's own (repeatable; then $PPI_PROBLEM_PATH)")
      ->type_name("DIR")
      ->allow_extra_args(false);
}

std::unique_ptr<Registry> load_registry(const SpecFlags& flags) {
  auto registry = std::make_unique<Registry>(make_registry());
  for (const std::string& p : flags.plugins) load_plugin(*registry, p);
  return registry;
}

lang::Compilation compile_spec(const SpecFlags& flags, const Registry& registry, bool quiet_diagnostics, bool sweep,
                               const std::vector<std::string>& overrides) {
  lang::CompileOptions options;
  options.sweep = sweep;
  options.overrides = overrides;
  std::vector<std::filesystem::path> dirs(flags.problems.begin(), flags.problems.end());
  options.check.search_path = lang::problem_search_path(dirs);
  lang::Compilation c = lang::compile_file(flags.spec, registry, options);
  if (!quiet_diagnostics && !c.diagnostics.empty()) std::cerr << lang::render(c.sources, c.diagnostics) << std::flush;
  return c;
}

namespace {

nlohmann::json position_json(const lang::SourceManager& sm, const lang::Span& span) {
  if (!span.valid() || span.file >= sm.size()) return nullptr;
  const SourcePos p = sm.position(span);
  return {{"file", p.file}, {"line", p.line}, {"col", p.col}};
}

nlohmann::json diagnostics_json(const lang::Compilation& c) {
  nlohmann::json list = nlohmann::json::array();
  for (const lang::Diagnostic& d : c.diagnostics) {
    nlohmann::json notes = nlohmann::json::array();
    for (const lang::Note& n : d.notes) notes.push_back({{"at", position_json(c.sources, n.span)}, {"message", n.message}});
    list.push_back({{"severity", lang::to_string(d.severity)},
                    {"at", position_json(c.sources, d.span)},
                    {"message", d.message},
                    {"notes", notes}});
  }
  return list;
}

}  // namespace

Action add_check_command(CLI::App& app, const GlobalOptions& g) {
  auto flags = std::make_shared<SpecFlags>();
  add_spec_flags(app, *flags);
  return [flags, &g] {
    const auto registry = load_registry(*flags);
    const lang::Compilation c = compile_spec(*flags, *registry, g.json, /*sweep=*/true);
    const std::size_t errors = lang::error_count(c.diagnostics);
    const std::size_t warnings = c.diagnostics.size() - errors;
    const bool ok = c.is_sweep ? c.sweep_ok() : c.ok();
    if (g.json) {
      nlohmann::json j = {{"spec", flags->spec}, {"ok", ok}, {"errors", errors}, {"warnings", warnings}, {"diagnostics", diagnostics_json(c)}};
      if (c.is_sweep) {
        j["cells"] = nlohmann::json::array();
        for (const lang::CompiledCell& cell : c.cells)
          j["cells"].push_back({{"name", cell.cell.name}, {"label", cell.cell.label()}, {"approach", cell.program.approach}});
      }
      emit_json(j);
      return ok ? kExitOk : kExitBadInput;
    }
    if (!ok) {
      if (errors > 0) std::cerr << fmt::format("{}: {} error{}\n", flags->spec, errors, errors == 1 ? "" : "s");
      return kExitBadInput;
    }
    if (c.is_sweep) {  // a grid: its cells, one line each
      std::string out = fmt::format("{}: OK (a sweep of {} cell{}{})\n", flags->spec, c.cells.size(), c.cells.size() == 1 ? "" : "s",
                                    warnings ? fmt::format("; {} warning{}", warnings, warnings == 1 ? "" : "s") : "");
      std::size_t width = 0;
      for (const lang::CompiledCell& cell : c.cells) width = std::max(width, cell.cell.name.size());
      for (const lang::CompiledCell& cell : c.cells) out += fmt::format("  {:<{}}  {}\n", cell.cell.name, width, cell.cell.label());
      say(g, out);
      return kExitOk;
    }
    std::size_t steps = 0;
    for (const auto& ph : c.program->phases) steps += ph.steps.size();
    say(g, fmt::format("{}: OK (infer {}: {} variables, {} factors, {} kernel steps{})\n", flags->spec, c.program->approach,
                       c.graph->variables.size(), c.graph->factors.size(), steps,
                       warnings ? fmt::format("; {} warning{}", warnings, warnings == 1 ? "" : "s") : ""));
    return kExitOk;
  };
}

}  // namespace ppi::cli
