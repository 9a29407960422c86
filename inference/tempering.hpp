#pragma once
// Parallel tempering for the weak-limit sampler: R replicas of a FiniteGibbsChain on
// the same data, replica k targeting the tempered posterior
//   π_k(S, θ, α0, γ, β) ∝ p(θ, α0, γ, β) p(S | θ) p(Y | S, θ)^{p_k},   1 = p_0 > p_1 > … > p_{R−1} > 0,
// the powers on a geometric ladder from 1 to `hottest` (only the emission likelihood is tempered,
// so the hyperparameter and transition updates stay exact conjugate draws). After every sweep of
// every replica, swaps between neighbouring levels are proposed — the even pairs after even
// sweeps, the odd pairs after odd ones — and accepted with probability
//   min(1, exp((p_k − p_{k+1}) (log L(x_{k+1}) − log L(x_k)))),   L(x) = p(Y | S, θ) along x's path,
// which keeps the product of the π_k invariant; level 0 is the posterior and is what the chain
// reports. Swapping exchanges the levels' powers, not the states, so nothing is copied.
#include <memory>
#include <vector>

#include "inference/finite_gibbs.hpp"

namespace ppi {

struct TemperingOptions {
  int replicas = 1;      ///< R ≥ 1 (1: no tempering)
  double hottest = 0.25; ///< p_{R−1}, in (0, 1]
  /// The ladder p_k = hottest^{k/(R−1)}. Throws std::invalid_argument on bad settings.
  std::vector<double> powers() const;
};

/// R tempered weak-limit chains with swaps; reports level 0.
class TemperedGibbsChain : public PriorChain {
 public:
  TemperedGibbsChain(const IohmmData& data, const FiniteGibbsOptions& options, const TemperingOptions& tempering, Rng& rng);

  void sweep(Rng& rng) override;
  HdpParameters parameters() const override { return cold().parameters(); }
  std::optional<BeamState> snapshot() const override { return cold().snapshot(); }
  IterationStats stats() const override;
  bool accepts_pseudo_counts() const override { return false; }
  void set_pseudo_counts(PseudoCounts counts) override;

  /// The replica at level 0 (power 1).
  const FiniteGibbsChain& cold() const { return *replicas_[level_[0]]; }
  /// Swaps accepted / proposed so far, per neighbouring pair (k, k + 1).
  const std::vector<long>& swaps_accepted() const { return accepted_; }
  const std::vector<long>& swaps_proposed() const { return proposed_; }

 private:
  std::vector<double> powers_;
  std::vector<std::unique_ptr<FiniteGibbsChain>> replicas_;
  std::vector<int> level_;  ///< level → replica
  std::vector<long> accepted_, proposed_;
  long sweeps_ = 0;
};

/// The kernel (registry: `sample_world` with ipomdp(replicas = R > 1)).
class TemperedGibbsKernel : public PriorKernel {
 public:
  TemperedGibbsKernel(FiniteGibbsOptions options, TemperingOptions tempering);
  std::unique_ptr<PriorChain> start(const IohmmData& data, Rng& rng) const override;
  std::unique_ptr<PriorChain> resume(const IohmmData& data, const BeamState& from, Rng& rng) const override;

 private:
  FiniteGibbsOptions options_;
  TemperingOptions tempering_;
};

}  // namespace ppi
