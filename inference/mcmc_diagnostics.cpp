#include "inference/mcmc_diagnostics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <limits>
#include <numeric>

namespace ppi {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Cuts every chain to the common length; false when unusable (no chains, < min_len draws, non-finite).
bool normalise(const ChainDraws& in, ChainDraws& out, std::size_t min_len) {
  if (in.empty()) return false;
  std::size_t n = in.front().size();
  for (const auto& c : in) n = std::min(n, c.size());
  if (n < min_len) return false;
  out.clear();
  for (const auto& c : in) {
    out.emplace_back(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(n));
    for (double v : out.back())
      if (!std::isfinite(v)) return false;
  }
  return true;
}

double mean_of(const std::vector<double>& x) { return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size()); }

double sample_variance(const std::vector<double>& x) {
  const double m = mean_of(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}

bool is_constant(const ChainDraws& c) {
  const double v0 = c.front().front();
  for (const auto& ch : c)
    for (double v : ch)
      if (v != v0) return false;
  return true;
}

/// Biased autocovariance of x at lag t (divide by n), about its mean.
double autocov(const std::vector<double>& x, double m, std::size_t t) {
  const std::size_t n = x.size();
  double s = 0;
  for (std::size_t i = 0; i + t < n; ++i) s += (x[i] - m) * (x[i + t] - m);
  return s / static_cast<double>(n);
}

std::vector<double> pooled(const ChainDraws& c) {
  std::vector<double> all;
  for (const auto& ch : c) all.insert(all.end(), ch.begin(), ch.end());
  return all;
}

}  // namespace

double rhat(const ChainDraws& in) {
  ChainDraws c;
  if (!normalise(in, c, 2) || c.size() < 2 || is_constant(c)) return kNaN;
  const double n = static_cast<double>(c.front().size());
  std::vector<double> means, vars;
  for (const auto& ch : c) {
    means.push_back(mean_of(ch));
    vars.push_back(sample_variance(ch));
  }
  const double B = n * sample_variance(means);
  const double W = mean_of(vars);
  if (!(W > 0)) return kNaN;
  return std::sqrt(((n - 1) / n * W + B / n) / W);
}

ChainDraws split_chains(const ChainDraws& chains) {
  ChainDraws out;
  for (const auto& c : chains) {
    const std::size_t n = c.size(), h = n / 2;
    out.emplace_back(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(h));
    out.emplace_back(c.begin() + static_cast<std::ptrdiff_t>(n - h), c.end());
  }
  return out;
}

double split_rhat(const ChainDraws& in) {
  ChainDraws c;
  if (!normalise(in, c, 4)) return kNaN;
  return rhat(split_chains(c));
}

std::vector<double> average_ranks(const std::vector<double>& x) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> rank(x.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    const double r = (static_cast<double>(i + 1) + static_cast<double>(j + 1)) / 2.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
    i = j + 1;
  }
  return rank;
}

ChainDraws rank_normalize(const ChainDraws& chains) {
  const std::vector<double> all = pooled(chains);
  const std::size_t S = all.size();
  const std::vector<double> rank = average_ranks(all);
  const boost::math::normal_distribution<double> normal;
  ChainDraws z;
  for (std::size_t i = 0, k = 0; i < chains.size(); ++i) {
    z.emplace_back();
    for (std::size_t j = 0; j < chains[i].size(); ++j, ++k)
      z.back().push_back(boost::math::quantile(normal, (rank[k] - 0.375) / (static_cast<double>(S) + 0.25)));
  }
  return z;
}

double pooled_quantile(const ChainDraws& chains, double p) {
  std::vector<double> all = pooled(chains);
  if (all.empty()) return kNaN;
  std::sort(all.begin(), all.end());
  const double h = (static_cast<double>(all.size()) - 1) * std::clamp(p, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, all.size() - 1);
  return all[lo] + (h - static_cast<double>(lo)) * (all[hi] - all[lo]);
}

double rank_normalized_rhat(const ChainDraws& in) {
  ChainDraws c;
  if (!normalise(in, c, 4) || is_constant(c)) return kNaN;
  const double bulk = split_rhat(rank_normalize(c));
  const double med = pooled_quantile(c, 0.5);
  ChainDraws folded = c;
  for (auto& ch : folded)
    for (double& v : ch) v = std::abs(v - med);
  const double tail = is_constant(folded) ? kNaN : split_rhat(rank_normalize(folded));
  if (std::isnan(tail)) return bulk;
  return std::max(bulk, tail);
}

double ess(const ChainDraws& in) {
  ChainDraws c;
  if (!normalise(in, c, 4) || is_constant(c)) return kNaN;
  const std::size_t m = c.size(), n = c.front().size();
  const double dn = static_cast<double>(n), dm = static_cast<double>(m);
  std::vector<double> means(m), acov0(m);
  for (std::size_t i = 0; i < m; ++i) {
    means[i] = mean_of(c[i]);
    acov0[i] = autocov(c[i], means[i], 0);
  }
  const double mean_var = mean_of(acov0) * dn / (dn - 1);
  double var_plus = mean_var * (dn - 1) / dn;
  if (m > 1) var_plus += sample_variance(means);
  if (!(var_plus > 0)) return kNaN;
  auto mean_acov = [&](std::size_t t) {
    double s = 0;
    for (std::size_t i = 0; i < m; ++i) s += autocov(c[i], means[i], t);
    return s / dm;
  };
  auto rho = [&](std::size_t t) { return 1.0 - (mean_var - mean_acov(t)) / var_plus; };
  std::vector<double> rho_hat(n + 1, 0.0);
  double rho_even = 1.0, rho_odd = rho(1);
  rho_hat[0] = rho_even;
  rho_hat[1] = rho_odd;
  std::size_t t = 1;
  while (t + 5 < n && rho_even + rho_odd > 0) {  // (n − 5 would wrap for n < 5: size_t)
    rho_even = rho(t + 1);
    rho_odd = rho(t + 2);
    if (rho_even + rho_odd >= 0) {
      rho_hat[t + 1] = rho_even;
      rho_hat[t + 2] = rho_odd;
    }
    t += 2;
  }
  const std::size_t max_t = t;
  if (rho_even > 0) rho_hat[max_t + 1] = rho_even;
  // Geyer's initial monotone sequence: pair sums may not increase.
  for (std::size_t u = 1; u + 3 <= max_t; u += 2) {
    if (rho_hat[u + 1] + rho_hat[u + 2] > rho_hat[u - 1] + rho_hat[u]) {
      rho_hat[u + 1] = (rho_hat[u - 1] + rho_hat[u]) / 2;
      rho_hat[u + 2] = rho_hat[u + 1];
    }
  }
  const double total = dm * dn;
  double tau = -1.0;
  for (std::size_t u = 0; u <= max_t; ++u) tau += 2.0 * rho_hat[u];
  tau += rho_hat[max_t + 1];
  tau = std::max(tau, 1.0 / std::log10(total));
  return total / tau;
}

double split_ess(const ChainDraws& in) {
  ChainDraws c;
  if (!normalise(in, c, 8)) return kNaN;
  return ess(split_chains(c));
}

double bulk_ess(const ChainDraws& in) {
  ChainDraws c;
  if (!normalise(in, c, 8) || is_constant(c)) return kNaN;
  return ess(split_chains(rank_normalize(c)));
}

double tail_ess(const ChainDraws& in) {
  ChainDraws c;
  if (!normalise(in, c, 8) || is_constant(c)) return kNaN;
  double best = std::numeric_limits<double>::infinity();
  for (double p : {0.05, 0.95}) {
    const double q = pooled_quantile(c, p);
    ChainDraws ind = c;
    for (auto& ch : ind)
      for (double& v : ch) v = v <= q ? 1.0 : 0.0;
    const double e = split_ess(ind);
    if (std::isnan(e)) return kNaN;
    best = std::min(best, e);
  }
  return best;
}

SummaryRow summarize(const std::string& name, const ChainDraws& chains) {
  SummaryRow r;
  r.name = name;
  r.chains = static_cast<int>(chains.size());
  std::size_t n = chains.empty() ? 0 : chains.front().size();
  for (const auto& c : chains) n = std::min(n, c.size());
  r.draws_per_chain = static_cast<int>(n);
  ChainDraws cut;
  for (const auto& c : chains) cut.emplace_back(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<double> all = pooled(cut);
  if (all.empty()) {
    r.mean = r.sd = r.q5 = r.q50 = r.q95 = r.mcse_mean = r.ess_bulk = r.ess_tail = r.ess = r.rhat = r.rhat_split = kNaN;
    return r;
  }
  r.mean = mean_of(all);
  r.sd = all.size() > 1 ? std::sqrt(sample_variance(all)) : kNaN;
  r.q5 = pooled_quantile(cut, 0.05);
  r.q50 = pooled_quantile(cut, 0.50);
  r.q95 = pooled_quantile(cut, 0.95);
  r.ess_bulk = bulk_ess(cut);
  r.ess_tail = tail_ess(cut);
  r.ess = split_ess(cut);
  r.rhat = rank_normalized_rhat(cut);
  r.rhat_split = split_rhat(cut);
  r.mcse_mean = r.sd / std::sqrt(r.ess_bulk);
  return r;
}

nlohmann::json to_json(const SummaryRow& row) {
  auto num = [](double v) -> nlohmann::json { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"name", row.name},         {"mean", num(row.mean)},         {"sd", num(row.sd)},
          {"q5", num(row.q5)},        {"q50", num(row.q50)},           {"q95", num(row.q95)},
          {"mcse_mean", num(row.mcse_mean)}, {"ess_bulk", num(row.ess_bulk)}, {"ess_tail", num(row.ess_tail)},
          {"ess", num(row.ess)},      {"rhat", num(row.rhat)},         {"rhat_split", num(row.rhat_split)},
          {"chains", row.chains},     {"draws_per_chain", row.draws_per_chain}};
}

std::string format_summary_table(const std::vector<SummaryRow>& rows) {
  auto cell = [](double v, int prec) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, prec) : std::string("nan"); };
  std::size_t w = 12;  // the name column: the longest name and a space
  for (const auto& r : rows) w = std::max(w, r.name.size() + 1);
  std::string out = fmt::format("{:<{}}{:>11}{:>10}{:>10}{:>11}{:>11}{:>11}{:>9}{:>9}{:>8}\n", "", w, "Mean", "MCSE", "StdDev",
                                "5%", "50%", "95%", "ESS_bulk", "ESS_tail", "R_hat");
  for (const auto& r : rows)
    out += fmt::format("{:<{}}{:>11}{:>10}{:>10}{:>11}{:>11}{:>11}{:>9}{:>9}{:>8}\n", r.name, w, cell(r.mean, 3),
                       cell(r.mcse_mean, 3), cell(r.sd, 3), cell(r.q5, 3), cell(r.q50, 3), cell(r.q95, 3),
                       cell(r.ess_bulk, 0), cell(r.ess_tail, 0), cell(r.rhat, 3));
  return out;
}

}  // namespace ppi
