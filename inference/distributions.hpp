#pragma once
// Random variates and log-space helpers shared by the samplers.
//
// Every draw takes the caller's Rng: there is no global engine. Gamma variates are drawn in log
// space so that Dirichlet and Beta draws with parameters around 1e-6 (α0·β_k of a far stick) never
// return NaN, an all-zero vector or 0/0. For shape a < 1 we use log G = log G' + log(U)/a with
// G' ~ Gamma(a + 1) (Marsaglia & Tsang 2000); the Bernoulli approximation of the Matlab reference
// code is never used. Gamma distributions are (shape, RATE): the mean is shape/rate.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "runtime/rng.hpp"

namespace ppi::dist {

/// A uniform double in [0, 1) from the top 53 bits of one engine output (inline: the samplers'
/// hot loops draw ~10^4 of these per sweep).
inline double uniform01_fast(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// A uniform double in the open interval (0, 1): never exactly 0, so log(U) and U·x > 0 are safe.
inline double uniform_open01(Rng& rng) {
  for (;;) {
    const double u = uniform01_fast(rng);
    if (u > 0.0) return u;
  }
}

/// An index drawn with probability ∝ w[i] ≥ 0 (total = Σ w, > 0); never returns a zero-weight index.
template <class Weights>
int categorical(Rng& rng, const Weights& w, int n, double total) {
  double u = uniform01_fast(rng) * total;
  int last = -1;
  for (int i = 0; i < n; ++i) {
    if (!(w[i] > 0.0)) continue;
    last = i;
    u -= w[i];
    if (u < 0.0) return i;
  }
  return last;  // rounding pushed u past the end: the last positive weight
}

/// A standard normal variate.
double standard_normal(Rng& rng);

/// log G with G ~ Gamma(shape, 1). shape > 0 gives a finite value (possibly very negative);
/// shape == 0 gives −∞ (the point mass at 0, the limit of a vanishing Dirichlet parameter).
/// Throws std::invalid_argument for a negative or NaN shape.
double log_gamma_variate(Rng& rng, double shape);

/// G ~ Gamma(shape, rate), mean shape/rate. May underflow to 0 for tiny shapes; use
/// log_gamma_variate when the logarithm is what you need.
double gamma_variate(Rng& rng, double shape, double rate);

/// A Beta(a, b) draw kept in log space: log x and log(1 − x), each accurate even when x is within
/// 1e-300 of 0 or 1. a, b ≥ 0 and not both 0.
struct LogBeta {
  double log_x = 0.0;
  double log_1mx = 0.0;
};
LogBeta log_beta_variate(Rng& rng, double a, double b);

/// x ~ Beta(a, b) (through log_beta_variate).
double beta_variate(Rng& rng, double a, double b);

/// Bernoulli(p) draw: true with probability p.
bool bernoulli(Rng& rng, double p);

/// Dirichlet(alpha) written into `out` (same length), computed as exp(log G_k − logsumexp log G).
/// Zero parameters give exact zeros; at least one parameter must be positive (else
/// std::invalid_argument). The result is finite, non-negative and sums to 1 within rounding.
void dirichlet(Rng& rng, std::span<const double> alpha, std::span<double> out);
Eigen::VectorXd dirichlet(Rng& rng, const Eigen::VectorXd& alpha);

/// The number of tables m that n customers occupy in a Chinese restaurant with concentration c
/// (the Chinese-restaurant-table distribution): m = Σ_{l=1..n} Bernoulli(c / (c + l − 1)).
/// n = 0 gives 0; n ≥ 1 gives m ≥ 1 (the first customer always opens a table).
int crt(Rng& rng, int n, double concentration);
/// E[m | n, c] = Σ_{l=1..n} c / (c + l − 1), exactly.
double crt_mean(int n, double concentration);

/// log Σ exp(x_i), stable; −∞ for an empty input or when every x_i is −∞.
double log_sum_exp(std::span<const double> x);
double log_sum_exp(double a, double b);

/// Weights ∝ exp(log_w[i]), normalised to sum 1 (computed relative to the largest, so they never
/// overflow); equal weights when the largest is not finite (every entry −∞, or one +∞).
std::vector<double> normalised_weights(std::span<const double> log_w);

/// Kish's effective sample size of normalised weights (Σ w_i = 1): 1 / Σ w_i²; 0 when every
/// weight is 0 or there are none.
double effective_sample_size(std::span<const double> weights);

/// An index drawn with probability ∝ exp(log_w[i]). Entries of −∞ are never drawn.
/// Throws std::invalid_argument if every entry is −∞ (or the span is empty) or one is NaN/+∞.
int categorical_from_log(Rng& rng, std::span<const double> log_w);

}  // namespace ppi::dist
