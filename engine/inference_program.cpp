#include "engine/inference_program.hpp"

#include <fmt/format.h>

#include "runtime/text.hpp"

#include <algorithm>

namespace ppi {

namespace {

std::size_t width(std::string_view s) { return text::display_width(s); }
std::string pad(std::string_view s, std::size_t w) { return text::pad_right(s, w); }

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += fmt::format("{}{}", i ? ", " : "", v[i]);
  return out;
}

/// Graph variable names by display name, so a template's "D_e^a" is dropped when the graph has no
/// expert data.
/// The graph variable holding a data input (none: the input is not data).
std::string_view data_variable(StepInput input) {
  switch (input) {
    case StepInput::agent_data: return kVarAgentData;
    case StepInput::expert_observations: return kVarExpertObservations;
    case StepInput::expert_actions: return kVarExpertActions;
    default: return {};
  }
}

}  // namespace

ProgramBuild build_inference_program(const FactorGraph& graph, const Registry& registry) {
  ProgramBuild out;
  const Entry* approach = registry.find(EntryKind::approach, graph.inference.entry);
  if (!approach) {
    out.errors.push_back({graph.inference.entry, "", EntryKind::approach, graph.inference.entry,
                          fmt::format("unknown inference approach '{}'", graph.inference.entry)});
    return out;
  }
  const ApproachRules& rules = approach->approach();
  const ResolvedCall& s = graph.inference;
  const long long burnin = s.integer_or("burnin", 0), samples = s.integer_or("samples", 1), thin = s.integer_or("thin", 1);
  const long long total = burnin + samples * thin;

  InferenceProgram p;
  p.approach = approach->name;
  p.paper = rules.paper;
  p.settings = s;
  p.chains = s.integer_or("chains", 1);
  p.records = rules.records;
  for (const ResolvedCall& c : graph.planners) p.planners.push_back(format_call(c));

  const GraphFactor* coupling = graph.factor(FactorRole::coupling);
  const bool tempered = coupling && coupling->scale;
  if (tempered) {
    const auto lookup = [&](std::string_view name) { return graph.schedule(name); };
    const long long last = std::max<long long>(1, total);
    try {
      const double a1 = scale_at(registry, *coupling->scale, 1, lookup), an = scale_at(registry, *coupling->scale, last, lookup);
      p.temperature = fmt::format("{}; a_1 = {}, a_{} = {}", graph.scale_text(), format_number(a1), last, format_number(an));
    } catch (const std::exception&) {
      p.temperature = graph.scale_text();
    }
  }

  int index = 0;
  for (const PhaseTemplate& pt : rules.phases) {
    ProgramPhase phase;
    phase.name = pt.name;
    phase.repeat = pt.repeat;
    switch (pt.repeat) {
      case PhaseRepeat::pool: {
        const long long pool = s.integer_or("pool", samples);
        phase.repeats = pool;
        phase.when = fmt::format("before the sweeps, a pool of {} draws: {} burn-in sweeps, then one every {}", pool, burnin, thin);
        break;
      }
      case PhaseRepeat::sweeps:
        phase.repeats = total;
        phase.when = fmt::format("sweeps k = 1..{}: {} burn-in, then {} samples every {}", total, burnin, samples, thin);
        break;
      case PhaseRepeat::per_sample:
        phase.repeats = samples;
        phase.when = fmt::format("for each of the {} recorded samples", samples);
        break;
      case PhaseRepeat::fit: {
        const long long restarts = s.integer_or("restarts", 1), iterations = s.integer_or("iterations", 0);
        phase.repeats = restarts;
        phase.when = fmt::format("{} random restart{} of up to {} iterations", restarts, restarts == 1 ? "" : "s", iterations);
        break;
      }
    }
    for (const StepTemplate& st : pt.steps) {
      KernelApplication k;
      k.index = ++index;
      k.updates = st.updates;
      std::string kernel = st.role;
      if (st.source != KernelSource::named) {
        const FactorRole role = st.source == KernelSource::world_prior    ? FactorRole::world_prior
                                : st.source == KernelSource::policy_prior ? FactorRole::policy_prior
                                                                          : FactorRole::coupling;
        const EntryKind kind = owner_kind(st.source);
        const GraphFactor* f = graph.factor(role);
        const RoleKernel rk = f && f->entry ? resolve_role(registry, *f->entry, st.role) : RoleKernel{};
        if (!rk.owner) {
          out.errors.push_back({"", st.role, kind, "",
                                fmt::format("infer {} needs {} on the graph", approach->name, kind_name(kind))});
          continue;
        }
        if (rk.name.empty()) {
          out.errors.push_back({"", st.role, kind, rk.owner->name,
                                fmt::format("{} '{}' has no '{}' kernel", kind_name(kind), rk.owner->name, st.role)});
          continue;
        }
        kernel = rk.name;
        k.via = fmt::format("{} {}", kind_name(kind), rk.owner->name);
        k.role = st.role;
        if (!rk.kernel) {
          out.errors.push_back({kernel, st.role, kind, rk.owner->name, ""});
          continue;
        }
      } else if (!registry.find(EntryKind::kernel, kernel)) {
        out.errors.push_back({kernel, "", EntryKind::approach, approach->name, ""});
        continue;
      }
      k.kernel = kernel;
      k.doc = registry.find(EntryKind::kernel, kernel)->doc;
      for (StepInput g : st.given) {
        if (const std::string_view data = data_variable(g); !data.empty() && !graph.has_variable(data)) continue;
        if (g == StepInput::coupling) {
          if (!coupling) continue;
          k.given.push_back(tempered ? "f_M(π_e; a_k)" : std::string(notation(g)));
          continue;
        }
        k.given.push_back(std::string(notation(g)));
      }
      phase.steps.push_back(std::move(k));
    }
    p.phases.push_back(std::move(phase));
  }
  if (out.errors.empty()) out.program = std::move(p);
  return out;
}

std::string InferenceProgram::to_text(bool with_docs) const {
  std::string out = fmt::format("inference program: {}, {}; {} chain{}\n", approach, paper, chains, chains == 1 ? "" : "s");
  std::size_t kw = 0, gw = 0;
  for (const ProgramPhase& ph : phases)
    for (const KernelApplication& k : ph.steps) {
      kw = std::max(kw, width(k.kernel));
      gw = std::max(gw, width(fmt::format("{} | {}", notation(k.updates), join(k.given))));
    }
  for (const ProgramPhase& ph : phases) {
    out += fmt::format("  {}\n", ph.when);
    for (const KernelApplication& k : ph.steps) {
      const std::string draw = k.given.empty() ? std::string(notation(k.updates)) : fmt::format("{} | {}", notation(k.updates), join(k.given));
      out += fmt::format("    {}. {}  {}", k.index, pad(k.kernel, kw), k.via.empty() ? draw : pad(draw, gw));
      if (!k.via.empty()) out += fmt::format("  [{}]", k.via);
      out += '\n';
    }
  }
  if (!temperature.empty()) out += fmt::format("  a_k: {}\n", temperature);
  if (!planners.empty()) out += fmt::format("  plan(M): {}\n", join(planners));
  if (!records.empty()) out += fmt::format("  records: {}\n", records);
  std::vector<std::string> settings_text;
  for (const Argument& a : settings.args) settings_text.push_back(fmt::format("{} = {}", a.name, format_value(a.value)));
  if (!settings_text.empty()) out += fmt::format("  settings: {}\n", join(settings_text));
  if (with_docs) {
    std::vector<std::string> seen;
    out += "kernels:\n";
    for (const ProgramPhase& ph : phases)
      for (const KernelApplication& k : ph.steps) {
        if (std::find(seen.begin(), seen.end(), k.kernel) != seen.end()) continue;
        seen.push_back(k.kernel);
        out += fmt::format("  {}: {}\n", k.kernel, k.doc);
      }
  }
  return out;
}

nlohmann::json InferenceProgram::to_json() const {
  nlohmann::json ph = nlohmann::json::array();
  for (const ProgramPhase& p : phases) {
    nlohmann::json steps = nlohmann::json::array();
    for (const KernelApplication& k : p.steps) {
      nlohmann::json j = {{"index", k.index}, {"kernel", k.kernel}, {"updates", notation(k.updates)}, {"given", k.given}, {"doc", k.doc}};
      if (!k.via.empty()) j["via"] = k.via, j["role"] = k.role;
      steps.push_back(j);
    }
    ph.push_back({{"name", p.name}, {"repeats", p.repeats}, {"when", p.when}, {"steps", steps}});
  }
  nlohmann::json settings_json = nlohmann::json::object();
  for (const Argument& a : settings.args) settings_json[a.name] = format_value(a.value);
  return {{"approach", approach}, {"paper", paper},         {"chains", chains},       {"phases", ph},
          {"temperature", temperature}, {"planners", planners}, {"records", records}, {"settings", settings_json}};
}

}  // namespace ppi
