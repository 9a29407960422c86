#include "lang/lower.hpp"

#include <fmt/format.h>

#include <set>
#include <tuple>

#include "lang/check_errors.hpp"
#include "lang/overrides.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi::lang {

namespace {

/// The coupling's scale: its first argument whose parameter accepts a schedule.
std::optional<Value> scale_of(const ResolvedCall& coupling, const Registry& registry) {
  const Entry* e = registry.find(EntryKind::coupling, coupling.entry);
  if (!e) return std::nullopt;
  for (const Param& p : e->params)
    if (std::find(p.kinds.begin(), p.kinds.end(), EntryKind::schedule) != p.kinds.end())
      if (const Argument* a = coupling.find(p.name)) return a->value;
  return std::nullopt;
}

}  // namespace

FactorGraph lower(const CheckedSpec& spec, const Registry& registry) {
  FactorGraph g;
  const Entry* expert = registry.find(EntryKind::expert, spec.expert.value.entry);
  const bool expert_data = !(expert && expert->expert().no_demonstrations);
  const bool policy = spec.policy.has_value();

  g.variables.push_back({std::string(kVarWorld), "M", VariableRole::latent, "the world model (a POMDP)"});
  if (policy) g.variables.push_back({std::string(kVarPolicy), "π_e", VariableRole::latent, "the expert's policy (a controller)"});
  g.variables.push_back({std::string(kVarAgentData), "D_a", VariableRole::observed, "the agent's histories (a, o, r)"});
  if (expert_data) {
    g.variables.push_back({std::string(kVarExpertObservations), "D_e^{o,r}", VariableRole::observed,
                           "the observations and rewards of the expert's histories"});
    if (policy) g.variables.push_back({std::string(kVarExpertActions), "D_e^a", VariableRole::observed, "the actions of the expert's histories"});
  }

  GraphFactor gm;
  gm.role = FactorRole::world_prior;
  gm.id = "g_M";
  gm.name = "g_M(M)";
  gm.variables = {std::string(kVarWorld)};
  gm.meaning = "world-model prior";
  gm.declaration = spec.world.name;
  gm.entry = spec.world.value;
  g.factors.push_back(gm);

  GraphFactor pm;
  pm.role = FactorRole::world_likelihood;
  pm.id = "p_M";
  pm.name = expert_data ? "p(D_a, D_e^{o,r} | M)" : "p(D_a | M)";
  pm.variables = {std::string(kVarWorld), std::string(kVarAgentData)};
  if (expert_data) pm.variables.push_back(std::string(kVarExpertObservations));
  pm.meaning = expert_data ? "likelihood of the histories under the world model (expert actions as inputs)"
                           : "likelihood of the histories under the world model";
  g.factors.push_back(pm);

  if (policy) {
    GraphFactor gp;
    gp.role = FactorRole::policy_prior;
    gp.id = "g_pi";
    gp.name = "g_π(π_e)";
    gp.variables = {std::string(kVarPolicy)};
    gp.meaning = "policy prior";
    gp.declaration = spec.policy->name;
    gp.entry = spec.policy->value;
    g.factors.push_back(gp);
    if (expert_data) {
      GraphFactor pp;
      pp.role = FactorRole::policy_likelihood;
      pp.id = "p_pi";
      pp.name = "p(D_e^a | π_e)";
      pp.variables = {std::string(kVarPolicy), std::string(kVarExpertActions)};
      pp.meaning = "likelihood of the expert's actions under the policy";
      g.factors.push_back(pp);
    }
    if (spec.coupling) {
      GraphFactor f;
      f.role = FactorRole::coupling;
      f.id = "f_M";
      f.name = "f_M(π_e)";
      f.variables = {std::string(kVarWorld), std::string(kVarPolicy)};
      f.meaning = "coupling";
      f.declaration = fmt::format("{}({} | {})", spec.coupling->name, spec.coupling->policy, spec.coupling->world);
      f.entry = spec.coupling->value;
      f.scale = scale_of(spec.coupling->value, registry);
      g.factors.push_back(f);
    }
  }
  g.environment = {spec.environment.name, spec.environment.value};
  g.expert = {spec.expert.name, spec.expert.value};
  for (const CheckedSchedule& s : spec.schedules) g.schedules.emplace_back(s.name, s.value);
  g.inference = spec.infer.value;
  g.planners = spec.planners;
  g.experiment = spec.experiment.value;
  return g;
}

namespace {

/// check -> lower -> build the program of one spec; false (with the diagnostics added) on an error.
/// `overrides` (a sweep cell's setting axes) are applied after checking, each error placed at its span.
bool compile_checked(const ast::Spec& spec, Compilation& c, const Registry& registry, const CompileOptions& options,
                     const std::vector<std::pair<std::string, Span>>& overrides, std::vector<Diagnostic>& diagnostics,
                     std::optional<CheckedSpec>& checked_out, std::optional<FactorGraph>& graph_out,
                     std::optional<InferenceProgram>& program_out) {
  CheckResult checked = check(spec, c.sources, registry, options.check);
  for (Diagnostic& d : checked.diagnostics) diagnostics.push_back(std::move(d));
  if (!checked.ok()) return false;
  for (const auto& [assignment, at] : overrides) {
    try {
      apply_overrides(*checked.spec, registry, {assignment});
    } catch (const std::exception& e) {
      std::string message = e.what();  // "--set KEY: ..." names the command-line flag; here it is the sweep's axis
      if (message.rfind("--set ", 0) == 0) message = "sweep axis " + message.substr(6);
      diagnostics.push_back(errors::setting_problem(at, message));
      return false;
    }
  }
  if (!options.overrides.empty()) try {
    apply_overrides(*checked.spec, registry, options.overrides);
  } catch (const std::exception& e) {  // a command-line flag: no place in the spec to point at
    diagnostics.push_back(errors::setting_problem(Span{}, e.what()));
    return false;
  }
  checked_out = std::move(checked.spec);
  graph_out = lower(*checked_out, registry);

  ProgramBuild program = build_inference_program(*graph_out, registry);
  for (const ProgramError& e : program.errors) {
    const Span at = checked_out->infer.span.valid() ? checked_out->infer.span : Span{};
    if (!e.kernel.empty() && e.message.empty())
      diagnostics.push_back(errors::kernel_not_registered(at, e.kernel, e.role.empty() ? "named" : e.role, e.kind, e.entry));
    else
      diagnostics.push_back(errors::setting_problem(at, e.message));
  }
  if (!program.ok()) return false;
  program_out = std::move(program.program);
  return true;
}

/// Every cell of the sweep; a cell's diagnostics get a note naming it, and one already reported
/// for an earlier cell (the same place and words: a problem of the shared part) is left out.
void compile_cells(Compilation& c, const Registry& registry, const CompileOptions& options) {
  SweepExpansion sweep = expand_sweep(*c.ast);
  for (Diagnostic& d : sweep.diagnostics) c.diagnostics.push_back(std::move(d));
  if (!sweep.ok()) return;
  std::set<std::tuple<int, FileId, std::size_t, std::string>> seen;
  bool failed = false;
  std::vector<CompiledCell> cells;
  for (std::size_t i = 0; i < sweep.cells.size(); ++i) {
    SweepCell& cell = sweep.cells[i];
    std::vector<std::pair<std::string, Span>> overrides;
    for (const SweepCell::Value& v : cell.values)
      if (v.setting) overrides.emplace_back(v.assignment(), v.span);
    std::vector<Diagnostic> ds;
    std::optional<CheckedSpec> checked;
    std::optional<FactorGraph> graph;
    std::optional<InferenceProgram> program;
    const bool ok = compile_checked(cell.spec, c, registry, options, overrides, ds, checked, graph, program);
    for (Diagnostic& d : ds) {
      if (!seen.insert({static_cast<int>(d.severity), d.span.file, d.span.begin, d.message}).second) continue;
      d.notes.push_back({Span{}, fmt::format("in sweep cell {} of {} ({})", i + 1, sweep.cells.size(), cell.label())});
      c.diagnostics.push_back(std::move(d));
    }
    if (!ok) {
      failed = true;
      continue;
    }
    cells.push_back({std::move(cell), std::move(*checked), std::move(*graph), std::move(*program)});
  }
  if (!failed) c.cells = std::move(cells);
}

void run_stages(Compilation& c, const Registry& registry, const CompileOptions& options) {
  ParseResult parsed = parse(c.sources, c.root, options.parse);
  c.diagnostics = std::move(parsed.diagnostics);
  if (error_count(c.diagnostics) > 0) return;
  c.ast = std::move(parsed.spec);

  if (const ast::SweepDecl* sweep = find_sweep(*c.ast)) {
    c.is_sweep = true;
    if (options.sweep) return compile_cells(c, registry, options);
    Diagnostic d;
    d.span = sweep->span;
    d.message = "this spec is a sweep (a grid of experiments): run it with `ppi sweep`";
    d.notes.push_back({Span{}, "ppi check lists its cells; ppi infer runs a spec without a sweep statement"});
    c.diagnostics.push_back(std::move(d));
    return;
  }
  compile_checked(*c.ast, c, registry, options, {}, c.diagnostics, c.checked, c.graph, c.program);
}

}  // namespace

Compilation compile_file(const std::filesystem::path& path, const Registry& registry, const CompileOptions& options) {
  Compilation c;
  std::string why;
  const auto id = c.sources.load(path, &why);
  if (!id) throw UsageError(fmt::format("cannot read spec '{}': {}", path.string(), why));
  c.root = *id;
  run_stages(c, registry, options);
  return c;
}

Compilation compile_text(std::string name, std::string text, const Registry& registry, const CompileOptions& options) {
  Compilation c;
  c.root = c.sources.add_file(std::move(name), std::move(text));
  run_stages(c, registry, options);
  return c;
}

}  // namespace ppi::lang
