#include "lang/lower.hpp"

#include <fmt/format.h>

#include "lang/check_errors.hpp"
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
  const bool expert_data = !(expert && expert->no_demonstrations);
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

void run_stages(Compilation& c, const Registry& registry, const CompileOptions& options) {
  ParseResult parsed = parse(c.sources, c.root, options.parse);
  c.diagnostics = std::move(parsed.diagnostics);
  if (error_count(c.diagnostics) > 0) return;
  c.ast = std::move(parsed.spec);

  CheckResult checked = check(*c.ast, c.sources, registry, options.check);
  for (Diagnostic& d : checked.diagnostics) c.diagnostics.push_back(std::move(d));
  if (!checked.ok()) return;
  c.checked = std::move(checked.spec);

  c.graph = lower(*c.checked, registry);

  ProgramBuild program = build_inference_program(*c.graph, registry);
  for (const ProgramError& e : program.errors) {
    const Span at = c.checked->infer.span.valid() ? c.checked->infer.span : Span{};
    if (!e.kernel.empty() && e.message.empty())
      c.diagnostics.push_back(errors::kernel_not_registered(at, e.kernel, e.role.empty() ? "named" : e.role, e.kind, e.entry));
    else
      c.diagnostics.push_back(errors::setting_problem(at, e.message));
  }
  if (program.ok()) c.program = std::move(program.program);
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
