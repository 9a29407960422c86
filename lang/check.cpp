#include "lang/check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "lang/check_errors.hpp"

namespace ppi::lang {

const CheckedSchedule* CheckedSpec::schedule(std::string_view name) const {
  for (const CheckedSchedule& s : schedules)
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<std::string> CheckedSpec::defaulted() const {
  std::vector<std::string> out;
  if (environment.defaulted) out.emplace_back("environment");
  if (expert.defaulted) out.emplace_back("expert");
  if (world.defaulted) out.emplace_back("world");
  if (policy && policy->defaulted) out.emplace_back("policy");
  if (coupling && coupling->defaulted) out.emplace_back("couple");
  if (infer.defaulted) out.emplace_back("infer");
  if (planners_defaulted) out.emplace_back("plan");
  if (experiment.defaulted) out.emplace_back("experiment");
  return out;
}

namespace {

using namespace ast;
namespace err = errors;

// Default names of the statements a spec leaves out.
constexpr std::string_view kDefaultEnvironmentEntry = "tiger";
constexpr std::string_view kDefaultWorldName = "M";
constexpr std::string_view kDefaultWorldEntry = "ipomdp";
constexpr std::string_view kDefaultPolicyName = "pi";
constexpr std::string_view kDefaultCouplingName = "f";
constexpr std::string_view kDefaultExpertName = "demo";
constexpr std::string_view kDefaultExpertEntry = "optimal";
constexpr std::string_view kNoExpertEntry = "none";
constexpr std::string_view kDefaultApproach = "joint";
constexpr std::string_view kDefaultPlanner = "pbvi";
constexpr std::string_view kExperimentEntry = "experiment";

/// The statements of which a spec has at most one, by the index of Statement's alternative.
std::optional<std::string_view> singleton_what(const Statement& s) {
  switch (s.node.index()) {
    case 0: return "environment";
    case 1: return "expert";
    case 2: return "world-model prior";
    case 3: return "policy prior";
    case 4: return "coupling";
    case 6: return "infer statement";
    case 7: return "plan statement";
    case 8: return "experiment block";
    default: return std::nullopt;
  }
}

/// The name a statement declares ("" for infer, plan, experiment and include).
std::string declared_name(const Statement& s) {
  return std::visit(overloaded{[](const EnvironmentDecl& d) { return d.name.name; }, [](const ExpertDecl& d) { return d.name.name; },
                               [](const WorldDecl& d) { return d.name.name; }, [](const PolicyDecl& d) { return d.name.name; },
                               [](const CoupleDecl& d) { return d.name.name; }, [](const ScheduleDecl& d) { return d.name.name; },
                               [](const auto&) { return std::string(); }},
                    s.node);
}

struct Decl {
  EntryKind kind = EntryKind::environment;
  std::string name;
  Span name_span;
  Span value_span;  ///< where the declared value starts (the callee of a prior)
  std::size_t order = 0;
  bool used = false;
};

std::string quote_for_message(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
      continue;
    }
    out += c;
  }
  out += '"';
  return out;
}

std::string describe(const Expr& e) {
  return std::visit(overloaded{[](const Number& n) { return fmt::format("the number {}", n.text); },
                               [](const String& s) { return fmt::format("the string {}", quote_for_message(s.value)); },
                               [](const Call& c) {
                                 return c.has_parens ? fmt::format("a call of '{}'", c.callee.name)
                                                     : fmt::format("the name '{}'", c.callee.name);
                               },
                               [](const Negate&) { return std::string("an arithmetic expression"); },
                               [](const Binary&) { return std::string("an arithmetic expression"); }},
                    e.node);
}

class Checker {
 public:
  Checker(const SourceManager& sources, const Registry& registry, const CheckOptions& options)
      : sources_(sources), registry_(registry), options_(options) {}

  CheckResult run(const Spec& spec);

  /// One setting's value outside a spec, checked as the spec's own value is; see check_setting.
  std::optional<Value> setting(const Param& p, const Expr& e, const std::string& what, std::vector<Diagnostic>& diagnostics) {
    auto v = check_expr(p, e, what);
    diagnostics.insert(diagnostics.end(), diags_.begin(), diags_.end());
    diags_.clear();
    return v;
  }

 private:
  void report(Diagnostic d) { diags_.push_back(std::move(d)); }

  /// The expert call in `call` (itself, or an expert it wraps) that plans in the world's table.
  const ResolvedCall* expert_planning_in_table(const ResolvedCall& call) const {
    const Entry* e = registry_.find(EntryKind::expert, call.entry);
    if (call.kind == EntryKind::expert && e && e->expert().plans_in_model) return &call;
    for (const Argument& a : call.args)
      if (a.value.type == Value::Type::call && a.value.call && a.value.call->kind == EntryKind::expert)
        if (const ResolvedCall* inner = expert_planning_in_table(*a.value.call)) return inner;
    return nullptr;
  }

  // ---- declarations ----
  const Decl* find_decl(std::string_view name) const {
    const auto it = decls_.find(std::string(name));
    return it == decls_.end() ? nullptr : &it->second;
  }
  Decl* find_decl(std::string_view name) {
    const auto it = decls_.find(std::string(name));
    return it == decls_.end() ? nullptr : &it->second;
  }
  std::vector<std::string_view> decl_names(EntryKind kind) const {
    std::vector<std::string_view> out;
    for (const auto& [name, d] : decls_)
      if (d.kind == kind) out.push_back(name);
    return out;
  }
  void declare(EntryKind kind, const Ident& name, Span value_span, std::size_t order) {
    if (const Decl* first = find_decl(name.name)) {
      report(err::duplicate_declaration(name.span, name.name, first->name_span));
      return;
    }
    decls_[name.name] = Decl{kind, name.name, name.span, value_span, order, false};
  }

  // ---- values ----
  std::optional<ResolvedCall> resolve_call(const Call& c, const std::vector<EntryKind>& kinds);
  std::optional<ResolvedCall> resolve_expr(const Expr& e, const std::vector<EntryKind>& kinds, const std::string& what);
  std::optional<ResolvedCall> bind(const Entry& entry, const std::vector<Arg>& args, Span call_span, const std::string& owner);
  std::optional<Value> check_value(const Param& p, const Arg& arg, const std::string& what);
  std::optional<Value> check_expr(const Param& p, const Expr& e, const std::string& what);
  std::optional<Value> number_value(const Param& p, const Expr& e, const std::string& what);
  std::optional<Value> finish_number(const Param& p, double v, Span at, const std::string& what);
  std::optional<Value> reference_value(const Decl& d, const Call& c);
  std::optional<Formula> fold(const Expr& e, const Param& p, const std::string& what);
  Value default_of(const Param& p);
  std::string expected_text(const Param& p) const;
  std::string protocol_note() const;

  // ---- statements ----
  void statement(const Statement& st);
  void finish();

  const SourceManager& sources_;
  const Registry& registry_;
  const CheckOptions& options_;
  std::vector<Diagnostic> diags_;
  std::map<std::string, Decl> decls_;
  std::size_t current_order_ = 0;
  std::string current_decl_;  ///< the declaration whose value is being checked ("" outside one)
  std::string environment_name_;

  // Results of pass 2.
  CheckedSpec out_;
  bool have_environment_ = false, have_expert_ = false, have_world_ = false, have_infer_ = false,
       have_experiment_ = false, have_plan_ = false;
  bool environment_declared_ = false, expert_declared_ = false, world_declared_ = false, policy_declared_ = false,
       coupling_declared_ = false, infer_declared_ = false;
  Span world_at_, policy_at_, coupling_at_, infer_at_, expert_at_;
  std::set<const Statement*> skipped_;
};

Value Checker::default_of(const Param& p) {
  if (p.default_is_declaration) {
    const EntryKind kind = p.kinds.empty() ? EntryKind::environment : p.kinds[0];
    if (kind == EntryKind::environment) {
      if (Decl* d = find_decl(environment_name_)) d->used = true;
      return Value::of_reference(kind, environment_name_);
    }
    const auto names = decl_names(kind);
    return Value::of_reference(kind, names.empty() ? std::string() : std::string(names.front()));
  }
  const Value& v = *p.default_value;
  if (v.type != Value::Type::call || !v.call) return v;
  std::vector<std::pair<std::string, Value>> args;
  for (const Argument& a : v.call->args) args.emplace_back(a.name, a.value);
  return Value::of_call(complete_call(registry_, v.call->kind, v.call->entry, std::move(args)), v.prior);
}

std::string Checker::expected_text(const Param& p) const {
  switch (p.type) {
    case ParamType::integer: return p.kinds.empty() ? "a whole number" : "a whole number or a schedule";
    case ParamType::real: return p.kinds.empty() ? "a number" : "a number or a schedule";
    case ParamType::text:
    case ParamType::path: return "a string";
    case ParamType::word: {
      std::string out = "one of ";
      for (std::size_t i = 0; i < p.choices.size(); ++i) out += fmt::format("{}{}", i ? ", " : "", p.choices[i]);
      return out;
    }
    case ParamType::entry: return err::with_article(kind_name(p.kinds.empty() ? EntryKind::environment : p.kinds[0]));
    case ParamType::reference:
      return fmt::format("the name of {}", err::with_article(kind_name(p.kinds.empty() ? EntryKind::environment : p.kinds[0])));
    case ParamType::formula: return "an expression";
  }
  return "a value";
}

std::string Checker::protocol_note() const {
  // Where the protocol variables may be used, from the signatures that declare formulas.
  std::string uses;
  for (const Entry* e : registry_.all())
    for (const Param& p : e->params) {
      if (p.type != ParamType::formula || p.variables.empty()) continue;
      std::string vars;
      for (std::size_t i = 0; i < p.variables.size(); ++i) vars += fmt::format("{}{}", i ? " and " : "", p.variables[i]);
      uses += fmt::format("{}{} of {} may use {}", uses.empty() ? "" : "; ", p.name, e->name, vars);
    }
  return fmt::format("n (the experience so far) and N (the iterations) exist only in the protocol: {}", uses);
}

std::optional<ResolvedCall> Checker::resolve_call(const Call& c, const std::vector<EntryKind>& kinds) {
  const std::string& name = c.callee.name;
  const Entry* e = nullptr;
  for (EntryKind k : kinds)
    if ((e = registry_.find(k, name))) break;
  if (!e) {
    const std::string expected = err::with_article(kind_name(kinds.front()));
    if (const Decl* d = find_decl(name)) {
      if (d->name == current_decl_)
        report(err::self_reference(c.callee.span, kind_name(d->kind), name));
      else
        report(err::wrong_kind(c.callee.span, name, fmt::format("the {} declared in this spec", kind_name(d->kind)), expected));
      return std::nullopt;
    }
    const auto others = registry_.find_any(name);
    if (!others.empty()) {
      report(err::wrong_kind(c.callee.span, name, err::with_article(kind_name(others.front()->kind)), expected));
      return std::nullopt;
    }
    std::vector<std::string_view> candidates;
    for (EntryKind k : kinds)
      for (std::string_view n : registry_.names(k)) candidates.push_back(n);
    report(err::unknown_entry(c.callee.span, kinds.front(), name, closest_match(name, candidates), candidates));
    return std::nullopt;
  }
  return bind(*e, c.args, c.span, name);
}

std::optional<ResolvedCall> Checker::resolve_expr(const Expr& e, const std::vector<EntryKind>& kinds, const std::string& what) {
  if (const Call* c = e.as<Call>()) return resolve_call(*c, kinds);
  report(err::expected_type(e.span(), what, err::with_article(kind_name(kinds.front())), describe(e)));
  return std::nullopt;
}

std::optional<ResolvedCall> Checker::bind(const Entry& entry, const std::vector<Arg>& args, Span call_span, const std::string& owner) {
  bool ok = true;
  const std::size_t n = entry.params.size();
  std::vector<const Arg*> bound(n, nullptr);
  std::size_t pos = 0, positional = 0;
  for (const Arg& a : args) positional += a.kind == ArgKind::positional ? 1 : 0;
  bool extra_reported = false;
  std::vector<std::string_view> param_names;
  for (const Param& p : entry.params) param_names.push_back(p.name);
  for (const Arg& a : args) {
    if (a.kind == ArgKind::positional) {
      if (pos < n) {
        bound[pos] = &a;
      } else if (!extra_reported) {
        report(err::too_many_arguments(a.span, owner, n, positional));
        extra_reported = true;
        ok = false;
      }
      ++pos;
      continue;
    }
    const auto it = std::find(param_names.begin(), param_names.end(), std::string_view(a.name.name));
    if (it == param_names.end()) {
      report(err::unknown_parameter(a.name.span, owner, a.name.name, closest_match(a.name.name, param_names), param_names));
      ok = false;
      continue;
    }
    const auto j = static_cast<std::size_t>(it - param_names.begin());
    if (bound[j]) {
      report(err::given_twice(a.name.span, owner, a.name.name, bound[j]->span));
      ok = false;
      continue;
    }
    bound[j] = &a;
  }
  ResolvedCall rc;
  rc.kind = entry.kind;
  rc.entry = entry.name;
  for (std::size_t j = 0; j < n; ++j) {
    const Param& p = entry.params[j];
    if (bound[j]) {
      auto v = check_value(p, *bound[j], fmt::format("'{}' of {}", p.name, owner));
      if (!v) {
        ok = false;
        continue;
      }
      rc.args.push_back({p.name, std::move(*v), false});
    } else if (p.required) {
      report(err::missing_argument(call_span, owner, p));
      ok = false;
    } else {
      rc.args.push_back({p.name, default_of(p), true});
    }
  }
  if (!ok) return std::nullopt;
  if (entry.validate) {
    const auto problems = entry.validate(rc);
    for (const Problem& pr : problems) {
      Span at = call_span;
      for (std::size_t j = 0; j < n; ++j)
        if (bound[j] && entry.params[j].name == pr.param) at = bound[j]->span;
      report(err::setting_problem(at, pr.message));
    }
    if (!problems.empty()) return std::nullopt;
  }
  return rc;
}

std::optional<Value> Checker::check_value(const Param& p, const Arg& arg, const std::string& what) {
  if (arg.kind != ArgKind::prior) return check_expr(p, arg.value, what);
  const Call* c = arg.value.as<Call>();
  if (p.priors.empty() || !c) {
    report(err::prior_not_allowed(arg.value.span(), what, p.name));
    return std::nullopt;
  }
  auto rc = resolve_call(*c, {EntryKind::hyperprior});
  if (!rc) return std::nullopt;
  if (std::find(p.priors.begin(), p.priors.end(), rc->entry) == p.priors.end()) {
    report(err::wrong_prior(c->callee.span, what, rc->entry, p.priors));
    return std::nullopt;
  }
  // A hyperprior's `value` (fixed(v)) is the parameter's own value: the parameter's range applies.
  if (const Argument* v = rc->find("value"); v && v->value.is_number() && (p.type == ParamType::integer || p.type == ParamType::real)) {
    if (!finish_number(p, v->value.number(), c->span, what)) return std::nullopt;
  }
  return Value::of_call(std::move(*rc), true);
}

std::optional<Value> Checker::reference_value(const Decl& d, const Call& c) {
  if (d.name == current_decl_) {
    report(err::self_reference(c.callee.span, kind_name(d.kind), d.name));
    return std::nullopt;
  }
  if (c.has_parens || !c.args.empty()) {
    report(err::reference_with_arguments(c.span, d.name, kind_name(d.kind)));
    return std::nullopt;
  }
  if (d.kind == EntryKind::schedule && d.order >= current_order_) {
    report(err::schedule_before_declaration(c.callee.span, d.name, d.name_span));
    return std::nullopt;
  }
  if (Decl* m = find_decl(d.name)) m->used = true;
  return Value::of_reference(d.kind, d.name);
}

std::optional<Value> Checker::check_expr(const Param& p, const Expr& e, const std::string& what) {
  const Call* c = e.as<Call>();
  switch (p.type) {
    case ParamType::integer:
    case ParamType::real: return number_value(p, e, what);
    case ParamType::text:
    case ParamType::path: {
      const String* s = e.as<String>();
      if (!s) {
        report(err::expected_type(e.span(), what, "a string", describe(e)));
        return std::nullopt;
      }
      Value v = Value::of_text(s->value);
      if (p.type == ParamType::path) {
        const auto found = sources_.resolve(s->span.file, s->value, options_.search_path);
        if (!found) {
          std::vector<std::string> looked;
          const std::string dir = std::filesystem::path(sources_.name(s->span.file)).parent_path().string();
          looked.push_back(dir.empty() ? std::string("./") : fmt::format("{}/", dir));
          for (const auto& d : options_.search_path) looked.push_back(d.string());
          report(err::file_not_found(s->span, "file", s->value, looked));
          return std::nullopt;
        }
        v.path = found->string();
      }
      return v;
    }
    case ParamType::word: {
      if (!c || c->has_parens || !c->args.empty()) {
        report(err::expected_type(e.span(), what, expected_text(p), describe(e)));
        return std::nullopt;
      }
      if (std::find(p.choices.begin(), p.choices.end(), c->callee.name) != p.choices.end()) return Value::of_word(c->callee.name);
      std::vector<std::string_view> choices(p.choices.begin(), p.choices.end());
      report(err::not_a_choice(c->span, what, c->callee.name, p.choices, closest_match(c->callee.name, choices)));
      return std::nullopt;
    }
    case ParamType::entry: {
      if (!c) {
        report(err::expected_type(e.span(), what, expected_text(p), describe(e)));
        return std::nullopt;
      }
      if (const Decl* d = find_decl(c->callee.name)) {
        if (std::find(p.kinds.begin(), p.kinds.end(), d->kind) != p.kinds.end()) return reference_value(*d, *c);
        report(err::wrong_kind(c->callee.span, c->callee.name, fmt::format("the {} declared in this spec", kind_name(d->kind)),
                               expected_text(p)));
        return std::nullopt;
      }
      auto rc = resolve_call(*c, p.kinds);
      if (!rc) return std::nullopt;
      return Value::of_call(std::move(*rc));
    }
    case ParamType::reference: {
      const EntryKind kind = p.kinds.empty() ? EntryKind::environment : p.kinds[0];
      if (!c || c->has_parens || !c->args.empty()) {
        if (c) {
          if (const Decl* d = find_decl(c->callee.name); d && d->kind == kind) return reference_value(*d, *c);
        }
        report(err::expected_type(e.span(), what, expected_text(p), describe(e)));
        return std::nullopt;
      }
      const std::string& name = c->callee.name;
      if (kind == EntryKind::environment && !environment_declared_ && name == environment_name_)
        return Value::of_reference(kind, name);  // the default environment
      const Decl* d = find_decl(name);
      if (!d) {
        auto names = decl_names(kind);
        if (kind == EntryKind::environment && !environment_declared_) names.push_back(environment_name_);
        report(err::undeclared(c->span, name, kind_name(kind), closest_match(name, names), names));
        return std::nullopt;
      }
      if (d->kind != kind) {
        report(err::wrong_kind(c->span, name, fmt::format("the {} declared in this spec", kind_name(d->kind)),
                               err::with_article(kind_name(kind))));
        return std::nullopt;
      }
      return reference_value(*d, *c);
    }
    case ParamType::formula: {
      if (e.as<String>()) {
        report(err::expected_type(e.span(), what, expected_text(p), describe(e)));
        return std::nullopt;
      }
      auto f = fold(e, p, what);
      if (!f) return std::nullopt;
      if (f->is_constant() && !p.in_range(f->value)) {
        report(err::out_of_range(e.span(), what, p, f->value));
        return std::nullopt;
      }
      return Value::of_formula(std::move(*f));
    }
  }
  return std::nullopt;
}

std::optional<Value> Checker::number_value(const Param& p, const Expr& e, const std::string& what) {
  if (e.as<String>()) {
    report(err::expected_type(e.span(), what, expected_text(p), describe(e)));
    return std::nullopt;
  }
  if (const Call* c = e.as<Call>()) {
    const std::string& name = c->callee.name;
    if (const Decl* d = find_decl(name)) {
      if (std::find(p.kinds.begin(), p.kinds.end(), d->kind) != p.kinds.end()) return reference_value(*d, *c);
      report(err::expected_type(c->span, what, expected_text(p), fmt::format("the {} '{}'", kind_name(d->kind), name)));
      return std::nullopt;
    }
    for (EntryKind k : p.kinds)
      if (registry_.find(k, name)) {
        auto rc = resolve_call(*c, p.kinds);
        if (!rc) return std::nullopt;
        return Value::of_call(std::move(*rc));
      }
    const bool variable = name == "n" || name == "N";
    if (!variable) {
      if (const auto others = registry_.find_any(name); !others.empty()) {
        report(err::expected_type(c->span, what, expected_text(p), fmt::format("the {} '{}'", kind_name(others.front()->kind), name)));
        return std::nullopt;
      }
      if (c->has_parens) {
        if (!p.kinds.empty()) {
          resolve_call(*c, p.kinds);  // reports the unknown entry, with "did you mean"
          return std::nullopt;
        }
        report(err::expected_type(c->span, what, expected_text(p), describe(e)));
        return std::nullopt;
      }
    }
  }
  auto f = fold(e, p, what);
  if (!f) return std::nullopt;
  return finish_number(p, f->value, e.span(), what);
}

std::optional<Value> Checker::finish_number(const Param& p, double v, Span at, const std::string& what) {
  if (p.type == ParamType::integer) {
    if (std::floor(v) != v) {
      report(err::not_whole(at, what, v));
      return std::nullopt;
    }
    if (!p.in_range(v) || std::fabs(v) > 9e15) {
      report(err::out_of_range(at, what, p, v));
      return std::nullopt;
    }
    return Value::of_integer(static_cast<long long>(v));
  }
  if (!p.in_range(v)) {
    report(err::out_of_range(at, what, p, v));
    return std::nullopt;
  }
  return Value::of_real(v);
}

std::optional<Formula> Checker::fold(const Expr& e, const Param& p, const std::string& what) {
  return std::visit(
      overloaded{
          [&](const Number& n) -> std::optional<Formula> { return Formula::constant(n.value); },
          [&](const String&) -> std::optional<Formula> {
            report(err::not_arithmetic(e.span(), "a string"));
            return std::nullopt;
          },
          [&](const Call& c) -> std::optional<Formula> {
            const std::string& name = c.callee.name;
            if (c.has_parens || !c.args.empty()) {
              report(err::not_arithmetic(c.span, fmt::format("a call of '{}'", name)));
              return std::nullopt;
            }
            if (std::find(p.variables.begin(), p.variables.end(), name) != p.variables.end()) return Formula::var(name);
            if (name == "n" || name == "N") {
              report(err::protocol_variable(c.span, name, what, protocol_note()));
              return std::nullopt;
            }
            if (const Decl* d = find_decl(name)) {
              report(err::not_arithmetic(c.span, fmt::format("the {} '{}'", kind_name(d->kind), name)));
              return std::nullopt;
            }
            if (const auto others = registry_.find_any(name); !others.empty()) {
              report(err::not_arithmetic(c.span, fmt::format("the {} '{}'", kind_name(others.front()->kind), name)));
              return std::nullopt;
            }
            std::vector<std::string_view> candidates(p.variables.begin(), p.variables.end());
            for (EntryKind k : p.kinds)
              for (std::string_view n : decl_names(k)) candidates.push_back(n);
            report(err::unknown_name(c.span, name, expected_text(p), closest_match(name, candidates)));
            return std::nullopt;
          },
          [&](const Negate& n) -> std::optional<Formula> {
            auto o = fold(*n.operand, p, what);
            if (!o) return std::nullopt;
            if (o->is_constant()) return Formula::constant(-o->value);
            return Formula::apply(Formula::Op::neg, {std::move(*o)});
          },
          [&](const Binary& b) -> std::optional<Formula> {
            auto l = fold(*b.lhs, p, what);
            auto r = fold(*b.rhs, p, what);
            if (!l || !r) return std::nullopt;
            Formula::Op op = Formula::Op::add;
            switch (b.op) {
              case BinaryOp::add: op = Formula::Op::add; break;
              case BinaryOp::sub: op = Formula::Op::sub; break;
              case BinaryOp::mul: op = Formula::Op::mul; break;
              case BinaryOp::div: op = Formula::Op::div; break;
              case BinaryOp::pow: op = Formula::Op::pow; break;
            }
            if (op == Formula::Op::div && r->is_constant() && r->value == 0) {
              report(err::division_by_zero(b.span));
              return std::nullopt;
            }
            Formula f = Formula::apply(op, {std::move(*l), std::move(*r)});
            if (f.operands[0].is_constant() && f.operands[1].is_constant()) {
              const double v = f.evaluate({});
              if (!std::isfinite(v)) {
                report(err::not_finite(b.span));
                return std::nullopt;
              }
              return Formula::constant(v);
            }
            return f;
          }},
      e.node);
}

void Checker::statement(const Statement& st) {
  std::visit(
      overloaded{
          [&](const EnvironmentDecl& d) {
            if (auto rc = resolve_expr(d.value, {EntryKind::environment}, fmt::format("the value of environment '{}'", d.name.name))) {
              out_.environment = {d.name.name, std::move(*rc), d.span, false};
              have_environment_ = true;
            }
          },
          [&](const ExpertDecl& d) {
            if (auto rc = resolve_expr(d.value, {EntryKind::expert}, fmt::format("the value of expert '{}'", d.name.name))) {
              out_.expert = {d.name.name, std::move(*rc), d.span, false};
              have_expert_ = true;
            }
          },
          [&](const WorldDecl& d) {
            if (auto rc = resolve_call(d.prior, {EntryKind::world_prior})) {
              out_.world = {d.name.name, std::move(*rc), d.span, false};
              have_world_ = true;
            }
          },
          [&](const PolicyDecl& d) {
            if (auto rc = resolve_call(d.prior, {EntryKind::policy_prior})) out_.policy = CheckedDecl{d.name.name, std::move(*rc), d.span, false};
          },
          [&](const CoupleDecl& d) {
            bool ok = true;
            // The coupled policy prior.
            if (const Decl* p = find_decl(d.policy.name)) {
              if (p->kind != EntryKind::policy_prior) {
                report(err::wrong_kind(d.policy.span, d.policy.name, fmt::format("the {} declared in this spec", kind_name(p->kind)),
                                       "a policy prior"));
                ok = false;
              }
            } else if (!policy_declared_) {
              report(err::coupling_without_policy(d.policy.span, d.name.name, d.policy.name));
              ok = false;
            } else {
              const auto names = decl_names(EntryKind::policy_prior);
              report(err::undeclared(d.policy.span, d.policy.name, "policy prior", closest_match(d.policy.name, names), names));
              ok = false;
            }
            // The coupled world-model prior (the default one when the spec declares none).
            if (const Decl* w = find_decl(d.world.name)) {
              if (w->kind != EntryKind::world_prior) {
                report(err::wrong_kind(d.world.span, d.world.name, fmt::format("the {} declared in this spec", kind_name(w->kind)),
                                       "a world-model prior"));
                ok = false;
              }
            } else if (world_declared_ || d.world.name != kDefaultWorldName) {
              auto names = decl_names(EntryKind::world_prior);
              if (!world_declared_) names.push_back(kDefaultWorldName);
              report(err::undeclared(d.world.span, d.world.name, "world-model prior", closest_match(d.world.name, names), names));
              ok = false;
            }
            auto rc = resolve_expr(d.value, {EntryKind::coupling}, fmt::format("the value of coupling '{}'", d.name.name));
            if (ok && rc) {
              CheckedCoupling c;
              c.name = d.name.name;
              c.value = std::move(*rc);
              c.span = d.span;
              c.policy = d.policy.name;
              c.world = d.world.name;
              out_.coupling = std::move(c);
            }
          },
          [&](const ScheduleDecl& d) {
            const Param p = Param::real("value", "").at_least(0).or_schedule();
            if (auto v = check_expr(p, d.value, fmt::format("schedule '{}'", d.name.name)))
              out_.schedules.push_back({d.name.name, std::move(*v), d.span});
          },
          [&](const InferDecl& d) {
            const Entry* e = registry_.find(EntryKind::approach, d.approach.name);
            if (!e) {
              const auto names = registry_.names(EntryKind::approach);
              report(err::unknown_entry(d.approach.span, EntryKind::approach, d.approach.name, closest_match(d.approach.name, names), names));
              return;
            }
            static const std::vector<Arg> kNoSettings;
            auto rc = bind(*e, d.block ? d.block->settings : kNoSettings, d.approach.span, fmt::format("infer {}", e->name));
            if (rc) {
              out_.infer = {e->name, std::move(*rc), d.span, false};
              have_infer_ = true;
            }
          },
          [&](const PlanDecl& d) {
            std::map<std::string, Span> seen;
            bool ok = true;
            for (const Call& c : d.planners) {
              auto rc = resolve_call(c, {EntryKind::planner});
              if (!rc) {
                ok = false;
                continue;
              }
              if (const auto it = seen.find(rc->entry); it != seen.end()) {
                report(err::duplicate_planner(c.callee.span, rc->entry, it->second));
                ok = false;
                continue;
              }
              seen.emplace(rc->entry, c.callee.span);
              out_.planners.push_back(std::move(*rc));
            }
            out_.plan_span = d.span;
            have_plan_ = ok;
          },
          [&](const ExperimentDecl& d) {
            const Entry* e = registry_.find(EntryKind::settings, kExperimentEntry);
            if (!e) return;
            if (auto rc = bind(*e, d.block.settings, Span{d.span.file, d.span.begin, d.span.begin + 10}, "experiment")) {
              out_.experiment = {"experiment", std::move(*rc), d.span, false};
              have_experiment_ = true;
            }
          },
          [&](const SweepDecl&) {},  // the driver expands a sweep into its cells before checking (lang/sweep.hpp)
          [&](const IncludeDecl&) {}},
      st.node);
}

CheckResult Checker::run(const Spec& spec) {
  const std::vector<const Statement*> statements = flatten(spec);

  // Pass 1: declarations and one-of-a-kind statements.
  std::map<std::string_view, Span> first_of;
  for (std::size_t i = 0; i < statements.size(); ++i) {
    const Statement& st = *statements[i];
    if (const auto what = singleton_what(st)) {
      const auto it = first_of.find(*what);
      if (it != first_of.end()) {
        report(err::second_statement(st.span(), *what, it->second));
        skipped_.insert(&st);
        continue;
      }
      first_of.emplace(*what, st.span());
    }
    std::visit(overloaded{[&](const EnvironmentDecl& d) {
                            declare(EntryKind::environment, d.name, d.value.span(), i);
                            environment_declared_ = true;
                            environment_name_ = d.name.name;
                          },
                          [&](const ExpertDecl& d) {
                            declare(EntryKind::expert, d.name, d.value.span(), i);
                            expert_declared_ = true;
                            expert_at_ = d.value.span();
                          },
                          [&](const WorldDecl& d) {
                            declare(EntryKind::world_prior, d.name, d.prior.callee.span, i);
                            world_declared_ = true;
                            world_at_ = d.prior.callee.span;
                          },
                          [&](const PolicyDecl& d) {
                            declare(EntryKind::policy_prior, d.name, d.prior.callee.span, i);
                            policy_declared_ = true;
                            policy_at_ = d.prior.callee.span;
                          },
                          [&](const CoupleDecl& d) {
                            declare(EntryKind::coupling, d.name, d.value.span(), i);
                            coupling_declared_ = true;
                            coupling_at_ = d.value.span();
                          },
                          [&](const ScheduleDecl& d) { declare(EntryKind::schedule, d.name, d.value.span(), i); },
                          [&](const InferDecl& d) {
                            infer_declared_ = true;
                            infer_at_ = d.approach.span;
                          },
                          [](const auto&) {}},
               st.node);
  }
  if (!environment_declared_) environment_name_ = std::string(kDefaultEnvironmentEntry);

  // Pass 2: every statement's value.
  for (std::size_t i = 0; i < statements.size(); ++i) {
    if (skipped_.count(statements[i])) continue;
    current_order_ = i;
    current_decl_ = declared_name(*statements[i]);
    statement(*statements[i]);
  }
  current_order_ = statements.size();
  current_decl_.clear();

  // Pass 3: defaults and the model as a whole.
  const std::size_t errors_before_finish = error_count(diags_);
  if (errors_before_finish == 0) finish();

  // Source order (the order of the flattened statements, then the offset); include notes.
  auto key = [&](const Diagnostic& d) {
    if (!d.span.valid()) return std::make_pair(statements.size(), d.span.begin);
    for (std::size_t i = 0; i < statements.size(); ++i) {
      const Span s = statements[i]->span();
      if (s.file == d.span.file && s.begin <= d.span.begin && d.span.begin <= s.end) return std::make_pair(i, d.span.begin);
    }
    return std::make_pair(statements.size(), d.span.begin);
  };
  std::stable_sort(diags_.begin(), diags_.end(), [&](const Diagnostic& a, const Diagnostic& b) { return key(a) < key(b); });
  for (Diagnostic& d : diags_)
    if (d.span.valid())
      for (Note& n : include_notes(sources_, d.span.file)) d.notes.push_back(std::move(n));

  CheckResult result;
  result.diagnostics = std::move(diags_);
  if (error_count(result.diagnostics) == 0) result.spec = std::move(out_);
  return result;
}

void Checker::finish() {
  try {
    // Defaults of the statements the spec leaves out.
    if (!have_environment_)
      out_.environment = {environment_name_, complete_call(registry_, EntryKind::environment, std::string(kDefaultEnvironmentEntry)), {}, true};
    if (!have_infer_) out_.infer = {std::string(kDefaultApproach), complete_call(registry_, EntryKind::approach, std::string(kDefaultApproach)), {}, true};
    if (!have_world_) {  // the approach's own default (em: a finite model), else the iPOMDP
      const Entry* a = registry_.find(EntryKind::approach, out_.infer.value.entry);
      const std::string entry = a && !a->approach().default_world.empty() && registry_.find(EntryKind::world_prior, a->approach().default_world)
                                    ? a->approach().default_world
                                    : std::string(kDefaultWorldEntry);
      out_.world = {std::string(kDefaultWorldName), complete_call(registry_, EntryKind::world_prior, entry), {}, true};
    }
    // A world known only as a simulator has no table to plan in: its default expert gives no
    // demonstrations, and an expert who plans in the table is an error where it is written.
    const Entry* environment = registry_.find(EntryKind::environment, out_.environment.value.entry);
    const bool simulated = environment && environment->environment().simulator;
    if (!have_expert_ && simulated) {
      out_.expert = {std::string(kDefaultExpertName), complete_call(registry_, EntryKind::expert, std::string(kNoExpertEntry)), {}, true};
    } else if (!have_expert_) {
      out_.expert = {std::string(kDefaultExpertName),
                     complete_call(registry_, EntryKind::expert, std::string(kDefaultExpertEntry),
                                   {{"environment", Value::of_reference(EntryKind::environment, environment_name_)}}),
                     {},
                     true};
    } else if (simulated) {
      if (const ResolvedCall* planning = expert_planning_in_table(out_.expert.value))
        report(err::setting_problem(expert_at_,
                                    fmt::format("expert '{}' plans in the world's tabular model, and environment {} is known only "
                                                "as a simulator: give the expert as a controller (policy_file) or an expert of "
                                                "the simulator's own",
                                                planning->entry, format_call(out_.environment.value))));
    }
    if (!have_plan_ && out_.planners.empty()) {
      out_.planners.push_back(complete_call(registry_, EntryKind::planner, std::string(kDefaultPlanner)));
      out_.planners_defaulted = true;
    }
    if (!have_experiment_) out_.experiment = {"experiment", complete_call(registry_, EntryKind::settings, std::string(kExperimentEntry)), {}, true};
  } catch (const std::invalid_argument& e) {
    report(err::setting_problem(Span{}, fmt::format("the registry lacks a default: {}", e.what())));
    return;
  }

  const Entry* approach = registry_.find(EntryKind::approach, out_.infer.value.entry);
  if (!approach) return;
  const ApproachRules& rules = approach->approach();
  const std::string& an = approach->name;
  if (rules.policy != PolicyUse::none) {
    if (!out_.policy && !rules.default_policy.empty() && registry_.find(EntryKind::policy_prior, rules.default_policy))
      out_.policy = CheckedDecl{std::string(kDefaultPolicyName), complete_call(registry_, EntryKind::policy_prior, rules.default_policy), {}, true};
    if (out_.policy && !out_.coupling && rules.default_coupling) {
      if (auto c = rules.default_coupling(registry_, out_.infer.value)) {
        CheckedCoupling cc;
        cc.name = std::string(kDefaultCouplingName);
        cc.value = std::move(*c);
        cc.defaulted = true;
        cc.policy = out_.policy->name;
        cc.world = out_.world.name;
        out_.coupling = std::move(cc);
      }
    }
  } else {
    if (out_.policy && !out_.policy->defaulted) report(err::unused_policy(policy_at_, an, out_.policy->name));
    if (out_.coupling && !out_.coupling->defaulted) report(err::unused_coupling(coupling_at_, an, out_.coupling->name));
  }

  // A policy prior needs expert data.
  const Entry* expert = registry_.find(EntryKind::expert, out_.expert.value.entry);
  if (out_.policy && expert && expert->expert().no_demonstrations && rules.policy != PolicyUse::none) {
    report(err::policy_without_expert_data(policy_declared_ ? policy_at_ : expert_at_, out_.policy->name, out_.expert.name,
                                           policy_declared_ ? expert_at_ : Span{}, out_.policy->defaulted, an));
  }

  // The kernels the approach's program needs from the priors and the coupling.
  std::vector<std::pair<KernelSource, std::string>> needs = rules.requires_roles;
  for (const PhaseTemplate& ph : rules.phases)
    for (const StepTemplate& s : ph.steps)
      if (s.source != KernelSource::named) needs.emplace_back(s.source, s.role);
  std::vector<std::string> coupling_roles;
  for (const auto& [src, role] : needs)
    if (src == KernelSource::coupling && std::find(coupling_roles.begin(), coupling_roles.end(), role) == coupling_roles.end())
      coupling_roles.push_back(role);
  const auto with_role = [&](EntryKind kind, const std::string& role) {
    std::vector<std::string> out;
    for (const Entry* e : registry_.entries(kind))
      if (e->provides(role)) out.push_back(e->name);
    return out;
  };
  std::set<std::pair<int, std::string>> reported;
  for (const auto& [src, role] : needs) {
    if (src == KernelSource::world_prior) {
      const RoleKernel k = resolve_role(registry_, out_.world.value, role);
      const Entry* w = k.owner;
      if (w && k.name.empty() && reported.insert({0, role}).second)
        report(err::approach_needs_kernel(world_declared_ ? world_at_ : infer_at_, an, EntryKind::world_prior, w->name, role,
                                          with_role(EntryKind::world_prior, role), world_declared_ ? infer_at_ : Span{}));
    } else if (src == KernelSource::policy_prior && out_.policy && rules.policy == PolicyUse::sampled) {
      const RoleKernel k = resolve_role(registry_, out_.policy->value, role);
      const Entry* p = k.owner;
      if (p && k.name.empty() && reported.insert({1, role}).second)
        report(err::approach_needs_kernel(policy_declared_ ? policy_at_ : infer_at_, an, EntryKind::policy_prior, p->name, role,
                                          with_role(EntryKind::policy_prior, role), policy_declared_ ? infer_at_ : Span{}));
    } else if (src == KernelSource::coupling && out_.coupling) {
      const RoleKernel k = resolve_role(registry_, out_.coupling->value, role);
      const Entry* c = k.owner;
      if (c && k.name.empty() && reported.insert({2, ""}).second) {
        std::vector<std::string> accepted;
        for (const Entry* e : registry_.entries(EntryKind::coupling))
          if (std::all_of(coupling_roles.begin(), coupling_roles.end(), [&](const std::string& r) { return e->provides(r); }))
            accepted.push_back(e->name);
        report(err::approach_rejects_coupling(coupling_declared_ ? coupling_at_ : infer_at_, an, c->name, accepted,
                                              coupling_declared_ ? infer_at_ : Span{}));
      }
    }
  }
  if (rules.policy == PolicyUse::uniform && out_.policy) {
    const Entry* p = registry_.find(EntryKind::policy_prior, out_.policy->value.entry);
    if (p && !p->factor().uniform) {
      std::vector<std::string> alternatives;
      for (const Entry* e : registry_.entries(EntryKind::approach))
        if (e->approach().policy == PolicyUse::sampled) alternatives.push_back(e->name);
      report(err::approach_needs_uniform_policy(policy_at_, an, p->name, alternatives, infer_at_));
    }
  }

  // Schedules nobody refers to.
  for (const CheckedSchedule& s : out_.schedules)
    if (const Decl* d = find_decl(s.name); d && !d->used) report(err::unused_schedule(d->name_span, s.name));
}

}  // namespace

CheckResult check(const ast::Spec& spec, const SourceManager& sources, const Registry& registry, const CheckOptions& options) {
  return Checker(sources, registry, options).run(spec);
}

std::optional<Value> check_setting(const ast::Expr& value, const Param& p, const std::string& what,
                                   const SourceManager& sources, const Registry& registry,
                                   std::vector<Diagnostic>& diagnostics) {
  const CheckOptions options;
  return Checker(sources, registry, options).setting(p, value, what, diagnostics);
}

// ---- back to an AST ---------------------------------------------------------------------------

namespace {

ast::Ident ident(std::string name) { return ast::Ident{Span{}, std::move(name)}; }

ast::Expr number_expr(double v, std::string text) {
  if (v < 0 || (text.size() > 1 && text[0] == '-')) {
    ast::Negate n;
    n.operand = number_expr(-v, text[0] == '-' ? text.substr(1) : format_number(-v));
    return ast::Expr{std::move(n)};
  }
  return ast::Expr{ast::Number{Span{}, v, std::move(text)}};
}

ast::Expr bare(std::string name) {
  ast::Call c;
  c.callee = ident(std::move(name));
  return ast::Expr{std::move(c)};
}

ast::Expr formula_expr(const Formula& f) {
  switch (f.op) {
    case Formula::Op::number: return number_expr(f.value, format_number(f.value));
    case Formula::Op::variable: return bare(f.variable);
    case Formula::Op::neg: {
      ast::Negate n;
      n.operand = formula_expr(f.operands.at(0));
      return ast::Expr{std::move(n)};
    }
    default: break;
  }
  ast::Binary b;
  switch (f.op) {
    case Formula::Op::add: b.op = ast::BinaryOp::add; break;
    case Formula::Op::sub: b.op = ast::BinaryOp::sub; break;
    case Formula::Op::mul: b.op = ast::BinaryOp::mul; break;
    case Formula::Op::div: b.op = ast::BinaryOp::div; break;
    default: b.op = ast::BinaryOp::pow; break;
  }
  b.lhs = formula_expr(f.operands.at(0));
  b.rhs = formula_expr(f.operands.at(1));
  return ast::Expr{std::move(b)};
}

std::vector<ast::Arg> args_of(const ResolvedCall& c) {
  std::vector<ast::Arg> out;
  for (const Argument& a : c.args) {
    ast::Arg arg;
    arg.kind = a.value.type == Value::Type::call && a.value.prior ? ast::ArgKind::prior : ast::ArgKind::value;
    arg.name = ident(a.name);
    arg.value = to_ast(a.value);
    out.push_back(std::move(arg));
  }
  return out;
}

}  // namespace

ast::Call to_ast(const ResolvedCall& call) {
  ast::Call c;
  c.callee = ident(call.entry);
  c.has_parens = true;
  c.args = args_of(call);
  return c;
}

ast::Expr to_ast(const Value& v) {
  switch (v.type) {
    case Value::Type::integer: return number_expr(static_cast<double>(v.integer), fmt::format("{}", v.integer));
    case Value::Type::real: return number_expr(v.real, format_number(v.real));
    case Value::Type::text: return ast::Expr{ast::String{Span{}, v.text}};
    case Value::Type::word:
    case Value::Type::reference: return bare(v.text);
    case Value::Type::call: return ast::Expr{to_ast(*v.call)};
    case Value::Type::formula: return formula_expr(*v.formula);
  }
  return bare("?");
}

ast::Spec to_ast(const CheckedSpec& s) {
  ast::Spec out;
  auto push = [&](auto node) { out.statements.push_back(ast::Statement{std::move(node)}); };
  push(ast::EnvironmentDecl{Span{}, ident(s.environment.name), ast::Expr{to_ast(s.environment.value)}});
  for (const CheckedSchedule& sc : s.schedules) push(ast::ScheduleDecl{Span{}, ident(sc.name), to_ast(sc.value)});
  push(ast::ExpertDecl{Span{}, ident(s.expert.name), ast::Expr{to_ast(s.expert.value)}});
  push(ast::WorldDecl{Span{}, ident(s.world.name), to_ast(s.world.value)});
  if (s.policy) push(ast::PolicyDecl{Span{}, ident(s.policy->name), to_ast(s.policy->value)});
  if (s.coupling)
    push(ast::CoupleDecl{Span{}, ident(s.coupling->name), ident(s.coupling->policy), ident(s.coupling->world),
                         ast::Expr{to_ast(s.coupling->value)}});
  ast::InferDecl infer;
  infer.approach = ident(s.infer.value.entry);
  if (!s.infer.value.args.empty()) infer.block = ast::Block{Span{}, args_of(s.infer.value)};
  push(std::move(infer));
  ast::PlanDecl plan;
  for (const ResolvedCall& p : s.planners) plan.planners.push_back(to_ast(p));
  push(std::move(plan));
  push(ast::ExperimentDecl{Span{}, ast::Block{Span{}, args_of(s.experiment.value)}});
  return out;
}

}  // namespace ppi::lang
