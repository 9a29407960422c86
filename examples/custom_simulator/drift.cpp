#include "drift.hpp"

#include <boost/random/normal_distribution.hpp>

#include <algorithm>
#include <memory>

namespace drift {
namespace {

constexpr int kRight = 1;  // action 0 is left
constexpr double kStepReward = -1, kGoalReward = 10;

/// One episode: the cart's position is the hidden state.
class DriftEpisode final : public ppi::WorldEpisode {
 public:
  DriftEpisode(const DriftSettings& settings, bool task_ends_episode, ppi::Rng& rng)
      : settings_(settings), task_ends_episode_(task_ends_episode), x_(0.2 * ppi::uniform01(rng)) {}

  ppi::WorldStep step(int action, ppi::Rng& rng) override {
    boost::random::normal_distribution<double> noise(0.0, settings_.noise);
    x_ += (action == kRight ? settings_.push : -settings_.push) + noise(rng);
    x_ = std::max(x_, 0.0);
    ppi::WorldStep out;
    const bool arrived = x_ >= 1.0;
    out.reward = arrived ? kGoalReward : kStepReward;
    out.done = arrived && task_ends_episode_;
    if (arrived) x_ = 0.2 * ppi::uniform01(rng);  // back to the start when the episode goes on
    out.observation = sense(rng);
    return out;
  }

 private:
  /// The zone of x, or a neighbouring one with probability `sensor`.
  int sense(ppi::Rng& rng) const {
    const int zone = std::min(2, static_cast<int>(3 * x_));
    if (ppi::uniform01(rng) >= settings_.sensor) return zone;
    if (zone == 0) return 1;
    if (zone == 2) return 1;
    return ppi::uniform01(rng) < 0.5 ? 0 : 2;
  }

  DriftSettings settings_;
  bool task_ends_episode_;
  double x_;
};

}  // namespace

DriftWorld::DriftWorld(DriftSettings settings, bool task_ends_episode)
    : settings_(settings), task_ends_episode_(task_ends_episode) {
  symbols_.action_names = {"left", "right"};
  symbols_.observation_names = {"near", "middle", "far"};
  symbols_.rewards = {kStepReward, kGoalReward};
  symbols_.discount = 0.95;
}

std::unique_ptr<ppi::WorldEpisode> DriftWorld::reset(ppi::Rng& rng) const {
  return std::make_unique<DriftEpisode>(settings_, task_ends_episode_, rng);
}

std::string DriftWorld::episode_end() const {
  return task_ends_episode_ ? "when the cart reaches the far end (the +10)" : "never (the step cap only)";
}

void register_drift(ppi::Registry& registry) {
  ppi::Entry e;
  e.name = "drift";
  e.doc = "a cart on a line pushed left or right with noise, seen through a three-zone sensor (a simulator)";
  e.example = "environment cart = drift(noise = 0.05);";
  e.params = {ppi::Param::real("push", "how far a push moves the cart (the line is 1 long)").range(0.01, 1).defaults_to(0.1),
              ppi::Param::real("noise", "standard deviation of each move").at_least(0).defaults_to(0.03),
              ppi::Param::real("sensor", "probability that the sensor reports a neighbouring zone").range(0, 1).defaults_to(0.1)};
  e.environment().simulator = [](const ppi::ResolvedCall& c, ppi::EpisodeEndRule rule) {
    const DriftSettings s{c.number("push"), c.number("noise"), c.number("sensor")};
    return std::make_shared<const DriftWorld>(s, rule != ppi::EpisodeEndRule::cap);
  };
  registry.register_environment(std::move(e));
}

}  // namespace drift
