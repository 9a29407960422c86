#pragma once
// The expert who gives demonstrations, from the spec's `expert` declaration: `optimal` plans the
// true problem with its planner and acts greedily (the paper does not say how its expert acts);
// `policy_file` runs a saved policy (alpha vectors, a controller or QMDP values, as
// `ppi solve --out` writes them);
// `epsilon_greedy` and `noisy` perturb another expert's actions; `none` gives no demonstrations.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "engine/registry.hpp"
#include "runtime/policy.hpp"
#include "runtime/pomdp.hpp"
#include "runtime/world_simulator.hpp"

namespace ppi {

/// A way to make the expert's controller for one episode (fresh node or belief each time).
struct Expert {
  std::string description;  ///< "optimal(pbvi(beliefs = 500, backups = 25))"
  /// Empty for `none`.
  std::function<std::unique_ptr<Controller>()> make_controller;
  bool gives_demonstrations() const { return static_cast<bool>(make_controller); }
};

/// Builds the expert of a checked `expert` call for the world `world` (which must outlive the
/// expert) through its entry's expert().make. `seed` seeds the expert's planner. Throws
/// ppi::UsageError for an unreadable or unfitting policy file, and for an expert that plans in a
/// world without a tabular model.
Expert make_expert(const ResolvedCall& call, const Registry& registry, const WorldSimulator& world, std::uint64_t seed);

// The built-in experts' factories (an expert entry's expert().make), registered by engine/registry_builtins.cpp.

/// `optimal`: the plan of the call's planner in the true problem, acted greedily or carried out.
Expert optimal_expert(const ResolvedCall& call, const Registry& registry, const WorldSimulator& world, std::uint64_t seed);
/// `policy_file`: a saved policy (in a world without a tabular model: a controller only).
Expert policy_file_expert(const ResolvedCall& call, const Registry& registry, const WorldSimulator& world, std::uint64_t seed);
/// `epsilon_greedy` and `noisy`: the inner expert, its action replaced by a random one (any, or a
/// different one) with the call's probability.
Expert perturbed_expert(const ResolvedCall& call, const Registry& registry, const WorldSimulator& world, std::uint64_t seed);

}  // namespace ppi
