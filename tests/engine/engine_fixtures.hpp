#pragma once
// Shared by the acting tests (model tracker, agent): known models as world-model samples, their
// plans by one named planner, and tiger's "listen until two growls agree" controller.
#include <cstdint>
#include <memory>
#include <string>

#include "engine/model_tracker.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "inference/planning/plan_chain.hpp"
#include "runtime/fsc.hpp"

namespace ppi::testing {

/// Tiger's actions and observations (domains::tiger, the order of tiger.95.POMDP).
inline constexpr int kListen = 0, kOpenLeft = 1, kOpenRight = 2;
inline constexpr int kHearLeft = 0, kHearRight = 1;

/// A known model as a world-model sample (deterministic rewards over `rewards`).
inline std::shared_ptr<const IpomdpSample> as_sample(const Pomdp& p, const RewardSymbolTable& rewards) {
  return std::make_shared<const IpomdpSample>(known_model_sample(p, rewards));
}

/// The plan of `p` by one planner, "pbvi", "bpi" or anything else for QMDP, with the options given.
inline std::shared_ptr<const SolvedModel> solved_by(const Pomdp& p, const std::string& planner, const PbviOptions& pbvi,
                                                    const BpiOptions& bpi, std::uint64_t seed) {
  std::shared_ptr<const Planner> chosen;
  if (planner == "pbvi") chosen = std::make_shared<const PbviPlanner>(pbvi);
  else if (planner == "bpi") chosen = std::make_shared<const BpiPlanner>(bpi);
  else chosen = std::make_shared<const QmdpPlanner>(QmdpOptions{});
  return std::make_shared<const SolvedModel>(solve_plan_chain(p, {chosen}, seed));
}

/// Tiger's "listen until two growls agree" controller: 5 deterministic nodes.
/// 0 listen (L→1, R→2); 1 listen (L→3, R→0); 2 listen (R→4, L→0); 3 open-right → 0; 4 open-left → 0.
inline Fsc listen_twice() {
  return Fsc::deterministic(3, {kListen, kListen, kListen, kOpenRight, kOpenLeft}, {{1, 2}, {3, 0}, {0, 4}, {0, 0}, {0, 0}});
}

}  // namespace ppi::testing
