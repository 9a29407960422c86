#pragma once
// Point-based value iteration (Pineau, Gordon & Thrun, IJCAI 2003) over a fixed belief set
// (the paper's settings as docs/choices.md reads them, "PBVI's belief set and backups").
//
// Counting convention: Γ_0 = {R̄(·,a) : a ∈ A} is the first of the `backups`;
// `backups = n` therefore means Γ_0 followed by n−1 point-based backups, and Γ after n
// "backups" holds values of n-step conditional plans (backups = 1 returns Γ_0 itself, the exact
// one-step value). The paper's "25 backups" is Γ_0 + 24 backups.
//
// One backup at every b ∈ B (all beliefs at once, as matrix products; see pbvi.cpp):
//   α^b = R̄(·,a*) + γ Σ_o T[a*] diag(O[a*](·,o)) Γ_{k*(a*,o,b)},
//   k*(a,o,b) = argmax_k b·T[a] diag(O[a](·,o)) α_k,   a* = argmax_a of the resulting b·α.
// Ties go to the lowest index: k* is the lowest k whose score is within τ·P(o|b,a) of the best,
// a* the lowest action within τ of the best, with τ = pbvi_tie_tolerance(Γ) = 1e-12·max(1, max|Γ|)
// (a tolerance far above rounding error, so different summation orders, SIMD widths or a naive
// implementation make the same choices; it costs at most τ per backup in value). For an
// observation with P(o|b,a) = 0 every vector ties at 0, so k* = 0 there. Γ' = the distinct α^b,
// in order of first appearance over B; they are deduplicated exactly (same (a*, k*(a*,·,b))
// tuple, then identical entries).
//
// Guarantees: every vector is the exact value of an n-step conditional plan, so V_Γ(b) is a lower
// bound on the n-step optimal value at every belief; when B holds every belief reachable from b
// within n−1 steps, V_Γ(b) equals the n-step optimal value at b (tested against expectimax).
// Not guaranteed: monotone improvement between backups at beliefs outside B. With init = blind,
// Γ_0 is the blind policies' values instead, every vector is the value of a plan that ends by
// repeating one action forever, and V_Γ(b) is a lower bound on the optimal (infinite-horizon)
// value V*(b).
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "inference/planning/alpha_vectors.hpp"
#include "inference/planning/belief_set.hpp"
#include "inference/planning/pbvi_plan.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

/// Relative tie tolerance of the backup's argmax choices (see above).
inline constexpr double kPbviTieRelative = 1e-12;
/// τ = kPbviTieRelative · max(1, max |Γ|): the absolute tie tolerance used when backing up Γ.
double pbvi_tie_tolerance(const AlphaVectors& gamma);

/// The float screening kernel the dense blocks use on this CPU, chosen once at run time:
/// "avx512f", "avx2+fma" or "eigen (portable)". The environment variable PPI_PBVI_KERNEL =
/// portable | avx2 forces a lesser one (tests and benchmarks). Results do not depend on it.
const char* pbvi_screening_kernel();

/// Γ_0, the value function PBVI starts from (it counts as the first of the backups).
enum class PbviInit {
  reward,  ///< {R̄(·,a)}: Γ_n holds n-step values (the paper's convention)
  blind,   ///< the blind policies' values (AlphaVectors::blind_policy): V_Γ is a lower bound on V*
};
const char* to_string(PbviInit init);
const std::vector<std::string>& pbvi_init_names();
/// Parses a name of pbvi_init_names(); ppi::UsageError naming the choices otherwise.
PbviInit parse_pbvi_init(std::string_view name);

struct PbviOptions {
  int beliefs = 500;       ///< size cap of the belief set built up front by expand_beliefs
  int backups = 25;        ///< Γ_0 counts as the first
  double tolerance = 0;    ///< stop early when max over B of |V_new(b) − V_old(b)| < tolerance; 0 = run all backups
  std::uint64_t seed = 0;  ///< seeds the belief expansion: make_rng(seed)
  BeliefExpansion expansion = BeliefExpansion::farthest;  ///< how the belief set grows (belief_set.hpp)
  PbviInit init = PbviInit::reward;  ///< Γ_0
  /// After every backup keep only the vectors needed within prune·max(1, max|Γ|) of V(b) at
  /// every b ∈ B (prune_at_beliefs); 0 = keep every distinct α^b. Values on B fall by at most
  /// that much per backup, values elsewhere may fall more. The default was chosen by greedy
  /// return at equal time (docs/results/planners.md): on the sampled models the agent solves it
  /// keeps 1/4–2/3 of the vectors and takes 15–30% less time, with the same simulated return.
  double prune = 1e-5;
  /// Also keep every backup's choices (PbviResult::plan), so that a controller can carry out the
  /// plans the final vectors are the values of.
  bool record_plan = false;
};

struct PbviResult {
  AlphaVectors policy;
  PbviPlan plan;  ///< the backups' choices, layer 0 = Γ_0 (only with PbviOptions::record_plan)
  int backups_done = 0;        ///< including Γ_0; < options.backups only when the tolerance stopped it
  double value_at_start = 0;   ///< V_Γ(b0) of the returned policy
  std::size_t beliefs_used = 0;
  double seconds = 0;          ///< wall time of the whole call (belief expansion included)
};

/// Throws ppi::UsageError with a sentence naming the bad field: beliefs ≥ 1, backups ≥ 1,
/// tolerance and prune finite and ≥ 0.
void validate(const PbviOptions& options);

/// Expands a belief set of up to options.beliefs beliefs from b0 (by options.expansion, seeded
/// by options.seed: expand_beliefs(pomdp, {beliefs, ..., expansion}, make_rng(seed))), then runs
/// PBVI on it.
PbviResult solve_pbvi(const Pomdp& pomdp, const PbviOptions& options);

/// PBVI on an explicit belief set (options.beliefs and options.seed are ignored; `beliefs` must
/// be non-empty probability vectors of size S).
PbviResult solve_pbvi(const Pomdp& pomdp, const BeliefSet& beliefs, const PbviOptions& options);

/// One point-based backup of `gamma` at every belief of `beliefs`. When `values` is given it
/// receives V_new(b) = α^b·b for each belief (the backed-up value, size |B|).
AlphaVectors pbvi_backup(const Pomdp& pomdp, const BeliefSet& beliefs, const AlphaVectors& gamma,
                         Eigen::VectorXd* values = nullptr);

/// The backup operator of a fixed (model, belief set), for repeated use: the constructor does
/// the Γ-independent work once (successor beliefs of every (b, a, o), sparse or dense blocks).
/// The model must outlive the operator.
class PbviBackup {
 public:
  PbviBackup(const Pomdp& pomdp, const BeliefSet& beliefs);
  ~PbviBackup();
  PbviBackup(PbviBackup&&) noexcept;
  PbviBackup& operator=(PbviBackup&&) noexcept;

  /// Γ' = backup(Γ) on B (see the header comment); `values` (optional) receives V_new(b).
  /// `successors`, when given, receives for every returned vector its choice of a vector of
  /// `gamma` after each observation (the conditional plan it is the value of).
  AlphaVectors operator()(const AlphaVectors& gamma, Eigen::VectorXd* values = nullptr,
                          std::vector<std::vector<int>>* successors = nullptr);
  /// max_k α_k·b for every b ∈ B (size |B|).
  Eigen::VectorXd values(const AlphaVectors& gamma);
  std::size_t num_beliefs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ppi
