#include "stdlib/domains/multicolored_gridworld.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "stdlib/domains/grid_navigation.hpp"

namespace ppi::domains {
namespace {

constexpr int kColours = 4;

int cell_colour(int x, int y) { return ((x - 1) + 2 * (y - 1)) % kColours; }

}  // namespace

Pomdp multicolored_gridworld(int size, ColourMode colours) {
  namespace g = grid_navigation;
  if (size < 5) throw std::invalid_argument("multicolored_gridworld needs size >= 5 (the bad cells reach (1,5))");
  const g::Layout layout{size, {}, true};
  std::vector<std::string> observations;
  for (const std::string& walls : g::wall_code_names())
    for (int c = 0; c < kColours; ++c) observations.push_back(fmt::format("{}-c{}", walls, c));
  ModelBuilder m = g::make_builder(layout, std::move(observations));

  // What state s2 (displayed as cell (x, y)) emits after action a.
  auto emit = [&](int s2, int x, int y) {
    const int walls = g::wall_code(layout, x, y);
    for (int a = 0; a < g::kNumActions; ++a) switch (colours) {
        case ColourMode::kCell: m.observe(a, s2, kColours * walls + cell_colour(x, y), 1.0); break;
        case ColourMode::kAction: m.observe(a, s2, kColours * walls + a, 1.0); break;
        case ColourMode::kRandom:
          for (int c = 0; c < kColours; ++c) m.observe(a, s2, kColours * walls + c, 1.0 / kColours);
          break;
      }
  };
  for (int y = 1; y <= size; ++y)
    for (int x = 1; x <= size; ++x) emit(g::state_of(layout, x, y), x, y);
  emit(g::terminal_state(layout), size, size);
  return m.build();
}

}  // namespace ppi::domains
