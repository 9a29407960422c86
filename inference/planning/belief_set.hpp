#pragma once
// The belief set PBVI backs up, built before the first backup by one of two expansions.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/pomdp.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// A finite set of beliefs (each a probability vector of size S).
using BeliefSet = std::vector<Eigen::VectorXd>;

/// How the belief set grows from b0 (both sample one successor per (member, action) and keep the
/// farthest; they differ in what "far enough" and "from the set" mean, see expand_beliefs).
enum class BeliefExpansion {
  farthest,  ///< the default: farthest successor from the growing set, joining only ≥ min_distance away
  ssea,      ///< Pineau, Gordon & Thrun 2003, EXPAND: farthest from the round's starting set, any new belief joins
};

/// "farthest" | "ssea".
const char* to_string(BeliefExpansion e);
/// The names of to_string, in enum order.
const std::vector<std::string>& belief_expansion_names();
/// Parses a name of belief_expansion_names(); throws ppi::UsageError naming the choices otherwise.
BeliefExpansion parse_belief_expansion(std::string_view name);

/// Parameters of the up-front belief expansion.
struct BeliefExpansionOptions {
  int max_beliefs = 500;         ///< stop once the set holds this many beliefs
  double min_distance = 0.05;    ///< farthest: a candidate joins only if its L1 distance to every member is ≥ this
  int max_stagnant_rounds = 100; ///< stop after this many consecutive rounds that added nothing
  BeliefExpansion method = BeliefExpansion::farthest;
};

/// L1 distance at or below which ssea treats two beliefs as the same one (rounding of the same
/// belief reached along different paths is ~1e-15).
inline constexpr double kSseaDuplicateDistance = 1e-12;

/// Expands a belief set from b0 before any backup. B starts as {b0}. One round visits every
/// belief b that was in B when the round began; for each action a (in order) it samples
/// s ~ b, s' ~ T[a](s,·), o ~ O[a](s',·) and forms the exact successor b_{a,o}
/// (candidates with P(o|b,a) = 0 cannot occur). The candidate farthest (L1) from the set
/// (the first one on ties) may join B:
///   * farthest (the default): distance to the current B (which grows during the round, so members
///     added are also min_distance apart); joins when that distance is ≥ min_distance and > 0.
///   * ssea (Pineau et al. 2003, Table 3 "EXPAND", run round after round up front rather than
///     between backups): distance to B as it was when the round began; joins when that distance
///     is > kSseaDuplicateDistance and it is not within kSseaDuplicateDistance of a belief added
///     earlier in the round (B_new = B ∪ {b_a}, a set); min_distance is not used.
/// Either way a round at most doubles B. Stops at max_beliefs or after max_stagnant_rounds
/// consecutive rounds without growth (small models cannot supply max_beliefs distinct beliefs).
/// Deterministic given `rng`; how far `rng` is advanced is unspecified (the expansion stops
/// drawing once no successor that could still be sampled could join B). Throws ppi::UsageError for max_beliefs < 1, a negative or
/// non-finite min_distance, or max_stagnant_rounds < 1.
BeliefSet expand_beliefs(const Pomdp& pomdp, const BeliefExpansionOptions& options, Rng& rng);

/// min over B of ||b - c||_1 (+infinity for an empty B).
double l1_distance_to_set(const BeliefSet& set, const Eigen::VectorXd& c);

}  // namespace ppi
