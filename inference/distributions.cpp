#include "inference/distributions.hpp"

#include <boost/random/normal_distribution.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ppi::dist {
namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// log G, G ~ Gamma(a, 1), a ≥ 1: Marsaglia & Tsang (2000), squeeze included.
double log_gamma_mt(Rng& rng, double a) {
  const double d = a - 1.0 / 3.0;
  const double c = 1.0 / std::sqrt(9.0 * d);
  for (;;) {
    double x, v;
    do {
      x = standard_normal(rng);
      v = 1.0 + c * x;
    } while (v <= 0.0);
    v = v * v * v;
    const double u = uniform_open01(rng);
    const double x2 = x * x;
    if (u < 1.0 - 0.0331 * x2 * x2) return std::log(d * v);
    if (std::log(u) < 0.5 * x2 + d * (1.0 - v + std::log(v))) return std::log(d * v);
  }
}
}  // namespace

double standard_normal(Rng& rng) { return boost::random::normal_distribution<double>(0.0, 1.0)(rng); }

double log_gamma_variate(Rng& rng, double shape) {
  if (!(shape >= 0.0) || std::isinf(shape))
    throw std::invalid_argument("log_gamma_variate: shape must be finite and >= 0, got " + std::to_string(shape));
  if (shape == 0.0) return kNegInf;
  if (shape >= 1.0) return log_gamma_mt(rng, shape);
  // a < 1: G = G' · U^{1/a} with G' ~ Gamma(a + 1). In logs, so tiny a cannot underflow to 0/0.
  return log_gamma_mt(rng, shape + 1.0) + std::log(uniform_open01(rng)) / shape;
}

double gamma_variate(Rng& rng, double shape, double rate) {
  if (!(rate > 0.0) || std::isinf(rate))
    throw std::invalid_argument("gamma_variate: rate must be finite and > 0, got " + std::to_string(rate));
  return std::exp(log_gamma_variate(rng, shape)) / rate;
}

LogBeta log_beta_variate(Rng& rng, double a, double b) {
  const double la = log_gamma_variate(rng, a);
  const double lb = log_gamma_variate(rng, b);
  if (la == kNegInf && lb == kNegInf) throw std::invalid_argument("log_beta_variate: both parameters are 0");
  const double z = log_sum_exp(la, lb);
  return {la - z, lb - z};
}

double beta_variate(Rng& rng, double a, double b) { return std::exp(log_beta_variate(rng, a, b).log_x); }

bool bernoulli(Rng& rng, double p) { return uniform01_fast(rng) < p; }

void dirichlet(Rng& rng, std::span<const double> alpha, std::span<double> out) {
  if (alpha.size() != out.size()) throw std::invalid_argument("dirichlet: output size differs from parameter size");
  double mx = kNegInf;
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    out[i] = log_gamma_variate(rng, alpha[i]);
    if (out[i] > mx) mx = out[i];
  }
  if (mx == kNegInf) throw std::invalid_argument("dirichlet: every parameter is 0");
  double s = 0.0;
  for (double& x : out) {
    x = std::exp(x - mx);  // the largest component is exactly 1 before normalising: never 0/0
    s += x;
  }
  const double inv = 1.0 / s;
  for (double& x : out) x *= inv;
}

Eigen::VectorXd dirichlet(Rng& rng, const Eigen::VectorXd& alpha) {
  Eigen::VectorXd out(alpha.size());
  dirichlet(rng, std::span<const double>(alpha.data(), static_cast<std::size_t>(alpha.size())),
            std::span<double>(out.data(), static_cast<std::size_t>(out.size())));
  return out;
}

int crt(Rng& rng, int n, double concentration) {
  if (n <= 0) return 0;
  int m = 1;  // the first customer always opens a table
  for (int l = 2; l <= n; ++l)
    if (uniform01_fast(rng) * (concentration + l - 1) < concentration) ++m;
  return m;
}

double crt_mean(int n, double concentration) {
  double s = 0.0;
  for (int l = 1; l <= n; ++l) s += concentration / (concentration + l - 1);
  return s;
}

std::vector<double> normalised_weights(std::span<const double> log_w) {
  std::vector<double> w(log_w.size(), 0.0);
  if (w.empty()) return w;
  double top = -std::numeric_limits<double>::infinity();
  for (double l : log_w) top = std::max(top, l);
  if (!std::isfinite(top)) {
    std::fill(w.begin(), w.end(), 1.0 / static_cast<double>(w.size()));
    return w;
  }
  double total = 0;
  for (std::size_t i = 0; i < w.size(); ++i) total += w[i] = std::exp(log_w[i] - top);
  for (double& x : w) x /= total;
  return w;
}

double effective_sample_size(std::span<const double> weights) {
  double sum_sq = 0;
  for (double w : weights) sum_sq += w * w;
  return sum_sq > 0 ? 1.0 / sum_sq : 0.0;
}

double log_sum_exp(double a, double b) {
  const double m = a > b ? a : b;
  if (m == kNegInf) return kNegInf;
  return m + std::log(std::exp(a - m) + std::exp(b - m));
}

double log_sum_exp(std::span<const double> x) {
  double m = kNegInf;
  for (double v : x) m = v > m ? v : m;
  if (m == kNegInf) return kNegInf;
  double s = 0.0;
  for (double v : x) s += std::exp(v - m);
  return m + std::log(s);
}

int categorical_from_log(Rng& rng, std::span<const double> log_w) {
  double m = kNegInf;
  for (double v : log_w) {
    if (std::isnan(v) || v == std::numeric_limits<double>::infinity())
      throw std::invalid_argument("categorical_from_log: a log-weight is NaN or +inf");
    m = v > m ? v : m;
  }
  if (m == kNegInf) throw std::invalid_argument("categorical_from_log: every log-weight is -inf");
  double total = 0.0;
  for (double v : log_w) total += std::exp(v - m);
  double u = uniform01_fast(rng) * total;
  int last = -1;
  for (std::size_t i = 0; i < log_w.size(); ++i) {
    if (log_w[i] == kNegInf) continue;
    last = static_cast<int>(i);
    u -= std::exp(log_w[i] - m);
    if (u < 0) return last;
  }
  return last;  // rounding pushed u past the end: the last drawable index
}

}  // namespace ppi::dist
