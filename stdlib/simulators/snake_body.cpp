#include "stdlib/simulators/snake_body.hpp"

#include <box2d/box2d.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ppi::simulators {
namespace {

b2Vec2 to_b2(const Eigen::Vector2d& v) { return {static_cast<float>(v.x()), static_cast<float>(v.y())}; }
Eigen::Vector2d from_b2(const b2Vec2& v) { return {v.x, v.y}; }

constexpr int kVelocityIterations = 8, kPositionIterations = 3;

}  // namespace

void SnakeSettings::validate() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument(fmt::format("the snake's {} must be positive, not {}", name, v));
  };
  const auto non_negative = [](double v, const char* name) {
    if (!(v >= 0) || !std::isfinite(v)) throw std::invalid_argument(fmt::format("the snake's {} cannot be negative ({})", name, v));
  };
  if (segments < 2) throw std::invalid_argument(fmt::format("the snake needs at least 2 segments, not {}", segments));
  positive(segment_length, "segment length");
  positive(segment_width, "segment width");
  positive(density, "density");
  non_negative(lateral_friction, "lateral friction");
  non_negative(longitudinal_friction, "longitudinal friction");
  positive(joint_limit, "joint limit");
  non_negative(motor_gain, "motor gain");
  positive(max_motor_speed, "largest motor speed");
  positive(max_motor_torque, "largest motor torque");
  positive(control_period, "control period");
  if (substeps < 1) throw std::invalid_argument(fmt::format("the snake needs at least 1 physics step per action, not {}", substeps));
}

namespace {
/// `s`, checked (before anything is sized by it).
const SnakeSettings& checked(const SnakeSettings& s) {
  s.validate();
  return s;
}
}  // namespace

SnakeBody::SnakeBody(const SnakeSettings& settings, const Corridor& corridor, double start, double heading)
    : settings_(checked(settings)), world_(std::make_unique<b2World>(b2Vec2(0, 0))), desired_(Eigen::VectorXd::Zero(settings.segments - 1)) {
  // The walls: one static body, a two-sided edge per wall piece.
  b2BodyDef ground_def;
  b2Body* ground = world_->CreateBody(&ground_def);
  for (const auto& wall : corridor.walls())
    for (std::size_t i = 0; i + 1 < wall.size(); ++i) {
      b2EdgeShape edge;
      edge.SetTwoSided(to_b2(wall[i]), to_b2(wall[i + 1]));
      b2FixtureDef fd;
      fd.shape = &edge;
      fd.friction = 0.2f;
      ground->CreateFixture(&fd);
    }
  // The segments, head first, laid back from the head along the direction it points.
  const Eigen::Vector2d travel = corridor.direction(0);
  const double c = std::cos(heading), s = std::sin(heading);
  const Eigen::Vector2d dir(c * travel.x() - s * travel.y(), s * travel.x() + c * travel.y());
  const Eigen::Vector2d head_centre = corridor.centre()[0] + start * travel;
  const double angle = std::atan2(dir.y(), dir.x());
  const double L = settings_.segment_length;
  b2PolygonShape box;
  box.SetAsBox(static_cast<float>(L / 2), static_cast<float>(settings_.segment_width / 2));
  for (int i = 0; i < settings_.segments; ++i) {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = to_b2(head_centre - i * L * dir);
    bd.angle = static_cast<float>(angle);
    b2Body* body = world_->CreateBody(&bd);
    b2FixtureDef fd;
    fd.shape = &box;
    fd.density = static_cast<float>(settings_.density);
    fd.friction = 0.2f;
    body->CreateFixture(&fd);
    segments_.push_back(body);
  }
  for (int i = 0; i + 1 < settings_.segments; ++i) {
    b2RevoluteJointDef jd;
    jd.Initialize(segments_[static_cast<std::size_t>(i)], segments_[static_cast<std::size_t>(i + 1)],
                  to_b2(head_centre - (i + 0.5) * L * dir));
    jd.enableLimit = true;
    jd.lowerAngle = static_cast<float>(-settings_.joint_limit);
    jd.upperAngle = static_cast<float>(settings_.joint_limit);
    jd.enableMotor = true;
    jd.maxMotorTorque = static_cast<float>(settings_.max_motor_torque);
    jd.collideConnected = false;
    joints_.push_back(static_cast<b2RevoluteJoint*>(world_->CreateJoint(&jd)));
  }
}

SnakeBody::~SnakeBody() = default;

void SnakeBody::set_desired(const Eigen::VectorXd& angles) {
  if (angles.size() != joints())
    throw std::invalid_argument(fmt::format("the snake has {} joints; {} desired angles were given", joints(), angles.size()));
  desired_ = angles.cwiseMax(-settings_.joint_limit).cwiseMin(settings_.joint_limit);
}

void SnakeBody::advance() {
  const float dt = static_cast<float>(settings_.control_period / settings_.substeps);
  const double L = settings_.segment_length, cn = settings_.lateral_friction, ct = settings_.longitudinal_friction;
  for (int k = 0; k < settings_.substeps; ++k) {
    // The joint angle is B's angle minus A's (A the segment nearer the head).
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const double error = desired_(static_cast<Eigen::Index>(j)) - joints_[j]->GetJointAngle();
      joints_[j]->SetMotorSpeed(static_cast<float>(std::clamp(settings_.motor_gain * error, -settings_.max_motor_speed,
                                                              settings_.max_motor_speed)));
    }
    for (b2Body* b : segments_) {
      const b2Vec2 t = b->GetWorldVector(b2Vec2(1, 0)), n = b->GetWorldVector(b2Vec2(0, 1));
      const b2Vec2 v = b->GetLinearVelocity();
      const float m = b->GetMass();
      const float vt = b2Dot(v, t), vn = b2Dot(v, n);
      b->ApplyForceToCenter(-m * (static_cast<float>(ct) * vt * t + static_cast<float>(cn) * vn * n), true);
      b->ApplyTorque(static_cast<float>(-m * cn * L * L / 12 * b->GetAngularVelocity()), true);
    }
    world_->Step(dt, kVelocityIterations, kPositionIterations);
  }
}

Eigen::Vector2d SnakeBody::head() const { return from_b2(segments_.front()->GetPosition()); }

Eigen::Vector2d SnakeBody::head_direction() const { return from_b2(segments_.front()->GetWorldVector(b2Vec2(1, 0))); }

std::vector<Eigen::Vector2d> SnakeBody::centres() const {
  std::vector<Eigen::Vector2d> out;
  for (const b2Body* b : segments_) out.push_back(from_b2(b->GetPosition()));
  return out;
}

Eigen::VectorXd SnakeBody::joint_angles() const {
  Eigen::VectorXd a(joints());
  for (std::size_t j = 0; j < joints_.size(); ++j) a(static_cast<Eigen::Index>(j)) = joints_[j]->GetJointAngle();
  return a;
}

Eigen::VectorXd SnakeBody::state() const {
  const auto n = static_cast<Eigen::Index>(segments_.size());
  Eigen::VectorXd s(6 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const b2Body* b = segments_[static_cast<std::size_t>(i)];
    s.segment<4>(4 * i) << b->GetPosition().x, b->GetPosition().y, b->GetLinearVelocity().x, b->GetLinearVelocity().y;
    s.segment<2>(4 * n + 2 * i) << b->GetAngle(), b->GetAngularVelocity();
  }
  return s;
}

void SnakeBody::set_state(const Eigen::VectorXd& s) {
  const auto n = static_cast<Eigen::Index>(segments_.size());
  if (s.size() != 6 * n) throw std::invalid_argument(fmt::format("a state of this snake has {} numbers, not {}", 6 * n, s.size()));
  for (Eigen::Index i = 0; i < n; ++i) {
    b2Body* b = segments_[static_cast<std::size_t>(i)];
    b->SetTransform(b2Vec2(static_cast<float>(s(4 * i)), static_cast<float>(s(4 * i + 1))), static_cast<float>(s(4 * n + 2 * i)));
    b->SetLinearVelocity(b2Vec2(static_cast<float>(s(4 * i + 2)), static_cast<float>(s(4 * i + 3))));
    b->SetAngularVelocity(static_cast<float>(s(4 * n + 2 * i + 1)));
  }
}

}  // namespace ppi::simulators
