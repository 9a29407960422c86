#include "stdlib/domains/rocksample.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "stdlib/domains/model_builder.hpp"

namespace ppi::domains {
namespace {

constexpr double kIllegalPenalty = -100.0;
constexpr double kGoodSample = 10.0;
constexpr double kBadSample = -10.0;

double half_efficiency(double distance) { return std::numbers::ln2 / distance; }

}  // namespace

RockSampleLayout rocksample_layout(int n, int k) {
  if (n < 2) throw std::invalid_argument(fmt::format("rocksample needs n >= 2, got {}", n));
  if (k < 0 || k >= n * n) throw std::invalid_argument(fmt::format("rocksample({}, k) needs 0 <= k < {}, got {}", n, n * n, k));
  // Trey Smith's published instances.
  if (n == 4 && k == 4) return {4, {0, 2}, {{3, 1}, {2, 1}, {1, 3}, {1, 0}}, 1.0};
  if (n == 5 && k == 5) return {5, {0, 2}, {{2, 4}, {0, 4}, {3, 3}, {2, 2}, {4, 1}}, half_efficiency(4)};
  if (n == 5 && k == 7)
    return {5, {0, 2}, {{1, 0}, {2, 1}, {1, 2}, {2, 2}, {4, 2}, {0, 3}, {3, 4}}, half_efficiency(20)};
  if (n == 7 && k == 8)
    return {7, {0, 3}, {{2, 0}, {0, 1}, {3, 1}, {6, 3}, {2, 4}, {3, 4}, {5, 5}, {1, 6}}, half_efficiency(20)};
  if (n == 10 && k == 10)
    return {10, {0, 5}, {{0, 3}, {0, 7}, {1, 8}, {3, 3}, {3, 8}, {4, 3}, {5, 8}, {6, 1}, {9, 3}, {9, 9}},
            half_efficiency(20)};
  // Any other size: a fixed pseudo-random layout (documented in the header).
  RockSampleLayout layout{n, {0, n / 2}, {}, half_efficiency(20)};
  std::vector<std::pair<int, int>> cells;
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      if (std::pair{x, y} != layout.start) cells.emplace_back(x, y);
  std::mt19937 engine(static_cast<std::mt19937::result_type>(n));
  for (int j = 0; j < k; ++j) {
    const auto remaining = static_cast<std::mt19937::result_type>(cells.size()) - static_cast<std::mt19937::result_type>(j);
    std::swap(cells[static_cast<std::size_t>(j)], cells[static_cast<std::size_t>(j) + engine() % remaining]);
    layout.rocks.push_back(cells[static_cast<std::size_t>(j)]);
  }
  return layout;
}

Pomdp rocksample(int n, int k) { return rocksample(rocksample_layout(n, k)); }

Pomdp rocksample(const RockSampleLayout& layout) {
  const int n = layout.n;
  const int k = static_cast<int>(layout.rocks.size());
  const int masks = 1 << k;
  const int terminal = n * n * masks;
  auto state_of = [&](int x, int y, int mask) { return (x * n + y) * masks + mask; };
  auto bit_of = [&](int rock) { return 1 << (k - 1 - rock); };

  std::vector<std::string> states;
  states.reserve(static_cast<std::size_t>(terminal) + 1);
  const char* sep = n > 10 ? "_" : "";
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int mask = 0; mask < masks; ++mask) {
        std::string bits;
        for (int i = 0; i < k; ++i) bits += (mask & bit_of(i)) ? '1' : '0';
        states.push_back(fmt::format("s{}{}{}{}{}", x, sep, y, sep, bits));
      }
  states.emplace_back("st");
  std::vector<std::string> actions = {"amn", "ame", "ams", "amw"};
  for (int i = 0; i < k; ++i) actions.push_back(fmt::format("ac{}", i));
  actions.emplace_back("as");
  const int sample = 4 + k;
  ModelBuilder m(std::move(states), std::move(actions), {"ogood", "obad"}, 0.95);
  enum Obs { kGood, kBad };

  // Sensor efficiency per (cell, rock).
  std::vector<double> efficiency(static_cast<std::size_t>(n * n * k));
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int i = 0; i < k; ++i) {
        const auto [rx, ry] = layout.rocks[static_cast<std::size_t>(i)];
        const double distance = std::sqrt(double((x - rx) * (x - rx) + (y - ry) * (y - ry)));
        efficiency[static_cast<std::size_t>((x * n + y) * k + i)] = std::exp(-layout.sensor_decay * distance);
      }

  constexpr int kDx[4] = {0, 1, 0, -1}, kDy[4] = {1, 0, -1, 0};  // n, e, s, w
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y) {
      int rock_here = -1;
      for (int i = 0; i < k; ++i)
        if (layout.rocks[static_cast<std::size_t>(i)] == std::pair{x, y}) rock_here = i;
      for (int mask = 0; mask < masks; ++mask) {
        const int s = state_of(x, y, mask);
        for (int d = 0; d < 4; ++d) {
          const int nx = x + kDx[d], ny = y + kDy[d];
          if (nx >= n) {
            m.transition(d, s, terminal, 1.0);
            m.reward(s, d, kRockSampleExitReward);
          } else if (nx < 0 || ny < 0 || ny >= n) {
            m.transition(d, s, terminal, 1.0);
            m.reward(s, d, kIllegalPenalty);
          } else {
            m.transition(d, s, state_of(nx, ny, mask), 1.0);
          }
          m.observe(d, s, kGood, 1.0);  // non-check actions always report ogood
        }
        for (int i = 0; i < k; ++i) {
          const int a = 4 + i;
          m.transition(a, s, s, 1.0);
          const double eta = efficiency[static_cast<std::size_t>((x * n + y) * k + i)];
          const double good = (mask & bit_of(i)) != 0 ? 1.0 : 0.0;
          const double p_good = eta * good + (1 - eta) * 0.5;  // 1/2 at η = 0, the truth at η = 1
          m.observe(a, s, kGood, printed_6_decimals(p_good));
          m.observe(a, s, kBad, printed_6_decimals(1.0 - p_good));
        }
        if (rock_here < 0) {
          m.transition(sample, s, terminal, 1.0);
          m.reward(s, sample, kIllegalPenalty);
        } else {
          const bool good = (mask & bit_of(rock_here)) != 0;
          m.transition(sample, s, state_of(x, y, mask & ~bit_of(rock_here)), 1.0);
          m.reward(s, sample, good ? kGoodSample : kBadSample);
        }
        m.observe(sample, s, kGood, 1.0);
      }
    }
  for (int a = 0; a < m.num_actions(); ++a) {
    m.transition(a, terminal, terminal, 1.0);
    m.observe(a, terminal, kGood, 1.0);
  }
  const auto [sx, sy] = layout.start;
  for (int mask = 0; mask < masks; ++mask) m.start(state_of(sx, sy, mask), 1.0 / masks);
  return m.build();
}

}  // namespace ppi::domains
