#include "engine/builtin_kernels.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/greedy.hpp"
#include "engine/model_tracker.hpp"
#include "inference/coupling.hpp"
#include "inference/distributions.hpp"
#include "inference/em.hpp"
#include "inference/ifsc_posterior.hpp"
#include "inference/planning/bpi.hpp"
#include "inference/planning/fsc_evaluation.hpp"
#include "runtime/parallel.hpp"

namespace ppi {

// ---- baum_welch -------------------------------------------------------------------------------

const OptionSchema<EmOptions>& em_schema() {
  static const OptionSchema<EmOptions> schema = [] {
    OptionSchema<EmOptions> s{EmOptions{}};
    s.integer("iterations", &EmOptions::max_iterations, "M-steps per restart").range(0, 1000000);
    s.integer("restarts", &EmOptions::restarts, "random starts; the best final log-likelihood is kept").range(1, 10000);
    s.real("tolerance", &EmOptions::tolerance, "stop when |Δ log-likelihood| ≤ tolerance·|log-likelihood|").at_least(0);
    s.real("pseudo_count", &EmOptions::pseudo_count, "κ added to every expected count (MAP M-step)").above(0);
    return s;
  }();
  return schema;
}

namespace {

class BaumWelch : public Kernel {
 public:
  explicit BaumWelch(const KernelContext& ctx) : options_(em_schema().decode(ctx.program.settings)) {
    const ResolvedCall* world = ctx.factor(FactorRole::world_prior);
    if (!world || !world->find("states"))
      throw std::logic_error("baum_welch needs a finite world-model prior with a number of states");
    options_.states = static_cast<int>(world->integer("states"));
  }
  void sweep(InferenceState& state, Rng& rng) override {
    EmOptions o = options_;
    o.seed = rng();
    const IpomdpProblem& p = state.problem();
    const EmResult fit = fit_em(state.data(), p.num_actions, p.num_observations, p.rewards, o);
    state.set_world(std::make_shared<const IpomdpSample>(to_world_sample(fit, p)));
    state.note("em_iterations", fit.iterations);
    state.note("em_log_likelihood", fit.best_log_likelihood);
  }

 private:
  EmOptions options_;
};

// ---- importance_plan --------------------------------------------------------------------------

class ImportancePlan : public Kernel {
 public:
  explicit ImportancePlan(const KernelContext& ctx) {
    const Argument* e = ctx.program.settings.find("epsilon");
    if (!e) throw std::logic_error("importance_plan weighs by the approach's epsilon setting, and the approach has none");
    epsilon_ = e->value.number();
  }
  double weigh(const InferenceState& state, int i, Rng&) const override {
    const RecordedSample& s = state.samples.at(static_cast<std::size_t>(i));
    if (!s.world) throw std::logic_error("importance_plan weighs world models, and this sample has none");
    if (static_cast<std::size_t>(i) >= state.planned.size() || !state.planned[static_cast<std::size_t>(i)])
      throw std::logic_error("importance_plan needs plan(M) of every sample: the spec's plan chain is empty");
    ModelTracker track(s.world, state.planned[static_cast<std::size_t>(i)]);
    const RewardSymbolTable& rewards = state.problem().rewards;
    double ll = 0;
    for (const History& h : state.expert_data().histories) {
      track.reset();
      for (const Step& st : h.steps) {
        ll += std::log(soft_greedy_probability(track.scores(), st.action, epsilon_));
        track.observe(st.action, st.observation, rewards.find(st.reward));
      }
    }
    return ll;
  }

 private:
  double epsilon_ = 0;
};

// ---- weight_value -----------------------------------------------------------------------------

class WeightValue : public Kernel {
 public:
  explicit WeightValue(const KernelContext&) {}
  void begin(InferenceState& state, Rng&) override {
    for (const RecordedSample& s : state.samples)
      if (s.policy) policies_.push_back(s.policy);
  }
  double weigh(const InferenceState& state, int i, Rng&) const override {
    const RecordedSample& s = state.samples.at(static_cast<std::size_t>(i));
    if (!s.world) throw std::logic_error("weight_value weighs world models, and this sample has none");
    if (policies_.empty()) return 0;  // no policy samples: no information about M
    const double a = state.temperature;
    std::vector<double> terms;
    terms.reserve(policies_.size());
    for (const auto& pi : policies_) terms.push_back(a * fsc_value(pi->fsc, s.world->pomdp));
    return dist::log_sum_exp(terms);
  }

 private:
  std::vector<std::shared_ptr<const IfscSample>> policies_;
};

// ---- gibbs_policy -----------------------------------------------------------------------------

class GibbsPolicy : public Kernel {
 public:
  explicit GibbsPolicy(const KernelContext& ctx) : bpi_(ctx.bpi()) {
    prior_ = ctx.posterior_kernel(FactorRole::policy_prior);
    if (!prior_) throw std::logic_error("gibbs_policy needs a policy prior on the graph");
    const Argument* r = ctx.program.settings.find("policy_sweeps");
    sweeps_ = r ? static_cast<int>(r->value.integer) : 1;
  }
  void begin(InferenceState& state, Rng& rng) override {
    chain_ = state.start_chain(*prior_, FactorRole::policy_prior, rng);
    if (!chain_->accepts_pseudo_counts())
      throw std::logic_error("the policy prior's posterior kernel does not take pseudo-counts, which gibbs_policy needs");
    state.set_policy(chain_->draw(rng), chain_->stats());
  }
  void sweep(InferenceState& state, Rng& rng) override {
    if (state.has_world()) {
      // π is the chain's draw with the prior's tail instantiated after the chain's K nodes; the
      // counts reach the chain's nodes, and the tail is drawn afresh from the prior after the sweep
      // (nodes without data carry no counts from one sweep to the next).
      const int K = chain_->parameters().K;
      const IpomdpSample* world = state.world().get();
      std::shared_ptr<const ImprovedPolicy> improved = state.improved_policy(world);
      if (!improved) improved = std::make_shared<const ImprovedPolicy>(improve_in_model(state.policy()->fsc, world->pomdp, bpi_));
      chain_->set_pseudo_counts(ifsc_pseudo_counts(improved->fsc, K, state.temperature));
      state.note("policy_value", improved->value_before);
      state.note("improved_value", improved->value_after(world->pomdp));
    }
    for (int r = 0; r < sweeps_; ++r) chain_->sweep(rng);
    IterationStats st = chain_->stats();
    st.iteration = static_cast<int>(state.sweep);
    state.set_policy(chain_->draw(rng), st);
  }
  void end(InferenceState& state) override {
    if (chain_) state.finish_chain(FactorRole::policy_prior, *chain_);
  }

 private:
  BpiOptions bpi_;
  std::unique_ptr<PriorKernel> prior_;
  std::unique_ptr<PriorChain> chain_;
  int sweeps_ = 1;
};

// ---- mh_world ---------------------------------------------------------------------------------

class MhWorld : public Kernel {
 public:
  explicit MhWorld(const KernelContext& ctx) : bpi_(ctx.bpi()) {
    const ResolvedCall* coupling = ctx.factor(FactorRole::coupling);
    form_ = coupling_form(coupling ? coupling->entry : "exp_value");
  }
  void begin(InferenceState& state, Rng& rng) override {
    if (state.pool.empty()) throw std::logic_error("mh_world proposes from the pool of world models, and the pool is empty");
    state.set_world(state.pool[static_cast<std::size_t>(uniform_index(rng, static_cast<int>(state.pool.size())))]);
  }
  void sweep(InferenceState& state, Rng& rng) override {
    const auto& proposal = state.pool[static_cast<std::size_t>(uniform_index(rng, static_cast<int>(state.pool.size())))];
    const double u = uniform01(rng);
    bool accept = true;
    if (state.has_policy() && state.temperature > 0) {
      const Fsc& pi = state.policy()->fsc;
      const int K = state.policy()->num_instantiated;
      // log f_M(π) in the proposed and the current model, side by side when the chain has a thread
      // to spare (each a pure function of π and its model: the same numbers either way). π
      // improved in each model is shared with the next policy step through the state (the same
      // BPI result, so nothing changes but the time).
      const IpomdpSample* worlds[2] = {proposal.get(), state.world().get()};
      std::shared_ptr<const ImprovedPolicy> improved[2];
      double log_f[2] = {0, 0};
      const int distinct = worlds[0] == worlds[1] ? 1 : 2;
      parallel_for(distinct, state.threads, [&](int i) {
        const IpomdpSample* world = worlds[i];
        if (form_ != CouplingForm::exp_value) {
          improved[i] = state.improved_policy(world);
          if (!improved[i]) improved[i] = std::make_shared<const ImprovedPolicy>(improve_in_model(pi, world->pomdp, bpi_));
        }
        log_f[i] = coupling_log_factor(form_, state.temperature, pi, K, world->pomdp, bpi_, improved[i] ? &improved[i]->fsc : nullptr);
      });
      for (int i = 0; i < distinct; ++i)
        if (improved[i]) state.remember_improved_policy(worlds[i], improved[i]);
      const double proposed = log_f[0], current = log_f[distinct - 1];
      const double log_ratio = proposed - current;
      if (std::isnan(log_ratio)) throw std::runtime_error("the MH log acceptance ratio is NaN");
      accept = std::log(u) < log_ratio;
      state.note("log_f", accept ? proposed : current);
    }
    state.note("mh_accept", accept ? 1 : 0);
    if (accept) state.set_world(proposal);
  }

 private:
  BpiOptions bpi_;
  CouplingForm form_ = CouplingForm::exp_value;
};

}  // namespace

double soft_greedy_probability(const Eigen::VectorXd& q, int action, double epsilon) {
  const int A = static_cast<int>(q.size());
  if (action < 0 || action >= A) throw std::invalid_argument(fmt::format("action {} is out of range (|A| = {})", action, A));
  return (is_greedy(q, action) ? (1 - epsilon) / greedy_count(q) : 0.0) + epsilon / A;
}

std::unique_ptr<Kernel> make_baum_welch(const KernelContext& c) { return std::make_unique<BaumWelch>(c); }
std::unique_ptr<Kernel> make_importance_plan(const KernelContext& c) { return std::make_unique<ImportancePlan>(c); }
std::unique_ptr<Kernel> make_weight_value(const KernelContext& c) { return std::make_unique<WeightValue>(c); }
std::unique_ptr<Kernel> make_gibbs_policy(const KernelContext& c) { return std::make_unique<GibbsPolicy>(c); }
std::unique_ptr<Kernel> make_mh_world(const KernelContext& c) { return std::make_unique<MhWorld>(c); }

}  // namespace ppi
