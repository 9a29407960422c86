#include "lang/overrides.hpp"

#include <fmt/format.h>

#include "engine/overrides.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi::lang {

void apply_overrides(CheckedSpec& spec, const Registry& registry, const std::vector<std::string>& assignments) {
  CheckedSpec s = spec;
  std::vector<std::pair<ResolvedCall*, std::string>> changed;
  for (const std::string& text : assignments) {
    const Override o = Override::parse(text);
    ResolvedCall* target = o.block == "experiment" ? &s.experiment.value : o.block == "infer" ? &s.infer.value : nullptr;
    for (ResolvedCall& planner : s.planners)
      if (!target && planner.entry == o.block) target = &planner;
    if (!target)
      throw UsageError(fmt::format("--set {}: '{}' is not a block of this spec (experiment, infer, or a planner of the plan chain)", o.key,
                                   o.block));
    set_setting(*target, registry, o);
    changed.emplace_back(target, text);
  }
  for (const auto& [call, key] : changed) validate_settings(*call, registry, key);
  // The default coupling depends on the approach's settings (its schedule spans the burn-in).
  const Entry* approach = registry.find(EntryKind::approach, s.infer.value.entry);
  if (s.coupling && s.coupling->defaulted && approach && approach->approach.default_coupling)
    if (auto c = approach->approach.default_coupling(registry, s.infer.value)) s.coupling->value = std::move(*c);
  spec = std::move(s);
}

}  // namespace ppi::lang
