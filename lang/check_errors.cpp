#include "lang/check_errors.hpp"

#include <fmt/format.h>

namespace ppi::lang::errors {

namespace {

Diagnostic error(Span at, std::string message, std::vector<Note> notes = {}) {
  return Diagnostic{Severity::error, at, std::move(message), std::move(notes)};
}

Diagnostic warning(Span at, std::string message, std::vector<Note> notes = {}) {
  return Diagnostic{Severity::warning, at, std::move(message), std::move(notes)};
}

std::string quoted_list(const std::vector<std::string_view>& names, std::size_t limit = 16) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < limit; ++i) out += fmt::format("{}{}", i ? ", " : "", names[i]);
  if (names.size() > limit) out += ", ...";
  return out;
}

std::string plain_list(const std::vector<std::string>& names) {
  std::vector<std::string_view> v(names.begin(), names.end());
  return quoted_list(v, names.size());
}

std::string or_list(const std::vector<std::string>& names) {
  if (names.empty()) return "";
  if (names.size() == 1) return names[0];
  std::string out;
  for (std::size_t i = 0; i + 1 < names.size(); ++i) out += fmt::format("{}{}", i ? ", " : "", names[i]);
  return fmt::format("{} or {}", out, names.back());
}

Note did_you_mean(std::string_view s) { return Note{Span{}, fmt::format("did you mean '{}'?", s)}; }

}  // namespace

std::string with_article(std::string_view noun) {
  const bool vowel = !noun.empty() && std::string_view("aeiouAEIOU").find(noun[0]) != std::string_view::npos;
  return fmt::format("{} {}", vowel ? "an" : "a", noun);
}

Diagnostic unknown_entry(Span at, EntryKind kind, std::string_view name, std::optional<std::string_view> suggestion,
                         const std::vector<std::string_view>& candidates) {
  std::vector<Note> notes;
  if (suggestion)
    notes.push_back(did_you_mean(*suggestion));
  else if (!candidates.empty())
    notes.push_back({Span{}, fmt::format("the {} are: {}", kind_plural(kind), quoted_list(candidates))});
  return error(at, fmt::format("unknown {} '{}'", kind_name(kind), name), std::move(notes));
}

Diagnostic wrong_kind(Span at, std::string_view name, std::string_view actual, std::string_view expected) {
  return error(at, fmt::format("'{}' is {}, not {}", name, actual, expected));
}

Diagnostic undeclared(Span at, std::string_view name, std::string_view what, std::optional<std::string_view> suggestion,
                      const std::vector<std::string_view>& declared) {
  std::vector<Note> notes;
  if (suggestion)
    notes.push_back(did_you_mean(*suggestion));
  else if (declared.empty())
    notes.push_back({Span{}, fmt::format("the spec declares no {}", what)});
  else
    notes.push_back({Span{}, fmt::format("declared: {}", quoted_list(declared))});
  return error(at, fmt::format("'{}' is not a declared {}", name, what), std::move(notes));
}

Diagnostic duplicate_declaration(Span at, std::string_view name, Span first) {
  return error(at, fmt::format("'{}' is already declared", name), {{first, "first declared here"}});
}

Diagnostic second_statement(Span at, std::string_view what, Span first) {
  return error(at, fmt::format("a spec has one {}; this is a second one", what), {{first, "the first is here"}});
}

Diagnostic schedule_before_declaration(Span at, std::string_view name, Span declaration) {
  return error(at, fmt::format("schedule '{}' is used before its declaration", name), {{declaration, "declared here"}});
}

Diagnostic self_reference(Span at, std::string_view what, std::string_view name) {
  return error(at, fmt::format("{} '{}' is defined in terms of itself", what, name));
}

Diagnostic reference_with_arguments(Span at, std::string_view name, std::string_view what) {
  return error(at, fmt::format("'{}' names the {} declared in this spec; refer to it without arguments", name, what));
}

Diagnostic unknown_parameter(Span at, std::string_view owner, std::string_view param, std::optional<std::string_view> suggestion,
                             const std::vector<std::string_view>& params) {
  std::vector<Note> notes;
  if (suggestion)
    notes.push_back(did_you_mean(*suggestion));
  else if (params.empty())
    notes.push_back({Span{}, fmt::format("{} takes no parameters", owner)});
  else
    notes.push_back({Span{}, fmt::format("{} takes: {}", owner, quoted_list(params, params.size()))});
  return error(at, fmt::format("{} has no parameter '{}'", owner, param), std::move(notes));
}

Diagnostic too_many_arguments(Span at, std::string_view owner, std::size_t takes, std::size_t given) {
  if (takes == 0) return error(at, fmt::format("{} takes no arguments, got {}", owner, given));
  return error(at, fmt::format("too many arguments to {}: it takes {}, got {}", owner, takes, given));
}

Diagnostic given_twice(Span at, std::string_view owner, std::string_view param, Span first) {
  return error(at, fmt::format("'{}' of {} is given twice", param, owner), {{first, "first given here, by position"}});
}

Diagnostic missing_argument(Span at, std::string_view owner, const Param& param) {
  return error(at, fmt::format("{} needs '{}'", owner, param.name),
               {{Span{}, fmt::format("{}: {}: {}", param.name, param.type_text(), param.doc)}});
}

Diagnostic expected_type(Span at, std::string_view what, std::string_view expected, std::string_view found) {
  return error(at, fmt::format("{} must be {}, not {}", what, expected, found));
}

Diagnostic not_whole(Span at, std::string_view what, double value) {
  return error(at, fmt::format("{} must be a whole number, not {}", what, format_number(value)));
}

Diagnostic out_of_range(Span at, std::string_view what, const Param& param, double value) {
  std::string range = param.range_text();
  if (!range.empty() && (range[0] == '[' || range[0] == '(')) range = fmt::format("in {}", range);
  return error(at, fmt::format("{} must be {}, not {}", what, range, format_number(value)));
}

Diagnostic not_a_choice(Span at, std::string_view what, std::string_view word, const std::vector<std::string>& choices,
                        std::optional<std::string_view> suggestion) {
  std::vector<Note> notes;
  if (suggestion) notes.push_back(did_you_mean(*suggestion));
  return error(at, fmt::format("{} must be one of {}, not '{}'", what, plain_list(choices), word), std::move(notes));
}

Diagnostic prior_not_allowed(Span at, std::string_view what, std::string_view param) {
  return error(at, fmt::format("{} takes no prior: write '{} = VALUE'", what, param));
}

Diagnostic wrong_prior(Span at, std::string_view what, std::string_view given, const std::vector<std::string>& allowed) {
  return error(at, fmt::format("{} takes {} prior, not '{}'", what, with_article(or_list(allowed)), given));
}

Diagnostic protocol_variable(Span at, std::string_view var, std::string_view what, std::string_view where_allowed) {
  return error(at, fmt::format("'{}' cannot be used in {}", var, what), {{Span{}, std::string(where_allowed)}});
}

Diagnostic unknown_name(Span at, std::string_view name, std::string_view expected, std::optional<std::string_view> suggestion) {
  std::vector<Note> notes;
  if (suggestion) notes.push_back(did_you_mean(*suggestion));
  return error(at, fmt::format("unknown name '{}'; expected {}", name, expected), std::move(notes));
}

Diagnostic not_arithmetic(Span at, std::string_view thing) {
  return error(at, fmt::format("{} cannot be used in arithmetic", thing));
}

Diagnostic division_by_zero(Span at) { return error(at, "division by zero"); }

Diagnostic not_finite(Span at) { return error(at, "this expression does not evaluate to a finite number"); }

Diagnostic file_not_found(Span at, std::string_view what, std::string_view written, const std::vector<std::string>& looked_in) {
  return error(at, fmt::format("{} '{}' not found", what, written),
               {{Span{}, fmt::format("looked in: {}", plain_list(looked_in))}});
}

Diagnostic coupling_without_policy(Span at, std::string_view coupling, std::string_view policy) {
  return error(at, fmt::format("coupling '{}' couples '{}', but the spec declares no policy prior", coupling, policy),
               {{Span{}, fmt::format("declare one, e.g. 'policy {} ~ ifsc();'", policy)}});
}

Diagnostic policy_without_expert_data(Span at, std::string_view policy, std::string_view expert, Span expert_at,
                                      bool policy_defaulted, std::string_view approach) {
  std::vector<Note> notes;
  if (expert_at.valid()) notes.push_back({expert_at, fmt::format("expert '{}' is declared here", expert)});
  if (policy_defaulted) notes.push_back({Span{}, fmt::format("'{}' is the default policy prior of infer {}", policy, approach)});
  return error(at, fmt::format("policy prior '{}' has no expert data: expert '{}' gives no demonstrations", policy, expert),
               std::move(notes));
}

namespace {
void add_infer_note(std::vector<Note>& notes, Span infer_at, std::string_view approach) {
  if (infer_at.valid()) notes.push_back({infer_at, fmt::format("infer {} is chosen here", approach)});
}
}  // namespace

Diagnostic approach_needs_kernel(Span at, std::string_view approach, EntryKind kind, std::string_view entry,
                                 std::string_view role, const std::vector<std::string>& alternatives, Span infer_at) {
  std::vector<Note> notes;
  add_infer_note(notes, infer_at, approach);
  if (!alternatives.empty()) notes.push_back({Span{}, fmt::format("{} with one: {}", kind_plural(kind), plain_list(alternatives))});
  return error(at, fmt::format("infer {} needs {} with a kernel for '{}'; '{}' has none", approach, with_article(kind_name(kind)), role, entry),
               std::move(notes));
}

Diagnostic approach_needs_uniform_policy(Span at, std::string_view approach, std::string_view entry,
                                         const std::vector<std::string>& alternatives, Span infer_at) {
  std::vector<Note> notes;
  add_infer_note(notes, infer_at, approach);
  if (!alternatives.empty())
    notes.push_back({Span{}, fmt::format("approaches that sample a policy prior: {}", plain_list(alternatives))});
  return error(at, fmt::format("infer {} assumes the uniform policy prior, not '{}'", approach, entry), std::move(notes));
}

Diagnostic approach_rejects_coupling(Span at, std::string_view approach, std::string_view coupling,
                                     const std::vector<std::string>& accepted, Span infer_at) {
  std::vector<Note> notes;
  add_infer_note(notes, infer_at, approach);
  notes.push_back({Span{}, accepted.empty() ? fmt::format("no registered coupling suits infer {}", approach)
                                            : fmt::format("couplings infer {} can use: {}", approach, plain_list(accepted))});
  return error(at, fmt::format("infer {} cannot use the coupling '{}'", approach, coupling), std::move(notes));
}

Diagnostic setting_problem(Span at, std::string_view message) { return error(at, std::string(message)); }

Diagnostic duplicate_planner(Span at, std::string_view name, Span first) {
  return error(at, fmt::format("planner '{}' is listed twice", name), {{first, "first listed here"}});
}

Diagnostic unused_policy(Span at, std::string_view approach, std::string_view policy) {
  return warning(at, fmt::format("infer {} does not use the policy prior '{}'", approach, policy));
}

Diagnostic unused_coupling(Span at, std::string_view approach, std::string_view coupling) {
  return warning(at, fmt::format("infer {} does not use the coupling '{}'", approach, coupling));
}

Diagnostic unused_schedule(Span at, std::string_view name) {
  return warning(at, fmt::format("schedule '{}' is never used", name));
}

Diagnostic kernel_not_registered(Span at, std::string_view kernel, std::string_view role, EntryKind kind, std::string_view entry) {
  return error(at, fmt::format("kernel '{}', the '{}' kernel of {} '{}', is not registered", kernel, role, kind_name(kind), entry),
               {{Span{}, "register it with Registry::register_kernel (a plugin may be missing: --plugin)"}});
}

}  // namespace ppi::lang::errors
