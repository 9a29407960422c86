#include "stdlib/simulators/snake_rrt.hpp"

#include <fmt/format.h>
#include <ompl/base/Goal.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/SimpleDirectedControlSampler.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace ppi::simulators {
namespace {

namespace ob = ompl::base;
namespace oc = ompl::control;

/// The tree's state: the snake's 60 numbers, then the controls taken so far (the time).
class SnakeStateSpace final : public ob::RealVectorStateSpace {
 public:
  SnakeStateSpace(unsigned int dimension, double speed) : ob::RealVectorStateSpace(dimension), speed_(speed) {}
  /// Where the head is (the first segment's x and y) and when, a step counted as `speed` metres:
  /// the tree spreads along the corridor, and a sample far ahead at an early time is nearest to
  /// the nodes that got far fast.
  double distance(const ob::State* a, const ob::State* b) const override {
    const double* x = a->as<StateType>()->values;
    const double* y = b->as<StateType>()->values;
    const unsigned t = getDimension() - 1;
    return std::sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) + speed_ * speed_ * (x[t] - y[t]) * (x[t] - y[t]));
  }
  /// No projection: RRT uses none, and OMPL's default one is an Eigen matrix that libompl (built
  /// with Eigen's default allocator) would allocate and free across ppi's pinned Eigen ABI.
  void registerProjections() override {}

 private:
  double speed_;
};

Eigen::VectorXd physical(const ob::State* s, int size) {
  return Eigen::Map<const Eigen::VectorXd>(s->as<ob::RealVectorStateSpace::StateType>()->values, size);
}

/// One control period of the snake from the state given.
class SnakePropagator final : public oc::StatePropagator {
 public:
  SnakePropagator(const oc::SpaceInformationPtr& si, const SnakeWorldSettings& world, const Corridor& corridor)
      : oc::StatePropagator(si), body_(world.body, corridor, world.start, 0), size_(6 * world.body.segments) {}

  void propagate(const ob::State* state, const oc::Control* control, double, ob::State* result) const override {
    body_.set_state(physical(state, size_));
    const double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
    body_.set_desired(Eigen::Map<const Eigen::VectorXd>(u, body_.joints()));
    body_.advance();
    double* out = result->as<ob::RealVectorStateSpace::StateType>()->values;
    Eigen::Map<Eigen::VectorXd>(out, size_) = body_.state();
    out[size_] = state->as<ob::RealVectorStateSpace::StateType>()->values[size_] + 1;
  }

 private:
  mutable SnakeBody body_;
  int size_;
};

/// Controls that carry a wave down the body: after a control, the next one moves every joint's
/// angle one joint toward the tail (what a travelling wave does) and draws the first joint's anew,
/// each with a little noise. A control with no predecessor is uniform.
class WaveControlSampler final : public oc::ControlSampler {
 public:
  WaveControlSampler(const oc::ControlSpace* space, double limit, double noise) : oc::ControlSampler(space), limit_(limit), noise_(noise) {}
  void sample(oc::Control* control) override {
    double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
    for (unsigned j = 0; j < space_->getDimension(); ++j) u[j] = rng_.uniformReal(-limit_, limit_);
  }
  void sampleNext(oc::Control* control, const oc::Control* previous) override {
    double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
    const double* p = previous->as<oc::RealVectorControlSpace::ControlType>()->values;
    const unsigned n = space_->getDimension();
    for (unsigned j = n - 1; j > 0; --j) u[j] = std::clamp(p[j - 1] + rng_.gaussian(0, noise_), -limit_, limit_);
    u[0] = rng_.uniformReal(-limit_, limit_);
  }
  void sampleNext(oc::Control* control, const oc::Control* previous, const ob::State*) override { sampleNext(control, previous); }

 private:
  double limit_, noise_;
};

/// Progress along the corridor, never reached (the tree keeps growing); its distance is what is
/// left, so the approximate solution is the node furthest along.
class ProgressGoal final : public ob::Goal {
 public:
  ProgressGoal(const ob::SpaceInformationPtr& si, const Corridor& corridor) : ob::Goal(si), corridor_(corridor) {}
  bool isSatisfied(const ob::State* st) const override { return remaining(st) <= 0; }
  bool isSatisfied(const ob::State* st, double* distance) const override {
    const double r = remaining(st);
    if (distance) *distance = std::max(0.0, r);
    return r <= 0;
  }

 private:
  double remaining(const ob::State* st) const {
    const double* v = st->as<ob::RealVectorStateSpace::StateType>()->values;
    return corridor_.length() - corridor_.place({v[0], v[1]}).along;
  }
  const Corridor& corridor_;
};

}  // namespace

std::vector<double> replay(const SnakeWorldSettings& world, const std::vector<Eigen::VectorXd>& actions) {
  const Corridor corridor = world.corridor();
  SnakeBody body(world.body, corridor, world.start, 0);
  const double start = corridor.place(body.head()).along;
  std::vector<double> out;
  for (const Eigen::VectorXd& a : actions) {
    body.set_desired(a);
    body.advance();
    out.push_back(corridor.place(body.head()).along - start);
  }
  return out;
}

SnakeTrajectory rrt_trajectory(const SnakeWorldSettings& world, const RrtSettings& settings) {
  world.validate();
  if (settings.iterations < 1 || settings.steps < 1) throw std::invalid_argument("RRT needs at least one iteration and one step");
  // OMPL's random numbers come from one seed per process: set it before any is drawn, once.
  static std::mutex lock;
  std::lock_guard<std::mutex> guard(lock);
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(settings.seed);

  const Corridor corridor = world.corridor();
  const int segments = world.body.segments, size = 6 * segments;
  auto space = std::make_shared<SnakeStateSpace>(static_cast<unsigned>(size + 1), settings.time_scale);
  ob::RealVectorBounds bounds(static_cast<unsigned>(size + 1));
  double lo_x = 0, hi_x = 0, lo_y = 0, hi_y = 0;
  for (const auto& wall : corridor.walls())
    for (const Eigen::Vector2d& p : wall) lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x()), lo_y = std::min(lo_y, p.y()), hi_y = std::max(hi_y, p.y());
  for (int i = 0; i < segments; ++i) {
    const auto k = static_cast<unsigned>(4 * i);
    bounds.setLow(k, lo_x), bounds.setHigh(k, hi_x), bounds.setLow(k + 1, lo_y), bounds.setHigh(k + 1, hi_y);
    for (unsigned v : {k + 2, k + 3}) bounds.setLow(v, -10), bounds.setHigh(v, 10);
    const auto a = static_cast<unsigned>(4 * segments + 2 * i);
    bounds.setLow(a, -1e3), bounds.setHigh(a, 1e3), bounds.setLow(a + 1, -100), bounds.setHigh(a + 1, 100);
  }
  bounds.setLow(static_cast<unsigned>(size), 0);
  bounds.setHigh(static_cast<unsigned>(size), settings.steps);
  space->setBounds(bounds);

  auto controls = std::make_shared<oc::RealVectorControlSpace>(space, static_cast<unsigned>(segments - 1));
  ob::RealVectorBounds cb(static_cast<unsigned>(segments - 1));
  cb.setLow(-world.body.joint_limit);
  cb.setHigh(world.body.joint_limit);
  controls->setBounds(cb);
  const double limit = settings.wave_amplitude, noise = settings.wave_noise;
  controls->setControlSamplerAllocator([limit, noise](const oc::ControlSpace* cs) {
    return std::make_shared<WaveControlSampler>(cs, limit, noise);
  });

  oc::SimpleSetup setup(controls);
  const oc::SpaceInformationPtr& si = setup.getSpaceInformation();
  const int depth = settings.steps;
  setup.setStateValidityChecker([size, depth](const ob::State* s) {
    return s->as<ob::RealVectorStateSpace::StateType>()->values[size] <= depth;  // at most `steps` controls deep
  });
  setup.setStatePropagator(std::make_shared<SnakePropagator>(si, world, corridor));
  si->setPropagationStepSize(world.body.control_period);
  si->setMinMaxControlDuration(1, 1);
  const unsigned tries = static_cast<unsigned>(settings.tries);
  si->setDirectedControlSamplerAllocator([tries](const oc::SpaceInformation* s) {
    return std::make_shared<oc::SimpleDirectedControlSampler>(s, tries);
  });

  const SnakeBody start_body(world.body, corridor, world.start, 0);
  ob::ScopedState<> start(space);
  const Eigen::VectorXd s0 = start_body.state();
  for (int i = 0; i < size; ++i) start[static_cast<unsigned>(i)] = s0(i);
  start[static_cast<unsigned>(size)] = 0;
  setup.setStartState(start);
  setup.setGoal(std::make_shared<ProgressGoal>(si, corridor));
  auto rrt = std::make_shared<oc::RRT>(si);
  setup.setPlanner(rrt);
  setup.setup();
  long grown = 0;  // RRT asks once per expansion
  setup.solve(ob::PlannerTerminationCondition([&grown, limit = settings.iterations] { return ++grown > limit; }));
  if (!setup.haveSolutionPath()) throw std::runtime_error("RRT grew no trajectory from the snake's start");

  SnakeTrajectory out;
  const oc::PathControl& path = setup.getSolutionPath();
  for (std::size_t i = 0; i < path.getControlCount(); ++i) {
    const double* u = path.getControl(i)->as<oc::RealVectorControlSpace::ControlType>()->values;
    out.actions.emplace_back(Eigen::Map<const Eigen::VectorXd>(u, segments - 1));
  }
  out.progress = replay(world, out.actions);
  out.total = out.progress.empty() ? 0.0 : out.progress.back();
  return out;
}

}  // namespace ppi::simulators
