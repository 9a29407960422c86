#pragma once
// Test-only helpers for the beam-sampler tests: restricted-growth strings, the exact CRF marginal
// p(S) and collapsed likelihood p(Y | S) of the exact-enumeration test, χ² and total-variation
// comparisons, and small synthetic models.
#include <boost/math/distributions/chi_squared.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "inference/beam_sampler.hpp"
#include "inference/iohmm_data.hpp"
#include "runtime/rng.hpp"

namespace ppi::testing {

/// Concatenated state sequences relabelled by first appearance (a restricted-growth string).
inline std::vector<int> rgs_of(const std::vector<std::vector<int>>& states) {
  std::map<int, int> label;
  std::vector<int> out;
  for (const auto& s : states)
    for (int k : s) {
      auto it = label.find(k);
      if (it == label.end()) it = label.emplace(k, static_cast<int>(label.size())).first;
      out.push_back(it->second);
    }
  return out;
}

/// Every restricted-growth string of length n (Bell(n) of them), in lexicographic order.
inline std::vector<std::vector<int>> all_rgs(int n) {
  std::vector<std::vector<int>> out;
  std::vector<int> cur;
  std::function<void(int, int)> rec = [&](int pos, int maxv) {
    if (pos == n) {
      out.push_back(cur);
      return;
    }
    for (int v = 0; v <= maxv + 1; ++v) {
      cur.push_back(v);
      rec(pos + 1, std::max(maxv, v));
      cur.pop_back();
    }
  };
  rec(0, -1);
  return out;
}

/// Splits a concatenated string back into per-episode sequences of the given lengths.
inline std::vector<std::vector<int>> split_by(const std::vector<int>& flat, const std::vector<int>& lengths) {
  std::vector<std::vector<int>> out;
  std::size_t i = 0;
  for (int n : lengths) {
    out.emplace_back(flat.begin() + static_cast<long>(i), flat.begin() + static_cast<long>(i) + n);
    i += static_cast<std::size_t>(n);
  }
  return out;
}

/// Unsigned Stirling numbers of the first kind s̄(n, m), n ≤ nmax.
inline std::vector<std::vector<double>> stirling_first(int nmax) {
  std::vector<std::vector<double>> s(static_cast<std::size_t>(nmax + 1), std::vector<double>(static_cast<std::size_t>(nmax + 1), 0.0));
  s[0][0] = 1.0;
  for (int n = 0; n < nmax; ++n)
    for (int m = 1; m <= n + 1; ++m)
      s[static_cast<std::size_t>(n + 1)][static_cast<std::size_t>(m)] =
          n * s[static_cast<std::size_t>(n)][static_cast<std::size_t>(m)] + s[static_cast<std::size_t>(n)][static_cast<std::size_t>(m - 1)];
  return s;
}

/// The exact CRF marginal p(S | α0, γ) of §11.2 (transition rows and β integrated out), with the
/// start restaurant (π0 ~ DP(α0, β)) or a fixed start (one top-level table for state s_1 = 0).
inline double crf_probability(const IohmmData& data, const std::vector<std::vector<int>>& S, double alpha0, double gamma,
                              bool fixed_start) {
  const int X = data.spec.num_inputs;
  int K = 0;
  for (const auto& s : S)
    for (int k : s) K = std::max(K, k + 1);
  // Restaurants: 0 = start, 1 + x·K + j = (state j, input x). counts[r][k].
  std::vector<std::vector<int>> counts(static_cast<std::size_t>(1 + X * K), std::vector<int>(static_cast<std::size_t>(K), 0));
  for (std::size_t e = 0; e < S.size(); ++e) {
    const auto& s = S[e];
    if (s.empty()) continue;
    if (fixed_start && s[0] != 0) return 0.0;
    if (!fixed_start) ++counts[0][static_cast<std::size_t>(s[0])];
    for (std::size_t t = 1; t < s.size(); ++t)
      ++counts[static_cast<std::size_t>(1 + data.episodes[e].inputs[t - 1] * K + s[t - 1])][static_cast<std::size_t>(s[t])];
  }
  int nmax = 1;
  for (const auto& r : counts) nmax = std::max(nmax, std::accumulate(r.begin(), r.end(), 0));
  const auto stir = stirling_first(nmax);
  double base = 1.0;  // Π_r Γ(α0)/Γ(α0 + n_r)
  struct Cell {
    int k, n;
  };
  std::vector<Cell> cells;
  for (const auto& r : counts) {
    const int nr = std::accumulate(r.begin(), r.end(), 0);
    if (nr == 0) continue;
    base *= std::exp(std::lgamma(alpha0) - std::lgamma(alpha0 + nr));
    for (int k = 0; k < K; ++k)
      if (r[static_cast<std::size_t>(k)] > 0) cells.push_back({k, r[static_cast<std::size_t>(k)]});
  }
  // Sum over table counts 1 ≤ m ≤ n for every cell.
  std::vector<int> m(cells.size(), 1);
  double total = 0.0;
  for (;;) {
    double term = base;
    std::vector<int> dish(static_cast<std::size_t>(K), 0);
    if (fixed_start && K > 0) dish[0] = 1;
    int mtot = fixed_start && K > 0 ? 1 : 0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      term *= stir[static_cast<std::size_t>(cells[i].n)][static_cast<std::size_t>(m[i])] * std::pow(alpha0, m[i]);
      dish[static_cast<std::size_t>(cells[i].k)] += m[i];
      mtot += m[i];
    }
    // Top level: γ^K Π_k (m_·k − 1)! / γ^(m··) (rising factorial).
    double top = std::pow(gamma, K);
    for (int k = 0; k < K; ++k) top *= std::tgamma(dish[static_cast<std::size_t>(k)]);
    top /= std::exp(std::lgamma(gamma + mtot) - std::lgamma(gamma));
    total += term * top;
    std::size_t i = 0;
    while (i < cells.size() && m[i] == cells[i].n) m[i++] = 1;
    if (i == cells.size()) break;
    ++m[i];
  }
  return total;
}

/// p(Y | S) with every emission row integrated out (symmetric Dirichlet H_c per channel).
inline double collapsed_likelihood(const IohmmData& data, const std::vector<std::vector<int>>& S,
                                   const std::vector<double>& H) {
  const auto& spec = data.spec;
  double lp = 0.0;
  for (std::size_t c = 0; c < spec.channels.size(); ++c) {
    const auto& ch = spec.channels[c];
    std::map<std::pair<int, int>, std::vector<int>> cnt;  // (row, state) → counts over symbols
    for (std::size_t e = 0; e < S.size(); ++e) {
      const auto& ep = data.episodes[e];
      for (int t = 0; t < ep.size(); ++t) {
        const int pos = t + (ch.attach == Attach::next ? 1 : 0);
        const int row = ch.depends_on_input ? ep.inputs[static_cast<std::size_t>(t)] : 0;
        auto& v = cnt[{row, S[e][static_cast<std::size_t>(pos)]}];
        v.resize(static_cast<std::size_t>(ch.num_symbols), 0);
        ++v[static_cast<std::size_t>(ep.outputs[c][static_cast<std::size_t>(t)])];
      }
    }
    const double h = H[c];
    for (const auto& [key, v] : cnt) {
      const int tot = std::accumulate(v.begin(), v.end(), 0);
      lp += std::lgamma(ch.num_symbols * h) - std::lgamma(ch.num_symbols * h + tot);
      for (int n : v) lp += std::lgamma(h + n) - std::lgamma(h);
    }
  }
  return std::exp(lp);
}

/// Total variation between two distributions over the same cells.
inline double total_variation(const std::vector<double>& p, const std::vector<double>& q) {
  double s = 0;
  for (std::size_t i = 0; i < p.size(); ++i) s += std::abs(p[i] - q[i]);
  return 0.5 * s;
}

/// Pearson χ² goodness-of-fit p-value of counts against probabilities; cells with expected
/// count < 5 are pooled into one cell.
inline double chi_squared_p_value(const std::vector<double>& counts, const std::vector<double>& probs) {
  const double n = std::accumulate(counts.begin(), counts.end(), 0.0);
  double stat = 0, pooled_o = 0, pooled_e = 0;
  int cells = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double e = n * probs[i];
    if (e < 5) {
      pooled_o += counts[i];
      pooled_e += e;
      continue;
    }
    stat += (counts[i] - e) * (counts[i] - e) / e;
    ++cells;
  }
  if (pooled_e > 0) {
    stat += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
    ++cells;
  }
  if (cells < 2) return 1.0;
  boost::math::chi_squared chi(cells - 1);
  return boost::math::cdf(boost::math::complement(chi, stat));
}

/// Batch-means z-scores of cell frequencies of a Markov chain against exact probabilities: the
/// chain's cell sequence is cut into `batches` consecutive batches; se = sd(batch means)/√batches,
/// floored at the iid standard error. Only cells with probability ≥ min_prob are scored.
/// Returns the largest |z|.
inline double max_batch_z(const std::vector<std::size_t>& cells, const std::vector<double>& probs, int batches = 50,
                          double min_prob = 0.005) {
  const std::size_t n = cells.size(), bsize = n / static_cast<std::size_t>(batches);
  double worst = 0.0;
  for (std::size_t c = 0; c < probs.size(); ++c) {
    if (probs[c] < min_prob) continue;
    std::vector<double> bm(static_cast<std::size_t>(batches), 0.0);
    for (std::size_t b = 0; b < static_cast<std::size_t>(batches); ++b) {
      for (std::size_t i = b * bsize; i < (b + 1) * bsize; ++i) bm[b] += cells[i] == c ? 1.0 : 0.0;
      bm[b] /= static_cast<double>(bsize);
    }
    const double mean = std::accumulate(bm.begin(), bm.end(), 0.0) / batches;
    double var = 0;
    for (double v : bm) var += (v - mean) * (v - mean);
    var /= batches - 1;
    const double se = std::max(std::sqrt(var / batches),
                               std::sqrt(probs[c] * (1 - probs[c]) / static_cast<double>(bsize * static_cast<std::size_t>(batches))));
    worst = std::max(worst, std::abs(mean - probs[c]) / se);
  }
  return worst;
}

/// Label-invariant statistics of state sequences for the Geweke tests: whether episode 0's
/// positions (0, 1), (0, last), (1, 2) and the two episodes' starts share a state, then the
/// fraction of transitions that stay in their state.
inline std::vector<double> co_occupancy_statistics(const std::vector<std::vector<int>>& S) {
  auto eq = [&](int e1, int t1, int e2, int t2) {
    return S[static_cast<std::size_t>(e1)][static_cast<std::size_t>(t1)] == S[static_cast<std::size_t>(e2)][static_cast<std::size_t>(t2)] ? 1.0 : 0.0;
  };
  const int last0 = static_cast<int>(S[0].size()) - 1;
  std::vector<double> g{eq(0, 0, 0, 1), eq(0, 0, 0, last0), eq(0, 1, 0, 2), eq(0, 0, 1, 0)};
  int self = 0, trans = 0;
  for (const auto& s : S)
    for (std::size_t t = 1; t < s.size(); ++t) {
      self += s[t] == s[t - 1];
      ++trans;
    }
  g.push_back(trans ? static_cast<double>(self) / trans : 0.0);
  return g;
}

/// Per channel, for the Geweke tests: the log-likelihood of the outputs under the emission rows
/// ([channel][row], K × symbols) given the states, and how many outputs are symbol 0.
inline std::vector<double> emission_statistics(const IohmmData& d, const std::vector<std::vector<int>>& S,
                                               const std::vector<std::vector<RowMatrix>>& emissions) {
  std::vector<double> g;
  for (std::size_t c = 0; c < d.spec.channels.size(); ++c) {
    const auto& ch = d.spec.channels[c];
    double ll = 0.0;
    int zeros = 0;
    for (std::size_t e = 0; e < d.episodes.size(); ++e) {
      const auto& ep = d.episodes[e];
      for (int t = 0; t < ep.size(); ++t) {
        const int pos = t + (ch.attach == Attach::next ? 1 : 0);
        const int row = ch.depends_on_input ? ep.inputs[static_cast<std::size_t>(t)] : 0;
        const int y = ep.outputs[c][static_cast<std::size_t>(t)];
        ll += std::log(emissions[c][static_cast<std::size_t>(row)](S[e][static_cast<std::size_t>(pos)], y));
        zeros += y == 0;
      }
    }
    g.push_back(ll);
    g.push_back(zeros);
  }
  return g;
}

/// Geweke's (2004) joint-distribution test, one z-score a statistic: `forward()` returns the
/// statistics of one independent marginal-conditional draw (called n_forward times, first), then
/// `successive()` advances the successive-conditional chain one step and returns its statistics
/// (n_successive steps, scored by the means of 50 batches: its draws are correlated). A statistic
/// with no spread scores 0.
inline std::vector<double> geweke_z_scores(int n_forward, const std::function<std::vector<double>()>& forward,
                                           int n_successive, const std::function<std::vector<double>()>& successive) {
  std::vector<double> sum, sum2;
  for (int i = 0; i < n_forward; ++i) {
    const std::vector<double> g = forward();
    if (sum.empty()) sum.assign(g.size(), 0.0), sum2.assign(g.size(), 0.0);
    for (std::size_t k = 0; k < g.size(); ++k) {
      sum[k] += g[k];
      sum2[k] += g[k] * g[k];
    }
  }
  const int batches = 50, bsize = n_successive / batches;
  std::vector<std::vector<double>> bm(sum.size(), std::vector<double>(batches, 0.0));
  for (int b = 0; b < batches; ++b)
    for (int i = 0; i < bsize; ++i) {
      const std::vector<double> g = successive();
      for (std::size_t k = 0; k < g.size(); ++k) bm[k][static_cast<std::size_t>(b)] += g[k] / bsize;
    }
  std::vector<double> z;
  for (std::size_t k = 0; k < sum.size(); ++k) {
    const double m1 = sum[k] / n_forward;
    const double v1 = (sum2[k] - n_forward * m1 * m1) / (n_forward - 1);
    double m2 = 0, v2 = 0;
    for (double v : bm[k]) m2 += v / batches;
    for (double v : bm[k]) v2 += (v - m2) * (v - m2) / (batches - 1);
    const double se2 = std::max(v1, 0.0) / n_forward + v2 / batches;
    z.push_back(se2 > 0 ? (m1 - m2) / std::sqrt(se2) : 0.0);
  }
  return z;
}

/// An IohmmData with the given input sequences and channel layout, outputs zero (to be filled).
inline IohmmData make_data(const IohmmSpec& spec, const std::vector<std::vector<int>>& inputs) {
  IohmmData d;
  d.spec = spec;
  for (const auto& in : inputs) {
    IohmmEpisode ep;
    ep.inputs = in;
    ep.outputs.assign(spec.channels.size(), std::vector<int>(in.size(), 0));
    d.episodes.push_back(std::move(ep));
  }
  return d;
}

/// Two episodes of four steps with two inputs drawn uniformly once from stream `seed`, outputs
/// zero: the Geweke tests' fixed inputs.
inline IohmmData two_episode_inputs(const IohmmSpec& spec, std::uint64_t seed) {
  Rng rng = make_rng(seed);
  std::vector<std::vector<int>> in(2, std::vector<int>(4));
  for (auto& ep : in)
    for (int& x : ep) x = uniform01(rng) < 0.5 ? 0 : 1;
  return make_data(spec, in);
}

/// World-model layout (observation from the next state, reward from the current state).
inline IohmmSpec world_spec(int actions, int observations, int rewards) {
  IohmmSpec s;
  s.num_inputs = actions;
  s.final_state = true;
  s.channels = {{"observation", observations, Attach::next, true}, {"reward", rewards, Attach::current, true}};
  return s;
}

/// Policy layout (action from the current node, no input dependence, final node dropped).
inline IohmmSpec policy_spec(int observations, int actions) {
  IohmmSpec s;
  s.num_inputs = observations;
  s.final_state = false;
  s.channels = {{"action", actions, Attach::current, false}};
  return s;
}

}  // namespace ppi::testing
