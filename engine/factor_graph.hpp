#pragma once
// The factor graph of a spec: the graphical model of Fig. 1(b) of Doshi-Velez, Wingate, Roy &
// Tenenbaum (NIPS 2010), with the entries the spec chose on its factors.
//
//   variables  M (the world model), π_e (the expert's policy)                        latent
//              D_a (the agent's histories), D_e^{o,r} and D_e^a (the expert's)       observed
//   factors    g_M(M)                 the world-model prior
//              p(D_a, D_e^{o,r} | M)  the likelihood of the world model
//              g_π(π_e)               the policy prior
//              p(D_e^a | π_e)         the likelihood of the expert's policy
//              f_M(π_e)               the coupling, with its temperature schedule a_k
//
// A spec without a policy prior has the graph of Fig. 1(a) (M, D_a, D_e^{o,r}, g_M and the
// likelihood); an expert `none` removes the expert's data. lang/lower builds the graph from a
// checked spec; engine/inference_program reads its shape to choose the kernels. The graph
// prints as text (golden-tested) and as Graphviz dot.
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/registry.hpp"

namespace ppi {

/// Variable ids (stable, ASCII; the display names are Unicode).
inline constexpr std::string_view kVarWorld = "M";
inline constexpr std::string_view kVarPolicy = "pi_e";
inline constexpr std::string_view kVarAgentData = "D_a";
inline constexpr std::string_view kVarExpertObservations = "D_e_or";
inline constexpr std::string_view kVarExpertActions = "D_e_a";

enum class VariableRole { latent, observed };

struct GraphVariable {
  std::string id;       ///< "pi_e"
  std::string name;     ///< "π_e"
  VariableRole role = VariableRole::latent;
  std::string meaning;  ///< "the expert's policy"
};

enum class FactorRole { world_prior, world_likelihood, policy_prior, policy_likelihood, coupling };

struct GraphFactor {
  FactorRole role = FactorRole::world_prior;
  std::string id;                     ///< "g_M", "p_M", "g_pi", "p_pi", "f_M"
  std::string name;                   ///< "g_M(M)", "p(D_a, D_e^{o,r} | M)", ...
  std::vector<std::string> variables; ///< ids of the variables it touches
  std::string meaning;
  std::string declaration;            ///< the spec's name for it ("M", "pi", "f"); "" for likelihoods
  std::optional<ResolvedCall> entry;  ///< priors and the coupling: the checked call
  std::optional<Value> scale;         ///< the coupling: its scale a_k (a number, schedule call or reference)
};

/// Where data comes from.
struct DataSource {
  std::string name;  ///< the declaration's name ("tiger", "demo")
  ResolvedCall value;
};

class FactorGraph {
 public:
  std::vector<GraphVariable> variables;
  std::vector<GraphFactor> factors;
  DataSource environment;                                ///< D_a's source
  DataSource expert;                                     ///< D_e's source (`none`: no data)
  std::vector<std::pair<std::string, Value>> schedules;  ///< declared schedules, in order
  ResolvedCall inference;                                ///< the `infer` choice and its settings
  std::vector<ResolvedCall> planners;                    ///< plan(M)
  ResolvedCall experiment;                               ///< the protocol

  const GraphVariable* variable(std::string_view id) const;
  const GraphFactor* factor(FactorRole role) const;
  bool has_variable(std::string_view id) const { return variable(id) != nullptr; }
  /// The value of declared schedule `name`, or nullptr.
  const Value* schedule(std::string_view name) const;

  /// "a = geometric(from = 0.1, to = 10, sweeps = 500)" for a reference, the call or number itself
  /// otherwise ("" without a coupling).
  std::string scale_text() const;

  /// The readable listing (golden files tests/lang/golden/examples/*.graph):
  ///   variables:
  ///     M          latent    the world model (a POMDP)
  ///     ...
  ///   factors:
  ///     g_M(M)     world-model prior M ~ ipomdp(alpha ~ gamma(shape = 1, rate = 1), ...)
  ///     ...
  ///   data:
  ///     D_a        from the agent acting in environment tiger = pomdp(file = "tiger.95.POMDP")
  ///     ...
  std::string to_text() const;
  /// Graphviz: variables as ellipses (observed ones filled), factors as boxes.
  std::string to_dot() const;
  nlohmann::json to_json() const;
};

}  // namespace ppi
