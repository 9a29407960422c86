#include "engine/expert.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <stdexcept>

#include "inference/planning/planner.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi {
namespace {

/// Replaces the inner controller's action by a random one with probability p: any action
/// (epsilon_greedy) or a different one (noisy). The inner controller still sees what happened.
class PerturbedController : public Controller {
 public:
  PerturbedController(std::unique_ptr<Controller> inner, int actions, double p, bool different)
      : inner_(std::move(inner)), actions_(actions), p_(p), different_(different) {}
  void reset(Rng& rng) override { inner_->reset(rng); }
  int act(Rng& rng) override {
    const int a = inner_->act(rng);
    if (uniform01(rng) >= p_) return a;
    if (!different_ || actions_ < 2) return uniform_index(rng, actions_);
    const int other = uniform_index(rng, actions_ - 1);
    return other >= a ? other + 1 : other;
  }
  void observe(int action, int observation, Rng& rng) override { inner_->observe(action, observation, rng); }

 private:
  std::unique_ptr<Controller> inner_;
  int actions_;
  double p_;
  bool different_;
};

}  // namespace

Expert make_expert(const ResolvedCall& call, const Registry& registry, const Pomdp& world, std::uint64_t seed) {
  const Entry& entry = registry.require(EntryKind::expert, call.entry);
  if (entry.expert().no_demonstrations) return {format_call(call), {}};
  Expert out = entry.expert().make(call, registry, world, seed);
  out.description = format_call(call);
  return out;
}

Expert optimal_expert(const ResolvedCall& call, const Registry& registry, const Pomdp& world, std::uint64_t seed) {
  const ResolvedCall& planner_call = call.call("planner");
  std::shared_ptr<const Planner> planner = registry.require(EntryKind::planner, planner_call.entry).planner().make(planner_call);
  if (call.word("act") == "plan") {
    const auto* pbvi = dynamic_cast<const PbviPlanner*>(planner.get());
    if (!pbvi) throw std::logic_error("optimal(act = plan) reached a planner other than PBVI, which the checker refuses");
    planner = pbvi->carrying_out_plans();
  }
  auto planned = std::make_shared<PlannedPolicy>(planner->plan(world, seed));
  Expert out;
  out.make_controller = [planned] { return planned->make_controller(); };
  return out;
}

Expert policy_file_expert(const ResolvedCall& call, const Registry&, const Pomdp& world, std::uint64_t) {
  const Value& f = call.at("file");
  const std::string path = f.path.empty() ? f.text : f.path;
  std::ifstream in(path);
  if (!in) throw UsageError(fmt::format("cannot open the expert's policy file '{}'", path));
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(fmt::format("{}: not valid JSON ({})", path, e.what()));
  }
  auto policy = std::make_shared<LoadedPolicy>(load_policy(doc, path));
  policy->check_fits(world);
  Expert out;
  out.make_controller = [policy, &world] { return policy->make_controller(world); };
  return out;
}

Expert perturbed_expert(const ResolvedCall& call, const Registry& registry, const Pomdp& world, std::uint64_t seed) {
  const bool noisy = call.entry == "noisy";
  Expert out;
  const Expert inner = make_expert(call.call("expert"), registry, world, seed);
  if (!inner.gives_demonstrations()) return out;  // perturbing nobody gives nothing
  const double p = call.number(noisy ? "probability" : "epsilon");
  const int actions = world.num_actions();
  auto make_inner = inner.make_controller;
  out.make_controller = [make_inner, actions, p, noisy] {
    return std::make_unique<PerturbedController>(make_inner(), actions, p, noisy);
  };
  return out;
}

}  // namespace ppi
