#include "engine/kernel.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace ppi {

const ResolvedCall* KernelContext::factor(FactorRole role) const {
  const GraphFactor* f = graph.factor(role);
  return f && f->entry ? &*f->entry : nullptr;
}

std::unique_ptr<PriorKernel> KernelContext::posterior_kernel(FactorRole prior) const {
  const ResolvedCall* call = factor(prior);
  if (!call) return nullptr;
  const RoleKernel k = resolve_role(registry, *call, "posterior");
  if (k.name.empty()) throw std::logic_error(fmt::format("{} '{}' has no posterior kernel", kind_name(call->kind), call->entry));
  if (!k.kernel || !k.kernel->kernel().make_prior)
    throw std::logic_error(fmt::format("kernel '{}' of {} '{}' cannot sample a posterior", k.name, kind_name(call->kind), call->entry));
  return k.kernel->kernel().make_prior(*call);
}

BpiOptions KernelContext::bpi() const {
  for (const auto& p : planners)
    if (const auto* b = dynamic_cast<const BpiPlanner*>(p.get())) return b->options();
  BpiOptions o;
  o.iterations = 1;
  return o;
}

void Kernel::begin(InferenceState&, Rng&) {}

void Kernel::end(InferenceState&) {}

void Kernel::sweep(InferenceState&, Rng&) { throw std::logic_error("this kernel has no sweep step (it weighs samples)"); }

double Kernel::weigh(const InferenceState&, int, Rng&) const {
  throw std::logic_error("this kernel does not weigh samples (it is a sweep step)");
}

namespace {

class PriorStep : public Kernel {
 public:
  PriorStep(std::unique_ptr<PriorKernel> prior, FactorRole target) : prior_(std::move(prior)), target_(target) {
    if (!prior_) throw std::invalid_argument("make_prior_step: no prior kernel");
    if (target != FactorRole::world_prior && target != FactorRole::policy_prior)
      throw std::invalid_argument("make_prior_step: the target is the world model or the policy");
  }
  void begin(InferenceState& state, Rng& rng) override {
    chain_ = state.start_chain(*prior_, target_, rng);
  }
  void end(InferenceState& state) override {
    if (!chain_) return;
    if (target_ == FactorRole::policy_prior && state.has_policy()) (void)state.policy();  // completes it while the chain lives
    state.finish_chain(target_, *chain_);
  }
  void sweep(InferenceState& state, Rng& rng) override {
    if (!chain_) throw std::logic_error("PriorStep::sweep before begin");
    chain_->sweep(rng);
    IterationStats st = chain_->stats();
    st.iteration = static_cast<int>(state.sweep);
    if (target_ == FactorRole::world_prior) {
      state.set_world(chain_->draw(rng), st);
      return;
    }
    // The policy's tail is drawn only if this sweep's π_e is read (a recorded sweep), from a stream
    // of its own seeded here, so the numbers do not depend on which sweeps are read.
    const std::uint64_t tail_seed = rng();
    state.set_policy(chain_->parameters(), st, [chain = chain_.get(), tail_seed](HdpParameters& p) {
      Rng tail_rng = make_rng(tail_seed);
      chain->complete(p, tail_rng);
    });
  }

 private:
  std::unique_ptr<PriorKernel> prior_;
  FactorRole target_;
  std::unique_ptr<PriorChain> chain_;
};

}  // namespace

std::unique_ptr<Kernel> make_prior_step(std::unique_ptr<PriorKernel> prior, FactorRole target) {
  return std::make_unique<PriorStep>(std::move(prior), target);
}

}  // namespace ppi
