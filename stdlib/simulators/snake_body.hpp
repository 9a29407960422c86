#pragma once
// The paper's snake robot (§4, Fig. 2 right) as a Box2D body: a chain of rigid segments seen from
// above, joined by motorised revolute joints driven toward desired angles, moving over the ground
// by anisotropic friction (a segment slides along its axis far more easily than across it, which
// is what lets a snake slither) and kept in a corridor by its walls. Box2D has no anisotropic
// ground friction, so it is applied as viscous forces per segment: −m (c_t v_t t̂ + c_n v_n n̂),
// with a matching torque −m c_n (ℓ²/12) ω.
#include <Eigen/Core>

#include <memory>
#include <vector>

#include "stdlib/simulators/corridor.hpp"

class b2World;
class b2Body;
class b2RevoluteJoint;

namespace ppi::simulators {

/// The snake's physical settings (the `snake` environment's parameters of the same names).
struct SnakeSettings {
  int segments = 10;                 ///< rigid segments (≥ 2): segments − 1 joints
  double segment_length = 0.2;       ///< metres
  double segment_width = 0.04;       ///< metres
  double density = 12.5;             ///< kg / m² (a 0.2 × 0.04 segment weighs 0.1 kg)
  double lateral_friction = 20;      ///< c_n: viscous friction across a segment, per kilogram (1/s)
  double longitudinal_friction = 1;  ///< c_t: along it (1/s); c_n > c_t lets the snake slither
  double joint_limit = 1.2;          ///< |joint angle| ≤ this (radians)
  double motor_gain = 8;             ///< a joint's motor speed is gain × (desired − current angle) (1/s)
  double max_motor_speed = 6;        ///< rad / s
  double max_motor_torque = 0.5;     ///< N·m
  double control_period = 0.25;      ///< seconds of simulated time each action is held
  int substeps = 15;                 ///< Box2D steps per control period

  /// Throws std::invalid_argument naming the first setting out of range.
  void validate() const;
};

/// The snake in its corridor. Owns a Box2D world; not copyable (save and restore the state).
class SnakeBody {
 public:
  /// Laid straight along the corridor's first piece, its head `start` metres from the start,
  /// turned by `heading` radians from the direction of travel.
  SnakeBody(const SnakeSettings& settings, const Corridor& corridor, double start, double heading);
  ~SnakeBody();
  SnakeBody(const SnakeBody&) = delete;
  SnakeBody& operator=(const SnakeBody&) = delete;

  int joints() const { return settings_.segments - 1; }
  /// The desired joint angles (one per joint, clamped to ±joint_limit), held until set again.
  void set_desired(const Eigen::VectorXd& angles);
  /// One control period: `substeps` Box2D steps, the motors and the ground's friction applied at each.
  void advance();

  /// The head segment's centre and the direction it points.
  Eigen::Vector2d head() const;
  Eigen::Vector2d head_direction() const;
  /// Every segment's centre, head first.
  std::vector<Eigen::Vector2d> centres() const;
  Eigen::VectorXd joint_angles() const;

  /// The physical state: per segment (x, y, vx, vy) — the paper's 40 numbers for 10 segments —
  /// then per segment (angle, angular velocity), which a rigid segment also has.
  Eigen::VectorXd state() const;
  /// Puts every segment where `state` says (as state() lays it out).
  void set_state(const Eigen::VectorXd& state);

 private:
  SnakeSettings settings_;
  std::unique_ptr<b2World> world_;
  std::vector<b2Body*> segments_;
  std::vector<b2RevoluteJoint*> joints_;
  Eigen::VectorXd desired_;
};

}  // namespace ppi::simulators
