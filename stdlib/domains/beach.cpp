#include "stdlib/domains/beach.hpp"

#include <array>

#include <fmt/format.h>

#include "stdlib/domains/model_builder.hpp"

namespace ppi::domains {
namespace {

constexpr int kSide = 5;
constexpr int kCentre = 3;
enum Heading { kU, kD, kL, kR, kHeadings };
constexpr std::array<char, kHeadings> kHeadingName = {'U', 'D', 'L', 'R'};
// δ of the headings and of the actions aU aD aL aR aX.
constexpr std::array<int, 5> kDi = {0, 0, -1, 1, 0};
constexpr std::array<int, 5> kDj = {-1, 1, 0, 0, 0};
constexpr double kKeepHeading = 0.925;
constexpr double kTurn = (1.0 - kKeepHeading) / 3;

int state_of(int i, int j, int d) { return kHeadings * (kSide * (i - 1) + (j - 1)) + d; }
int wrap(int v) { return (v - 1 + kSide) % kSide + 1; }

}  // namespace

Pomdp beach() {
  std::vector<std::string> states;
  for (int i = 1; i <= kSide; ++i)
    for (int j = 1; j <= kSide; ++j)
      for (int d = 0; d < kHeadings; ++d) states.push_back(fmt::format("S{}{}{}", i, j, kHeadingName[static_cast<std::size_t>(d)]));
  ModelBuilder m(std::move(states), {"aU", "aD", "aL", "aR", "aX"}, {"b", "B"}, 0.95);
  enum Obs { kNotSeen, kSeen };
  for (int i = 1; i <= kSide; ++i)
    for (int j = 1; j <= kSide; ++j) {
      const bool centred = i == kCentre && j == kCentre;
      for (int d = 0; d < kHeadings; ++d) {
        const int s = state_of(i, j, d);
        for (int a = 0; a < m.num_actions(); ++a)
          for (int d2 = 0; d2 < kHeadings; ++d2) {
            const auto h = static_cast<std::size_t>(d2), mv = static_cast<std::size_t>(a);
            m.transition(a, s, state_of(wrap(i + kDi[h] - kDi[mv]), wrap(j + kDj[h] - kDj[mv]), d2),
                         d2 == d ? kKeepHeading : kTurn);
          }
        m.observe_all(s, centred ? kSeen : kNotSeen, 1.0);
        m.reward_all(s, centred ? 1.0 : 0.0);
      }
    }
  m.start(state_of(kCentre, kCentre, kU), 1.0);
  return m.build();
}

}  // namespace ppi::domains
