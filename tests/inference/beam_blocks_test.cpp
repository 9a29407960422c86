// Building blocks of the beam sampler:
//  * the §1.3 stick split: after instantiating a state, every split row (P0, the old rows and
//    the new state's row) is marginally Dir(α0 β') for the new β' — compared per coordinate with
//    direct Dir(α0 β') draws by a two-sample Kolmogorov–Smirnov test, p > 1e-4 each (13
//    coordinates: false-alarm rate < 1.3e-3);
//  * the α0 (Teh et al.) and γ (Escobar–West) auxiliary-variable updates: simulation-based
//    calibration over 200 replicates with synthetic CRF table/component counts drawn at known
//    concentrations. The rank of the true value among 49 posterior draws must be uniform:
//    χ² over 10 bins, p > 1e-3 each (false-alarm rate 2e-3 for the two). Negative control: the
//    K + 1 Escobar–West count must fail the same test (measured p ≈ 5e-5).
#include <boost/math/distributions/chi_squared.hpp>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "beam_test_support.hpp"
#include "inference/beam_sampler.hpp"
#include "inference/distributions.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

// Asymptotic two-sample KS p-value (Stephens' small-sample correction).
double ks_p_value(std::vector<double> a, std::vector<double> b) {
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const double n = static_cast<double>(a.size()), m = static_cast<double>(b.size());
  std::size_t i = 0, j = 0;
  double d = 0;
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] <= x) ++i;
    while (j < b.size() && b[j] <= x) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / n - static_cast<double>(j) / m));
  }
  const double ne = n * m / (n + m), lambda = (std::sqrt(ne) + 0.12 + 0.11 / std::sqrt(ne)) * d;
  double p = 0;
  for (int k = 1; k <= 100; ++k) p += 2 * ((k % 2) ? 1 : -1) * std::exp(-2.0 * k * k * lambda * lambda);
  return std::clamp(p, 0.0, 1.0);
}

// χ² p-value of rank counts against uniform ranks 0..L, in `bins` equal bins.
double rank_uniformity_p(const std::vector<int>& ranks, int L, int bins) {
  std::vector<double> count(static_cast<std::size_t>(bins), 0.0);
  for (int r : ranks) ++count[static_cast<std::size_t>(r * bins / (L + 1))];
  const double expected = static_cast<double>(ranks.size()) / bins;
  double stat = 0;
  for (double c : count) stat += (c - expected) * (c - expected) / expected;
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(bins - 1), stat));
}

}  // namespace

TEST_CASE("the stick split leaves every row marginally Dir(alpha0 beta')", "[beam]") {
  const IohmmSpec spec = world_spec(1, 2, 1);
  BeamSamplerOptions o;
  o.emission_prior = {1.0, 1.0};
  const double a0 = 1.5, g = 2.0;
  const Eigen::Vector3d beta(0.5, 0.3, 0.2);
  Rng rng = make_rng(31);
  const int n = 20000;
  // Coordinates: P0 (4), old row 0 (4), new row (4), and β'_2 against its Beta(1, γ) share.
  std::vector<std::vector<double>> split(12), direct(12);
  std::vector<double> nu, nu_direct;
  for (int r = 0; r < n; ++r) {
    HdpParameters p;
    p.K = 2;
    p.alpha0 = a0;
    p.gamma = g;
    p.beta = beta;
    p.start = dist::dirichlet(rng, Eigen::VectorXd(a0 * beta));
    p.transitions = {RowMatrix(2, 3)};
    for (int j = 0; j < 2; ++j) p.transitions[0].row(j) = dist::dirichlet(rng, Eigen::VectorXd(a0 * beta)).transpose();
    p.emissions = {{RowMatrix::Constant(2, 2, 0.5)}, {RowMatrix::Constant(2, 1, 1.0)}};
    instantiate_state(p, spec, o, rng);
    REQUIRE(p.K == 3);
    REQUIRE_NOTHROW(p.check(spec));
    const Eigen::VectorXd alpha = a0 * p.beta;
    const Eigen::VectorXd d0 = dist::dirichlet(rng, alpha), d1 = dist::dirichlet(rng, alpha), d2 = dist::dirichlet(rng, alpha);
    for (int k = 0; k < 4; ++k) {
      split[static_cast<std::size_t>(k)].push_back(p.start[k]);
      direct[static_cast<std::size_t>(k)].push_back(d0[k]);
      split[static_cast<std::size_t>(4 + k)].push_back(p.transitions[0](0, k));
      direct[static_cast<std::size_t>(4 + k)].push_back(d1[k]);
      split[static_cast<std::size_t>(8 + k)].push_back(p.transitions[0](2, k));
      direct[static_cast<std::size_t>(8 + k)].push_back(d2[k]);
    }
    nu.push_back(p.beta[2] / 0.2);
    nu_direct.push_back(dist::beta_variate(rng, 1.0, g));
  }
  for (std::size_t c = 0; c < split.size(); ++c) {
    CAPTURE(c);
    CHECK(ks_p_value(split[c], direct[c]) > 1e-4);
  }
  CHECK(ks_p_value(nu, nu_direct) > 1e-4);
}

TEST_CASE("alpha0 auxiliary-variable update is calibrated (SBC)", "[beam]") {
  Rng rng = make_rng(32);
  const std::vector<int> sizes = {1, 2, 3, 5, 8, 13, 21, 40};
  const double shape = 2.0, rate = 1.0;
  const int replicates = 200, L = 49, thin = 10;
  std::vector<int> ranks;
  for (int r = 0; r < replicates; ++r) {
    const double truth = dist::gamma_variate(rng, shape, rate);
    int tables = 0;
    for (int nr : sizes) tables += dist::crt(rng, nr, truth);
    double a = resample_alpha0(rng, dist::gamma_variate(rng, shape, rate), sizes, tables, shape, rate, 50);
    int rank = 0;
    for (int l = 0; l < L; ++l) {
      a = resample_alpha0(rng, a, sizes, tables, shape, rate, thin);
      rank += a < truth;
    }
    ranks.push_back(rank);
  }
  CHECK(rank_uniformity_p(ranks, L, 10) > 1e-3);
}

TEST_CASE("gamma Escobar-West update is calibrated (SBC) and falls back to the prior", "[beam]") {
  Rng rng = make_rng(33);
  const double shape = 2.0, rate = 1.0;
  const int tables = 30, replicates = 200, L = 49, thin = 10;
  // extra = 1 is Van Gael's K + 1 count (ppi counts K): the negative control must fail calibration.
  auto sbc = [&](int extra) {
    std::vector<int> ranks;
    for (int r = 0; r < replicates; ++r) {
      const double truth = dist::gamma_variate(rng, shape, rate);
      const int K = dist::crt(rng, tables, truth) + extra;  // components among m tables of a CRP(γ)
      double g = resample_gamma(rng, dist::gamma_variate(rng, shape, rate), K, tables, shape, rate, 50);
      int rank = 0;
      for (int l = 0; l < L; ++l) {
        g = resample_gamma(rng, g, K, tables, shape, rate, thin);
        rank += g < truth;
      }
      ranks.push_back(rank);
    }
    return rank_uniformity_p(ranks, L, 10);
  };
  CHECK(sbc(0) > 1e-3);
  CHECK(sbc(1) < 1e-3);
  // No tables: draws from the prior Ga(shape, rate).
  double s = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) s += resample_gamma(rng, 1.0, 0, 0, shape, rate, 1);
  CHECK(std::abs(s / n - 2.0) / std::sqrt(2.0 / n) < 5);
}
