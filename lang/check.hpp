#pragma once
// The checker: ast::Spec (as written) -> CheckedSpec (typed, resolved, every default filled in).
//
// What it does, in order:
//  1. collects the declarations of the whole spec (includes flattened): one namespace for
//     environments, experts, world and policy priors, couplings and schedules; a name declared
//     twice, or a second environment / expert / world / policy / couple / infer / plan /
//     experiment statement, is an error with a note at the first;
//  2. resolves every statement's value against the registry (engine/registry.hpp) and the
//     declarations: each call names an entry of the kind expected there, its arguments are bound
//     to the entry's signature (positional first, then by name), each is checked for its type and
//     range, arithmetic is constant-folded, n and N are accepted only where the parameter says,
//     file names are resolved (relative to the spec, then the problem search path), a schedule is
//     referred to only after its declaration, missing arguments take their defaults; then the
//     entry's own cross-parameter check runs;
//  3. fills the statements the spec leaves out with their defaults (environment tiger, expert
//     optimal, world ipomdp, infer joint, the approach's policy prior and coupling, plan pbvi,
//     the paper's protocol) and checks the model as a whole: a coupling needs a policy prior, a
//     policy prior needs expert data, and the chosen approach needs kernels the priors and the
//     coupling must provide (warnings for declarations the approach ignores or never uses).
// Every problem is reported, each once, in source order; nothing stops at the first error.
// The wording of every diagnostic lives in lang/check_errors.hpp.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lang/ast.hpp"
#include "lang/diagnostics.hpp"
#include "lang/source.hpp"
#include "engine/registry.hpp"

namespace ppi::lang {

/// One declaration after checking. `value` is a call of an entry of the declaration's kind.
struct CheckedDecl {
  std::string name;
  ResolvedCall value;
  Span span;               ///< the statement; invalid when filled in by default
  bool defaulted = false;  ///< the spec does not declare it: the default of its statement
};

struct CheckedCoupling : CheckedDecl {
  std::string policy;  ///< the coupled policy prior's name
  std::string world;   ///< the coupled world-model prior's name
};

/// `schedule NAME = value;` — the value is a number, a schedule call or another schedule's name.
struct CheckedSchedule {
  std::string name;
  Value value;
  Span span;
};

struct CheckedSpec {
  CheckedDecl environment;
  CheckedDecl expert;  ///< `none` when the spec says there are no demonstrations
  CheckedDecl world;
  std::optional<CheckedDecl> policy;
  std::optional<CheckedCoupling> coupling;
  std::vector<CheckedSchedule> schedules;  ///< in declaration order
  CheckedDecl infer;                       ///< a call of the approach; its arguments are the settings
  std::vector<ResolvedCall> planners;
  bool planners_defaulted = false;
  Span plan_span;
  CheckedDecl experiment;

  const CheckedSchedule* schedule(std::string_view name) const;
  /// The statements filled in by default: "environment", "expert", "world", ...
  std::vector<std::string> defaulted() const;
};

struct CheckOptions {
  /// Where problem and policy files are looked for after the spec's own directory (see
  /// lang::problem_search_path).
  std::vector<std::filesystem::path> search_path;
};

struct CheckResult {
  std::optional<CheckedSpec> spec;  ///< present when there is no error (warnings allowed)
  std::vector<Diagnostic> diagnostics;
  bool ok() const { return spec.has_value(); }
};

/// Checks a parsed spec (which should have no syntax errors). Never throws for bad input.
CheckResult check(const ast::Spec& spec, const SourceManager& sources, const Registry& registry,
                  const CheckOptions& options = {});

/// The value `value` of parameter `p` alone, outside any spec (a command-line setting), checked as
/// the spec's own value would be; `what` names it in messages. Names of the spec's declarations are
/// unknown here. Never throws for bad input: nullopt after adding diagnostics.
std::optional<Value> check_setting(const ast::Expr& value, const Param& p, const std::string& what,
                                   const SourceManager& sources, const Registry& registry,
                                   std::vector<Diagnostic>& diagnostics);

/// The checked spec as an AST with every default written out, for lang::format_spec: the text
/// parses back and checks to the same CheckedSpec (spans aside). Spans of the result are invalid.
ast::Spec to_ast(const CheckedSpec& spec);
ast::Expr to_ast(const Value& value);
ast::Call to_ast(const ResolvedCall& call);

}  // namespace ppi::lang
