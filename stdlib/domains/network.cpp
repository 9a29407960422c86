#include "stdlib/domains/network.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include "stdlib/domains/model_builder.hpp"

namespace ppi::domains {
namespace {

constexpr int kLevels = 6;  // s000 … s100
constexpr int kCrash = kLevels;

/// Distribution of the change in load level for one action: (change, probability).
using LoadChange = std::vector<std::pair<int, double>>;

const std::array<LoadChange, 3> kLoadChange = {{
    {{-2, 0.1}, {-1, 0.1}, {0, 0.3}, {1, 0.3}, {2, 0.1}, {3, 0.1}},             // unrestrict
    {{-2, 0.1}, {-1, 0.2}, {0, 0.4}, {1, 0.2}, {2, 0.1}},                       // steady
    {{-4, 0.1}, {-2, 0.1}, {-1, 0.3}, {0, 0.3}, {1, 0.1}, {2, 0.1}},            // restrict
}};
constexpr std::array<double, kLevels> kUpProbability = {1.0, 1.0, 1.0, 0.9, 0.7, 0.5};
constexpr std::array<double, kLevels> kLoadReward = {-20.0, 0.0, 20.0, 40.000004, 60.0, 80.0};
constexpr double kCrashReward = -20.0;
constexpr double kRebootReward = -40.0;

}  // namespace

Pomdp network() {
  enum Action { kUnrestrict, kSteady, kRestrict, kReboot };
  ModelBuilder m({"s000", "s020", "s040", "s060", "s080", "s100", "crash"},
                 {"unrestrict", "steady", "restrict", "reboot"}, {"up", "down"}, 0.95);
  enum Obs { kUp, kDown };
  for (int a : {kUnrestrict, kSteady, kRestrict}) {
    for (int level = 0; level < kLevels; ++level) {
      for (const auto& [change, p] : kLoadChange[static_cast<std::size_t>(a)])
        m.transition(a, level, std::clamp(level + change, 0, kCrash), p);
      m.reward(level, a, kLoadReward[static_cast<std::size_t>(level)]);
    }
    m.transition(a, kCrash, kCrash, 1.0);
    m.reward(kCrash, a, kCrashReward);
  }
  for (int s = 0; s < m.num_states(); ++s) {
    m.transition(kReboot, s, 0, 1.0);
    m.reward(s, kReboot, kRebootReward);
    m.start(s, 1.0 / m.num_states());
  }
  for (int level = 0; level < kLevels; ++level) {
    m.observe_all(level, kUp, kUpProbability[static_cast<std::size_t>(level)]);
    m.observe_all(level, kDown, 1.0 - kUpProbability[static_cast<std::size_t>(level)]);
  }
  m.observe_all(kCrash, kDown, 1.0);
  return m.build();
}

}  // namespace ppi::domains
