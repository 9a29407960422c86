#include "stdlib/simulators/corridor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ppi::simulators {
namespace {

Eigen::Vector2d left_normal(const Eigen::Vector2d& d) { return {-d.y(), d.x()}; }

/// 2-D cross product.
double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

Corridor::Corridor(std::vector<Eigen::Vector2d> centre, double width) : centre_(std::move(centre)), width_(width) {
  if (centre_.size() < 2) throw std::invalid_argument("a corridor's centre line needs at least two points");
  if (!(width_ > 0) || !std::isfinite(width_)) throw std::invalid_argument(fmt::format("a corridor's width must be positive, not {}", width_));
  cumulative_.push_back(0);
  for (std::size_t i = 1; i < centre_.size(); ++i) {
    const double l = (centre_[i] - centre_[i - 1]).norm();
    if (!(l > 0) || !std::isfinite(l)) throw std::invalid_argument(fmt::format("the corridor's centre points {} and {} coincide", i - 1, i));
    cumulative_.push_back(cumulative_.back() + l);
  }
}

Corridor Corridor::twisty(int turns, double piece, double width) {
  if (turns < 0) throw std::invalid_argument("a corridor cannot have a negative number of turns");
  if (!(piece > 0)) throw std::invalid_argument(fmt::format("a corridor's pieces must be longer than 0, not {}", piece));
  std::vector<Eigen::Vector2d> c = {{0, 0}};
  Eigen::Vector2d d(1, 0);
  for (int k = 0; k <= turns; ++k) {
    c.push_back(c.back() + piece * d);
    d = k % 2 == 0 ? left_normal(d) : Eigen::Vector2d(-left_normal(d));  // left, then right, ...
  }
  return Corridor(std::move(c), width);
}

Corridor::Place Corridor::place(const Eigen::Vector2d& p) const {
  Place best;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < centre_.size(); ++i) {
    const Eigen::Vector2d a = centre_[i], ab = centre_[i + 1] - a;
    const double l = ab.norm();
    const double t = std::clamp((p - a).dot(ab) / (l * l), 0.0, 1.0);
    const Eigen::Vector2d q = a + t * ab;
    const double d = (p - q).norm();
    if (d < best_d) {
      best_d = d;
      best.along = cumulative_[i] + t * l;
      best.piece = static_cast<int>(i);
      best.offset = cross(ab / l, p - q);
    }
  }
  return best;
}

Eigen::Vector2d Corridor::direction(int piece) const {
  const auto i = static_cast<std::size_t>(std::clamp(piece, 0, static_cast<int>(centre_.size()) - 2));
  return (centre_[i + 1] - centre_[i]).normalized();
}

std::vector<std::vector<Eigen::Vector2d>> Corridor::walls() const {
  const double h = width_ / 2;
  std::vector<Eigen::Vector2d> left, right;
  for (std::size_t i = 0; i < centre_.size(); ++i) {
    const Eigen::Vector2d n_before = left_normal(direction(static_cast<int>(i == 0 ? 0 : i - 1)));
    const Eigen::Vector2d n_after = left_normal(direction(static_cast<int>(std::min(i, centre_.size() - 2))));
    const Eigen::Vector2d mitre = (n_before + n_after) / (1 + n_before.dot(n_after));  // reaches h from both pieces
    left.push_back(centre_[i] + h * mitre);
    right.push_back(centre_[i] - h * mitre);
  }
  return {left, right, {left.front(), right.front()}, {left.back(), right.back()}};
}

double Corridor::clearance(const Eigen::Vector2d& p, const Eigen::Vector2d& heading) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& wall : walls())
    for (std::size_t i = 0; i + 1 < wall.size(); ++i) {
      const Eigen::Vector2d a = wall[i], e = wall[i + 1] - a;
      const double denom = cross(heading, e);
      if (std::abs(denom) < 1e-12) continue;  // parallel
      const double t = cross(a - p, e) / denom;   // along the ray
      const double u = cross(a - p, heading) / denom;  // along the wall piece
      if (t >= 0 && u >= 0 && u <= 1) best = std::min(best, t);
    }
  return best;
}

}  // namespace ppi::simulators
