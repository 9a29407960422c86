#include "engine/registry.hpp"

#include "runtime/diagnostic.hpp"
#include "runtime/text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace ppi {

// ---- kinds ------------------------------------------------------------------------------------

std::string_view kind_name(EntryKind kind) {
  switch (kind) {
    case EntryKind::environment: return "environment";
    case EntryKind::expert: return "expert";
    case EntryKind::world_prior: return "world-model prior";
    case EntryKind::policy_prior: return "policy prior";
    case EntryKind::hyperprior: return "hyperprior";
    case EntryKind::coupling: return "coupling";
    case EntryKind::schedule: return "schedule";
    case EntryKind::planner: return "planner";
    case EntryKind::action_rule: return "action rule";
    case EntryKind::approach: return "inference approach";
    case EntryKind::settings: return "settings block";
    case EntryKind::kernel: return "kernel";
  }
  return "entry";
}

std::string_view kind_plural(EntryKind kind) {
  switch (kind) {
    case EntryKind::environment: return "environments";
    case EntryKind::expert: return "experts";
    case EntryKind::world_prior: return "world-model priors";
    case EntryKind::policy_prior: return "policy priors";
    case EntryKind::hyperprior: return "hyperpriors";
    case EntryKind::coupling: return "couplings";
    case EntryKind::schedule: return "schedules";
    case EntryKind::planner: return "planners";
    case EntryKind::action_rule: return "action rules";
    case EntryKind::approach: return "inference approaches";
    case EntryKind::settings: return "settings blocks";
    case EntryKind::kernel: return "kernels";
  }
  return "entries";
}

std::string_view kind_id(EntryKind kind) {
  switch (kind) {
    case EntryKind::environment: return "environment";
    case EntryKind::expert: return "expert";
    case EntryKind::world_prior: return "world_prior";
    case EntryKind::policy_prior: return "policy_prior";
    case EntryKind::hyperprior: return "hyperprior";
    case EntryKind::coupling: return "coupling";
    case EntryKind::schedule: return "schedule";
    case EntryKind::planner: return "planner";
    case EntryKind::action_rule: return "action_rule";
    case EntryKind::approach: return "approach";
    case EntryKind::settings: return "settings";
    case EntryKind::kernel: return "kernel";
  }
  return "entry";
}

// ---- values -----------------------------------------------------------------------------------

Value Value::of_integer(long long v) {
  Value x;
  x.type = Type::integer;
  x.integer = v;
  return x;
}

Value Value::of_real(double v) {
  Value x;
  x.type = Type::real;
  x.real = v;
  return x;
}

Value Value::of_text(std::string v) {
  Value x;
  x.type = Type::text;
  x.text = std::move(v);
  return x;
}

Value Value::of_word(std::string v) {
  Value x;
  x.type = Type::word;
  x.text = std::move(v);
  return x;
}

Value Value::of_call(ResolvedCall c, bool prior) {
  Value x;
  x.type = Type::call;
  x.call = std::make_shared<const ResolvedCall>(std::move(c));
  x.prior = prior;
  return x;
}

Value Value::of_reference(EntryKind kind, std::string name) {
  Value x;
  x.type = Type::reference;
  x.ref_kind = kind;
  x.text = std::move(name);
  return x;
}

Value Value::of_formula(Formula f) {
  Value x;
  x.type = Type::formula;
  x.formula = std::make_shared<const Formula>(std::move(f));
  return x;
}

double Value::number() const {
  if (type == Type::integer) return static_cast<double>(integer);
  if (type == Type::real) return real;
  throw std::logic_error("Value::number: not a number");
}

bool operator==(const Value& a, const Value& b) {
  if (a.type != b.type) return false;
  switch (a.type) {
    case Value::Type::integer: return a.integer == b.integer;
    case Value::Type::real: return a.real == b.real;
    case Value::Type::text:
    case Value::Type::word: return a.text == b.text;
    case Value::Type::reference: return a.ref_kind == b.ref_kind && a.text == b.text;
    case Value::Type::call: return a.prior == b.prior && a.call && b.call && *a.call == *b.call;
    case Value::Type::formula: return a.formula && b.formula && *a.formula == *b.formula;
  }
  return false;
}

Formula Formula::constant(double v) {
  Formula f;
  f.op = Op::number;
  f.value = v;
  return f;
}

Formula Formula::var(std::string name) {
  Formula f;
  f.op = Op::variable;
  f.variable = std::move(name);
  return f;
}

Formula Formula::apply(Op op, std::vector<Formula> operands) {
  Formula f;
  f.op = op;
  f.operands = std::move(operands);
  return f;
}

bool Formula::depends_on(std::string_view name) const {
  if (op == Op::variable) return variable == name;
  return std::any_of(operands.begin(), operands.end(), [&](const Formula& f) { return f.depends_on(name); });
}

double Formula::evaluate(const std::map<std::string, double, std::less<>>& vars) const {
  switch (op) {
    case Op::number: return value;
    case Op::variable: {
      const auto it = vars.find(variable);
      if (it == vars.end()) throw std::out_of_range(fmt::format("Formula::evaluate: unbound variable '{}'", variable));
      return it->second;
    }
    case Op::neg: return -operands.at(0).evaluate(vars);
    default: break;
  }
  const double x = operands.at(0).evaluate(vars), y = operands.at(1).evaluate(vars);
  switch (op) {
    case Op::add: return x + y;
    case Op::sub: return x - y;
    case Op::mul: return x * y;
    case Op::div: return x / y;
    case Op::pow: return std::pow(x, y);
    default: return 0;
  }
}

bool operator==(const Formula& a, const Formula& b) {
  return a.op == b.op && a.value == b.value && a.variable == b.variable && a.operands == b.operands;
}

const Argument* ResolvedCall::find(std::string_view name) const {
  for (const Argument& a : args)
    if (a.name == name) return &a;
  return nullptr;
}

const Value& ResolvedCall::at(std::string_view name) const {
  if (const Argument* a = find(name)) return a->value;
  throw std::out_of_range(fmt::format("{} has no argument '{}'", entry, name));
}

long long ResolvedCall::integer(std::string_view name) const {
  const Value& v = at(name);
  return v.type == Value::Type::integer ? v.integer : static_cast<long long>(std::llround(v.number()));
}

long long ResolvedCall::integer_or(std::string_view name, long long fallback) const {
  const Argument* a = find(name);
  return a && a->value.type == Value::Type::integer ? a->value.integer : fallback;
}

double ResolvedCall::number(std::string_view name) const { return at(name).number(); }

const std::string& ResolvedCall::word(std::string_view name) const { return at(name).text; }

const std::string& ResolvedCall::text(std::string_view name) const { return at(name).text; }

const ResolvedCall& ResolvedCall::call(std::string_view name) const {
  const Value& v = at(name);
  if (v.type != Value::Type::call || !v.call) throw std::logic_error(fmt::format("{}: '{}' is not a call", entry, name));
  return *v.call;
}

// ---- formatting -------------------------------------------------------------------------------

std::string format_number(double v) {
  if (std::isfinite(v) && std::floor(v) == v && std::fabs(v) < 1e15) return fmt::format("{}", static_cast<long long>(v));
  return fmt::format("{}", v);
}

namespace {

std::string quote(std::string_view value) { return text::quoted(value); }

// Binding strength, as lang/ast_printer: + - 1, * / 2, unary minus 3, ^ 4, atoms 5.
int precedence(const Formula& f) {
  switch (f.op) {
    case Formula::Op::add:
    case Formula::Op::sub: return 1;
    case Formula::Op::mul:
    case Formula::Op::div: return 2;
    case Formula::Op::neg: return 3;
    case Formula::Op::pow: return 4;
    case Formula::Op::number: return f.value < 0 ? 3 : 5;  // a negative constant prints as -x
    case Formula::Op::variable: return 5;
  }
  return 5;
}

void format_formula(std::string& out, const Formula& f);

void operand(std::string& out, const Formula& f, int min) {
  const bool parens = precedence(f) < min;
  if (parens) out += '(';
  format_formula(out, f);
  if (parens) out += ')';
}

void format_formula(std::string& out, const Formula& f) {
  switch (f.op) {
    case Formula::Op::number: out += format_number(f.value); return;
    case Formula::Op::variable: out += f.variable; return;
    case Formula::Op::neg:
      out += '-';
      operand(out, f.operands.at(0), precedence(f.operands.at(0)) == 3 ? 4 : 3);
      return;
    default: break;
  }
  int lhs = 1, rhs = 2;
  char op = '+';
  switch (f.op) {
    case Formula::Op::add: op = '+'; break;
    case Formula::Op::sub: op = '-'; break;
    case Formula::Op::mul: op = '*', lhs = 2, rhs = 3; break;
    case Formula::Op::div: op = '/', lhs = 2, rhs = 3; break;
    case Formula::Op::pow: op = '^', lhs = 5, rhs = 3; break;
    default: break;
  }
  operand(out, f.operands.at(0), lhs);
  out += fmt::format(" {} ", op);
  operand(out, f.operands.at(1), rhs);
}

}  // namespace

std::string format_value(const Value& v) {
  switch (v.type) {
    case Value::Type::integer: return fmt::format("{}", v.integer);
    case Value::Type::real: return format_number(v.real);
    case Value::Type::text: return quote(v.text);
    case Value::Type::word:
    case Value::Type::reference: return v.text;
    case Value::Type::call: return v.call ? format_call(*v.call) : "?";
    case Value::Type::formula: {
      std::string out;
      if (v.formula) format_formula(out, *v.formula);
      return out;
    }
  }
  return "?";
}

std::string format_call(const ResolvedCall& c) {
  if (c.args.empty()) return c.entry + "()";
  std::string out = c.entry + "(";
  for (std::size_t i = 0; i < c.args.size(); ++i) {
    if (i) out += ", ";
    const Argument& a = c.args[i];
    out += fmt::format("{} {} {}", a.name, a.value.type == Value::Type::call && a.value.prior ? "~" : "=",
                       format_value(a.value));
  }
  return out + ")";
}

// ---- parameters -------------------------------------------------------------------------------

namespace {

Param make_param(std::string name, ParamType type, std::string doc) {
  Param p;
  p.name = std::move(name);
  p.type = type;
  p.doc = std::move(doc);
  return p;
}

bool is_ppl_name(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

std::string join(const std::vector<std::string>& v, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += sep;
    out += v[i];
  }
  return out;
}

std::string or_list(const std::vector<std::string>& v) {
  if (v.empty()) return "";
  if (v.size() == 1) return v[0];
  return fmt::format("{} or {}", join(std::vector<std::string>(v.begin(), v.end() - 1), ", "), v.back());
}

std::string kinds_text(const std::vector<EntryKind>& kinds) {
  std::vector<std::string> names;
  for (EntryKind k : kinds) names.emplace_back(kind_name(k));
  return or_list(names);
}

}  // namespace

Param Param::integer(std::string name, std::string doc) { return make_param(std::move(name), ParamType::integer, std::move(doc)); }
Param Param::real(std::string name, std::string doc) { return make_param(std::move(name), ParamType::real, std::move(doc)); }
Param Param::text(std::string name, std::string doc) { return make_param(std::move(name), ParamType::text, std::move(doc)); }
Param Param::path(std::string name, std::string doc) { return make_param(std::move(name), ParamType::path, std::move(doc)); }

Param Param::word(std::string name, std::vector<std::string> choices, std::string doc) {
  Param p = make_param(std::move(name), ParamType::word, std::move(doc));
  p.choices = std::move(choices);
  return p;
}

Param Param::entry(std::string name, std::vector<EntryKind> kinds, std::string doc) {
  Param p = make_param(std::move(name), ParamType::entry, std::move(doc));
  p.kinds = std::move(kinds);
  return p;
}

Param Param::reference(std::string name, EntryKind kind, std::string doc) {
  Param p = make_param(std::move(name), ParamType::reference, std::move(doc));
  p.kinds = {kind};
  return p;
}

Param Param::formula(std::string name, std::vector<std::string> variables, std::string doc) {
  Param p = make_param(std::move(name), ParamType::formula, std::move(doc));
  p.variables = std::move(variables);
  return p;
}

Param& Param::range(double lo, double hi) {
  min = lo, max = hi, min_open = false, max_open = false;
  return *this;
}
Param& Param::at_least(double lo) {
  min = lo, min_open = false;
  return *this;
}
Param& Param::above(double lo) {
  min = lo, min_open = true;
  return *this;
}
Param& Param::at_most(double hi) {
  max = hi, max_open = false;
  return *this;
}
Param& Param::defaults_to(Value v) {
  default_value = std::move(v);
  return *this;
}
Param& Param::defaults_to(double v) {
  default_value = type == ParamType::integer ? Value::of_integer(static_cast<long long>(v)) : Value::of_real(v);
  return *this;
}
Param& Param::require() {
  required = true;
  return *this;
}
Param& Param::or_prior(std::vector<std::string> hyperpriors) {
  priors = std::move(hyperpriors);
  return *this;
}
Param& Param::or_schedule() {
  kinds = {EntryKind::schedule};
  return *this;
}
Param& Param::sized_by_environment(int cap) {
  environment_cap = cap;
  return *this;
}

Param& Param::defaults_to_declaration() {
  default_is_declaration = true;
  return *this;
}

bool Param::in_range(double v) const {
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Param::range_text() const {
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (has_min && has_max) {
    return fmt::format("{}{}, {}{}", min_open ? "(" : "[", format_number(min), format_number(max), max_open ? ")" : "]");
  }
  if (has_min) return fmt::format("{} {}", min_open ? ">" : "≥", format_number(min));
  if (has_max) return fmt::format("{} {}", max_open ? "<" : "≤", format_number(max));
  return "";
}

std::string Param::type_text() const {
  const std::string r = range_text();
  const auto ranged = [&](std::string base) {
    if (r.empty()) return base;
    return base + (r[0] == '[' || r[0] == '(' ? " in " : " ") + r;
  };
  std::string t;
  switch (type) {
    case ParamType::integer: t = ranged("whole number"); break;
    case ParamType::real: t = ranged("number"); break;
    case ParamType::text: return "string";
    case ParamType::path: return "string (a file)";
    case ParamType::word: return fmt::format("one of {}", join(choices, ", "));
    case ParamType::entry: return kinds_text(kinds);
    case ParamType::reference: return fmt::format("name of the {}", kind_name(kinds.empty() ? EntryKind::environment : kinds[0]));
    case ParamType::formula:
      return variables.empty() ? "expression" : fmt::format("expression in {}", or_list(variables));
  }
  if (!priors.empty()) {
    std::vector<std::string> p = priors;
    t += fmt::format(", or ~ {} prior", or_list(p));
  }
  if (!kinds.empty()) t += fmt::format(", or a {}", kinds_text(kinds));
  return t;
}

// ---- entries ----------------------------------------------------------------------------------

const Param* Entry::param(std::string_view n) const {
  for (const Param& p : params)
    if (p.name == n) return &p;
  return nullptr;
}

bool Entry::provides(std::string_view role) const {
  const FactorPart* f = std::get_if<FactorPart>(&part);
  return f && f->kernels.find(std::string(role)) != f->kernels.end();
}

std::string Entry::kernel_for(std::string_view role, const ResolvedCall& call) const {
  const FactorPart* f = std::get_if<FactorPart>(&part);
  if (!f) return "";
  const auto it = f->kernels.find(std::string(role));
  if (it == f->kernels.end()) return "";
  const auto pick = f->kernel_picks.find(it->first);
  if (pick == f->kernel_picks.end()) return it->second;
  return pick->second.by_word.at(call.word(pick->second.param));  // add() checked every word is mapped
}

ResolvedCall call_of(EntryKind kind, std::string name, std::vector<Argument> args) {
  ResolvedCall c;
  c.kind = kind;
  c.entry = std::move(name);
  c.args = std::move(args);
  return c;
}

namespace {
/// An empty part of the type entries of `kind` carry.
Entry::Part empty_part(EntryKind kind) {
  switch (kind) {
    case EntryKind::environment: return EnvironmentPart{};
    case EntryKind::expert: return ExpertPart{};
    case EntryKind::world_prior:
    case EntryKind::policy_prior:
    case EntryKind::coupling: return FactorPart{};
    case EntryKind::schedule: return SchedulePart{};
    case EntryKind::planner: return PlannerPart{};
    case EntryKind::action_rule: return ActionRulePart{};
    case EntryKind::approach: return ApproachPart{};
    case EntryKind::kernel: return KernelPart{};
    case EntryKind::hyperprior:
    case EntryKind::settings: break;
  }
  return std::monostate{};
}
}  // namespace

EntryKind owner_kind(KernelSource source) {
  switch (source) {
    case KernelSource::world_prior: return EntryKind::world_prior;
    case KernelSource::policy_prior: return EntryKind::policy_prior;
    case KernelSource::coupling: return EntryKind::coupling;
    case KernelSource::named: break;
  }
  throw std::logic_error("a named program step has no owner entry");
}

RoleKernel resolve_role(const Registry& registry, const ResolvedCall& owner_call, std::string_view role) {
  RoleKernel out;
  out.owner = registry.find(owner_call.kind, owner_call.entry);
  if (!out.owner) return out;
  out.name = out.owner->kernel_for(role, owner_call);
  if (!out.name.empty()) out.kernel = registry.find(EntryKind::kernel, out.name);
  return out;
}

std::string Entry::signature() const {
  if (params.empty()) return name + "()";
  std::string out = name + "(";
  for (std::size_t i = 0; i < params.size(); ++i) {
    const Param& p = params[i];
    if (i) out += ", ";
    if (p.default_value) {
      const bool tilde = p.default_value->type == Value::Type::call && p.default_value->prior;
      out += fmt::format("{} {} {}", p.name, tilde ? "~" : "=", format_value(*p.default_value));
    } else if (p.required) {
      out += fmt::format("{} = <required>", p.name);
    } else {
      out += fmt::format("{} = <the {}>", p.name, kind_name(p.kinds.empty() ? EntryKind::environment : p.kinds[0]));
    }
  }
  return out + ")";
}

// ---- the registry -----------------------------------------------------------------------------

namespace {

void check_default(const Entry& e, const Param& p) {
  if (!p.default_value) return;
  const Value& v = *p.default_value;
  const auto bad = [&](std::string_view why) {
    throw std::invalid_argument(fmt::format("{} '{}': the default of '{}' {}", kind_name(e.kind), e.name, p.name, why));
  };
  switch (p.type) {
    case ParamType::integer:
    case ParamType::real:
      if (v.is_number()) {
        if (p.type == ParamType::integer && v.type != Value::Type::integer) bad("is not a whole number");
        if (!p.in_range(v.number())) bad(fmt::format("is outside {}", p.range_text()));
      } else if (v.type == Value::Type::call) {
        if (!(v.prior && !p.priors.empty()) && p.kinds.empty()) bad("is a call, but the parameter takes a number");
      } else {
        bad("is not a number");
      }
      break;
    case ParamType::text:
    case ParamType::path:
      if (v.type != Value::Type::text) bad("is not a string");
      break;
    case ParamType::word:
      if (v.type != Value::Type::word || std::find(p.choices.begin(), p.choices.end(), v.text) == p.choices.end())
        bad("is not one of its choices");
      break;
    case ParamType::entry:
      if (v.type != Value::Type::call) bad("is not a call");
      break;
    case ParamType::reference: bad("cannot be given: a reference defaults to a declaration"); break;
    case ParamType::formula:
      if (v.type != Value::Type::formula && !v.is_number()) bad("is not an expression");
      break;
  }
}

}  // namespace

std::string_view notation(StepTarget target) {
  switch (target) {
    case StepTarget::world: return "M";
    case StepTarget::policy: return "π_e";
    case StepTarget::weights: return "w(M)";
  }
  return "?";
}

std::string_view notation(StepInput input) {
  switch (input) {
    case StepInput::agent_data: return "D_a";
    case StepInput::expert_observations: return "D_e^{o,r}";
    case StepInput::expert_actions: return "D_e^a";
    case StepInput::plans: return "plan(M)";
    case StepInput::policy_samples: return "π_1..π_J";
    case StepInput::coupling: return "f_M(π_e)";
  }
  return "?";
}

const Entry& Registry::add(Entry entry) {
  if (!is_ppl_name(entry.name))
    throw std::invalid_argument(fmt::format("cannot register {} '{}': not a .ppl name (letters, digits, _)",
                                            kind_name(entry.kind), entry.name));
  const auto key = std::make_pair(entry.kind, entry.name);
  if (index_.count(key)) {
    throw std::invalid_argument(fmt::format("cannot register {} '{}': the name is taken (registered by {})",
                                            kind_name(entry.kind), entry.name, index_.at(key)->origin));
  }
  for (std::size_t i = 0; i < entry.params.size(); ++i) {
    const Param& p = entry.params[i];
    if (!is_ppl_name(p.name))
      throw std::invalid_argument(fmt::format("{} '{}': parameter '{}' is not a .ppl name", kind_name(entry.kind), entry.name, p.name));
    for (std::size_t j = 0; j < i; ++j)
      if (entry.params[j].name == p.name)
        throw std::invalid_argument(fmt::format("{} '{}': parameter '{}' is declared twice", kind_name(entry.kind), entry.name, p.name));
    if (p.type == ParamType::word && p.choices.empty())
      throw std::invalid_argument(fmt::format("{} '{}': word parameter '{}' has no choices", kind_name(entry.kind), entry.name, p.name));
    if ((p.type == ParamType::entry || p.type == ParamType::reference) && p.kinds.empty())
      throw std::invalid_argument(fmt::format("{} '{}': parameter '{}' names no kind", kind_name(entry.kind), entry.name, p.name));
    if (!p.required && !p.default_value && !p.default_is_declaration)
      throw std::invalid_argument(fmt::format("{} '{}': parameter '{}' is neither required nor defaulted",
                                              kind_name(entry.kind), entry.name, p.name));
    check_default(entry, p);
  }
  // The part an entry of each kind carries (none for hyperpriors and settings); kinds whose
  // members may all keep their defaults get theirs when it is missing.
  const Entry::Part expected = empty_part(entry.kind);
  const bool defaults_suffice = entry.kind == EntryKind::world_prior || entry.kind == EntryKind::policy_prior ||
                                entry.kind == EntryKind::coupling || entry.kind == EntryKind::approach ||
                                entry.kind == EntryKind::expert;
  if (std::holds_alternative<std::monostate>(entry.part) && defaults_suffice) entry.part = expected;
  if (!std::holds_alternative<std::monostate>(entry.part) && entry.part.index() != expected.index())
    throw std::invalid_argument(fmt::format("cannot register {} '{}': it carries the members of another kind", kind_name(entry.kind), entry.name));
  const Entry& ce = entry;  // reads: a missing part reads as empty
  const auto lacks = [&](const char* what) {
    return std::invalid_argument(fmt::format("cannot register {} '{}': it has no {}", kind_name(entry.kind), entry.name, what));
  };
  if (entry.kind == EntryKind::environment) {
    const EnvironmentPart& env = ce.environment();
    if (!env.make && !env.simulator) throw lacks("environment().make or environment().simulator");
    if (env.make && env.simulator)
      throw std::invalid_argument(fmt::format("cannot register environment '{}': it has both environment().make and "
                                              "environment().simulator (a world is a table or a simulator)",
                                              entry.name));
    if (env.simulator && env.episode_end)
      throw std::invalid_argument(fmt::format("cannot register environment '{}': a simulator ends its own episodes "
                                              "(environment().episode_end is for a table)",
                                              entry.name));
  }
  if (entry.kind == EntryKind::expert && !ce.expert().make && !ce.expert().no_demonstrations) throw lacks("expert().make");
  if (entry.kind == EntryKind::planner && !ce.planner().make) throw lacks("planner().make");
  if (entry.kind == EntryKind::action_rule && !ce.action_rule().make) throw lacks("action_rule().make");
  if (entry.kind == EntryKind::schedule && !ce.schedule().value) throw lacks("schedule().value");
  if (entry.kind == EntryKind::kernel && !ce.kernel().make && !ce.kernel().make_prior) throw lacks("kernel().make or kernel().make_prior");
  for (const auto& [role, pick] : ce.factor().kernel_picks) {
    const Param* p = entry.param(pick.param);
    const auto bad = [&](const std::string& why) {
      return std::invalid_argument(fmt::format("cannot register {} '{}': the kernel of role '{}' {}", kind_name(entry.kind),
                                               entry.name, role, why));
    };
    if (!entry.provides(role)) throw bad("is picked but the role is not in kernels");
    if (!p || p->type != ParamType::word) throw bad(fmt::format("is picked by '{}', which is not a word parameter", pick.param));
    for (const std::string& w : p->choices)
      if (!pick.by_word.count(w)) throw bad(fmt::format("has no kernel for {} = {}", pick.param, w));
  }
  entry.origin = origin_;
  entries_.push_back(std::make_unique<Entry>(std::move(entry)));
  const Entry* e = entries_.back().get();
  index_.emplace(key, e);
  return *e;
}

namespace {
Entry with_kind(Entry e, EntryKind k) {
  e.kind = k;
  return e;
}
}  // namespace

const Entry& Registry::register_environment(Entry e) { return add(with_kind(std::move(e), EntryKind::environment)); }
const Entry& Registry::register_expert(Entry e) { return add(with_kind(std::move(e), EntryKind::expert)); }
const Entry& Registry::register_world_prior(Entry e) { return add(with_kind(std::move(e), EntryKind::world_prior)); }
const Entry& Registry::register_policy_prior(Entry e) { return add(with_kind(std::move(e), EntryKind::policy_prior)); }
const Entry& Registry::register_hyperprior(Entry e) { return add(with_kind(std::move(e), EntryKind::hyperprior)); }
const Entry& Registry::register_coupling(Entry e) { return add(with_kind(std::move(e), EntryKind::coupling)); }
const Entry& Registry::register_schedule(Entry e) { return add(with_kind(std::move(e), EntryKind::schedule)); }
const Entry& Registry::register_planner(Entry e) { return add(with_kind(std::move(e), EntryKind::planner)); }
const Entry& Registry::register_action_rule(Entry e) { return add(with_kind(std::move(e), EntryKind::action_rule)); }
const Entry& Registry::register_approach(Entry e) { return add(with_kind(std::move(e), EntryKind::approach)); }
const Entry& Registry::register_settings(Entry e) { return add(with_kind(std::move(e), EntryKind::settings)); }
const Entry& Registry::register_kernel(Entry e) { return add(with_kind(std::move(e), EntryKind::kernel)); }

const Entry* Registry::find(EntryKind kind, std::string_view name) const {
  const auto it = index_.find(std::make_pair(kind, std::string(name)));
  return it == index_.end() ? nullptr : it->second;
}

const Entry& Registry::require(EntryKind kind, std::string_view name) const {
  if (const Entry* e = find(kind, name)) return *e;
  throw UsageError(fmt::format("{} '{}' is not registered", kind_name(kind), name));
}

std::vector<const Entry*> Registry::find_any(std::string_view name) const {
  std::vector<const Entry*> out;
  for (const auto& e : entries_)
    if (e->name == name) out.push_back(e.get());
  return out;
}

std::vector<const Entry*> Registry::entries(EntryKind kind) const {
  std::vector<const Entry*> out;
  for (const auto& e : entries_)
    if (e->kind == kind) out.push_back(e.get());
  return out;
}

std::vector<std::string_view> Registry::names(EntryKind kind) const {
  std::vector<std::string_view> out;
  for (const auto& e : entries_)
    if (e->kind == kind) out.push_back(e->name);
  return out;
}

std::vector<const Entry*> Registry::all() const {
  std::vector<const Entry*> out;
  for (const auto& e : entries_) out.push_back(e.get());
  return out;
}

const Registry& default_registry() {
  static const Registry r = [] {
    Registry x;
    register_builtins(x);
    return x;
  }();
  return r;
}

Registry make_registry() {
  Registry r;
  register_builtins(r);
  return r;
}

namespace {

Value complete_value(const Registry& registry, const Value& v) {
  if (v.type != Value::Type::call || !v.call) return v;
  std::vector<std::pair<std::string, Value>> args;
  for (const Argument& a : v.call->args) args.emplace_back(a.name, a.value);
  return Value::of_call(complete_call(registry, v.call->kind, v.call->entry, std::move(args)), v.prior);
}

}  // namespace

ResolvedCall complete_call(const Registry& registry, EntryKind kind, std::string entry,
                           std::vector<std::pair<std::string, Value>> args) {
  const Entry* e = registry.find(kind, entry);
  if (!e) throw std::invalid_argument(fmt::format("complete_call: no {} '{}'", kind_name(kind), entry));
  for (const auto& [name, value] : args)
    if (!e->param(name)) throw std::invalid_argument(fmt::format("complete_call: {} has no parameter '{}'", entry, name));
  ResolvedCall c;
  c.kind = kind;
  c.entry = std::move(entry);
  for (const Param& p : e->params) {
    const auto given = std::find_if(args.begin(), args.end(), [&](const auto& a) { return a.first == p.name; });
    if (given != args.end()) {
      c.args.push_back({p.name, complete_value(registry, given->second), false});
    } else if (p.default_value) {
      c.args.push_back({p.name, complete_value(registry, *p.default_value), true});
    } else {
      throw std::invalid_argument(fmt::format("complete_call: {} needs '{}'", c.entry, p.name));
    }
  }
  return c;
}

double scale_at(const Registry& registry, const Value& scale, long long sweep,
                const std::function<const Value*(std::string_view)>& lookup) {
  const Value* v = &scale;
  for (int guard = 0; v->type == Value::Type::reference && guard < 64; ++guard) {
    const Value* next = lookup ? lookup(v->text) : nullptr;
    if (!next) throw std::invalid_argument(fmt::format("scale_at: '{}' is not declared", v->text));
    v = next;
  }
  if (v->is_number()) return v->number();
  if (v->type != Value::Type::call || !v->call) throw std::invalid_argument("scale_at: not a scale");
  const Entry* e = registry.find(EntryKind::schedule, v->call->entry);
  if (!e || !e->schedule().value) throw std::invalid_argument(fmt::format("scale_at: '{}' is not a schedule", v->call->entry));
  return e->schedule().value(*v->call, std::max<long long>(sweep, 1));
}

}  // namespace ppi
