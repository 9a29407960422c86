#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// Littman's network-monitoring problem (network.POMDP, "MLL Jan. 1996"; used in Littman,
/// Cassandra & Kaelbling 1995): 7 states / 4 actions / 2 observations, γ = 0.95.
///
/// The published description is Littman's table; this generator re-expresses it as the rule
/// that reproduces every entry. The state is the network load, level 0..5 (s000 … s100, 20 %
/// steps), or `crash`. Each of unrestrict / steady / restrict adds a random change to the level:
///   unrestrict  −2:0.1  −1:0.1  0:0.3  +1:0.3  +2:0.1  +3:0.1
///   steady      −2:0.1  −1:0.2  0:0.4  +1:0.2  +2:0.1
///   restrict    −4:0.1  −2:0.1  −1:0.3  0:0.3  +1:0.1  +2:0.1
/// A level below 0 is clamped to 0; a level above 5 is `crash`, which is absorbing. `reboot`
/// goes to s000 from every state. Observations (any action, next state): `up` with probability
/// 1, 1, 1, 0.9, 0.7, 0.5 at levels 0..5, `down` otherwise, `down` surely after a crash.
/// Rewards R(s, a): 20·(level − 1) for the three non-reboot actions (−20 … 80; Littman's file
/// writes 40.000004 for level 3, and we keep it so the model equals the file), −20 in `crash`,
/// −40 for reboot anywhere. The file has no start line, so b0 is uniform (the format default).
/// Equals network.POMDP exactly.
Pomdp network();

}  // namespace ppi::domains
