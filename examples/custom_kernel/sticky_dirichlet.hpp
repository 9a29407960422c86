#pragma once
// A user-defined world-model prior for ppi, added through the registry exactly like a built-in
// (docs/tutorial.md walks through it).
//
//   sticky_dirichlet(states = K, stickiness = κ, transitions = α, observations = H_o, rewards = H_r)
//
// A world model with a fixed number K of states whose transition rows are Dirichlet with extra
// mass κ on staying put (the finite, "weak limit" form of the sticky HDP-HMM of Fox et al. 2008):
//   T[a](j, ·) ~ Dir(α, ..., α + κ (at j), ..., α),   Ω[a](k, ·) ~ Dir(H_o),   R[a](j, ·) ~ Dir(H_r),
//   s_1 ~ Dir(1, ..., 1).
// Its posterior kernel `sticky_gibbs` is a blocked Gibbs sampler: rows given the state sequences
// (conjugate Dirichlet draws), then every episode's states given the rows by forward filtering,
// backward sampling. It holds its rows as a ppi::FiniteDraw, which gives the layout every chain
// reports.
#include <map>
#include <string>

#include "engine/registry.hpp"
#include "inference/prior_chain.hpp"

namespace sticky {

struct StickyOptions {
  int states = 4;
  double stickiness = 10;
  double transitions = 1;
  std::map<std::string, double> emissions;  ///< H of each output channel, by the channel's name
};

/// The kernel: a ppi::PriorKernel, the interface every prior's posterior sampler implements. It
/// starts chains (ppi::PriorChain) that ppi advances one sweep at a time.
class StickyGibbs : public ppi::PriorKernel {
 public:
  explicit StickyGibbs(StickyOptions options) : options_(std::move(options)) {}
  std::unique_ptr<ppi::PriorChain> start(const ppi::IohmmData& data, ppi::Rng& rng) const override;

 private:
  StickyOptions options_;
};

/// Adds the world-model prior `sticky_dirichlet` and its kernel `sticky_gibbs` to `registry`.
/// Called by the plugin's entry point (plugin.cpp) and by executables that link ppi (main.cpp).
void register_sticky_dirichlet(ppi::Registry& registry);

}  // namespace sticky
