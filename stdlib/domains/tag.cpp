#include "stdlib/domains/tag.hpp"

#include <array>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "stdlib/domains/model_builder.hpp"

namespace ppi::domains {
namespace {

constexpr int kCells = 29;
constexpr int kTagged = kCells;  // opponent index meaning "tagged"
constexpr int kOpp = kCells + 1;

enum Action { kNorth, kSouth, kEast, kWest, kCatch, kNumActions };
constexpr std::array<int, 4> kDx = {0, 0, 1, -1};
constexpr std::array<int, 4> kDy = {1, -1, 0, 0};

constexpr double kMoveCost = -1.0;
constexpr double kCatchReward = 10.0;
constexpr double kMissPenalty = -10.0;
constexpr double kStepAway = 0.4;  // per axis; 0.2 stays

std::pair<int, int> cell_xy(int c) {
  if (c < 20) return {c % 10, c / 10};
  return {5 + (c - 20) % 3, 2 + (c - 20) / 3};
}

int cell_at(int x, int y) {  // -1 for a wall
  if (y == 0 || y == 1) return x >= 0 && x < 10 ? 10 * y + x : -1;
  if (y >= 2 && y <= 4) return x >= 5 && x <= 7 ? 20 + 3 * (y - 2) + (x - 5) : -1;
  return -1;
}

int step(int c, int dx, int dy) {
  const auto [x, y] = cell_xy(c);
  const int to = cell_at(x + dx, y + dy);
  return to < 0 ? c : to;
}

/// Opponent's next-cell distribution when the robot is at `robot` (before its move).
std::map<int, double> opponent_moves(int robot, int opp) {
  std::map<int, double> next;
  next[opp] += 1.0 - 2 * kStepAway;
  const auto [rx, ry] = cell_xy(robot);
  const auto [ox, oy] = cell_xy(opp);
  for (const auto& [r, o, axis] : {std::tuple{rx, ox, 0}, std::tuple{ry, oy, 1}}) {
    auto go = [&, axis = axis](int sign, double p) {
      next[axis == 0 ? step(opp, sign, 0) : step(opp, 0, sign)] += p;
    };
    if (o > r) go(+1, kStepAway);
    else if (o < r) go(-1, kStepAway);
    else go(+1, kStepAway / 2), go(-1, kStepAway / 2);
  }
  return next;
}

/// TagAvoid.pomdp's irregular opponent rows: (robot, opponent) → next opponent cell, as printed.
std::map<std::pair<int, int>, std::vector<std::pair<int, double>>> sarsop_rows() {
  return {
      {{19, 19}, {{19, 0.5}, {9, 0.25}, {18, 0.25}}},
      {{27, 27}, {{27, 0.5}, {24, 0.166667}, {26, 0.166667}, {28, 0.166667}}},
      {{25, 23}, {{23, 0.6}, {20, 0.2}, {25, 0.2}}},
      {{27, 24}, {{24, 0.4}, {21, 0.2}, {23, 0.2}, {25, 0.2}}},
  };
}

}  // namespace

Pomdp tag(TagVariant variant) {
  std::vector<std::string> states, observations;
  for (int s = 0; s < kCells * kOpp; ++s) states.push_back(fmt::format("s{}", s));
  for (int c = 0; c < kCells; ++c) observations.push_back(fmt::format("o{}", c));
  observations.emplace_back("yes");
  const int yes = kCells;
  ModelBuilder m(std::move(states), {"North", "South", "East", "West", "Catch"}, std::move(observations), 0.95);
  auto state_of = [](int robot, int opp) { return robot * kOpp + opp; };
  const auto irregular = sarsop_rows();

  for (int robot = 0; robot < kCells; ++robot) {
    const int tagged = state_of(robot, kTagged);
    for (int a = 0; a < kNumActions; ++a) {
      m.transition(a, tagged, tagged, 1.0);
      m.observe(a, tagged, robot, 1.0);
      m.reward(tagged, a, a == kCatch ? 0.0 : kMoveCost);
    }
    for (int opp = 0; opp < kCells; ++opp) {
      const int s = state_of(robot, opp);
      // Observation on arriving in s.
      for (int a = 0; a < kNumActions; ++a) m.observe(a, s, a != kCatch && robot == opp ? yes : robot, 1.0);
      // Catch.
      m.transition(kCatch, s, robot == opp ? tagged : s, 1.0);
      m.reward(s, kCatch, robot == opp ? kCatchReward : kMissPenalty);
      // Moves.
      std::vector<std::pair<int, double>> opp_next;
      if (const auto it = irregular.find({robot, opp}); variant == TagVariant::kSarsop && it != irregular.end()) {
        double total = 0.0;
        for (const auto& [c, p] : it->second) total += p;
        for (const auto& [c, p] : it->second) opp_next.emplace_back(c, p / total);
      } else {
        for (const auto& [c, p] : opponent_moves(robot, opp)) opp_next.emplace_back(c, p);
      }
      for (int a = 0; a < kCatch; ++a) {
        const int robot_next = step(robot, kDx[static_cast<std::size_t>(a)], kDy[static_cast<std::size_t>(a)]);
        for (const auto& [c, p] : opp_next) m.transition(a, s, state_of(robot_next, c), p);
        m.reward(s, a, kMoveCost);
      }
      m.start(s, 1.0 / (kCells * kCells));
    }
  }
  return m.build();
}

}  // namespace ppi::domains
