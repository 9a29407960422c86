#pragma once
// A draw of a prior with a fixed number K of states: the rows a finite kernel holds (start, K × K
// transitions per input, emissions per channel), and the one conversion to the HdpParameters
// layout every prior's chain reports (prior_chain.hpp): the K states followed by an empty
// remainder, so a finite prior never writes the remainder index, β or γ itself.
#include <Eigen/Dense>

#include <optional>
#include <vector>

#include "inference/beam_sampler.hpp"
#include "inference/iohmm_data.hpp"

namespace ppi {

/// The rows of one draw of a K-state IO-HMM.
struct FiniteDraw {
  Eigen::VectorXd start;                          ///< K, P(s_1)
  std::vector<RowMatrix> transitions;             ///< [input] K × K
  std::vector<std::vector<RowMatrix>> emissions;  ///< [channel][row] K × num_symbols (rows: inputs, or 1)

  /// Zero rows of K states shaped for `spec` (to fill in place). std::invalid_argument for K < 1.
  static FiniteDraw zeros(const IohmmSpec& spec, int K);
  int states() const { return static_cast<int>(start.size()); }

  /// The HdpParameters layout: the K states, then the remainder with no mass (β_K = 0, start[K] =
  /// 0, every remainder column 0). `beta`: the K top-level weights (a weak-limit HDP's), uniform
  /// when absent; `alpha0`, `gamma`: the concentrations the chain reports (a finite prior has no γ:
  /// 1 keeps the layout's invariants).
  HdpParameters parameters(double alpha0, double gamma = 1.0, const std::optional<Eigen::VectorXd>& beta = std::nullopt) const;
};

/// FiniteDraw::parameters on rows held elsewhere (a chain's own members).
HdpParameters finite_parameters(const Eigen::VectorXd& start, const std::vector<RowMatrix>& transitions,
                                const std::vector<std::vector<RowMatrix>>& emissions, double alpha0, double gamma,
                                const std::optional<Eigen::VectorXd>& beta);

}  // namespace ppi
