#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// The hallway navigation problems of Littman, Cassandra & Kaelbling, "Learning policies for
/// partially observable environments: scaling up" (ICML 1995), as Cassandra distributes them
/// (hallway.POMDP, hallway2.POMDP). γ = 0.95.
///
/// The agent stands in a cell of the map facing N, E, S or W; state = 4·cell + heading, cells
/// numbered row by row, names "c<cell>-<heading>". Actions:
///   stay; forward: moves ahead with 0.8, slips to the left or right neighbour with 0.05 each
///   (then facing the way it slipped), backwards with 0.05 (keeping its heading or facing the
///   way it moved, 0.025 each), stays with 0.05, and any move into a wall stays;
///   turn-right / turn-left: the intended quarter turn with 0.7, each other heading 0.1;
///   turn-around: 0.6, each quarter turn 0.15, unchanged 0.1.
/// Observations (next state): the walls on the four sides relative to the heading, each sensed
/// independently (a wall is reported with 0.9, an opening is reported as a wall with 0.05),
/// coded 8·front + 4·right + 2·back + 1·left, names "walls-FRBL"-style; plus the special
/// observations below, which are noise-free. Reaching the goal cell (any heading) pays +1 —
/// R(s, a) is the probability of entering it — and every action from the goal restarts from
/// b0, which is uniform over the non-goal states.
///
/// Difference to the Cassandra files (the only one): they print probabilities with 6 decimals.
/// There, 1/56 and 1/88 are 0.017857 and 0.011363, with the first entry of the start vector
/// and of every goal row taking the remainder (0.017865, 0.011419); and the wall-sensing
/// products are cut to 6 decimals, usually one unit low (0.009025 → 0.009024), with the last
/// wall code (all four walls) taking the remainder of its row. No simple rule reproduces those
/// cuts, so we keep the exact values: start and goal rows differ from the files by at most
/// 7.9e-6 (hallway) and 5.6e-5 (hallway2, the first entry), observations by at most 1.4e-5;
/// every other transition, every reward and every sparsity pattern is equal
/// (tests/stdlib/domains/hallway_test.cpp).

/// hallway: 60 states (15 cells; LCK95 count 57) / 5 actions / 21 observations. Map:
///     ***********        a corridor of 11 cells above four alcoves; the rightmost
///       * * * +          alcove (+) is the goal.
/// Observations 0–15 walls, 16–19 a landmark seen from the corridor cell above each alcove
/// when facing it (south), left to right, 20 "goal" in the goal cell.
Pomdp hallway();

/// hallway2: 92 states (23 cells; LCK95 count 89) / 5 actions / 17 observations. Map:
///      *****
///     ** * **
///      * * *
///     ** * *+            the goal (+) is the east end of the fourth row.
///      *****
/// Observations 0–15 walls, 16 "goal" in the goal cell; no landmarks.
Pomdp hallway2();

}  // namespace ppi::domains
