#include "engine/inference_state.hpp"

#include <stdexcept>

namespace ppi {

InferenceState::InferenceState(std::shared_ptr<const InferenceInputs> inputs, int chain)
    : inputs_(std::move(inputs)), chain_(chain) {
  if (!inputs_) throw std::invalid_argument("InferenceState: no inputs");
}

void InferenceState::prepare_concurrent_reads() const {
  expert_data();
  world_data();
  policy_data();
}

const Dataset& InferenceState::expert_data() const {
  if (!expert_) expert_ = inputs_->data.only(Source::expert);
  return *expert_;
}

const IohmmData& InferenceState::world_data() const {
  if (!world_data_) {
    const IpomdpProblem& p = problem();
    world_data_ = world_model_data(data(), p.num_actions, p.num_observations, p.rewards);
  }
  return *world_data_;
}

const IohmmData& InferenceState::policy_data() const {
  if (!policy_data_) policy_data_ = ppi::policy_data(data(), problem().num_actions, problem().num_observations);
  return *policy_data_;
}

void InferenceState::set_world(HdpParameters params, const IterationStats& stats) {
  world_params_ = std::move(params);
  world_model_.reset();
  improved_.clear();  // the converted model's address may be reused: forget what was keyed by it
  world_stats_ = stats;
}

void InferenceState::set_world(std::shared_ptr<const IpomdpSample> model) {
  if (!model) throw std::invalid_argument("InferenceState::set_world: no model");
  world_params_.reset();
  world_model_ = std::move(model);
  world_stats_ = IterationStats{};
  world_stats_.num_states = world_model_->num_instantiated;
  world_stats_.log_joint = world_model_->log_joint;
  world_stats_.log_likelihood = world_model_->log_likelihood;
  world_stats_.alpha0 = world_model_->alpha0;
  world_stats_.gamma = world_model_->gamma;
}

const std::shared_ptr<const IpomdpSample>& InferenceState::world() const {
  if (!world_model_) {
    if (!world_params_) throw std::logic_error("the world model M has not been drawn yet (no step of the program sets it)");
    HdpSample draw;
    draw.params = *world_params_;
    draw.iteration = world_stats_.iteration;
    draw.log_joint = world_stats_.log_joint;
    draw.log_likelihood = world_stats_.log_likelihood;
    world_model_ = std::make_shared<const IpomdpSample>(to_ipomdp_sample(draw, problem(), BeamSamplerOptions{}));
  }
  return world_model_;
}

void InferenceState::set_policy(HdpParameters params, const IterationStats& stats, std::function<void(HdpParameters&)> complete) {
  policy_params_ = std::move(params);
  policy_complete_ = std::move(complete);
  policy_.reset();
  improved_.clear();
  policy_stats_ = stats;
}

const std::shared_ptr<const IfscSample>& InferenceState::policy() const {
  if (!policy_) {
    if (!policy_params_) throw std::logic_error("the expert's policy π_e has not been drawn yet (no step of the program sets it)");
    complete_policy();
    HdpSample draw;
    draw.params = *policy_params_;
    draw.iteration = policy_stats_.iteration;
    draw.log_joint = policy_stats_.log_joint;
    draw.log_likelihood = policy_stats_.log_likelihood;
    policy_ = std::make_shared<const IfscSample>(to_ifsc_sample(draw, problem().num_actions, problem().num_observations));
  }
  return policy_;
}

std::shared_ptr<const ImprovedPolicy> InferenceState::improved_policy(const IpomdpSample* world) const {
  for (const auto& [w, p] : improved_)
    if (w == world) return p;
  return nullptr;
}

void InferenceState::remember_improved_policy(const IpomdpSample* world, std::shared_ptr<const ImprovedPolicy> improved) {
  for (auto& [w, p] : improved_)
    if (w == world) {
      p = std::move(improved);
      return;
    }
  improved_.emplace_back(world, std::move(improved));
}

const HdpParameters& InferenceState::policy_parameters() const {
  if (!policy_params_) throw std::logic_error("the expert's policy π_e has not been drawn by a chain yet");
  complete_policy();
  return *policy_params_;
}

void InferenceState::complete_policy() const {
  if (!policy_complete_) return;
  const auto complete = std::move(policy_complete_);
  policy_complete_ = nullptr;
  complete(*policy_params_);
}

std::unique_ptr<PriorChain> InferenceState::start_chain(const PriorKernel& prior, FactorRole role, Rng& rng) const {
  const bool world = role == FactorRole::world_prior;
  const IohmmData& data = world ? world_data() : policy_data();
  const std::optional<BeamState>* from = warm_from ? (world ? &warm_from->world : &warm_from->policy) : nullptr;
  return from && *from ? prior.resume(data, **from, rng) : prior.start(data, rng);
}

void InferenceState::finish_chain(FactorRole role, const PriorChain& chain) {
  (role == FactorRole::world_prior ? warm_to.world : warm_to.policy) = chain.snapshot();
}

}  // namespace ppi
