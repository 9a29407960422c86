#pragma once
// The beam sampler's view of data: input–output sequences.
//
// One episode has L steps with an input symbol x_t and, per output channel c, an output symbol
// y^c_t (t = 1..L). The hidden states are s_1..s_{L+1}, or s_1..s_L when the spec drops the final
// state (the iFSC: n_{L+1} emits nothing and is marginalised out exactly). The transition
// s_t → s_{t+1} is driven by x_t. Channel c's symbol y^c_t is emitted by s_t (attach = current)
// or by s_{t+1} (attach = next), from the row indexed by x_t when the channel depends on the input
// and from a single row otherwise.
//
//   world model (iPOMDP):  x_t = a_t;  channel "observation" o_t from s_{t+1}, row a_t;
//                          channel "reward" r_t (a symbol) from s_t, row a_t;  s_{L+1} kept.
//   policy (iFSC):         x_t = o_t;  channel "action" a_t from n_t, one row;  n_{L+1} dropped.
#include <string>
#include <string_view>
#include <vector>

#include "runtime/history.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

/// Which hidden state emits a channel's symbol of step t.
enum class Attach { current, next };

/// One output channel of an IO-HMM.
struct OutputChannel {
  std::string name;
  int num_symbols = 1;
  Attach attach = Attach::current;
  bool depends_on_input = true;
  /// Number of emission rows per state: the number of inputs, or 1.
  int num_rows(int num_inputs) const { return depends_on_input ? num_inputs : 1; }
};

/// The structure shared by every episode. Any number of channels is accepted (the two uses need
/// one or two; zero gives a pure input-driven HDP-HMM, handy for prior tests).
struct IohmmSpec {
  int num_inputs = 1;
  std::vector<OutputChannel> channels;
  /// false: the state after the last input is dropped (no channel may then attach to `next`).
  bool final_state = true;

  /// Throws std::invalid_argument on a non-positive count or an impossible attachment.
  void validate() const;
  /// The index of the channel named `name` ("observation", "reward", "action"): what a kernel
  /// reads instead of positions. std::invalid_argument naming the channels there are otherwise.
  int channel(std::string_view name) const;
};

/// One episode: inputs[t] and outputs[c][t] for t = 0..L-1 (0-based here).
struct IohmmEpisode {
  std::vector<int> inputs;
  std::vector<std::vector<int>> outputs;
  int size() const { return static_cast<int>(inputs.size()); }
  /// Number of hidden states: L + 1 with the final state, else L.
  int num_states(const IohmmSpec& spec) const { return size() + (spec.final_state ? 1 : 0); }
};

/// A data set for the beam sampler.
struct IohmmData {
  IohmmSpec spec;
  std::vector<IohmmEpisode> episodes;

  int num_steps() const;
  /// Throws std::invalid_argument naming the episode, channel and step of the first bad symbol.
  void validate() const;
};

/// Maps real reward values to categorical symbols and back (value()). Values closer
/// than `tolerance`·max(1, |r|) are the same symbol. Symbols are in ascending order of value.
class RewardSymbolTable {
 public:
  RewardSymbolTable() = default;
  static RewardSymbolTable from_values(std::vector<double> values, double tolerance = 1e-9);
  /// The domain's reward set: the distinct entries of R(s, a) (what the simulator returns).
  /// Build from the domain whenever one is known, so |R| does not change between updates.
  static RewardSymbolTable from_pomdp(const Pomdp& pomdp, double tolerance = 1e-9);
  /// The distinct rewards seen in `data` (fallback when the domain's reward set is unknown).
  static RewardSymbolTable from_data(const Dataset& data, double tolerance = 1e-9);

  int size() const { return static_cast<int>(values_.size()); }
  const std::vector<double>& values() const { return values_; }
  double value(int symbol) const { return values_.at(static_cast<std::size_t>(symbol)); }
  /// The symbol of reward r; −1 if r matches no symbol.
  int find(double r) const;
  /// The symbol of reward r; throws std::invalid_argument if r matches no symbol.
  int symbol(double r) const;

 private:
  std::vector<double> values_;
  double tolerance_ = 1e-9;
};

/// The channel names of world_model_data and policy_data.
inline constexpr const char* kObservationChannelName = "observation";
inline constexpr const char* kRewardChannelName = "reward";
inline constexpr const char* kActionChannelName = "action";
/// Channel indices of world_model_data.
inline constexpr int kObservationChannel = 0;
inline constexpr int kRewardChannel = 1;
/// Channel index of policy_data.
inline constexpr int kActionChannel = 0;

/// The iPOMDP world-model data: every history, agent and expert (actions are exogenous
/// inputs). Empty histories are skipped. Throws std::invalid_argument on an out-of-range action or
/// observation, or a reward outside `rewards`.
IohmmData world_model_data(const Dataset& data, int num_actions, int num_observations, const RewardSymbolTable& rewards);

/// The iFSC policy data: expert histories only, inputs = observations, one channel
/// "action" emitted by the current node with no input dependence, final node dropped.
IohmmData policy_data(const Dataset& data, int num_actions, int num_observations);

}  // namespace ppi
