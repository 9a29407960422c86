#pragma once
// Command-line overrides of a checked spec's settings: `ppi infer --set experiment.trials=2
// --set infer.burnin=50 --set pbvi.beliefs=100`. A key is BLOCK.NAME where BLOCK is
// `experiment`, `infer` (the approach's settings) or a planner of the `plan` chain (`pbvi`,
// `bpi`, `qmdp`); the value is checked against the parameter's type and range exactly as the
// spec's own value would be, and the block's cross-parameter checks run again.
#include <string>
#include <string_view>

#include "engine/factor_graph.hpp"
#include "engine/registry.hpp"

namespace ppi {

/// Applies one override `KEY=VALUE`; ppi::UsageError with a sentence on a malformed key, an
/// unknown block or parameter, or a value of the wrong type or range.
void apply_override(FactorGraph& graph, const Registry& registry, std::string_view assignment);

}  // namespace ppi
