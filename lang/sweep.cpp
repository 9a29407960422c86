#include "lang/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "lang/ast_printer.hpp"

namespace ppi::lang {

using namespace ast;

std::string SweepCell::label() const {
  std::string out;
  for (const Value& v : values) out += fmt::format("{}{} = {}", out.empty() ? "" : ", ", v.axis, v.text);
  return out;
}

std::vector<std::string> SweepCell::overrides() const {
  std::vector<std::string> out;
  for (const Value& v : values)
    if (v.setting) out.push_back(v.assignment());
  return out;
}

std::string SweepCell::variant() const {
  std::string out;
  for (const Value& v : values)
    if (!v.variant.empty()) out += fmt::format("{}{}", out.empty() ? "" : ", ", v.variant);
  return out;
}

namespace {

void find_sweeps(const std::vector<Statement>& statements, std::vector<const SweepDecl*>& out) {
  for (const Statement& s : statements) {
    if (const auto* sw = s.as<SweepDecl>()) out.push_back(sw);
    if (const auto* inc = s.as<IncludeDecl>()) find_sweeps(inc->statements, out);
  }
}

/// Removes the sweep statement and applies `put` to the first statement (includes searched) that it
/// accepts; true when one did.
template <class F>
bool replace_statement(std::vector<Statement>& statements, F& put) {
  for (auto it = statements.begin(); it != statements.end(); ++it) {
    if (it->as<SweepDecl>()) continue;
    if (auto* inc = it->as<IncludeDecl>()) {
      if (replace_statement(inc->statements, put)) return true;
      continue;
    }
    if (put(*it)) return true;
  }
  return false;
}

void drop_sweeps(std::vector<Statement>& statements) {
  statements.erase(std::remove_if(statements.begin(), statements.end(), [](const Statement& s) { return s.as<SweepDecl>() != nullptr; }),
                   statements.end());
  for (Statement& s : statements)
    if (auto* inc = s.as<IncludeDecl>()) drop_sweeps(inc->statements);
}

/// A directory-name piece: letters, digits, '.' kept; every other run of characters one '_'.
std::string slug(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '.';
    if (keep)
      out += c;
    else if (!out.empty() && out.back() != '_')
      out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out.empty() ? "value" : out;
}

Diagnostic error_at(Span at, std::string message, std::vector<Note> notes = {}) {
  Diagnostic d;
  d.span = at;
  d.message = std::move(message);
  d.notes = std::move(notes);
  return d;
}

/// Value `i` of `axis`'s part of its cell's variant (SweepCell::Value::variant).
std::string variant_part(const SweepAxis& axis, std::size_t i) {
  if (axis.values.size() < 2 || axis.text() == "environment") return "";
  const std::string text = format_expr(axis.values[i]);
  if (axis.text() != "infer") return axis.text() + "=" + text;
  const Call* call = axis.values[i].as<Call>();
  if (!call) return text;
  const auto same = std::count_if(axis.values.begin(), axis.values.end(), [&](const Expr& e) {
    const Call* c = e.as<Call>();
    return c && c->callee.name == call->callee.name;
  });
  if (same < 2) return "";  // the approach is the column
  const auto paren = text.find('(');
  return paren == std::string::npos ? "defaults" : text.substr(paren + 1, text.size() - paren - 2);
}

/// The value as a call, or nullptr.
const Call* as_call(const Expr& e) { return e.as<Call>(); }

/// Puts `value` of statement axis `axis` into `spec`. Returns an error message when the value has
/// the wrong form for the axis.
std::optional<std::string> put_value(Spec& spec, const std::string& axis, const Expr& value) {
  const Span at = value.span();
  const Call* call = as_call(value);
  if (axis == "environment" || axis == "expert") {
    auto put = [&](Statement& s) {
      if (auto* e = s.as<EnvironmentDecl>(); e && axis == "environment") return e->value = value, true;
      if (auto* e = s.as<ExpertDecl>(); e && axis == "expert") return e->value = value, true;
      return false;
    };
    if (!replace_statement(spec.statements, put)) {
      const std::string name = axis == "expert" ? "demo" : "env";
      if (axis == "environment")
        spec.statements.push_back(Statement{EnvironmentDecl{at, Ident{at, name}, value}});
      else
        spec.statements.push_back(Statement{ExpertDecl{at, Ident{at, name}, value}});
    }
    return std::nullopt;
  }
  if (!call) return fmt::format("a value of sweep axis '{}' is a call such as {}", axis,
                                axis == "infer" ? "joint or joint(burnin = 200)" : axis == "plan" ? "pbvi(beliefs = 100)" : "ipomdp(truncation = 20)");
  if (axis == "world" || axis == "policy") {
    auto put = [&](Statement& s) {
      if (auto* w = s.as<WorldDecl>(); w && axis == "world") return w->prior = *call, true;
      if (auto* p = s.as<PolicyDecl>(); p && axis == "policy") return p->prior = *call, true;
      return false;
    };
    if (!replace_statement(spec.statements, put)) {
      if (axis == "world")
        spec.statements.push_back(Statement{WorldDecl{at, Ident{at, "M"}, *call}});
      else
        spec.statements.push_back(Statement{PolicyDecl{at, Ident{at, "pi"}, *call}});
    }
    return std::nullopt;
  }
  if (axis == "plan") {
    PlanDecl plan{at, {*call}};
    auto put = [&](Statement& s) { return s.as<PlanDecl>() ? (s.node = plan, true) : false; };
    if (!replace_statement(spec.statements, put)) spec.statements.push_back(Statement{plan});
    return std::nullopt;
  }
  // infer: the approach with its settings as named arguments.
  InferDecl infer{at, call->callee, std::nullopt};
  if (call->has_parens) {
    Block b{at, {}};
    for (const Arg& a : call->args) {
      if (a.kind == ArgKind::positional)
        return fmt::format("the settings of an approach in a sweep are named: {}(burnin = 200)", call->callee.name);
      b.settings.push_back(a);
    }
    infer.block = std::move(b);
  }
  auto put = [&](Statement& s) { return s.as<InferDecl>() ? (s.node = infer, true) : false; };
  if (!replace_statement(spec.statements, put)) spec.statements.push_back(Statement{infer});
  return std::nullopt;
}

}  // namespace

const SweepDecl* find_sweep(const Spec& spec) {
  std::vector<const SweepDecl*> all;
  find_sweeps(spec.statements, all);
  return all.empty() ? nullptr : all.front();
}

SweepExpansion expand_sweep(const Spec& spec) {
  SweepExpansion out;
  std::vector<const SweepDecl*> all;
  find_sweeps(spec.statements, all);
  if (all.empty()) return out;
  for (std::size_t i = 1; i < all.size(); ++i)
    out.diagnostics.push_back(error_at(all[i]->span, "a spec has one sweep statement (list every axis in it)",
                                       {{all[0]->span, "the first sweep is here"}}));
  const SweepDecl& sweep = *all.front();
  if (sweep.axes.empty())
    out.diagnostics.push_back(error_at(sweep.span, "a sweep needs at least one axis: sweep { environment = tiger, network; }"));

  std::map<std::string, Span> seen;
  std::size_t cells = 1;
  for (const SweepAxis& a : sweep.axes) {
    const std::string key = a.text();
    if (auto [it, fresh] = seen.emplace(key, a.key.span); !fresh)
      out.diagnostics.push_back(error_at(a.key.span, fmt::format("sweep axis '{}' is given twice", key), {{it->second, "first given here"}}));
    const bool statement = std::find(std::begin(kSweepStatementAxes), std::end(kSweepStatementAxes), a.key.name) != std::end(kSweepStatementAxes);
    if (!statement && !a.name) {
      std::vector<std::string_view> names(std::begin(kSweepStatementAxes), std::end(kSweepStatementAxes));
      const auto m = closest_match(a.key.name, names);
      out.diagnostics.push_back(error_at(
          a.key.span,
          m ? fmt::format("unknown sweep axis '{}'; did you mean '{}'?", a.key.name, *m)
            : fmt::format("unknown sweep axis '{}'", a.key.name),
          {{Span{}, "an axis is a statement (environment, expert, world, policy, infer, plan) or a setting BLOCK.NAME "
                    "as --set takes it (experiment.trials, infer.burnin, pbvi.beliefs)"}}));
    }
    cells *= a.values.size();
    if (cells > kMaxSweepCells) {
      out.diagnostics.push_back(error_at(sweep.span, fmt::format("this sweep has more than {} cells", kMaxSweepCells),
                                         {{Span{}, "split it into several sweeps (ppi report combines their directories)"}}));
      return out;
    }
  }
  if (!out.ok()) return out;

  // Every combination, the first axis slowest.
  std::vector<std::size_t> index(sweep.axes.size(), 0);
  Spec base = spec;
  drop_sweeps(base.statements);
  std::set<std::string> names;
  std::set<std::pair<std::size_t, std::size_t>> bad;  // (axis, value) reported already
  for (std::size_t c = 0; c < cells; ++c) {
    SweepCell cell;
    cell.spec = base;
    std::string name;
    for (std::size_t a = 0; a < sweep.axes.size(); ++a) {
      const SweepAxis& axis = sweep.axes[a];
      const Expr& v = axis.values[index[a]];
      const bool setting = axis.name.has_value();
      const bool varies = axis.values.size() > 1;
      cell.values.push_back({axis.text(), format_expr(v), v.span(), setting, varies, variant_part(axis, index[a])});
      if (varies) {  // an approach is named by itself, its settings only when it is on the axis twice
        const Call* approach = axis.key.name == "infer" && !setting ? v.as<Call>() : nullptr;
        const std::string& part = cell.values.back().variant;
        const std::string piece = approach ? approach->callee.name + (part.empty() || part == "defaults" ? "" : "_" + slug(part))
                                  : setting ? slug(axis.name->name) + "_" + slug(format_expr(v))
                                            : slug(format_expr(v));
        name += (name.empty() ? "" : "-") + piece;
      }
      if (!setting)
        if (auto problem = put_value(cell.spec, axis.key.name, v); problem && bad.insert({a, index[a]}).second)
          out.diagnostics.push_back(error_at(v.span(), *problem));
    }
    if (name.empty()) name = "cell";
    std::string unique = name;
    for (int k = 2; !names.insert(unique).second; ++k) unique = fmt::format("{}-{}", name, k);
    cell.name = unique;
    out.cells.push_back(std::move(cell));
    for (std::size_t a = sweep.axes.size(); a-- > 0;) {  // odometer
      if (++index[a] < sweep.axes[a].values.size()) break;
      index[a] = 0;
    }
  }
  if (!out.ok()) out.cells.clear();
  return out;
}

}  // namespace ppi::lang
