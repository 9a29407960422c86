#pragma once
// `--set BLOCK.NAME=VALUE` on a checked spec: the settings of `experiment`, `infer` and the
// planners of the `plan` chain, checked as the spec's own values are (engine/overrides.hpp), then
// the defaults that depend on them filled in again: the approach's default coupling, whose
// tempering schedule spans the burn-in (geometric from 0.1 to 10), follows an overridden `infer.burnin`. Lower
// the spec again afterwards (lang::lower) to get its graph and program.
#include <string>
#include <vector>

#include "engine/registry.hpp"
#include "lang/check.hpp"

namespace ppi::lang {

/// Applies every assignment in order, then checks each changed block once; on an error
/// (ppi::UsageError naming the key) the spec is left as it was.
void apply_overrides(CheckedSpec& spec, const Registry& registry, const std::vector<std::string>& assignments);

}  // namespace ppi::lang
