#include "stdlib/domains/image_search.hpp"

#include <array>
#include <vector>

#include <fmt/format.h>

#include "stdlib/domains/model_builder.hpp"

namespace ppi::domains {
namespace {

constexpr int kImage = 8;
constexpr int kTargets = kImage * kImage;
constexpr int kLevels = 4;
constexpr int kFilters = 3;
constexpr std::array<int, kLevels + 1> kFirstWindow = {0, 1, 5, 21, 85};  // rank of a level's first window
constexpr int kWindows = kFirstWindow[kLevels];
constexpr int kTerminal = kTargets * kFilters * kWindows;  // 16320
constexpr int kOutside = 4;                                 // observation index of "outside"
constexpr int kSymbols = 5;

constexpr double kFoundReward = 500.0;
constexpr double kWrongSubmit = -250.0;

enum Action { kRun, kSubmit, kFilter1, kFilter2, kFilter3, kZoom1, kZoom2, kZoom3, kZoom4, kZoomOut, kNumActions };

struct Window {
  int level;   // 1..4
  int wx, wy;  // 1..2^(level-1)
};

int side(int level) { return kImage >> (level - 1); }
int per_row(int level) { return 1 << (level - 1); }
int rank(const Window& w) { return kFirstWindow[static_cast<std::size_t>(w.level - 1)] + (w.wx - 1) * per_row(w.level) + (w.wy - 1); }

Window window_of_rank(int r) {
  int level = 1;
  while (r >= kFirstWindow[static_cast<std::size_t>(level)]) ++level;
  const int i = r - kFirstWindow[static_cast<std::size_t>(level - 1)];
  return {level, i / per_row(level) + 1, i % per_row(level) + 1};
}

int state_of(int tx, int ty, int f, const Window& w) {
  return (tx - 1) + kImage * (ty - 1) + kTargets * (f - 1) + kTargets * kFilters * rank(w);
}

/// 0..3 for quadrants 1..4, kOutside when the target is not in the window.
int quadrant(int tx, int ty, const Window& w) {
  const int n = side(w.level);
  const int x0 = (w.wx - 1) * n, y0 = (w.wy - 1) * n;  // the window covers x0+1 .. x0+n
  if (tx <= x0 || tx > x0 + n || ty <= y0 || ty > y0 + n) return kOutside;
  if (n == 1) return 0;
  return (tx > x0 + n / 2 ? 1 : 0) + (ty > y0 + n / 2 ? 2 : 0);
}

Window zoom_in(const Window& w, int q) {  // q = 0..3
  if (w.level == kLevels) return w;
  return {w.level + 1, 2 * w.wx - 1 + (q % 2), 2 * w.wy - 1 + (q / 2)};
}

Window zoom_out(const Window& w) {
  if (w.level == 1) return w;
  return {w.level - 1, (w.wx + 1) / 2, (w.wy + 1) / 2};
}

}  // namespace

Pomdp image_search() {
  std::vector<std::string> states;
  states.reserve(kTerminal + 1);
  for (int r = 0; r < kWindows; ++r) {
    const Window w = window_of_rank(r);
    for (int f = 1; f <= kFilters; ++f)
      for (int ty = 1; ty <= kImage; ++ty)
        for (int tx = 1; tx <= kImage; ++tx) states.push_back(fmt::format("t{}{}-k{}w{}{}-f{}", tx, ty, w.level, w.wx, w.wy, f));
  }
  states.emplace_back("submitted");
  ModelBuilder m(std::move(states),
                 {"run-filter", "submit", "filter1", "filter2", "filter3", "zoom1", "zoom2", "zoom3", "zoom4", "zoom-out"},
                 {"q1", "q2", "q3", "q4", "outside"}, 0.95);

  auto uniform_symbol = [&](int a, int s2) {
    for (int o = 0; o < kSymbols; ++o) m.observe(a, s2, o, 1.0 / kSymbols);
  };
  for (int r = 0; r < kWindows; ++r) {
    const Window w = window_of_rank(r);
    for (int f = 1; f <= kFilters; ++f)
      for (int ty = 1; ty <= kImage; ++ty)
        for (int tx = 1; tx <= kImage; ++tx) {
          const int s = state_of(tx, ty, f, w);
          const int q = quadrant(tx, ty, w);
          m.transition(kRun, s, s, 1.0);
          m.reward(s, kRun, -static_cast<double>(1 << (2 * (kLevels - w.level))));
          if (f == w.level) m.observe(kRun, s, q, 1.0);
          else uniform_symbol(kRun, s);
          m.transition(kSubmit, s, kTerminal, 1.0);
          m.reward(s, kSubmit, w.level == kLevels && q != kOutside ? kFoundReward : kWrongSubmit);
          for (int g = 1; g <= kFilters; ++g) m.transition(kFilter1 + g - 1, s, state_of(tx, ty, g, w), 1.0);
          for (int z = 0; z < 4; ++z) m.transition(kZoom1 + z, s, state_of(tx, ty, f, zoom_in(w, z)), 1.0);
          m.transition(kZoomOut, s, state_of(tx, ty, f, zoom_out(w)), 1.0);
          for (int a = kSubmit; a < kNumActions; ++a) uniform_symbol(a, s);
        }
  }
  for (int a = 0; a < kNumActions; ++a) {
    m.transition(a, kTerminal, kTerminal, 1.0);
    uniform_symbol(a, kTerminal);
  }
  for (int t = 0; t < kTargets; ++t) m.start(t, 1.0 / kTargets);  // level 1, filter 1: the first 64 states
  return m.build();
}

}  // namespace ppi::domains
