#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// Which opponent table to use.
enum class TagVariant {
  kRule,    ///< the opponent rule below everywhere (default)
  kSarsop,  ///< SARSOP's TagAvoid.pomdp exactly, including its four irregular opponent rows
};

/// Tag (Pineau, Gordon & Thrun, "Point-based value iteration", IJCAI 2003) in the flat encoding
/// of SARSOP's TagAvoid.pomdp: 870 states / 5 actions / 30 observations, γ = 0.95.
///
/// Map: 29 free cells — rows y = 0 and y = 1 of x = 0..9 (cells 0–9, 10–19) and a 3×3 room
/// over x = 5..7 (cells 20–22 at y = 2, 23–25 at y = 3, 26–28 at y = 4); North is +y.
/// State s<30·robot + opponent>, opponent 29 = tagged. Actions North South East West Catch.
/// Moves are deterministic (into a wall: stay) and cost −1 — also in the tagged states, as in
/// TagAvoid. Catch pays +10 and moves to the tagged state when robot and opponent share a cell,
/// otherwise −10 and nothing changes (the opponent does not move on Catch; TagAvoid's
/// convention); Catch in a tagged state pays 0. Tagged states are absorbing.
/// Opponent, on every move action, relative to the robot's cell *before* the move: with
/// probability 0.4 it steps away along x, with 0.4 away along y, with 0.2 it stays; when the
/// two share a coordinate, each direction along that axis gets 0.2; a step into a wall stays.
/// Observations (next state): o<robot cell>, or `yes` when the opponent is in the robot's cell
/// after a move action; tagged states report the robot's cell. b0 uniform over the 841
/// untagged states.
///
/// TagAvoid.pomdp follows this rule except in four opponent rows, the same for all four move
/// actions: robot and opponent both at cell 19 (file: stay 0.5, cells 9 and 18 0.25 each) or both
/// at cell 27 (stay 0.5, cells 24, 26, 28 printed 0.166667 each); robot 25 with opponent 23
/// (the y-step goes to cell 25 instead of 26); robot 27 with opponent 24 (the −y step gets 0.2,
/// staying 0.4). kRule repairs them; kSarsop reproduces them (values as printed, row
/// renormalised as the reader does) and equals the file exactly.
Pomdp tag(TagVariant variant = TagVariant::kRule);

}  // namespace ppi::domains
