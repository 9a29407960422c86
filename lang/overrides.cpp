#include "lang/overrides.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "lang/parser.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi::lang {
namespace {

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

/// A formula setting written as an expression (`0.5 * n / N`), parsed and checked by the spec
/// language's own rules; its errors point into the text with a caret.
Value formula_setting(const Param& p, const std::string& text, const Registry& registry, const std::string& shown) {
  SourceManager sources;
  const FileId file = sources.add_file(shown, text);
  std::vector<Diagnostic> diagnostics;
  std::optional<Value> v;
  if (const auto e = parse_expression(sources, file, diagnostics))
    v = check_setting(*e, p, shown.substr(shown.find_last_of(". ") + 1), sources, registry, diagnostics);
  if (v && error_count(diagnostics) == 0) return *v;
  const auto first = std::find_if(diagnostics.begin(), diagnostics.end(),
                                  [](const Diagnostic& d) { return d.severity == Severity::error; });
  std::string message = fmt::format("{}={}: ", shown, text);
  message += first == diagnostics.end() ? fmt::format("not an expression (expected {})", p.type_text()) : first->message;
  if (first != diagnostics.end() && first->span.valid()) {
    const SourcePos pos = sources.position(first->span);
    message += fmt::format("\n  {}\n  {}^", text, std::string(static_cast<std::size_t>(std::max(pos.col - 1, 0)), ' '));
  }
  throw UsageError(message);
}

}  // namespace

Value parse_setting(const Param& p, const std::string& text, const Registry& registry, const std::string& shown) {
  const auto bad = [&](const std::string& why) {
    return UsageError(fmt::format("{}={}: {} (expected {})", shown, text, why, p.type_text()));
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
      const bool whole = r.ec == std::errc() && r.ptr == text.data() + text.size();
      if (!whole && p.type == ParamType::formula) return formula_setting(p, text, registry, shown);
      if (!whole || !std::isfinite(v)) throw bad("not a finite number");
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
            args.emplace_back(an, parse_setting(*ap, av, registry, shown));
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
  const Value v = parse_setting(*p, o.value, registry, "--set " + o.key);
  for (Argument& a : call.args)
    if (a.name == o.name) a.value = v, a.defaulted = false;
}

namespace {

/// The call's cross-parameter checks; ppi::UsageError naming `key` on the first problem.
void validate_settings(const ResolvedCall& call, const Registry& registry, const std::string& key) {
  const Entry* e = registry.find(call.kind, call.entry);
  if (e && e->validate)
    for (const Problem& problem : e->validate(call)) throw UsageError(fmt::format("--set {}: {}", key, problem.message));
}

/// The call that `o.block` names in the spec; ppi::UsageError when it names none.
ResolvedCall& block_of(CheckedSpec& s, const Override& o) {
  if (o.block == "experiment") return s.experiment.value;
  if (o.block == "infer") return s.infer.value;
  if (o.block == "world") return s.world.value;
  for (ResolvedCall& planner : s.planners)
    if (planner.entry == o.block) return planner;
  throw UsageError(fmt::format("--set {}: '{}' is not a block of this spec (experiment, infer, world, or a planner of the plan chain)",
                               o.key, o.block));
}

}  // namespace

void apply_overrides(CheckedSpec& spec, const Registry& registry, const std::vector<std::string>& assignments) {
  CheckedSpec s = spec;
  std::vector<std::pair<ResolvedCall*, std::string>> changed;
  for (const std::string& text : assignments) {
    const Override o = Override::parse(text);
    ResolvedCall& target = block_of(s, o);
    set_setting(target, registry, o);
    changed.emplace_back(&target, text);
  }
  for (const auto& [call, key] : changed) validate_settings(*call, registry, key);
  // The default coupling depends on the approach's settings (its schedule spans the burn-in).
  const Entry* approach = registry.find(EntryKind::approach, s.infer.value.entry);
  if (s.coupling && s.coupling->defaulted && approach && approach->approach().default_coupling)
    if (auto c = approach->approach().default_coupling(registry, s.infer.value)) s.coupling->value = std::move(*c);
  spec = std::move(s);
}

}  // namespace ppi::lang
