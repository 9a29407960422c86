#include "sticky_dirichlet.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "engine/prior_params.hpp"
#include "inference/distributions.hpp"
#include "inference/finite_draw.hpp"
#include "inference/iohmm_data.hpp"

namespace sticky {
namespace {

using ppi::RowMatrix;

/// Dirichlet(shape) into out[0..n): ppi's own draw (log-space Gammas, exact for small shapes).
void draw_dirichlet(const std::vector<double>& shape, ppi::Rng& rng, double* out, int n) {
  ppi::dist::dirichlet(rng, std::span<const double>(shape.data(), static_cast<std::size_t>(n)),
                       std::span<double>(out, static_cast<std::size_t>(n)));
}

/// Where channel c's symbol of step t comes from, and the hidden-state positions of an episode.
int positions(const ppi::IohmmSpec& spec, const ppi::IohmmEpisode& e) { return e.num_states(spec); }

/// One chain: the state sequences and the rows, advanced by blocked Gibbs sweeps.
class StickyChain : public ppi::PriorChain {
 public:
  StickyChain(ppi::IohmmData data, StickyOptions options, ppi::Rng& rng);
  void sweep(ppi::Rng& rng) override;
  ppi::HdpParameters parameters() const override { return rows_.parameters(options_.transitions * options_.states); }
  ppi::IterationStats stats() const override { return stats_; }

 private:
  ppi::IohmmData data_;
  StickyOptions options_;
  std::vector<std::vector<int>> s_;  ///< [episode][position]
  ppi::FiniteDraw rows_;             ///< the current draw's rows
  std::vector<double> emission_h_;   ///< [channel] H of the channel, found by its name
  ppi::IterationStats stats_;
};

StickyChain::StickyChain(ppi::IohmmData data, StickyOptions options, ppi::Rng& rng)
    : data_(std::move(data)), options_(std::move(options)) {
  data_.validate();
  const ppi::IohmmSpec& spec = data_.spec;
  const int K = options_.states;
  rows_ = ppi::FiniteDraw::zeros(spec, K);  // std::invalid_argument for K < 1
  for (const ppi::OutputChannel& ch : spec.channels) {
    const auto h = options_.emissions.find(ch.name);
    if (h == options_.emissions.end()) throw std::invalid_argument("sticky_gibbs: no emission concentration for channel '" + ch.name + "'");
    emission_h_.push_back(h->second);
  }
  // Random initial states.
  s_.resize(data_.episodes.size());
  for (std::size_t e = 0; e < data_.episodes.size(); ++e) {
    s_[e].resize(static_cast<std::size_t>(positions(spec, data_.episodes[e])));
    for (int& v : s_[e]) v = static_cast<int>(ppi::uniform01(rng) * K) % K;
  }
}

void StickyChain::sweep(ppi::Rng& rng) {
  const ppi::IohmmSpec& spec = data_.spec;
  const ppi::IohmmData& data = data_;
  const int K = options_.states, X = spec.num_inputs, C = static_cast<int>(spec.channels.size());
  std::vector<std::vector<int>>& s = s_;
  ppi::FiniteDraw& p = rows_;
  // 1. Rows given the states: counts plus the prior, conjugate Dirichlet draws.
  std::vector<double> start_shape(static_cast<std::size_t>(K), 1.0);
  std::vector<std::vector<std::vector<double>>> trans(
      static_cast<std::size_t>(X), std::vector<std::vector<double>>(static_cast<std::size_t>(K), std::vector<double>(static_cast<std::size_t>(K), options_.transitions)));
  for (auto& rows : trans)
    for (int j = 0; j < K; ++j) rows[static_cast<std::size_t>(j)][static_cast<std::size_t>(j)] += options_.stickiness;
  std::vector<std::vector<RowMatrix>> emit_counts(static_cast<std::size_t>(C));
  for (int c = 0; c < C; ++c)
    for (const RowMatrix& E : p.emissions[static_cast<std::size_t>(c)])
      emit_counts[static_cast<std::size_t>(c)].push_back(RowMatrix::Constant(K, E.cols(), emission_h_[static_cast<std::size_t>(c)]));
  for (std::size_t e = 0; e < data.episodes.size(); ++e) {
    const ppi::IohmmEpisode& ep = data.episodes[e];
    if (s[e].empty()) continue;
    start_shape[static_cast<std::size_t>(s[e][0])] += 1;
    for (int t = 0; t < ep.size(); ++t) {
      const int x = ep.inputs[static_cast<std::size_t>(t)];
      if (t + 1 < static_cast<int>(s[e].size()))
        trans[static_cast<std::size_t>(x)][static_cast<std::size_t>(s[e][static_cast<std::size_t>(t)])]
             [static_cast<std::size_t>(s[e][static_cast<std::size_t>(t + 1)])] += 1;
      for (int c = 0; c < C; ++c) {
        const auto& ch = spec.channels[static_cast<std::size_t>(c)];
        const int k = s[e][static_cast<std::size_t>(ch.attach == ppi::Attach::next ? t + 1 : t)];
        emit_counts[static_cast<std::size_t>(c)][static_cast<std::size_t>(ch.depends_on_input ? x : 0)](
            k, ep.outputs[static_cast<std::size_t>(c)][static_cast<std::size_t>(t)]) += 1;
      }
    }
  }
  draw_dirichlet(start_shape, rng, p.start.data(), K);
  for (int x = 0; x < X; ++x)
    for (int j = 0; j < K; ++j) {
      Eigen::VectorXd row(K);
      draw_dirichlet(trans[static_cast<std::size_t>(x)][static_cast<std::size_t>(j)], rng, row.data(), K);
      p.transitions[static_cast<std::size_t>(x)].row(j) = row.transpose();
    }
  for (int c = 0; c < C; ++c)
    for (std::size_t r = 0; r < p.emissions[static_cast<std::size_t>(c)].size(); ++r) {
      RowMatrix& E = p.emissions[static_cast<std::size_t>(c)][r];
      for (int k = 0; k < K; ++k) {
        const auto counts = emit_counts[static_cast<std::size_t>(c)][r].row(k);
        std::vector<double> shape(counts.data(), counts.data() + counts.size());
        Eigen::VectorXd row(E.cols());
        draw_dirichlet(shape, rng, row.data(), static_cast<int>(E.cols()));
        E.row(k) = row.transpose();
      }
    }

  // 2. States given the rows: forward filtering, backward sampling, episode by episode.
  double log_likelihood = 0;
  for (std::size_t e = 0; e < data.episodes.size(); ++e) {
    const ppi::IohmmEpisode& ep = data.episodes[e];
    const int P = static_cast<int>(s[e].size());
    if (P == 0) continue;
    Eigen::MatrixXd f(P, K);
    for (int q = 0; q < P; ++q) {
      Eigen::VectorXd like = Eigen::VectorXd::Ones(K);
      for (int c = 0; c < C; ++c) {
        const auto& ch = spec.channels[static_cast<std::size_t>(c)];
        const int t = ch.attach == ppi::Attach::next ? q - 1 : q;  // the step whose symbol position q emits
        if (t < 0 || t >= ep.size()) continue;
        const int x = ep.inputs[static_cast<std::size_t>(t)];
        const RowMatrix& E = p.emissions[static_cast<std::size_t>(c)][static_cast<std::size_t>(ch.depends_on_input ? x : 0)];
        like = like.cwiseProduct(E.col(ep.outputs[static_cast<std::size_t>(c)][static_cast<std::size_t>(t)]));
      }
      Eigen::VectorXd prior = q == 0 ? Eigen::VectorXd(p.start)
                                     : Eigen::VectorXd((f.row(q - 1) * p.transitions[static_cast<std::size_t>(ep.inputs[static_cast<std::size_t>(q - 1)])]).transpose());
      f.row(q) = prior.cwiseProduct(like).transpose();
      const double z = f.row(q).sum();
      if (!(z > 0)) throw std::runtime_error("sticky_gibbs: an episode has probability zero under the sampled rows");
      f.row(q) /= z;
      log_likelihood += std::log(z);
    }
    std::vector<double> w(static_cast<std::size_t>(K));
    for (int k = 0; k < K; ++k) w[static_cast<std::size_t>(k)] = f(P - 1, k);
    s[e][static_cast<std::size_t>(P - 1)] = ppi::sample_index(rng, w, 1.0);
    for (int q = P - 2; q >= 0; --q) {
      const int next = s[e][static_cast<std::size_t>(q + 1)];
      const RowMatrix& T = p.transitions[static_cast<std::size_t>(ep.inputs[static_cast<std::size_t>(q)])];
      double total_w = 0;
      for (int k = 0; k < K; ++k) total_w += w[static_cast<std::size_t>(k)] = f(q, k) * T(k, next);
      s[e][static_cast<std::size_t>(q)] = ppi::sample_index(rng, w, total_w);
    }
  }

  stats_.iteration += 1;
  stats_.num_states = K;
  stats_.log_likelihood = log_likelihood;
  stats_.alpha0 = options_.transitions * K;
  stats_.gamma = 1.0;
}

}  // namespace

std::unique_ptr<ppi::PriorChain> StickyGibbs::start(const ppi::IohmmData& data, ppi::Rng& rng) const {
  return std::make_unique<StickyChain>(data, options_, rng);
}

void register_sticky_dirichlet(ppi::Registry& registry) {
  using ppi::Param;
  ppi::Entry prior;
  prior.name = "sticky_dirichlet";
  prior.doc = "a world model with a fixed number of states and sticky Dirichlet transition rows (weak-limit sticky HDP-HMM)";
  prior.details = "From examples/custom_kernel: a user kernel registered through the same API as the built-ins.";
  prior.example = "world M ~ sticky_dirichlet(states = 3, stickiness = 10);\ninfer ipomdp;";
  prior.params = {
      Param::integer("states", "K, the number of states").range(1, 1000).require(),
      Param::real("stickiness", "κ, extra Dirichlet mass on the self-transition").at_least(0).defaults_to(10.0),
      Param::real("transitions", "α, the Dirichlet mass of every transition").above(0).defaults_to(1.0),
      Param::real("observations", "H_o, symmetric Dirichlet of the observation rows").above(0).or_prior({"dirichlet", "fixed"}).defaults_to(1.0),
      Param::real("rewards", "H_r, symmetric Dirichlet of the reward-symbol rows").above(0).or_prior({"dirichlet", "fixed"}).defaults_to(0.1),
  };
  prior.validate = [](const ppi::ResolvedCall& c) {
    std::vector<ppi::Problem> out;
    if (c.number("stickiness") > 1e6) out.push_back({"stickiness", "sticky_dirichlet: stickiness above 10^6 freezes the chain"});
    return out;
  };

  ppi::Entry kernel;
  kernel.name = "sticky_gibbs";
  kernel.doc = "blocked Gibbs for sticky_dirichlet: conjugate rows given the states, then FFBS of the states";
  kernel.example = "world M ~ sticky_dirichlet(states = 3);\ninfer ipomdp;";
  kernel.kernel().given = "D_a, D_e^{o,r} (expert actions as inputs)";
  kernel.kernel().make_prior = [](const ppi::ResolvedCall& prior) -> std::unique_ptr<ppi::PriorKernel> {
    StickyOptions o;
    o.states = static_cast<int>(prior.integer("states"));
    o.stickiness = prior.number("stickiness");
    o.transitions = prior.number("transitions");
    o.emissions = {{ppi::kObservationChannelName, ppi::to_dirichlet(prior.at("observations"))},
                   {ppi::kRewardChannelName, ppi::to_dirichlet(prior.at("rewards"))}};
    return std::make_unique<StickyGibbs>(o);
  };
  // The prior and its posterior kernel in one call: infer ipomdp, weighted_plan, weighted_policy
  // and joint ask a world-model prior for its `posterior` kernel, which is this one.
  ppi::register_prior_with_kernel(registry, ppi::EntryKind::world_prior, std::move(prior), std::move(kernel));
}

}  // namespace sticky
