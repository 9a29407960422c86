#pragma once
// Every diagnostic the checker (lang/check) and the program builder report, one constructor per
// kind, so that each wording lives in exactly one place (the stanc3 habit). The golden files in
// tests/lang/golden/check_bad/ pin the rendered text of each; docs/language.md lists them.
//
// `what` arguments name the thing being checked as a user reads it: "'beliefs' of pbvi",
// "'burnin' of infer joint", "the value of environment 't'".
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lang/diagnostics.hpp"
#include "engine/registry.hpp"

namespace ppi::lang::errors {

/// "a planner", "an environment", "an inference approach".
std::string with_article(std::string_view noun);

// ---- names ------------------------------------------------------------------------------------

/// unknown {kind} '{name}' + "did you mean" or the list of the kind's names.
Diagnostic unknown_entry(Span at, EntryKind kind, std::string_view name, std::optional<std::string_view> suggestion,
                         const std::vector<std::string_view>& candidates);
/// '{name}' is {actual}, not {expected}   (actual/expected with their article)
Diagnostic wrong_kind(Span at, std::string_view name, std::string_view actual, std::string_view expected);
/// '{name}' is not a declared {what} + "did you mean" or the declared names.
Diagnostic undeclared(Span at, std::string_view name, std::string_view what, std::optional<std::string_view> suggestion,
                      const std::vector<std::string_view>& declared);
/// '{name}' is already declared + "first declared here".
Diagnostic duplicate_declaration(Span at, std::string_view name, Span first);
/// a spec has one {what}; this is a second one + "the first is here".
Diagnostic second_statement(Span at, std::string_view what, Span first);
/// schedule '{name}' is used before its declaration + "declared here".
Diagnostic schedule_before_declaration(Span at, std::string_view name, Span declaration);
/// {what} '{name}' is defined in terms of itself.
Diagnostic self_reference(Span at, std::string_view what, std::string_view name);
/// '{name}' names the {what} declared in this spec; refer to it without arguments.
Diagnostic reference_with_arguments(Span at, std::string_view name, std::string_view what);

// ---- arguments --------------------------------------------------------------------------------

/// {owner} has no parameter '{param}' + "did you mean" or the parameter list.
Diagnostic unknown_parameter(Span at, std::string_view owner, std::string_view param, std::optional<std::string_view> suggestion,
                             const std::vector<std::string_view>& params);
/// too many arguments to {owner}: it takes {takes}, got {given}.
Diagnostic too_many_arguments(Span at, std::string_view owner, std::size_t takes, std::size_t given);
/// '{param}' of {owner} is given twice + "first given here, by position".
Diagnostic given_twice(Span at, std::string_view owner, std::string_view param, Span first);
/// {owner} needs '{param}' + a note with its type and doc.
Diagnostic missing_argument(Span at, std::string_view owner, const Param& param);
/// {what} must be {expected}, not {found}.
Diagnostic expected_type(Span at, std::string_view what, std::string_view expected, std::string_view found);
/// {what} must be a whole number, not {value}.
Diagnostic not_whole(Span at, std::string_view what, double value);
/// {what} must be {range}, not {value}   (range: "in [0, 1]", "> 0", "≥ 1").
Diagnostic out_of_range(Span at, std::string_view what, const Param& param, double value);
/// {what} must be one of {choices}, not '{word}' + "did you mean".
Diagnostic not_a_choice(Span at, std::string_view what, std::string_view word, const std::vector<std::string>& choices,
                        std::optional<std::string_view> suggestion);
/// {what} takes no prior: write '{param} = VALUE'.
Diagnostic prior_not_allowed(Span at, std::string_view what, std::string_view param);
/// {what} takes a {allowed} prior, not '{given}'.
Diagnostic wrong_prior(Span at, std::string_view what, std::string_view given, const std::vector<std::string>& allowed);

// ---- expressions ------------------------------------------------------------------------------

/// '{var}' cannot be used in {what} + a note saying where the protocol variables exist.
Diagnostic protocol_variable(Span at, std::string_view var, std::string_view what, std::string_view where_allowed);
/// unknown name '{name}' + "did you mean".
Diagnostic unknown_name(Span at, std::string_view name, std::string_view expected, std::optional<std::string_view> suggestion);
/// {thing} cannot be used in arithmetic.
Diagnostic not_arithmetic(Span at, std::string_view thing);
/// division by zero.
Diagnostic division_by_zero(Span at);
/// this expression does not evaluate to a finite number.
Diagnostic not_finite(Span at);

// ---- files ------------------------------------------------------------------------------------

/// {what} '{written}' not found + "looked in ...".
Diagnostic file_not_found(Span at, std::string_view what, std::string_view written, const std::vector<std::string>& looked_in);

// ---- the model --------------------------------------------------------------------------------

/// coupling '{f}' couples '{pi}', but the spec declares no policy prior.
Diagnostic coupling_without_policy(Span at, std::string_view coupling, std::string_view policy);
/// policy prior '{pi}' has no expert data: expert '{e}' gives no demonstrations.
Diagnostic policy_without_expert_data(Span at, std::string_view policy, std::string_view expert, Span expert_at,
                                      bool policy_defaulted, std::string_view approach);
/// infer {approach} needs a {kind} with a kernel for '{role}'; '{entry}' has none.
Diagnostic approach_needs_kernel(Span at, std::string_view approach, EntryKind kind, std::string_view entry,
                                 std::string_view role, const std::vector<std::string>& alternatives, Span infer_at);
/// infer {approach} assumes the uniform policy prior, not '{entry}'.
Diagnostic approach_needs_uniform_policy(Span at, std::string_view approach, std::string_view entry,
                                         const std::vector<std::string>& alternatives, Span infer_at);
/// infer {approach} cannot use the coupling '{coupling}'.
Diagnostic approach_rejects_coupling(Span at, std::string_view approach, std::string_view coupling,
                                     const std::vector<std::string>& accepted, Span infer_at);
/// An entry's own cross-parameter check (the message is the entry's).
Diagnostic setting_problem(Span at, std::string_view message);
/// planner '{name}' is listed twice + "first listed here".
Diagnostic duplicate_planner(Span at, std::string_view name, Span first);

// ---- warnings ---------------------------------------------------------------------------------

/// warning: infer {approach} does not use the policy prior '{pi}'.
Diagnostic unused_policy(Span at, std::string_view approach, std::string_view policy);
/// warning: infer {approach} does not use the coupling '{f}'.
Diagnostic unused_coupling(Span at, std::string_view approach, std::string_view coupling);
/// warning: schedule '{name}' is never used.
Diagnostic unused_schedule(Span at, std::string_view name);

// ---- the inference program --------------------------------------------------------------------

/// kernel '{kernel}', the '{role}' kernel of {kind} '{entry}', is not registered.
Diagnostic kernel_not_registered(Span at, std::string_view kernel, std::string_view role, EntryKind kind, std::string_view entry);

}  // namespace ppi::lang::errors
