// Moments of the log-space Gamma/Beta/Dirichlet draws and of the Chinese-restaurant-table draw
// Every statistical check is a z-test |z| < 5 on a sample mean with its
// exact standard error: under a correct sampler each check fails with probability ≈ 5.7e-7, and
// the ~70 checks of this file together with probability < 1e-4. Seeds are fixed.
#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/trigamma.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "inference/distributions.hpp"

using namespace ppi;

namespace {
constexpr double kZ = 5.0;

// Mean and variance of a sample.
struct Moments {
  double mean = 0, var = 0;
};
template <class F>
Moments moments(int n, F&& draw) {
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = draw();
    s += x;
    s2 += x * x;
  }
  const double m = s / n;
  return {m, (s2 - n * m * m) / (n - 1)};
}
double z_of(double sample_mean, double mean, double var, int n) { return (sample_mean - mean) / std::sqrt(var / n); }
}  // namespace

TEST_CASE("log-gamma draws have the right mean and log-moments for shapes 1e-4..100", "[distributions]") {
  Rng rng = make_rng(11);
  const int n = 200000;
  for (double a : {1e-4, 1e-3, 1e-2, 0.1, 0.5, 0.999, 1.0, 2.0, 10.0, 100.0}) {
    CAPTURE(a);
    // E[log G] = ψ(a), Var[log G] = ψ'(a).
    const Moments lm = moments(n, [&] { return dist::log_gamma_variate(rng, a); });
    const double psi = boost::math::digamma(a), psi1 = boost::math::trigamma(a);
    CHECK(std::abs(z_of(lm.mean, psi, psi1, n)) < kZ);
    CHECK(lm.var == Approx(psi1).epsilon(0.05));
    // E[G] = a/rate, Var[G] = a/rate² (rate 2.5).
    const double rate = 2.5;
    const Moments gm = moments(n, [&] { return dist::gamma_variate(rng, a, rate); });
    CHECK(std::abs(z_of(gm.mean, a / rate, a / (rate * rate), n)) < kZ);
  }
}

TEST_CASE("log-gamma rejects bad shapes and maps shape 0 to -inf", "[distributions]") {
  Rng rng = make_rng(1);
  CHECK(dist::log_gamma_variate(rng, 0.0) == -std::numeric_limits<double>::infinity());
  CHECK_THROWS_AS(dist::log_gamma_variate(rng, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(dist::log_gamma_variate(rng, std::nan("")), std::invalid_argument);
  CHECK_THROWS_AS(dist::gamma_variate(rng, 1.0, 0.0), std::invalid_argument);
  // Extremely small shapes stay finite in log space.
  for (int i = 0; i < 1000; ++i) {
    const double lg = dist::log_gamma_variate(rng, 1e-300);
    CHECK(!std::isnan(lg));
  }
}

TEST_CASE("Beta draws have the right mean, and log x / log(1-x) agree", "[distributions]") {
  Rng rng = make_rng(12);
  const int n = 200000;
  const std::vector<std::pair<double, double>> cases = {{1e-4, 1.0}, {1.0, 1e-4}, {0.5, 0.5}, {2.0, 5.0},
                                                       {100.0, 0.01}, {1.0, 10.0}, {1e-3, 1e-3}};
  for (auto [a, b] : cases) {
    CAPTURE(a, b);
    const double mean = a / (a + b), var = a * b / ((a + b) * (a + b) * (a + b + 1));
    double s = 0;
    bool ok = true;
    for (int i = 0; i < n; ++i) {
      const auto lb = dist::log_beta_variate(rng, a, b);
      ok = ok && lb.log_x <= 0.0 && lb.log_1mx <= 0.0 &&
           std::abs(std::exp(lb.log_x) + std::exp(lb.log_1mx) - 1.0) < 1e-12;
      s += std::exp(lb.log_x);
    }
    CHECK(ok);
    CHECK(std::abs(z_of(s / n, mean, var, n)) < kZ);
  }
  CHECK_THROWS_AS(dist::log_beta_variate(rng, 0.0, 0.0), std::invalid_argument);
  CHECK(dist::beta_variate(rng, 0.0, 1.0) == 0.0);
}

TEST_CASE("Dirichlet with all parameters 1e-6 never returns NaN or an all-zero row", "[distributions]") {
  Rng rng = make_rng(13);
  const int K = 10, n = 100000;
  const Eigen::VectorXd alpha = Eigen::VectorXd::Constant(K, 1e-6);
  double first = 0;
  int bad = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd x = dist::dirichlet(rng, alpha);
    if (!x.allFinite() || (x.array() < 0).any() || !(x.maxCoeff() > 0.0) || std::abs(x.sum() - 1.0) > 1e-12) ++bad;
    first += x[0];
  }
  CHECK(bad == 0);
  // Nearly one-hot and exchangeable: E[x_0] = 1/K, Var = (1/K)(1 − 1/K)/(Kα + 1).
  const double m = 1.0 / K, v = m * (1 - m) / (K * 1e-6 + 1);
  CHECK(std::abs(z_of(first / n, m, v, n)) < kZ);
}

TEST_CASE("Dirichlet moments and zero parameters", "[distributions]") {
  Rng rng = make_rng(14);
  const int n = 100000;
  const Eigen::Vector3d alpha(2.0, 3.0, 5.0);
  const double a0 = alpha.sum();
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) s += dist::dirichlet(rng, Eigen::VectorXd(alpha));
  for (int k = 0; k < 3; ++k) {
    const double m = alpha[k] / a0, v = m * (1 - m) / (a0 + 1);
    CHECK(std::abs(z_of(s[k] / n, m, v, n)) < kZ);
  }
  const Eigen::VectorXd x = dist::dirichlet(rng, Eigen::Vector3d(0.0, 1.0, 0.0));
  CHECK(x[0] == 0.0);
  CHECK(x[1] == 1.0);
  CHECK_THROWS_AS(dist::dirichlet(rng, Eigen::VectorXd(Eigen::Vector2d::Zero())), std::invalid_argument);
}

TEST_CASE("CRT table counts have the exact mean sum_l c/(c+l-1)", "[distributions]") {
  Rng rng = make_rng(15);
  const int reps = 20000;
  for (int n : {1, 2, 5, 50, 200})
    for (double c : {1e-3, 0.5, 3.0, 100.0}) {
      CAPTURE(n, c);
      double var = 0;
      for (int l = 1; l <= n; ++l) {
        const double p = c / (c + l - 1);
        var += p * (1 - p);
      }
      double s = 0;
      int out_of_range = 0;
      for (int r = 0; r < reps; ++r) {
        const int m = dist::crt(rng, n, c);
        if (m < 1 || m > n) ++out_of_range;
        s += m;
      }
      CHECK(out_of_range == 0);
      if (var < 1e-12) {
        CHECK(s / reps == Approx(dist::crt_mean(n, c)));
      } else {
        CHECK(std::abs(z_of(s / reps, dist::crt_mean(n, c), var, reps)) < kZ);
      }
    }
  CHECK(dist::crt(rng, 0, 1.0) == 0);
  CHECK(dist::crt_mean(3, 1.0) == Approx(1.0 + 0.5 + 1.0 / 3.0));
}

TEST_CASE("log-sum-exp and categorical draws from log weights", "[distributions]") {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> x = {std::log(0.2), std::log(0.3), -inf, std::log(0.5)};
  CHECK(dist::log_sum_exp(x) == Approx(0.0).margin(1e-15));
  CHECK(dist::log_sum_exp(std::vector<double>{-inf, -inf}) == -inf);
  CHECK(dist::log_sum_exp(std::vector<double>{}) == -inf);
  CHECK(dist::log_sum_exp(-1000.0, -1000.0) == Approx(-1000.0 + std::log(2.0)));
  CHECK(dist::log_sum_exp(1e300, 0.0) == 1e300);

  Rng rng = make_rng(16);
  const int n = 100000;
  std::vector<int> hits(4, 0);
  // Shift by a large constant: only differences matter.
  std::vector<double> shifted = x;
  for (double& v : shifted) v -= 1e4;
  for (int i = 0; i < n; ++i) ++hits[static_cast<std::size_t>(dist::categorical_from_log(rng, shifted))];
  CHECK(hits[2] == 0);
  for (int k : {0, 1, 3}) {
    const double p = std::exp(x[static_cast<std::size_t>(k)]);
    CHECK(std::abs(z_of(static_cast<double>(hits[static_cast<std::size_t>(k)]) / n, p, p * (1 - p), n)) < kZ);
  }
  CHECK_THROWS_AS(dist::categorical_from_log(rng, std::vector<double>{-inf, -inf}), std::invalid_argument);
  CHECK_THROWS_AS(dist::categorical_from_log(rng, std::vector<double>{0.0, std::nan("")}), std::invalid_argument);
}

TEST_CASE("effective sample size of normalised weights: equal weights count fully and one weight counts once", "[distributions]") {
  CHECK(ppi::dist::effective_sample_size(std::vector<double>(50, 0.02)) == Approx(50.0));
  CHECK(ppi::dist::effective_sample_size(std::vector<double>{1.0, 0.0, 0.0}) == Approx(1.0));
  CHECK(ppi::dist::effective_sample_size(std::vector<double>{0.5, 0.25, 0.25}) == Approx(1.0 / 0.375));
  CHECK(ppi::dist::effective_sample_size(std::vector<double>{}) == 0.0);
  CHECK(ppi::dist::effective_sample_size(std::vector<double>{0.0, 0.0}) == 0.0);
}
