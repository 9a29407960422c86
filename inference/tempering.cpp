#include "inference/tempering.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "inference/distributions.hpp"

namespace ppi {

std::vector<double> TemperingOptions::powers() const {
  if (replicas < 1) throw std::invalid_argument("tempering: replicas must be at least 1 (got " + std::to_string(replicas) + ")");
  if (!(std::isfinite(hottest) && hottest > 0 && hottest <= 1))
    throw std::invalid_argument("tempering: the hottest likelihood power must be in (0, 1] (got " + std::to_string(hottest) + ")");
  std::vector<double> p(static_cast<std::size_t>(replicas), 1.0);
  for (int k = 1; k < replicas; ++k) p[static_cast<std::size_t>(k)] = std::pow(hottest, static_cast<double>(k) / (replicas - 1));
  return p;
}

TemperedGibbsChain::TemperedGibbsChain(const IohmmData& data, const FiniteGibbsOptions& options,
                                       const TemperingOptions& tempering, Rng& rng)
    : powers_(tempering.powers()) {
  if (!options.weak_limit) throw std::invalid_argument("tempering: needs the weak-limit prior");
  if (options.weak_limit->split_merge > 0 && powers_.size() > 1)
    throw std::invalid_argument("tempering: split-merge moves are not available with tempering (the scans assume power 1)");
  for (std::size_t k = 0; k < powers_.size(); ++k) {
    replicas_.push_back(std::make_unique<FiniteGibbsChain>(data, options, rng));
    replicas_.back()->set_likelihood_power(powers_[k]);
    level_.push_back(static_cast<int>(k));
  }
  accepted_.assign(powers_.size() - 1, 0);
  proposed_.assign(powers_.size() - 1, 0);
}

void TemperedGibbsChain::sweep(Rng& rng) {
  for (auto& r : replicas_) r->sweep(rng);
  // Even pairs (0,1), (2,3), … after even sweeps, odd pairs after odd ones: every pair is tried
  // every second sweep and no replica takes part in two swaps at once.
  for (std::size_t k = static_cast<std::size_t>(sweeps_ % 2); k + 1 < powers_.size(); k += 2) {
    FiniteGibbsChain& a = *replicas_[static_cast<std::size_t>(level_[k])];
    FiniteGibbsChain& b = *replicas_[static_cast<std::size_t>(level_[k + 1])];
    const double log_ratio = (powers_[k] - powers_[k + 1]) * (b.emission_log_likelihood() - a.emission_log_likelihood());
    ++proposed_[k];
    if (std::log(dist::uniform_open01(rng)) < log_ratio) {
      std::swap(level_[k], level_[k + 1]);
      a.set_likelihood_power(powers_[k + 1]);
      b.set_likelihood_power(powers_[k]);
      ++accepted_[k];
    }
  }
  ++sweeps_;
}

IterationStats TemperedGibbsChain::stats() const {
  IterationStats s = cold().stats();
  s.iteration = static_cast<int>(sweeps_);
  long acc = 0;
  for (long a : accepted_) acc += a;
  s.swaps_accepted = static_cast<int>(acc);
  return s;
}

void TemperedGibbsChain::set_pseudo_counts(PseudoCounts) {
  throw std::logic_error("tempering: the weak-limit prior does not take pseudo-counts");
}

TemperedGibbsKernel::TemperedGibbsKernel(FiniteGibbsOptions options, TemperingOptions tempering)
    : options_(std::move(options)), tempering_(tempering) {
  (void)tempering_.powers();         // throws on a bad ladder
  (void)FiniteGibbsKernel(options_);  // and the weak-limit options' own checks
}

std::unique_ptr<PriorChain> TemperedGibbsKernel::start(const IohmmData& data, Rng& rng) const {
  return std::make_unique<TemperedGibbsChain>(data, options_, tempering_, rng);
}

std::unique_ptr<PriorChain> TemperedGibbsKernel::resume(const IohmmData& data, const BeamState&, Rng& rng) const {
  return start(data, rng);  // the replicas start afresh (a warm start of the cold level alone would bias nothing, but is not done)
}

}  // namespace ppi
