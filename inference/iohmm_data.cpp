#include "inference/iohmm_data.hpp"

#include "runtime/world_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ppi {

int IohmmSpec::channel(std::string_view name) const {
  std::string names;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    if (channels[c].name == name) return static_cast<int>(c);
    names += (names.empty() ? "" : ", ") + channels[c].name;
  }
  throw std::invalid_argument("the data have no channel '" + std::string(name) + "' (" +
                              (names.empty() ? std::string("no channels") : "channels: " + names) + ")");
}

void IohmmSpec::validate() const {
  if (num_inputs < 1) throw std::invalid_argument("IohmmSpec: num_inputs must be >= 1");
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const auto& ch = channels[c];
    if (ch.num_symbols < 1)
      throw std::invalid_argument("IohmmSpec: channel " + std::to_string(c) + " (" + ch.name + ") has no symbols");
    if (!final_state && ch.attach == Attach::next)
      throw std::invalid_argument("IohmmSpec: channel " + std::to_string(c) + " (" + ch.name +
                                  ") attaches to the next state but the final state is dropped");
  }
}

int IohmmData::num_steps() const {
  int n = 0;
  for (const auto& e : episodes) n += e.size();
  return n;
}

void IohmmData::validate() const {
  spec.validate();
  const std::size_t C = spec.channels.size();
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    const auto& ep = episodes[e];
    const std::string where = "IohmmData: episode " + std::to_string(e);
    if (ep.outputs.size() != C)
      throw std::invalid_argument(where + " has " + std::to_string(ep.outputs.size()) + " output channels, expected " +
                                  std::to_string(C));
    for (int t = 0; t < ep.size(); ++t)
      if (ep.inputs[t] < 0 || ep.inputs[t] >= spec.num_inputs)
        throw std::invalid_argument(where + " step " + std::to_string(t) + ": input " + std::to_string(ep.inputs[t]) +
                                    " out of range [0, " + std::to_string(spec.num_inputs) + ")");
    for (std::size_t c = 0; c < C; ++c) {
      if (static_cast<int>(ep.outputs[c].size()) != ep.size())
        throw std::invalid_argument(where + " channel " + spec.channels[c].name + ": " +
                                    std::to_string(ep.outputs[c].size()) + " outputs for " +
                                    std::to_string(ep.size()) + " inputs");
      for (int t = 0; t < ep.size(); ++t)
        if (ep.outputs[c][t] < 0 || ep.outputs[c][t] >= spec.channels[c].num_symbols)
          throw std::invalid_argument(where + " step " + std::to_string(t) + " channel " + spec.channels[c].name +
                                      ": symbol " + std::to_string(ep.outputs[c][t]) + " out of range [0, " +
                                      std::to_string(spec.channels[c].num_symbols) + ")");
    }
  }
}

RewardSymbolTable RewardSymbolTable::from_values(std::vector<double> values, double tolerance) {
  RewardSymbolTable r;
  r.tolerance_ = tolerance;
  try {
    r.values_ = distinct_values(std::move(values), tolerance);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("RewardSymbolTable: reward values must be finite");
  }
  return r;
}

RewardSymbolTable RewardSymbolTable::from_pomdp(const Pomdp& pomdp, double tolerance) {
  std::vector<double> v(pomdp.R.data(), pomdp.R.data() + pomdp.R.size());
  return from_values(std::move(v), tolerance);
}

RewardSymbolTable RewardSymbolTable::from_data(const Dataset& data, double tolerance) {
  std::vector<double> v;
  for (const auto& h : data.histories)
    for (const auto& s : h.steps) v.push_back(s.reward);
  return from_values(std::move(v), tolerance);
}

int RewardSymbolTable::find(double r) const {
  auto it = std::lower_bound(values_.begin(), values_.end(), r);
  int best = -1;
  double best_d = 0.0;
  for (auto cand : {it, it == values_.begin() ? it : std::prev(it)}) {
    if (cand == values_.end()) continue;
    const double d = std::abs(*cand - r);
    if (d <= tolerance_ * std::max(1.0, std::abs(r)) && (best < 0 || d < best_d)) {
      best = static_cast<int>(cand - values_.begin());
      best_d = d;
    }
  }
  return best;
}

int RewardSymbolTable::symbol(double r) const {
  const int s = find(r);
  if (s < 0) throw std::invalid_argument("RewardSymbolTable: reward " + std::to_string(r) + " is not in the reward set");
  return s;
}

IohmmData world_model_data(const Dataset& data, int num_actions, int num_observations, const RewardSymbolTable& rewards) {
  if (rewards.size() < 1) throw std::invalid_argument("world_model_data: the reward symbol table is empty");
  IohmmData d;
  d.spec.num_inputs = num_actions;
  d.spec.final_state = true;
  d.spec.channels = {{kObservationChannelName, num_observations, Attach::next, true},
                     {kRewardChannelName, rewards.size(), Attach::current, true}};
  for (const auto& h : data.histories) {
    if (h.steps.empty()) continue;
    IohmmEpisode ep;
    ep.outputs.resize(2);
    for (const auto& s : h.steps) {
      ep.inputs.push_back(s.action);
      ep.outputs[kObservationChannel].push_back(s.observation);
      ep.outputs[kRewardChannel].push_back(rewards.symbol(s.reward));
    }
    d.episodes.push_back(std::move(ep));
  }
  d.validate();
  return d;
}

IohmmData policy_data(const Dataset& data, int num_actions, int num_observations) {
  IohmmData d;
  d.spec.num_inputs = num_observations;
  d.spec.final_state = false;
  d.spec.channels = {{kActionChannelName, num_actions, Attach::current, false}};
  for (const auto& h : data.histories) {
    if (h.source != Source::expert || h.steps.empty()) continue;
    IohmmEpisode ep;
    ep.outputs.resize(1);
    for (const auto& s : h.steps) {
      ep.inputs.push_back(s.observation);
      ep.outputs[kActionChannel].push_back(s.action);
    }
    d.episodes.push_back(std::move(ep));
  }
  d.validate();
  return d;
}

}  // namespace ppi
