#include "stdlib/domains/grid_navigation.hpp"

#include <algorithm>
#include <array>

#include <fmt/format.h>

namespace ppi::domains::grid_navigation {
namespace {

constexpr std::array<int, kNumActions> kDx = {1, -1, 0, 0};
constexpr std::array<int, kNumActions> kDy = {0, 0, 1, -1};
/// The two directions perpendicular to each action.
constexpr std::array<std::array<int, 2>, kNumActions> kPerpendicular = {
    {{kSouth, kNorth}, {kSouth, kNorth}, {kEast, kWest}, {kEast, kWest}}};
const std::vector<std::pair<int, int>> kBadCells = {{3, 3}, {2, 4}, {1, 5}};

bool is_obstacle(const Layout& layout, int x, int y) {
  return std::find(layout.obstacles.begin(), layout.obstacles.end(), std::pair{x, y}) != layout.obstacles.end();
}

bool is_open(const Layout& layout, int x, int y) {
  return x >= 1 && x <= layout.size && y >= 1 && y <= layout.size && !is_obstacle(layout, x, y);
}

}  // namespace

std::vector<std::string> action_names() { return {"east", "west", "south", "north"}; }

int state_of(const Layout& layout, int x, int y) { return (x - 1) + layout.size * (y - 1); }

int num_states(const Layout& layout) { return layout.size * layout.size + (layout.terminal ? 1 : 0); }

int terminal_state(const Layout& layout) { return layout.size * layout.size; }

int wall_code(const Layout& layout, int x, int y) {
  return (is_open(layout, x, y + 1) ? 0 : 1) + (is_open(layout, x, y - 1) ? 0 : 2) +
         (is_open(layout, x + 1, y) ? 0 : 4) + (is_open(layout, x - 1, y) ? 0 : 8);
}

std::vector<std::string> wall_code_names() {
  std::vector<std::string> names;
  for (int code = 0; code < 16; ++code) {
    std::string sides;
    if (code & 2) sides += 'N';
    if (code & 4) sides += 'E';
    if (code & 1) sides += 'S';
    if (code & 8) sides += 'W';
    names.push_back("walls-" + (sides.empty() ? std::string("none") : sides));
  }
  return names;
}

ModelBuilder make_builder(const Layout& layout, std::vector<std::string> observation_names) {
  std::vector<std::string> states;
  for (int y = 1; y <= layout.size; ++y)
    for (int x = 1; x <= layout.size; ++x) states.push_back(fmt::format("x{}y{}", x, y));
  if (layout.terminal) states.emplace_back("done");
  ModelBuilder m(std::move(states), action_names(), std::move(observation_names), 0.95);

  const int goal = state_of(layout, layout.size, layout.size);
  for (int y = 1; y <= layout.size; ++y)
    for (int x = 1; x <= layout.size; ++x) {
      const int s = state_of(layout, x, y);
      const bool bad = std::find(kBadCells.begin(), kBadCells.end(), std::pair{x, y}) != kBadCells.end();
      m.reward_all(s, s == goal ? kGoalReward : bad ? kBadCellReward : kStepReward);
      for (int a = 0; a < kNumActions; ++a) {
        if (is_obstacle(layout, x, y)) {
          m.transition(a, s, s, 1.0);
          continue;
        }
        if (s == goal && layout.terminal) {
          m.transition(a, s, terminal_state(layout), 1.0);
          continue;
        }
        auto move = [&](int direction, double p) {
          const int nx = x + kDx[static_cast<std::size_t>(direction)];
          const int ny = y + kDy[static_cast<std::size_t>(direction)];
          m.transition(a, s, is_open(layout, nx, ny) ? state_of(layout, nx, ny) : s, p);
        };
        move(a, kMoveSuccess);
        for (int side : kPerpendicular[static_cast<std::size_t>(a)]) move(side, (1.0 - kMoveSuccess) / 2);
      }
    }
  if (layout.terminal)
    for (int a = 0; a < kNumActions; ++a) m.transition(a, terminal_state(layout), terminal_state(layout), 1.0);
  m.start(state_of(layout, 1, 1), 1.0);
  return m;
}

}  // namespace ppi::domains::grid_navigation
