#include "inference/prior_tail.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ppi {

void PriorTailOptions::validate() const {
  if (horizon < 0) throw std::invalid_argument("prior tail: the horizon must be >= 0 (got " + std::to_string(horizon) + ")");
  if (!(tolerance > 0 && tolerance <= 1))
    throw std::invalid_argument("prior tail: the tolerance must be in (0, 1] (got " + std::to_string(tolerance) + ")");
  if (max_added < 0) throw std::invalid_argument("prior tail: max_added must be >= 0");
}

double aggregate_reach_bound(const HdpParameters& p, int horizon) {
  const int K = p.K;
  if (horizon <= 0) return 0.0;
  if (K == 0) return 1.0;
  Eigen::VectorXd r = Eigen::VectorXd::Zero(K), next(K);
  for (int t = 1; t < horizon; ++t) {
    for (int n = 0; n < K; ++n) {
      double worst = 0.0;
      for (const RowMatrix& T : p.transitions)
        worst = std::max(worst, T(n, K) + T.row(n).head(K).dot(r.transpose()));
      next[n] = std::min(worst, 1.0);
    }
    r.swap(next);
    if (r.maxCoeff() >= 1.0) break;  // cannot grow further
  }
  return std::min(1.0, p.start[K] + p.start.head(K).dot(r));
}

TailReport extend_tail(HdpParameters& params, const IohmmSpec& spec, const BeamSamplerOptions& prior,
                       const PriorTailOptions& tail, Rng& rng) {
  TailReport out;
  if (!tail.enabled()) return out;
  out.bound = aggregate_reach_bound(params, tail.horizon);
  while (out.bound > tail.tolerance && out.added < tail.max_added) {
    // The bound costs O(H·X·K²): check after batches that grow with K, so the whole extension
    // costs a few bounds at the final size.
    const int batch = std::min(std::max(1, params.K / 8), tail.max_added - out.added);
    for (int i = 0; i < batch; ++i) instantiate_state(params, spec, prior, rng);
    out.added += batch;
    out.bound = aggregate_reach_bound(params, tail.horizon);
  }
  return out;
}

}  // namespace ppi
