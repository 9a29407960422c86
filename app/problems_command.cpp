#include <fmt/format.h>

#include "app/command.hpp"
#include "stdlib/domains/builtin.hpp"

namespace ppi::cli {

Action add_problems_command(CLI::App& app, const GlobalOptions& g) {
  (void)app;
  return [&g] {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& info : domains::builtin_problems()) {
      const Pomdp p = domains::make_builtin(info.name);
      list.push_back({{"name", info.name},
                      {"states", p.num_states()},
                      {"actions", p.num_actions()},
                      {"observations", p.num_observations()},
                      {"description", info.description},
                      {"source", info.source}});
      say(g, fmt::format("builtin:{:<14} {:>6} states {:>4} actions {:>4} observations  {}\n", info.name,
                         p.num_states(), p.num_actions(), p.num_observations(), info.description));
    }
    if (g.json) emit_json(list);
    return 0;
  };
}

}  // namespace ppi::cli
