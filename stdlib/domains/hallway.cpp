#include "stdlib/domains/hallway.hpp"

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "stdlib/domains/model_builder.hpp"

namespace ppi::domains {
namespace {

// Headings, clockwise; y grows southwards (down the map).
enum Heading { kN, kE, kS, kW, kHeadings };
constexpr std::array<int, kHeadings> kDx = {0, 1, 0, -1};
constexpr std::array<int, kHeadings> kDy = {-1, 0, 1, 0};
constexpr std::array<char, kHeadings> kHeadingName = {'N', 'E', 'S', 'W'};
// Relative sides, as offsets added to the heading.
constexpr int kAhead = 0, kRight = 1, kBehind = 2, kLeft = 3;

enum Action { kStay, kForward, kTurnRight, kTurnAround, kTurnLeft, kNumActions };

// LCK95 noise, as in Cassandra's files.
constexpr double kForwardAhead = 0.8, kForwardSlip = 0.05, kForwardBack = 0.05;  // remaining 0.05: no move
constexpr double kTurnIntended = 0.7, kTurnOther = 0.1;
constexpr double kAroundIntended = 0.6, kAroundQuarter = 0.15, kAroundNone = 0.1;
constexpr double kWallSeen = 0.9, kOpeningSeenAsWall = 0.05;

/// Heading distribution of one turn action: probability of ending at heading + offset.
constexpr std::array<std::array<double, kHeadings>, kNumActions> kTurn = {{
    {1.0, 0.0, 0.0, 0.0},                                         // stay
    {0.0, 0.0, 0.0, 0.0},                                         // forward (not a turn)
    {kTurnOther, kTurnIntended, kTurnOther, kTurnOther},          // turn-right
    {kAroundNone, kAroundQuarter, kAroundIntended, kAroundQuarter},  // turn-around
    {kTurnOther, kTurnOther, kTurnOther, kTurnIntended},          // turn-left
}};

struct Hall {
  std::vector<std::string> map;  ///< '*' a cell, '+' the goal cell
  bool landmarks;                ///< a landmark in each alcove, seen from the corridor facing south
};

Pomdp build(const Hall& hall) {
  std::vector<std::pair<int, int>> cells;  // (x, y), row by row
  std::map<std::pair<int, int>, int> index;
  int goal = -1;
  for (int y = 0; y < static_cast<int>(hall.map.size()); ++y)
    for (int x = 0; x < static_cast<int>(hall.map[static_cast<std::size_t>(y)].size()); ++x) {
      const char c = hall.map[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)];
      if (c != '*' && c != '+') continue;
      if (c == '+') goal = static_cast<int>(cells.size());
      index[{x, y}] = static_cast<int>(cells.size());
      cells.emplace_back(x, y);
    }
  auto neighbour = [&](int cell, int heading) {  // -1 for a wall
    const auto [x, y] = cells[static_cast<std::size_t>(cell)];
    const auto it = index.find({x + kDx[static_cast<std::size_t>(heading)], y + kDy[static_cast<std::size_t>(heading)]});
    return it == index.end() ? -1 : it->second;
  };
  // Landmark cells: corridor cells (left to right) with an alcove to the south.
  std::map<int, int> landmark_of;  // corridor cell -> landmark number
  if (hall.landmarks)
    for (int c = 0; c < static_cast<int>(cells.size()); ++c)
      if (cells[static_cast<std::size_t>(c)].second == 0 && neighbour(c, kS) >= 0)
        landmark_of.emplace(c, static_cast<int>(landmark_of.size()));

  const int num_cells = static_cast<int>(cells.size());
  std::vector<std::string> states, observations;
  for (int c = 0; c < num_cells; ++c)
    for (int h = 0; h < kHeadings; ++h) states.push_back(fmt::format("c{}-{}", c, kHeadingName[static_cast<std::size_t>(h)]));
  for (int code = 0; code < 16; ++code) {
    std::string sides;
    for (const auto& [bit, letter] : {std::pair{8, 'F'}, {4, 'R'}, {2, 'B'}, {1, 'L'}})
      if (code & bit) sides += letter;
    observations.push_back("walls-" + (sides.empty() ? std::string("none") : sides));
  }
  for (std::size_t l = 0; l < landmark_of.size(); ++l) observations.push_back(fmt::format("landmark{}", l + 1));
  observations.emplace_back("goal");
  const int goal_obs = static_cast<int>(observations.size()) - 1;
  ModelBuilder m(std::move(states), {"stay", "forward", "turn-right", "turn-around", "turn-left"},
                 std::move(observations), 0.95);

  const int S = m.num_states();
  auto state_of = [](int cell, int heading) { return kHeadings * cell + (heading % kHeadings); };
  const double restart = 1.0 / (S - kHeadings);
  Eigen::MatrixXd enter_goal = Eigen::MatrixXd::Zero(S, kNumActions);  // reward: P(s' in goal | s, a)
  auto go = [&](int a, int s, int s2, double p) {
    m.transition(a, s, s2, p);
    if (s2 / kHeadings == goal) enter_goal(s, a) += p;
  };

  for (int c = 0; c < num_cells; ++c)
    for (int h = 0; h < kHeadings; ++h) {
      const int s = state_of(c, h);
      if (c == goal) {
        for (int a = 0; a < kNumActions; ++a)
          for (int s2 = 0; s2 < S; ++s2)
            if (s2 / kHeadings != goal) go(a, s, s2, restart);
        m.observe_all(s, goal_obs, 1.0);
        continue;
      }
      m.start(s, restart);
      for (int a : {kStay, kTurnRight, kTurnAround, kTurnLeft})
        for (int turn = 0; turn < kHeadings; ++turn) go(a, s, state_of(c, h + turn), kTurn[static_cast<std::size_t>(a)][static_cast<std::size_t>(turn)]);
      // forward: (side moved to, probability, new heading relative to the old one)
      auto move = [&](int side, double p, int new_heading) {
        const int to = neighbour(c, (h + side) % kHeadings);
        go(kForward, s, to < 0 ? s : state_of(to, h + new_heading), p);
      };
      move(kAhead, kForwardAhead, kAhead);
      move(kRight, kForwardSlip, kRight);
      move(kLeft, kForwardSlip, kLeft);
      move(kBehind, kForwardBack / 2, kAhead);
      move(kBehind, kForwardBack / 2, kBehind);
      go(kForward, s, s, 1.0 - kForwardAhead - 2 * kForwardSlip - kForwardBack);

      if (const auto lm = landmark_of.find(c); lm != landmark_of.end() && h == kS) {
        m.observe_all(s, 16 + lm->second, 1.0);
        continue;
      }
      std::array<bool, kHeadings> wall{};  // by relative side
      for (int side = 0; side < kHeadings; ++side) wall[static_cast<std::size_t>(side)] = neighbour(c, (h + side) % kHeadings) < 0;
      for (int code = 0; code < 16; ++code) {
        double p = 1.0;
        for (const auto& [side, bit] : {std::pair{kAhead, 8}, {kRight, 4}, {kBehind, 2}, {kLeft, 1}}) {
          const bool reported = (code & bit) != 0;
          const double p_report = wall[static_cast<std::size_t>(side)] ? kWallSeen : kOpeningSeenAsWall;
          p *= reported ? p_report : 1.0 - p_report;
        }
        m.observe_all(s, code, p);
      }
    }
  for (int s = 0; s < S; ++s)
    for (int a = 0; a < kNumActions; ++a) m.reward(s, a, enter_goal(s, a));
  return m.build();
}

}  // namespace

Pomdp hallway() {
  return build({{"***********",  //
                 "  * * * + "},
                true});
}

Pomdp hallway2() {
  return build({{" *****",   //
                 "** * **",  //
                 " * * *",   //
                 "** * *+",  //
                 " *****"},
                false});
}

}  // namespace ppi::domains
