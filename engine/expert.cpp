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

/// The world's tabular model, which the expert of `call` plans in; ppi::UsageError without one.
const Pomdp& tabular_model(const WorldSimulator& world, const ResolvedCall& call) {
  if (const Pomdp* m = world.model()) return *m;
  throw UsageError(fmt::format("expert {} plans in the world's tabular model, and this environment is known only as a "
                               "simulator: give the expert as a controller (policy_file) or an expert entry of the simulator's own",
                               format_call(call)));
}

}  // namespace

Expert make_expert(const ResolvedCall& call, const Registry& registry, const WorldSimulator& world, std::uint64_t seed) {
  const Entry& entry = registry.require(EntryKind::expert, call.entry);
  if (entry.expert().no_demonstrations) return {format_call(call), {}};
  Expert out = entry.expert().make(call, registry, world, seed);
  out.description = format_call(call);
  return out;
}

Expert optimal_expert(const ResolvedCall& call, const Registry& registry, const WorldSimulator& world, std::uint64_t seed) {
  const ResolvedCall& planner_call = call.call("planner");
  std::shared_ptr<const Planner> planner = registry.require(EntryKind::planner, planner_call.entry).planner().make(planner_call);
  if (call.word("act") == "plan") {
    const auto* pbvi = dynamic_cast<const PbviPlanner*>(planner.get());
    if (!pbvi) throw std::logic_error("optimal(act = plan) reached a planner other than PBVI, which the checker refuses");
    planner = pbvi->carrying_out_plans();
  }
  auto planned = std::make_shared<PlannedPolicy>(planner->plan(tabular_model(world, call), seed));
  Expert out;
  out.make_controller = [planned] { return planned->make_controller(); };
  return out;
}

Expert policy_file_expert(const ResolvedCall& call, const Registry&, const WorldSimulator& world, std::uint64_t) {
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
  Expert out;
  if (const Pomdp* model = world.model()) {
    policy->check_fits(*model);
    out.make_controller = [policy, model] { return policy->make_controller(*model); };
    return out;
  }
  // Without a table only a controller can act: alpha vectors and Q-values track a belief over
  // the model's states.
  if (!policy->controller)
    throw UsageError(fmt::format("{}: a policy of {} needs the world's tabular model, and environment has none (a world "
                                 "known only as a simulator runs a finite-state controller)",
                                 path, policy->kind == "qmdp" ? "Q-values" : "alpha vectors"));
  const WorldSymbols& symbols = world.symbols();
  if (policy->controller->num_actions() != symbols.num_actions() || policy->controller->num_observations() != symbols.num_observations())
    throw UsageError(fmt::format("{}: the controller has {} actions and {} observations; the world has {} and {}", path,
                                 policy->controller->num_actions(), policy->controller->num_observations(), symbols.num_actions(),
                                 symbols.num_observations()));
  out.make_controller = [policy] { return std::make_unique<FscController>(*policy->controller); };
  return out;
}

Expert perturbed_expert(const ResolvedCall& call, const Registry& registry, const WorldSimulator& world, std::uint64_t seed) {
  const bool noisy = call.entry == "noisy";
  Expert out;
  const Expert inner = make_expert(call.call("expert"), registry, world, seed);
  if (!inner.gives_demonstrations()) return out;  // perturbing nobody gives nothing
  const double p = call.number(noisy ? "probability" : "epsilon");
  const int actions = world.symbols().num_actions();
  auto make_inner = inner.make_controller;
  out.make_controller = [make_inner, actions, p, noisy] {
    return std::make_unique<PerturbedController>(make_inner(), actions, p, noisy);
  };
  return out;
}

}  // namespace ppi
