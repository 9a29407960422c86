// The reference of the registry in three forms: text (`ppi kernels`), JSON (`ppi kernels
// --json`) and markdown (`ppi kernels --markdown`, pasted into docs/language.md and compared with
// it by a test). All three are generated from the entries' signatures.
#include <fmt/format.h>

#include <algorithm>

#include "engine/registry.hpp"

namespace ppi {
namespace {

std::string_view param_type_id(ParamType t) {
  switch (t) {
    case ParamType::integer: return "integer";
    case ParamType::real: return "real";
    case ParamType::text: return "text";
    case ParamType::path: return "path";
    case ParamType::word: return "word";
    case ParamType::entry: return "entry";
    case ParamType::reference: return "reference";
    case ParamType::formula: return "formula";
  }
  return "?";
}

std::string_view source_id(KernelSource s) {
  switch (s) {
    case KernelSource::world_prior: return "world_prior";
    case KernelSource::policy_prior: return "policy_prior";
    case KernelSource::coupling: return "coupling";
    case KernelSource::named: return "named";
  }
  return "?";
}

std::string_view repeat_id(PhaseRepeat r) {
  switch (r) {
    case PhaseRepeat::pool: return "pool";
    case PhaseRepeat::sweeps: return "sweeps";
    case PhaseRepeat::per_sample: return "per_sample";
    case PhaseRepeat::fit: return "fit";
  }
  return "?";
}

std::string_view policy_use_id(PolicyUse p) {
  switch (p) {
    case PolicyUse::none: return "none";
    case PolicyUse::uniform: return "uniform";
    case PolicyUse::sampled: return "sampled";
  }
  return "?";
}

std::string default_text(const Param& p) {
  if (p.default_value) {
    const bool tilde = p.default_value->type == Value::Type::call && p.default_value->prior;
    return fmt::format("{}{}", tilde ? "~ " : "", format_value(*p.default_value));
  }
  if (p.required) return "";
  return fmt::format("the spec's {}", kind_name(p.kinds.empty() ? EntryKind::environment : p.kinds[0]));
}

bool selected(const Entry& e, const std::vector<std::string>& only) {
  return only.empty() || std::find(only.begin(), only.end(), e.name) != only.end();
}

std::string step_text(const StepTemplate& s) {
  std::string from;
  switch (s.source) {
    case KernelSource::world_prior: from = fmt::format("the world-model prior's `{}` kernel", s.role); break;
    case KernelSource::policy_prior: from = fmt::format("the policy prior's `{}` kernel", s.role); break;
    case KernelSource::coupling: from = fmt::format("the coupling's `{}` kernel", s.role); break;
    case KernelSource::named: from = fmt::format("`{}`", s.role); break;
  }
  std::string given;
  for (std::size_t i = 0; i < s.given.size(); ++i) given += fmt::format("{}{}", i ? ", " : "", notation(s.given[i]));
  return fmt::format("{} for {} | {}", from, notation(s.updates), given);
}

std::string phase_name(const PhaseTemplate& p) {
  switch (p.repeat) {
    case PhaseRepeat::pool: return "before the sweeps (a pool of samples)";
    case PhaseRepeat::sweeps: return "every sweep";
    case PhaseRepeat::per_sample: return "for every recorded sample";
    case PhaseRepeat::fit: return "fit";
  }
  return p.name;
}

/// A role's kernel as the reference prints it: `kernel`, or, where a parameter picks it, each
/// kernel with the word that picks it ("beam_world (sampler = beam), sample_world (sampler = weak_limit)").
std::string role_kernel_text(const Entry& e, const std::string& role, const std::string& kernel, std::string_view quote) {
  const auto pick = e.factor().kernel_picks.find(role);
  if (pick == e.factor().kernel_picks.end()) return fmt::format("{0}{1}{0}", quote, kernel);
  std::string out;
  for (const auto& [word, k] : pick->second.by_word)
    out += fmt::format("{0}{1}{2}{1} ({3} = {4})", out.empty() ? "" : ", ", quote, k, pick->second.param, word);
  return out;
}

std::string md_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else out += c;
  }
  return out;
}

}  // namespace

std::string registry_text(const Registry& registry, const std::vector<std::string>& only) {
  std::string out;
  for (EntryKind kind : kEntryKinds) {
    std::vector<const Entry*> es;
    for (const Entry* e : registry.entries(kind))
      if (selected(*e, only)) es.push_back(e);
    if (es.empty()) continue;
    if (!out.empty()) out += '\n';
    out += fmt::format("{}:\n", kind_plural(kind));
    for (const Entry* e : es) {
      out += fmt::format("  {}\n      {}{}\n", e->signature(), e->doc,
                         e->origin == "built-in" ? "" : fmt::format(" [from {}]", e->origin));
      for (const Param& p : e->params) {
        const std::string d = default_text(p);
        out += fmt::format("      {}: {}{}: {}\n", p.name, p.type_text(), p.required ? std::string(", required") : fmt::format(", default {}", d), p.doc);
      }
      for (const auto& [role, kernel] : e->factor().kernels) out += fmt::format("      kernel for {}: {}\n", role, role_kernel_text(*e, role, kernel, ""));
      if (!e->kernel().updates.empty()) out += fmt::format("      updates {} given {}\n", e->kernel().updates, e->kernel().given);
      if (kind == EntryKind::approach)
        for (const PhaseTemplate& ph : e->approach().phases)
          for (const StepTemplate& s : ph.steps) out += fmt::format("      {}: {}\n", phase_name(ph), step_text(s));
    }
  }
  return out;
}

std::string registry_markdown(const Registry& registry) {
  std::string out;
  out += "Generated by `ppi kernels --markdown` from the registry's signatures (engine/registry_builtins.cpp);\n"
         "a test fails when this section and the registry disagree. Types: a *whole number* is written\n"
         "without a fractional part (arithmetic is folded first: `2 * 250` is a whole number); *~ P prior*\n"
         "means the parameter may be drawn from a hyperprior (`alpha ~ gamma(1, 1)`) instead of fixed\n"
         "(`alpha = 1.5`); a *schedule* may be named (`scale = a`) or written in place.\n";
  for (EntryKind kind : kEntryKinds) {
    const auto es = registry.entries(kind);
    if (es.empty()) continue;
    std::string title(kind_plural(kind));
    title[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(title[0])));
    out += fmt::format("\n### {}\n", title);
    for (const Entry* e : es) {
      out += fmt::format("\n#### `{}` ({})\n\n{}.", e->name, kind_name(kind), e->doc);
      if (!e->details.empty()) out += fmt::format(" {}", e->details);
      out += "\n";
      if (!e->params.empty()) {
        out += "\n| parameter | type | default | meaning |\n|---|---|---|---|\n";
        for (const Param& p : e->params) {
          const std::string d = default_text(p);
          out += fmt::format("| `{}` | {} | {} | {} |\n", p.name, md_escape(p.type_text()),
                             p.required ? "required" : (p.default_value ? fmt::format("`{}`", md_escape(d)) : md_escape(d)), md_escape(p.doc));
        }
      }
      if (!e->factor().kernels.empty()) {
        out += "\nKernels:";
        bool first = true;
        for (const auto& [role, kernel] : e->factor().kernels) {
          out += fmt::format("{} {} → {}", first ? "" : ",", role, role_kernel_text(*e, role, kernel, "`"));
          first = false;
        }
        out += ".\n";
      }
      if (e->factor().uniform) out += "\nThe uniform policy prior (approach #1's assumption).\n";
      if (!e->kernel().updates.empty()) out += fmt::format("\nUpdates {} given {}.\n", e->kernel().updates, e->kernel().given);
      if (kind == EntryKind::approach) {
        out += fmt::format("\n{}; policy prior: {}. Program:\n\n", e->approach().paper, policy_use_id(e->approach().policy));
        for (const PhaseTemplate& ph : e->approach().phases)
          for (const StepTemplate& s : ph.steps) out += fmt::format("* {}: {}\n", phase_name(ph), md_escape(step_text(s)));
        if (!e->approach().records.empty()) out += fmt::format("\nRecords {}.\n", md_escape(e->approach().records));
      }
      if (!e->example.empty()) out += fmt::format("\n```ppl\n{}\n```\n", e->example);
    }
  }
  return out;
}

nlohmann::json registry_json(const Registry& registry, const std::vector<std::string>& only) {
  nlohmann::json list = nlohmann::json::array();
  for (EntryKind kind : kEntryKinds)
    for (const Entry* e : registry.entries(kind)) {
      if (!selected(*e, only)) continue;
      nlohmann::json params = nlohmann::json::array();
      for (const Param& p : e->params) {
        nlohmann::json j = {{"name", p.name},     {"type", param_type_id(p.type)}, {"type_text", p.type_text()},
                            {"required", p.required}, {"doc", p.doc}};
        if (p.default_value) j["default"] = default_text(p);
        if (p.default_is_declaration) j["default_is_declaration"] = true;
        if (!p.range_text().empty()) j["range"] = p.range_text();
        if (!p.choices.empty()) j["choices"] = p.choices;
        if (!p.priors.empty()) j["priors"] = p.priors;
        if (!p.variables.empty()) j["variables"] = p.variables;
        if (!p.kinds.empty()) {
          j["kinds"] = nlohmann::json::array();
          for (EntryKind k : p.kinds) j["kinds"].push_back(kind_id(k));
        }
        params.push_back(j);
      }
      nlohmann::json j = {{"kind", kind_id(kind)},       {"name", e->name},   {"doc", e->doc},
                          {"signature", e->signature()}, {"origin", e->origin}, {"params", params}};
      if (!e->details.empty()) j["details"] = e->details;
      if (!e->example.empty()) j["example"] = e->example;
      if (!e->factor().kernels.empty()) j["kernels"] = e->factor().kernels;
      for (const auto& [role, pick] : e->factor().kernel_picks) j["kernel_picks"][role] = {{"param", pick.param}, {"by_word", pick.by_word}};
      if (e->factor().uniform) j["uniform"] = true;
      if (!e->kernel().updates.empty()) j["updates"] = e->kernel().updates, j["given"] = e->kernel().given;
      if (kind == EntryKind::approach) {
        nlohmann::json phases = nlohmann::json::array();
        for (const PhaseTemplate& ph : e->approach().phases) {
          nlohmann::json steps = nlohmann::json::array();
          for (const StepTemplate& s : ph.steps) {
            nlohmann::json given = nlohmann::json::array();
            for (StepInput g : s.given) given.push_back(notation(g));
            steps.push_back({{"source", source_id(s.source)}, {"role", s.role}, {"updates", notation(s.updates)}, {"given", given}});
          }
          phases.push_back({{"name", ph.name}, {"repeat", repeat_id(ph.repeat)}, {"steps", steps}});
        }
        j["approach"] = {{"paper", e->approach().paper},
                         {"policy", policy_use_id(e->approach().policy)},
                         {"phases", phases},
                         {"records", e->approach().records}};
      }
      list.push_back(j);
    }
  return list;
}

}  // namespace ppi
