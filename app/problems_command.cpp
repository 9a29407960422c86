#include <fmt/format.h>

#include <algorithm>

#include "app/command.hpp"
#include "engine/registry.hpp"
#include "runtime/world_simulator.hpp"
#include "stdlib/domains/builtin.hpp"

namespace ppi::cli {

Action add_problems_command(CLI::App& app, const GlobalOptions& g) {
  (void)app;
  return [&g] {
    nlohmann::json list = nlohmann::json::array();
    std::size_t width = 0;
    for (const auto& info : domains::builtin_problems()) width = std::max(width, info.name.size());
    for (const auto& info : domains::builtin_problems()) {
      const Pomdp p = domains::make_builtin(info.name);
      nlohmann::json params = nlohmann::json::array();
      std::string signature;
      for (const auto& prm : info.params) {
        params.push_back({{"name", prm.name}, {"default", prm.default_value}, {"help", prm.help}});
        if (prm.choices.empty()) params.back()["range"] = {prm.min, prm.max};
        else params.back()["choices"] = prm.choices;
        signature += fmt::format("{}{}={}", signature.empty() ? "" : ", ", prm.name, prm.default_value);
      }
      const std::string ends = domains::builtin_episode_end(info.name, p, EpisodeEndRule::task).describe(p);
      const std::string ends_reset = domains::builtin_episode_end(info.name, p, EpisodeEndRule::reset).describe(p);
      list.push_back({{"name", info.name},
                      {"episode_end", ends},
                      {"episode_end_reset", ends_reset},
                      {"states", p.num_states()},
                      {"actions", p.num_actions()},
                      {"observations", p.num_observations()},
                      {"description", info.description},
                      {"source", info.source},
                      {"parameters", params}});
      say(g, fmt::format("builtin:{:<{}} {:>6} states {:>3} actions {:>3} observations  {}\n", info.name, width,
                         p.num_states(), p.num_actions(), p.num_observations(), info.description));
      if (!signature.empty()) say(g, fmt::format("        {:<{}} parameters: {}\n", "", width, signature));
      say(g, fmt::format("        {:<{}} an episode ends {} (the task){}\n", "", width, ends,
                         ends_reset == ends ? "" : fmt::format("; with episode_end = reset, {}", ends_reset)));
    }
    // The worlds known only as simulators, built with their defaults (spec only: `environment w = NAME(...)`).
    const Registry& registry = default_registry();
    for (const Entry* e : registry.entries(EntryKind::environment)) {
      if (!e->environment().simulator) continue;
      const auto world = e->environment().simulator(complete_call(registry, EntryKind::environment, e->name), EpisodeEndRule::task);
      const WorldSymbols& sym = world->symbols();
      list.push_back({{"name", e->name},
                      {"kind", "simulator"},
                      {"episode_end", world->episode_end()},
                      {"actions", sym.num_actions()},
                      {"observations", sym.num_observations()},
                      {"rewards", sym.rewards},
                      {"description", e->doc},
                      {"signature", e->signature()}});
      say(g, fmt::format("{:<{}}  simulator {:>3} actions {:>3} observations  {}\n", e->name, width + 8, sym.num_actions(),
                         sym.num_observations(), e->doc));
      say(g, fmt::format("        {:<{}} {} (in a spec only)\n", "", width, e->signature()));
      say(g, fmt::format("        {:<{}} an episode ends {} (the task)\n", "", width, world->episode_end()));
    }
    if (g.json) emit_json(list);
    return 0;
  };
}

}  // namespace ppi::cli
