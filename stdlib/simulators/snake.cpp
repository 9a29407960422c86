#include "stdlib/simulators/snake.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ppi::simulators {
namespace {

constexpr double kEndMargin = 0.5;  // metres before the corridor's end at which the task is achieved

/// Rotates v by `angle` radians.
Eigen::Vector2d rotated(const Eigen::Vector2d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

class SnakeWorldEpisode final : public SnakeEpisode {
 public:
  SnakeWorldEpisode(const SnakeWorld& world, bool task_ends_episode, Rng& rng)
      : world_(world),
        task_ends_episode_(task_ends_episode),
        body_(world.settings().body, world.corridor(), world.settings().start,
              world.settings().start_jitter * (2 * uniform01(rng) - 1)),
        along_(world.corridor().place(body_.head()).along) {}

  WorldStep step(int action, Rng&) override {
    body_.set_desired(world_.settings().primitives.at(static_cast<std::size_t>(action)));
    body_.advance();
    const double along = world_.corridor().place(body_.head()).along;
    WorldStep out;
    out.reward = world_.reward_of(along - along_);
    along_ = along;
    out.observation = world_.observe(body_);
    out.done = task_ends_episode_ && along >= world_.corridor().length() - kEndMargin;
    return out;
  }

  const SnakeBody& body() const override { return body_; }

 private:
  const SnakeWorld& world_;
  bool task_ends_episode_;
  SnakeBody body_;
  double along_;
};

}  // namespace

std::vector<Eigen::VectorXd> serpenoid_primitives(int joints, int count, double amplitude, double waves) {
  if (joints < 1 || count < 1) throw std::invalid_argument("serpenoid primitives need at least one joint and one primitive");
  std::vector<Eigen::VectorXd> out;
  for (int k = 0; k < count; ++k) {
    Eigen::VectorXd a(joints);
    for (int j = 0; j < joints; ++j)
      a(j) = amplitude * std::sin(2 * std::numbers::pi * (static_cast<double>(k) / count - waves * j / joints));
    out.push_back(a);
  }
  return out;
}

void SnakeWorldSettings::validate() const {
  body.validate();
  if (turns < 0) throw std::invalid_argument(fmt::format("the corridor cannot have {} turns", turns));
  if (!(width > body.segment_width)) throw std::invalid_argument("the corridor must be wider than a segment");
  if (!(piece > width)) throw std::invalid_argument("the corridor's pieces must be longer than it is wide");
  if (!(start >= 0)) throw std::invalid_argument("the head must start at or after the corridor's start");
  if (!(reward_step > 0)) throw std::invalid_argument("the reward's rounding step must be positive");
  if (!(reward_low <= 0 && reward_high >= 0 && reward_low < reward_high))
    throw std::invalid_argument("the reward's range must contain 0");
  if (primitives.empty()) throw std::invalid_argument("the snake needs at least one motor primitive");
  for (const Eigen::VectorXd& p : primitives)
    if (p.size() != body.segments - 1)
      throw std::invalid_argument(fmt::format("a motor primitive has {} angles; the snake has {} joints", p.size(), body.segments - 1));
}

SnakeWorld::SnakeWorld(SnakeWorldSettings settings, bool task_ends_episode)
    : settings_(std::move(settings)),
      task_ends_episode_(task_ends_episode),
      corridor_((settings_.validate(), settings_.corridor())) {
  for (std::size_t k = 0; k < settings_.primitives.size(); ++k) symbols_.action_names.push_back(fmt::format("p{}", k));
  for (const char* heading : {"turned_left", "straight", "turned_right"})
    for (const char* front : {"clear", "wall_open_left", "wall_open_right"})
      symbols_.observation_names.push_back(fmt::format("{}_{}", heading, front));
  for (double r = settings_.reward_low; r <= settings_.reward_high + 1e-9; r += settings_.reward_step) symbols_.rewards.push_back(r);
  symbols_.rewards = distinct_values(symbols_.rewards);
  symbols_.discount = 0.95;
}

std::unique_ptr<WorldEpisode> SnakeWorld::reset(Rng& rng) const {
  return std::make_unique<SnakeWorldEpisode>(*this, task_ends_episode_, rng);
}

std::string SnakeWorld::episode_end() const {
  return task_ends_episode_ ? fmt::format("when the head is within {} m of the corridor's end", kEndMargin)
                            : "never (the step cap only)";
}

int SnakeWorld::observe(const SnakeBody& body) const {
  const Eigen::Vector2d head = body.head(), dir = body.head_direction();
  const Eigen::Vector2d travel = corridor_.direction(corridor_.place(head).piece);
  const double angle = std::atan2(travel.x() * dir.y() - travel.y() * dir.x(), travel.dot(dir));
  const int heading = angle > settings_.heading_bin ? 0 : angle < -settings_.heading_bin ? 2 : 1;
  int front = 0;
  if (corridor_.clearance(head, dir) < settings_.wall_ahead) {
    const double left = corridor_.clearance(head, rotated(dir, std::numbers::pi / 3));
    const double right = corridor_.clearance(head, rotated(dir, -std::numbers::pi / 3));
    front = left >= right ? 1 : 2;
  }
  return 3 * heading + front;
}

double SnakeWorld::reward_of(double progress) const {
  const double cm = 100 * progress;
  const double rounded = settings_.reward_step * std::round(cm / settings_.reward_step);
  const double clamped = std::clamp(rounded, settings_.reward_low, settings_.reward_high);
  // The declared value nearest the clamped one (the same number, free of rounding noise).
  return *std::min_element(symbols_.rewards.begin(), symbols_.rewards.end(),
                           [&](double a, double b) { return std::abs(a - clamped) < std::abs(b - clamped); });
}

}  // namespace ppi::simulators
