#pragma once
// The grid world both gridworld problems of Doshi-Velez et al. (NIPS 2010) are built on:
// Finale Doshi-Velez's robotGridWorld / robotColoredGridWorld (shared/problems/domains.md §1–2).
#include <string>
#include <utility>
#include <vector>

#include "stdlib/domains/model_builder.hpp"

namespace ppi::domains::grid_navigation {

/// A size×size grid of cells (x, y), x, y ∈ 1..size; x grows east, y grows south.
/// State of cell (x, y) = (x−1) + size·(y−1); an optional absorbing terminal state comes last.
struct Layout {
  int size = 5;
  std::vector<std::pair<int, int>> obstacles;  ///< cells that are states but can never be entered
  bool terminal = true;                         ///< the goal leads to an absorbing terminal state
};

/// Actions, in Finale's order.
enum Action { kEast, kWest, kSouth, kNorth, kNumActions };
std::vector<std::string> action_names();

int state_of(const Layout& layout, int x, int y);
int num_states(const Layout& layout);
int terminal_state(const Layout& layout);  ///< size², when layout.terminal

/// Adjacent walls of a cell (outside the grid or an obstacle), 0..15:
/// 1·[south blocked] + 2·[north blocked] + 4·[east blocked] + 8·[west blocked].
int wall_code(const Layout& layout, int x, int y);
/// Names of the 16 wall codes: "walls-" + the blocked sides in N, E, S, W order, or "walls-none".
std::vector<std::string> wall_code_names();

/// A builder with every transition and reward of the grid, no observations yet:
/// a move succeeds with probability 0.8 and slips to each perpendicular direction with 0.1;
/// a move into a wall or obstacle stays. Rewards R(s, a), whatever the action: +50 in the goal
/// (size, size), −20 in the bad cells (3,3), (2,4), (1,5), −1 elsewhere (obstacles too).
/// With a terminal state, every action in the goal pays +50 and moves to the terminal state
/// (reward 0, absorbing). Start: (1, 1) with probability 1. γ = 0.95.
ModelBuilder make_builder(const Layout& layout, std::vector<std::string> observation_names);

constexpr double kGoalReward = 50.0;
constexpr double kBadCellReward = -20.0;
constexpr double kStepReward = -1.0;
constexpr double kMoveSuccess = 0.8;

}  // namespace ppi::domains::grid_navigation
