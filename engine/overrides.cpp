#include "engine/overrides.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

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
    case ParamType::entry:
      for (EntryKind k : p.kinds)
        if (registry.find(k, text)) return Value::of_call(complete_call(registry, k, text));
      throw bad("no such entry");
    default:
      throw bad("this parameter cannot be set from the command line");
  }
}

void set_in(ResolvedCall& call, const Registry& registry, const std::string& name, const std::string& text, const std::string& key) {
  const Entry* e = registry.find(call.kind, call.entry);
  const Param* p = e ? e->param(name) : nullptr;
  if (!p) {
    std::string names;
    if (e)
      for (const Param& q : e->params) names += (names.empty() ? "" : ", ") + q.name;
    throw UsageError(fmt::format("--set {}: {} has no setting '{}' (it has: {})", key, call.entry, name, names));
  }
  const Value v = parse_value(*p, text, registry, key);
  for (Argument& a : call.args)
    if (a.name == name) a.value = v, a.defaulted = false;
  if (e->validate)
    for (const Problem& problem : e->validate(call))
      throw UsageError(fmt::format("--set {}={}: {}", key, text, problem.message));
}

}  // namespace

void apply_override(FactorGraph& graph, const Registry& registry, std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  const std::string key = trim(assignment.substr(0, eq));
  if (eq == std::string_view::npos || key.empty())
    throw UsageError(fmt::format("--set '{}': write BLOCK.NAME=VALUE, e.g. experiment.trials=2", assignment));
  const std::string value = trim(assignment.substr(eq + 1));
  const std::size_t dot = key.find('.');
  if (dot == std::string::npos)
    throw UsageError(fmt::format("--set {}: name the block too (experiment.{}, infer.{}, pbvi.{} ...)", key, key, key, key));
  const std::string block = key.substr(0, dot), name = key.substr(dot + 1);
  if (block == "experiment") return set_in(graph.experiment, registry, name, value, key);
  if (block == "infer") return set_in(graph.inference, registry, name, value, key);
  for (ResolvedCall& planner : graph.planners)
    if (planner.entry == block) return set_in(planner, registry, name, value, key);
  throw UsageError(fmt::format("--set {}: '{}' is not a block of this spec (experiment, infer, or a planner of the plan chain)", key, block));
}

}  // namespace ppi
