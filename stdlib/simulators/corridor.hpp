#pragma once
// The snake's twisty linear "maze" (paper §4): a corridor of constant width around a centre line
// of straight pieces. Progress is measured along the centre line (the arc length of the nearest
// point on it), which is what the snake is rewarded for.
#include <Eigen/Core>

#include <vector>

namespace ppi::simulators {

/// A corridor: a polyline centre line and a width; its walls are the centre line's offsets.
class Corridor {
 public:
  /// `centre`: at least two points, consecutive points distinct; `width` > 0. Throws
  /// std::invalid_argument otherwise.
  Corridor(std::vector<Eigen::Vector2d> centre, double width);

  /// The paper's "twisty linear maze": `turns` right-angle turns, alternately left and right, with
  /// straight pieces of `piece` metres, starting east from the origin.
  static Corridor twisty(int turns, double piece, double width);

  const std::vector<Eigen::Vector2d>& centre() const { return centre_; }
  double width() const { return width_; }
  double length() const { return cumulative_.back(); }

  /// Where a point is along the corridor: the arc length of its nearest centre-line point, and
  /// that piece's index.
  struct Place {
    double along = 0;  ///< arc length from the start
    int piece = 0;     ///< index of the centre line's piece
    double offset = 0; ///< signed distance from the centre line (left of the direction of travel > 0)
  };
  Place place(const Eigen::Vector2d& p) const;
  /// The direction of travel of a piece (a unit vector).
  Eigen::Vector2d direction(int piece) const;
  /// The two walls as polylines (left, right): each the centre line offset by width / 2, mitred at
  /// the turns, and closed across the corridor's ends.
  std::vector<std::vector<Eigen::Vector2d>> walls() const;
  /// The distance from `p` along the unit vector `heading` to the nearest wall (+∞ when none is hit).
  double clearance(const Eigen::Vector2d& p, const Eigen::Vector2d& heading) const;

 private:
  std::vector<Eigen::Vector2d> centre_;
  double width_;
  std::vector<double> cumulative_;  ///< arc length at each centre-line point
};

}  // namespace ppi::simulators
