#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// The classic tiger problem (Kaelbling, Littman & Cassandra 1998), identical to tiger.95.POMDP:
/// listen costs 1 and reports the tiger's side with accuracy 0.85; opening the tiger's door
/// costs 100, the other door pays 10; opening resets the tiger uniformly. γ = 0.95, b0 uniform.
Pomdp tiger(double listen_accuracy = 0.85, double discount = 0.95);

}  // namespace ppi::domains
