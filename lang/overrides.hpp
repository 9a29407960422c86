#pragma once
// Overrides of a checked spec's settings: `ppi infer --set experiment.trials=2 --set
// infer.burnin=50 --set pbvi.beliefs=100 --set world.sampler=beam`, and a sweep's setting axes.
// A key is BLOCK.NAME where BLOCK is `experiment`, `infer` (the approach's settings), `world` (the
// world-model prior's parameters) or a planner of the `plan` chain (`pbvi`, `bpi`, `qmdp`); the
// value is checked against the parameter's type and range exactly as the spec's own value would
// be, and the block's cross-parameter checks run again. The defaults that depend on the settings
// are filled in again: the approach's default coupling, whose tempering schedule spans the
// burn-in, follows an overridden `infer.burnin`. The compiler applies them (CompileOptions::overrides)
// before it lowers the spec, so every later stage sees the settings once.
#include <string>
#include <string_view>
#include <vector>

#include "engine/registry.hpp"
#include "lang/check.hpp"

namespace ppi::lang {

/// One parsed override: `block.name=value`.
struct Override {
  std::string block, name, value, key;  ///< key = "block.name" (for messages)
  /// Splits `KEY=VALUE`; ppi::UsageError on a malformed assignment.
  static Override parse(std::string_view assignment);
};

/// The value `text` of parameter `p`, checked against its type and range as the spec's own value
/// would be: numbers, words, calls NAME(ARG=VALUE, ...) of the entries `p` takes, and for a formula
/// an expression in its variables (`0.5 * n / N`).
/// ppi::UsageError "SHOWN=TEXT: why (expected ...)" otherwise, `shown` naming where the text came
/// from ("--set pbvi.beliefs", "--beliefs").
Value parse_setting(const Param& p, const std::string& text, const Registry& registry, const std::string& shown);

/// Sets parameter `o.name` of `call` to `o.value`, checked against the parameter's type and range
/// (ppi::UsageError naming the key otherwise). The call's cross-parameter checks are not run.
void set_setting(ResolvedCall& call, const Registry& registry, const Override& o);

/// Applies every assignment in order, then checks each changed block once, so settings that only
/// fit together may come in any order; on an error (ppi::UsageError naming the key) the spec is
/// left as it was.
void apply_overrides(CheckedSpec& spec, const Registry& registry, const std::vector<std::string>& assignments);

}  // namespace ppi::lang
