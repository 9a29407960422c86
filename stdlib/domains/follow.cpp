#include "stdlib/domains/follow.hpp"

#include <array>
#include <cstdlib>

#include <fmt/format.h>

#include "stdlib/domains/model_builder.hpp"

namespace ppi::domains {
namespace {

constexpr int kSide = 5;
constexpr int kCentre = 3;
constexpr int kLost = kSide * kSide;

enum Move { kNone, kN, kS, kE, kW, kNumMoves };
constexpr std::array<int, kNumMoves> kDx = {0, 0, 0, 1, -1};
constexpr std::array<int, kNumMoves> kDy = {0, -1, 1, 0, 0};
constexpr std::array<double, kNumMoves> kPersonMove = {0.3, 0.4, 0.2, 0.05, 0.05};

enum Obs { kSame, kObsN, kObsS, kObsE, kObsW, kOut };
constexpr double kSeen = 0.8;

constexpr double kCentreReward = 10.0;
constexpr double kInnerReward = 0.0;
constexpr double kBorderReward = -1.0;
constexpr double kLostReward = -20.0;

int state_of(int x, int y) { return (x - 1) + kSide * (y - 1); }
bool inside(int x, int y) { return x >= 1 && x <= kSide && y >= 1 && y <= kSide; }

Obs direction_seen(int x, int y) {
  if (x == kCentre && y == kCentre) return kSame;
  if (std::abs(x - kCentre) >= std::abs(y - kCentre)) return x < kCentre ? kObsW : kObsE;
  return y < kCentre ? kObsN : kObsS;
}

}  // namespace

Pomdp follow() {
  std::vector<std::string> states;
  for (int y = 1; y <= kSide; ++y)
    for (int x = 1; x <= kSide; ++x) states.push_back(fmt::format("x{}y{}", x, y));
  states.emplace_back("lost");
  ModelBuilder m(std::move(states), {"none", "N", "S", "E", "W"}, {"same", "N", "S", "E", "W", "out"}, 0.95);
  const int start = state_of(1, 1);
  for (int y = 1; y <= kSide; ++y)
    for (int x = 1; x <= kSide; ++x) {
      const int s = state_of(x, y);
      for (int a = 0; a < kNumMoves; ++a)
        for (int b = 0; b < kNumMoves; ++b) {
          const int nx = x + kDx[static_cast<std::size_t>(a)] + kDx[static_cast<std::size_t>(b)];
          const int ny = y + kDy[static_cast<std::size_t>(a)] + kDy[static_cast<std::size_t>(b)];
          m.transition(a, s, inside(nx, ny) ? state_of(nx, ny) : kLost, kPersonMove[static_cast<std::size_t>(b)]);
        }
      m.observe_all(s, direction_seen(x, y), kSeen);
      m.observe_all(s, kOut, 1.0 - kSeen);
      const bool centre = x == kCentre && y == kCentre;
      const bool border = x == 1 || x == kSide || y == 1 || y == kSide;
      m.reward_all(s, centre ? kCentreReward : border ? kBorderReward : kInnerReward);
    }
  for (int a = 0; a < kNumMoves; ++a) m.transition(a, kLost, start, 1.0);
  m.observe_all(kLost, kOut, 1.0);
  m.reward_all(kLost, kLostReward);
  m.start(start, 1.0);
  return m.build();
}

}  // namespace ppi::domains
