#include "stdlib/domains/gridworld.hpp"

#include "stdlib/domains/grid_navigation.hpp"

namespace ppi::domains {

Pomdp gridworld(GridworldVariant variant) {
  namespace g = grid_navigation;
  const g::Layout layout{5, {{2, 2}}, variant == GridworldVariant::kTerminal26};
  ModelBuilder m = g::make_builder(layout, g::wall_code_names());
  for (int y = 1; y <= layout.size; ++y)
    for (int x = 1; x <= layout.size; ++x) m.observe_all(g::state_of(layout, x, y), g::wall_code(layout, x, y), 1.0);
  if (layout.terminal) m.observe_all(g::terminal_state(layout), g::wall_code(layout, layout.size, layout.size), 1.0);
  return m.build();
}

}  // namespace ppi::domains
