#include "engine/overrides.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>

#include "runtime/diagnostic.hpp"

namespace ppi {
namespace {

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

Value parse_value(const Param& p, const std::string& text, const Registry& registry, const std::string& key) {
  const auto bad = [&](const std::string& why) {
    return UsageError(fmt::format("--set {}={}: {} (expected {})", key, text, why, p.type_text()));
  };
  switch (p.type) {
    case ParamType::integer: {
      long long v = 0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
      if (r.ec != std::errc() || r.ptr != text.data() + text.size()) throw bad("not a whole number");
      if (!p.in_range(static_cast<double>(v))) throw bad("out of range");
      return Value::of_integer(v);
    }
    case ParamType::real:
    case ParamType::formula: {
      double v = 0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
      if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v)) throw bad("not a finite number");
      if (!p.in_range(v)) throw bad("out of range");
      return p.type == ParamType::formula ? Value::of_formula(Formula::constant(v)) : Value::of_real(v);
    }
    case ParamType::word:
      if (std::find(p.choices.begin(), p.choices.end(), text) == p.choices.end()) throw bad("not one of the choices");
      return Value::of_word(text);
    case ParamType::entry: {
      // NAME or NAME(ARG=VALUE, ...) with number or word arguments.
      const std::size_t open = text.find('(');
      const std::string name = trim(std::string_view(text).substr(0, open));
      for (EntryKind k : p.kinds) {
        const Entry* e = registry.find(k, name);
        if (!e) continue;
        std::vector<std::pair<std::string, Value>> args;
        if (open != std::string::npos) {
          if (text.back() != ')') throw bad("a call must end with ')'");
          std::string_view inner = std::string_view(text).substr(open + 1, text.size() - open - 2);
          while (!trim(inner).empty()) {
            const std::size_t comma = inner.find(',');
            const std::string_view part = inner.substr(0, comma);
            const std::size_t eq = part.find('=');
            if (eq == std::string_view::npos) throw bad("write the call's arguments as NAME=VALUE");
            const std::string an = trim(part.substr(0, eq)), av = trim(part.substr(eq + 1));
            const Param* ap = e->param(an);
            if (!ap) throw bad(fmt::format("{} has no parameter '{}'", name, an));
            args.emplace_back(an, parse_value(*ap, av, registry, key));
            if (comma == std::string_view::npos) break;
            inner.remove_prefix(comma + 1);
          }
        }
        return Value::of_call(complete_call(registry, k, name, std::move(args)));
      }
      throw bad("no such entry");
    }
    default:
      throw bad("this parameter cannot be set from the command line");
  }
}

}  // namespace

Override Override::parse(std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  Override o;
  o.key = trim(assignment.substr(0, eq));
  if (eq == std::string_view::npos || o.key.empty())
    throw UsageError(fmt::format("--set '{}': write BLOCK.NAME=VALUE, e.g. experiment.trials=2", assignment));
  o.value = trim(assignment.substr(eq + 1));
  const std::size_t dot = o.key.find('.');
  if (dot == std::string::npos)
    throw UsageError(fmt::format("--set {}: name the block too (experiment.{}, infer.{}, pbvi.{} ...)", o.key, o.key, o.key, o.key));
  o.block = o.key.substr(0, dot);
  o.name = o.key.substr(dot + 1);
  return o;
}

void set_setting(ResolvedCall& call, const Registry& registry, const Override& o) {
  const Entry* e = registry.find(call.kind, call.entry);
  const Param* p = e ? e->param(o.name) : nullptr;
  if (!p) {
    std::string names;
    if (e)
      for (const Param& q : e->params) names += (names.empty() ? "" : ", ") + q.name;
    throw UsageError(fmt::format("--set {}: {} has no setting '{}' (it has: {})", o.key, call.entry, o.name, names));
  }
  const Value v = parse_value(*p, o.value, registry, o.key);
  for (Argument& a : call.args)
    if (a.name == o.name) a.value = v, a.defaulted = false;
}

void validate_settings(const ResolvedCall& call, const Registry& registry, const std::string& key) {
  const Entry* e = registry.find(call.kind, call.entry);
  if (e && e->validate)
    for (const Problem& problem : e->validate(call)) throw UsageError(fmt::format("--set {}: {}", key, problem.message));
}

void assign_settings(SettingBlocks blocks, const Registry& registry, const std::vector<std::string>& assignments) {
  std::vector<std::pair<ResolvedCall*, std::string>> changed;
  for (const std::string& text : assignments) {
    const Override o = Override::parse(text);
    ResolvedCall* target = o.block == "experiment" ? &blocks.experiment
                           : o.block == "infer"    ? &blocks.infer
                           : o.block == "world"    ? blocks.world
                                                   : nullptr;
    for (ResolvedCall& planner : blocks.planners)
      if (!target && planner.entry == o.block) target = &planner;
    if (!target)
      throw UsageError(fmt::format("--set {}: '{}' is not a block of this spec (experiment, infer, world, or a planner of the plan chain)",
                                   o.key, o.block));
    set_setting(*target, registry, o);
    changed.emplace_back(target, text);
  }
  for (const auto& [call, key] : changed) validate_settings(*call, registry, key);
}

void apply_overrides(FactorGraph& graph, const Registry& registry, const std::vector<std::string>& assignments) {
  FactorGraph g = graph;
  // A coupling equal to the approach's default for the old settings is that default: it follows
  // the new settings (its tempering schedule spans the burn-in).
  const Entry* approach = registry.find(EntryKind::approach, g.inference.entry);
  const auto default_coupling = [&]() -> std::optional<ResolvedCall> {
    if (!approach || !approach->approach.default_coupling) return std::nullopt;
    return approach->approach.default_coupling(registry, g.inference);
  };
  GraphFactor* coupling = nullptr;
  for (GraphFactor& f : g.factors)
    if (f.role == FactorRole::coupling && f.entry) coupling = &f;
  const std::optional<ResolvedCall> old_default = coupling ? default_coupling() : std::nullopt;
  const bool was_default = old_default && *old_default == *coupling->entry;
  ResolvedCall* world = nullptr;
  for (GraphFactor& f : g.factors)
    if (f.role == FactorRole::world_prior && f.entry) world = &*f.entry;
  assign_settings({g.experiment, g.inference, g.planners, world}, registry, assignments);
  if (was_default)
    if (std::optional<ResolvedCall> now = default_coupling()) {
      coupling->entry = *now;
      if (const Argument* a = now->find("scale")) coupling->scale = a->value;
    }
  graph = std::move(g);
}

void apply_override(FactorGraph& graph, const Registry& registry, std::string_view assignment) {
  apply_overrides(graph, registry, {std::string(assignment)});
}

}  // namespace ppi
